// The subcommands that end in a picture drawn by the Python scripts next to the analysis code
// (Debian's /usr/bin/python3 with matplotlib and h5py): analyze and draw.
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "commands.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/runner/draw.hpp"
#include "jamrheo/runner/reports.hpp"
#include "jamrheo/runner/runs.hpp"

#ifndef JAMRHEO_PYTHON_DIR
#define JAMRHEO_PYTHON_DIR ""
#endif

namespace fs = std::filesystem;

namespace jamrheo::cli {

void check_picture_format(const std::string& picture) {
  const std::string ext = fs::path(picture).extension().string();
  if (ext != ".png" && ext != ".pdf" && ext != ".svg")
    throw InputError(fmt::format("{}: pictures are drawn as .png, .pdf or .svg, not '{}'", picture,
                                 ext.empty() ? "(no extension)" : ext));
}

std::string drawing_data_path(const std::string& picture) {
  const fs::path out(picture);
  return (out.parent_path() / out.stem()).string() + ".drawing.h5";
}

bool run_plot_script(const char* script_name, const std::string& input, const std::string& output) {
  const fs::path script = fs::path(JAMRHEO_PYTHON_DIR) / script_name;
  const char* py = "/usr/bin/python3";
  if (!fs::exists(script) || !fs::exists(py)) {
    fmt::print(stderr, "jamrheo: plots skipped ({} or {} not found)\n", script.string(), py);
    return false;
  }
  std::fflush(stdout);
  int err[2];
  if (::pipe(err) != 0) throw FileError(fmt::format("{}: cannot start the plot ({})", output, std::strerror(errno)));
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(err[0]);
    ::dup2(err[1], STDERR_FILENO);
    ::close(err[1]);
    const std::string s = script.string();
    ::execl(py, py, s.c_str(), input.c_str(), "-o", output.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  ::close(err[1]);
  // The script's messages are kept to name what failed; a traceback is not shown whole.
  std::string messages;
  char buf[4096];
  for (ssize_t n; (n = ::read(err[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    messages.append(buf, static_cast<std::size_t>(n));
  }
  ::close(err[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::error_code ec;
    fs::remove(output, ec);
    std::string last;
    std::size_t end = messages.find_last_not_of(" \n\r\t");
    if (end != std::string::npos) {
      const std::size_t begin = messages.rfind('\n', end);
      last = messages.substr(begin == std::string::npos ? 0 : begin + 1, end + 1 - (begin == std::string::npos ? 0 : begin + 1));
    }
    throw FileError(fmt::format("{}: the plot failed ({} {}{}); nothing was drawn", output, script.filename().string(),
                                WIFEXITED(status) ? fmt::format("exited {}", WEXITSTATUS(status)) : "was killed",
                                last.empty() ? "" : ": " + last));
  }
  // Warnings of a script that succeeded are passed on.
  if (!messages.empty()) fmt::print(stderr, "{}", messages);
  return true;
}

int run_analyze(const AnalyzeOptions& opt) {
  const fs::path folder = opt.output.empty() ? fs::path(opt.study_dir) / "analysis" : fs::path(opt.output);
  // A folder that does not exist yet holds nothing to replace (analyze creates it).
  if (fs::is_directory(folder))
    runner::claim_outputs({(folder / "analysis.h5").string(), (folder / "report.md").string()}, {},
                          opt.overwrite ? runner::ExistingOutput::kOverwrite : runner::ExistingOutput::kKeep);
  const auto r = runner::analyze(opt.study_dir, opt.output, opt.analysis);
  fmt::print("{}", r.report);
  fmt::print("\nwrote {}, {} and {}\n", r.h5, r.report_md, r.exponents_json);
  if (opt.plots) run_plot_script("plot_study.py", r.h5, r.folder);
  return kExitOk;
}

int run_draw(const std::string& file, const std::string& output, const runner::DrawOptions& opt) {
  const auto d = runner::drawing(file, opt);
  const std::string data = drawing_data_path(output);
  io::write_drawing(data, d);
  bool drawn = false;
  try {
    drawn = run_plot_script("draw.py", data, output);
  } catch (...) {
    std::error_code ec;
    fs::remove(data, ec);  // a drawing that failed leaves nothing behind
    throw;
  }
  if (const auto st = io::read_run_stamp(file); st.status == "running") fmt::print("{}", runner::run_stamp_line(file, st));
  std::size_t made = 0;
  for (auto k : d.changes.kind) made += k > 0;
  fmt::print("{}{} ({}): {} disks, {} contacts, {} contacts made and {} broken {}; data in {}\n",
             drawn ? "drew " : "", drawn ? output : file, d.what, d.x.size(), d.contacts.i.size(), made,
             d.changes.kind.size() - made,
             opt.events_t_max > opt.events_t_min ? "in the window" : "since the start", data);
  return kExitOk;
}

}  // namespace jamrheo::cli
