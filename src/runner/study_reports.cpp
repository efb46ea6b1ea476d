#include "jamrheo/runner/reports.hpp"

#include "jamrheo/runner/oscillate.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <iterator>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/json.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/physics/modes.hpp"
#include "jamrheo/protocol/contact_episodes.hpp"

namespace fs = std::filesystem;

namespace jamrheo::runner {
namespace {

/// "value ± se" with the standard error to two significant digits and the value to match.
std::string pm(double v, double se) {
  if (!std::isfinite(v)) return "–";
  if (!std::isfinite(se) || se <= 0.0) return fmt::format("{:.4g}", v);
  const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(se))));
  if (std::abs(v) >= 1e-3 && std::abs(v) < 1e5 && digits <= 8)
    return fmt::format("{:.{}f} ± {:.{}f}", v, digits, se, digits);
  return fmt::format("{:.3e} ± {:.1e}", v, se);
}

}  // namespace

std::string study_plan_report(const protocol::Study& st, const io::StudyPlan& plan, const std::string& folder) {
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "study '{}' ({}): {} conditions, {} samples; {} done, {} failed in {}\n", st.name, st.path,
                 st.conditions.size(), plan.all.size(), plan.done, plan.failed, folder);
  auto protocols = [&](const std::vector<std::string>& list) {
    std::string t = "prepare";
    for (const auto& p : list) {
      t += ", " + p;
      if (p == "startup") {
        std::string rates;
        for (double g : st.gamma_dots) rates += fmt::format("{}{:g}", rates.empty() ? "" : ", ", g);
        t += fmt::format(" (gamma_dot {})", rates);
      }
      if (const auto it = st.protocol_packings.find(p); it != st.protocol_packings.end())
        t += fmt::format(" [first {} packings]", it->second);
    }
    return t;
  };
  fmt::format_to(out, "  protocols: {}\n", protocols(st.protocols));
  for (std::size_t k = 0; k < st.conditions.size(); ++k) {
    const auto& c = st.conditions[k];
    fmt::format_to(out, "  {}: N = {}, p = {:g}, alpha = {:g}, {} packings{}\n", c.name(), c.N, c.pressure, c.alpha,
                   protocol::condition_packings(st, k),
                   c.protocols.empty() ? std::string() : "; protocols: " + protocols(c.protocols));
  }
  return text;
}

std::string lost_samples_report(const std::string& folder, const std::vector<std::string>& lost) {
  if (lost.empty()) return "";
  std::string list;
  for (std::size_t k = 0; k < lost.size() && k < 10; ++k) list += (k ? ", " : "") + lost[k];
  if (lost.size() > 10) list += fmt::format(", and {} more", lost.size() - 10);
  return fmt::format(
      "{}: {} sample{} of an earlier run ended without a result (interrupted, killed, or on a lost MPI rank): {}; "
      "continued now (finished runs kept, the others from their last checkpoint)\n",
      folder, lost.size(), lost.size() == 1 ? "" : "s", list);
}

