#include <doctest/doctest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "jamrheo/analysis/collapse.hpp"
#include "jamrheo/analysis/statistics.hpp"
#include "jamrheo/analysis/study_analysis.hpp"

using namespace jamrheo::analysis;

namespace {
/// Relative closeness: doctest::Approx alone also allows an absolute epsilon, which is no check
/// at all for the small strains, rates and frequencies of these tests.
doctest::Approx rel(double value, double eps) { return doctest::Approx(value).epsilon(eps).scale(0.0); }

std::vector<double> log_grid(double lo, double hi, int per_decade) {
  std::vector<double> x;
  const int k0 = static_cast<int>(std::lround(std::log10(lo) * per_decade));
  const int k1 = static_cast<int>(std::lround(std::log10(hi) * per_decade));
  for (int k = k0; k <= k1; ++k) x.push_back(std::pow(10.0, static_cast<double>(k) / per_decade));
  return x;
}
}  // namespace

TEST_CASE("log-binned averages: point by point on the output grid, standard errors over packings") {
  const auto x = log_grid(1e-2, 1e2, 20);
  Curve a{x, std::vector<double>(x.size(), 1.0)}, b{x, std::vector<double>(x.size(), 3.0)};
  const auto av = log_bin_average({a, b}, 20);
  REQUIRE(av.x.size() == x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    CHECK(av.x[i] == doctest::Approx(x[i]).epsilon(1e-12));
    CHECK(av.mean[i] == doctest::Approx(2.0));
    CHECK(av.se[i] == doctest::Approx(1.0));  // sd sqrt(2) over sqrt(2)
    CHECK(av.n[i] == 2);
  }
  // A finer grid is binned: each packing's points in a bin are averaged first.
  const auto fine = log_grid(1.0, 10.0, 40);
  Curve c{fine, std::vector<double>(fine.size(), 5.0)};
  const auto avc = log_bin_average({c, a}, 10);
  CHECK(avc.n[avc.n.size() / 2] == 2);
  CHECK(avc.mean[avc.mean.size() / 2] == doctest::Approx(3.0));
  // Points at x <= 0 and NaN are skipped.
  Curve d{{0.0, 1.0}, {7.0, NAN}};
  CHECK(log_bin_average({d}, 10).x.empty());
}

TEST_CASE("log-binned averages say what carries the mean: the median, and where one packing does") {
  // Twenty packings on a common grid, each 1 + 0.01 k; at the middle point one of them has a
  // plastic event and stands at 30. There the mean is that packing's: leaving it out moves the
  // mean by far more than the others' standard error, and the median moves by one rank only.
  const auto x = log_grid(1e-3, 1e-1, 10);
  const std::size_t mid = x.size() / 2;
  std::vector<Curve> cs;
  for (int k = 0; k < 20; ++k) {
    Curve c{x, std::vector<double>(x.size(), 1.0 + 0.01 * k)};
    if (k == 7) c.y[mid] = 30.0;
    cs.push_back(c);
  }
  const auto av = log_bin_average(cs, 10);
  REQUIRE(av.dominance.size() == x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    INFO("point " << i);
    CHECK(av.median[i] == doctest::Approx(i == mid ? 1.105 : 1.095).epsilon(1e-12));
    if (i == mid) {
      CHECK(av.mean[i] == doctest::Approx(1.095 + (30.0 - 1.07) / 20.0).epsilon(1e-12));
      // Without packing 7: mean 1.0942..., se of the 19 others 0.0131...; the shift is 1.52.
      CHECK(av.dominance[i] > 100.0);
    } else {
      // Evenly spread values: leaving out an extreme one (0.095 from the mean) moves the mean by
      // 0.095 / 19; the other 19, spaced 0.01, have variance 0.01^2 (19^2 - 1) / 12 x 19 / 18.
      const double se_rest = std::sqrt(0.01 * 0.01 * (19.0 * 19.0 - 1.0) / 12.0 * 19.0 / 18.0 / 19.0);
      CHECK(av.dominance[i] == doctest::Approx(0.095 / 19.0 / se_rest).epsilon(1e-6));
      CHECK(av.dominance[i] < 1.0);
    }
  }
  CHECK(std::isnan(log_bin_average({cs[0], cs[1]}, 10).dominance[0]));  // fewer than three
}

TEST_CASE("crossings, power laws and log-linear fits recover planted values") {
  const auto x = log_grid(1e-3, 1e3, 20);
  std::vector<double> y;
  for (double v : x) y.push_back(-std::log10(v));  // linear in log x: the interpolation is exact
  CHECK(crossing_down(x, y, 0.37) == doctest::Approx(std::pow(10.0, -0.37)).epsilon(1e-12));
  CHECK(std::isnan(crossing_down(x, y, 5.0)));   // starts below
  CHECK(std::isnan(crossing_down(x, y, -5.0)));  // never reached
  // The last crossing ignores an early dip that recovers; the first does not.
  std::vector<double> dip(y);
  dip[10] = -9.0;
  CHECK(crossing_down(x, dip, 0.37) < 1e-2);
  CHECK(crossing_down_last(x, dip, 0.37) == doctest::Approx(std::pow(10.0, -0.37)).epsilon(1e-12));
  CHECK(std::isnan(crossing_down_last(x, y, -5.0)));  // ends above
  CHECK(std::isnan(crossing_down_last(x, y, 5.0)));   // starts below
  std::vector<double> pw;
  for (double v : x) pw.push_back(3.0 * std::pow(v, 0.7));
  const auto f = fit_power_law(x, pw);
  CHECK(f.exponent == doctest::Approx(0.7).epsilon(1e-12));
  CHECK(f.prefactor == doctest::Approx(3.0).epsilon(1e-10));
  // Weighted: an outlier with a large error counts little, one with the errors of the rest fully.
  {
    std::vector<double> px{1e-4, 1e-3, 1e-2, 1e-1}, py, sy;
    for (double v : px) py.push_back(2.0 * std::pow(v, 0.9));
    py[1] *= 20.0;
    for (double v : py) sy.push_back(0.05 * v);
    const double plain = fit_power_law(px, py).exponent;
    CHECK(fit_power_law(px, py, sy).exponent == doctest::Approx(plain).epsilon(1e-12));  // equal weights
    sy[1] = 1e3 * py[1];
    CHECK(std::abs(plain - 0.9) > 0.1);
    CHECK(fit_power_law(px, py, sy).exponent == doctest::Approx(0.9).epsilon(1e-4));
    // Without finite errors a point is skipped; below two points there is no fit.
    sy[1] = NAN;
    CHECK(fit_power_law(px, py, sy).exponent == doctest::Approx(0.9).epsilon(1e-12));
    CHECK(fit_power_law(px, py, sy).points == 3);
    CHECK(std::isnan(fit_power_law(px, py, {NAN, NAN, NAN, 1.0}).exponent));
  }
  std::vector<double> p, N, g;
  for (double pp : {1e-2, 1e-3, 1e-4})
    for (double nn : {64.0, 256.0, 1024.0}) {
      p.push_back(pp);
      N.push_back(nn);
      g.push_back(0.8 * std::sqrt(pp) / nn);
    }
  const auto ab = fit_log_linear({p, N}, g);
  CHECK(ab[0] == doctest::Approx(0.5).epsilon(1e-10));
  CHECK(ab[1] == doctest::Approx(-1.0).epsilon(1e-10));
  CHECK(std::isnan(fit_log_linear({p, p}, g)[0]));  // degenerate columns determine nothing
}

