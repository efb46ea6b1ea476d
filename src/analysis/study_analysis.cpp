#include "jamrheo/analysis/study_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>

#include "jamrheo/analysis/collapse.hpp"
#include "study_internal.hpp"

namespace jamrheo::analysis {
using detail::fmt_g;
using detail::harmonic;
using detail::kNaN;
namespace {

std::vector<double> scaled(const std::vector<double>& v, double f) {
  std::vector<double> out(v);
  for (auto& x : out) x *= f;
  return out;
}

}  // namespace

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
  r.tau_star_small = r.tau_star_small_intact = r.gamma0_small = kNaN;
  if (!amp.empty()) {
    // The smallest amplitude, every packing relaxed at it: no packing is chosen by its response.
    const double g_small = amp.begin()->first;
    std::vector<double> finals, kept_finals;
    std::vector<Curve> kept;
    std::vector<bool> kept_settled;
    for (std::size_t i : idx) {
      const auto& s = c.samples[i];
      const auto it = s.relax_amplitudes.find(g_small);
      if (it == s.relax_amplitudes.end() || it->second.G_r.y.empty()) continue;
      const double f = it->second.G_r.y.back();
      finals.push_back(f);
      if (it->second.settled && std::abs(f / s.G0 - 1.0) > opt.rearranged_tol) {
        ++r.rearranged_small;
        continue;
      }
      kept.push_back(it->second.G_r);
      kept_settled.push_back(it->second.settled);
      kept_finals.push_back(f);
    }
    const auto& av = r.relax_amplitudes.at(g_small);
    r.gamma0_small = g_small;
    r.relaxed_small = finals.size();
    if (!finals.empty())
      r.tau_star_small = crossing_down(av.x, scaled(av.mean, 1.0 / mean_se(finals).mean), 1.0 + opt.delta_tau);
    if (!kept.empty()) {
      hold_settled(kept, kept_settled);
      const auto k_av = log_bin_average(kept, opt.bins_per_decade);
      r.tau_star_small_intact =
          crossing_down(k_av.x, scaled(k_av.mean, 1.0 / mean_se(kept_finals).mean), 1.0 + opt.delta_tau);
    }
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
    s.tau_star_small = sd([](const ConditionResult& r) { return r.tau_star_small; });
    s.tau_star_small_intact = sd([](const ConditionResult& r) { return r.tau_star_small_intact; });
    s.gamma0_small = a.conditions[c].gamma0_small;
    s.relaxed_small = a.conditions[c].relaxed_small;
    s.rearranged_small = a.conditions[c].rearranged_small;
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