std::string study_report(const io::StudyData& d, const analysis::StudyAnalysis& a, const analysis::AnalysisOptions& o) {
  std::string r;
  r += fmt::format("# Analysis of study '{}'\n\n", d.study.name);
  std::size_t total = 0, failed = 0, missing = 0;
  for (std::size_t k = 0; k < d.conditions.size(); ++k) {
    total += d.conditions[k].samples.size();
    failed += d.failed[k];
    missing += d.missing[k];
  }
  if (o.max_packings > 0)
    r += fmt::format("Only the first {} packings of each condition are analysed (--max-packings).\n\n", o.max_packings);
  r += fmt::format(
      "{} conditions, {} finished packings ({} failed, {} not run). Errors are bootstrap standard errors over "
      "packings ({} replicates). tau* (the paper's): <G_r>(tau*) = (1 + {:.4g}) <G_r(end)>, the "
      "ensemble-averaged G_r against its own final value over the same relaxed packings (a packing whose final G_r "
      "differs from its G0 by more than rearranged_tol has rearranged); "
      "gamma-dagger(Delta): the quasistatic <sigma - sigma(0)>/(<G0> gamma) has fallen by Delta from its value at "
      "the smallest strain; gamma*: the start-up curve has come down to 1 + {:.3g}; gamma-dot-dagger: the rate at "
      "which gamma* reaches gamma-dagger({:.3g}) (of the mean curve; also at the packings' median gamma-dagger, "
      "which one packing's early plastic event does not set).\n\n",
      d.conditions.size(), total, failed, missing, o.bootstrap, o.delta_tau, o.delta_star,
      o.deltas.empty() ? 0.0 : o.deltas[analysis::reference_delta(o)]);
  r += "## Conditions\n\n| N | p | alpha | packings | G0 | Δz | τ* | relaxed (rearranged) | <G_r(end)>/<G0> | τ* vs <G0> | ";
  for (double dl : o.deltas) r += fmt::format("γ†({:g}) | ", dl);
  r += "γ† median of packings | γ_cc | γ̇† | γ̇† at the median γ† | γ†/τ* |\n|";
  for (std::size_t k = 0; k < 15 + o.deltas.size(); ++k) r += " --- |";
  r += "\n";
  for (std::size_t k = 0; k < d.conditions.size(); ++k) {
    const auto& c = d.conditions[k];
    const auto& v = a.conditions[k];
    const auto& e = a.se[k];
    r += fmt::format("| {} | {:g} | {:g} | {}{} | {} | {} | {} | {} ({}) | {} | {} | ", c.N, c.pressure, c.alpha,
                     c.samples.size(), d.failed[k] ? fmt::format(" ({} failed)", d.failed[k]) : "", pm(v.G0, e.G0),
                     pm(v.delta_z, e.delta_z), pm(v.tau_star, e.tau_star), v.relaxed, v.rearranged,
                     v.relaxed ? fmt::format("{:.4f}", v.G_r_final / v.G0_relaxed) : "–",
                     pm(v.tau_star_G0, e.tau_star_G0));
    for (std::size_t dl = 0; dl < o.deltas.size(); ++dl) r += pm(v.gamma_dagger[dl], e.gamma_dagger[dl]) + " | ";
    const std::size_t ref = analysis::reference_delta(o);
    r += (o.deltas.empty() ? std::string("–") : pm(v.gamma_dagger_median[ref], e.gamma_dagger_median[ref])) + " | ";
    r += fmt::format("{} | {} | {} | {} |\n", pm(v.gamma_cc, e.gamma_cc), pm(v.gamma_dot_dagger, e.gamma_dot_dagger),
                     pm(v.gamma_dot_dagger_median, e.gamma_dot_dagger_median),
                     pm(v.gamma_dot_dagger_est, e.gamma_dot_dagger_est));
  }
  bool any_startup = false;
  for (const auto& v : a.conditions) any_startup = any_startup || !v.gamma_star.empty();
  if (any_startup) {
    r += "\n### Start-up: γ* per rate, and linear response (Eq. 17) against the runs\n\n| condition | γ̇ | γ* "
         "(threshold) | γ*/(γ̇ τ*) | max \\|⟨σ/γ⟩ / Eq. 17 − 1\\|, γ ≤ 0.1 γ†(0.1), t ≥ 10 τ0 | kick C |\n| --- | --- | "
         "--- | --- | --- | --- |\n";
    for (std::size_t k = 0; k < d.conditions.size(); ++k)
      for (const auto& [rate, g] : a.conditions[k].gamma_star) {
        const auto it = a.se[k].gamma_star.find(rate);
        const auto ev = a.conditions[k].eq17_deviation.find(rate);
        const double dev = ev == a.conditions[k].eq17_deviation.end() ? NAN : ev->second;
        const double kick = a.conditions[k].eq17_kick;
        r += fmt::format("| {} | {:g} | {} | {:.3g} | {} | {} |\n", d.conditions[k].name, rate,
                         pm(g, it == a.se[k].gamma_star.end() ? NAN : it->second),
                         g / (rate * a.conditions[k].tau_star), std::isfinite(dev) ? fmt::format("{:.2g}", dev) : "–",
                         std::isfinite(kick) ? fmt::format("{:.3g}", kick) : "–");
      }
    r += "\nγ* (threshold): where ⟨σ⟩/(G0γ) comes down to 1 + δ*; the paper's γ* ≡ γ̇τ* is the column's "
         "denominator, and by Eq. 17 the threshold version is a multiple of it. Eq. 17: σ/γ = (∫₀ᵗ ⟨G_r⟩ dt' + C)/t, "
         "C the kick of the step (the dashpots while the strain jumps and the velocities they leave, which G_r "
         "from rest leaves out), one constant per condition from all rates.\n";
  }
  bool any_amplitudes = false;
  for (const auto& v : a.conditions) any_amplitudes = any_amplitudes || !v.relax_amplitudes.empty();
  if (any_amplitudes) {
    r += "\n### Relaxation at several strain amplitudes (Fig. 2)\n\n| condition | γ0 | packings | ⟨G_r⟩/⟨G0⟩ at "
         "the first output | at the last | last time |\n| --- | --- | --- | --- | --- | --- |\n";
    for (std::size_t k = 0; k < d.conditions.size(); ++k) {
      const double G0 = a.conditions[k].G0;
      for (const auto& [g0, av] : a.conditions[k].relax_amplitudes) {
        if (av.x.empty()) continue;
        r += fmt::format("| {} | {:g} | {} | {} | {} | {:.3g} |\n", d.conditions[k].name, g0, av.n.back(),
                         pm(av.mean.front() / G0, av.se.front() / G0), pm(av.mean.back() / G0, av.se.back() / G0),
                         av.x.back());
      }
    }
    r += "\nIn linear response the last value is 1 at every amplitude; below 1, the step has rearranged the packing "
         "(plastic events lower the stress it can hold). Errors: the standard error over packings.\n";
  }
  r += oscillation_study_section(d, a);
  bool any_creep = false;
  for (const auto& v : a.conditions) any_creep = any_creep || !v.creep.x.empty();
  if (any_creep) {
    r += "\n### Creep: the compliance of the ensemble mean\n\n| condition | packings | <J G0> at t | arrested "
         "|\n| --- | --- | --- | --- |\n";
    for (std::size_t k = 0; k < d.conditions.size(); ++k) {
      const auto& c = a.conditions[k].creep;
      if (c.x.empty()) continue;
      r += fmt::format("| {} | {} | {} at {:.3g} | {} |\n", d.conditions[k].name, c.n.back(),
                       pm(c.mean.back(), c.se.back()), c.x.back(),
                       pm(a.conditions[k].creep_arrested, a.se[k].creep_arrested));
    }
    r += "\nJ G0 = γ G0/σ: 1 where the strain arrests in linear response; arrested: the fraction of runs whose strain "
         "rate at the end would move the strain by less than 1e-3 of itself over as long again.\n";
  }
  const std::string head =
      "| id | quantity | symbol | this study (± bootstrap se) | 95 % bootstrap interval | weighted fit (± bootstrap se) "
      "| systematic (fit windows) | paper | packings | method |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | "
      "--- |\n";
  auto rows = [&](bool primary) {
    std::string t;
    for (const auto& x : a.exponents)
      if (x.primary == primary)
        t += fmt::format(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", x.id, x.name, x.symbol, pm(x.value, x.se),
            std::isfinite(x.value) && std::isfinite(x.ci_low) ? fmt::format("[{:.3g}, {:.3g}]", x.ci_low, x.ci_high)
                                                                : "–",
            std::isfinite(x.weighted) ? pm(x.weighted, x.weighted_se) : "–",
            std::isfinite(x.systematic) ? fmt::format("± {:.2g} ({})", x.systematic, x.windows) : "–", x.paper,
            x.n_packings, x.method);
    return t;
  };
  r += "\n## Exponents: the paper's estimators\n\nEach computed as the paper defines it; these are the numbers to "
       "hold against the paper's.\n\n" +
       head + rows(true);
  for (const auto& x : a.exponents)
    if (x.id == "theta_fit_minus_mu_over_lambda" && std::isfinite(x.value) && x.se > 0)
      r += fmt::format("\nθ = μ/λ inside this study: θ_fit − μ/λ = {:.3g} ± {:.2g}, {:.1f} standard errors from 0.\n",
                       x.value, x.se, std::abs(x.value) / x.se);
  r += "\n## Other observables (not the paper's estimators)\n\nOther choices of normalisation, fit or ensemble "
       "statistic; they show how far each choice moves a number, and are never compared with the paper's value as if "
       "they were its estimator.\n\n" +
       head + rows(false);
  r += "\nThe interval holds the middle 95 % of the bootstrap replicates. The weighted fit weights each condition "
       "by 1/(se/value)² with its bootstrap se, so that a condition one packing's plastic event has made uncertain "
       "counts less. The systematic error is half the spread of the value over the fit windows or levels named.\n";
  r += "\n– : not determined by these conditions (too few, not bracketed, or the protocol was not run).\n";
  return r;
}

