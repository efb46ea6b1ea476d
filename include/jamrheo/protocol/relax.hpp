#pragma once
// Stress relaxation (docs/model.md, protocol 3, the Hatano protocol): at t = 0 every disk is displaced
// affinely, x -> x + gamma0 y, the Lees–Edwards offset shifts by gamma0 Ly and stays fixed, and
// the dynamics run from rest. G_r(t) = (sigma_xy(t) - sigma_xy(pre-step)) / gamma0 at
// log-spaced times.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "jamrheo/core/state.hpp"
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/integrator.hpp"
#include "jamrheo/protocol/frame.hpp"
#include "jamrheo/protocol/run_status.hpp"

namespace jamrheo::protocol {

/// Stress relaxation's imposed strain (docs/model.md, protocol 3): a step gamma0 at t = 0, held; outputs
/// at t = 0 and log-spaced in time from t_min to t_end.
struct StepStrain {
  double gamma0 = 1e-6;  ///< step strain
  double t_min = 0.01;   ///< first output time after t = 0, tau0
  double t_end = 1e5;    ///< last output time, tau0
};

/// Flow start-up's imposed strain (docs/model.md, protocol 4): gamma = gamma_dot t from rest, every disk
/// starting with the affine velocity; outputs log-spaced in strain from gamma_min to gamma_max.
struct LinearShear {
  double gamma_dot = 1e-6;  ///< 1 / tau0
  double gamma_min = 1e-6;  ///< first output strain
  double gamma_max = 0.1;   ///< final strain
};

/// Oscillatory shear (SAOS to LAOS): gamma = gamma0 sin(omega t) from rest in the affine flow
/// (every disk starting with the affine velocity gamma0 omega y), for a number of cycles; outputs
/// at points_per_cycle equal times per cycle from t = 0, so that each cycle's harmonics are the
/// discrete Fourier transform of its samples.
struct Oscillation {
  double gamma0 = 1e-6;                ///< strain amplitude
  double omega = 1e-3;                 ///< angular frequency, 1 / tau0
  std::int64_t cycles = 5;             ///< periods 2 pi / omega
  std::int64_t points_per_cycle = 64;  ///< outputs per cycle
};

inline bool operator==(const StepStrain& a, const StepStrain& b) {
  return a.gamma0 == b.gamma0 && a.t_min == b.t_min && a.t_end == b.t_end;
}
inline bool operator==(const LinearShear& a, const LinearShear& b) {
  return a.gamma_dot == b.gamma_dot && a.gamma_min == b.gamma_min && a.gamma_max == b.gamma_max;
}

/// Shear reversal (the Bauschinger test): a start-up at gamma_dot to gamma_reverse, then the
/// rate reversed until gamma_end, and with legs = 3 back again to gamma_reverse. At each turn the
/// affine flow reverses and carries every disk's velocity with it (the velocities relative to it
/// are continuous), as a start-up starts every disk in the affine flow. Outputs log-spaced in the
/// strain travelled since the leg's start, from gamma_min, and at each leg's end.
struct ShearReversal {
  double gamma_dot = 1e-6;      ///< 1 / tau0, the rate's magnitude
  double gamma_min = 1e-6;      ///< first output, in strain since a leg's start
  double gamma_reverse = 0.01;  ///< where the rate reverses
  double gamma_end = 0.0;       ///< where the reversed leg ends
  std::int64_t legs = 2;        ///< 2, or 3: back to gamma_reverse again
};

/// The period 2 pi / omega, tau0.
inline double period(const Oscillation& c) { return 2.0 * kPi / c.omega; }

inline bool operator==(const Oscillation& a, const Oscillation& b) {
  return a.gamma0 == b.gamma0 && a.omega == b.omega && a.cycles == b.cycles && a.points_per_cycle == b.points_per_cycle;
}

inline bool operator==(const ShearReversal& a, const ShearReversal& b) {
  return a.gamma_dot == b.gamma_dot && a.gamma_min == b.gamma_min && a.gamma_reverse == b.gamma_reverse &&
         a.gamma_end == b.gamma_end && a.legs == b.legs;
}

/// Creep: at t = 0 a shear stress sigma beyond the packing's own is imposed on the box and held;
/// the strain is an unknown, driven by the box law of integrate::StressControl (a plate of moment
/// of inertia box_inertia times the sample's). From rest; outputs at t = 0 and log-spaced in time
/// from t_min to t_end. Below the yield stress the strain arrests, at sigma / G0 in linear
/// response; above it the packing flows.
struct Creep {
  double sigma = 1e-7;       ///< imposed shear stress, k0
  double box_inertia = 1.0;  ///< the box's moment of inertia in units of the sample's
  double t_min = 0.01;       ///< first output time after t = 0, tau0
  double t_end = 1e5;        ///< last output time, tau0
};

inline bool operator==(const Creep& a, const Creep& b) {
  return a.sigma == b.sigma && a.box_inertia == b.box_inertia && a.t_min == b.t_min && a.t_end == b.t_end;
}

/// What is done to the packing: a step strain (relaxation), a constant rate (start-up), an
/// oscillation, a shear reversal or an imposed stress (creep).
using Loading = std::variant<StepStrain, LinearShear, Oscillation, ShearReversal, Creep>;

struct RelaxOptions {
  Loading loading = StepStrain{};
  int samples_per_decade = 20;  ///< log-spaced outputs
  integrate::IntegratorKind integrator = integrate::IntegratorKind::kCvode;
  double rtol = 1e-8;  ///< relative tolerance of the stiff integrator
  double atol_scale =
      1.0;            ///< absolute tolerance = atol_scale * rtol * strain_scale (displacements, velocities, spins)
  int max_order = 5;  ///< highest BDF order
  bool stability_limit_detection = true;
  double dt = 0.01;  ///< Verlet time step, tau0
  integrate::SceneOptions scene;
  bool stop_when_relaxed = false;  ///< stop once G_r changed by less than relaxed_tol over a decade
  double relaxed_tol = 1e-7;
  /// Pairs given up as grazing engage their dashpot across |delta| < atol (SceneOptions::graze_band)
  /// instead of by the sign of delta.
  bool graze_band = false;
  std::int64_t max_pair_events = 20;  ///< events of one pair within a decade of time before it is declared grazing
  /// A pair given up as grazing gets its root function back once |delta| exceeds
  /// reinstate_band * atol at a step: it has left the switching surface (a rattler that leaves
  /// the neighbour it chattered against, or is pressed into it). 0: never.
  double reinstate_band = 10.0;
  /// A configuration frame (positions, velocities, spins, box) at every frame_every-th output,
  /// counting from the first, and at the last (0: none).
  std::int64_t frame_every = 0;
  /// Wall seconds between rewrites of the output while the run goes on (its checkpoint, which
  /// `info`, `events --follow` and `draw` read); RefreshClock keeps writing under 1 % of the
  /// run. 0: written only at the start and the end.
  double checkpoint_interval = RefreshClock::kDefaultInterval;
  std::int64_t max_steps = 0;          ///< integrator step budget (0: none); exceeding it is a failure
};

struct RelaxSample {
  double t, G_r, sigma_xy, sigma_xx, sigma_yy, sigma_xy_viscous, p, energy, kinetic;
  std::int64_t contacts, events, steps;
  double wall;
  double gamma = 0.0;                    ///< strain at t (strain_at; creep: the unknown)
  std::int64_t n_make = 0, n_break = 0;  ///< contacts made and broken against the packing before t = 0
  /// Shear reversal: contacts made and broken against the network at the last turn (0 before it).
  std::int64_t n_make_turn = 0, n_break_turn = 0;
  double gamma_dot = 0.0;   ///< strain rate at t
  double box_stress = 0.0;  ///< creep: the stress the box feels (Observation::box_stress)
};

/// A contact that made (kind +1) or broke (kind -1), located by root finding.
struct ContactEvent {
  double t, gamma;
  std::int32_t i, j;
  std::int32_t kind;
  double rate;         ///< d delta / dt at the crossing
  std::int32_t graze;  ///< 1 if the pair had crossed within the last decade of time already
  /// The largest |delta| the pair reached (at the solver's steps) since its previous crossing;
  /// NaN for its first crossing in the run (or the first after a resume). Crossings whose
  /// excursions stay below a band are one grazing episode (protocol::contact_episodes).
  double excursion = std::numeric_limits<double>::quiet_NaN();
  /// Integrator steps taken before this crossing (-1: not recorded); differences give the cost
  /// of the stretch between two events.
  std::int64_t steps = -1;
};

/// A key for the pair (i, j) in maps over pairs.
inline std::uint64_t pair_key(std::int32_t i, std::int32_t j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}

/// Everything a run has computed, and what is needed to continue it.
struct RelaxRun {
  RelaxOptions options;
  std::vector<RelaxSample> samples;
  std::vector<ContactEvent> events;
  std::vector<Frame> frames;             ///< with RelaxOptions::frame_every
  integrate::SolverStats solver;         ///< of the stiff integrators
  long verlet_steps = 0, rhs_evals = 0;  ///< Verlet's steps and right-hand sides
  double sigma_pre = 0.0, p_pre = 0.0;   ///< pre-step shear stress and pressure
  double G0 = 0.0, G_affine = 0.0;       ///< from the Hessian of the packing
  std::int64_t sliding_pairs = 0;        ///< pairs given up to grazing (a pair given back may count again)
  std::int64_t reinstated_pairs = 0;     ///< pairs given back their root function (RelaxOptions::reinstate_band)
  std::int64_t missed_crossings = 0;     ///< modes corrected at restarts
  std::int64_t rebuilds = 0;
  std::int64_t recoveries = 0;  ///< solver failures recovered by a restart with modes synced
  double wall = 0.0;            ///< seconds, summed over resumed segments
  double write_wall = 0.0;      ///< seconds of it spent writing the output (this segment; not stored)
  RunStatus status = RunStatus::kRunning;
  std::string message;
  // Checkpoint: the state at time t, the pairs and modes, the last step size.
  double t = 0.0;
  Eigen::VectorXd y;
  std::vector<integrate::ReferencePair> pairs;
  std::vector<std::uint8_t> modes, sliding;
  Vec2Array u_build;
  double last_step = 0.0;
  std::size_t next_sample = 0;
  /// Shear reversal: the pairs in contact at the last turn (for n_make_turn, n_break_turn).
  std::vector<std::pair<std::int32_t, std::int32_t>> turn_contacts;
};

/// True for a start-up (LinearShear), false for a step strain or an oscillation.
bool is_startup(const RelaxOptions& o);
bool is_oscillation(const RelaxOptions& o);
bool is_reversal(const RelaxOptions& o);
/// An imposed stress: the strain is an unknown of the dynamics, not a function of time.
bool is_creep(const RelaxOptions& o);
/// The times the imposed strain rate jumps (a reversal's turns; legs of zero length left out),
/// in (0, last_output_time); none for the other loadings.
std::vector<double> turning_times(const RelaxOptions& o);
/// The strain path in effect at t: the leg that contains t (a turn belongs to the leg it starts).
integrate::StrainPath strain_path(const RelaxOptions& o, double t);
/// The imposed strain as a function of time (the Dynamics' StrainPath): fixed at gamma0, gamma_dot t,
/// or gamma0 sin(omega t); a reversal's first leg; creep: none (a zero path; the strain is an unknown).
integrate::StrainPath strain_path(const RelaxOptions& o);
/// The imposed strain rate at t = 0: gamma_dot of a start-up, gamma0 omega of an oscillation, 0 for
/// a step strain.
double strain_rate(const RelaxOptions& o);
/// The imposed strain at time t (strain_path); std::logic_error for creep, whose strain is in the
/// samples.
double strain_at(const RelaxOptions& o, double t);
/// The first output time after t = 0 and the last, tau0 (a start-up's gamma_min / gamma_dot and
/// gamma_max / gamma_dot; an oscillation's period / points_per_cycle and cycles periods).
double first_output_time(const RelaxOptions& o);
double last_output_time(const RelaxOptions& o);
/// The strain the displacements and velocities of a run scale with: the imposed strain at the
/// last output time (|gamma0| for a step strain, gamma_dot times the final time for a start-up),
/// the amplitude gamma0 of an oscillation, and for creep the strain of linear response,
/// |sigma| / G0 (G0 the packing's modulus; |sigma| where G0 is not a positive number).
double strain_scale(const RelaxOptions& o, double G0);
/// The absolute tolerance of the stiff integrators, atol_scale * rtol * strain_scale.
double absolute_tolerance(const RelaxOptions& o, double G0);

/// The output times: 0 (step strain only), then samples_per_decade per decade from the first to
/// the last output time (included); an oscillation's k T / points_per_cycle, k = 0 ... cycles
/// points_per_cycle, with T = 2 pi / omega.
std::vector<double> output_times(const RelaxOptions& opt);

struct RelaxCallbacks {
  std::function<bool()> should_stop;                ///< polled after every step (signals)
  /// Called at the start (the output exists from the first moment, status running), as often as
  /// RefreshClock(checkpoint_interval) allows, and at the end.
  std::function<void(const RelaxRun&)> checkpoint;
  std::function<void(const RelaxRun&)> progress;    ///< called about once a second
};

/// Run (or, when `run.y` is set, continue) a relaxation of `packing`. Returns normally when
/// finished, relaxed or interrupted; a solver failure sets status kFailed, calls checkpoint
/// and rethrows. Any integrator drives the same loop (integrate::Integrator).
void relax(const State& packing, double alpha, RelaxRun& run, const RelaxCallbacks& cb = {});

}  // namespace jamrheo::protocol