TEST_CASE("medians, and a bootstrap that is the same for the same seed") {
  CHECK(median({3.0, NAN, 1.0, 2.0}) == 2.0);
  CHECK(median({4.0, 1.0, 3.0, 2.0}) == 2.5);
  CHECK(std::isnan(median({NAN})));
  // Quantiles interpolate between order statistics: rank q (n - 1).
  CHECK(quantile({4.0, NAN, 1.0, 3.0, 2.0, 5.0}, 0.5) == 3.0);
  CHECK(quantile({4.0, 1.0, 3.0, 2.0, 5.0}, 0.0) == 1.0);
  CHECK(quantile({4.0, 1.0, 3.0, 2.0, 5.0}, 1.0) == 5.0);
  CHECK(quantile({4.0, 1.0, 3.0, 2.0, 5.0}, 0.1) == doctest::Approx(1.4).epsilon(1e-14));
  CHECK(quantile({7.0}, 0.975) == 7.0);
  CHECK(std::isnan(quantile({NAN}, 0.5)));
  Resampler a(7), b(7), c(8);
  const auto da = a.draw(50), db = b.draw(50), dc = c.draw(50);
  CHECK(da == db);
  CHECK(da != dc);
  for (auto i : da) CHECK(i < 50);
}

TEST_CASE("collapse fits recover planted exponents from noisy finite-size data") {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  // G0 = N^(-2 mu) F(p N^2) with F(x) = x^mu / (1 + x^-mu)... a crossover like Fig. 3a.
  const double mu = 0.5, lambda = 1.13;
  std::vector<CollapseCurve> g0, tau;
  for (double N : {64.0, 128.0, 256.0, 512.0}) {
    CollapseCurve a, b;
    a.w = N * N;
    b.w = 1.0 / (N * N);
    for (double lp = -5.0; lp <= -2.0; lp += 0.5) {
      const double p = std::pow(10.0, lp), x = p * N * N;
      a.x.push_back(x);
      a.y.push_back(std::pow(N, -2 * mu) * x / (1.0 + std::pow(x, 1.0 - mu)) * std::exp(noise(rng)));
      b.x.push_back(x);
      b.y.push_back(std::pow(N, 2 * lambda) / (std::pow(x, lambda) + 3.0) * std::exp(noise(rng)));
    }
    g0.push_back(a);
    tau.push_back(b);
  }
  const auto fm = fit_collapse(g0, 0.0, 1.5);
  CHECK(fm.exponent == doctest::Approx(mu).epsilon(0.04));
  const auto fl = fit_collapse(tau, 0.0, 3.0);
  CHECK(fl.exponent == doctest::Approx(lambda).epsilon(0.04));
  // The residual is smallest there: the wrong exponent collapses worse.
  CHECK(collapse_residual(g0, 0.3) > 4.0 * fm.residual);
  // n_cc = p^tau f(gamma / p), f(y) = y / sqrt(1 + y): slopes 1 and 1/2 (Fig. 7c).
  std::vector<CollapseCurve> ncc;
  for (double p : {1e-2, 1e-3, 1e-4}) {
    CollapseCurve c;
    c.w = 1.0 / p;
    for (double g : log_grid(1e-7, 1e-1, 10)) {
      const double yy = g / p;
      c.x.push_back(yy);
      c.y.push_back(std::sqrt(p) * yy / std::sqrt(1.0 + yy) * std::exp(noise(rng)));
    }
    ncc.push_back(c);
  }
  CHECK(fit_collapse(ncc, 0.0, 1.5).exponent == doctest::Approx(0.5).epsilon(0.04));
  // Abscissae rescaled: sigma / (G0 gamma) = 1 / (1 + (gamma / p^nu)^2) collapses against
  // gamma / p^nu (Fig. 5), for the harmonic and the Hertzian exponent alike.
  for (const double nu : {0.9, 0.67}) {
    std::vector<CollapseCurve> soft;
    for (double p : {1e-2, 1e-3, 1e-4}) {
      CollapseCurve c;
      c.v = 1.0 / p;
      for (double g : log_grid(1e-9, 1e-1, 10)) {
        const double r = 1.0 / (1.0 + std::pow(g / (0.3 * std::pow(p, nu)), 2));
        if (r < 0.98 && r > 0.3) {
          c.x.push_back(g);
          c.y.push_back(r * std::exp(0.1 * noise(rng)));
        }
      }
      soft.push_back(c);
    }
    const auto fs = fit_collapse(soft, 0.0, 2.0);
    CHECK(fs.exponent == doctest::Approx(nu).epsilon(0.03));
    CHECK(collapse_residual(soft, nu + 0.2) > 3.0 * fs.residual);
    // Asking for overlap keeps the planted exponent here, and never gives fewer overlapping pairs.
    const auto half = fit_collapse(soft, 0.0, 2.0, 201, 0.5);
    CHECK(half.exponent == doctest::Approx(nu).epsilon(0.03));
    const auto full = fit_collapse(soft, 0.0, 2.0, 201, 1.0);
    CHECK(full.overlaps >= fs.overlaps);
    // Two noisy three-point curves: where they barely touch, one pair can fit better than the
    // collapse; requiring half the overlap excludes that.
    std::vector<CollapseCurve> thin{CollapseCurve{{1.0, 2.0, 4.0}, {1.0, 0.8, 0.5}, 1.0, 1.0},
                                    CollapseCurve{{10.0, 20.0, 40.0}, {0.52, 0.78, 0.5}, 1.0, 10.0}};
    const auto loose = fit_collapse(thin, -2.0, 2.0, 401);
    const auto tight = fit_collapse(thin, -2.0, 2.0, 401, 0.5);
    CHECK(tight.overlaps > loose.overlaps);
  }
  // Curves that do not overlap determine nothing.
  CHECK(std::isnan(
      fit_collapse({CollapseCurve{{1, 2}, {1, 2}, 2.0}, CollapseCurve{{5, 6}, {1, 2}, 3.0}}, 0, 1).exponent));
}

