#include "jamrheo/protocol/relax.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include "jamrheo/core/error.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/protocol/contact_events.hpp"
#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::protocol {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

double absolute_tolerance(const RelaxOptions& o, double G0) {
  return o.atol_scale * o.rtol * o.loading.strain_scale(G0);
}

std::vector<double> output_times(const RelaxOptions& opt) { return opt.loading.output_times(opt.samples_per_decade); }

namespace {

using PairList = std::vector<std::pair<std::int32_t, std::int32_t>>;

/// G0 and the affine modulus of a new run's packing, from its Hessian (NaN where it has none).
void hessian_moduli(const State& packing, const physics::PowerLawContact& law, RelaxRun& run) {
  try {
    const auto h = physics::shear_modulus_hessian(packing, law);
    run.G0 = h.G0;
    run.G_affine = h.G_affine;
  } catch (const std::exception&) {
    run.G0 = run.G_affine = std::numeric_limits<double>::quiet_NaN();
  }
}

/// The run's scene: Verlet has no root finding (its contacts follow the sign of the overlap); a
/// grazing pair's dashpot is engaged across |delta| < the absolute tolerance.
integrate::SceneOptions scene_of(const RelaxOptions& opt, double atol) {
  integrate::SceneOptions scene = opt.scene;
  if (opt.integrator == integrate::IntegratorKind::kVerlet) scene.events = false;
  if (scene.events && opt.graze_band) scene.graze_band = atol;
  if (scene.events && opt.smooth_band > 0.0) scene.smooth_band = opt.smooth_band * atol;
  if (scene.events) scene.hysteresis = opt.hysteresis * atol;
  return scene;
}

/// The time-stepping driver of every loading: it integrates from output to output, samples,
/// logs the contact crossings the root finder locates, restarts the integrator where the
/// dynamics change (a crossing, a turn, a rebuilt pair list), recovers from failed steps,
/// checkpoints, and answers signals. What the loading imposes it asks the Loading.
class Driver {
 public:
  Driver(const State& packing, const physics::PowerLawContact& law, RelaxRun& run, const RelaxCallbacks& cb,
         Clock::time_point wall0);
  /// To the last output, a relaxed state or a stop; a solver failure is saved and rethrown.
  void run();

 private:
  double gamma_at(double t, const Eigen::VectorXd& y) const;
  PairList contacts_at(double t, const Eigen::VectorXd& y) const;
  void record(double t, const Eigen::VectorXd& y);
  void snapshot(double t, const Eigen::VectorXd& y, double h);
  void write_checkpoint();
  bool housekeeping(double t, const Eigen::VectorXd& y, double h);
  void finish(double t, const Eigen::VectorXd& y, double h);
  void account();
  double stop_after(double t) const;
  /// Crossings the root finder could not report (an overlap exactly zero at a restart), logged so
  /// that no mode disagrees with its overlap when the integrator restarts.
  void sweep(double t, const Eigen::VectorXd& y);
  /// One step to the next output; false when the integrator gave up and was restarted.
  bool advance(integrate::Integrator::Outcome& out);
  /// After an accepted step: outputs, crossings, turns, rebuilds; true when the run is done.
  bool after_step(integrate::Integrator::Outcome out);

