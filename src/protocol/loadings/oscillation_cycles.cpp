#include "jamrheo/protocol/oscillation.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>

#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::protocol {

std::vector<CycleResult> cycle_results(const RelaxRun& run, std::size_t n_disks) {
  const auto* osc = run.options.loading.as<Oscillation>();
  if (!osc) throw std::invalid_argument("cycle_results: the run is not an oscillation");
  const auto P = static_cast<std::size_t>(osc->points_per_cycle);
  const double T = osc->period(), w = osc->omega, g0 = osc->gamma0;
  const auto& S = run.samples;
  std::vector<CycleResult> out;
  std::size_t e = 0;  // the first event of the cycle
  for (std::size_t c = 0; (c + 1) * P < S.size(); ++c) {
    CycleResult r;
    r.cycle = static_cast<std::int64_t>(c);
    const std::size_t k0 = c * P;
    r.t_start = S[k0].t;
    // A transient that has not died out (a slow mode of a start from rest, ageing) drifts across
    // the cycle; its linear part, the change from the cycle's start to its end, is taken out
    // before the transform, which leaves it a second-order error in (period / its time).
    const double drift = (S[k0 + P].sigma_xy - S[k0].sigma_xy) / T;
    const double t_mid = 0.5 * (S[k0].t + S[k0 + P].t);
    // c_n = (2 / P) sum_k dsigma_k e^(-i n omega t_k); sigma = gamma0 (G' sin + G'' cos) for n = 1.
    std::complex<double> h1, h3, h5;
    double mean = 0.0;
    for (std::size_t k = k0; k < k0 + P; ++k) {
      const double ds = S[k].sigma_xy - run.sigma_pre - drift * (S[k].t - t_mid);
      const double ph = w * S[k].t;
      h1 += ds * std::exp(std::complex<double>(0.0, -ph));
      h3 += ds * std::exp(std::complex<double>(0.0, -3.0 * ph));
      h5 += ds * std::exp(std::complex<double>(0.0, -5.0 * ph));
      mean += ds;
    }
    const double scale = 2.0 / static_cast<double>(P);
    h1 *= scale;
    h3 *= scale;
    h5 *= scale;
    // dsigma ~ a cos + b sin has c_1 = a - i b: G' = b / gamma0 = -Im c_1 / gamma0, G'' = Re c_1 / gamma0.
    r.G_storage = -h1.imag() / g0;
    r.G_loss = h1.real() / g0;
    const double a1 = std::abs(h1);
    r.I3 = a1 > 0.0 ? std::abs(h3) / a1 : 0.0;
    r.I5 = a1 > 0.0 ? std::abs(h5) / a1 : 0.0;
    r.sigma_mean = mean / static_cast<double>(P);
    r.sigma_drift = drift * T;
    // The loop integral of sigma d gamma over a sinusoidal strain takes the first harmonic alone.
    r.dissipated = kPi * g0 * g0 * r.G_loss;
    const auto& end = S[k0 + P];
    r.n_cc = contact_change_density(end.n_make, end.n_break, n_disks);
    r.steps = end.steps - S[k0].steps;
    r.wall = end.wall - S[k0].wall;
    const double t_end = end.t;
    while (e < run.events.size() && run.events[e].t < r.t_start) ++e;
    for (; e < run.events.size() && run.events[e].t < t_end; ++e) (run.events[e].kind > 0 ? r.makes : r.breaks) += 1;
    out.push_back(r);
  }
  return out;
}

}  // namespace jamrheo::protocol
