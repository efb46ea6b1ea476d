#include <algorithm>
#include <cmath>

#include "jamrheo/analysis/collapse.hpp"
#include "jamrheo/analysis/study_analysis.hpp"
#include "study_internal.hpp"

namespace jamrheo::analysis {
using detail::harmonic;
using detail::kNaN;

double theta_of_master_curve(const std::vector<ConditionData>& conds, const std::vector<ConditionResult>& res,
                             double t_min, double R_min) {
  std::vector<double> s, R;
  for (std::size_t k = 0; k < conds.size(); ++k) {
    if (!harmonic(conds[k]) || !std::isfinite(res[k].tau_star)) continue;
    const auto& a = res[k].relax;
    for (std::size_t i = 0; i < a.x.size(); ++i) {
      if (a.x[i] < t_min) continue;
      const double r = a.mean[i] / res[k].G0_relaxed;
      // The initial decay only: a mean that rises above R_min again later (one packing's plastic
      // event during its relaxation) is not the short-time power law.
      if (!(r >= R_min)) break;
      s.push_back(a.x[i] / res[k].tau_star);
      R.push_back(r);
    }
  }
  return -fit_power_law(s, R).exponent;
}

double nu_of_onset_collapse(const std::vector<ConditionData>& conds, const std::vector<ConditionResult>& res,
                            double alpha, double drop_min, double drop_max, double min_overlap) {
  std::int64_t nm = 0;
  for (const auto& c : conds)
    if (c.alpha == alpha) nm = std::max(nm, c.N);
  std::vector<CollapseCurve> curves;
  for (std::size_t k = 0; k < conds.size(); ++k) {
    if (conds[k].alpha != alpha || conds[k].N != nm) continue;
    const auto& q = res[k].qs;
    CollapseCurve cc;
    cc.v = 1.0 / conds[k].pressure;
    double start = kNaN;
    for (std::size_t i = 0; i < q.x.size(); ++i) {
      const double r = q.mean[i] / res[k].G0;
      if (!(q.x[i] > 0.0) || !std::isfinite(r)) continue;
      if (!std::isfinite(start)) start = r;
      const double rel = r / start;
      if (rel <= 1.0 - drop_min && rel >= 1.0 - drop_max) {
        cc.x.push_back(q.x[i]);
        cc.y.push_back(rel);
      }
    }
    if (cc.x.size() >= 2) curves.push_back(std::move(cc));
  }
  return curves.size() < 2 ? kNaN : fit_collapse(curves, 0.0, 2.0, 201, min_overlap).exponent;
}

}  // namespace jamrheo::analysis