const protocol::Binder<analysis::AnalysisOptions>& analysis_key_binder() {
  using A = analysis::AnalysisOptions;
  constexpr double kMax = std::numeric_limits<double>::max();
  static const auto b =
      protocol::Binder<A>()
          .integer("bootstrap", &A::bootstrap, 0, 1e5, "bootstrap replicates for the error bars (0: none)")
          .integer("max_packings", &A::max_packings, 0, 1e9,
                   "only the first max_packings packings of each condition (0: all): the exponents as the ensemble "
                   "grows")
          .real("delta_tau", &A::delta_tau, 1e-6, 100, "",
                "tau*: <G_r>(tau*) = (1 + delta_tau) times its final value (paper: 1/e)")
          .real("rearranged_tol", &A::rearranged_tol, 0, 10, "",
                "a relaxed packing whose final G_r differs from its G0 by more than this fraction has rearranged")
          .real("collapse_x_min", &A::collapse_x_min, 0, 1e300, "",
                "finite-size collapses (mu, lambda): p N^2 from ...")
          // The largest double in the table stands for no upper end.
          .custom(protocol::real_key("collapse_x_max", kMax, 0, kMax, "", "... to this (the largest: every condition)"),
                  &A::collapse_x_max,
                  [](const protocol::Options& o, const std::string& k, const std::string&) {
                    const double v = o.get_real(k);
                    return v >= kMax ? std::numeric_limits<double>::infinity() : v;
                  })
          .real("delta_star", &A::delta_star, 1e-6, 100, "",
                "gamma*: start-up sigma/(G0 gamma) down to 1 + delta_star")
          .integer("bins_per_decade", &A::bins_per_decade, 1, 1000, "log bins of the averages")
          .real("theta_t_min", &A::theta_t_min, 0, 1e12, "tau0", "fit of theta: from this time on")
          .real("theta_R_min", &A::theta_R_min, 1.0, 1e6, "",
                "the paper's theta: R = G_r / G0 fitted where R >= theta_R_min (the power law above the plateau)")
          .real("theta_s_max", &A::theta_s_max, 1e-12, 1e12, "", "fit of (G_r - G0) / G0: up to this t / tau*")
          .real("nu_drop_min", &A::nu_drop_min, 1e-6, 1.0, "",
                "nu's onset collapse: from where sigma / (G0 gamma) has fallen by this fraction of its start ...")
          .real("nu_drop_max", &A::nu_drop_max, 1e-6, 1.0, "", "... to where it has fallen by this fraction")
          .real("ncc_min_changes", &A::ncc_min_changes, 0, 1e6, "",
                "n_cc collapse: strains where the mean counts at least this many contact changes per packing")
          .integer("seed", &A::seed, 0, 9007199254740991.0, "seed of the bootstrap");
  return b;
}