TEST_CASE("a synthetic ensemble gives back its planted crossovers, with bootstrap errors of the right size") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  // Out to t = 1e20, where the planted G_r/G0 - 1 < 2e-7 at every pressure: each run ends at its G0,
  // as a settled relaxation does, so tau* against the final value is tau* against G0.
  const auto t = log_grid(1e-2, 1e20, 20), g = log_grid(1e-8, 1e-1, 20);
  std::vector<ConditionData> conds;
  const double theta = 0.44;
  for (double p : {1e-2, 1e-3, 1e-4}) {
    ConditionData c;
    c.N = 256;
    c.pressure = p;
    const double tau1 = 2.0 / p;                   // G_r/G0 = 1 + (t/tau1)^-theta: tau* = tau1 e^(1/theta)
    const double g_soft = 0.5 * std::pow(p, 0.9);  // sigma/(G0 gamma) = 1 / (1 + (gamma/g_soft)^2)
    for (int k = 0; k < 40; ++k) {
      SampleData s;
      s.G0 = std::sqrt(p) * (1.0 + 0.1 * noise(rng));
      s.first_change = 0.8 * std::sqrt(p) / 256.0 * (1.0 + 0.2 * noise(rng));
      s.delta_z = std::sqrt(p);
      for (double tt : t) {
        s.relax.x.push_back(tt);
        s.relax.y.push_back(s.G0 * (1.0 + std::pow(tt / tau1, -theta)));
      }
      for (double gg : g) {
        s.qs.x.push_back(gg);
        s.qs.y.push_back(s.G0 / (1.0 + std::pow(gg / g_soft, 2)));
        s.qs_ncc.x.push_back(gg);
        s.qs_ncc.y.push_back(std::sqrt(p) * (gg / p) / std::sqrt(1.0 + gg / p));
      }
      s.qs_make = s.qs_break = s.qs_ncc;
      c.samples.push_back(s);
    }
    conds.push_back(c);
  }
  AnalysisOptions opt;
  opt.bootstrap = 100;
  const auto a = analyse_study(conds, opt);
  for (std::size_t k = 0; k < conds.size(); ++k) {
    const double p = conds[k].pressure;
    const auto& r = a.conditions[k];
    // <G_r>/<G0> = 1 + (t/tau1)^-theta exactly, since every packing shares the shape.
    CHECK(r.tau_star == doctest::Approx(2.0 / p * std::exp(1.0 / theta)).epsilon(2e-3));
    CHECK(r.tau_star_G0 == doctest::Approx(2.0 / p * std::exp(1.0 / theta)).epsilon(2e-3));
    CHECK(r.relaxed == 40);
    CHECK(r.rearranged == 0);
    CHECK(r.unsettled == 40);
    for (std::size_t d = 0; d < opt.deltas.size(); ++d) {
      const double D = opt.deltas[d];
      CHECK(r.gamma_dagger[d] == doctest::Approx(0.5 * std::pow(p, 0.9) * std::sqrt(D / (1.0 - D))).epsilon(2e-2));
      CHECK(r.gamma_dagger_median[d] ==
            doctest::Approx(0.5 * std::pow(p, 0.9) * std::sqrt(D / (1.0 - D))).epsilon(2e-2));
    }
    // Bootstrap standard error of G0 against sd / sqrt(n).
    std::vector<double> g0;
    for (const auto& s : conds[k].samples) g0.push_back(s.G0);
    const double se = std_dev(g0) / std::sqrt(40.0);
    CHECK(a.se[k].G0 == doctest::Approx(se).epsilon(0.3));
    CHECK(r.G0 == doctest::Approx(std::sqrt(p)).epsilon(5 * se / std::sqrt(p)));
  }
  auto find = [&](const std::string& name) {
    for (const auto& e : a.exponents)
      if (e.name == name) return e;
    FAIL("no exponent " << name);
    return Exponent{};
  };
  CHECK(find("G0 against p at the largest N").value == doctest::Approx(0.5).epsilon(0.05));
  CHECK(find("tau* against p at the largest N").value == doctest::Approx(1.0).epsilon(1e-3));
  // G_r/G0 = 1 + (t/tau1)^-theta: the decay beyond the plateau is the planted power law; R itself
  // is one only where it dominates the plateau, and its fit over R >= 2 comes out shallower.
  CHECK(find("(G_r - G0) / G0 against t / tau* (another observable)").value == doctest::Approx(theta).epsilon(0.05));
  const auto th = find("theta: R = G_r / G0 against s = t / tau* (the paper's)");
  CHECK(th.value < 0.95 * theta);
  CHECK(th.value > 0.5 * theta);
  CHECK(th.systematic > 0.0);
  CHECK(th.windows.find("R_min = 1.5, 2, 3") != std::string::npos);
  CHECK(find("softening strain gamma-dagger(0.1) against p, harmonic").value == doctest::Approx(0.9).epsilon(0.02));
  CHECK(find("median of the packings' gamma-dagger(0.1) against p, harmonic").value ==
        doctest::Approx(0.9).epsilon(0.02));
  CHECK(find("contact-change density collapse").value == doctest::Approx(0.5).epsilon(0.02));
  // Eq. 16: n_cc at gamma-dagger(0.1) against delta z = sqrt(p), the planted curves' own slope.
  {
    std::vector<double> dz, n;
    for (double p : {1e-2, 1e-3, 1e-4}) {
      const double gd = 0.5 * std::pow(p, 0.9) * std::sqrt(0.1 / 0.9);
      dz.push_back(std::sqrt(p));
      n.push_back(std::sqrt(p) * (gd / p) / std::sqrt(1.0 + gd / p));
    }
    const double slope = fit_power_law(dz, n).exponent;
    CHECK(slope == doctest::Approx(0.83).epsilon(0.02));  // not 1: the planted softening is p^0.9
    CHECK(find("contact changes at gamma-dagger against delta z").value == doctest::Approx(slope).epsilon(0.02));
    CHECK(find("contact changes at the packings' median gamma-dagger against delta z").value ==
          doctest::Approx(slope).epsilon(0.02));
  }
  // nu as a collapse exponent: sigma/(G0 gamma) depends on gamma / p^0.9 alone, and does so in
  // every onset window; the gamma-dagger fits agree at every Delta.
  const auto nc = find("onset collapse sigma/(G0 gamma) against gamma / p^nu, harmonic");
  CHECK(nc.value == doctest::Approx(0.9).epsilon(0.01));
  CHECK(nc.systematic < 0.01);
  CHECK(nc.windows.find("drops 0.01 ... 0.3") != std::string::npos);
  const auto nd = find("softening strain gamma-dagger(0.1) against p, harmonic");
  CHECK(nd.systematic < 0.01);
  CHECK(nd.windows == "Delta = 0.05, 0.1, 0.2");
  // lambda at three levels of tau*: the planted shape gives tau* ~ 1/p at each.
  const auto lam = find("tau* against p at the largest N");
  CHECK(lam.systematic < 1e-3);
  CHECK(lam.windows.find("Delta = 0.368, 0.2, 0.7") != std::string::npos);
  // Percentile intervals hold the standard error's worth of spread; the weighted fits exist
  // where the conditions' errors do and agree with the plain ones on clean data.
  for (const auto& e : a.exponents) {
    if (!std::isfinite(e.value) || !(e.se > 0.0)) continue;
    INFO(e.name);
    CHECK(e.ci_low <= e.ci_high);
    CHECK(e.ci_high - e.ci_low == doctest::Approx(2.0 * 1.96 * e.se).epsilon(0.6));
  }
  const auto mu = find("G0 against p at the largest N");
  CHECK(mu.weighted == doctest::Approx(mu.value).epsilon(0.02));
  CHECK(mu.weighted_se > 0.0);
  CHECK(std::isnan(nc.weighted));  // a collapse, not a power-law fit across conditions
  const auto a_p = find("first contact change against p");
  CHECK(a_p.value == doctest::Approx(0.5).epsilon(0.1));
  CHECK(a_p.se > 0.0);
  CHECK(a_p.replicates == 100);
  CHECK(std::isnan(find("first contact change against N").value));  // one N: not determined
}

