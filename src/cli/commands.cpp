#include "commands.hpp"

#include "stop_signals.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/io/text_packing.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/minimize/strain_step.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/observables.hpp"
#include "jamrheo/physics/rattlers.hpp"
#include "jamrheo/protocol/contact_episodes.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::cli {
namespace {

/// Fail early, before any computation, if `output` cannot be written.
void check_writable(const std::string& output) {
  const std::string probe = output + ".part";
  std::ofstream f(probe);
  if (!f)
    throw FileError(
        fmt::format("{}: cannot write the output here (does the folder exist and is it writable?)", output));
  f.close();
  std::remove(probe.c_str());
}

void print_observables(const State& s, const physics::PackingObservables& o) {
  fmt::print("  N                 {}\n", s.size());
  fmt::print("  box               {:.10g} x {:.10g}, shear strain gamma = {:.10g}\n", s.box.Lx(), s.box.Ly(),
             s.box.gamma());
  fmt::print("  pressure p        {:.10e}\n", o.p);
  fmt::print("  shear stress      {:.3e}  (sigma_xy / p = {:.3e})\n", o.sigma_xy, o.p != 0 ? o.sigma_xy / o.p : 0.0);
  fmt::print("  packing fraction  {:.10f}\n", o.phi);
  fmt::print("  contacts          {} ({} between non-rattlers)\n", o.contacts, o.net.contacts_backbone);
  fmt::print("  z, delta z        {:.6f}, {:.6f}  (rattlers excluded, z_c = 4)\n", o.net.z, o.net.delta_z);
  fmt::print("  rattlers          {}\n", o.net.n_rattlers);
  fmt::print("  energy            {:.10e}\n", o.energy);
  fmt::print("  residual max|F|   {:.3e}  ({:.3e} of the mean contact force)\n", o.max_force,
             o.mean_force > 0 ? o.max_force / o.mean_force : 0.0);
}

}  // namespace

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv) {
  check_writable(output);
  const minimize::PrepareOptions p = protocol::prepare_from(opt);
  const auto r = minimize::prepare_packing(p);

  const auto o = physics::observe_packing(r.state, p.alpha);
  io::Summary sum;
  sum.add("pressure_target", p.pressure);
  sum.add("p", o.p);
  sum.add("phi", o.phi);
  sum.add("z", o.net.z);
  sum.add("delta_z", o.net.delta_z);
  sum.add("n_rattlers", static_cast<std::int64_t>(o.net.n_rattlers));
  sum.add("energy", o.energy);
  sum.add("max_force", o.max_force);
  sum.add("max_force_rel", o.max_force / o.mean_force);
  sum.add("sigma_xy", o.sigma_xy);
  sum.add("G0", r.modulus.G0);
  sum.add("G_affine", r.modulus.G_affine);
  sum.add("fire_iterations", static_cast<std::int64_t>(r.fire_iterations));
  sum.add("newton_iterations", static_cast<std::int64_t>(r.newton_iterations));
  sum.add("seconds", r.seconds);
  for (bool b : o.net.rattler) sum.rattler.push_back(b ? 1 : 0);
  io::Meta meta{argv, opt.to_toml(), opt.file_text(), opt.get_int("seed")};
  io::write_packing(output, r.state, p.alpha, &sum, meta);

  fmt::print("prepared {} (alpha = {}, seed = {}, target pressure {:.6g})\n", output, p.alpha, p.seed, p.pressure);
  print_observables(r.state, o);
  fmt::print("  |p - P| / P       {:.3e}\n", std::abs(o.p - p.pressure) / p.pressure);
  fmt::print("  G0 (Hessian)      {:.10e}   affine {:.6e}\n", r.modulus.G0, r.modulus.G_affine);
  fmt::print("  minimiser         {} FIRE + {} Newton iterations ({} rounds), {:.3f} s\n", r.fire_iterations,
             r.newton_iterations, r.attempts, r.seconds);
  return kExitOk;
}

