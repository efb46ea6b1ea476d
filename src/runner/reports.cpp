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

std::string packing_report(const State& s, const physics::PackingObservables& o) {
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "  N                 {}\n", s.size());
  fmt::format_to(out, "  box               {:.10g} x {:.10g}, shear strain gamma = {:.10g}\n", s.box.Lx(), s.box.Ly(),
                 s.box.gamma());
  fmt::format_to(out, "  pressure p        {:.10e}\n", o.p);
  fmt::format_to(out, "  shear stress      {:.3e}  (sigma_xy / p = {:.3e})\n", o.sigma_xy,
                 o.p != 0 ? o.sigma_xy / o.p : 0.0);
  fmt::format_to(out, "  packing fraction  {:.10f}\n", o.phi);
  fmt::format_to(out, "  contacts          {} ({} between non-rattlers)\n", o.contacts, o.net.contacts_backbone);
  fmt::format_to(out, "  z, delta z        {:.6f}, {:.6f}  (rattlers excluded, z_c = 4)\n", o.net.z, o.net.delta_z);
  fmt::format_to(out, "  rattlers          {}\n", o.net.n_rattlers);
  fmt::format_to(out, "  energy            {:.10e}\n", o.energy);
  fmt::format_to(out, "  residual max|F|   {:.3e}  ({:.3e} of the mean contact force)\n", o.max_force,
                 o.mean_force > 0 ? o.max_force / o.mean_force : 0.0);
  return text;
}

/// The lowest non-trivial Hessian eigenvalues (rattlers and translations removed): how near the
/// packing is to an instability.
std::string soft_modes_line(const State& s, double alpha) {
  try {
    const auto m = physics::soft_modes(s, physics::PowerLawContact{alpha, 1.0}, physics::kSoftModesReported);
    return fmt::format("  soft modes        {:.6e}  (lowest non-trivial Hessian eigenvalues, k0; rattlers and "
                       "translations removed)\n",
                       fmt::join(m.eigenvalues, ", "));
  } catch (const ConvergenceError& e) {
    return fmt::format("  soft modes        – ({})\n", e.what());
  }
}

std::string prepare_report(const std::string& output, const Prepared& p) {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& r = p.result;
  const auto& o = p.observables;
  fmt::format_to(out, "prepared {} (alpha = {}, seed = {}, target pressure {:.6g})\n", output, p.options.alpha,
                 p.options.seed, p.options.pressure);
  text += packing_report(r.state, o);
  fmt::format_to(out, "  |p - P| / P       {:.3e}\n", std::abs(o.p - p.options.pressure) / p.options.pressure);
  fmt::format_to(out, "  G0 (Hessian)      {:.10e}   affine {:.6e}\n", r.modulus.G0, r.modulus.G_affine);
  fmt::format_to(out, "  minimiser         {} FIRE + {} Newton iterations ({} rounds), {:.3f} s\n", r.fire_iterations,
                 r.newton_iterations, r.attempts, r.seconds);
  return text;
}

std::string info_report(const std::string& path, const io::PackingData& d) {
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "{}\n", path);
  text += packing_report(d.state, physics::observe_packing(d.state, d.alpha));
  fmt::format_to(out, "  alpha             {}\n", d.alpha);
  text += soft_modes_line(d.state, d.alpha);
  if (d.summary) {
    const auto& s = *d.summary;
    if (s.count("pressure_target")) fmt::format_to(out, "  target pressure   {:.6g}\n", s.at("pressure_target"));
    if (s.count("G0")) fmt::format_to(out, "  G0 (Hessian)      {:.10e}\n", s.at("G0"));
    if (s.count("seconds"))
      fmt::format_to(out, "  prepared in       {:.3f} s ({:.0f} FIRE + {:.0f} Newton iterations)\n", s.at("seconds"),
                     s.count("fire_iterations") ? s.at("fire_iterations") : 0.0,
                     s.count("newton_iterations") ? s.at("newton_iterations") : 0.0);
  }
  if (d.meta.seed >= 0) fmt::format_to(out, "  seed              {}\n", d.meta.seed);
  return text;
}