TEST_CASE(
    "oscillation ensembles: means per (omega, gamma0) and the crossover G'' = G' of a Kelvin-Voigt-Maxwell model") {
  // G* = G0 + i omega eta + Maxwell: G' = G0 + G1 w^2 t^2 / (1 + w^2 t^2), G'' = eta w + G1 w t / (1 + w^2 t^2).
  auto model = [](double w, double G0, double eta) {
    const double G1 = 4.0, t = 10.0, x = w * t;
    return std::pair<double, double>{G0 + G1 * x * x / (1 + x * x), eta * w + G1 * x / (1 + x * x)};
  };
  std::vector<std::vector<jamrheo::analysis::OscillationPoint>> packings(2);
  for (int k = 0; k <= 60; ++k) {
    const double w = std::pow(10.0, -4.0 + 0.1 * k);
    for (int s = 0; s < 2; ++s) {
      const auto [gs, gl] = model(w, s ? 1.2 : 0.8, 0.5);
      packings[s].push_back({w, 1e-6, gs, gl});
      packings[s].push_back({w, 1e-3, 0.5 * gs, gl});
    }
  }
  packings[1].push_back({1e-5, 1e-6, std::nan(""), 1.0});  // a NaN point is skipped
  const auto a = jamrheo::analysis::average_oscillations({&packings[0], &packings[1]});
  REQUIRE(a.omega.size() == 2 * 61 + 1);
  CHECK(a.gamma0.front() == 1e-6);
  CHECK(a.omega.front() == 1e-5);
  CHECK(a.n.front() == 0);
  CHECK(a.n[1] == 2);
  const auto mean = model(a.omega[1], 1.0, 0.5);
  CHECK(a.G_storage[1] == doctest::Approx(mean.first).epsilon(1e-14));
  CHECK(a.G_loss[1] == doctest::Approx(mean.second).epsilon(1e-14));
  // The exact crossover of the mean model, by bisection in log omega.
  auto exact = [&](double scale, double from, double to) {
    double lo = std::log(from), hi = std::log(to);
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (lo + hi);
      const auto g = model(std::exp(m), 1.0, 0.5);
      (g.second < scale * g.first ? lo : hi) = m;
    }
    return std::exp(lo);
  };
  // G' = G'' once, near 10 per tau0; with G' halved first near 0.03 (it crosses back later).
  // Relative tolerances: the second crossover comes out 2.1e-3 from the exact one (measured),
  // which an absolute epsilon of 2e-3 at omega ~ 0.013 would not have tested.
  CHECK(a.omega_c.at(1e-6) == rel(exact(1.0, 1.0, 100.0), 2e-3));
  CHECK(a.omega_c.at(1e-3) == rel(exact(0.5, 1e-3, 0.1), 3e-3));
  CHECK(std::isnan(jamrheo::analysis::crossover_frequency({1.0, 2.0}, {1.0, 1.0}, {0.1, 0.2})));
}

