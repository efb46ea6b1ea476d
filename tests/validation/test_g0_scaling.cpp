// Opt-in physics validation (ctest -L validation): G0 ~ p^mu with mu = 1/2 (paper Eq. 7, Fig. 3a)
// from ensembles of shear-stabilised harmonic packings at N = 256.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "jamrheo/minimize/prepare.hpp"

using namespace jamrheo;

TEST_CASE("G0 of N = 256 harmonic packings grows as p^(1/2) within 0.1 in the exponent") {
  const std::size_t n = 256;
  const int samples = std::getenv("JAMRHEO_G0_SAMPLES") ? std::atoi(std::getenv("JAMRHEO_G0_SAMPLES")) : 16;
  const std::vector<double> pressures = {1e-2, 1e-3, 1e-4};
  std::vector<double> xs, ys;  // log10 p, log10 G0 per packing
  const auto t0 = std::chrono::steady_clock::now();
  for (double p : pressures) {
    double sum = 0.0, sum2 = 0.0;
    for (int k = 0; k < samples; ++k) {
      minimize::PrepareOptions o;
      o.N = n;
      o.pressure = p;
      o.seed = static_cast<std::uint64_t>(1000 + k);
      const auto r = minimize::prepare_packing(o);
      REQUIRE(r.modulus.G0 > 0.0);
      xs.push_back(std::log10(p));
      ys.push_back(std::log10(r.modulus.G0));
      sum += r.modulus.G0;
      sum2 += r.modulus.G0 * r.modulus.G0;
    }
    const double mean = sum / samples, sd = std::sqrt(std::max(0.0, sum2 / samples - mean * mean));
    fmt::print("p = {:.0e}: <G0> = {:.5e} +/- {:.1e} (N = {}, {} packings)\n", p, mean, sd / std::sqrt(samples), n,
               samples);
  }
  // Least squares of log G0 on log p over all packings, with the slope's standard error.
  const double m = static_cast<double>(xs.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    mx += xs[i] / m;
    my += ys[i] / m;
  }
  double sxx = 0, sxy = 0, sres = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    sxx += (xs[i] - mx) * (xs[i] - mx);
    sxy += (xs[i] - mx) * (ys[i] - my);
  }
  const double mu = sxy / sxx;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double e = ys[i] - my - mu * (xs[i] - mx);
    sres += e * e;
  }
  const double se = std::sqrt(sres / (m - 2) / sxx);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("fitted mu = {:.3f} +/- {:.3f} (paper: 1/2); {:.0f} s\n", mu, se, secs);
  CHECK(std::abs(mu - 0.5) <= 0.1);
}
