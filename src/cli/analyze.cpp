#include "commands.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>

#include "jamrheo/core/error.hpp"
#include "jamrheo/runner/reports.hpp"

#ifndef JAMRHEO_PYTHON_DIR
#define JAMRHEO_PYTHON_DIR ""
#endif

namespace fs = std::filesystem;

namespace jamrheo::cli {

int run_analyze(const AnalyzeOptions& opt) {
  const auto r = runner::analyze(opt.study_dir, opt.output, opt.analysis);
  fmt::print("{}", r.report);
  fmt::print("\nwrote {} and {}\n", r.h5, r.report_md);
  if (!opt.plots) return kExitOk;
  const fs::path script = fs::path(JAMRHEO_PYTHON_DIR) / "plot_study.py";
  const char* py = "/usr/bin/python3";
  if (!fs::exists(script) || !fs::exists(py)) {
    fmt::print(stderr, "jamrheo: plots skipped ({} or {} not found)\n", script.string(), py);
    return kExitOk;
  }
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string s = script.string();
    ::execl(py, py, s.c_str(), r.h5.c_str(), "-o", r.folder.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw FileError(
        fmt::format("{}: the plots failed ({} {} {} -o {})", r.folder, py, script.string(), r.h5, r.folder));
  return kExitOk;
}

}  // namespace jamrheo::cli