  const Clock::time_point wall0_;
  RelaxRun& run_;
  const RelaxOptions& opt_;
  const Loading& loading_;
  const RelaxCallbacks& cb_;
  const double wall_before_;
  const bool verlet_, creep_;
  const double atol_;
  integrate::Dynamics dyn_;
  std::vector<double> times_;
  integrate::SolverStats base_;
  std::int64_t rebuilds_base_ = 0;
  long verlet_base_ = 0, rhs_base_ = 0;
  bool relaxed_ = false;
  std::int64_t steps_now_ = 0;
  PairList initial_;  ///< the contacts of the packing before t = 0, for n_cc
  std::optional<ContactEventBook> book_;
  double reinstate_band_ = 0.0;  ///< a grazing pair is given back its root function once |delta| leaves it
  RefreshClock refresh_;
  Clock::time_point wall_last_progress_;
  std::unique_ptr<integrate::Integrator> in_;
  std::vector<double> turns_;  ///< the integrator stops at every turn and restarts on the next leg
  double t_stop_ = 0.0;
  Eigen::VectorXd ytmp_;
  int failures_in_row_ = 0;
};

Driver::Driver(const State& packing, const physics::PowerLawContact& law, RelaxRun& run, const RelaxCallbacks& cb,
               Clock::time_point wall0)
    : wall0_(wall0),
      run_(run),
      opt_(run.options),
      loading_(run.options.loading),
      cb_(cb),
      wall_before_(run.wall),
      verlet_(run.options.integrator == integrate::IntegratorKind::kVerlet),
      creep_(run.options.loading.strain_is_unknown()),
      atol_(absolute_tolerance(run.options, run.G0)),
      // A start-up's strain grows from 0; a step strain's is imposed at t = 0; creep starts unstrained.
      dyn_(packing, law, run.options.loading.initial_strain(), scene_of(run.options, atol_)),
      refresh_(run.options.checkpoint_interval) {
  const bool resuming = run_.y.size() != 0;
  loading_.drive(dyn_, run_.t);
  if (resuming && run_.y.size() != dyn_.size())
    throw FileError(fmt::format("the checkpoint holds {} unknowns; this scene ({} disks, spins {}) has {}",
                                run_.y.size(), packing.size(), dyn_.options().spins ? "on" : "off", dyn_.size()));
  run_.status = RunStatus::kRunning;
  run_.message.clear();
  if (resuming) {
    dyn_.restore_pairs(run_.pairs, run_.modes, run_.sliding, run_.u_build);
  } else {
    const Mat2 s0 = dyn_.reference_stress();
    run_.sigma_pre = s0(0, 1);
    run_.p_pre = physics::pressure(s0);
    run_.y = Eigen::VectorXd::Zero(dyn_.size());
    run_.t = 0.0;
    run_.next_sample = 0;
  }
  times_ = output_times(opt_);
  base_ = run_.solver;
  rebuilds_base_ = run_.rebuilds;
  verlet_base_ = run_.verlet_steps;
  rhs_base_ = run_.rhs_evals;
  for (const auto& p : dyn_.contacts().pairs())
    if (p.delta0 > 0.0) initial_.emplace_back(p.i, p.j);
  reinstate_band_ = opt_.reinstate_band * atol_;
  book_.emplace(dyn_, opt_.max_pair_events, dyn_.options().smooth_band > 0.0 ? reinstate_band_ : 0.0);
  wall_last_progress_ = Clock::now();
  integrate::IntegratorOptions io;
  io.kind = opt_.integrator;
  io.stiff.rtol = opt_.rtol;
  io.stiff.atol = Eigen::VectorXd::Constant(dyn_.size(), atol_);
  io.stiff.max_order = opt_.max_order;
  io.stiff.stability_limit_detection = opt_.stability_limit_detection;
  io.stiff.linear_solver = opt_.linear_solver;
  io.dt = opt_.dt;
  in_ = integrate::make_integrator(dyn_, io);
  turns_ = loading_.turns();
}

// The strain at t and y: imposed, or (creep) the unknown.
double Driver::gamma_at(double t, const Eigen::VectorXd& y) const {
  return creep_ ? dyn_.strain(t, y.data()) : loading_.strain_at(t);
}

// The pairs in contact at (t, y), sorted.
PairList Driver::contacts_at(double t, const Eigen::VectorXd& y) const {
  PairList now;
  for (std::size_t k = 0; k < dyn_.contacts().pairs().size(); ++k)
    if (dyn_.overlap(k, t, y.data()) > 0.0)
      now.emplace_back(dyn_.contacts().pairs()[k].i, dyn_.contacts().pairs()[k].j);
  std::sort(now.begin(), now.end());
  return now;
}

void Driver::record(double t, const Eigen::VectorXd& y) {
  const auto o = dyn_.observe(t, y.data());
  RelaxSample s{};
  s.t = t;
  s.gamma = gamma_at(t, y);
  s.gamma_dot = dyn_.strain_rate(t, y.data());
  s.box_stress = o.box_stress;
  const PairList now = contacts_at(t, y);
  const auto d = diff_contacts(initial_, now);
  s.n_make = static_cast<std::int64_t>(d.made.size());
  s.n_break = static_cast<std::int64_t>(d.broken.size());
  if (!run_.turn_contacts.empty()) {
    const auto dt = diff_contacts(run_.turn_contacts, now);
    s.n_make_turn = static_cast<std::int64_t>(dt.made.size());
    s.n_break_turn = static_cast<std::int64_t>(dt.broken.size());
  }
  s.sigma_xy = o.sigma(0, 1);
  s.sigma_xx = o.sigma(0, 0);
  s.sigma_yy = o.sigma(1, 1);
  s.sigma_xy_viscous = o.sigma_viscous(0, 1);
  // The change resolved pair by pair, not a difference of sums, normalised as the loading says.
  s.G_r = loading_.modulus(o.dsigma(0, 1), s.gamma);
  s.p = physics::pressure(o.sigma);
  s.energy = o.energy;
  s.kinetic = o.kinetic;
  s.contacts = static_cast<std::int64_t>(o.contacts);
  s.events = static_cast<std::int64_t>(run_.events.size());
  s.steps = steps_now_;
  s.wall = wall_before_ + since(wall0_);
  run_.samples.push_back(s);
  const auto m = run_.samples.size();
  const auto spd = static_cast<std::size_t>(opt_.samples_per_decade);
  if (opt_.stop_when_relaxed && m > spd + 1 && t >= 10.0 * loading_.first_output_time()) {
    const double g_then = run_.samples[m - 1 - spd].G_r;
    if (std::abs(s.G_r - g_then) <= opt_.relaxed_tol * std::abs(s.G_r)) relaxed_ = true;
  }
  // Frames: every frame_every-th output from the first, and the last (also when relaxed early).
  const auto every = static_cast<std::size_t>(std::max<std::int64_t>(opt_.frame_every, 0));
  if (every > 0 && ((m - 1) % every == 0 || m == times_.size() || relaxed_))
    run_.frames.push_back({static_cast<std::int64_t>(m - 1), dyn_.state(t, y.data())});
}

void Driver::snapshot(double t, const Eigen::VectorXd& y, double h) {
  run_.t = t;
  run_.y = y;
  run_.pairs = dyn_.contacts().pairs();
  run_.modes = dyn_.contacts().modes();
  run_.sliding = dyn_.contacts().sliding_flags();
  run_.u_build = dyn_.contacts().u_build();
  run_.rebuilds =
      rebuilds_base_ + static_cast<std::int64_t>(dyn_.contacts().builds()) - 1;  // the first build is not a rebuild
  run_.last_step = h;
  run_.wall = wall_before_ + since(wall0_);
}

void Driver::write_checkpoint() {
  refresh_.write([&] { cb_.checkpoint(run_); });
  run_.write_wall = refresh_.total_write_seconds();
}

bool Driver::housekeeping(double t, const Eigen::VectorXd& y, double h) {
  if (cb_.progress && since(wall_last_progress_) > 1.0) {
    snapshot(t, y, h);
    cb_.progress(run_);
    wall_last_progress_ = Clock::now();
  }
  if (cb_.should_stop && cb_.should_stop()) {
    snapshot(t, y, h);
    run_.status = RunStatus::kInterrupted;
    run_.message = "stopped by a signal; continue with --resume";
    return true;
  }
  if (cb_.checkpoint && refresh_.due()) {
    snapshot(t, y, h);
    write_checkpoint();
  }
  return false;
}

void Driver::finish(double t, const Eigen::VectorXd& y, double h) {
  snapshot(t, y, h);
  if (run_.status == RunStatus::kRunning) run_.status = relaxed_ ? RunStatus::kRelaxed : RunStatus::kFinished;
  if (cb_.checkpoint) cb_.checkpoint(run_);
}

// Verlet's counters are kept apart from those of the stiff integrators (file attributes).
void Driver::account() {
  const integrate::SolverStats s = in_->stats();
  if (verlet_) {
    run_.verlet_steps = verlet_base_ + s.steps;
    run_.rhs_evals = rhs_base_ + s.rhs_evals;
    steps_now_ = run_.verlet_steps;
  } else {
    run_.solver = base_;
    run_.solver += s;
    steps_now_ = run_.solver.steps;
  }
}

double Driver::stop_after(double t) const {
  for (double b : turns_)
    if (b > t) return b;
  return times_.back();
}

void Driver::sweep(double t, const Eigen::VectorXd& y) {
  if (dyn_.options().events)
    run_.missed_crossings += static_cast<std::int64_t>(
        book_->sweep(t, gamma_at(t, y), y.data(), steps_now_, run_.events, run_.sliding_pairs));
}

bool Driver::advance(integrate::Integrator::Outcome& out) {
  integrate::Integrator& in = *in_;
  try {
    try {
      out = in.advance_to(times_[run_.next_sample]);
      failures_in_row_ = 0;
    } catch (const ConvergenceError&) {
      // A failed step leaves the integrator at its last good state. A discontinuity the root
      // finder does not see (a pair retired as grazing, a mode out of step with its overlap) can
      // make it give up there; restart once the modes agree with the overlaps, a few times in a row.
      if (++failures_in_row_ > 4) throw;
      ++run_.recoveries;
      sweep(in.t(), in.y());
      in.start(in.t(), in.y(), 0.0, t_stop_);
      return false;
    }
    account();
    if (opt_.max_steps > 0 && steps_now_ > opt_.max_steps)
      throw ConvergenceError(fmt::format(
          "the step budget max_steps = {} is spent at t = {:.6e} tau0 (step size {:.3e}); raise max_steps{}",
          opt_.max_steps, in.t(), in.last_step(), verlet_ ? "" : " or loosen rtol"));
  } catch (const ConvergenceError& e) {
    account();
    snapshot(in.t(), in.y(), in.last_step());
    run_.status = RunStatus::kFailed;
    run_.message = e.what();
    if (cb_.checkpoint) cb_.checkpoint(run_);
    throw;
  }
  return true;
}

bool Driver::after_step(integrate::Integrator::Outcome out) {
  integrate::Integrator& in = *in_;
  const double t = in.t();
  while (run_.next_sample < times_.size() && times_[run_.next_sample] <= t) {
    in.interpolate(times_[run_.next_sample], ytmp_);
    record(times_[run_.next_sample], ytmp_);
    ++run_.next_sample;
  }
  // Pairs given back their root function change the root count: a restart.
  const std::size_t given_back =
      book_->track(t, in.y().data(), reinstate_band_, gamma_at(t, in.y()), steps_now_, &run_.events);
  run_.reinstated_pairs += static_cast<std::int64_t>(given_back);
  if (relaxed_ || run_.next_sample >= times_.size()) return true;
  bool restart = given_back > 0;
  const Eigen::VectorXd& y = in.y();
  if (out == integrate::Integrator::Outcome::kEvent) {
    const auto found = in.roots_found();
    for (std::size_t k = 0; k < found.size(); ++k) {
      if (found[k] == 0) continue;
      const bool make = found[k] > 0;
      if (make == (dyn_.contacts().modes()[k] != 0)) continue;
      if (book_->cross(k, make, t, gamma_at(t, y), y.data(), steps_now_, run_.events)) ++run_.sliding_pairs;
    }
    restart = true;
  }
  if (t >= t_stop_ && t_stop_ < times_.back()) {
    // A turn: the next leg's path; the contacts now are those n_cc counts from until the next.
    run_.turn_contacts = contacts_at(t, y);
    loading_.drive(dyn_, t);
    t_stop_ = stop_after(t);
    restart = true;
  }
  if (dyn_.pairs_stale(t, y.data())) {
    dyn_.rebuild(t, y.data());
    restart = true;
  }
  if (restart) {
    sweep(t, y);
    in.start(t, y, in.last_step(), t_stop_);
  }
  return housekeeping(t, y, in.last_step());
}

void Driver::run() {
  integrate::Integrator& in = *in_;
  if (run_.next_sample == 0 && times_[0] == 0.0 && run_.t == 0.0) {
    record(0.0, run_.y);
    run_.next_sample = 1;
  }
  t_stop_ = stop_after(run_.t);
  in.start(run_.t, run_.y, run_.last_step, t_stop_);
  // The output exists, status running, before the first step: a run can be looked at at once.
  if (cb_.checkpoint) {
    snapshot(run_.t, run_.y, run_.last_step);
    write_checkpoint();
  }
  while (run_.next_sample < times_.size()) {
    integrate::Integrator::Outcome out{};
    if (!advance(out)) continue;
    if (after_step(out)) {
      if (run_.status == RunStatus::kInterrupted) return;
      break;
    }
  }
  account();
  finish(in.t(), in.y(), in.last_step());
}

}  // namespace

void relax(const State& packing, double alpha, RelaxRun& run, const RelaxCallbacks& cb) {
  const auto wall0 = Clock::now();
  const physics::PowerLawContact law{alpha, 1.0};
  if (run.y.size() == 0) hessian_moduli(packing, law, run);
  Driver(packing, law, run, cb, wall0).run();
}

}  // namespace jamrheo::protocol
