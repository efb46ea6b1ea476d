#pragma once
// Reading a study folder (from `jamrheo ensemble`) for the analysis, and writing the analysis
// file (schema "jamrheo/analysis", version 1):
//   /                    attrs schema, schema_version, study (name), study_text, options
//   /conditions          one row per condition: N, pressure, alpha, samples, failed, G0, z,
//                        delta_z, tau_star, gamma_cc, gamma_dot_dagger, gamma_dot_dagger_est, each
//                        with <name>_se (bootstrap standard error); gamma_dagger and
//                        gamma_dagger_se (conditions x deltas); deltas
//   /condition/<name>/   relax/{t, G_r, G_r_se, n}, quasistatic/{gamma, sigma_over_gamma, ..._se,
//                        n, n_cc, n_cc_se, n_make, n_break}, startup/g<rate>/{gamma, t,
//                        sigma_over_gamma, sigma_over_gamma_se, n} with attrs gamma_dot,
//                        gamma_star, gamma_star_se
//   /exponents           name, symbol, method, paper (as attributes e<k>_*), value, se, replicates
#include <string>
#include <vector>

#include "jamrheo/analysis/study_analysis.hpp"
#include "jamrheo/protocol/study.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kAnalysisSchemaVersion = 1;

struct StudyData {
  protocol::Study study;
  std::vector<analysis::ConditionData> conditions;
  std::vector<std::size_t> failed, missing;  ///< per condition: samples failed, not (yet) run
};

/// Every finished sample of the study in `dir` (its study.toml names the conditions).
StudyData read_study_data(const std::string& dir);

void write_analysis(const std::string& path, const StudyData& data, const analysis::StudyAnalysis& a,
                    const analysis::AnalysisOptions& opt);

}  // namespace jamrheo::io
