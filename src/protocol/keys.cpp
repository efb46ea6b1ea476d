#include "jamrheo/protocol/keys.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/integrator.hpp"

namespace jamrheo::protocol {
namespace {

using T = OptionSpec::Type;
constexpr double kUnbounded = std::numeric_limits<double>::max();

OptionSpec real(const char* key, double def, double lo, double hi, const char* units, std::string help,
                bool lo_exclusive = false) {
  return {key, T::kReal, fmt::format("{}", def), lo, hi, units, std::move(help), lo_exclusive};
}
OptionSpec integer(const char* key, std::int64_t def, double lo, double hi, std::string help) {
  return {key, T::kInt, fmt::format("{}", def), lo, hi, "", std::move(help), false};
}
OptionSpec boolean(const char* key, bool def, std::string help) {
  return {key, T::kBool, def ? "true" : "false", -kUnbounded, kUnbounded, "", std::move(help), false};
}
OptionSpec text(const char* key, std::string_view def, std::string help) {
  return {key, T::kString, std::string(def), -kUnbounded, kUnbounded, "", std::move(help), false};
}
/// A key that defines the run (the strain, the output grid, the scene, the integrator, the
/// grazing rule): --resume keeps its stored value.
OptionSpec fixed(OptionSpec s) {
  s.fixed_on_resume = true;
  return s;
}

/// The keys of the integrator and the scene, shared by relaxation and start-up.
std::vector<OptionSpec> integrator_and_scene_keys() {
  const RelaxOptions d;
  const integrate::SceneOptions& sc = d.scene;
  return {
      fixed(integer("samples_per_decade", d.samples_per_decade, 1, 1000, "log-spaced outputs per decade")),
      fixed(
          text("integrator", name(d.integrator),
               "cvode (BDF, adaptive order), esdirk (ARKODE's one-step ESDIRK: keeps its step size at contact events), "
               "verlet (reference, fixed dt) or modes (exact linear response, dense, N up to ~1000)")),
      real("rtol", d.rtol, 1e-14, 1e-2, "", "relative tolerance of the stiff integrators"),
      real("atol_scale", d.atol_scale, 0, 1e6, "",
           "absolute tolerance = atol_scale * rtol * the strain (gamma0, or gamma_max in start-up)", true),
      integer("max_order", d.max_order, 1, 5, "highest BDF order (cvode)"),
      boolean("stability_limit_detection", d.stability_limit_detection, "CVODE's BDF stability-limit detection"),
      real("dt", d.dt, 0, 1, "tau0", "Verlet time step (stable below ~0.034)", true),
      fixed(boolean("spins", sc.spins, "disks rotate (spin terms in the contact velocity)")),
      fixed(boolean("kinetic_stress", sc.kinetic_stress, "kinetic term of the stress")),
      fixed(boolean("events", sc.events, "locate contact changes by root finding and log them")),
      fixed(real("skin", sc.skin, 0, 1, "mean diameter", "neighbour-list skin", true)),
      fixed(boolean("subtract_residual_forces", sc.subtract_residual_forces,
                    "treat the packing as an exact equilibrium (its residual forces drive no motion)")),
      fixed(
          boolean("graze_band", d.graze_band,
                  "a pair given up as grazing engages its dashpot across |delta| < atol (else by the sign of delta)")),
      fixed(integer("max_pair_events", d.max_pair_events, 1, 1e9,
                    "crossings of one pair within a decade of time before its root function is retired (grazing)")),
      fixed(real("reinstate_band", d.reinstate_band, 0, 1e6, "atol",
                 "a pair given up as grazing gets its root function back once |delta| > reinstate_band * atol "
                 "(0: never)")),
      fixed(integer("frame_every", d.frame_every, 0, 1e9,
                    "store a configuration frame (H5MD, /particles) at every k-th output and the last (0: none)")),
      real("checkpoint_interval", d.checkpoint_interval, 0, 1e9, "s",
           "wall time between rewrites of the running output (its checkpoint), and at least 99 times a write's "
           "duration (0: only at the start and the end)"),
      integer("max_steps", d.max_steps, 0, 9e15, "integrator step budget (0: none); spending it is a failure"),
  };
}

}  // namespace

Options prepare_keys() {
  const minimize::PrepareOptions d;
  return Options(
      "prepare",
      {
          integer("N", static_cast<std::int64_t>(d.N), 2, 1e7,
                  "number of disks (50:50 bidisperse, diameter ratio 1.4)"),
          real("pressure", d.pressure, 0, 1, "k0", "target pressure p", true),
          real("alpha", d.alpha, 2, 10, "", "contact-law exponent: 2 harmonic, 2.5 Hertzian"),
          integer("seed", static_cast<std::int64_t>(d.seed), 0, 9007199254740991.0,
                  "seed of the random initial positions (below 2^53)"),
          real("phi_init", d.phi_init, 0.05, 0.95, "", "area fraction of the random initial state"),
          real("fire_tol", d.fire_tol, 1e-14, 1, "", "FIRE hands over to Newton at max|F| < fire_tol p", true),
          real("pressure_tol", d.pressure_tol, 1e-15, 1e-6, "", "final |p - P| / P"),
          real("shear_tol", d.shear_tol, 1e-15, 1e-6, "", "final |sigma_xy| / P"),
          integer("max_fire_iterations", static_cast<std::int64_t>(d.max_fire_iterations), 1, 1e12,
                  "FIRE iteration budget"),
          real("skin", d.skin, 0, 1, "mean diameter", "neighbour-list skin", true),
          real("anneal_from", d.anneal_from, 0, 1, "k0",
               "below this pressure, start jammed at anneal_from and lower the target a decade at a time (0: quench "
               "directly)"),
      });
}

Options relax_keys() {
  const RelaxOptions d;
  const StepStrain st;
  std::vector<OptionSpec> specs{
      fixed(real("gamma0", st.gamma0, 1e-12, 0.5, "", "step strain")),
      fixed(real("t_min", st.t_min, 0, 1e6, "tau0", "first output time after t = 0", true)),
      real("t_end", st.t_end, 0, 1e12, "tau0", "last output time", true),
  };
  for (auto& s : integrator_and_scene_keys()) {
    const std::string key = s.key;
    specs.push_back(std::move(s));
    if (key == "events")
      specs.push_back(fixed(text("dynamics", d.scene.linearised ? "linearised" : "full",
                                 "full, or linearised about the strained packing")));
    if (key == "subtract_residual_forces") {
      specs.push_back(
          boolean("stop_when_relaxed", d.stop_when_relaxed, "stop once G_r changes by < relaxed_tol per decade"));
      specs.push_back(real("relaxed_tol", d.relaxed_tol, 0, 1, "",
                           "relative change of G_r over a decade that counts as relaxed", true));
    }
  }
  return Options("relax", std::move(specs));
}

Options startup_keys() {
  const LinearShear d;
  std::vector<OptionSpec> specs{
      fixed(real("gamma_dot", d.gamma_dot, 1e-14, 1, "1 / tau0", "imposed strain rate")),
      fixed(real("gamma_min", d.gamma_min, 0, 10, "", "first output strain", true)),
      real("gamma_max", d.gamma_max, 0, 10, "", "final strain", true),
  };
  for (auto& s : integrator_and_scene_keys()) specs.push_back(std::move(s));
  return Options("startup", std::move(specs));
}

Options reverse_keys() {
  const ShearReversal d;
  std::vector<OptionSpec> specs{
      fixed(real("gamma_dot", d.gamma_dot, 1e-14, 1, "1 / tau0", "magnitude of the imposed strain rate")),
      fixed(real("gamma_min", d.gamma_min, 0, 10, "", "first output, in strain travelled since a leg's start", true)),
      fixed(real("gamma_reverse", d.gamma_reverse, 0, 10, "", "the strain where the rate reverses", true)),
      fixed(real("gamma_end", d.gamma_end, -10, 10, "", "the strain where the reversed leg ends")),
      fixed(integer("legs", d.legs, 2, 3, "2: forward and back; 3: and forward again to gamma_reverse")),
  };
  for (auto& s : integrator_and_scene_keys()) specs.push_back(std::move(s));
  return Options("reverse", std::move(specs));
}

Options oscillate_keys() {
  const Oscillation d;
  const OscillationSweep sw;
  std::vector<OptionSpec> specs{
      fixed(real("gamma0", d.gamma0, 1e-12, 0.5, "", "strain amplitude (the first of an amplitude sweep)")),
      fixed(real("omega", d.omega, 1e-12, 10, "1 / tau0", "angular frequency (the first of a frequency sweep)")),
      fixed(integer("cycles", d.cycles, 1, 1e6, "periods 2 pi / omega")),
      fixed(integer("points_per_cycle", d.points_per_cycle, 64, 1e6,
                    "outputs per period (the stress waveform and the Lissajous curves)")),
      real("omega_max", sw.omega_max, 0, 10, "1 / tau0",
           "frequency sweep: log-spaced frequencies from omega to omega_max (0: omega alone)"),
      integer("omegas_per_decade", sw.omegas_per_decade, 1, 100, "frequency sweep: frequencies per decade"),
      real("gamma0_max", sw.gamma0_max, 0, 0.5, "",
           "amplitude sweep: log-spaced amplitudes from gamma0 to gamma0_max (0: gamma0 alone)"),
      integer("gamma0s_per_decade", sw.gamma0s_per_decade, 1, 100, "amplitude sweep: amplitudes per decade"),
  };
  for (auto& s : integrator_and_scene_keys()) {
    if (s.key == "samples_per_decade") continue;
    // A cycle at omega = 1e-8 lasts 6e8 tau0, over which the packing's residual forces (~1e-15)
    // move its rattlers by as much as the strain moves the disks: spurious contact changes
    // and a G'' of the wrong sign. An oscillation treats the packing as an exact equilibrium.
    if (s.key == "subtract_residual_forces") {
      s.default_value = "true";
      s.help += " (default true for an oscillation: over cycles of 1e8 tau0 and more they drive rattlers)";
    }
    specs.push_back(std::move(s));
  }
  return Options("oscillate", std::move(specs));
}

Options creep_keys() {
  const RelaxOptions d;
  const Creep k;
  std::vector<OptionSpec> specs{
      fixed(real("sigma", k.sigma, -1, 1, "k0",
                 "imposed shear stress beyond the packing's own (measured yield stresses: a few per cent of p)")),
      fixed(real("box_inertia", k.box_inertia, 0, 1e9, "",
                 "the box's moment of inertia in units of the sample's, sum m_i (y_i - <y>)^2 (the plate of a "
                 "stress-controlled rheometer)",
                 true)),
      fixed(real("t_min", k.t_min, 0, 1e6, "tau0", "first output time after t = 0", true)),
      real("t_end", k.t_end, 0, 1e12, "tau0", "last output time", true),
  };
  for (auto& s : integrator_and_scene_keys()) {
    // As an oscillation's, a creep's long times would let the packing's residual forces move
    // its rattlers as much as the stress does.
    if (s.key == "subtract_residual_forces") {
      s.default_value = "true";
      s.help += " (default true for creep: over long times they drive rattlers)";
    }
    if (s.key == "atol_scale") s.help = "absolute tolerance = atol_scale * rtol * |sigma| / G0";
    const std::string key = s.key;
    specs.push_back(std::move(s));
    if (key == "subtract_residual_forces") {
      specs.push_back(boolean("stop_when_relaxed", d.stop_when_relaxed,
                              "stop once the strain has arrested: (sigma_xy - sigma_pre) / gamma changes by < "
                              "relaxed_tol per decade"));
      specs.push_back(
          real("relaxed_tol", d.relaxed_tol, 0, 1, "", "relative change over a decade that counts as arrested", true));
    }
  }
  return Options("creep", std::move(specs));
}

Options loading_keys(const Loading& l) {
  if (std::holds_alternative<Creep>(l)) return creep_keys();
  if (std::holds_alternative<LinearShear>(l)) return startup_keys();
  if (std::holds_alternative<ShearReversal>(l)) return reverse_keys();
  if (std::holds_alternative<Oscillation>(l)) return oscillate_keys();
  return relax_keys();
}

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
          text("schedule", name(d.schedule), "fixed (equal steps) or log (log-spaced strains)"),
          real("gamma_step", d.gamma_step, 0, 1, "", "fixed schedule: strain step", true),
          real("gamma_min", d.gamma_min, 0, 1, "", "log schedule: first strain", true),
          real("gamma_max", d.gamma_max, 0, 10, "", "final strain", true),
          integer("steps", d.steps, 2, 1e8, "log schedule: number of strains"),
          real("fire_tol", d.fire_tol, 0, 1, "", "FIRE hands over to Newton at max|F| < fire_tol x mean force", true),
          integer("max_fire_iterations", d.max_fire_iterations, 1, 1e12, "FIRE budget per step"),
          real("plastic_tol", d.plastic_tol, 0, 1, "", "relative energy drop that counts as a plastic event"),
          integer("frame_every", d.frame_every, 0, 1e9,
                  "store a configuration frame (H5MD, /particles) at every k-th strain and the last (0: none)"),
          boolean("soft_modes", d.soft_modes,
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
  if (opt.has("box_inertia")) {
    Creep k;
    k.sigma = opt.get_real("sigma");
    k.box_inertia = opt.get_real("box_inertia");
    k.t_min = opt.get_real("t_min");
    k.t_end = opt.get_real("t_end");
    if (k.t_end <= k.t_min)
      throw InputError(fmt::format("{}: t_end = {} must be larger than t_min = {}", origin, k.t_end, k.t_min));
    if (k.sigma == 0.0) throw InputError(fmt::format("{}: sigma = 0 imposes nothing; give a nonzero stress", origin));
    r.loading = k;
  } else if (opt.has("gamma_reverse")) {
    ShearReversal rv;
    rv.gamma_dot = opt.get_real("gamma_dot");
    rv.gamma_min = opt.get_real("gamma_min");
    rv.gamma_reverse = opt.get_real("gamma_reverse");
    rv.gamma_end = opt.get_real("gamma_end");
    rv.legs = opt.get_int("legs");
    if (rv.gamma_reverse <= rv.gamma_min)
      throw InputError(fmt::format("{}: gamma_reverse = {} must be larger than gamma_min = {}", origin,
                                   rv.gamma_reverse, rv.gamma_min));
    r.loading = rv;
  } else if (opt.has("omega")) {
    Oscillation os;
    os.gamma0 = opt.get_real("gamma0");
    os.omega = opt.get_real("omega");
    os.cycles = opt.get_int("cycles");
    os.points_per_cycle = opt.get_int("points_per_cycle");
    r.loading = os;
  } else if (opt.has("gamma_dot")) {
    LinearShear su;
    su.gamma_dot = opt.get_real("gamma_dot");
    su.gamma_min = opt.get_real("gamma_min");
    su.gamma_max = opt.get_real("gamma_max");
    if (su.gamma_max <= su.gamma_min)
      throw InputError(
          fmt::format("{}: gamma_max = {} must be larger than gamma_min = {}", origin, su.gamma_max, su.gamma_min));
    r.loading = su;
  } else {
    StepStrain st;
    st.gamma0 = opt.get_real("gamma0");
    st.t_min = opt.get_real("t_min");
    st.t_end = opt.get_real("t_end");
    if (st.t_end <= st.t_min)
      throw InputError(fmt::format("{}: t_end = {} must be larger than t_min = {}", origin, st.t_end, st.t_min));
    r.loading = st;
  }
  if (opt.has("samples_per_decade")) r.samples_per_decade = static_cast<int>(opt.get_int("samples_per_decade"));
  const std::string integrator = opt.get_string("integrator");
  const auto kind = integrate::parse_integrator_kind(integrator);
  if (!kind)
    throw InputError(
        fmt::format("{}: integrator = '{}' (allowed: {})", origin, integrator, integrate::integrator_kind_names()));
  r.integrator = *kind;
  if (is_oscillation(r) && r.integrator == integrate::IntegratorKind::kModes)
    throw InputError(fmt::format(
        "{}: integrator = 'modes' is the eigenmode solution of a step strain; an oscillation's linear response "
        "comes from `jamrheo oscillate --linear`",
        origin));
  if (is_creep(r) && r.integrator != integrate::IntegratorKind::kCvode &&
      r.integrator != integrate::IntegratorKind::kEsdirk)
    throw InputError(fmt::format(
        "{}: integrator = '{}': under an imposed stress the strain is an unknown, which only the stiff integrators "
        "(cvode, esdirk) carry",
        origin, integrator));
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
