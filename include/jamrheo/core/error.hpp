#pragma once
// Typed errors. Each class maps to one process exit code (see `exit_code`), and every
// message names what was wrong: the file, key, value and allowed range where they apply.
#include <stdexcept>
#include <string>

namespace jamrheo {

/// Bad user input: an unknown key, a value out of range, a wrong type.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A file that is missing, unreadable, truncated, of another schema or not writable.
struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// An output that already exists and was not to be replaced (no --overwrite, no --resume):
/// nothing was done and the file is as it was.
struct OutputExistsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// A numerical method that did not reach its target (minimiser, linear solve, integrator).
struct ConvergenceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Process exit codes, one per error class.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,
  kExitInput = 2,
  kExitFile = 3,
  kExitConvergence = 4,
  kExitInterrupted = 5,
  kExitSamplesFailed = 6,  ///< a study in which some samples failed (the others are complete)
  kExitOutputExists = 7,   ///< the output exists and was kept (give --overwrite or --resume)
};

/// The exit code of an error, and the words that introduce its message ("input error", "file
/// error", "not converged", "internal error"): one mapping for every command.
struct ErrorClass {
  int exit_code;
  const char* kind;
};
inline ErrorClass classify(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) return {kExitInput, "input error"};
  if (dynamic_cast<const FileError*>(&e)) return {kExitFile, "file error"};
  if (dynamic_cast<const OutputExistsError*>(&e)) return {kExitOutputExists, "output kept"};
  if (dynamic_cast<const ConvergenceError*>(&e)) return {kExitConvergence, "not converged"};
  return {kExitInternal, "internal error"};
}

}  // namespace jamrheo