std::string modulus_report(const std::string& path, const Moduli& m) {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& h = m.hessian;
  const auto& st = m.step;
  fmt::format_to(out, "{}\n", path);
  fmt::format_to(out, "  G0 (Hessian: affine - non-affine)   {:.12e}   (affine {:.6e}, rattlers {})\n", h.G0,
                 h.G_affine, h.n_rattlers);
  fmt::format_to(out, "  G0 (step +/-{:.1e}, re-minimised)   {:.12e}   (Newton iterations {}, max|F| {:.2e})\n",
                 m.dgamma, st.G0, st.newton_iterations, st.max_force);
  fmt::format_to(out, "  relative difference                 {:.3e}\n", std::abs(st.G0 - h.G0) / std::abs(h.G0));
  if (!m.soft_modes.eigenvalues.empty())
    fmt::format_to(out, "  lowest non-trivial eigenvalues      {:.6e}  (Hessian of the backbone, k0)\n",
                   fmt::join(m.soft_modes.eigenvalues, ", "));
  if (st.contacts_changed)
    text += "  note: the step made or broke a contact; the two need not agree (use a smaller --dgamma)\n";
  return text;
}

std::string relax_report(const std::string& output, const protocol::RelaxRun& r) {
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "{}: {} ({})\n", output, name(r.status), name(r.options.integrator));
  if (!r.samples.empty()) text += r.options.loading.summary(r);
  long makes = 0, breaks = 0;
  for (const auto& e : r.events) (e.kind > 0 ? makes : breaks)++;
  fmt::format_to(
      out,
      "  contact events    {} ({} makes, {} breaks; {} pairs given up as grazing, {} given back, {} crossings "
      "caught at restarts)\n",
      r.events.size(), makes, breaks, r.sliding_pairs, r.reinstated_pairs, r.missed_crossings);
  const auto& c = r.solver;
  if (r.options.integrator == integrate::IntegratorKind::kVerlet)
    fmt::format_to(out, "  Verlet            {} steps of dt = {}\n", r.verlet_steps, r.options.dt);
  else
    fmt::format_to(out,
                   "  {:<17} {} steps, {} RHS, {} setups ({} symbolic), {} Newton iterations, {} error-test "
                   "and {} convergence failures, {} order reductions, {} restarts\n",
                   r.options.integrator == integrate::IntegratorKind::kEsdirk ? "ARKODE ESDIRK" : "CVODE BDF", c.steps,
                   c.rhs_evals, c.linear_setups, c.analyses, c.nonlinear_iterations, c.error_test_failures,
                   c.nonlinear_failures, c.order_reductions, c.restarts);
  fmt::format_to(out, "  wall time         {:.2f} s{}{}\n", r.wall,
                 r.events.empty() || r.wall <= 0
                     ? ""
                     : fmt::format(" ({:.0f} events per second)", static_cast<double>(r.events.size()) / r.wall),
                 r.wall > 0 && r.write_wall > 0
                     ? fmt::format("; writing the output while it ran {:.3f} s ({:.2f} %)", r.write_wall,
                                   100 * r.write_wall / r.wall)
                     : "");
  if (!r.message.empty()) fmt::format_to(out, "  note              {}\n", r.message);
  return text;
}

protocol::Options event_filter_keys() {
  using T = protocol::OptionSpec::Type;
  const EventFilter d;
  auto spec = [](const char* key, T type, std::string def, double lo, double hi, const char* units, std::string help) {
    return protocol::OptionSpec{key, type, std::move(def), lo, hi, units, std::move(help), false};
  };
  return protocol::Options(
      "events",
      {
          spec("kind", T::kString, d.kind, -1e308, 1e308, "", "all, make or break"),
          spec("t_min", T::kReal, fmt::format("{}", d.t_min), 0, 1e308, "tau0", "earliest time shown"),
          spec("t_max", T::kReal, fmt::format("{}", d.t_max), 0, 1e308, "tau0", "latest time shown"),
          spec("particle", T::kInt, fmt::format("{}", d.particle), -1, 1e15, "", "only events of this disk (-1: all)"),
          spec("limit", T::kInt, fmt::format("{}", d.limit), -1, 1e15, "", "at most this many lines (-1: all)"),
          spec("view", T::kString, d.view, -1e308, 1e308, "",
               "crossings (every crossing the root finder located) or episodes (crossings of one pair whose |delta| "
               "stays within the band in between merged: the physical changes and the grazing episodes)"),
          spec("band", T::kReal, fmt::format("{}", d.band), -1, 1, "",
               fmt::format("episodes: |delta| band (-1: {:g} x the mean overlap of the packing's contacts)",
                           protocol::kGrazingBandFraction)),
      });
}

EventFilter event_filter_from(const protocol::Options& k) {
  EventFilter f;
  f.kind = k.get_string("kind");
  f.t_min = k.get_real("t_min");
  f.t_max = k.get_real("t_max");
  f.particle = static_cast<long>(k.get_int("particle"));
  f.limit = static_cast<long>(k.get_int("limit"));
  f.view = k.get_string("view");
  f.band = k.get_real("band");
  return f;
}

