#include "jamrheo/protocol/relax.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/linear_response.hpp"
#include "jamrheo/integrate/velocity_verlet.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::protocol {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Crossings of one pair within the current decade of time: a pair that keeps crossing is
/// grazing, and past `max_pair_events` its root function is retired.
struct PairHistory {
  double window_start = 0.0;
  std::int64_t count = 0;
};
std::uint64_t key(std::int32_t i, std::int32_t j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}

}  // namespace

std::vector<double> output_times(const RelaxOptions& opt) {
  std::vector<double> t;
  if (opt.gamma_dot == 0.0) t.push_back(0.0);
  const double dec = std::log10(opt.t_end / opt.t_min);
  const auto n = static_cast<long>(std::floor(dec * opt.samples_per_decade + 1e-9));
  for (long k = 0; k <= n; ++k)
    t.push_back(opt.t_min * std::pow(10.0, static_cast<double>(k) / opt.samples_per_decade));
  if (t.back() < opt.t_end * (1.0 - 1e-12)) t.push_back(opt.t_end);
  return t;
}

void relax(const State& packing, double alpha, RelaxRun& run, const RelaxCallbacks& cb) {
  const auto wall0 = Clock::now();
  const double wall_before = run.wall;
  const RelaxOptions& opt = run.options;
  const physics::PowerLawContact law{alpha, 1.0};
  // Verlet has no root finding: its contacts follow the sign of the overlap.
  integrate::SceneOptions scene = opt.scene;
  if (opt.integrator == "verlet") scene.events = false;
  const bool startup = opt.gamma_dot > 0.0;
  integrate::Dynamics dyn(packing, law, startup ? 0.0 : opt.gamma0, scene);
  if (startup) dyn.set_gamma_dot(opt.gamma_dot);
  const bool resuming = run.y.size() != 0;
  if (resuming && run.y.size() != dyn.size())
    throw FileError(fmt::format("the checkpoint holds {} unknowns; this scene ({} disks, spins {}) has {}",
                                run.y.size(), packing.size(), scene.spins ? "on" : "off", dyn.size()));
  run.status = "running";
  run.message.clear();
  if (resuming) {
    dyn.restore_pairs(run.pairs, run.modes, run.sliding, run.u_build);
  } else {
    const Mat2 s0 = dyn.reference_stress();
    run.sigma_pre = s0(0, 1);
    run.p_pre = physics::pressure(s0);
    try {
      const auto h = physics::shear_modulus_hessian(packing, law);
      run.G0 = h.G0;
      run.G_affine = h.G_affine;
    } catch (const std::exception&) {
      run.G0 = run.G_affine = std::numeric_limits<double>::quiet_NaN();
    }
    run.y = Eigen::VectorXd::Zero(dyn.size());
    run.t = 0.0;
    run.next_sample = 0;
  }
  const auto times = output_times(opt);
  const integrate::CvodeStats base = run.cvode;
  const std::int64_t rebuilds_base = run.rebuilds;
  const long verlet_base = run.verlet_steps;
  std::unordered_map<std::uint64_t, PairHistory> history;
  bool relaxed = false;
  std::int64_t steps_now = 0;

  // The contacts of the packing before t = 0, for n_cc.
  using PairList = std::vector<std::pair<std::int32_t, std::int32_t>>;
  PairList initial;
  for (const auto& p : dyn.pairs())
    if (p.delta0 > 0.0) initial.emplace_back(p.i, p.j);
  auto record = [&](double t, const Eigen::VectorXd& y) {
    dyn.set_time(t);
    const auto o = dyn.observe(y.data());
    RelaxSample s{};
    s.t = t;
    s.gamma = startup ? opt.gamma_dot * t : opt.gamma0;
    PairList now;
    for (std::size_t k = 0; k < dyn.pairs().size(); ++k)
      if (dyn.overlap(k, y.data()) > 0.0) now.emplace_back(dyn.pairs()[k].i, dyn.pairs()[k].j);
    std::sort(now.begin(), now.end());
    const auto d = diff_contacts(initial, now);
    s.n_make = static_cast<std::int64_t>(d.made.size());
    s.n_break = static_cast<std::int64_t>(d.broken.size());
    s.sigma_xy = o.sigma(0, 1);
    s.sigma_xx = o.sigma(0, 0);
    s.sigma_yy = o.sigma(1, 1);
    s.sigma_xy_viscous = o.sigma_viscous(0, 1);
    // The change resolved pair by pair, not a difference of sums; start-up: sigma / gamma.
    s.G_r = s.gamma > 0.0 ? o.dsigma(0, 1) / s.gamma : 0.0;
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
    if (opt.stop_when_relaxed && m > spd + 1 && t >= 10.0 * opt.t_min) {
      const double g_then = run.samples[m - 1 - spd].G_r;
      if (std::abs(s.G_r - g_then) <= opt.relaxed_tol * std::abs(s.G_r)) relaxed = true;
    }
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
  auto log_crossing = [&](std::size_t k, bool make, double t, const Eigen::VectorXd& y) {
    const auto& p = dyn.pairs()[k];
    auto& h = history[key(p.i, p.j)];
    if (h.count == 0 || t > 10.0 * h.window_start) {
      h.window_start = t;
      h.count = 0;
    }
    ++h.count;
    run.events.push_back({t, startup ? opt.gamma_dot * t : opt.gamma0, p.i, p.j, make ? 1 : -1,
                          dyn.overlap_rate(k, y.data()), h.count > 1 ? 1 : 0});
    dyn.set_mode(k, make);
    if (h.count > opt.max_pair_events && !dyn.sliding(k)) {
      dyn.set_sliding(k);
      ++run.sliding_pairs;
    }
  };

  auto wall_last_ckpt = Clock::now(), wall_last_progress = Clock::now();
  auto housekeeping = [&](double t, const Eigen::VectorXd& y, double h) -> bool {
    if (cb.progress && since(wall_last_progress) > 1.0) {
      snapshot(t, y, h);
      cb.progress(run);
      wall_last_progress = Clock::now();
    }
    if (cb.should_stop && cb.should_stop()) {
      snapshot(t, y, h);
      run.status = "interrupted";
      run.message = "stopped by a signal; continue with --resume";
      return true;
    }
    if (cb.checkpoint && opt.checkpoint_interval > 0 && since(wall_last_ckpt) > opt.checkpoint_interval) {
      snapshot(t, y, h);
      cb.checkpoint(run);
      wall_last_ckpt = Clock::now();
    }
    return false;
  };
  auto finish = [&](double t, const Eigen::VectorXd& y, double h) {
    snapshot(t, y, h);
    if (run.status == "running") run.status = relaxed ? "relaxed" : "finished";
    if (cb.checkpoint) cb.checkpoint(run);
  };

  if (run.next_sample == 0 && times[0] == 0.0 && run.t == 0.0) {
    record(0.0, run.y);
    run.next_sample = 1;
  }

  if (opt.integrator == "modes") {
    // The exact linear response of the linearised scene, from its eigenmodes.
    if (!opt.scene.linearised)
      throw InputError(
          "integrator = \"modes\" is the exact solution of the linearised dynamics: set dynamics = "
          "\"linearised\"");
    const integrate::LinearResponse modes(dyn);
    for (; run.next_sample < times.size(); ++run.next_sample) {
      const Eigen::VectorXd y = modes.state(times[run.next_sample]);
      record(times[run.next_sample], y);
      if (housekeeping(times[run.next_sample], y, 0.0)) return;
    }
    finish(times.back(), modes.state(times.back()), 0.0);
    return;
  }

  if (opt.integrator == "verlet") {
    integrate::VelocityVerlet vv(dyn, opt.dt);
    vv.start(run.t, run.y);
    const double chunk = 2000.0 * opt.dt;
    while (run.next_sample < times.size() && !relaxed) {
      const double target = std::min(times[run.next_sample], vv.t() + chunk);
      vv.advance_to(target);
      steps_now = verlet_base + vv.steps();
      run.verlet_steps = steps_now;
      if (opt.max_steps > 0 && steps_now > opt.max_steps) {
        snapshot(vv.t(), vv.y(), opt.dt);
        run.status = "failed";
        run.message = fmt::format("the step budget max_steps = {} is spent at t = {:.6e} tau0 (step size {})",
                                  opt.max_steps, vv.t(), opt.dt);
        if (cb.checkpoint) cb.checkpoint(run);
        throw ConvergenceError(run.message);
      }
      if (vv.t() >= times[run.next_sample]) {
        record(vv.t(), vv.y());
        ++run.next_sample;
      }
      if (housekeeping(vv.t(), vv.y(), opt.dt)) return;
    }
    run.rhs_evals += vv.rhs_evals();
    finish(vv.t(), vv.y(), opt.dt);
    return;
  }

  integrate::StiffOptions co;
  co.method = opt.integrator == "esdirk" ? integrate::StiffMethod::kEsdirk : integrate::StiffMethod::kBdf;
  co.rtol = opt.rtol;
  // Displacements and velocities scale with the imposed strain (start-up: its final value).
  const double strain_scale = startup ? opt.gamma_dot * opt.t_end : std::abs(opt.gamma0);
  co.atol = Eigen::VectorXd::Constant(dyn.size(), opt.atol_scale * opt.rtol * strain_scale);
  co.max_order = opt.max_order;
  co.pcg = opt.linear_solver == "pcg";
  co.setup_delta_gamma = opt.setup_delta_gamma;
  co.setup_frequency = static_cast<long>(opt.setup_frequency);
  co.stability_limit_detection = opt.stability_limit_detection;
  co.roots = opt.scene.events && !opt.scene.linearised;
  const auto integrator = integrate::make_stiff_integrator(dyn, co);
  integrate::StiffIntegrator& cv = *integrator;
  const double t_stop = times.back();
  cv.start(run.t, run.y, run.last_step, t_stop);
  Eigen::VectorXd ytmp, yn, f_old, f_new, ewt;
  const double quarter_skin = 0.25 * opt.scene.skin;
  int failures_in_row = 0;
  while (true) {
    integrate::StiffIntegrator::Outcome out;
    try {
      try {
        if (opt.event_targeting && co.roots) {
          // Aim the end of the next step just past the soonest predicted crossing, so that the
          // solver overshoots the root by little and may keep its history there.
          const double tn = cv.internal_time();
          cv.interpolate(tn, yn);
          dyn.set_time(tn);
          const double dt = dyn.time_to_next_crossing(yn.data());
          if (dt < cv.next_step()) cv.set_target(tn + dt * (1.0 + opt.event_target_overshoot));
        }
        out = cv.step();
        failures_in_row = 0;
      } catch (const ConvergenceError&) {
        // A failed step leaves CVODE at its last good state. A discontinuity the root finder
        // does not see (a pair retired as grazing, a mode out of step with its overlap) can make
        // CVODE give up there; restart once the modes agree with the overlaps, a few times in a row.
        if (++failures_in_row > 4) throw;
        ++run.recoveries;
        dyn.set_time(cv.t());
        run.missed_crossings += static_cast<std::int64_t>(dyn.sync_modes(cv.y().data()));
        cv.start(cv.t(), cv.y(), 0.0, times.back());
        continue;
      }
      run.cvode = base;
      run.cvode += cv.stats();
      steps_now = run.cvode.steps;
      if (opt.max_steps > 0 && steps_now > opt.max_steps)
        throw ConvergenceError(
            fmt::format("the step budget max_steps = {} is spent at t = {:.6e} tau0 (step size "
                        "{:.3e}); raise max_steps or loosen rtol",
                        opt.max_steps, cv.t(), cv.last_step()));
    } catch (const ConvergenceError& e) {
      run.cvode = base;
      run.cvode += cv.stats();
      snapshot(cv.t(), cv.y(), cv.last_step());
      run.status = "failed";
      run.message = e.what();
      if (cb.checkpoint) cb.checkpoint(run);
      throw;
    }
    const double t = cv.t();
    while (run.next_sample < times.size() && times[run.next_sample] <= t) {
      cv.interpolate(times[run.next_sample], ytmp);
      record(times[run.next_sample], ytmp);
      ++run.next_sample;
    }
    dyn.set_time(t);
    if (relaxed || out == integrate::StiffIntegrator::Outcome::kStop || run.next_sample >= times.size()) break;
    bool restart = false;
    const Eigen::VectorXd& y = cv.y();
    if (out == integrate::StiffIntegrator::Outcome::kRoot) {
      const auto found = cv.roots_found();
      // The solver has already stepped past the root, to tn, with the old modes. Where the
      // change of the right-hand side the flips make, integrated over (t, tn], is small in
      // the norm of the local error test, the history is kept; otherwise the solver restarts at t.
      const double tn = cv.internal_time();
      const bool may_continue = opt.event_continue_tol > 0.0 && tn > t;
      if (may_continue) {
        cv.interpolate(tn, yn);
        dyn.set_time(tn);
        f_old.resize(dyn.size());
        dyn.rhs(yn.data(), f_old.data());
      }
      const auto sliding_before = run.sliding_pairs;
      for (std::size_t k = 0; k < found.size(); ++k) {
        if (found[k] == 0) continue;
        const bool make = found[k] > 0;
        if (make == (dyn.modes()[k] != 0)) continue;
        log_crossing(k, make, t, y);
      }
      restart = true;
      if (may_continue && run.sliding_pairs == sliding_before) {
        f_new.resize(dyn.size());
        dyn.set_time(tn);
        dyn.rhs(yn.data(), f_new.data());
        cv.error_weights(ewt);
        const double jump =
            0.5 * (tn - t) * std::sqrt((f_new - f_old).cwiseProduct(ewt).squaredNorm() / static_cast<double>(ewt.size()));
        restart = !(jump <= opt.event_continue_tol);
        dyn.set_time(t);
      }
    }
    if (dyn.max_displacement_since_build(y.data()) > quarter_skin) {
      dyn.rebuild(y.data());
      restart = true;
    }
    if (!restart && out == integrate::StiffIntegrator::Outcome::kRoot) cv.continue_after_roots();
    if (restart) {
      // Crossings the root finder could not report (an overlap exactly zero at a restart)
      // are caught here, so no mode disagrees with its overlap when the integrator restarts.
      if (opt.scene.events) {
        for (std::size_t k = 0; k < dyn.pairs().size(); ++k) {
          if (dyn.sliding(k)) continue;
          const double d = dyn.overlap(k, y.data());
          const bool in = dyn.modes()[k] != 0;
          if ((in && d < 0.0) || (!in && d > 0.0)) {
            log_crossing(k, !in, t, y);
            ++run.missed_crossings;
          }
        }
      }
      cv.start(t, y, cv.last_step(), t_stop);
    }
    if (housekeeping(t, y, cv.last_step())) return;
  }
  run.cvode = base;
  run.cvode += cv.stats();
  finish(cv.t(), cv.y(), cv.last_step());
}

}  // namespace jamrheo::protocol