TEST_CASE("Hertzian G0 and tau* scale with the contact stiffness k ~ p^(1/3)") {
  // Planted G0 = k (p/k)^(1/2) and tau* proportional to k/p, k = p^(1/3): in p, G0 ~ p^(2/3) and
  // tau* ~ p^(-2/3), neither of them the exponent itself.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto t = log_grid(1e-2, 1e20, 20);  // out to where every run has reached its G0
  std::vector<ConditionData> conds;
  for (double p : {1e-2, 1e-3, 1e-4}) {
    ConditionData c;
    c.N = 1024;
    c.pressure = p;
    c.alpha = 2.5;
    const double k = std::cbrt(p), tau1 = 2.0 * k / p;
    for (int i = 0; i < 20; ++i) {
      SampleData s;
      s.G0 = k * std::sqrt(p / k) * (1.0 + 0.05 * noise(rng));
      for (double tt : t) {
        s.relax.x.push_back(tt);
        s.relax.y.push_back(s.G0 * (1.0 + std::pow(tt / tau1, -0.44)));
      }
      c.samples.push_back(s);
    }
    conds.push_back(c);
  }
  AnalysisOptions opt;
  opt.bootstrap = 0;
  const auto a = analyse_study(conds, opt);
  auto find = [&](const std::string& name) {
    for (const auto& e : a.exponents)
      if (e.name == name) return e.value;
    FAIL("no exponent " << name);
    return 0.0;
  };
  CHECK(find("G0 / k against p / k, alpha = 2.50") == doctest::Approx(0.5).epsilon(0.03));
  CHECK(find("tau* against k / p, alpha = 2.50") == doctest::Approx(1.0).epsilon(1e-3));
}

TEST_CASE("the n_cc collapse leaves out strains where the mean counts less than a change per packing") {
  // Each packing's contact changes arrive as a Poisson process in strain with the planted
  // density n_cc = sqrt(p) (gamma/p) / sqrt(1 + gamma/p) per disk, so that its n_cc is an
  // integer count over N; one packing in ten also has a marginal contact that changes at the
  // first strain, whatever the pressure. At small strains the ensemble mean is those few
  // packings' single changes, far above the planted curve in log.
  std::mt19937_64 rng(11);
  std::bernoulli_distribution marginal(0.1);
  const auto g = log_grid(1e-8, 1e-2, 20);
  std::vector<ConditionData> conds;
  for (const int N : {256, 1024})
    for (double p : {1e-2, 1e-3, 1e-4}) {
      ConditionData c;
      c.N = N;
      c.pressure = p;
      auto density = [p](double gg) { return std::sqrt(p) * (gg / p) / std::sqrt(1.0 + gg / p); };
      for (int k = 0; k < 40; ++k) {
        SampleData s;
        s.G0 = std::sqrt(p);
        std::int64_t count = marginal(rng) ? 1 : 0;
        double before = 0.0;
        for (double gg : g) {
          std::poisson_distribution<std::int64_t> more(N * (density(gg) - before));
          count += more(rng);
          before = density(gg);
          s.qs.x.push_back(gg);
          s.qs.y.push_back(s.G0);
          s.qs_ncc.x.push_back(gg);
          s.qs_ncc.y.push_back(static_cast<double>(count) / N);
        }
        s.qs_make = s.qs_break = s.qs_ncc;
        c.samples.push_back(s);
      }
      conds.push_back(c);
    }
  auto tau = [&](double least) {
    AnalysisOptions opt;
    opt.bootstrap = 0;
    opt.ncc_min_changes = least;
    for (const auto& e : analyse_study(conds, opt).exponents)
      if (e.name == "contact-change density collapse") return e;
    FAIL("no n_cc collapse");
    return Exponent{};
  };
  const auto windowed = tau(1.0);
  CHECK(std::abs(windowed.value - 0.5) < 0.05);
  CHECK(windowed.systematic < 0.05);
  CHECK(windowed.windows == "n_cc N >= 0.5, 1, 2");
  // Every strain, the single changes too: the fit follows them.
  const auto all = tau(0.0);
  CHECK(std::abs(all.value - 0.5) > 0.1);
  CHECK(all.windows.empty());
}