bool event_matches(const EventFilter& flt, double t, std::int32_t i, std::int32_t j, int kind) {
  if (flt.kind == "make" && kind <= 0) return false;
  if (flt.kind == "break" && kind >= 0) return false;
  if (t < flt.t_min || t > flt.t_max) return false;
  return flt.particle < 0 || i == flt.particle || j == flt.particle;
}

std::string crossing_header() {
  return fmt::format("# {:>14} {:>12} {:>6} {:>6} {:>6} {:>12} {:>5} {:>11}\n", "t", "gamma", "i", "j", "kind",
                     "ddelta/dt", "graze", "excursion");
}

std::string crossing_line(const protocol::ContactEvent& e) {
  return fmt::format("  {:>14.8e} {:>12.4e} {:>6} {:>6} {:>6} {:>12.4e} {:>5} {:>11.3e}\n", e.t, e.gamma, e.i, e.j,
                     e.kind > 0 ? "make" : "break", e.rate, e.graze, e.excursion);
}

std::string run_stamp_line(const std::string& path, const io::RunStamp& st) {
  std::string kind = st.schema.rfind("jamrheo/", 0) == 0 ? st.schema.substr(8) : st.schema;
  std::string text = kind.empty() ? path : fmt::format("{}: a {} file", path, kind);
  if (!st.status.empty()) text += fmt::format(", status {}", st.status);
  if (st.status == "running") {
    const double ago = io::seconds_since(st.written);
    text += fmt::format(" (still running, or stopped without a trace: last written {}{})",
                        st.written.empty() ? "at an unknown time" : st.written,
                        std::isfinite(ago) ? fmt::format(", {:.0f} s ago", ago) : "");
  } else if (!st.written.empty()) {
    text += fmt::format(", written {}", st.written);
  }
  return text + "\n";
}

std::string run_info_report(const std::string& path, const io::RelaxFile& d) {
  const auto& r = d.run;
  std::string text = run_stamp_line(path, io::read_run_stamp(path));
  auto out = std::back_inserter(text);
  const double gamma = r.samples.empty() ? 0.0 : r.samples.back().gamma;
  fmt::format_to(out, "  reached           t = {:.6e} tau0, gamma = {:.6e} ({} outputs, {} contact crossings)\n", r.t,
                 gamma, r.samples.size(), r.events.size());
  if (!r.message.empty()) fmt::format_to(out, "  message           {}\n", r.message);
  if (!d.meta.created.empty()) fmt::format_to(out, "  begun             {}\n", d.meta.created);
  fmt::format_to(out, "the packing it began from:\n");
  io::PackingData p;
  p.state = d.packing;
  p.alpha = d.alpha;
  p.meta = d.meta;
  text += info_report(path, p);
  return text;
}