int run_info(const std::string& path) {
  const auto d = io::read_packing(path);
  fmt::print("{}\n", path);
  print_observables(d.state, physics::observe_packing(d.state, d.alpha));
  fmt::print("  alpha             {}\n", d.alpha);
  if (d.summary) {
    const auto& s = *d.summary;
    if (s.count("pressure_target")) fmt::print("  target pressure   {:.6g}\n", s.at("pressure_target"));
    if (s.count("G0")) fmt::print("  G0 (Hessian)      {:.10e}\n", s.at("G0"));
    if (s.count("seconds"))
      fmt::print("  prepared in       {:.3f} s ({:.0f} FIRE + {:.0f} Newton iterations)\n", s.at("seconds"),
                 s.count("fire_iterations") ? s.at("fire_iterations") : 0.0,
                 s.count("newton_iterations") ? s.at("newton_iterations") : 0.0);
  }
  if (d.meta.seed >= 0) fmt::print("  seed              {}\n", d.meta.seed);
  return kExitOk;
}

int run_modulus(const std::string& path, double dgamma) {
  const auto d = io::read_packing(path);
  const physics::PowerLawContact law{d.alpha, 1.0};
  const auto o = physics::observe_packing(d.state, d.alpha);
  if (o.max_force > 1e-9 * o.mean_force && o.max_force > 1e-12)
    fmt::print(stderr, "warning: {} is not at a force minimum (max|F| = {:.3e}); G0 assumes one\n", path, o.max_force);
  physics::require_jammed(d.state, path, "modulus");
  const auto h = physics::shear_modulus_hessian(d.state, law);
  const auto st = minimize::shear_modulus_step(d.state, law, dgamma);
  fmt::print("{}\n", path);
  fmt::print("  G0 (Hessian: affine - non-affine)   {:.12e}   (affine {:.6e}, rattlers {})\n", h.G0, h.G_affine,
             h.n_rattlers);
  fmt::print("  G0 (step +/-{:.1e}, re-minimised)   {:.12e}   (Newton iterations {}, max|F| {:.2e})\n", dgamma, st.G0,
             st.newton_iterations, st.max_force);
  fmt::print("  relative difference                 {:.3e}\n", std::abs(st.G0 - h.G0) / std::abs(h.G0));
  if (st.contacts_changed)
    fmt::print("  note: the step made or broke a contact; the two need not agree (use a smaller --dgamma)\n");
  if (!st.converged) {
    fmt::print(stderr, "error: re-minimisation after the strain step did not converge (max|F| = {:.3e})\n",
               st.max_force);
    return kExitConvergence;
  }
  return kExitOk;
}

int run_export(const std::string& path, const std::string& output) {
  const auto d = io::read_packing(path);
  io::write_text_packing(output, d.state, d.alpha);
  fmt::print("wrote {} disks to {}\n", d.state.size(), output);
  return kExitOk;
}

int run_import(const std::string& path, const std::string& output, const std::string& argv) {
  check_writable(output);
  const auto d = io::read_text_packing(path);
  io::Meta meta;
  meta.argv = argv;
  io::write_packing(output, d.state, d.alpha, nullptr, meta);
  fmt::print("imported {} disks from {} into {}\n", d.state.size(), path, output);
  return kExitOk;
}

