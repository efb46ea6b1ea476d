#include "analyze.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/study_files.hpp"
#include "jamrheo/runner/reports.hpp"

#ifndef JAMRHEO_PYTHON_DIR
#define JAMRHEO_PYTHON_DIR ""
#endif

namespace fs = std::filesystem;

namespace jamrheo::cli {

int run_analyze(const AnalyzeOptions& opt) {
  const auto data = io::read_study_data(opt.study_dir);
  std::size_t total = 0;
  for (const auto& c : data.conditions) total += c.samples.size();
  if (total == 0)
    throw FileError(fmt::format("{}: no finished samples to analyse (run `jamrheo ensemble` first)", opt.study_dir));
  const fs::path out = opt.output.empty() ? fs::path(opt.study_dir) / "analysis" : fs::path(opt.output);
  fs::create_directories(out);
  auto a = analysis::analyse_study(data.conditions, opt.analysis);
  const std::string h5 = (out / "analysis.h5").string();
  io::write_analysis(h5, data, a, opt.analysis);
  const std::string md = runner::study_report(data, a, opt.analysis);
  {
    std::ofstream f(out / "report.md");
    f << md;
    if (!f) throw FileError(fmt::format("{}: cannot write", (out / "report.md").string()));
  }
  fmt::print("{}", md);
  fmt::print("\nwrote {} and {}\n", h5, (out / "report.md").string());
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
    const std::string s = script.string(), o = out.string();
    ::execl(py, py, s.c_str(), h5.c_str(), "-o", o.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw FileError(
        fmt::format("{}: the plots failed ({} {} {} -o {})", out.string(), py, script.string(), h5, out.string()));
  return kExitOk;
}

}  // namespace jamrheo::cli
