#include "jamrheo/analysis/collapse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jamrheo::analysis {
namespace {

struct LogCurve {
  std::vector<double> lx, ly;  // sorted by lx
  double lw = 0.0, lv = 0.0;
};

std::vector<LogCurve> to_log(const std::vector<CollapseCurve>& curves) {
  std::vector<LogCurve> out;
  for (const auto& c : curves) {
    LogCurve l;
    l.lw = std::log(c.w);
    l.lv = std::log(c.v);
    std::vector<std::pair<double, double>> pts;
    for (std::size_t i = 0; i < std::min(c.x.size(), c.y.size()); ++i)
      if (c.x[i] > 0.0 && c.y[i] > 0.0 && std::isfinite(c.x[i]) && std::isfinite(c.y[i]))
        pts.emplace_back(std::log(c.x[i]), std::log(c.y[i]));
    std::sort(pts.begin(), pts.end());
    for (const auto& [a, b] : pts) {
      l.lx.push_back(a);
      l.ly.push_back(b);
    }
    if (!l.lx.empty()) out.push_back(std::move(l));
  }
  return out;
}

double residual(const std::vector<LogCurve>& cs, double e, std::size_t* count) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t a = 0; a < cs.size(); ++a)
    for (std::size_t b = 0; b < cs.size(); ++b) {
      if (a == b || cs[b].lx.size() < 2) continue;
      const auto& B = cs[b];
      for (std::size_t i = 0; i < cs[a].lx.size(); ++i) {
        // Point i of curve a, rescaled, at the abscissa of curve b before its rescaling.
        const double x = cs[a].lx[i] + e * (cs[a].lv - B.lv);
        if (x < B.lx.front() || x > B.lx.back()) continue;
        const auto it = std::upper_bound(B.lx.begin(), B.lx.end(), x);
        std::size_t k = static_cast<std::size_t>(it - B.lx.begin());
        if (k >= B.lx.size()) k = B.lx.size() - 1;
        if (k == 0) k = 1;
        const double f = B.lx[k] == B.lx[k - 1] ? 0.0 : (x - B.lx[k - 1]) / (B.lx[k] - B.lx[k - 1]);
        const double yb = B.ly[k - 1] + f * (B.ly[k] - B.ly[k - 1]) + e * B.lw;
        const double ya = cs[a].ly[i] + e * cs[a].lw;
        sum += (ya - yb) * (ya - yb);
        ++n;
      }
    }
  if (count) *count = n;
  return n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::infinity();
}

}  // namespace

double collapse_residual(const std::vector<CollapseCurve>& curves, double e) {
  return residual(to_log(curves), e, nullptr);
}

CollapseFit fit_collapse(const std::vector<CollapseCurve>& curves, double lo, double hi, int scan, double min_overlap) {
  const auto cs = to_log(curves);
  CollapseFit fit;
  const int m = std::max(scan, 3);
  std::vector<double> es(static_cast<std::size_t>(m)), rs(es.size());
  std::vector<std::size_t> counts(es.size());
  std::size_t most = 0;
  for (std::size_t k = 0; k < es.size(); ++k) {
    es[k] = lo + (hi - lo) * static_cast<double>(k) / (m - 1);
    rs[k] = residual(cs, es[k], &counts[k]);
    most = std::max(most, counts[k]);
  }
  const double need = min_overlap * static_cast<double>(most);
  // The residual where enough of the curves overlap; +inf elsewhere.
  auto accepted = [&](double e) {
    std::size_t c = 0;
    const double r = residual(cs, e, &c);
    return static_cast<double>(c) >= need ? r : std::numeric_limits<double>::infinity();
  };
  double best_e = lo, best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < es.size(); ++k)
    if (static_cast<double>(counts[k]) >= need && rs[k] < best) {
      best = rs[k];
      best_e = es[k];
    }
  if (!std::isfinite(best)) {
    fit.exponent = fit.residual = std::numeric_limits<double>::quiet_NaN();
    return fit;
  }
  // Golden section within one scan step on either side.
  const double h = (hi - lo) / (m - 1);
  double a = std::max(lo, best_e - h), b = std::min(hi, best_e + h);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = accepted(c), fd = accepted(d);
  for (int it = 0; it < 60 && b - a > 1e-10; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = accepted(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = accepted(d);
    }
  }
  fit.exponent = 0.5 * (a + b);
  fit.residual = residual(cs, fit.exponent, &fit.overlaps);
  if (best < fit.residual || static_cast<double>(fit.overlaps) < need) {
    fit.exponent = best_e;
    fit.residual = residual(cs, best_e, &fit.overlaps);
  }
  return fit;
}

}  // namespace jamrheo::analysis