std::string events_report(const std::string& path, const io::RelaxFile& d, const EventFilter& flt) {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& E = d.run.events;
  if (flt.kind != "all" && flt.kind != "make" && flt.kind != "break")
    throw InputError(fmt::format("--kind = '{}' (allowed: all, make, break)", flt.kind));
  if (flt.view != "crossings" && flt.view != "episodes")
    throw InputError(fmt::format("--view = '{}' (allowed: crossings, episodes)", flt.view));
  const double mean_overlap = protocol::mean_contact_overlap(d.packing);
  const double band = flt.band >= 0.0 ? flt.band : protocol::kGrazingBandFraction * mean_overlap;
  const auto episodes = protocol::contact_episodes(E, band);
  long makes = 0, breaks = 0, grazes = 0, shown = 0, matched = 0;
  auto pass = [&](double t, std::int32_t i, std::int32_t j, int kind) {
    if (!event_matches(flt, t, i, j, kind)) return false;
    ++matched;
    if (flt.limit >= 0 && shown >= flt.limit) return false;
    ++shown;
    return true;
  };
  for (const auto& e : E) {
    (e.kind > 0 ? makes : breaks)++;
    grazes += e.graze;
  }
  if (d.run.status == protocol::RunStatus::kRunning)
    fmt::format_to(out, "# {}", run_stamp_line(path, {"", "running", d.meta.created, d.meta.written}));
  if (flt.view == "crossings") {
    fmt::format_to(out, "# {}: {} contact crossings (status {})\n", path, E.size(), name(d.run.status));
    text += crossing_header();
    for (const auto& e : E)
      if (pass(e.t, e.i, e.j, e.kind)) text += crossing_line(e);
  } else {
    fmt::format_to(out, "# {}: {} contact crossings in {} episodes (band |delta| < {:.3e}; status {})\n", path,
                   E.size(), episodes.size(), band, name(d.run.status));
    // A change is located at the episode's last crossing (t_end); columns 1-7, crossings the 6th.
    fmt::format_to(out, "# {:>14} {:>14} {:>12} {:>6} {:>6} {:>9} {:>7}\n", "t_start", "t_end", "gamma_end", "i", "j",
                   "crossings", "change");
    for (const auto& ep : episodes)
      if (pass(ep.t_start, ep.i, ep.j, ep.change))
        fmt::format_to(out, "  {:>14.8e} {:>14.8e} {:>12.4e} {:>6} {:>6} {:>9} {:>7}\n", ep.t_start, ep.t_end,
                       ep.gamma_end, ep.i, ep.j, ep.crossings,
                       ep.change > 0   ? "make"
                       : ep.change < 0 ? "break"
                                       : "none");
  }
  if (matched > shown)
    fmt::format_to(out, "# ... {} more matching lines (raise --limit to see them)\n", matched - shown);
  long made = 0, broken = 0, grazing = 0, grazing_crossings = 0;
  for (const auto& ep : episodes) {
    if (ep.change > 0) ++made;
    if (ep.change < 0) ++broken;
    if (ep.crossings > 1) {
      ++grazing;
      grazing_crossings += ep.crossings;
    }
  }
  fmt::format_to(
      out,
      "# summary: {} makes, {} breaks ({} crossings, {} within a decade of the pair's previous one); {} match "
      "the filter\n",
      makes, breaks, E.size(), grazes, matched);
  fmt::format_to(out,
                 "# episodes: {} physical changes ({} made, {} broken) and {} grazing episodes ({} crossings), with "
                 "|delta| band {:.3e} ({:.1e} x the mean overlap {:.4e})\n",
                 made + broken, made, broken, grazing, grazing_crossings, band,
                 mean_overlap > 0 ? band / mean_overlap : 0.0, mean_overlap);
  if (!E.empty())
    fmt::format_to(out, "# first contact change at t = {:.8e} tau0, strain {:.4e} ({} of pair {}-{})\n", E.front().t,
                   E.front().gamma, E.front().kind > 0 ? "make" : "break", E.front().i, E.front().j);
  else
    fmt::format_to(out, "# no contact changed\n");
  return text;
}

std::string quasistatic_report(const std::string& output, const protocol::QuasistaticRun& run) {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& o = run.options;
  const auto& last = run.steps.back();
  long fire = 0, newton = 0;
  for (const auto& st : run.steps) {
    fire += st.fire_iterations;
    newton += st.newton_iterations;
  }
  fmt::format_to(out, "{}: {} ({} schedule, {} strains to gamma = {:.4g})\n", output, name(run.status),
                 name(o.schedule), run.steps.size() - 1, last.gamma);
  fmt::format_to(out, "  G0 (Hessian)            {:.10e}\n", run.G0);
  if (run.steps.size() > 1)
    fmt::format_to(out, "  first step              gamma = {:.3e}: sigma / (G0 gamma) = {:.10f}\n", run.steps[1].gamma,
                   run.steps[1].dsigma_xy / (run.G0 * run.steps[1].gamma));
  fmt::format_to(out, "  final                   sigma_xy = {:.6e}, sigma / (G0 gamma) = {:.6f}, p = {:.6e}\n",
                 last.sigma_xy, last.dsigma_xy / (run.G0 * last.gamma), last.p);
  fmt::format_to(out,
                 "  contact changes         n_cc = {:.4f} ({} made, {} broken against gamma = 0); first at gamma = "
                 "{:.4e}\n",
                 last.n_cc, last.n_make, last.n_break, run.first_change_gamma);
  fmt::format_to(out, "  plastic events          {}\n", run.plastic_events);
  if (run.unjammed_steps > 0)
    fmt::format_to(
        out,
        "  unjammed                at {} of the strains, first at gamma = {:.4e}: no contact carried load there "
        "(the pressure is too low for this strain; the stress is zero)\n",
        run.unjammed_steps, run.first_unjammed_gamma);
  fmt::format_to(out, "  minimiser               {} FIRE + {} Newton iterations, {:.2f} s\n", fire, newton, run.wall);
  return text;
}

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

