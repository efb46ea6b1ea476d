#include "jamrheo/analysis/statistics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace jamrheo::analysis {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

Averaged log_bin_average(const std::vector<Curve>& curves, int bins_per_decade) {
  const double b = bins_per_decade;
  // bin -> per-packing (sum log x, sum y, count), accumulated per packing and then over packings
  struct Acc {
    std::vector<double> ymeans;
    double sum_logx = 0.0;
    std::int64_t points = 0;
  };
  std::map<long, Acc> bins;
  for (const auto& c : curves) {
    std::map<long, std::pair<double, long>> own;
    const std::size_t n = std::min(c.x.size(), c.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!(c.x[i] > 0.0) || !std::isfinite(c.y[i]) || !std::isfinite(c.x[i])) continue;
      const double lx = std::log10(c.x[i]);
      const long k = std::lround(lx * b);
      auto& o = own[k];
      o.first += c.y[i];
      o.second += 1;
      bins[k].sum_logx += lx;
      bins[k].points += 1;
    }
    for (const auto& [k, o] : own) bins[k].ymeans.push_back(o.first / static_cast<double>(o.second));
  }
  Averaged a;
  for (const auto& [k, acc] : bins) {
    const auto ms = mean_se(acc.ymeans);
    a.x.push_back(std::pow(10.0, acc.sum_logx / static_cast<double>(acc.points)));
    a.mean.push_back(ms.mean);
    a.se.push_back(ms.se);
    a.n.push_back(static_cast<std::int64_t>(ms.n));
    a.median.push_back(quantile(acc.ymeans, 0.5));
    // With d = y - mean: leaving packing i out moves the mean by d_i / (n - 1), and the others'
    // squared deviations from their own mean sum to Q - d_i^2 n / (n - 1), Q = sum d^2.
    double most = std::nan("");
    const std::size_t np = acc.ymeans.size();
    if (np >= 3) {
      const double nn = static_cast<double>(np);
      double Q = 0.0;
      for (const double y : acc.ymeans) Q += (y - ms.mean) * (y - ms.mean);
      most = 0.0;
      for (const double y : acc.ymeans) {
        const double d = y - ms.mean;
        const double shift = std::abs(d) / (nn - 1.0);
        const double var = std::max(Q - d * d * nn / (nn - 1.0), 0.0) / (nn - 2.0);
        const double se = std::sqrt(var / (nn - 1.0));
        most = std::max(most, se > 0.0 ? shift / se : (shift > 0.0 ? std::numeric_limits<double>::infinity() : 0.0));
      }
    }
    a.dominance.push_back(most);
  }
  return a;
}

double crossing_down(const std::vector<double>& x, const std::vector<double>& y, double level) {
  const std::size_t n = std::min(x.size(), y.size());
  bool above = false;
  double px = 0.0, py = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(x[i] > 0.0) || !std::isfinite(y[i])) continue;
    if (y[i] > level) {
      above = true;
    } else if (above) {
      const double l0 = std::log(px), l1 = std::log(x[i]);
      const double f = (py - level) / (py - y[i]);
      return std::exp(l0 + f * (l1 - l0));
    } else {
      return kNaN;  // starts at or below the level
    }
    px = x[i];
    py = y[i];
  }
  return kNaN;
}

double crossing_down_last(const std::vector<double>& x, const std::vector<double>& y, double level) {
  std::vector<std::size_t> good;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i)
    if (x[i] > 0.0 && std::isfinite(y[i])) good.push_back(i);
  if (good.empty() || y[good.front()] <= level || y[good.back()] > level) return kNaN;
  std::size_t k = good.size() - 1;
  while (y[good[k - 1]] <= level) --k;  // y[good[0]] > level ends the loop
  const std::size_t a = good[k - 1], b = good[k];
  const double l0 = std::log(x[a]), l1 = std::log(x[b]);
  const double f = (y[a] - level) / (y[a] - y[b]);
  return std::exp(l0 + f * (l1 - l0));
}

PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  PowerLaw p;
  p.points = n;
  const double dn = static_cast<double>(n);
  const double den = dn * sxx - sx * sx;
  if (n < 2 || !(std::abs(den) > 1e-300)) {
    p.exponent = p.prefactor = kNaN;
    return p;
  }
  p.exponent = (dn * sxy - sx * sy) / den;
  p.prefactor = std::exp((sy - p.exponent * sx) / dn);
  return p;
}

PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& sy) {
  double sw = 0, sx = 0, sy_ = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min({x.size(), y.size(), sy.size()}); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    if (!(sy[i] > 0.0) || !std::isfinite(sy[i])) continue;
    const double w = (y[i] / sy[i]) * (y[i] / sy[i]);
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sw += w;
    sx += w * lx;
    sy_ += w * ly;
    sxx += w * lx * lx;
    sxy += w * lx * ly;
    ++n;
  }
  PowerLaw p;
  p.points = n;
  const double den = sw * sxx - sx * sx;
  if (n < 2 || !(std::abs(den) > 1e-300 * sw * sw)) {
    p.exponent = p.prefactor = kNaN;
    return p;
  }
  p.exponent = (sw * sxy - sx * sy_) / den;
  p.prefactor = std::exp((sy_ - p.exponent * sx) / sw);
  return p;
}

std::vector<double> fit_log_linear(const std::vector<std::vector<double>>& xs, const std::vector<double>& y) {
  const std::size_t m = xs.size();
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < y.size(); ++i) {
    bool good = y[i] > 0.0 && std::isfinite(y[i]);
    for (const auto& x : xs) good = good && i < x.size() && x[i] > 0.0 && std::isfinite(x[i]);
    if (good) rows.push_back(i);
  }
  std::vector<double> out(m, kNaN);
  if (rows.size() < m + 1) return out;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(m + 1));
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto R = static_cast<Eigen::Index>(r);
    A(R, 0) = 1.0;
    for (std::size_t k = 0; k < m; ++k) A(R, static_cast<Eigen::Index>(k + 1)) = std::log(xs[k][rows[r]]);
    b(R) = std::log(y[rows[r]]);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < static_cast<Eigen::Index>(m + 1)) return out;
  const Eigen::VectorXd c = qr.solve(b);
  for (std::size_t k = 0; k < m; ++k) out[k] = c(static_cast<Eigen::Index>(k + 1));
  return out;
}

MeanSe mean_se(const std::vector<double>& v) {
  MeanSe r;
  double s = 0.0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++r.n;
    }
  if (r.n == 0) {
    r.mean = r.se = kNaN;
    return r;
  }
  r.mean = s / static_cast<double>(r.n);
  const double sd = std_dev(v);
  r.se = r.n >= 2 ? sd / std::sqrt(static_cast<double>(r.n)) : kNaN;
  return r;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double r = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto k = static_cast<std::size_t>(r);
  if (k + 1 >= v.size()) return v.back();
  return v[k] + (r - static_cast<double>(k)) * (v[k + 1] - v[k]);
}

double std_dev(const std::vector<double>& v) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  if (n < 2) return kNaN;
  const double m = s / static_cast<double>(n);
  double q = 0.0;
  for (double x : v)
    if (std::isfinite(x)) q += (x - m) * (x - m);
  return std::sqrt(q / static_cast<double>(n - 1));
}

std::uint64_t Resampler::next() {
  // SplitMix64: a fixed, portable sequence (std distributions differ between libraries).
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::vector<std::size_t> Resampler::draw(std::size_t n) {
  std::vector<std::size_t> idx(n);
  for (auto& i : idx) i = static_cast<std::size_t>(next() % n);
  return idx;
}

}  // namespace jamrheo::analysis