TEST_CASE("creep ensembles: the mean compliance and the fraction of runs that arrested") {
  using jamrheo::analysis::SampleData;
  jamrheo::analysis::ConditionData c;
  c.N = 16;
  c.pressure = 1e-2;
  // Three packings: J G0 = a (1 - exp(-t / 10)); two arrest, one still creeping at the end.
  for (const double a : {0.9, 1.1, 1.3}) {
    SampleData s;
    s.G0 = 0.1;
    for (int k = 0; k <= 60; ++k) {
      const double t = std::pow(10.0, -2.0 + 0.1 * k);
      s.creep.x.push_back(t);
      s.creep.y.push_back(a * -std::expm1(-t / 10.0));
    }
    s.creep_t = 1e4;
    s.creep_gamma = 1e-4 * a;
    s.creep_rate = a == 1.3 ? 1e-6 : 1e-16;
    s.creep_complete = true;
    c.samples.push_back(s);
  }
  CHECK(jamrheo::analysis::creep_arrested(c.samples[0]));
  CHECK(!jamrheo::analysis::creep_arrested(c.samples[2]));
  SampleData cut = c.samples[0];
  cut.creep_complete = false;  // an interrupted run has not arrested, however slow it was
  CHECK(!jamrheo::analysis::creep_arrested(cut));
  jamrheo::analysis::AnalysisOptions opt;
  opt.bins_per_decade = 10;
  const auto r = jamrheo::analysis::analyse_condition(c, {0, 1, 2}, opt);
  REQUIRE(r.creep.x.size() == 61);
  CHECK(r.creep.mean.back() == doctest::Approx(1.1 * -std::expm1(-1e4 / 10.0)).epsilon(1e-12));
  CHECK(r.creep.n.back() == 3);
  CHECK(r.creep_arrested == doctest::Approx(2.0 / 3.0));
  const auto none = jamrheo::analysis::analyse_condition(jamrheo::analysis::ConditionData{}, {}, opt);
  CHECK(std::isnan(none.creep_arrested));
}

