#pragma once
// A whole study run here: every sample of a study file (runner::run_sample), in parallel over
// local worker processes (fork) or over MPI ranks (when started under mpirun and built with
// MPI), each sample's files in its own folder of the study folder, written as soon as the sample
// is done. The command line's `jamrheo ensemble` and the Python module's ensemble() call it.
#include <functional>
#include <string>
#include <vector>

namespace jamrheo::runner {

struct EnsembleOptions {
  std::string study;   ///< study file (TOML)
  std::string output;  ///< study folder
  int workers = 0;     ///< local worker processes (0: all cores); ignored under MPI
  bool retry_failed = true;
  bool dry_run = false;                     ///< check the study, list its samples and estimate its cost; run nothing
  std::vector<std::string> calibrate_from;  ///< dry run: further study folders to calibrate the cost model on
  /// Where the progress lines and the closing summary go (each a line or more of text ending in a
  /// newline); empty: stderr.
  std::function<void(const std::string&)> progress;
  /// Where a dry run's plan and cost estimate go; empty: stdout.
  std::function<void(const std::string&)> plan;
};

/// Run the study; returns the exit code (kExitOk, kExitSamplesFailed, kExitInterrupted when a
/// signal stopped it: SIGINT and SIGTERM are requests to stop while it runs). Errors of the study
/// file or folder are thrown before any sample starts.
int run_ensemble(const EnsembleOptions& opt);

}  // namespace jamrheo::runner
