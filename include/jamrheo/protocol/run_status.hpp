#pragma once
// Where a run (relaxation, start-up, quasistatic shear) stands; written to its HDF5 file by name.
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

}  // namespace jamrheo::protocol
