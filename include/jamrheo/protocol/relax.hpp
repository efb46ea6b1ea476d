#pragma once
// Stress relaxation (SPEC protocol 3, the Hatano protocol): at t = 0 every disk is displaced
// affinely, x -> x + gamma0 y, the Lees–Edwards offset shifts by gamma0 Ly and stays fixed, and
// the dynamics run from rest. G_r(t) = (sigma_xy(t) - sigma_xy(pre-step)) / gamma0 at
// log-spaced times.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "jamrheo/core/state.hpp"
#include "jamrheo/integrate/stiff_integrator.hpp"
#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::protocol {

struct RelaxOptions {
  double gamma0 = 1e-6;  ///< step strain (relaxation)
  /// Flow start-up instead (SPEC protocol 4) when > 0: the strain grows as gamma_dot t from 0,
  /// every disk starting with the affine velocity; outputs are then log-spaced in strain.
  double gamma_dot = 0.0;
  double t_min = 0.01;               ///< first output time after t = 0, tau0
  double t_end = 1e5;                ///< last output time, tau0
  int samples_per_decade = 20;       ///< log-spaced outputs
  std::string integrator = "cvode";  ///< "cvode" (BDF), "esdirk" (ARKODE), "verlet" or "modes"
  double rtol = 1e-8;                ///< CVODE relative tolerance
  double atol_scale = 1.0;  ///< absolute tolerance = atol_scale * rtol * gamma0 (displacements, velocities, spins)
  int max_order = 5;
  /// At a root the solver has stepped past it with the old modes. It goes on without a restart
  /// when the change of the right-hand side the new modes make, integrated over that overshoot,
  /// is below this in the norm of the local error test; 0 restarts at every root.
  double event_continue_tol = 0.0;
  /// End steps just past the soonest crossing that the overlaps' rates predict (by this fraction
  /// of the time to it), so that a root is overshot by little and the history may be kept.
  bool event_targeting = false;
  double event_target_overshoot = 0.01;
  std::string linear_solver = "ldlt";  ///< "ldlt" (a factorisation per setup) or "pcg" (see StiffOptions::pcg)
  double setup_delta_gamma = 0.0;      ///< see StiffOptions
  std::int64_t setup_frequency = 0;    ///< see StiffOptions
  bool stability_limit_detection = true;
  double dt = 0.01;  ///< Verlet time step, tau0
  integrate::SceneOptions scene;
  bool stop_when_relaxed = false;  ///< stop once G_r changed by less than relaxed_tol over a decade
  double relaxed_tol = 1e-7;
  std::int64_t max_pair_events = 20;   ///< events of one pair within a decade of time before it is declared grazing
  double checkpoint_interval = 600.0;  ///< wall seconds between checkpoints (0: none)
  std::int64_t max_steps = 0;          ///< integrator step budget (0: none); exceeding it is a failure
};

struct RelaxSample {
  double t, G_r, sigma_xy, sigma_xx, sigma_yy, sigma_xy_viscous, p, energy, kinetic;
  std::int64_t contacts, events, steps;
  double wall;
  double gamma = 0.0;                    ///< strain at t (gamma0, or gamma_dot t)
  std::int64_t n_make = 0, n_break = 0;  ///< contacts made and broken against the packing before t = 0
};

/// A contact that made (kind +1) or broke (kind -1), located by root finding.
struct ContactEvent {
  double t, gamma;
  std::int32_t i, j;
  std::int32_t kind;
  double rate;         ///< d delta / dt at the crossing
  std::int32_t graze;  ///< 1 if the pair had crossed within the last decade of time already
};

/// Everything a run has computed, and what is needed to continue it.
struct RelaxRun {
  RelaxOptions options;
  std::vector<RelaxSample> samples;
  std::vector<ContactEvent> events;
  integrate::CvodeStats cvode;
  long verlet_steps = 0, rhs_evals = 0;
  double sigma_pre = 0.0, p_pre = 0.0;  ///< pre-step shear stress and pressure
  double G0 = 0.0, G_affine = 0.0;      ///< from the Hessian of the packing
  std::int64_t sliding_pairs = 0;       ///< pairs given up to grazing
  std::int64_t missed_crossings = 0;    ///< modes corrected at restarts
  std::int64_t rebuilds = 0;
  std::int64_t recoveries = 0;          ///< CVODE failures recovered by a restart with modes synced
  double wall = 0.0;               ///< seconds, summed over resumed segments
  std::string status = "running";  ///< running, finished, relaxed, interrupted, failed
  std::string message;
  // Checkpoint: the state at time t, the pairs and modes, the last step size.
  double t = 0.0;
  Eigen::VectorXd y;
  std::vector<integrate::ReferencePair> pairs;
  std::vector<std::uint8_t> modes, sliding;
  Vec2Array u_build;
  double last_step = 0.0;
  std::size_t next_sample = 0;
};

/// The output times: 0 (relaxation only), then samples_per_decade per decade from t_min to
/// t_end (t_end included).
std::vector<double> output_times(const RelaxOptions& opt);

struct RelaxCallbacks {
  std::function<bool()> should_stop;                ///< polled after every step (signals)
  std::function<void(const RelaxRun&)> checkpoint;  ///< called every checkpoint_interval, and at the end
  std::function<void(const RelaxRun&)> progress;    ///< called about once a second
};

/// Run (or, when `run.y` is set, continue) a relaxation of `packing`. Returns normally when
/// finished, relaxed or interrupted; a solver failure sets status "failed", calls checkpoint
/// and rethrows.
void relax(const State& packing, double alpha, RelaxRun& run, const RelaxCallbacks& cb = {});

}  // namespace jamrheo::protocol
