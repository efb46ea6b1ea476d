#include "jamrheo/analysis/oscillation.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace jamrheo::analysis {

double crossover_frequency(const std::vector<double>& omega, const std::vector<double>& G_storage,
                           const std::vector<double>& G_loss) {
  for (std::size_t k = 0; k + 1 < omega.size(); ++k) {
    const double a = std::log(G_loss[k] / G_storage[k]), b = std::log(G_loss[k + 1] / G_storage[k + 1]);
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    if (a < 0.0 && b >= 0.0) {
      const double la = std::log(omega[k]), lb = std::log(omega[k + 1]);
      return std::exp(la + (lb - la) * (-a) / (b - a));
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

OscillationAverage average_oscillations(const std::vector<const std::vector<OscillationPoint>*>& samples) {
  struct Sum {
    double s = 0.0, l = 0.0;
    std::size_t n = 0;
  };
  std::map<std::pair<double, double>, Sum> sums;  // (gamma0, omega)
  for (const auto* pts : samples)
    for (const auto& p : *pts) {
      auto& x = sums[{p.gamma0, p.omega}];
      if (!std::isfinite(p.G_storage) || !std::isfinite(p.G_loss)) continue;
      x.s += p.G_storage;
      x.l += p.G_loss;
      ++x.n;
    }
  OscillationAverage a;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [key, x] : sums) {
    a.gamma0.push_back(key.first);
    a.omega.push_back(key.second);
    a.G_storage.push_back(x.n ? x.s / static_cast<double>(x.n) : nan);
    a.G_loss.push_back(x.n ? x.l / static_cast<double>(x.n) : nan);
    a.n.push_back(x.n);
  }
  for (std::size_t k = 0; k < a.omega.size();) {
    std::size_t e = k;
    while (e < a.omega.size() && a.gamma0[e] == a.gamma0[k]) ++e;
    const std::vector<double> w(a.omega.begin() + static_cast<std::ptrdiff_t>(k),
                                a.omega.begin() + static_cast<std::ptrdiff_t>(e)),
        s(a.G_storage.begin() + static_cast<std::ptrdiff_t>(k), a.G_storage.begin() + static_cast<std::ptrdiff_t>(e)),
        l(a.G_loss.begin() + static_cast<std::ptrdiff_t>(k), a.G_loss.begin() + static_cast<std::ptrdiff_t>(e));
    a.omega_c[a.gamma0[k]] = crossover_frequency(w, s, l);
    k = e;
  }
  return a;
}

}  // namespace jamrheo::analysis
