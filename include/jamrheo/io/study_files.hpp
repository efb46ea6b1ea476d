#pragma once
// Reading a study folder (from `jamrheo ensemble`) for the analysis, and writing the analysis
// file (schema "jamrheo/analysis", version 1):
//   /                    attrs schema, schema_version, study (name), study_text, options
//   /conditions          one row per condition: N, pressure, alpha, samples, failed, G0, z,
//                        delta_z, tau_star, gamma_cc, gamma_dot_dagger, gamma_dot_dagger_median,
//                        gamma_dot_dagger_est, each with <name>_se (bootstrap standard error);
//                        gamma_dagger, gamma_dagger_median and their _se (conditions x deltas);
//                        deltas
//   /condition/<name>/   relax/{t, G_r, G_r_se, n}, quasistatic/{gamma, sigma_over_gamma, ..._se,
//                        n, n_cc, n_cc_se, n_make, n_break}, startup/g<rate>/{gamma, t,
//                        sigma_over_gamma, sigma_over_gamma_se, n} with attrs gamma_dot,
//                        gamma_star, gamma_star_se; relax_amplitudes/g0_<gamma0>/{t, G_r, G_r_se,
//                        n} with attr gamma0 (further relaxation amplitudes, the sample's own
//                        included); relax_fields/{t, x, y, radius, ux, uy, nonaffine_ux,
//                        nonaffine_uy} with attrs Lx, Ly, gamma, gamma0, sample (the displacement
//                        fields of one packing's relaxation at three of its stored frames)
//   /exponents           name, symbol, method, paper (as attributes e<k>_*), value, se, replicates
#include <optional>
#include <string>
#include <vector>

#include "jamrheo/analysis/study_analysis.hpp"
#include "jamrheo/protocol/study.hpp"

namespace jamrheo::io {

inline constexpr std::int64_t kAnalysisSchemaVersion = 1;

/// A packing's displacements during its relaxation (Fig. 2's insets), at three stored frames:
/// the first after the step (affine), the one nearest the geometric mean of the first and last
/// frame times (the power-law decay), and the last (relaxed).
struct RelaxFields {
  std::string sample;           ///< its folder (protocol::Sample::dir)
  double gamma0 = 0.0;          ///< the step strain
  double Lx = 0.0, Ly = 0.0;    ///< the box
  double gamma = 0.0;           ///< the box's Lees–Edwards strain before the step
  std::vector<double> t;        ///< the three frames' times
  std::vector<double> x, y, r;  ///< the packing before the step
  /// Per frame (3 x N, row-major): u = r(t) - r(0-) as the minimum image, and its non-affine
  /// part u - gamma0 y(0-) e_x.
  std::vector<double> ux, uy, nonaffine_ux, nonaffine_uy;
};

/// The displacement fields of the relaxation in `file`, or nullopt when it stored fewer than
/// three frames after t = 0 (RelaxOptions::frame_every).
std::optional<RelaxFields> relax_fields(const std::string& file, const std::string& sample);

struct StudyData {
  protocol::Study study;
  std::vector<analysis::ConditionData> conditions;
  std::vector<std::size_t> failed, missing;  ///< per condition: samples failed, not (yet) run
  /// Per condition: the fields of its first finished packing's relaxation, where it stored frames.
  std::vector<std::optional<RelaxFields>> fields;
};

/// Every finished sample of the study in `dir` (its study.toml names the conditions); with
/// `max_packings` > 0 only those of the first max_packings packings of each condition (the
/// ensemble as it stood when it had grown that far).
StudyData read_study_data(const std::string& dir, std::int64_t max_packings = 0);

void write_analysis(const std::string& path, const StudyData& data, const analysis::StudyAnalysis& a,
                    const analysis::AnalysisOptions& opt);

}  // namespace jamrheo::io
