#include "jamrheo/protocol/relax.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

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

void relax(const State& packing, double alpha, RelaxRun& run, const RelaxCallbacks& cb) {
  const auto wall0 = Clock::now();
  const double wall_before = run.wall;
  const RelaxOptions& opt = run.options;
  const physics::PowerLawContact law{alpha, 1.0};
  // Verlet has no root finding: its contacts follow the sign of the overlap.
  const bool verlet = opt.integrator == integrate::IntegratorKind::kVerlet;
  integrate::SceneOptions scene = opt.scene;
  if (verlet) scene.events = false;
  const bool resuming = run.y.size() != 0;
  const Loading& loading = opt.loading;
  const bool creep = loading.strain_is_unknown();
  if (!resuming) {
    try {
      const auto h = physics::shear_modulus_hessian(packing, law);
      run.G0 = h.G0;
      run.G_affine = h.G_affine;
    } catch (const std::exception&) {
      run.G0 = run.G_affine = std::numeric_limits<double>::quiet_NaN();
    }
  }
  const double atol = absolute_tolerance(opt, run.G0);
  // A grazing pair's dashpot is engaged across |delta| < the absolute tolerance.
  if (scene.events && opt.graze_band) scene.graze_band = atol;
  // A start-up's strain grows from 0; a step strain's is imposed at t = 0; creep starts unstrained.
  integrate::Dynamics dyn(packing, law, loading.initial_strain(), scene);
  loading.drive(dyn, run.t);
  if (resuming && run.y.size() != dyn.size())
    throw FileError(fmt::format("the checkpoint holds {} unknowns; this scene ({} disks, spins {}) has {}",
                                run.y.size(), packing.size(), scene.spins ? "on" : "off", dyn.size()));
  run.status = RunStatus::kRunning;
  run.message.clear();
  if (resuming) {
    dyn.restore_pairs(run.pairs, run.modes, run.sliding, run.u_build);
  } else {
    const Mat2 s0 = dyn.reference_stress();
    run.sigma_pre = s0(0, 1);
    run.p_pre = physics::pressure(s0);
    run.y = Eigen::VectorXd::Zero(dyn.size());
    run.t = 0.0;
    run.next_sample = 0;
  }
  const auto times = output_times(opt);
  const integrate::SolverStats base = run.solver;
  const std::int64_t rebuilds_base = run.rebuilds;
  const long verlet_base = run.verlet_steps, rhs_base = run.rhs_evals;
  bool relaxed = false;
  std::int64_t steps_now = 0;

  // The contacts of the packing before t = 0, for n_cc.
  using PairList = std::vector<std::pair<std::int32_t, std::int32_t>>;
  PairList initial;
  for (const auto& p : dyn.pairs())
    if (p.delta0 > 0.0) initial.emplace_back(p.i, p.j);
  // The strain at t and y: imposed, or (creep) the unknown.
  auto gamma_at = [&](double t, const Eigen::VectorXd& y) {
    return creep ? dyn.strain(y.data()) : loading.strain_at(t);
  };
  // The pairs in contact at y (at the strain of the last set_time), sorted.
  auto contacts_at = [&](const Eigen::VectorXd& y) {
    PairList now;
    for (std::size_t k = 0; k < dyn.pairs().size(); ++k)
      if (dyn.overlap(k, y.data()) > 0.0) now.emplace_back(dyn.pairs()[k].i, dyn.pairs()[k].j);
    std::sort(now.begin(), now.end());
    return now;
  };
  auto record = [&](double t, const Eigen::VectorXd& y) {
    dyn.set_time(t);
    const auto o = dyn.observe(y.data());
    RelaxSample s{};
    s.t = t;
    s.gamma = gamma_at(t, y);
    s.gamma_dot = dyn.strain_rate(y.data());
    s.box_stress = o.box_stress;
    const PairList now = contacts_at(y);
    const auto d = diff_contacts(initial, now);
    s.n_make = static_cast<std::int64_t>(d.made.size());
    s.n_break = static_cast<std::int64_t>(d.broken.size());
    if (!run.turn_contacts.empty()) {
      const auto dt = diff_contacts(run.turn_contacts, now);
      s.n_make_turn = static_cast<std::int64_t>(dt.made.size());
      s.n_break_turn = static_cast<std::int64_t>(dt.broken.size());
    }
    s.sigma_xy = o.sigma(0, 1);
    s.sigma_xx = o.sigma(0, 0);
    s.sigma_yy = o.sigma(1, 1);
    s.sigma_xy_viscous = o.sigma_viscous(0, 1);
    // The change resolved pair by pair, not a difference of sums, normalised as the loading says.
    s.G_r = loading.modulus(o.dsigma(0, 1), s.gamma);
    s.p = physics::pressure(o.sigma);
    s.energy = o.energy;
    s.kinetic = o.kinetic;
    s.contacts = static_cast<std::int64_t>(o.contacts);
    s.events = static_cast<std::int64_t>(run.events.size());
    s.steps = steps_now;
    s.wall = wall_before + since(wall0);
    run.samples.push_back(s);
    const auto m = run.samples.size();
    const auto spd = static_cast<std::size_t>(opt.samples_per_decade);
    if (opt.stop_when_relaxed && m > spd + 1 && t >= 10.0 * loading.first_output_time()) {
      const double g_then = run.samples[m - 1 - spd].G_r;
      if (std::abs(s.G_r - g_then) <= opt.relaxed_tol * std::abs(s.G_r)) relaxed = true;
    }
    // Frames: every frame_every-th output from the first, and the last (also when relaxed early).
    const auto every = static_cast<std::size_t>(std::max<std::int64_t>(opt.frame_every, 0));
    if (every > 0 && ((m - 1) % every == 0 || m == times.size() || relaxed))
      run.frames.push_back({static_cast<std::int64_t>(m - 1), dyn.state(y.data(), t)});
  };
  auto snapshot = [&](double t, const Eigen::VectorXd& y, double h) {
    run.t = t;
    run.y = y;
    run.pairs = dyn.pairs();
    run.modes = dyn.modes();
    run.sliding.resize(dyn.pairs().size());
    for (std::size_t k = 0; k < dyn.pairs().size(); ++k) run.sliding[k] = dyn.sliding(k) ? 1 : 0;
    run.u_build = dyn.u_at_build();
    run.rebuilds = rebuilds_base + static_cast<std::int64_t>(dyn.rebuilds()) - 1;  // the first build is not a rebuild
    run.last_step = h;
    run.wall = wall_before + since(wall0);
  };
  ContactEventBook book(dyn, opt.max_pair_events);
  // A grazing pair is given back its root function once |delta| leaves this band.
  const double reinstate_band = opt.reinstate_band * atol;
  auto log_crossing = [&](std::size_t k, bool make, double t, const Eigen::VectorXd& y) {
    if (book.cross(k, make, t, gamma_at(t, y), y.data(), steps_now, run.events)) ++run.sliding_pairs;
  };

  RefreshClock refresh(opt.checkpoint_interval);
  auto wall_last_progress = Clock::now();
  auto write_checkpoint = [&] {
    refresh.write([&] { cb.checkpoint(run); });
    run.write_wall = refresh.total_write_seconds();
  };
  auto housekeeping = [&](double t, const Eigen::VectorXd& y, double h) -> bool {
    if (cb.progress && since(wall_last_progress) > 1.0) {
      snapshot(t, y, h);
      cb.progress(run);
      wall_last_progress = Clock::now();
    }
    if (cb.should_stop && cb.should_stop()) {
      snapshot(t, y, h);
      run.status = RunStatus::kInterrupted;
      run.message = "stopped by a signal; continue with --resume";
      return true;
    }
    if (cb.checkpoint && refresh.due()) {
      snapshot(t, y, h);
      write_checkpoint();
    }
    return false;
  };
  auto finish = [&](double t, const Eigen::VectorXd& y, double h) {
    snapshot(t, y, h);
    if (run.status == RunStatus::kRunning) run.status = relaxed ? RunStatus::kRelaxed : RunStatus::kFinished;
    if (cb.checkpoint) cb.checkpoint(run);
  };

  integrate::IntegratorOptions io;
  io.kind = opt.integrator;
  io.stiff.rtol = opt.rtol;
  io.stiff.atol = Eigen::VectorXd::Constant(dyn.size(), atol);
  io.stiff.max_order = opt.max_order;
  io.stiff.stability_limit_detection = opt.stability_limit_detection;
  io.dt = opt.dt;
  const auto integrator = integrate::make_integrator(dyn, io);
  integrate::Integrator& in = *integrator;
  // Verlet's counters are kept apart from those of the stiff integrators (file attributes).
  auto account = [&] {
    const integrate::SolverStats s = in.stats();
    if (verlet) {
      run.verlet_steps = verlet_base + s.steps;
      run.rhs_evals = rhs_base + s.rhs_evals;
      steps_now = run.verlet_steps;
    } else {
      run.solver = base;
      run.solver += s;
      steps_now = run.solver.steps;
    }
  };

  if (run.next_sample == 0 && times[0] == 0.0 && run.t == 0.0) {
    record(0.0, run.y);
    run.next_sample = 1;
  }

  // The integrator stops at every turn of the imposed rate and restarts there on the next leg.
  const auto turns = loading.turns();
  auto stop_after = [&](double t) {
    for (double b : turns)
      if (b > t) return b;
    return times.back();
  };
  double t_stop = stop_after(run.t);
  in.start(run.t, run.y, run.last_step, t_stop);
  // The output exists, status running, before the first step: a run can be looked at at once.
  if (cb.checkpoint) {
    snapshot(run.t, run.y, run.last_step);
    write_checkpoint();
  }
  Eigen::VectorXd ytmp;
  int failures_in_row = 0;
  while (run.next_sample < times.size()) {
    integrate::Integrator::Outcome out;
    try {
      try {
        out = in.advance_to(times[run.next_sample]);
        failures_in_row = 0;
      } catch (const ConvergenceError&) {
        // A failed step leaves the integrator at its last good state. A discontinuity the root
        // finder does not see (a pair retired as grazing, a mode out of step with its overlap) can
        // make it give up there; restart once the modes agree with the overlaps, a few times in a row.
        if (++failures_in_row > 4) throw;
        ++run.recoveries;
        dyn.set_time(in.t());
        if (dyn.options().events)
          run.missed_crossings += static_cast<std::int64_t>(
              book.sweep(in.t(), gamma_at(in.t(), in.y()), in.y().data(), steps_now, run.events, run.sliding_pairs));
        in.start(in.t(), in.y(), 0.0, t_stop);
        continue;
      }
      account();
      if (opt.max_steps > 0 && steps_now > opt.max_steps)
        throw ConvergenceError(fmt::format(
            "the step budget max_steps = {} is spent at t = {:.6e} tau0 (step size {:.3e}); raise max_steps{}",
            opt.max_steps, in.t(), in.last_step(), verlet ? "" : " or loosen rtol"));
    } catch (const ConvergenceError& e) {
      account();
      snapshot(in.t(), in.y(), in.last_step());
      run.status = RunStatus::kFailed;
      run.message = e.what();
      if (cb.checkpoint) cb.checkpoint(run);
      throw;
    }
    const double t = in.t();
    while (run.next_sample < times.size() && times[run.next_sample] <= t) {
      in.interpolate(times[run.next_sample], ytmp);
      record(times[run.next_sample], ytmp);
      ++run.next_sample;
    }
    dyn.set_time(t);
    // Pairs given back their root function change the root count: a restart.
    const std::size_t given_back = book.track(in.y().data(), reinstate_band);
    run.reinstated_pairs += static_cast<std::int64_t>(given_back);
    if (relaxed || run.next_sample >= times.size()) break;
    bool restart = given_back > 0;
    const Eigen::VectorXd& y = in.y();
    if (out == integrate::Integrator::Outcome::kEvent) {
      const auto found = in.roots_found();
      for (std::size_t k = 0; k < found.size(); ++k) {
        if (found[k] == 0) continue;
        const bool make = found[k] > 0;
        if (make == (dyn.modes()[k] != 0)) continue;
        log_crossing(k, make, t, y);
      }
      restart = true;
    }
    if (t >= t_stop && t_stop < times.back()) {
      // A turn: the next leg's path; the contacts now are those n_cc counts from until the next.
      run.turn_contacts = contacts_at(y);
      loading.drive(dyn, t);
      dyn.set_time(t);
      t_stop = stop_after(t);
      restart = true;
    }
    if (dyn.pairs_stale(y.data())) {
      dyn.rebuild(y.data());
      restart = true;
    }
    if (restart) {
      // Crossings the root finder could not report (an overlap exactly zero at a restart)
      // are caught here, so no mode disagrees with its overlap when the integrator restarts.
      if (dyn.options().events)
        run.missed_crossings += static_cast<std::int64_t>(
            book.sweep(t, gamma_at(t, y), y.data(), steps_now, run.events, run.sliding_pairs));
      in.start(t, y, in.last_step(), t_stop);
    }
    if (housekeeping(t, y, in.last_step())) return;
  }
  account();
  finish(in.t(), in.y(), in.last_step());
}

}  // namespace jamrheo::protocol
