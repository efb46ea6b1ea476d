#pragma once
// What a study will cost before it runs: a model of the wall time of each protocol run, fitted to
// the runs this machine has measured (the [protocol_seconds] of the markers in study folders),
// and the estimate of a study from it, per condition and in total. Where the study's own folder
// has finished samples of a condition, their measured times stand for the rest of it, so that the
// estimate is refined as samples finish.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/study.hpp"

namespace jamrheo::runner {

/// One protocol run of a sample: what it is, the condition's parameters, and its work, the unit
/// its cost is taken to be proportional to (the strains of a quasistatic run, the final strain of
/// a start-up, 1 otherwise).
struct CostRun {
  std::string key;   ///< as in the marker: prepare, relax, startup_g<rate>, quasistatic, oscillate, creep
  std::string task;  ///< the protocol: prepare, relax, startup, quasistatic, oscillate, creep
  std::string condition;
  double N = 0.0, pressure = 0.0, alpha = 2.0;
  double rate = 0.0;  ///< start-up: gamma_dot; 0 otherwise
  double work = 1.0;
  double seconds = 0.0;  ///< measured (0 for a planned run)
};

/// The runs sample `smp` of `st` makes, in order, with their work, from the study's protocol
/// options `o` (protocol::sample_options(st, nullptr)).
std::vector<CostRun> planned_runs(const protocol::Study& st, const protocol::Sample& smp,
                                  const protocol::SampleOptions& o);

/// The measured runs of a study folder: each finished sample's [protocol_seconds] (markers written
/// before that table contribute nothing). FileError if the folder has no study.toml.
std::vector<CostRun> measured_runs(const std::string& folder);

/// Per protocol, log(seconds / work) = c + a log N + b log p + r log gamma_dot + e (alpha - 2),
/// by least squares over the measured runs, with weak priors a = 1, b = r = e = 0 (rows of weight
/// `kPriorWeight`) so that an exponent the runs do not vary keeps its prior.
class CostModel {
 public:
  static constexpr double kPriorWeight = 0.3;
  struct Fit {
    double c = 0.0, a = 1.0, b = 0.0, r = 0.0, e = 0.0;
    double scatter = 0.0;  ///< rms residual of log seconds over the runs (a factor exp(scatter))
    std::size_t runs = 0;
    double N_lo = 0, N_hi = 0, p_lo = 0, p_hi = 0, rate_lo = 0, rate_hi = 0, alpha_lo = 0, alpha_hi = 0;
  };
  explicit CostModel(const std::vector<CostRun>& measured);
  /// Predicted seconds of a run (NaN if no run of its protocol was measured); `extrapolated`
  /// (if given) says whether N, p, rate or alpha lies outside the measured range.
  double predict(const CostRun& run, bool* extrapolated = nullptr) const;
  const std::map<std::string, Fit>& fits() const { return fits_; }

 private:
  std::map<std::string, Fit> fits_;
};

/// The cost estimate of `st` in `folder` (its plan): the model fitted to the runs measured there
/// and in `calibrate_from`, each condition's core-hours (measured where its samples finished),
/// the total, and the wall time on `workers` workers.
std::string cost_report(const protocol::Study& st, const io::StudyPlan& plan, const std::string& folder,
                        const std::vector<std::string>& calibrate_from, int workers);

}  // namespace jamrheo::runner
