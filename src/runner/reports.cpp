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

const protocol::Binder<EventFilter>& event_filter_key_binder() {
  using F = EventFilter;
  static const auto b =
      protocol::Binder<F>()
          .text("kind", &F::kind, "all, make or break")
          .real("t_min", &F::t_min, 0, 1e308, "tau0", "earliest time shown")
          .real("t_max", &F::t_max, 0, 1e308, "tau0", "latest time shown")
          .integer("particle", &F::particle, -1, 1e15, "only events of this disk (-1: all)")
          .integer("limit", &F::limit, -1, 1e15, "at most this many lines (-1: all)")
          .text("view", &F::view,
                "crossings (every crossing the root finder located) or episodes (crossings of one pair whose |delta| "
                "stays within the band in between merged: the physical changes and the grazing episodes)")
          .real("band", &F::band, -1, 1, "",
                fmt::format("episodes: |delta| band (-1: {:g} x the mean overlap of the packing's contacts)",
                            protocol::kGrazingBandFraction));
  return b;
}

protocol::Options event_filter_keys() { return protocol::Options("events", event_filter_key_binder().specs()); }

EventFilter event_filter_from(const protocol::Options& k) {
  EventFilter f;
  event_filter_key_binder().resolve(k, f, "events options");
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

}  // namespace jamrheo::runner
