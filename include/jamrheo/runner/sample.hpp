#pragma once
// One sample of a study, run in this process: its packing prepared (a seed that does not reach
// a stable packing is replaced by the next seed derived from it, protocol::retry_seed), then its
// protocols in the study's order, each file in the sample's folder (io::StudyFolder), every
// report and message in its log.
#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/study.hpp"

namespace jamrheo::runner {

/// Run sample `smp` of `st` in folder `dir` and write its marker, unless a stop was requested
/// (status "interrupted": no marker, so that the next run continues it). An unfinished earlier
/// attempt in `dir` (no marker: interrupted or killed) is continued: its prepared packing and
/// finished runs are kept, a relaxation, start-up or creep resumes from its last checkpoint
/// (runner::relax), an oscillation sweep keeps its finished points, and a quasistatic run that
/// did not finish starts again. A folder with a "failed" marker (retried) starts afresh. Every
/// error is caught and becomes a "failed" marker with the error's exit code and message.
io::SampleMarker run_sample(const protocol::Study& st, const protocol::Sample& smp, const std::string& dir,
                            const std::function<bool()>& should_stop = {});


/// The counts of a study's run, its progress lines and its closing summary.
class StudyTally {
 public:
  StudyTally(std::size_t total, std::size_t skipped);
  void started() { ++running_; }
  /// Count a finished sample; returns its progress line (counts, elapsed time, ETA).
  std::string finished(const std::string& name, const io::SampleMarker& r);
  /// The summary of the run, with each failure, and its exit code: kExitInterrupted if a sample
  /// was interrupted or `stopped`, kExitSamplesFailed if one failed, else kExitOk.
  std::pair<std::string, int> summary(const std::string& folder, bool stopped) const;

 private:
  double elapsed() const;
  std::size_t total_, skipped_, running_ = 0, done_ = 0, failed_ = 0, interrupted_ = 0;
  std::vector<std::pair<std::string, std::string>> failures_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace jamrheo::runner
