#pragma once
// `jamrheo analyze`: ensemble averages, crossovers, scaling collapses and exponents of a study
// folder, written as an HDF5 file and a Markdown report, with the paper's figures as plots.
#include <string>

#include "jamrheo/analysis/study_analysis.hpp"

namespace jamrheo::cli {

struct AnalyzeOptions {
  std::string study_dir;
  std::string output;  ///< folder (default <study_dir>/analysis)
  analysis::AnalysisOptions analysis;
  bool plots = true;
};

int run_analyze(const AnalyzeOptions& opt);

}  // namespace jamrheo::cli
