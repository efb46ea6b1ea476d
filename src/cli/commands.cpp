#include "commands.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/io/text_packing.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/rattlers.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::cli {
namespace {

using T = protocol::OptionSpec::Type;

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

/// Live observables of a state: what `info` prints for any packing, prepared or imported.
struct Observables {
  double p, sigma_xy, phi, energy, max_force, mean_force;
  physics::ContactNetwork net;
  std::size_t contacts;
};

Observables observe(const State& s, double alpha) {
  neighbor::VerletCache nl;
  nl.update(s);
  const physics::PowerLawContact law{alpha, 1.0};
  const auto f = physics::compute_forces(s, nl.list(), law);
  const Mat2 sigma = f.stress(s.box.area());
  return {physics::pressure(sigma),
          sigma(0, 1),
          s.packing_fraction(),
          f.energy,
          f.max_force,
          f.mean_contact_force,
          physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list())),
          f.contacts};
}

/// Refuses a packing below jamming before a protocol that measures its rigidity starts.
void require_jammed(const State& s, const std::string& source, const std::string& what) {
  neighbor::VerletCache nl;
  nl.update(s);
  if (!physics::is_jammed(physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()))))
    throw InputError(physics::not_jammed_message(source, what, s.size()));
}

void print_observables(const State& s, const Observables& o) {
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

protocol::Options prepare_options() {
  return protocol::Options(
      "prepare",
      {
          {"N", T::kInt, "256", 2, 1e7, "", "number of disks (50:50 bidisperse, diameter ratio 1.4)"},
          {"pressure", T::kReal, "1e-3", 0, 1, "k0", "target pressure p", true},
          {"alpha", T::kReal, "2", 2, 10, "", "contact-law exponent: 2 harmonic, 2.5 Hertzian"},
          {"seed", T::kInt, "1", 0, 9007199254740991.0, "", "seed of the random initial positions (below 2^53)"},
          {"phi_init", T::kReal, "0.86", 0.05, 0.95, "", "area fraction of the random initial state"},
          {"fire_tol", T::kReal, "1e-4", 1e-14, 1, "", "FIRE hands over to Newton at max|F| < fire_tol p", true},
          {"pressure_tol", T::kReal, "1e-9", 1e-15, 1e-6, "", "final |p - P| / P"},
          {"shear_tol", T::kReal, "1e-9", 1e-15, 1e-6, "", "final |sigma_xy| / P"},
          {"max_fire_iterations", T::kInt, "50000000", 1, 1e12, "", "FIRE iteration budget"},
          {"skin", T::kReal, "0.3", 0, 1, "mean diameter", "neighbour-list skin", true},
          {"anneal_from", T::kReal, "1e-3", 0, 1, "k0",
           "below this pressure, start jammed at anneal_from and lower the target a decade at a time (0: quench "
           "directly)"},
      });
}

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv) {
  check_writable(output);
  minimize::PrepareOptions p;
  p.N = static_cast<std::size_t>(opt.get_int("N"));
  p.pressure = opt.get_real("pressure");
  p.alpha = opt.get_real("alpha");
  p.seed = static_cast<std::uint64_t>(opt.get_int("seed"));
  p.phi_init = opt.get_real("phi_init");
  p.fire_tol = opt.get_real("fire_tol");
  p.pressure_tol = opt.get_real("pressure_tol");
  p.shear_tol = opt.get_real("shear_tol");
  p.max_fire_iterations = static_cast<std::size_t>(opt.get_int("max_fire_iterations"));
  p.skin = opt.get_real("skin");
  p.anneal_from = opt.get_real("anneal_from");
  const auto r = minimize::prepare_packing(p);

  const auto o = observe(r.state, p.alpha);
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
  print_observables(d.state, observe(d.state, d.alpha));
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
  const auto o = observe(d.state, d.alpha);
  if (o.max_force > 1e-9 * o.mean_force && o.max_force > 1e-12)
    fmt::print(stderr, "warning: {} is not at a force minimum (max|F| = {:.3e}); G0 assumes one\n", path, o.max_force);
  require_jammed(d.state, path, "modulus");
  const auto h = physics::shear_modulus_hessian(d.state, law);
  const auto st = physics::shear_modulus_step(d.state, law, dgamma);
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

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

bool has_key(const protocol::Options& opt, const std::string& key) {
  for (const auto& s : opt.specs())
    if (s.key == key) return true;
  return false;
}

protocol::RelaxOptions relax_values(const protocol::Options& opt, const std::string& origin) {
  protocol::RelaxOptions r;
  if (has_key(opt, "gamma_dot")) {
    // Start-up: outputs log-spaced in strain, gamma = gamma_dot t.
    r.gamma_dot = opt.get_real("gamma_dot");
    const double g_min = opt.get_real("gamma_min"), g_max = opt.get_real("gamma_max");
    if (g_max <= g_min)
      throw InputError(fmt::format("{}: gamma_max = {} must be larger than gamma_min = {}", origin, g_max, g_min));
    r.t_min = g_min / r.gamma_dot;
    r.t_end = g_max / r.gamma_dot;
    r.gamma0 = g_max;
  } else {
    r.gamma0 = opt.get_real("gamma0");
    r.t_min = opt.get_real("t_min");
    r.t_end = opt.get_real("t_end");
  }
  if (r.t_end <= r.t_min)
    throw InputError(fmt::format("{}: t_end = {} must be larger than t_min = {}", origin, r.t_end, r.t_min));
  r.samples_per_decade = static_cast<int>(opt.get_int("samples_per_decade"));
  r.integrator = opt.get_string("integrator");
  if (r.integrator != "cvode" && r.integrator != "esdirk" && r.integrator != "verlet" && r.integrator != "modes")
    throw InputError(
        fmt::format("{}: integrator = '{}' (allowed: cvode, esdirk, verlet, modes)", origin, r.integrator));
  if (r.integrator == "esdirk" && has_key(opt, "max_order") && opt.get_int("max_order") < 3)
    throw InputError(fmt::format("{}: max_order = {} with integrator = 'esdirk' (allowed: 3, 4, 5, the order of the "
                                 "ESDIRK table)",
                                 origin, opt.get_int("max_order")));
  r.rtol = opt.get_real("rtol");
  r.atol_scale = opt.get_real("atol_scale");
  r.max_order = static_cast<int>(opt.get_int("max_order"));
  r.stability_limit_detection = opt.get_bool("stability_limit_detection");
  r.event_continue_tol = opt.get_real("event_continue_tol");
  r.event_targeting = opt.get_bool("event_targeting");
  r.event_target_overshoot = opt.get_real("event_target_overshoot");
  r.linear_solver = opt.get_string("linear_solver");
  if (r.linear_solver != "ldlt" && r.linear_solver != "pcg")
    throw InputError(fmt::format("{}: linear_solver = '{}' (allowed: ldlt, pcg)", origin, r.linear_solver));
  r.setup_delta_gamma = opt.get_real("setup_delta_gamma");
  r.setup_frequency = opt.get_int("setup_frequency");
  r.dt = opt.get_real("dt");
  r.scene.spins = opt.get_bool("spins");
  r.scene.kinetic_stress = opt.get_bool("kinetic_stress");
  r.scene.events = opt.get_bool("events");
  const auto dyn = has_key(opt, "dynamics") ? opt.get_string("dynamics") : std::string("full");
  if (dyn != "full" && dyn != "linearised")
    throw InputError(fmt::format("{}: dynamics = '{}' (allowed: full, linearised)", origin, dyn));
  r.scene.linearised = dyn == "linearised";
  if (r.integrator == "modes" && !r.scene.linearised)
    throw InputError(
        fmt::format("{}: integrator = 'modes' solves the linearised dynamics exactly; it needs "
                    "dynamics = 'linearised'",
                    origin));
  r.scene.skin = opt.get_real("skin");
  r.scene.subtract_residual_forces = opt.get_bool("subtract_residual_forces");
  if (has_key(opt, "stop_when_relaxed")) {
    r.stop_when_relaxed = opt.get_bool("stop_when_relaxed");
    r.relaxed_tol = opt.get_real("relaxed_tol");
  }
  r.max_pair_events = opt.get_int("max_pair_events");
  r.checkpoint_interval = opt.get_real("checkpoint_interval");
  r.max_steps = opt.get_int("max_steps");
  return r;
}

void print_relax_summary(const std::string& output, const protocol::RelaxRun& r) {
  fmt::print("{}: {} ({})\n", output, r.status, r.options.integrator);
  if (r.options.gamma_dot > 0.0 && !r.samples.empty()) {
    const auto& first = r.samples.front();
    const auto& last = r.samples.back();
    const double N = static_cast<double>(r.u_build.size());
    fmt::print("  gamma_dot         {:.3e} / tau0, G0 (Hessian) {:.10e}\n", r.options.gamma_dot, r.G0);
    fmt::print("  sigma/(G0 gamma)  {:.8f} at gamma = {:.3e};  {:.8f} at gamma = {:.3e}\n", first.G_r / r.G0,
               first.gamma, last.G_r / r.G0, last.gamma);
    fmt::print("  sigma_xy          {:.6e} (viscous part {:.3e}), p = {:.6e}\n", last.sigma_xy, last.sigma_xy_viscous,
               last.p);
    fmt::print("  n_cc              {:.4f} ({} made, {} broken against t = 0)\n",
               static_cast<double>(last.n_make + last.n_break) / N, last.n_make, last.n_break);
  } else if (!r.samples.empty()) {
    const auto& first = r.samples.size() > 1 ? r.samples[1] : r.samples[0];
    const auto& last = r.samples.back();
    fmt::print("  gamma0            {:.3e}\n", r.options.gamma0);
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
  const auto& c = r.cvode;
  if (r.options.integrator == "verlet")
    fmt::print("  Verlet            {} steps of dt = {}\n", r.verlet_steps, r.options.dt);
  else
    fmt::print(
        "  {:<17} {} steps, {} RHS, {} setups ({} symbolic), {} Newton iterations, {} error-test "
        "and {} convergence failures, {} order reductions, {} restarts\n",
        r.options.integrator == "esdirk" ? "ARKODE ESDIRK" : "CVODE BDF", c.steps, c.rhs_evals, c.linear_setups, c.analyses, c.nonlinear_iterations, c.error_test_failures,
        c.nonlinear_failures, c.order_reductions, c.restarts);
  fmt::print("  wall time         {:.2f} s{}\n", r.wall,
             r.events.empty() || r.wall <= 0
                 ? ""
                 : fmt::format(" ({:.0f} events per second)", static_cast<double>(r.events.size()) / r.wall));
  if (!r.message.empty()) fmt::print("  note              {}\n", r.message);
}

}  // namespace

protocol::Options relax_options() {
  return protocol::Options(
      "relax",
      {
          {"gamma0", T::kReal, "1e-6", 1e-12, 0.5, "", "step strain", false},
          {"t_min", T::kReal, "0.01", 0, 1e6, "tau0", "first output time after t = 0", true},
          {"t_end", T::kReal, "1e5", 0, 1e12, "tau0", "last output time", true},
          {"samples_per_decade", T::kInt, "20", 1, 1000, "", "log-spaced outputs per decade of time"},
          {"integrator", T::kString, "cvode", 0, 0, "",
           "cvode (BDF, adaptive order), esdirk (ARKODE one-step ESDIRK: keeps its step size at contact events), "
           "verlet (reference, fixed dt) or modes (exact linear response, dense, N up to ~1000)"},
          {"rtol", T::kReal, "1e-8", 1e-14, 1e-2, "", "CVODE relative tolerance"},
          {"atol_scale", T::kReal, "1", 0, 1e6, "", "absolute tolerance = atol_scale * rtol * gamma0", true},
          {"max_order", T::kInt, "5", 1, 5, "", "cvode: highest BDF order; esdirk: order of the table (3, 4, 5)"},
          {"stability_limit_detection", T::kBool, "true", 0, 0, "", "CVODE's BDF stability-limit detection"},
          {"event_continue_tol", T::kReal, "0", 0, 1e3, "",
           "at a contact event keep the integrator's history when the error of having stepped past it with the "
           "old contacts is below this, in units of the local error test (0: restart at every event)"},
          {"event_targeting", T::kBool, "false", 0, 0, "",
           "end steps just past the crossing the overlaps' rates predict, so that an event is overshot by little"},
          {"event_target_overshoot", T::kReal, "0.01", 1e-6, 1, "", "aim past the predicted crossing by this fraction of the time to it"},
          {"linear_solver", T::kString, "ldlt", 0, 0, "",
           "Newton systems: ldlt (a sparse factorisation at each setup) or pcg (conjugate gradients preconditioned "
           "by the last factorisation: a change of step size needs no new one)"},
          {"setup_delta_gamma", T::kReal, "0", 0, 1e6, "",
           "relative change of the Newton matrix's step coefficient that calls a new setup (0: the solver's default)"},
          {"setup_frequency", T::kInt, "0", 0, 1e9, "", "steps between Newton-matrix setups at most (0: the solver's default, 20)"},
          {"dt", T::kReal, "0.01", 0, 1, "tau0", "Verlet time step (stable below ~0.034)", true},
          {"spins", T::kBool, "true", 0, 0, "", "disks rotate (spin terms in the contact velocity)"},
          {"kinetic_stress", T::kBool, "true", 0, 0, "", "kinetic term of the stress"},
          {"events", T::kBool, "true", 0, 0, "", "locate contact changes by root finding and log them"},
          {"dynamics", T::kString, "full", 0, 0, "", "full, or linearised about the strained packing"},
          {"skin", T::kReal, "0.3", 0, 1, "mean diameter", "neighbour-list skin", true},
          {"subtract_residual_forces", T::kBool, "false", 0, 0, "",
           "treat the packing as an exact equilibrium (its residual forces drive no motion)"},
          {"stop_when_relaxed", T::kBool, "false", 0, 0, "", "stop once G_r changes by < relaxed_tol per decade"},
          {"relaxed_tol", T::kReal, "1e-7", 0, 1, "", "relative change of G_r over a decade that counts as relaxed",
           true},
          {"max_pair_events", T::kInt, "20", 1, 1e9, "",
           "crossings of one pair within a decade of time before its root function is retired (grazing)"},
          {"checkpoint_interval", T::kReal, "600", 0, 1e9, "s", "wall time between checkpoints (0: none)"},
          {"max_steps", T::kInt, "0", 0, 9e15, "", "integrator step budget (0: none); spending it is a failure"},
      });
}

protocol::Options startup_options() {
  std::vector<protocol::OptionSpec> specs{
      {"gamma_dot", T::kReal, "1e-6", 1e-14, 1, "1 / tau0", "imposed strain rate", false},
      {"gamma_min", T::kReal, "1e-6", 0, 10, "", "first output strain", true},
      {"gamma_max", T::kReal, "0.1", 0, 10, "", "final strain", true},
  };
  const auto relax = relax_options();
  for (const auto& s : relax.specs())
    if (s.key != "gamma0" && s.key != "t_min" && s.key != "t_end" && s.key != "stop_when_relaxed" &&
        s.key != "relaxed_tol" && s.key != "dynamics")
      specs.push_back(s);
  return protocol::Options("startup", specs);
}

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
    if (d.run.status == "finished" || d.run.status == "relaxed") {
      fmt::print("{}: already {}; nothing to resume\n", output, d.run.status);
      return kExitOk;
    }
    if (d.run.y.size() == 0) throw FileError(fmt::format("{}: has no /checkpoint to resume from", output));
    opt.load_text(d.meta.protocol, output + ":/meta/protocol");
    for (const auto& a : cli_overrides) opt.set_assignment(a, "command line");
    packing = d.packing;
    alpha = d.alpha;
    run = std::move(d.run);
    run.status = "running";
    run.message.clear();
    meta = d.meta;
    meta.argv += " ; resumed: " + argv;
  } else {
    check_writable(output);
    auto d = io::read_packing(packing_path);
    require_jammed(d.state, packing_path, has_key(opt, "gamma_dot") ? "startup" : "relax");
    packing = d.state;
    alpha = d.alpha;
    meta.argv = argv;
    meta.seed = d.meta.seed;
  }
  const std::string origin = resume ? output : "relax options";
  run.options = relax_values(opt, origin);
  meta.protocol = opt.to_toml();
  if (!resume) meta.protocol_file = opt.file_text();
  if (run.options.integrator == "modes" && packing.size() > 1024)
    throw InputError(
        fmt::format("integrator = 'modes' diagonalises a dense {0} x {0} matrix; N = {1} is beyond "
                    "its range (N <= 1024); use cvode with dynamics = 'linearised'",
                    5 * packing.size(), packing.size()));
  if (run.options.integrator == "verlet" && run.options.dt > 0.034)
    fmt::print(stderr, "warning: Verlet dt = {} is beyond its stability limit (~0.034 tau0)\n", run.options.dt);

  g_stop_signal = 0;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  const bool tty = isatty(STDERR_FILENO) != 0;
  protocol::RelaxCallbacks cb;
  cb.should_stop = [] { return g_stop_signal != 0; };
  cb.checkpoint = [&](const protocol::RelaxRun& r) { io::write_relax(output, packing, alpha, r, meta); };
  if (tty) {
    cb.progress = [&](const protocol::RelaxRun& r) {
      const double lt = std::log10(std::max(r.t, r.options.t_min) / r.options.t_min);
      const double lt_end = std::log10(r.options.t_end / r.options.t_min);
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
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    throw;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (tty) fmt::print(stderr, "\n");
  if (run.status == "interrupted") {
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
  long makes = 0, breaks = 0, grazes = 0, shown = 0, matched = 0;
  fmt::print("# {}: {} contact events (status {})\n", path, E.size(), d.run.status);
  fmt::print("# {:>14} {:>12} {:>6} {:>6} {:>6} {:>12} {:>5}\n", "t", "gamma", "i", "j", "kind", "ddelta/dt", "graze");
  for (const auto& e : E) {
    (e.kind > 0 ? makes : breaks)++;
    grazes += e.graze;
    if (flt.kind == "make" && e.kind < 0) continue;
    if (flt.kind == "break" && e.kind > 0) continue;
    if (e.t < flt.t_min || e.t > flt.t_max) continue;
    if (flt.particle >= 0 && e.i != flt.particle && e.j != flt.particle) continue;
    ++matched;
    if (flt.limit >= 0 && shown >= flt.limit) continue;
    ++shown;
    fmt::print("  {:>14.8e} {:>12.4e} {:>6} {:>6} {:>6} {:>12.4e} {:>5}\n", e.t, e.gamma, e.i, e.j,
               e.kind > 0 ? "make" : "break", e.rate, e.graze);
  }
  if (matched > shown) fmt::print("# ... {} more matching events (raise --limit to see them)\n", matched - shown);
  fmt::print("# summary: {} makes, {} breaks, {} re-crossings within a decade (grazing); {} match the filter\n", makes,
             breaks, grazes, matched);
  if (!E.empty())
    fmt::print("# first contact change at t = {:.8e} tau0, strain {:.4e} ({} of pair {}-{})\n", E.front().t,
               E.front().gamma, E.front().kind > 0 ? "make" : "break", E.front().i, E.front().j);
  else
    fmt::print("# no contact changed\n");
  return kExitOk;
}

protocol::Options quasistatic_options() {
  return protocol::Options(
      "quasistatic",
      {
          {"schedule", T::kString, "log", 0, 0, "", "fixed (equal steps) or log (log-spaced strains)"},
          {"gamma_step", T::kReal, "1e-3", 0, 1, "", "fixed schedule: strain step", true},
          {"gamma_min", T::kReal, "1e-9", 0, 1, "", "log schedule: first strain", true},
          {"gamma_max", T::kReal, "1e-2", 0, 10, "", "final strain", true},
          {"steps", T::kInt, "600", 2, 1e8, "", "log schedule: number of strains"},
          {"fire_tol", T::kReal, "1e-8", 0, 1, "", "FIRE hands over to Newton at max|F| < fire_tol x mean force", true},
          {"max_fire_iterations", T::kInt, "10000000", 1, 1e12, "", "FIRE budget per step"},
          {"plastic_tol", T::kReal, "1e-12", 0, 1, "", "relative energy drop that counts as a plastic event"},
      });
}

int run_quasistatic(const std::string& packing_path, const protocol::Options& opt, const std::string& output,
                    const std::string& argv) {
  check_writable(output);
  const auto d = io::read_packing(packing_path);
  require_jammed(d.state, packing_path, "quasistatic");
  protocol::QuasistaticRun run;
  auto& o = run.options;
  o.schedule = opt.get_string("schedule");
  if (o.schedule != "fixed" && o.schedule != "log")
    throw InputError(fmt::format("quasistatic options: schedule = '{}' (allowed: fixed, log)", o.schedule));
  o.gamma_step = opt.get_real("gamma_step");
  o.gamma_min = opt.get_real("gamma_min");
  o.gamma_max = opt.get_real("gamma_max");
  o.steps = opt.get_int("steps");
  o.fire_tol = opt.get_real("fire_tol");
  o.max_fire_iterations = opt.get_int("max_fire_iterations");
  o.plastic_tol = opt.get_real("plastic_tol");
  if (o.schedule == "log" && o.gamma_min >= o.gamma_max)
    throw InputError(
        fmt::format("quasistatic options: gamma_min = {} must be below gamma_max = {}", o.gamma_min, o.gamma_max));
  io::Meta meta{argv, opt.to_toml(), opt.file_text(), d.meta.seed};
  g_stop_signal = 0;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  auto save = [&](const protocol::QuasistaticRun& r) { io::write_quasistatic(output, d.state, d.alpha, r, meta); };
  protocol::quasistatic(d.state, d.alpha, run, save, [] { return g_stop_signal != 0; });
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  save(run);
  if (run.status == "interrupted") {
    fmt::print(stderr, "jamrheo: {}; {} holds the steps so far\n", run.message, output);
    return kExitInterrupted;
  }
  const auto& last = run.steps.back();
  long fire = 0, newton = 0;
  for (const auto& st : run.steps) {
    fire += st.fire_iterations;
    newton += st.newton_iterations;
  }
  fmt::print("{}: {} ({} schedule, {} strains to gamma = {:.4g})\n", output, run.status, o.schedule,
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