TEST_CASE("tau* is taken against the final value of the same packings, without those that rearranged") {
  // Ten packings relax as G_r = G0 (1 + (t / tau1)^-theta) and settle at their G0; two of them
  // rearrange late and settle 20 % above it. The paper's tau* (final value of the same packings,
  // the linear-response ensemble) is the planted one; kept in, the two raise the final value and
  // move tau*; against the mean G0 of all ten packings (the one normalisation that ignores which
  // packings relaxed) the crossing moves again.
  const auto t = log_grid(1e-2, 1e20, 20);
  const double theta = 0.44, tau1 = 100.0;
  ConditionData c;
  c.N = 256;
  c.pressure = 1e-3;
  for (int k = 0; k < 12; ++k) {
    SampleData s;
    s.G0 = 0.03 * (1.0 + 0.02 * k);
    if (k < 10) {  // the last two are prepared but not relaxed
      s.relax_settled = true;
      for (double tt : t) {
        s.relax.x.push_back(tt);
        const double bump = (k >= 8 && tt > 1e6) ? 1.2 : 1.0;
        s.relax.y.push_back(s.G0 * bump * (1.0 + std::pow(tt / tau1, -theta)));
      }
    }
    c.samples.push_back(s);
  }
  AnalysisOptions opt;
  std::vector<std::size_t> idx(c.samples.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  const auto r = jamrheo::analysis::analyse_condition(c, idx, opt);
  CHECK(r.relaxed == 10);
  CHECK(r.rearranged == 2);
  CHECK(r.unsettled == 0);
  double g0 = 0.0;
  for (int k = 0; k < 8; ++k) g0 += c.samples[static_cast<std::size_t>(k)].G0 / 8.0;
  CHECK(r.G0_relaxed == doctest::Approx(g0).epsilon(1e-12));
  CHECK(r.G_r_final == doctest::Approx(g0).epsilon(1e-6));
  const double planted = tau1 * std::exp(std::log(1.0 / opt.delta_tau) / theta);
  CHECK(r.tau_star == doctest::Approx(planted).epsilon(2e-3));
  CHECK(r.tau_star_G0 == doctest::Approx(planted).epsilon(2e-3));
  // With the two kept in, the final value is (8 + 2 x 1.2) / 10 of the G0 scale: tau* moves earlier.
  CHECK(r.tau_star_all < 0.9 * planted);
  // A tighter tolerance than their 20 % still counts them; a looser one takes them as linear.
  opt.rearranged_tol = 0.5;
  CHECK(jamrheo::analysis::analyse_condition(c, idx, opt).rearranged == 0);
}

TEST_CASE("tau* at the smallest further amplitude: over every packing, and over those that did not rearrange") {
  // The primary amplitude rearranges four packings of ten (settled 30 % below their G0); of the
  // two smaller amplitudes, 1e-6 leaves every packing linear with tau1 = 100 and 1e-7 rearranges
  // one of them and has tau1 = 200. The smallest amplitude is taken: the planted tau* of
  // tau1 = 200 over the nine intact packings, and a moved one with the tenth kept in.
  const auto t = log_grid(1e-2, 1e20, 20);
  const double theta = 0.44;
  auto curve = [&](double G0, double tau1, double late) {
    Curve cv;
    for (double tt : t) {
      cv.x.push_back(tt);
      cv.y.push_back(G0 * (tt > 1e6 ? late : 1.0) * (1.0 + std::pow(tt / tau1, -theta)));
    }
    return cv;
  };
  ConditionData c;
  c.N = 256;
  c.pressure = 1e-3;
  for (int k = 0; k < 10; ++k) {
    SampleData s;
    s.G0 = 0.03 * (1.0 + 0.02 * k);
    s.relax_settled = true;
    s.relax = curve(s.G0, 50.0, k < 4 ? 0.7 : 1.0);
    s.relax_amplitudes[1e-6] = {curve(s.G0, 100.0, 1.0), true};
    s.relax_amplitudes[1e-7] = {curve(s.G0, 200.0, k == 0 ? 0.5 : 1.0), true};
    c.samples.push_back(s);
  }
  AnalysisOptions opt;
  std::vector<std::size_t> idx(c.samples.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  const auto r = jamrheo::analysis::analyse_condition(c, idx, opt);
  CHECK(r.rearranged == 4);
  CHECK(r.gamma0_small == 1e-7);
  CHECK(r.relaxed_small == 10);
  CHECK(r.rearranged_small == 1);
  auto planted = [&](double tau1) { return tau1 * std::exp(std::log(1.0 / opt.delta_tau) / theta); };
  CHECK(r.tau_star == doctest::Approx(planted(50.0)).epsilon(2e-3));
  CHECK(r.tau_star_small_intact == doctest::Approx(planted(200.0)).epsilon(2e-3));
  // Kept in, the one that rearranged lowers the final value: tau* moves later.
  CHECK(r.tau_star_small > 1.1 * planted(200.0));
  // Without further amplitudes both are NaN.
  for (auto& s : c.samples) s.relax_amplitudes.clear();
  const auto none = jamrheo::analysis::analyse_condition(c, idx, opt);
  CHECK(std::isnan(none.tau_star_small));
  CHECK(std::isnan(none.tau_star_small_intact));
  CHECK(none.relaxed_small == 0);
}

namespace {
/// Planted master curve R(s) = max(1, (s / s1)^-theta) at N = 256, p = 1e-2, 1e-3, 1e-4, with
/// tau* = 1/p; at p = bump_p the mean is multiplied by 60 beyond 30 tau* (one packing's plastic
/// event late in its relaxation).
void planted_master_curve(double theta, double s1, double bump_p, std::vector<ConditionData>& conds,
                          std::vector<jamrheo::analysis::ConditionResult>& res) {
  for (double p : {1e-2, 1e-3, 1e-4}) {
    ConditionData c;
    c.N = 256;
    c.pressure = p;
    jamrheo::analysis::ConditionResult r;
    r.G0 = r.G0_relaxed = std::sqrt(p);
    r.tau_star = 1.0 / p;
    r.gamma_dagger.assign(AnalysisOptions{}.deltas.size(), std::nan(""));
    r.gamma_dagger_median = r.gamma_dagger;
    for (int k = 0; k <= 120; ++k) {
      const double t = std::pow(10.0, -2.0 + 0.1 * k);
      const double bump = (p == bump_p && t > 30.0 * r.tau_star) ? 60.0 : 1.0;
      r.relax.x.push_back(t);
      r.relax.mean.push_back(r.G0 * bump * std::max(1.0, std::pow(t / r.tau_star / s1, -theta)));
    }
    conds.push_back(c);
    res.push_back(r);
  }
}
}  // namespace

TEST_CASE("theta as the paper defines it: R = G_r / G0 ~ s^-theta over the power-law window of the master curve") {
  // The fit over R >= R_min gives theta back exactly, for any window inside the power law, so
  // the spread over windows vanishes.
  const double theta = 0.44;
  std::vector<ConditionData> conds;
  std::vector<jamrheo::analysis::ConditionResult> res;
  planted_master_curve(theta, 0.3, 0.0, conds, res);
  CHECK(jamrheo::analysis::theta_of_master_curve(conds, res, 10.0, 2.0) == doctest::Approx(theta).epsilon(1e-10));
  CHECK(jamrheo::analysis::theta_of_master_curve(conds, res, 30.0, 3.0) == doctest::Approx(theta).epsilon(1e-10));
  // A window beyond the power law holds no points: not determined.
  CHECK(std::isnan(jamrheo::analysis::theta_of_master_curve(conds, res, 10.0, 1e6)));
  const auto ex = jamrheo::analysis::exponents(conds, res, AnalysisOptions{});
  const auto it = std::find_if(ex.begin(), ex.end(), [](const Exponent& e) { return e.name.rfind("theta:", 0) == 0; });
  REQUIRE(it != ex.end());
  CHECK(it->value == doctest::Approx(theta).epsilon(1e-10));
  CHECK(it->systematic == doctest::Approx(0.0).epsilon(1e-9));
}

TEST_CASE("theta as the paper defines it leaves out a mean that rises above R_min after its initial decay") {
  // One condition's mean jumps to 60 G0 late (as measured in paper-medium at N = 512,
  // p = 3.2e-4): the short-time power law is still the planted one.
  const double theta = 0.44;
  std::vector<ConditionData> conds;
  std::vector<jamrheo::analysis::ConditionResult> res;
  planted_master_curve(theta, 0.3, 1e-3, conds, res);
  CHECK(jamrheo::analysis::theta_of_master_curve(conds, res, 10.0, 2.0) == doctest::Approx(theta).epsilon(1e-10));
}

TEST_CASE("Eq. 17: the start-up stress of linear response from the relaxation modulus") {
  // G_r / G0 = 1 + A exp(-t / tau1): (1/t) int_0^t G_r = G0 (1 + A tau1 (1 - exp(-t / tau1)) / t).
  const double G0 = 0.05, A = 3.0, tau1 = 40.0;
  std::vector<double> tr, Gr, t;
  for (int k = 0; k <= 200; ++k) {
    tr.push_back(std::pow(10.0, -2.0 + 0.05 * k));
    Gr.push_back(G0 * (1.0 + A * std::exp(-tr.back() / tau1)));
  }
  for (double tq : {1e-3, 0.5, 3.0, 40.0, 700.0, 1e6, 1e9}) t.push_back(tq);
  const auto s = jamrheo::analysis::startup_from_relaxation(tr, Gr, t);
  for (std::size_t q = 0; q < t.size(); ++q) {
    CAPTURE(t[q]);
    const double want = G0 * (1.0 + A * tau1 * -std::expm1(-t[q] / tau1) / t[q]);
    CHECK(s[q] == doctest::Approx(want).epsilon(2e-3));
  }
  // In an analysed condition: start-ups that follow Eq. 17 deviate by the quadrature error only;
  // a kick C / t on top of them is found and taken out; a rate 10 % stiffer shows 10 %.
  ConditionData c;
  c.N = 64;
  c.pressure = 1e-3;
  auto build = [&](double kick, double stiff) {
    c.samples.clear();
    for (int k = 0; k < 3; ++k) {
      SampleData d;
      d.G0 = G0;
      d.relax.x = tr;
      d.relax.y = Gr;
      for (int q = 0; q <= 100; ++q) {
        const double g = std::pow(10.0, -8.0 + 0.07 * q);
        d.qs.x.push_back(g);
        d.qs.y.push_back(G0 / (1.0 + std::pow(g / 1e-3, 2)));
      }
      d.qs_ncc = d.qs_make = d.qs_break = d.qs;
      for (const double rate : {1e-6, 1e-7}) {
        const double f = rate == 1e-6 ? stiff : 1.0;
        std::vector<double> ts;
        for (int q = 0; q <= 60; ++q) ts.push_back(std::pow(10.0, 0.1 * q));
        d.startup_t[rate].x = ts;
        for (double tq : ts)
          d.startup_t[rate].y.push_back(f * G0 * (1.0 + A * tau1 * -std::expm1(-tq / tau1) / tq) + kick / tq);
        d.startup[rate] = d.startup_t[rate];
      }
      c.samples.push_back(d);
    }
    return jamrheo::analysis::analyse_condition(c, {0, 1, 2}, AnalysisOptions{});
  };
  const auto r = build(0.0, 1.0);
  REQUIRE(r.eq17_deviation.count(1e-6) == 1);
  CHECK(std::abs(r.eq17_kick) < 1e-3);
  CHECK(r.eq17_deviation.at(1e-6) < 3e-3);
  CHECK(r.eq17_deviation.at(1e-7) < 3e-3);
  const auto rk = build(-0.6, 1.0);
  CHECK(rk.eq17_kick == doctest::Approx(-0.6).epsilon(0.01));
  CHECK(rk.eq17_deviation.at(1e-6) < 3e-3);
  CHECK(rk.eq17_deviation.at(1e-7) < 3e-3);
  const auto rs = build(-0.6, 1.1);
  CHECK(rs.eq17_deviation.at(1e-6) > 0.05);
  CHECK(rs.eq17_deviation.at(1e-7) < 3e-3);
}

TEST_CASE("gamma* per rate and the closing rate gamma-dot-dagger, of the mean curve and at the median gamma-dagger") {
  // Planted: sigma/(G0 gamma) = 1 + 0.1 gamma*/gamma in start-up, gamma* = 2e4 gamma-dot (linear
  // in the rate, so the interpolation in log rate is exact); quasistatic sigma/(G0 gamma) =
  // 1 / (1 + (gamma / g)^2), so each packing's own gamma-dagger(0.1) is g / 3. Four packings
  // soften at g = 1e-3, one (a plastic event early on) at g = 1e-5: the mean curve's gamma-dagger
  // is set by that one packing, the median by the other four.
  const double G0 = 0.05, slope = 2e4, g_soft = 1e-3, g_early = 1e-5;
  const std::vector<double> rates = {1e-10, 1e-9, 1e-8, 1e-7, 1e-6};
  ConditionData c;
  c.N = 64;
  c.pressure = 1e-3;
  for (int k = 0; k < 5; ++k) {
    SampleData d;
    d.G0 = G0;
    const double g = k == 2 ? g_early : g_soft;
    for (double x : log_grid(1e-9, 1e-1, 20)) {
      d.qs.x.push_back(x);
      d.qs.y.push_back(G0 / (1.0 + (x / g) * (x / g)));
    }
    d.qs_ncc = d.qs_make = d.qs_break = d.qs;
    for (double rate : rates) {
      Curve s;
      for (double x : log_grid(1e-9, 1e-1, 20)) {
        s.x.push_back(x);
        s.y.push_back(G0 * (1.0 + 0.1 * slope * rate / x));
      }
      d.startup[rate] = s;
    }
    c.samples.push_back(d);
  }
  const AnalysisOptions opt;
  const std::size_t ref = reference_delta(opt);
  REQUIRE(opt.deltas[ref] == 0.1);
  auto r = analyse_condition(c, {0, 1, 2, 3, 4}, opt);
  for (double rate : rates) {
    CAPTURE(rate);
    CHECK(r.gamma_star.at(rate) == rel(slope * rate, 1e-3));
  }
  // The median: g_soft / 3, reached by gamma* at 1.667e-8 (to the accuracy of the gamma* found).
  CHECK(r.gamma_dagger_median[ref] == rel(g_soft / 3.0, 5e-3));
  CHECK(r.gamma_dot_dagger_median == rel(r.gamma_dagger_median[ref] / slope, 1e-3));
  CHECK(r.gamma_dot_dagger_median == rel(g_soft / 3.0 / slope, 5e-3));
  // The mean curve: (4 / (1 + (x/g_soft)^2) + 1 / (1 + (x/g_early)^2)) / 5 = 0.9, by bisection in log x.
  auto mean_ratio = [&](double x) {
    return (4.0 / (1.0 + std::pow(x / g_soft, 2)) + 1.0 / (1.0 + std::pow(x / g_early, 2))) / 5.0;
  };
  double lo = 1e-7, hi = 1e-3;
  for (int it = 0; it < 200; ++it) {
    const double mid = std::sqrt(lo * hi);
    (mean_ratio(mid) / mean_ratio(1e-9) > 0.9 ? lo : hi) = mid;
  }
  const double gd_mean = std::sqrt(lo * hi);
  REQUIRE(gd_mean < 0.1 * g_soft / 3.0);  // the planted curves themselves: the early packing sets it
  // The mean curve is sampled at 20 points a decade, where the crossing is interpolated.
  CHECK(r.gamma_dagger[ref] == rel(gd_mean, 2e-2));
  CHECK(r.gamma_dot_dagger == rel(r.gamma_dagger[ref] / slope, 1e-3));
  CHECK(r.gamma_dot_dagger < 0.1 * r.gamma_dot_dagger_median);
  // No relaxation, no tau*: the estimate gamma-dagger / tau* is not determined.
  CHECK(std::isnan(r.gamma_dot_dagger_est));
  // Rates whose gamma* all lie above gamma-dagger do not bracket the closing rate.
  for (auto& d : c.samples) {
    d.startup.erase(1e-10);
    d.startup.erase(1e-9);
    d.startup.erase(1e-8);
  }
  r = analyse_condition(c, {0, 1, 2, 3, 4}, opt);
  CHECK(std::isnan(r.gamma_dot_dagger));
  CHECK(std::isnan(r.gamma_dot_dagger_median));
}