namespace {

void print_relax_summary(const std::string& output, const protocol::RelaxRun& r) {
  fmt::print("{}: {} ({})\n", output, name(r.status), name(r.options.integrator));
  if (protocol::is_startup(r.options) && !r.samples.empty()) {
    const auto& first = r.samples.front();
    const auto& last = r.samples.back();
    fmt::print("  gamma_dot         {:.3e} / tau0, G0 (Hessian) {:.10e}\n", protocol::strain_rate(r.options), r.G0);
    fmt::print("  sigma/(G0 gamma)  {:.8f} at gamma = {:.3e};  {:.8f} at gamma = {:.3e}\n", first.G_r / r.G0,
               first.gamma, last.G_r / r.G0, last.gamma);
    fmt::print("  sigma_xy          {:.6e} (viscous part {:.3e}), p = {:.6e}\n", last.sigma_xy, last.sigma_xy_viscous,
               last.p);
    fmt::print("  n_cc              {:.4f} ({} made, {} broken against t = 0)\n",
               protocol::contact_change_density(last.n_make, last.n_break, r.u_build.size()), last.n_make,
               last.n_break);
  } else if (!r.samples.empty()) {
    const auto& first = r.samples.size() > 1 ? r.samples[1] : r.samples[0];
    const auto& last = r.samples.back();
    fmt::print("  gamma0            {:.3e}\n", protocol::strain_at(r.options, 0.0));
    fmt::print("  G_r(0)            {:.10e}   (affine modulus from the Hessian {:.10e})\n", r.samples[0].G_r,
               r.G_affine);
    fmt::print("  G_r({:.3g})       {:.10e}\n", first.t, first.G_r);
    fmt::print("  G_r({:.3g})       {:.10e}\n", last.t, last.G_r);
    fmt::print("  G0 (Hessian)      {:.10e}   G_r(t_end) / G0 - 1 = {:.3e}\n", r.G0, last.G_r / r.G0 - 1.0);
    fmt::print("  pressure          {:.10e} (before the step {:.10e})\n", last.p, r.p_pre);
  }
  long makes = 0, breaks = 0;
  for (const auto& e : r.events) (e.kind > 0 ? makes : breaks)++;
  fmt::print(
      "  contact events    {} ({} makes, {} breaks; {} pairs given up as grazing, {} crossings caught at "
      "restarts)\n",
      r.events.size(), makes, breaks, r.sliding_pairs, r.missed_crossings);
  const auto& c = r.solver;
  if (r.options.integrator == integrate::IntegratorKind::kVerlet)
    fmt::print("  Verlet            {} steps of dt = {}\n", r.verlet_steps, r.options.dt);
  else
    fmt::print(
        "  {:<17} {} steps, {} RHS, {} setups ({} symbolic), {} Newton iterations, {} error-test "
        "and {} convergence failures, {} order reductions, {} restarts\n",
        r.options.integrator == integrate::IntegratorKind::kEsdirk ? "ARKODE ESDIRK" : "CVODE BDF", c.steps,
        c.rhs_evals, c.linear_setups, c.analyses, c.nonlinear_iterations, c.error_test_failures, c.nonlinear_failures,
        c.order_reductions, c.restarts);
  fmt::print("  wall time         {:.2f} s{}\n", r.wall,
             r.events.empty() || r.wall <= 0
                 ? ""
                 : fmt::format(" ({:.0f} events per second)", static_cast<double>(r.events.size()) / r.wall));
  if (!r.message.empty()) fmt::print("  note              {}\n", r.message);
}

}  // namespace

