#include "jamrheo/protocol/keys.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/integrator.hpp"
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

std::vector<OptionSpec> run_keys(const RunKeyChoices& c) {
  const RelaxOptions d;
  const integrate::SceneOptions& sc = d.scene;
  std::vector<OptionSpec> k;
  if (c.samples_per_decade)
    k.push_back(fixed(int_key("samples_per_decade", d.samples_per_decade, 1, 1000, "log-spaced outputs per decade")));
  k.push_back(fixed(text_key(
      "integrator", name(d.integrator),
      "cvode (BDF, adaptive order), esdirk (ARKODE's one-step ESDIRK: keeps its step size at contact events), "
      "verlet (reference, fixed dt) or modes (exact linear response, dense, N up to ~1000)")));
  k.push_back(real_key("rtol", d.rtol, 1e-14, 1e-2, "", "relative tolerance of the stiff integrators"));
  k.push_back(real_key("atol_scale", d.atol_scale, 0, 1e6, "",
                       c.atol_help.empty()
                           ? "absolute tolerance = atol_scale * rtol * the strain (gamma0, or gamma_max in start-up)"
                           : c.atol_help,
                       true));
  k.push_back(int_key("max_order", d.max_order, 1, 5, "highest BDF order (cvode)"));
  k.push_back(
      bool_key("stability_limit_detection", d.stability_limit_detection, "CVODE's BDF stability-limit detection"));
  k.push_back(real_key("dt", d.dt, 0, 1, "tau0", "Verlet time step (stable below ~0.034)", true));
  k.push_back(fixed(bool_key("spins", sc.spins, "disks rotate (spin terms in the contact velocity)")));
  k.push_back(fixed(bool_key("kinetic_stress", sc.kinetic_stress, "kinetic term of the stress")));
  k.push_back(fixed(bool_key("events", sc.events, "locate contact changes by root finding and log them")));
  if (c.dynamics)
    k.push_back(fixed(text_key("dynamics", sc.linearised ? "linearised" : "full",
                               "full, or linearised about the strained packing")));
  k.push_back(fixed(real_key("skin", sc.skin, 0, 1, "mean diameter", "neighbour-list skin", true)));
  k.push_back(fixed(bool_key("subtract_residual_forces", c.subtract_residual_forces,
                             "treat the packing as an exact equilibrium (its residual forces drive no motion)" +
                                 c.residual_forces_why)));
  if (!c.stop_help.empty()) {
    k.push_back(bool_key("stop_when_relaxed", d.stop_when_relaxed, c.stop_help));
    k.push_back(real_key("relaxed_tol", d.relaxed_tol, 0, 1, "", c.relaxed_help, true));
  }
  k.push_back(fixed(
      bool_key("graze_band", d.graze_band,
               "a pair given up as grazing engages its dashpot across |delta| < atol (else by the sign of delta)")));
  k.push_back(fixed(int_key("max_pair_events", d.max_pair_events, 1, 1e9,
                            "crossings of one pair within a decade of time before its root function is retired "
                            "(grazing)")));
  k.push_back(fixed(real_key("reinstate_band", d.reinstate_band, 0, 1e6, "atol",
                             "a pair given up as grazing gets its root function back once |delta| > reinstate_band * "
                             "atol (0: never)")));
  k.push_back(fixed(int_key("frame_every", d.frame_every, 0, 1e9,
                            "store a configuration frame (H5MD, /particles) at every k-th output and the last (0: "
                            "none)")));
  k.push_back(real_key("checkpoint_interval", d.checkpoint_interval, 0, 1e9, "s",
                       "wall time between rewrites of the running output (its checkpoint), and at least 99 times a "
                       "write's duration (0: only at the start and the end)"));
  k.push_back(int_key("max_steps", d.max_steps, 0, 9e15, "integrator step budget (0: none); spending it is a failure"));
  return k;
}

Options loading_table(std::string_view protocol, std::vector<OptionSpec> own, const RunKeyChoices& c) {
  for (auto& s : run_keys(c)) own.push_back(std::move(s));
  return Options(std::string(protocol), std::move(own));
}

Options prepare_keys() {
  const minimize::PrepareOptions d;
  return Options(
      "prepare",
      {
          int_key("N", static_cast<std::int64_t>(d.N), 2, 1e7, "number of disks (50:50 bidisperse, diameter ratio 1.4)"),
          real_key("pressure", d.pressure, 0, 1, "k0", "target pressure p", true),
          real_key("alpha", d.alpha, 2, 10, "", "contact-law exponent: 2 harmonic, 2.5 Hertzian"),
          int_key("seed", static_cast<std::int64_t>(d.seed), 0, 9007199254740991.0,
                  "seed of the random initial positions (below 2^53)"),
          real_key("phi_init", d.phi_init, 0.05, 0.95, "", "area fraction of the random initial state"),
          real_key("fire_tol", d.fire_tol, 1e-14, 1, "", "FIRE hands over to Newton at max|F| < fire_tol p", true),
          real_key("pressure_tol", d.pressure_tol, 1e-15, 1e-6, "", "final |p - P| / P"),
          real_key("shear_tol", d.shear_tol, 1e-15, 1e-6, "", "final |sigma_xy| / P"),
          int_key("max_fire_iterations", static_cast<std::int64_t>(d.max_fire_iterations), 1, 1e12,
                  "FIRE iteration budget"),
          real_key("skin", d.skin, 0, 1, "mean diameter", "neighbour-list skin", true),
          real_key("anneal_from", d.anneal_from, 0, 1, "k0",
                   "below this pressure, start jammed at anneal_from and lower the target a decade at a time (0: "
                   "quench directly)"),
      });
}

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
  sw.omega_max = opt.get_real("omega_max");
  sw.omegas_per_decade = opt.get_int("omegas_per_decade");
  sw.gamma0_max = opt.get_real("gamma0_max");
  sw.gamma0s_per_decade = opt.get_int("gamma0s_per_decade");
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

