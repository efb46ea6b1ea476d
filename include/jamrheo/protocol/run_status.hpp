#pragma once
// Where a run (relaxation, start-up, quasistatic shear) stands; written to its HDF5 file by name.
#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace jamrheo::protocol {

enum class RunStatus {
  kRunning,      ///< under way, or stopped without a trace of why (a killed process)
  kFinished,     ///< reached its last output
  kRelaxed,      ///< stopped early: G_r changed by less than relaxed_tol over a decade
  kInterrupted,  ///< stopped by a signal; continues with --resume
  kFailed,       ///< a solver failure; the message says where
};
/// "running", "finished", "relaxed", "interrupted", "failed".
std::string_view name(RunStatus s);
/// The status of a name; nullopt if there is none.
std::optional<RunStatus> parse_run_status(std::string_view s);
/// The names, comma separated.
std::string run_status_names();
/// Finished or relaxed: nothing left to compute.
inline bool complete(RunStatus s) { return s == RunStatus::kFinished || s == RunStatus::kRelaxed; }

/// When a running run rewrites its output file, so that it can be followed while it runs: no
/// sooner than `interval` wall seconds after the last write ended, and no sooner than
/// kWriteShareFactor times that write's own duration, so that writing takes at most 1 % of the
/// run's time whatever the file's size and the disk.
class RefreshClock {
 public:
  /// Default wall seconds between refreshes (the checkpoint_interval key's default).
  static constexpr double kDefaultInterval = 5.0;
  static constexpr double kWriteShareFactor = 99.0;
  /// `interval` <= 0: never due (only the writes a run makes at its start and end).
  explicit RefreshClock(double interval) : interval_(interval) {}
  bool due() const {
    if (interval_ <= 0) return false;
    const double wait = interval_ > kWriteShareFactor * last_write_ ? interval_ : kWriteShareFactor * last_write_;
    return seconds(Clock::now() - last_end_) > wait;
  }
  /// Write with `f` and note how long it took.
  template <class F>
  void write(F&& f) {
    const auto t0 = Clock::now();
    f();
    last_end_ = Clock::now();
    last_write_ = seconds(last_end_ - t0);
    total_ += last_write_;
  }
  double total_write_seconds() const { return total_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
  double interval_;
  Clock::time_point last_end_ = Clock::now();
  double last_write_ = 0.0, total_ = 0.0;
};

}  // namespace jamrheo::protocol