int run_relax(const std::string& packing_path, protocol::Options opt, const std::string& output, bool resume,
              const std::string& argv, const std::vector<std::string>& cli_overrides) {
  State packing;
  double alpha = 2.0;
  protocol::RelaxRun run;
  io::Meta meta;
  if (resume) {
    if (!std::filesystem::exists(output))
      throw FileError(fmt::format("{}: --resume needs the output file of an earlier run, and there is none", output));
    auto d = io::read_relax(output);
    if (protocol::complete(d.run.status)) {
      fmt::print("{}: already {}; nothing to resume\n", output, name(d.run.status));
      return kExitOk;
    }
    if (d.run.y.size() == 0) throw FileError(fmt::format("{}: has no /checkpoint to resume from", output));
    opt.load_text(d.meta.protocol, output + ":/meta/protocol");
    const protocol::Options stored = opt;
    for (const auto& a : cli_overrides) opt.set_assignment(a, "command line");
    protocol::check_resume(stored, opt, output);
    packing = d.packing;
    alpha = d.alpha;
    run = std::move(d.run);
    run.status = protocol::RunStatus::kRunning;
    run.message.clear();
    meta = d.meta;
    meta.argv += " ; resumed: " + argv;
  } else {
    check_writable(output);
    auto d = io::read_packing(packing_path);
    physics::require_jammed(d.state, packing_path, opt.has("gamma_dot") ? "startup" : "relax");
    packing = d.state;
    alpha = d.alpha;
    meta.argv = argv;
    meta.seed = d.meta.seed;
  }
  const std::string origin = resume ? output : "relax options";
  run.options = protocol::relax_from(opt, origin);
  meta.protocol = opt.to_toml();
  if (!resume) meta.protocol_file = opt.file_text();
  if (run.options.integrator == integrate::IntegratorKind::kModes && packing.size() > 1024)
    throw InputError(
        fmt::format("integrator = 'modes' diagonalises a dense {0} x {0} matrix; N = {1} is beyond "
                    "its range (N <= 1024); use cvode with dynamics = 'linearised'",
                    5 * packing.size(), packing.size()));
  if (run.options.integrator == integrate::IntegratorKind::kVerlet && run.options.dt > 0.034)
    fmt::print(stderr, "warning: Verlet dt = {} is beyond its stability limit (~0.034 tau0)\n", run.options.dt);

  const StopSignalGuard stop_guard;
  const bool tty = isatty(STDERR_FILENO) != 0;
  protocol::RelaxCallbacks cb;
  cb.should_stop = [] { return StopSignalGuard::requested(); };
  cb.checkpoint = [&](const protocol::RelaxRun& r) { io::write_relax(output, packing, alpha, r, meta); };
  if (tty) {
    cb.progress = [&](const protocol::RelaxRun& r) {
      const double t_min = protocol::first_output_time(r.options);
      const double lt = std::log10(std::max(r.t, t_min) / t_min);
      const double lt_end = std::log10(protocol::last_output_time(r.options) / t_min);
      const double eta = lt > 0 ? r.wall * (lt_end - lt) / lt : 0.0;
      fmt::print(stderr, "\rrelax: t = {:.3e} tau0 (decade {:.1f} of {:.1f}), {} events, {:.0f} s, ETA {:.0f} s   ",
                 r.t, lt, lt_end, r.events.size(), r.wall, eta);
    };
  }
  try {
    protocol::relax(packing, alpha, run, cb);
  } catch (const ConvergenceError&) {
    if (tty) fmt::print(stderr, "\n");
    fmt::print(stderr, "the data up to t = {:.6e} are in {} (status failed)\n", run.t, output);
    throw;
  }
  if (tty) fmt::print(stderr, "\n");
  if (run.status == protocol::RunStatus::kInterrupted) {
    io::write_relax(output, packing, alpha, run, meta);
    fmt::print(stderr, "jamrheo: interrupted at t = {:.6e}; {} holds everything so far; continue with --resume\n",
               run.t, output);
    return kExitInterrupted;
  }
  print_relax_summary(output, run);
  return kExitOk;
}

int run_events(const std::string& path, const EventFilter& flt) {
  const auto d = io::read_relax(path);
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
    if (flt.kind == "make" && kind <= 0) return false;
    if (flt.kind == "break" && kind >= 0) return false;
    if (t < flt.t_min || t > flt.t_max) return false;
    if (flt.particle >= 0 && i != flt.particle && j != flt.particle) return false;
    ++matched;
    if (flt.limit >= 0 && shown >= flt.limit) return false;
    ++shown;
    return true;
  };
  for (const auto& e : E) {
    (e.kind > 0 ? makes : breaks)++;
    grazes += e.graze;
  }
  if (flt.view == "crossings") {
    fmt::print("# {}: {} contact crossings (status {})\n", path, E.size(), name(d.run.status));
    fmt::print("# {:>14} {:>12} {:>6} {:>6} {:>6} {:>12} {:>5} {:>11}\n", "t", "gamma", "i", "j", "kind", "ddelta/dt",
               "graze", "excursion");
    for (const auto& e : E)
      if (pass(e.t, e.i, e.j, e.kind))
        fmt::print("  {:>14.8e} {:>12.4e} {:>6} {:>6} {:>6} {:>12.4e} {:>5} {:>11.3e}\n", e.t, e.gamma, e.i, e.j,
                   e.kind > 0 ? "make" : "break", e.rate, e.graze, e.excursion);
  } else {
    fmt::print("# {}: {} contact crossings in {} episodes (band |delta| < {:.3e}; status {})\n", path, E.size(),
               episodes.size(), band, name(d.run.status));
    // A change is located at the episode's last crossing (t_end); columns 1-7, crossings the 6th.
    fmt::print("# {:>14} {:>14} {:>12} {:>6} {:>6} {:>9} {:>7}\n", "t_start", "t_end", "gamma_end", "i", "j",
               "crossings", "change");
    for (const auto& ep : episodes)
      if (pass(ep.t_start, ep.i, ep.j, ep.change))
        fmt::print("  {:>14.8e} {:>14.8e} {:>12.4e} {:>6} {:>6} {:>9} {:>7}\n", ep.t_start, ep.t_end, ep.gamma_end,
                   ep.i, ep.j, ep.crossings,
                   ep.change > 0   ? "make"
                   : ep.change < 0 ? "break"
                                   : "none");
  }
  if (matched > shown) fmt::print("# ... {} more matching lines (raise --limit to see them)\n", matched - shown);
  long made = 0, broken = 0, grazing = 0, grazing_crossings = 0;
  for (const auto& ep : episodes) {
    if (ep.change > 0) ++made;
    if (ep.change < 0) ++broken;
    if (ep.crossings > 1) {
      ++grazing;
      grazing_crossings += ep.crossings;
    }
  }
  fmt::print(
      "# summary: {} makes, {} breaks ({} crossings, {} within a decade of the pair's previous one); {} match "
      "the filter\n",
      makes, breaks, E.size(), grazes, matched);
  fmt::print(
      "# episodes: {} physical changes ({} made, {} broken) and {} grazing episodes ({} crossings), with "
      "|delta| band {:.3e} ({:.1e} x the mean overlap {:.4e})\n",
      made + broken, made, broken, grazing, grazing_crossings, band, mean_overlap > 0 ? band / mean_overlap : 0.0,
      mean_overlap);
  if (!E.empty())
    fmt::print("# first contact change at t = {:.8e} tau0, strain {:.4e} ({} of pair {}-{})\n", E.front().t,
               E.front().gamma, E.front().kind > 0 ? "make" : "break", E.front().i, E.front().j);
  else
    fmt::print("# no contact changed\n");
  return kExitOk;
}

