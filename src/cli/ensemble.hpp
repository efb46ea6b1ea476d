#pragma once
// `jamrheo ensemble`: every sample of a study, in parallel over local worker processes or over
// MPI ranks, each sample's files in its own folder, written as soon as the sample is done.
#include <string>

#include "jamrheo/protocol/study.hpp"

namespace jamrheo::cli {

struct EnsembleOptions {
  std::string study;   ///< study file (TOML)
  std::string output;  ///< study folder
  int workers = 0;     ///< local worker processes (0: all cores); ignored under MPI
  bool retry_failed = true;
  bool dry_run = false;  ///< check the study and list its samples; run nothing
};

/// Exit code of a study in which some samples failed (the others are complete).
inline constexpr int kExitSamplesFailed = 6;

int run_ensemble(const EnsembleOptions& opt);

}  // namespace jamrheo::cli