Options quasistatic_keys() {
  const QuasistaticOptions d;
  return Options(
      "quasistatic",
      {
          text_key("schedule", name(d.schedule), "fixed (equal steps) or log (log-spaced strains)"),
          real_key("gamma_step", d.gamma_step, 0, 1, "", "fixed schedule: strain step", true),
          real_key("gamma_min", d.gamma_min, 0, 1, "", "log schedule: first strain", true),
          real_key("gamma_max", d.gamma_max, 0, 10, "", "final strain", true),
          int_key("steps", d.steps, 2, 1e8, "log schedule: number of strains"),
          real_key("fire_tol", d.fire_tol, 0, 1, "", "FIRE hands over to Newton at max|F| < fire_tol x mean force", true),
          int_key("max_fire_iterations", d.max_fire_iterations, 1, 1e12, "FIRE budget per step"),
          real_key("plastic_tol", d.plastic_tol, 0, 1, "", "relative energy drop that counts as a plastic event"),
          int_key("frame_every", d.frame_every, 0, 1e9,
                  "store a configuration frame (H5MD, /particles) at every k-th strain and the last (0: none)"),
          bool_key("soft_modes", d.soft_modes,
                  "at every strain the lowest non-trivial Hessian eigenvalue (how near the packing is to an "
                  "instability)"),
      });
}

minimize::PrepareOptions prepare_from(const Options& o) {
  minimize::PrepareOptions p;
  p.N = static_cast<std::size_t>(o.get_int("N"));
  p.pressure = o.get_real("pressure");
  p.alpha = o.get_real("alpha");
  p.seed = static_cast<std::uint64_t>(o.get_int("seed"));
  p.phi_init = o.get_real("phi_init");
  p.fire_tol = o.get_real("fire_tol");
  p.pressure_tol = o.get_real("pressure_tol");
  p.shear_tol = o.get_real("shear_tol");
  p.max_fire_iterations = static_cast<std::size_t>(o.get_int("max_fire_iterations"));
  p.skin = o.get_real("skin");
  p.anneal_from = o.get_real("anneal_from");
  return p;
}

RelaxOptions relax_from(const Options& opt, const std::string& origin) {
  RelaxOptions r;
  r.loading = Loading::from_keys(opt, origin);
  if (opt.has("samples_per_decade")) r.samples_per_decade = static_cast<int>(opt.get_int("samples_per_decade"));
  const std::string integrator = opt.get_string("integrator");
  const auto kind = integrate::parse_integrator_kind(integrator);
  if (!kind)
    throw InputError(
        fmt::format("{}: integrator = '{}' (allowed: {})", origin, integrator, integrate::integrator_kind_names()));
  r.integrator = *kind;
  r.loading.check(r.integrator, origin);
  r.rtol = opt.get_real("rtol");
  r.atol_scale = opt.get_real("atol_scale");
  r.max_order = static_cast<int>(opt.get_int("max_order"));
  r.stability_limit_detection = opt.get_bool("stability_limit_detection");
  r.dt = opt.get_real("dt");
  r.scene.spins = opt.get_bool("spins");
  r.scene.kinetic_stress = opt.get_bool("kinetic_stress");
  r.scene.events = opt.get_bool("events");
  const auto dyn = opt.has("dynamics") ? opt.get_string("dynamics") : std::string("full");
  if (dyn != "full" && dyn != "linearised")
    throw InputError(fmt::format("{}: dynamics = '{}' (allowed: full, linearised)", origin, dyn));
  r.scene.linearised = dyn == "linearised";
  r.scene.skin = opt.get_real("skin");
  r.scene.subtract_residual_forces = opt.get_bool("subtract_residual_forces");
  if (opt.has("stop_when_relaxed")) {
    r.stop_when_relaxed = opt.get_bool("stop_when_relaxed");
    r.relaxed_tol = opt.get_real("relaxed_tol");
  }
  r.max_pair_events = opt.get_int("max_pair_events");
  r.graze_band = opt.get_bool("graze_band");
  r.reinstate_band = opt.get_real("reinstate_band");
  r.frame_every = opt.get_int("frame_every");
  r.checkpoint_interval = opt.get_real("checkpoint_interval");
  r.max_steps = opt.get_int("max_steps");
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
  const std::string schedule = opt.get_string("schedule");
  const auto parsed = parse_strain_schedule(schedule);
  if (!parsed)
    throw InputError(fmt::format("{}: schedule = '{}' (allowed: {})", origin, schedule, strain_schedule_names()));
  o.schedule = *parsed;
  o.gamma_step = opt.get_real("gamma_step");
  o.gamma_min = opt.get_real("gamma_min");
  o.gamma_max = opt.get_real("gamma_max");
  o.steps = opt.get_int("steps");
  o.fire_tol = opt.get_real("fire_tol");
  o.max_fire_iterations = opt.get_int("max_fire_iterations");
  o.plastic_tol = opt.get_real("plastic_tol");
  o.frame_every = opt.get_int("frame_every");
  o.soft_modes = opt.get_bool("soft_modes");
  if (o.schedule == StrainSchedule::kLog && o.gamma_min >= o.gamma_max)
    throw InputError(fmt::format("{}: gamma_min = {} must be below gamma_max = {}", origin, o.gamma_min, o.gamma_max));
  return o;
}

}  // namespace jamrheo::protocol
