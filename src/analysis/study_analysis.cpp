#include "jamrheo/analysis/study_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>

#include "jamrheo/analysis/collapse.hpp"

namespace jamrheo::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> out(v);
  for (auto& x : out) x *= f;
  return out;
}

bool harmonic(const ConditionData& c) { return c.alpha == 2.0; }

std::string fmt_g(double x, int digits = 6) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

}  // namespace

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

std::vector<double> startup_from_relaxation(const std::vector<double>& tr, const std::vector<double>& Gr,
                                            const std::vector<double>& t) {
  std::vector<double> x, g;
  for (std::size_t k = 0; k < tr.size() && k < Gr.size(); ++k)
    if (std::isfinite(Gr[k]) && tr[k] > 0.0 && (x.empty() || tr[k] > x.back())) {
      x.push_back(tr[k]);
      g.push_back(Gr[k]);
    }
  std::vector<double> out(t.size(), kNaN);
  if (x.empty()) return out;
  // The integral up to each point of the relaxation.
  std::vector<double> I(x.size());
  I[0] = g[0] * x[0];
  for (std::size_t k = 1; k < x.size(); ++k) I[k] = I[k - 1] + 0.5 * (g[k] + g[k - 1]) * (x[k] - x[k - 1]);
  for (std::size_t q = 0; q < t.size(); ++q) {
    const double tq = t[q];
    if (!(tq > 0.0)) continue;
    double integral;
    if (tq <= x[0]) {
      integral = g[0] * tq;
    } else if (tq >= x.back()) {
      integral = I.back() + g.back() * (tq - x.back());
    } else {
      const auto k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), tq) - x.begin());
      const double f = (tq - x[k - 1]) / (x[k] - x[k - 1]);
      const double gq = g[k - 1] + f * (g[k] - g[k - 1]);
      integral = I[k - 1] + 0.5 * (g[k - 1] + gq) * (tq - x[k - 1]);
    }
    out[q] = integral / tq;
  }
  return out;
}

bool creep_arrested(const SampleData& s) {
  return s.creep_complete && std::abs(s.creep_rate) * s.creep_t < 1e-3 * std::abs(s.creep_gamma);
}

std::size_t reference_delta(const AnalysisOptions& opt) {
  std::size_t best = 0;
  for (std::size_t k = 0; k < opt.deltas.size(); ++k)
    if (std::abs(opt.deltas[k] - 0.1) < std::abs(opt.deltas[best] - 0.1)) best = k;
  return best;
}

namespace {

/// A relaxation stopped once G_r had settled holds its last value up to the longest run of
/// `cvs`, so that the late-time average does not switch between subsets of packings.
void hold_settled(std::vector<Curve>& cvs, const std::vector<bool>& settled) {
  std::size_t longest = cvs.size();
  for (std::size_t k = 0; k < cvs.size(); ++k)
    if (!cvs[k].x.empty() && (longest == cvs.size() || cvs[k].x.back() > cvs[longest].x.back())) longest = k;
  if (longest == cvs.size()) return;
  const Curve ref = cvs[longest];
  for (std::size_t k = 0; k < cvs.size() && k < settled.size(); ++k) {
    if (!settled[k] || cvs[k].x.empty()) continue;
    const double last_x = cvs[k].x.back(), last_y = cvs[k].y.back();
    for (std::size_t j = 0; j < ref.x.size(); ++j)
      if (ref.x[j] > last_x) {
        cvs[k].x.push_back(ref.x[j]);
        cvs[k].y.push_back(last_y);
      }
  }
}

/// The rate where the linear window gamma* < gamma < gamma_dagger closes: where
/// log(gamma*(rate) / gamma_dagger) first changes sign from <= 0 to > 0 between two rates of
/// `gamma_star` (ascending), interpolated in log rate; NaN if it does not.
double closing_rate(const std::map<double, double>& gamma_star, double gamma_dagger) {
  double prev_rate = kNaN, prev_q = kNaN;
  for (const auto& [rate, gs] : gamma_star) {
    const double q = std::log(gs / gamma_dagger);
    if (!std::isfinite(q)) continue;
    if (std::isfinite(prev_q) && prev_q <= 0.0 && q > 0.0) {
      const double f = -prev_q / (q - prev_q);
      return std::exp(std::log(prev_rate) + f * (std::log(rate) - std::log(prev_rate)));
    }
    prev_rate = rate;
    prev_q = q;
  }
  return kNaN;
}

}  // namespace

