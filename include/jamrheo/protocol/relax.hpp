#pragma once
// A run of the dynamics under any loading (protocol/loading.hpp): relaxation after a step strain
// (docs/model.md, protocol 3), start-up (protocol 4), oscillation, shear reversal and creep. One
// driver integrates, samples, logs the contact events, checkpoints and recovers; what differs
// between the loadings it asks the Loading.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/integrator.hpp"
#include "jamrheo/protocol/frame.hpp"
#include "jamrheo/protocol/loading.hpp"
#include "jamrheo/protocol/run_status.hpp"

namespace jamrheo::protocol {

struct RelaxOptions {
  Loading loading = StepStrain{};
  int samples_per_decade = 20;  ///< log-spaced outputs
  integrate::IntegratorKind integrator = integrate::IntegratorKind::kCvode;
  double rtol = 1e-8;  ///< relative tolerance of the stiff integrator
  double atol_scale =
      1.0;            ///< absolute tolerance = atol_scale * rtol * strain_scale (displacements, velocities, spins)
  int max_order = 5;  ///< highest BDF order
  bool stability_limit_detection = true;
  /// The factorisation of the stiff integrators' Newton systems (same results to round-off).
  integrate::LinearSolverKind linear_solver = integrate::LinearSolverKind::kAuto;
  double dt = 0.01;  ///< Verlet time step, tau0
  integrate::SceneOptions scene;
  bool stop_when_relaxed = false;  ///< stop once G_r changed by less than relaxed_tol over a decade
  double relaxed_tol = 1e-7;
  /// Pairs given up as grazing engage their dashpot across |delta| < atol (SceneOptions::graze_band)
  /// instead of by the sign of delta.
  bool graze_band = false;
  /// Half-width, in units of atol, of the smooth band that pairs given up as grazing follow
  /// (SceneOptions::smooth_band); with it a pair is given up at its first crossing back within
  /// reinstate_band * atol of zero. 0: off.
  double smooth_band = 0.0;
  std::int64_t max_pair_events = 20;  ///< events of one pair within a decade of time before it is declared grazing
  /// A pair given up as grazing gets its root function back once |delta| exceeds
  /// reinstate_band * atol at a step: it has left the switching surface (a rattler that leaves
  /// the neighbour it chattered against, or is pressed into it). 0: never.
  double reinstate_band = 10.0;
  /// Half-width of the hysteresis of the contact modes in units of atol
  /// (SceneOptions::hysteresis): modes switch at delta = -hysteresis * atol (breaking) and
  /// +hysteresis * atol (making). 0: at delta = 0.
  double hysteresis = 0.0;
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

/// The absolute tolerance of the stiff integrators, atol_scale * rtol * strain_scale.
double absolute_tolerance(const RelaxOptions& o, double G0);

/// The output times of the run's loading (Loading::output_times at samples_per_decade).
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
