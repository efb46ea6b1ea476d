// The subcommands that end in a picture drawn by the Python scripts next to the analysis code
// (Debian's /usr/bin/python3 with matplotlib and h5py): analyze and draw.
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>

#include "commands.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/runner/draw.hpp"
#include "jamrheo/runner/reports.hpp"

#ifndef JAMRHEO_PYTHON_DIR
#define JAMRHEO_PYTHON_DIR ""
#endif

namespace fs = std::filesystem;

namespace jamrheo::cli {

bool run_plot_script(const char* script_name, const std::string& input, const std::string& output) {
  const fs::path script = fs::path(JAMRHEO_PYTHON_DIR) / script_name;
  const char* py = "/usr/bin/python3";
  if (!fs::exists(script) || !fs::exists(py)) {
    fmt::print(stderr, "jamrheo: plots skipped ({} or {} not found)\n", script.string(), py);
    return false;
  }
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string s = script.string();
    ::execl(py, py, s.c_str(), input.c_str(), "-o", output.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw FileError(fmt::format("{}: the plot failed ({} {} {} -o {})", output, py, script.string(), input, output));
  return true;
}

int run_analyze(const AnalyzeOptions& opt) {
  const auto r = runner::analyze(opt.study_dir, opt.output, opt.analysis);
  fmt::print("{}", r.report);
  fmt::print("\nwrote {} and {}\n", r.h5, r.report_md);
  if (opt.plots) run_plot_script("plot_study.py", r.h5, r.folder);
  return kExitOk;
}

int run_draw(const std::string& file, const std::string& output, const runner::DrawOptions& opt) {
  const auto d = runner::drawing(file, opt);
  const fs::path out(output);
  const std::string data = (out.parent_path() / out.stem()).string() + ".drawing.h5";
  io::write_drawing(data, d);
  const bool drawn = run_plot_script("draw.py", data, output);
  std::size_t made = 0;
  for (auto k : d.changes.kind) made += k > 0;
  fmt::print("{}{} ({}): {} disks, {} contacts, {} contacts made and {} broken {}; data in {}\n",
             drawn ? "drew " : "", drawn ? output : file, d.what, d.x.size(), d.contacts.i.size(), made,
             d.changes.kind.size() - made,
             opt.events_t_max > opt.events_t_min ? "in the window" : "since the start", data);
  return kExitOk;
}

}  // namespace jamrheo::cli
