#pragma once
// The layout of a study folder, written by `jamrheo ensemble` and read by `jamrheo analyze`:
//   <folder>/study.toml            the study, copied at the first run (a later run must match it)
//   <folder>/.lock                 FolderLock while a run writes
//   <folder>/<condition>/s<index>/ one folder per sample (protocol::Sample::dir):
//       packing.h5, relax.h5, relax_g0_<gamma0>.h5 (further amplitudes), startup_g<rate>.h5
//       (protocol::startup_file_name), quasistatic.h5,
//       log.txt (the reports and messages of its protocols), and once it ended a marker, `done` or
//       `failed` (TOML: status, exit_code, message, condition, N, pressure, alpha, index, seed,
//       seed_used, prepare_attempts, seconds, and [protocol_seconds]). A folder without a marker holds an unfinished
//       attempt.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "jamrheo/protocol/study.hpp"

namespace jamrheo::io {

/// What a sample folder's marker says.
struct SampleMarker {
  std::string status;  ///< "done", "failed", or "" (no marker: not run, or not finished)
  int exit_code = 0;
  std::string message;
  double seconds = 0.0;
  std::uint64_t seed_used = 0;  ///< the seed of the packing (after any retried preparation)
  int prepare_attempts = 1;
  /// Wall seconds of each protocol run: "prepare", "relax", "startup_g<rate>" (the file's stem),
  /// "quasistatic", "oscillate", "creep" (the marker's [protocol_seconds] table, read back in the
  /// order of its keys; empty in markers written before it).
  std::vector<std::pair<std::string, double>> protocol_seconds;
};

/// Where a study stands in its folder: which samples are done, failed, to do, and lost (a
/// folder without a marker: in flight when an earlier run ended).
struct StudyPlan {
  std::vector<protocol::Sample> all, todo;
  std::size_t done = 0, failed = 0;
  std::size_t skipped = 0;        ///< done, and failed when they are not retried
  std::vector<std::string> lost;  ///< sample folder names (Sample::dir)
};

class StudyFolder {
 public:
  explicit StudyFolder(std::string folder) : folder_(std::move(folder)) {}

  std::string study_file() const;
  std::string sample_dir(const protocol::Study& st, const protocol::Sample& s) const;
  static std::string packing_file(const std::string& sample_dir);
  static std::string relax_file(const std::string& sample_dir);
  static std::string startup_file(const std::string& sample_dir, double gamma_dot);
  /// A further relaxation amplitude's run (protocol::Study::gamma0s).
  static std::string relax_amplitude_file(const std::string& sample_dir, double gamma0);
  static std::string quasistatic_file(const std::string& sample_dir);
  /// The sample's oscillation (a sweep file, its points in oscillate/ beside it; or one run).
  static std::string oscillate_file(const std::string& sample_dir);
  /// The sample's creep run.
  static std::string creep_file(const std::string& sample_dir);
  static std::string log_file(const std::string& sample_dir);

  /// Create the folder if needed and keep `st` in it: its study.toml is written the first time
  /// and must hold the same text later (InputError otherwise).
  void adopt(const protocol::Study& st) const;

  /// The samples of `st` and their status here; failed ones are to do again when `retry_failed`.
  StudyPlan plan(const protocol::Study& st, bool retry_failed) const;

  /// "done", "failed" or "" for a sample folder.
  static std::string status(const std::string& sample_dir);
  /// The marker of a sample folder (status "" if it has none; "failed" if it is unreadable).
  static SampleMarker read_marker(const std::string& sample_dir);
  /// Write the marker of a finished sample (status "done" or "failed"), atomically.
  static void write_marker(const std::string& sample_dir, const protocol::Study& st, const protocol::Sample& smp,
                           const SampleMarker& m);

 private:
  std::string folder_;
};

}  // namespace jamrheo::io