int run_quasistatic(const std::string& packing_path, const protocol::Options& opt, const std::string& output,
                    const std::string& argv) {
  check_writable(output);
  const auto d = io::read_packing(packing_path);
  physics::require_jammed(d.state, packing_path, "quasistatic");
  protocol::QuasistaticRun run;
  run.options = protocol::quasistatic_from(opt, "quasistatic options");
  const auto& o = run.options;
  io::Meta meta{argv, opt.to_toml(), opt.file_text(), d.meta.seed};
  const StopSignalGuard stop_guard;
  auto save = [&](const protocol::QuasistaticRun& r) { io::write_quasistatic(output, d.state, d.alpha, r, meta); };
  protocol::quasistatic(d.state, d.alpha, run, save, [] { return StopSignalGuard::requested(); });
  save(run);
  if (run.status == protocol::RunStatus::kInterrupted) {
    fmt::print(stderr, "jamrheo: {}; {} holds the steps so far\n", run.message, output);
    return kExitInterrupted;
  }
  const auto& last = run.steps.back();
  long fire = 0, newton = 0;
  for (const auto& st : run.steps) {
    fire += st.fire_iterations;
    newton += st.newton_iterations;
  }
  fmt::print("{}: {} ({} schedule, {} strains to gamma = {:.4g})\n", output, name(run.status), name(o.schedule),
             run.steps.size() - 1, last.gamma);
  fmt::print("  G0 (Hessian)            {:.10e}\n", run.G0);
  if (run.steps.size() > 1)
    fmt::print("  first step              gamma = {:.3e}: sigma / (G0 gamma) = {:.10f}\n", run.steps[1].gamma,
               run.steps[1].dsigma_xy / (run.G0 * run.steps[1].gamma));
  fmt::print("  final                   sigma_xy = {:.6e}, sigma / (G0 gamma) = {:.6f}, p = {:.6e}\n", last.sigma_xy,
             last.dsigma_xy / (run.G0 * last.gamma), last.p);
  fmt::print(
      "  contact changes         n_cc = {:.4f} ({} made, {} broken against gamma = 0); first at gamma = "
      "{:.4e}\n",
      last.n_cc, last.n_make, last.n_break, run.first_change_gamma);
  fmt::print("  plastic events          {}\n", run.plastic_events);
  if (run.unjammed_steps > 0)
    fmt::print(
        "  unjammed                at {} of the strains, first at gamma = {:.4e}: no contact carried load there "
        "(the pressure is too low for this strain; the stress is zero)\n",
        run.unjammed_steps, run.first_unjammed_gamma);
  fmt::print("  minimiser               {} FIRE + {} Newton iterations, {:.2f} s\n", fire, newton, run.wall);
  return kExitOk;
}

}  // namespace jamrheo::cli