protocol::Options analysis_keys() {
  using T = protocol::OptionSpec::Type;
  const analysis::AnalysisOptions d;
  auto real = [](const char* key, double def, double lo, double hi, const char* units, const char* help) {
    return protocol::OptionSpec{key, T::kReal, fmt::format("{}", def), lo, hi, units, help, false};
  };
  auto integer = [](const char* key, std::int64_t def, double lo, double hi, const char* help) {
    return protocol::OptionSpec{key, T::kInt, fmt::format("{}", def), lo, hi, "", help, false};
  };
  return protocol::Options(
      "analyze",
      {
          integer("bootstrap", d.bootstrap, 0, 1e5, "bootstrap replicates for the error bars (0: none)"),
          integer("max_packings", d.max_packings, 0, 1e9,
                  "only the first max_packings packings of each condition (0: all): the exponents as the ensemble grows"),
          real("delta_tau", d.delta_tau, 1e-6, 100, "",
               "tau*: <G_r>(tau*) = (1 + delta_tau) times its final value (paper: 1/e)"),
          real("rearranged_tol", d.rearranged_tol, 0, 10, "",
               "a relaxed packing whose final G_r differs from its G0 by more than this fraction has rearranged"),
          real("collapse_x_min", d.collapse_x_min, 0, 1e300, "", "finite-size collapses (mu, lambda): p N^2 from ..."),
          real("collapse_x_max", std::numeric_limits<double>::max(), 0, std::numeric_limits<double>::max(), "",
               "... to this (the largest: every condition)"),
          real("delta_star", d.delta_star, 1e-6, 100, "", "gamma*: start-up sigma/(G0 gamma) down to 1 + delta_star"),
          integer("bins_per_decade", d.bins_per_decade, 1, 1000, "log bins of the averages"),
          real("theta_t_min", d.theta_t_min, 0, 1e12, "tau0", "fit of theta: from this time on"),
          real("theta_R_min", d.theta_R_min, 1.0, 1e6, "",
               "the paper's theta: R = G_r / G0 fitted where R >= theta_R_min (the power law above the plateau)"),
          real("theta_s_max", d.theta_s_max, 1e-12, 1e12, "", "fit of (G_r - G0) / G0: up to this t / tau*"),
          real("nu_drop_min", d.nu_drop_min, 1e-6, 1.0, "",
               "nu's onset collapse: from where sigma / (G0 gamma) has fallen by this fraction of its start ..."),
          real("nu_drop_max", d.nu_drop_max, 1e-6, 1.0, "", "... to where it has fallen by this fraction"),
          real("ncc_min_changes", d.ncc_min_changes, 0, 1e6, "",
               "n_cc collapse: strains where the mean counts at least this many contact changes per packing"),
          integer("seed", static_cast<std::int64_t>(d.seed), 0, 9007199254740991.0, "seed of the bootstrap"),
      });
}

analysis::AnalysisOptions analysis_from(const protocol::Options& k) {
  analysis::AnalysisOptions a;
  a.bootstrap = static_cast<int>(k.get_int("bootstrap"));
  a.max_packings = k.get_int("max_packings");
  a.delta_tau = k.get_real("delta_tau");
  a.delta_star = k.get_real("delta_star");
  a.rearranged_tol = k.get_real("rearranged_tol");
  a.collapse_x_min = k.get_real("collapse_x_min");
  a.collapse_x_max = k.get_real("collapse_x_max");
  if (a.collapse_x_max >= std::numeric_limits<double>::max()) a.collapse_x_max = std::numeric_limits<double>::infinity();
  if (!(a.collapse_x_max > a.collapse_x_min))
    throw InputError(fmt::format("--collapse-x-max = {} must exceed --collapse-x-min = {}", a.collapse_x_max,
                                 a.collapse_x_min));
  a.bins_per_decade = static_cast<int>(k.get_int("bins_per_decade"));
  a.theta_t_min = k.get_real("theta_t_min");
  a.theta_s_max = k.get_real("theta_s_max");
  a.theta_R_min = k.get_real("theta_R_min");
  a.nu_drop_min = k.get_real("nu_drop_min");
  a.nu_drop_max = k.get_real("nu_drop_max");
  a.ncc_min_changes = k.get_real("ncc_min_changes");
  if (!(a.nu_drop_max > a.nu_drop_min))
    throw InputError(fmt::format("--nu-drop-max = {} must exceed --nu-drop-min = {}", a.nu_drop_max, a.nu_drop_min));
  a.seed = static_cast<std::uint64_t>(k.get_int("seed"));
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