protocol::Options analysis_keys() { return protocol::Options("analyze", analysis_key_binder().specs()); }

analysis::AnalysisOptions analysis_from(const protocol::Options& k) {
  analysis::AnalysisOptions a;
  analysis_key_binder().resolve(k, a, "analyze options");
  if (!(a.collapse_x_max > a.collapse_x_min))
    throw InputError(fmt::format("--collapse-x-max = {} must exceed --collapse-x-min = {}", a.collapse_x_max,
                                 a.collapse_x_min));
  if (!(a.nu_drop_max > a.nu_drop_min))
    throw InputError(fmt::format("--nu-drop-max = {} must exceed --nu-drop-min = {}", a.nu_drop_max, a.nu_drop_min));
  return a;
}

std::string exponents_json(const io::StudyData& d, const analysis::StudyAnalysis& a) {
  std::size_t packings = 0;
  for (const auto& c : d.conditions) packings += c.samples.size();
  std::string t = fmt::format("{{\n  \"study\": {},\n  \"packings\": {},\n  \"exponents\": [\n",
                              json_string(d.study.name), packings);
  for (std::size_t k = 0; k < a.exponents.size(); ++k) {
    const auto& x = a.exponents[k];
    t += fmt::format(
        "    {{\"id\": {}, \"primary\": {}, \"symbol\": {}, \"value\": {}, \"se\": {}, \"systematic\": {}, "
        "\"ci_low\": {}, \"ci_high\": {}, \"n_packings\": {}, \"paper\": {}, \"name\": {}, \"estimator\": {}}}{}\n",
        json_string(x.id), x.primary ? "true" : "false", json_string(x.symbol), json_number(x.value),
        json_number(x.se), json_number(x.systematic), json_number(x.ci_low), json_number(x.ci_high), x.n_packings,
        json_string(x.paper), json_string(x.name), json_string(x.method), k + 1 < a.exponents.size() ? "," : "");
  }
  return t + "  ]\n}\n";
}

Analysed analyze(const std::string& study_dir, const std::string& output, const analysis::AnalysisOptions& o) {
  const auto data = io::read_study_data(study_dir, o.max_packings);
  std::size_t total = 0;
  for (const auto& c : data.conditions) total += c.samples.size();
  if (total == 0)
    throw FileError(fmt::format("{}: no finished samples to analyse (run `jamrheo ensemble` first)", study_dir));
  Analysed r;
  const fs::path out = output.empty() ? fs::path(study_dir) / "analysis" : fs::path(output);
  fs::create_directories(out);
  r.folder = out.string();
  r.h5 = (out / "analysis.h5").string();
  r.report_md = (out / "report.md").string();
  const auto a = analysis::analyse_study(data.conditions, o);
  io::write_analysis(r.h5, data, a, o);
  r.report = study_report(data, a, o);
  std::ofstream f(r.report_md);
  f << r.report;
  if (!f) throw FileError(fmt::format("{}: cannot write", r.report_md));
  r.exponents_json = (out / "exponents.json").string();
  std::ofstream j(r.exponents_json);
  j << exponents_json(data, a);
  if (!j) throw FileError(fmt::format("{}: cannot write", r.exponents_json));
  return r;
}

}  // namespace jamrheo::runner
