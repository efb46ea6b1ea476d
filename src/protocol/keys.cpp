#include "jamrheo/protocol/keys.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/integrator.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/key_specs.hpp"

namespace jamrheo::protocol {

namespace {
using T = OptionSpec::Type;
constexpr double kUnbounded = std::numeric_limits<double>::max();
}  // namespace

OptionSpec real_key(const char* key, double def, double lo, double hi, const char* units, std::string help,
                    bool lo_exclusive) {
  return {key, T::kReal, fmt::format("{}", def), lo, hi, units, std::move(help), lo_exclusive};
}
OptionSpec int_key(const char* key, std::int64_t def, double lo, double hi, std::string help) {
  return {key, T::kInt, fmt::format("{}", def), lo, hi, "", std::move(help), false};
}
OptionSpec bool_key(const char* key, bool def, std::string help) {
  return {key, T::kBool, def ? "true" : "false", -kUnbounded, kUnbounded, "", std::move(help), false};
}
OptionSpec text_key(const char* key, std::string_view def, std::string help) {
  return {key, T::kString, std::string(def), -kUnbounded, kUnbounded, "", std::move(help), false};
}
OptionSpec fixed(OptionSpec s) {
  s.fixed_on_resume = true;
  return s;
}

/// The keys every run of the dynamics shares, bound to RelaxOptions (all of them; run_keys takes
/// what a loading chooses).
const Binder<RelaxOptions>& run_key_binder() {
  using R = RelaxOptions;
  static const auto b =
      Binder<R>()
          .integer("samples_per_decade", &R::samples_per_decade, 1, 1000, "log-spaced outputs per decade")
          .fixed()
          .choice(
              "integrator", &R::integrator, [](integrate::IntegratorKind k) { return std::string(name(k)); },
              [](const std::string& v) { return integrate::parse_integrator_kind(v); },
              integrate::integrator_kind_names(),
              "cvode (BDF, adaptive order), esdirk (ARKODE's one-step ESDIRK: keeps its step size at contact events), "
              "verlet (reference, fixed dt) or modes (exact linear response, dense, N up to ~1000)")
          .fixed()
          .real("rtol", &R::rtol, 1e-14, 1e-2, "", "relative tolerance of the stiff integrators")
          .real("atol_scale", &R::atol_scale, 0, 1e6, "",
                "absolute tolerance = atol_scale * rtol * the strain (gamma0, or gamma_max in start-up)", true)
          .integer("max_order", &R::max_order, 1, 5, "highest BDF order (cvode)")
          .boolean("stability_limit_detection", &R::stability_limit_detection, "CVODE's BDF stability-limit detection")
          .choice(
              "linear_solver", &R::linear_solver, [](integrate::LinearSolverKind k) { return std::string(name(k)); },
              [](const std::string& v) { return integrate::parse_linear_solver_kind(v); },
              integrate::linear_solver_kind_names(),
              fmt::format("factorisation of the stiff integrators' Newton systems: simplicial (Eigen's LDL^T), "
                          "supernodal (CHOLMOD's LL^T on the BLAS, faster for large N) or auto (supernodal from "
                          "N = {} disks); the same results to round-off",
                          integrate::kSupernodalUnknowns / 3))
          .fixed()
          .real("dt", &R::dt, 0, 1, "tau0", "Verlet time step (stable below ~0.034)", true)
          .boolean(
              "spins", [](R& r) -> bool& { return r.scene.spins; }, "disks rotate (spin terms in the contact velocity)")
          .fixed()
          .boolean(
              "kinetic_stress", [](R& r) -> bool& { return r.scene.kinetic_stress; }, "kinetic term of the stress")
          .fixed()
          .boolean(
              "events", [](R& r) -> bool& { return r.scene.events; },
              "locate contact changes by root finding and log them")
          .fixed()
          .choice(
              "dynamics", [](R& r) -> bool& { return r.scene.linearised; },
              [](bool linearised) { return std::string(linearised ? "linearised" : "full"); },
              [](const std::string& v) -> std::optional<bool> {
                if (v == "full") return false;
                if (v == "linearised") return true;
                return std::nullopt;
              },
              "full, linearised", "full, or linearised about the strained packing")
          .fixed()
          .real(
              "skin", [](R& r) -> double& { return r.scene.skin; }, 0, 1, "mean diameter", "neighbour-list skin", true)
          .fixed()
          .boolean(
              "subtract_residual_forces", [](R& r) -> bool& { return r.scene.subtract_residual_forces; },
              "treat the packing as an exact equilibrium (its residual forces drive no motion)")
          .fixed()
          .boolean("stop_when_relaxed", &R::stop_when_relaxed, "")
          .real("relaxed_tol", &R::relaxed_tol, 0, 1, "", "", true)
          .boolean("graze_band", &R::graze_band,
                   "a pair given up as grazing engages its dashpot across |delta| < atol (else by the sign of delta)")
          .fixed()
          .real("smooth_band", &R::smooth_band, 0, 1e6, "atol",
                "a pair given up as grazing follows a contact law that is C2 across |delta| < smooth_band * atol, "
                "joined to the real law at the band's edges, and is given up at its first crossing back within "
                "reinstate_band * atol (0: off; excludes graze_band; docs/model.md)")
          .fixed()
          .integer("max_pair_events", &R::max_pair_events, 1, 1e9,
                   "crossings of one pair within a decade of time before its root function is retired (grazing)")
          .fixed()
          .real("reinstate_band", &R::reinstate_band, 0, 1e6, "atol",
                "a pair given up as grazing gets its root function back once |delta| > reinstate_band * atol (0: "
                "never)")
          .fixed()
          .real("hysteresis", &R::hysteresis, 0, 1e6, "atol",
                "a contact breaks when delta falls to -hysteresis * atol and makes when it rises to +hysteresis * atol "
                "(0: both at delta = 0); a pair grazing delta = 0 by less costs no restart, but a rattler touching a "
                "neighbour is carried by it, which biases n_cc upwards (docs/model.md)")
          .fixed()
          .integer("frame_every", &R::frame_every, 0, 1e9,
                   "store a configuration frame (H5MD, /particles) at every k-th output and the last (0: none)")
          .fixed()
          .real("checkpoint_interval", &R::checkpoint_interval, 0, 1e9, "s",
                "wall time between rewrites of the running output (its checkpoint), and at least 99 times a write's "
                "duration (0: only at the start and the end)")
          .integer("max_steps", &R::max_steps, 0, 9e15, "integrator step budget (0: none); spending it is a failure");
  return b;
}

const Binder<OscillationSweep>& sweep_key_binder() {
  using W = OscillationSweep;
  static const auto b =
      Binder<W>()
          .real("omega_max", &W::omega_max, 0, 10, "1 / tau0",
                "frequency sweep: log-spaced frequencies from omega to omega_max (0: omega alone)")
          .integer("omegas_per_decade", &W::omegas_per_decade, 1, 100, "frequency sweep: frequencies per decade")
          .real("gamma0_max", &W::gamma0_max, 0, 0.5, "",
                "amplitude sweep: log-spaced amplitudes from gamma0 to gamma0_max (0: gamma0 alone)")
          .integer("gamma0s_per_decade", &W::gamma0s_per_decade, 1, 100, "amplitude sweep: amplitudes per decade");
  return b;
}

const Binder<minimize::PrepareOptions>& prepare_key_binder() {
  using P = minimize::PrepareOptions;
  static const auto b =
      Binder<P>()
          .integer("N", &P::N, 2, 1e7, "number of disks (50:50 bidisperse, diameter ratio 1.4)")
          .real("pressure", &P::pressure, 0, 1, "k0", "target pressure p", true)
          .real("alpha", &P::alpha, 2, 10, "", "contact-law exponent: 2 harmonic, 2.5 Hertzian")
          .integer("seed", &P::seed, 0, 9007199254740991.0, "seed of the random initial positions (below 2^53)")
          .real("phi_init", &P::phi_init, 0.05, 0.95, "", "area fraction of the random initial state")
          .real("fire_tol", &P::fire_tol, 1e-14, 1, "", "FIRE hands over to Newton at max|F| < fire_tol p", true)
          .real("pressure_tol", &P::pressure_tol, 1e-15, 1e-6, "", "final |p - P| / P")
          .real("shear_tol", &P::shear_tol, 1e-15, 1e-6, "", "final |sigma_xy| / P")
          .integer("max_fire_iterations", &P::max_fire_iterations, 1, 1e12, "FIRE iteration budget")
          .real("skin", &P::skin, 0, 1, "mean diameter", "neighbour-list skin", true)
          .real("anneal_from", &P::anneal_from, 0, 1, "k0",
                "below this pressure, start jammed at anneal_from and lower the target a decade at a time (0: quench "
                "directly)");
  return b;
}

const Binder<QuasistaticOptions>& quasistatic_key_binder() {
  using Q = QuasistaticOptions;
  static const auto b =
      Binder<Q>()
          .choice(
              "schedule", &Q::schedule, [](StrainSchedule s) { return std::string(name(s)); },
              [](const std::string& v) { return parse_strain_schedule(v); }, strain_schedule_names(),
              "fixed (equal steps) or log (log-spaced strains)")
          .real("gamma_step", &Q::gamma_step, 0, 1, "", "fixed schedule: strain step", true)
          .real("gamma_min", &Q::gamma_min, 0, 1, "", "log schedule: first strain", true)
          .real("gamma_max", &Q::gamma_max, 0, 10, "", "final strain", true)
          .integer("steps", &Q::steps, 2, 1e8, "log schedule: number of strains")
          .real("fire_tol", &Q::fire_tol, 0, 1, "", "FIRE hands over to Newton at max|F| < fire_tol x mean force", true)
          .integer("max_fire_iterations", &Q::max_fire_iterations, 1, 1e12, "FIRE budget per step")
          .real("plastic_tol", &Q::plastic_tol, 0, 1, "", "relative energy drop that counts as a plastic event")
          .integer("frame_every", &Q::frame_every, 0, 1e9,
                   "store a configuration frame (H5MD, /particles) at every k-th strain and the last (0: none)")
          .boolean("soft_modes", &Q::soft_modes,
                   "at every strain the lowest non-trivial Hessian eigenvalue (how near the packing is to an "
                   "instability)");
  return b;
}

std::vector<OptionSpec> run_keys(const RunKeyChoices& c) {
  std::vector<OptionSpec> k;
  for (auto s : run_key_binder().specs()) {
    if (s.key == "samples_per_decade" && !c.samples_per_decade) continue;
    if (s.key == "dynamics" && !c.dynamics) continue;
    if (s.key == "stop_when_relaxed" || s.key == "relaxed_tol") {
      if (c.stop_help.empty()) continue;
      s.help = s.key == "stop_when_relaxed" ? c.stop_help : c.relaxed_help;
    }
    if (s.key == "atol_scale" && !c.atol_help.empty()) s.help = c.atol_help;
    if (s.key == "subtract_residual_forces") {
      s.default_value = c.subtract_residual_forces ? "true" : "false";
      s.help += c.residual_forces_why;
    }
    k.push_back(std::move(s));
  }
  return k;
}

std::vector<OptionSpec> oscillation_sweep_keys() { return sweep_key_binder().specs(); }

Options loading_table(std::string_view protocol, std::vector<OptionSpec> own, const RunKeyChoices& c) {
  for (auto& s : run_keys(c)) own.push_back(std::move(s));
  return Options(std::string(protocol), std::move(own));
}

Options prepare_keys() { return Options("prepare", prepare_key_binder().specs()); }

Options relax_keys() { return StepStrain::keys(); }
Options startup_keys() { return LinearShear::keys(); }
Options reverse_keys() { return ShearReversal::keys(); }
Options oscillate_keys() { return Oscillation::keys(); }
Options creep_keys() { return Creep::keys(); }

namespace {
/// From lo to hi, per_decade per decade, hi included; lo alone when hi is 0.
std::vector<double> log_sweep(double lo, double hi, std::int64_t per_decade) {
  std::vector<double> v{lo};
  if (hi == 0.0) return v;
  const double dec = std::log10(hi / lo);
  const auto n = static_cast<std::int64_t>(std::floor(dec * static_cast<double>(per_decade) + 1e-9));
  for (std::int64_t k = 1; k <= n; ++k)
    v.push_back(lo * std::pow(10.0, static_cast<double>(k) / static_cast<double>(per_decade)));
  if (v.back() < hi * (1.0 - 1e-12)) v.push_back(hi);
  return v;
}
}  // namespace

OscillationSweep oscillation_sweep_from(const Options& opt, const std::string& origin) {
  OscillationSweep sw;
  sweep_key_binder().resolve(opt, sw, origin);
  const double omega = opt.get_real("omega"), gamma0 = opt.get_real("gamma0");
  if (sw.omega_max != 0.0 && sw.omega_max <= omega)
    throw InputError(fmt::format("{}: omega_max = {} must be above omega = {} (or 0: no frequency sweep)", origin,
                                 sw.omega_max, omega));
  if (sw.gamma0_max != 0.0 && sw.gamma0_max <= gamma0)
    throw InputError(fmt::format("{}: gamma0_max = {} must be above gamma0 = {} (or 0: no amplitude sweep)", origin,
                                 sw.gamma0_max, gamma0));
  for (double g : log_sweep(gamma0, sw.gamma0_max, sw.gamma0s_per_decade))
    for (double w : log_sweep(omega, sw.omega_max, sw.omegas_per_decade)) sw.points.push_back({w, g});
  return sw;
}

Options quasistatic_keys() { return Options("quasistatic", quasistatic_key_binder().specs()); }

minimize::PrepareOptions prepare_from(const Options& o) {
  minimize::PrepareOptions p;
  prepare_key_binder().resolve(o, p, "prepare options");
  return p;
}

RelaxOptions relax_from(const Options& opt, const std::string& origin) {
  RelaxOptions r;
  r.loading = Loading::from_keys(opt, origin);
  run_key_binder().resolve(opt, r, origin);
  r.loading.check(r.integrator, origin);
  if (r.smooth_band > 0.0 && r.graze_band)
    throw InputError(fmt::format("{}: smooth_band = {} and graze_band = true exclude each other; set one of them",
                                 origin, r.smooth_band));
  return r;
}

void check_resume(const Options& stored, const Options& resumed, const std::string& origin) {
  for (const auto& spec : stored.specs()) {
    if (!spec.fixed_on_resume) continue;
    const std::string a = stored.get_string(spec.key), b = resumed.get_string(spec.key);
    if (a != b)
      throw InputError(
          fmt::format("{}: --resume continues the stored run, whose {} = {} defines it (given {}); start a "
                      "new run for another value",
                      origin, spec.key, a, b));
  }
}

QuasistaticOptions quasistatic_from(const Options& opt, const std::string& origin) {
  QuasistaticOptions o;
  quasistatic_key_binder().resolve(opt, o, origin);
  if (o.schedule == StrainSchedule::kLog && o.gamma_min >= o.gamma_max)
    throw InputError(fmt::format("{}: gamma_min = {} must be below gamma_max = {}", origin, o.gamma_min, o.gamma_max));
  return o;
}

}  // namespace jamrheo::protocol
