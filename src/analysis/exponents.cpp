#include "jamrheo/analysis/study_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "jamrheo/analysis/collapse.hpp"
#include "study_internal.hpp"

namespace jamrheo::analysis {
using detail::fmt_g;
using detail::harmonic;
using detail::kNaN;

std::vector<Exponent> exponents(const std::vector<ConditionData>& conds, const std::vector<ConditionResult>& res,
                                const AnalysisOptions& opt, const std::vector<ConditionResult>* se, bool windows) {
  std::vector<Exponent> out;
  std::int64_t n_max = 0;
  std::set<std::int64_t> Ns;
  std::set<double> alphas;
  for (const auto& c : conds) {
    alphas.insert(c.alpha);
    if (harmonic(c)) {
      n_max = std::max(n_max, c.N);
      Ns.insert(c.N);
    }
  }
  // Packings behind the exponents: all, those relaxed, sheared quasistatically, started up.
  std::size_t n_all = 0, n_relaxed = 0, n_qs = 0, n_startup = 0;
  for (std::size_t k = 0; k < conds.size(); ++k) {
    n_all += conds[k].samples.size();
    n_relaxed += res[k].relaxed;
    for (const auto& smp : conds[k].samples) {
      n_qs += smp.qs.x.empty() ? 0 : 1;
      n_startup += smp.startup.empty() ? 0 : 1;
    }
  }
  auto nu_id = [](double alpha) {
    return alpha == 2.0 ? std::string("nu_harmonic") : alpha == 2.5 ? std::string("nu_hertz") : "nu_alpha_" + fmt_g(alpha);
  };
  // Harmonic curves grouped by N: x = p N^2.
  // Only the conditions with x in [collapse_x_min, collapse_x_max] and p < p_below enter.
  auto by_N = [&](auto value, double w_power, double p_below = std::numeric_limits<double>::infinity()) {
    std::vector<CollapseCurve> curves;
    for (std::int64_t N : Ns) {
      CollapseCurve cc;
      cc.w = std::pow(static_cast<double>(N), w_power);
      for (std::size_t k = 0; k < conds.size(); ++k) {
        const double x = conds[k].pressure * static_cast<double>(N * N);
        if (harmonic(conds[k]) && conds[k].N == N && x >= opt.collapse_x_min && x <= opt.collapse_x_max &&
            conds[k].pressure < p_below) {
          cc.x.push_back(x);
          cc.y.push_back(value(res[k]));
        }
      }
      curves.push_back(cc);
    }
    return curves;
  };
  // The conditions of one alpha at its largest N: pressures, values and (with se) their errors.
  struct Series {
    std::vector<double> p, y, sy;
  };
  auto largest_N = [&](double alpha) {
    std::int64_t nm = 0;
    for (const auto& c : conds)
      if (c.alpha == alpha) nm = std::max(nm, c.N);
    return nm;
  };
  auto at_largest_N = [&](auto value, double alpha) {
    Series s;
    const std::int64_t nm = largest_N(alpha);
    for (std::size_t k = 0; k < conds.size(); ++k)
      if (conds[k].alpha == alpha && conds[k].N == nm) {
        s.p.push_back(conds[k].pressure);
        s.y.push_back(value(res[k]));
        s.sy.push_back(se ? value((*se)[k]) : kNaN);
      }
    return s;
  };
  auto add = [&](std::string name, std::string symbol, double v, std::string method, std::string paper) {
    Exponent e;
    e.name = std::move(name);
    e.symbol = std::move(symbol);
    e.value = v;
    e.method = std::move(method);
    e.paper = std::move(paper);
    out.push_back(e);
  };
  // A power-law fit y ~ p^(sign e) across the conditions of a series, and weighted where the
  // errors are known.
  auto power = [&](std::string name, std::string symbol, const Series& s, double sign, std::string method,
                   std::string paper) {
    add(std::move(name), std::move(symbol), sign * fit_power_law(s.p, s.y).exponent, std::move(method),
        std::move(paper));
    if (se) out.back().weighted = sign * fit_power_law(s.p, s.y, s.sy).exponent;
  };
  // The stable id of the exponent just added, whether it is the paper's estimator, and the
  // packings behind it.
  auto tag = [&](std::string id, bool primary, std::size_t packings) {
    out.back().id = std::move(id);
    out.back().primary = primary;
    out.back().n_packings = packings;
  };
  // Half the spread of the finite values (NaN: none).
  auto spread = [](const std::vector<double>& v) {
    double lo = kNaN, hi = kNaN;
    for (const double x : v)
      if (std::isfinite(x)) {
        lo = std::isfinite(lo) ? std::min(lo, x) : x;
        hi = std::isfinite(hi) ? std::max(hi, x) : x;
      }
    return 0.5 * (hi - lo);
  };
  auto list = [](const std::vector<double>& v) {
    std::string t;
    for (const double x : v) t += (t.empty() ? "" : ", ") + fmt_g(x, 3);
    return t;
  };
  auto suffix = [](double alpha) {
    return alpha == 2.0 ? std::string(", harmonic") : ", alpha = " + std::to_string(alpha).substr(0, 4);
  };
  auto nu_paper = [](double alpha) {
    return alpha == 2.0 ? std::string("0.87 ... 1.06")
                        : (alpha == 2.5 ? std::string("0.63 ... 0.74 (theory 2/3)") : std::string("1 / (alpha - 1)"));
  };

  const auto mu_c = fit_collapse(by_N([](const ConditionResult& r) { return r.G0; }, 2.0), 0.0, 1.5);
  add("G0 finite-size collapse", "mu", mu_c.exponent, "G0 N^(2 mu) against p N^2, harmonic", "1/2");
  tag("mu", true, n_all);
  power("G0 against p at the largest N", "mu", at_largest_N([](const ConditionResult& r) { return r.G0; }, 2.0), 1.0,
        "power-law fit G0 ~ p^mu, harmonic, N = " + std::to_string(n_max), "1/2 (large pN^2)");
  tag("mu_largest_N", false, n_all);

  // tau* at the level Delta of the analysis, and at the alternative levels for the spread.
  std::vector<double> tau_deltas{opt.delta_tau};
  tau_deltas.insert(tau_deltas.end(), opt.delta_tau_alternatives.begin(), opt.delta_tau_alternatives.end());
  auto tau_at = [](std::size_t j) {
    return [j](const ConditionResult& r) {
      return j == 0 ? r.tau_star : (j - 1 < r.tau_star_alt.size() ? r.tau_star_alt[j - 1] : kNaN);
    };
  };
  const std::string tau_windows = "<G_r>(tau*) = (1 + Delta) <G_r(end)> with Delta = " + list(tau_deltas);
  const std::string x_window =
      std::isfinite(opt.collapse_x_max) || opt.collapse_x_min > 0
          ? fmt_g(opt.collapse_x_min) + " <= p N^2 <= " + fmt_g(opt.collapse_x_max)
          : "every p N^2 of the study";
  const auto lam_c = fit_collapse(by_N(tau_at(0), -2.0), 0.0, 3.0);
  add("tau* finite-size collapse (the paper's: <G_r>(tau*) = (1 + 1/e) times its final value)", "lambda",
      lam_c.exponent,
      "tau* / N^(2 lambda) against x = p N^2, harmonic, " + x_window +
          "; <G_r> and its final value over the same relaxed packings, those that rearranged left out; collapse "
          "residual " +
          fmt_g(lam_c.residual, 3),
      "1.13 (theory 1)");
  tag("lambda", true, n_relaxed);
  if (windows && tau_deltas.size() > 1) {
    std::vector<double> v;
    for (std::size_t j = 0; j < tau_deltas.size(); ++j)
      v.push_back(fit_collapse(by_N(tau_at(j), -2.0), 0.0, 3.0).exponent);
    out.back().systematic = std::isfinite(lam_c.exponent) ? spread(v) : kNaN;
    out.back().windows = tau_windows;
  }
  power("tau* against p at the largest N", "lambda", at_largest_N(tau_at(0), 2.0), -1.0,
        "power-law fit tau* ~ p^-lambda, harmonic, N = " + std::to_string(n_max), "1.13");
  tag("lambda_largest_N", false, n_relaxed);
  if (windows && tau_deltas.size() > 1) {
    std::vector<double> v;
    for (std::size_t j = 0; j < tau_deltas.size(); ++j) {
      const auto s = at_largest_N(tau_at(j), 2.0);
      v.push_back(-fit_power_law(s.p, s.y).exponent);
    }
    out.back().systematic = std::isfinite(out.back().value) ? spread(v) : kNaN;
    out.back().windows = tau_windows;
  }

  // Secondary estimators of lambda, each another choice the paper does not make.
  {
    const auto v = fit_collapse(by_N(tau_at(0), -2.0, 0.99e-2), 0.0, 3.0);
    add("tau* finite-size collapse without p = 1e-2", "lambda", v.exponent,
        "as lambda, the conditions at p >= 1e-2 left out; residual " + fmt_g(v.residual, 3), "1.13");
    tag("lambda_without_p1e-2", false, n_relaxed);
    const auto g = fit_collapse(by_N([](const ConditionResult& r) { return r.tau_star_G0; }, -2.0), 0.0, 3.0);
    add("tau* against the mean G0 of the relaxed packings, collapse", "lambda", g.exponent,
        "<G_r>(tau*) = (1 + 1/e) <G0> of the same packings (not the final value); residual " + fmt_g(g.residual, 3),
        "1.13");
    tag("lambda_tau_G0", false, n_relaxed);
    const auto i = fit_collapse(by_N([](const ConditionResult& r) { return r.tau_star_all; }, -2.0), 0.0, 3.0);
    add("tau* with the packings that rearranged kept in, collapse", "lambda", i.exponent,
        "the paper's tau* over every relaxed packing, those whose final G_r is more than rearranged_tol from their G0 "
        "(out of linear response) included; residual " +
            fmt_g(i.residual, 3),
        "1.13");
    tag("lambda_with_rearranged", false, n_relaxed);
    // The smallest further amplitude, where (unlike the first at the largest N and lowest p) the
    // relaxation stays in linear response: every packing relaxed at it, none left out.
    double g_small = kNaN;
    std::size_t n_small = 0, re_small = 0;
    for (const auto& r : res) {
      if (std::isfinite(r.gamma0_small))
        g_small = std::isfinite(g_small) ? std::min(g_small, r.gamma0_small) : r.gamma0_small;
      n_small += r.relaxed_small;
      re_small += r.rearranged_small;
    }
    if (std::isfinite(g_small)) {
      const auto a = fit_collapse(by_N([](const ConditionResult& r) { return r.tau_star_small; }, -2.0), 0.0, 3.0);
      add("tau* at the smallest strain amplitude, every packing, collapse", "lambda", a.exponent,
          "tau* as the paper defines it, from the relaxations at gamma0 = " + fmt_g(g_small, 3) +
              " (not the paper's amplitude), over every packing relaxed at it (" + std::to_string(re_small) + " of " +
              std::to_string(n_small) + " rearranged, kept in); residual " + fmt_g(a.residual, 3),
          "1.13");
      tag("lambda_smallest_amplitude", false, n_small);
      const auto b =
          fit_collapse(by_N([](const ConditionResult& r) { return r.tau_star_small_intact; }, -2.0), 0.0, 3.0);
      add("tau* at the smallest strain amplitude, collapse", "lambda", b.exponent,
          "as lambda (those that rearranged left out: " + std::to_string(re_small) + " of " + std::to_string(n_small) +
              "), from the relaxations at gamma0 = " + fmt_g(g_small, 3) + " (not the paper's amplitude); residual " +
              fmt_g(b.residual, 3),
          "1.13");
      tag("lambda_smallest_amplitude_intact", false, n_small - re_small);
    }
  }

  // Other contact laws: the paper's scaling in terms of the typical contact stiffness
  // k = k0 p^((alpha - 2) / (alpha - 1)) (k0 = 1), G0 / k ~ (p / k)^mu and tau* ~ (k / p)^lambda
  // tau0. With p / k = p^(1 / (alpha - 1)) both are power laws in p, whose exponents times
  // (alpha - 1) are mu and -lambda.
  for (double alpha : alphas) {
    if (alpha == 2.0) continue;
    const double r = (alpha - 2.0) / (alpha - 1.0);
    auto over_k = [r](Series s) {
      for (std::size_t i = 0; i < s.p.size(); ++i) {
        const double k = std::pow(s.p[i], r);
        s.y[i] /= k;
        s.sy[i] /= k;
      }
      return s;
    };
    const std::string nmax = std::to_string(largest_N(alpha));
    power("G0 / k against p / k" + suffix(alpha), "mu",
          over_k(at_largest_N([](const ConditionResult& c) { return c.G0; }, alpha)), alpha - 1.0,
          "power-law fit G0/k ~ (p/k)^mu with k = p^((alpha-2)/(alpha-1)), N = " + nmax, "1/2");
    tag("mu_alpha_" + fmt_g(alpha), false, n_all);
    power("tau* against k / p" + suffix(alpha), "lambda", at_largest_N(tau_at(0), alpha), -(alpha - 1.0),
          "power-law fit tau* ~ (k/p)^lambda with k = p^((alpha-2)/(alpha-1)), N = " + nmax, "1.13 (theory 1)");
    tag("lambda_alpha_" + fmt_g(alpha), false, n_relaxed);
  }

  // Master curve G_r / G0 against t / tau*, short-time power law: theta as the paper defines it,
  // with the spread over fit windows around the chosen one.
  {
    const double theta = theta_of_master_curve(conds, res, opt.theta_t_min, opt.theta_R_min);
    char m[160];
    std::snprintf(m, sizeof m,
                  "power-law fit of R = G_r/G0 against s = t/tau* where t >= %g tau0 and R >= %g, harmonic",
                  opt.theta_t_min, opt.theta_R_min);
    add("theta: R = G_r / G0 against s = t / tau* (the paper's)", "theta", theta, m, "0.44 (= mu / lambda)");
    tag("theta_fit", true, n_relaxed);
    if (windows) {
      std::vector<double> v{theta};
      for (const double tm : {opt.theta_t_min, 3.0 * opt.theta_t_min})
        for (const double rm : {0.75 * opt.theta_R_min, opt.theta_R_min, 1.5 * opt.theta_R_min})
          v.push_back(theta_of_master_curve(conds, res, tm, rm));
      out.back().systematic = std::isfinite(theta) ? spread(v) : kNaN;
      std::snprintf(m, sizeof m, "t_min = %g, %g tau0 x R_min = %g, %g, %g", opt.theta_t_min, 3.0 * opt.theta_t_min,
                    0.75 * opt.theta_R_min, opt.theta_R_min, 1.5 * opt.theta_R_min);
      out.back().windows = m;
    }
  }
  {
    std::vector<double> s, R;
    for (std::size_t k = 0; k < conds.size(); ++k) {
      if (!harmonic(conds[k]) || !std::isfinite(res[k].tau_star)) continue;
      const auto& a = res[k].relax;
      for (std::size_t i = 0; i < a.x.size(); ++i) {
        const double si = a.x[i] / res[k].tau_star;
        if (a.x[i] >= opt.theta_t_min && si <= opt.theta_s_max) {
          s.push_back(si);
          R.push_back(a.mean[i] / res[k].G0_relaxed - 1.0);
        }
      }
    }
    add("(G_r - G0) / G0 against t / tau* (another observable)", "theta", -fit_power_law(s, R).exponent,
        "power-law fit of (G_r - G0)/G0 against t/tau*, t >= 10 tau0, t <= 0.1 tau*, harmonic: the decay beyond the "
        "plateau, not the paper's R",
        "0.44 is for R itself");
    tag("theta_excess", false, n_relaxed);
    add("mu / lambda from the collapses", "theta", mu_c.exponent / lam_c.exponent,
        "ratio of the two collapse exponents", "0.44");
    tag("theta_mu_over_lambda", true, n_relaxed);
    // The paper's theta = mu / lambda, tested inside the data: the difference and its bootstrap se
    // (the two are correlated through tau*, so their own se do not add).
    const double theta_fit = theta_of_master_curve(conds, res, opt.theta_t_min, opt.theta_R_min);
    add("theta fitted minus mu / lambda (0 if theta = mu / lambda holds)", "theta - mu/lambda",
        theta_fit - mu_c.exponent / lam_c.exponent, "difference of theta_fit and theta_mu_over_lambda", "0");
    tag("theta_fit_minus_mu_over_lambda", false, n_relaxed);
  }
  // nu from gamma-dagger(Delta) at each Delta, each with the spread over the Deltas beside it.
  for (double alpha : alphas) {
    std::vector<double> v;
    const std::size_t first = out.size();
    for (std::size_t d = 0; d < opt.deltas.size(); ++d) {
      power("softening strain gamma-dagger(" + fmt_g(opt.deltas[d]) + ") against p" + suffix(alpha), "nu",
            at_largest_N([d](const ConditionResult& r) { return r.gamma_dagger[d]; }, alpha), 1.0,
            "power-law fit gamma-dagger ~ p^nu at the largest N", nu_paper(alpha));
      tag(nu_id(alpha) + (d == reference_delta(opt) ? "" : "_delta_" + fmt_g(opt.deltas[d])), d == reference_delta(opt), n_qs);
      v.push_back(out.back().value);
    }
    if (windows && opt.deltas.size() > 1)
      for (std::size_t k = first; k < out.size(); ++k) {
        out[k].systematic = std::isfinite(out[k].value) ? spread(v) : kNaN;
        out[k].windows = "Delta = " + list(opt.deltas);
      }
  }
  for (double alpha : alphas) {
    const std::size_t d = reference_delta(opt);
    const auto s = at_largest_N(
        [d](const ConditionResult& r) { return d < r.gamma_dagger_median.size() ? r.gamma_dagger_median[d] : kNaN; },
        alpha);
    power("median of the packings' gamma-dagger(" + fmt_g(opt.deltas.empty() ? 0.0 : opt.deltas[d]) + ") against p" +
              suffix(alpha),
          "nu", s, 1.0, "power-law fit at the largest N; each packing's own crossing", nu_paper(alpha));
    tag(nu_id(alpha) + "_median", false, n_qs);
  }
  // nu as the paper's collapse exponent over the onset of softening.
  for (double alpha : alphas) {
    const double nu = nu_of_onset_collapse(conds, res, alpha, opt.nu_drop_min, opt.nu_drop_max, opt.nu_min_overlap);
    add("onset collapse sigma/(G0 gamma) against gamma / p^nu" + suffix(alpha), "nu", nu,
        "collapse of the quasistatic <sigma - sigma(0)>/(G0 gamma), relative to its value at the smallest strain, "
        "where it has fallen by " +
            fmt_g(opt.nu_drop_min) + " ... " + fmt_g(opt.nu_drop_max) + ", at the largest N",
        nu_paper(alpha));
    tag(nu_id(alpha) + "_onset_collapse", false, n_qs);
    if (windows) {
      std::vector<double> v{nu};
      std::string w;
      for (const double lo : {0.5 * opt.nu_drop_min, opt.nu_drop_min, 2.0 * opt.nu_drop_min})
        for (const double hi : {0.6 * opt.nu_drop_max, opt.nu_drop_max}) {
          if (!(hi > lo)) continue;
          v.push_back(nu_of_onset_collapse(conds, res, alpha, lo, hi, opt.nu_min_overlap));
          w += (w.empty() ? "drops " : ", ") + fmt_g(lo) + " ... " + fmt_g(hi);
        }
      out.back().systematic = std::isfinite(nu) ? spread(v) : kNaN;
      out.back().windows = w;
    }
  }
  {
    // n_cc / p^tau against gamma / p where the mean counts at least `least` changes per packing.
    auto ncc_collapse = [&](double least) {
      std::vector<CollapseCurve> curves;
      for (std::size_t k = 0; k < conds.size(); ++k) {
        if (!harmonic(conds[k]) || res[k].qs_ncc.x.empty()) continue;
        CollapseCurve cc;
        cc.w = 1.0 / conds[k].pressure;
        const double N = static_cast<double>(conds[k].N);
        for (std::size_t i = 0; i < res[k].qs_ncc.x.size(); ++i)
          if (res[k].qs_ncc.mean[i] * N >= least) {
            cc.x.push_back(res[k].qs_ncc.x[i] / conds[k].pressure);
            cc.y.push_back(res[k].qs_ncc.mean[i]);
          }
        curves.push_back(cc);
      }
      return fit_collapse(curves, 0.0, 1.5).exponent;
    };
    const double m = opt.ncc_min_changes;
    add("contact-change density collapse", "tau", ncc_collapse(m),
        "n_cc / p^tau against gamma / p, quasistatic, harmonic, where the mean counts >= " + fmt_g(m) +
            " contact changes per packing (n_cc N >= " + fmt_g(m) + ")",
        "1/2");
    tag("tau", true, n_qs);
    if (m > 0.0) {
      out.back().systematic = spread({ncc_collapse(0.5 * m), out.back().value, ncc_collapse(2.0 * m)});
      out.back().windows = "n_cc N >= " + fmt_g(0.5 * m) + ", " + fmt_g(m) + ", " + fmt_g(2.0 * m);
    }
  }
  // Eq. 19 as the paper derives it: gamma* = gamma-dot tau* (the strain at which a start-up has
  // relaxed) meets gamma-dagger at gamma-dot-dagger = gamma-dagger / tau*, both from the
  // quasistatic and relaxation ensembles.
  power("gamma-dot-dagger = gamma-dagger(0.1) / tau* against p (Eq. 19)", "1 + lambda",
        at_largest_N([](const ConditionResult& r) { return r.gamma_dot_dagger_est; }, 2.0), 1.0,
        "power-law fit of gamma-dagger(0.1) / tau*, the rate where gamma* = gamma-dot tau* reaches gamma-dagger, "
        "harmonic, largest N",
        "2.1 (= 1 + lambda)");
  tag("one_plus_lambda", true, n_relaxed);
  power("closing rate measured on start-ups against p", "1 + lambda",
        at_largest_N([](const ConditionResult& r) { return r.gamma_dot_dagger; }, 2.0), 1.0,
        "power-law fit of the rate where the start-ups' own gamma* (sigma/(G0 gamma) down to 1 + delta_star) "
        "reaches gamma-dagger(0.1), harmonic, largest N: a test of gamma* = gamma-dot tau*",
        "2.1");
  tag("one_plus_lambda_startup", false, n_startup);
  {
    std::vector<double> p, N, g;
    std::set<double> ps;
    for (std::size_t k = 0; k < conds.size(); ++k)
      if (harmonic(conds[k])) {
        p.push_back(conds[k].pressure);
        N.push_back(static_cast<double>(conds[k].N));
        g.push_back(res[k].gamma_cc);
        ps.insert(conds[k].pressure);
      }
    std::vector<double> ab{kNaN, kNaN};
    if (Ns.size() >= 2 && ps.size() >= 2)
      ab = fit_log_linear({p, N}, g);
    else if (ps.size() >= 2)
      ab[0] = fit_power_law(p, g).exponent;
    else if (Ns.size() >= 2)
      ab[1] = fit_power_law(N, g).exponent;
    add("first contact change against p", "a", ab[0], "fit gamma_cc ~ p^a N^b, harmonic, quasistatic", "1/2");
    tag("gamma_cc_p", true, n_qs);
    add("first contact change against N", "b", ab[1], "same fit", "-1");
    tag("gamma_cc_N", true, n_qs);
  }
  // Eq. 16: the contact-change density at the softening strain, n_cc(gamma-dagger) ~ Delta z, at
  // the largest harmonic N; gamma-dagger(0.1) of the mean curve, and the packings' median.
  if (!opt.deltas.empty()) {
    const std::size_t d = reference_delta(opt);
    auto at = [](const Averaged& c, double x) {  // log-log interpolation of the mean n_cc at x
      for (std::size_t i = 1; i < c.x.size(); ++i)
        if (c.x[i - 1] <= x && x <= c.x[i] && c.mean[i - 1] > 0.0 && c.mean[i] > 0.0 && c.x[i - 1] > 0.0) {
          const double f = std::log(x / c.x[i - 1]) / std::log(c.x[i] / c.x[i - 1]);
          return std::exp(std::log(c.mean[i - 1]) + f * std::log(c.mean[i] / c.mean[i - 1]));
        }
      return kNaN;
    };
    for (const bool median : {false, true}) {
      std::vector<double> dz, n;
      for (std::size_t k = 0; k < conds.size(); ++k)
        if (harmonic(conds[k]) && conds[k].N == n_max) {
          const auto& g = median ? res[k].gamma_dagger_median : res[k].gamma_dagger;
          dz.push_back(res[k].delta_z);
          n.push_back(d < g.size() ? at(res[k].qs_ncc, g[d]) : kNaN);
        }
      add(median ? "contact changes at the packings' median gamma-dagger against delta z"
                 : "contact changes at gamma-dagger against delta z",
          "kappa", fit_power_law(dz, n).exponent,
          "power-law fit of the mean n_cc at gamma-dagger(" + fmt_g(opt.deltas[d]) + ")" +
              (median ? " (the packings' median)" : " (of the mean curve)") +
              " against delta z, harmonic, N = " + std::to_string(n_max),
          "1 (Eq. 16)");
      tag(median ? "kappa_median" : "kappa", !median, n_qs);
    }
  }
  return out;
}

}  // namespace jamrheo::analysis