ConditionResult analyse_condition(const ConditionData& c, const std::vector<std::size_t>& idx,
                                  const AnalysisOptions& opt) {
  ConditionResult r;
  r.samples = idx.size();
  std::vector<double> g0, z, dz, first, g0_relaxed, final_relaxed;
  std::vector<bool> intact;
  std::size_t unsettled = 0;
  std::vector<Curve> relax, qs, ncc, mk, br;
  std::map<double, std::vector<Curve>> su, su_t;
  std::vector<const std::vector<OscillationPoint>*> osc;
  std::vector<Curve> creep;
  std::vector<double> arrested;
  for (std::size_t i : idx) {
    const auto& s = c.samples[i];
    if (!s.osc.empty()) osc.push_back(&s.osc);
    if (!s.creep.x.empty()) {
      creep.push_back(s.creep);
      arrested.push_back(creep_arrested(s) ? 1.0 : 0.0);
    }
    g0.push_back(s.G0);
    z.push_back(s.z);
    dz.push_back(s.delta_z);
    first.push_back(s.first_change);
    if (!s.relax.x.empty()) {
      relax.push_back(s.relax);
      g0_relaxed.push_back(s.G0);
      final_relaxed.push_back(s.relax.y.back());
      // Only a run that has settled can be said to have ended away from its G0.
      intact.push_back(!s.relax_settled || std::abs(s.relax.y.back() / s.G0 - 1.0) <= opt.rearranged_tol);
      unsettled += s.relax_settled ? 0 : 1;
    }
    if (!s.qs.x.empty()) {
      qs.push_back(s.qs);
      ncc.push_back(s.qs_ncc);
      mk.push_back(s.qs_make);
      br.push_back(s.qs_break);
    }
    for (const auto& [rate, cv] : s.startup) su[rate].push_back(cv);
    for (const auto& [rate, cv] : s.startup_t) su_t[rate].push_back(cv);
  }
  if (!osc.empty()) r.osc = average_oscillations(osc);
  r.creep_arrested = kNaN;
  if (!creep.empty()) {
    r.creep = log_bin_average(creep, opt.bins_per_decade);
    r.creep_arrested = mean_se(arrested).mean;
  }
  {
    std::vector<bool> settled;
    for (std::size_t i : idx)
      if (!c.samples[i].relax.x.empty()) settled.push_back(c.samples[i].relax_settled);
    hold_settled(relax, settled);
  }
  std::map<double, std::vector<Curve>> amp;
  std::map<double, std::vector<bool>> amp_settled;
  for (std::size_t i : idx)
    for (const auto& [amp_g0, rl] : c.samples[i].relax_amplitudes) {
      amp[amp_g0].push_back(rl.G_r);
      amp_settled[amp_g0].push_back(rl.settled);
    }
  for (auto& [amp_g0, cvs] : amp) {
    hold_settled(cvs, amp_settled[amp_g0]);
    r.relax_amplitudes[amp_g0] = log_bin_average(cvs, opt.bins_per_decade);
  }
  r.G0 = mean_se(g0).mean;
  r.z = mean_se(z).mean;
  r.delta_z = mean_se(dz).mean;
  r.gamma_cc = mean_se(first).mean;
  const int b = opt.bins_per_decade;
  // The linear-response ensemble: the relaxed packings that did not rearrange (their final G_r is
  // within rearranged_tol of their own G0), as the paper's (verified in the linear regime) were.
  r.relaxed = relax.size();
  std::vector<Curve> linear_resp;
  std::vector<double> linear_g0, linear_final;
  for (std::size_t k = 0; k < relax.size(); ++k)
    if (intact[k]) {
      linear_resp.push_back(relax[k]);
      linear_g0.push_back(g0_relaxed[k]);
      linear_final.push_back(final_relaxed[k]);
    }
  r.rearranged = relax.size() - linear_resp.size();
  r.unsettled = unsettled;
  r.relax = log_bin_average(linear_resp, b);
  r.G0_relaxed = linear_resp.empty() ? kNaN : mean_se(linear_g0).mean;
  r.G_r_final = linear_resp.empty() ? kNaN : mean_se(linear_final).mean;
  // tau* as the paper defines it: where <G_r> has decayed to within Delta of its final value, the
  // numerator and the denominator over the same packings.
  const auto R = scaled(r.relax.mean, 1.0 / r.G_r_final);
  r.tau_star = linear_resp.empty() ? kNaN : crossing_down(r.relax.x, R, 1.0 + opt.delta_tau);
  for (const double dt : opt.delta_tau_alternatives)
    r.tau_star_alt.push_back(linear_resp.empty() ? kNaN : crossing_down(r.relax.x, R, 1.0 + dt));
  r.tau_star_G0 =
      linear_resp.empty() ? kNaN : crossing_down(r.relax.x, scaled(r.relax.mean, 1.0 / r.G0_relaxed), 1.0 + opt.delta_tau);
  // The same with the packings that rearranged kept in: what leaving them out changes.
  r.tau_star_all = kNaN;
  if (!relax.empty()) {
    const auto all = log_bin_average(relax, b);
    r.tau_star_all = crossing_down(all.x, scaled(all.mean, 1.0 / mean_se(final_relaxed).mean), 1.0 + opt.delta_tau);
  }
  r.gamma_dagger.assign(opt.deltas.size(), kNaN);
  if (!qs.empty()) {
    r.qs = log_bin_average(qs, b);
    r.qs_ncc = log_bin_average(ncc, b);
    r.qs_make = log_bin_average(mk, b);
    r.qs_break = log_bin_average(br, b);
    const auto ratio = scaled(r.qs.mean, 1.0 / r.G0);
    const double plateau = ratio.empty() ? kNaN : ratio.front();
    for (std::size_t k = 0; k < opt.deltas.size(); ++k)
      r.gamma_dagger[k] = crossing_down_last(r.qs.x, ratio, (1.0 - opt.deltas[k]) * plateau);
  }
  r.gamma_dagger_median.assign(opt.deltas.size(), kNaN);
  if (!qs.empty())
    for (std::size_t k = 0; k < opt.deltas.size(); ++k) {
      std::vector<double> own;
      for (std::size_t i : idx) {
        const auto& s = c.samples[i];
        if (s.qs.x.empty()) continue;
        const auto ratio = scaled(s.qs.y, 1.0 / s.G0);
        double start = kNaN, last_x = kNaN, last_y = kNaN;
        for (std::size_t j = 0; j < ratio.size(); ++j)
          if (s.qs.x[j] > 0.0 && std::isfinite(ratio[j])) {
            if (!std::isfinite(start)) start = ratio[j];
            last_x = s.qs.x[j];
            last_y = ratio[j];
          }
        const double level = (1.0 - opt.deltas[k]) * start;
        const double g = crossing_down_last(s.qs.x, ratio, level);
        own.push_back(std::isfinite(g) ? g : (last_y > level ? last_x : kNaN));
      }
      r.gamma_dagger_median[k] = median(own);
    }
  // gamma* beyond the last strain of a run (the curve never came down to 1 + delta_star) is NaN
  // in the table; for the closing rate it counts as that last strain, a lower bound.
  std::map<double, double> gamma_star_bound;
  for (const auto& [rate, cvs] : su) {
    const auto& av = r.startup[rate] = log_bin_average(cvs, b);
    const auto ratio = scaled(av.mean, 1.0 / r.G0);
    r.gamma_star[rate] = crossing_down_last(av.x, ratio, 1.0 + opt.delta_star);
    gamma_star_bound[rate] = r.gamma_star[rate];
    if (!std::isfinite(r.gamma_star[rate]) && !ratio.empty() && ratio.back() > 1.0 + opt.delta_star &&
        ratio.front() > 1.0 + opt.delta_star)
      gamma_star_bound[rate] = av.x.back();
  }
  for (const auto& [rate, cvs] : su_t) r.startup_t[rate] = log_bin_average(cvs, b);

  const double gd = opt.deltas.empty() ? kNaN : r.gamma_dagger[reference_delta(opt)];
  // Eq. 17 against the start-ups, where they are in linear response and the kick of the step
  // has died out: the kick C from all rates at once, then each rate's deviation.
  if (!r.relax.x.empty() && std::isfinite(gd)) {
    auto linear = [&](double rate, double t) { return rate * t <= 0.1 * gd && t >= opt.theta_t_min; };
    std::vector<double> kicks;
    for (const auto& [rate, av] : r.startup_t) {
      const auto pred = startup_from_relaxation(r.relax.x, r.relax.mean, av.x);
      for (std::size_t k = 0; k < av.x.size(); ++k)
        if (linear(rate, av.x[k]) && std::isfinite(pred[k]) && std::isfinite(av.mean[k]))
          kicks.push_back(av.x[k] * (av.mean[k] - pred[k]));
      r.startup_eq17[rate] = pred;
    }
    r.eq17_kick = median(kicks);
    for (auto& [rate, pred] : r.startup_eq17) {
      const auto& av = r.startup_t.at(rate);
      double dev = kNaN;
      for (std::size_t k = 0; k < pred.size(); ++k) {
        pred[k] += r.eq17_kick / av.x[k];
        if (linear(rate, av.x[k]) && std::isfinite(pred[k]) && std::isfinite(av.mean[k])) {
          const double d = std::abs(av.mean[k] / pred[k] - 1.0);
          dev = std::isfinite(dev) ? std::max(dev, d) : d;
        }
      }
      r.eq17_deviation[rate] = dev;
    }
  }
  r.gamma_dot_dagger_est = gd / r.tau_star;
  r.gamma_dot_dagger = closing_rate(gamma_star_bound, gd);
  r.gamma_dot_dagger_median =
      opt.deltas.empty() ? kNaN : closing_rate(gamma_star_bound, r.gamma_dagger_median[reference_delta(opt)]);
  return r;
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

StudyAnalysis analyse_study(const std::vector<ConditionData>& conds, const AnalysisOptions& opt) {
  StudyAnalysis a;
  for (const auto& c : conds) {
    std::vector<std::size_t> all(c.samples.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    a.conditions.push_back(analyse_condition(c, all, opt));
  }

  // Bootstrap: resample the packings of every condition, repeat everything.
  const std::size_t nc = conds.size();
  std::vector<std::vector<ConditionResult>> reps;
  for (int rep = 0; rep < opt.bootstrap; ++rep) {
    Resampler rs(opt.seed * 0x100000001b3ULL + static_cast<std::uint64_t>(rep));
    std::vector<ConditionResult> rr;
    rr.reserve(conds.size());
    for (const auto& c : conds) rr.push_back(analyse_condition(c, rs.draw(c.samples.size()), opt));
    reps.push_back(std::move(rr));
  }
  // The bootstrap band of the mean curves that single packings' events carry: quasistatic shear
  // and relaxation, point by point over the replicates that have the point.
  auto band = [&](Averaged& full, auto get) {
    full.band_lo.assign(full.x.size(), kNaN);
    full.band_hi.assign(full.x.size(), kNaN);
    if (reps.empty()) return;
    for (std::size_t i = 0; i < full.x.size(); ++i) {
      std::vector<double> v;
      for (const auto& rr : reps) {
        const Averaged& r = get(rr);
        for (std::size_t j = 0; j < r.x.size(); ++j)
          if (r.x[j] == full.x[i]) {
            v.push_back(r.mean[j]);
            break;
          }
      }
      if (v.size() >= 2) {
        full.band_lo[i] = quantile(v, 0.025);
        full.band_hi[i] = quantile(v, 0.975);
      }
    }
  };
  for (std::size_t c = 0; c < nc; ++c) {
    band(a.conditions[c].qs, [c](const std::vector<ConditionResult>& rr) -> const Averaged& { return rr[c].qs; });
    band(a.conditions[c].relax, [c](const std::vector<ConditionResult>& rr) -> const Averaged& { return rr[c].relax; });
  }
  a.se.resize(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    auto sd = [&](auto get) {
      std::vector<double> v;
      v.reserve(reps.size());
      for (const auto& rr : reps) v.push_back(get(rr[c]));
      return std_dev(v);
    };
    auto& s = a.se[c];
    s.samples = a.conditions[c].samples;
    s.G0 = sd([](const ConditionResult& r) { return r.G0; });
    s.z = sd([](const ConditionResult& r) { return r.z; });
    s.delta_z = sd([](const ConditionResult& r) { return r.delta_z; });
    s.tau_star = sd([](const ConditionResult& r) { return r.tau_star; });
    s.tau_star_G0 = sd([](const ConditionResult& r) { return r.tau_star_G0; });
    s.tau_star_all = sd([](const ConditionResult& r) { return r.tau_star_all; });
    s.G0_relaxed = sd([](const ConditionResult& r) { return r.G0_relaxed; });
    s.G_r_final = sd([](const ConditionResult& r) { return r.G_r_final; });
    s.relaxed = a.conditions[c].relaxed;
    s.rearranged = a.conditions[c].rearranged;
    s.unsettled = a.conditions[c].unsettled;
    s.tau_star_alt.resize(a.conditions[c].tau_star_alt.size());
    for (std::size_t j = 0; j < s.tau_star_alt.size(); ++j)
      s.tau_star_alt[j] = sd([j](const ConditionResult& r) { return r.tau_star_alt[j]; });
    s.gamma_cc = sd([](const ConditionResult& r) { return r.gamma_cc; });
    s.creep_arrested = sd([](const ConditionResult& r) { return r.creep_arrested; });
    s.gamma_dot_dagger = sd([](const ConditionResult& r) { return r.gamma_dot_dagger; });
    s.gamma_dot_dagger_est = sd([](const ConditionResult& r) { return r.gamma_dot_dagger_est; });
    s.gamma_dot_dagger_median = sd([](const ConditionResult& r) { return r.gamma_dot_dagger_median; });
    s.gamma_dagger.resize(opt.deltas.size());
    s.gamma_dagger_median.resize(opt.deltas.size());
    for (std::size_t d = 0; d < opt.deltas.size(); ++d) {
      s.gamma_dagger[d] = sd([d](const ConditionResult& r) { return r.gamma_dagger[d]; });
      s.gamma_dagger_median[d] = sd([d](const ConditionResult& r) { return r.gamma_dagger_median[d]; });
    }
    // The oscillation's means and crossovers, point by point (a replicate lacking a point: NaN).
    const auto& mo = a.conditions[c].osc;
    s.osc = mo;
    for (std::size_t k = 0; k < mo.omega.size(); ++k) {
      auto at = [&mo, k](const ConditionResult& r, bool loss) {
        for (std::size_t q = 0; q < r.osc.omega.size(); ++q)
          if (r.osc.omega[q] == mo.omega[k] && r.osc.gamma0[q] == mo.gamma0[k])
            return loss ? r.osc.G_loss[q] : r.osc.G_storage[q];
        return kNaN;
      };
      s.osc.G_storage[k] = sd([&at](const ConditionResult& r) { return at(r, false); });
      s.osc.G_loss[k] = sd([&at](const ConditionResult& r) { return at(r, true); });
    }
    for (auto& [g0, w] : s.osc.omega_c)
      w = sd([g0 = g0](const ConditionResult& r) {
        const auto it = r.osc.omega_c.find(g0);
        return it == r.osc.omega_c.end() ? kNaN : it->second;
      });
    for (const auto& [rate, g] : a.conditions[c].gamma_star) {
      (void)g;
      s.gamma_star[rate] = sd([rate = rate](const ConditionResult& r) {
        const auto it = r.gamma_star.find(rate);
        return it == r.gamma_star.end() ? kNaN : it->second;
      });
    }
  }
  // The exponents, their fits weighted with the conditions' errors, then their bootstrap.
  const std::vector<ConditionResult>* weights = opt.bootstrap > 0 ? &a.se : nullptr;
  a.exponents = exponents(conds, a.conditions, opt, weights);
  std::vector<std::vector<double>> exps(a.exponents.size()), wexps(a.exponents.size());
  for (const auto& rr : reps) {
    const auto ex = exponents(conds, rr, opt, weights, false);
    for (std::size_t k = 0; k < ex.size(); ++k) {
      exps[k].push_back(ex[k].value);
      wexps[k].push_back(ex[k].weighted);
    }
  }
  for (std::size_t k = 0; k < a.exponents.size(); ++k) {
    auto& x = a.exponents[k];
    x.se = std_dev(exps[k]);
    x.replicates = mean_se(exps[k]).n;
    if (x.replicates >= 2) {
      x.ci_low = quantile(exps[k], 0.025);
      x.ci_high = quantile(exps[k], 0.975);
    }
    if (std::isfinite(x.weighted)) x.weighted_se = std_dev(wexps[k]);
  }
  return a;
}

}  // namespace jamrheo::analysis
