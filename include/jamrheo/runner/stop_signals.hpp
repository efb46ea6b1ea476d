#pragma once
// SIGINT and SIGTERM as a request to stop: while a guard lives, they set a flag that the runs
// poll (and leave a resumable file behind) instead of ending the process; the handlers that were
// there before come back when the guard goes. Guards nest: only the outermost clears the flag, so
// a request made before an inner run starts is not lost.
#include <csignal>

namespace jamrheo::runner {

class StopSignalGuard {
 public:
  /// interrupt_waits: blocking calls (waitpid) return on a signal instead of resuming (no
  /// SA_RESTART), for a scheduler that waits on workers; runs that write files keep the default.
  explicit StopSignalGuard(bool interrupt_waits = false);
  ~StopSignalGuard();
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;

  /// A stop was requested since the outermost guard was made.
  static bool requested();
  /// In a forked worker: back to the default dispositions (a signal ends it until a run of its
  /// own takes a guard), with no guard counted.
  static void reset_in_worker();

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

}  // namespace jamrheo::runner
