#include <doctest/doctest.h>

#include <cmath>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/linear_response.hpp"
#include "jamrheo/integrate/stiff_integrator.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/protocol/relax.hpp"

using namespace jamrheo;

namespace {

State packing(std::size_t n, double p, std::uint64_t seed, double alpha = 2.0) {
  return test::prepared(n, p, seed, alpha);
}

using test::packing16;

double max_rel_diff(const std::vector<protocol::RelaxSample>& a, const std::vector<protocol::RelaxSample>& b) {
  REQUIRE(a.size() == b.size());
  double m = 0.0;
  for (std::size_t k = 1; k < a.size(); ++k) {
    REQUIRE(a[k].t == b[k].t);
    m = std::max(m, std::abs(a[k].G_r - b[k].G_r) / std::abs(b[k].G_r));
  }
  return m;
}

/// The step strain of a relaxation's options.
protocol::StepStrain& step(protocol::RelaxOptions& o) { return *o.loading.as<protocol::StepStrain>(); }

protocol::RelaxRun run_relax(const State& s, protocol::RelaxOptions o, const protocol::RelaxCallbacks& cb = {}) {
  protocol::RelaxRun r;
  r.options = o;
  protocol::relax(s, 2.0, r, cb);
  return r;
}

}  // namespace

TEST_CASE("two disks in contact relax as the closed-form damped oscillator and part at the root") {
  // Radii 0.5 and 0.7 side by side along x: x = r - S obeys mu x'' + tau0 x' + x / S = 0 while
  // in contact (harmonic; no spin is excited), and the contact breaks where x first reaches 0.
  State s;
  s.box = geometry::LeesEdwardsBox(10.0, 10.0);
  const double R1 = 0.5, R2 = 0.7, S = R1 + R2, delta0 = 0.01;
  s.pos = {Vec2(3.0, 5.0), Vec2(3.0 + S * (1.0 - delta0), 5.0)};
  s.radius = {R1, R2};
  s.set_at_rest();
  integrate::Dynamics d(s, {2.0, 1.0}, 0.0, {});
  integrate::StiffOptions co;
  co.rtol = 1e-10;
  co.atol = Eigen::VectorXd::Constant(d.size(), 1e-14);
  SUBCASE("BDF") { co.method = integrate::StiffMethod::kBdf; }
  SUBCASE("ESDIRK") { co.method = integrate::StiffMethod::kEsdirk; }
  CAPTURE(static_cast<int>(co.method));
  const auto integrator = integrate::make_stiff_integrator(d, co);
  auto& cv = *integrator;
  cv.start(0.0, Eigen::VectorXd::Zero(d.size()));
  const double mu = s.mass(0) * s.mass(1) / (s.mass(0) + s.mass(1));
  const double beta = 1.0 / (2.0 * mu), wd = std::sqrt(1.0 / (mu * S) - beta * beta);
  auto x_exact = [&](double t) {
    return -delta0 * S * std::exp(-beta * t) * (std::cos(wd * t) + beta / wd * std::sin(wd * t));
  };
  const double t_break = (kPi - std::atan(wd / beta)) / wd;
  double worst = 0.0;
  Eigen::VectorXd y;
  while (true) {
    const auto out = cv.step();
    for (double t = 0.1; t < std::min(cv.t(), t_break); t += 0.1) {
      if (t <= cv.t() - cv.last_step()) continue;
      cv.interpolate(t, y);
      const double x = (d.position(1, 0.0, y.data()) - d.position(0, 0.0, y.data())).norm() - S;
      worst = std::max(worst, std::abs(x - x_exact(t)));
    }
    if (out == integrate::StiffIntegrator::StepOutcome::kRoot) break;
    REQUIRE(cv.t() < 2.0 * t_break);
  }
  const auto found = cv.roots_found();
  REQUIRE(found.size() == 1);
  CHECK(found[0] == -1);  // the overlap falls through zero: a break
  CHECK(cv.t() == doctest::Approx(t_break).epsilon(1e-8));
  CHECK(worst < 1e-8 * delta0 * S);
}

TEST_CASE("without damping the total energy is conserved through contact changes") {
  State s = test::random_sheared_state(20, 0.8, 4, 0.1);
  integrate::Dynamics d(s, {2.0, 0.0}, 0.0, {});
  Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    y[d.v_index(i)] = 0.1 * s.vel[i].x();
    y[d.v_index(i) + 1] = 0.1 * s.vel[i].y();
  }
  integrate::StiffOptions co;
  co.rtol = 1e-10;
  co.atol = Eigen::VectorXd::Constant(d.size(), 1e-12);
  SUBCASE("BDF") { co.method = integrate::StiffMethod::kBdf; }
  SUBCASE("ESDIRK") { co.method = integrate::StiffMethod::kEsdirk; }
  CAPTURE(static_cast<int>(co.method));
  const auto integrator = integrate::make_stiff_integrator(d, co);
  auto& cv = *integrator;
  cv.start(0.0, y);
  auto energy = [&](const Eigen::VectorXd& yy) {
    const auto o = d.observe(0.0, yy.data());
    return o.energy + o.kinetic;
  };
  const double e0 = energy(y);
  double worst = 0.0;
  int events = 0;
  while (cv.t() < 50.0) {
    const auto out = cv.step();
    worst = std::max(worst, std::abs(energy(cv.y()) - e0));
    if (out == integrate::StiffIntegrator::StepOutcome::kRoot) {
      const auto f = cv.roots_found();
      for (std::size_t k = 0; k < f.size(); ++k)
        if (f[k] != 0) {
          d.contacts().set_mode(k, f[k] > 0);
          ++events;
        }
      cv.start(cv.t(), cv.y(), cv.last_step());
    }
    if (d.max_displacement_since_build(0.0, cv.y().data()) > 0.05) {
      d.rebuild(0.0, cv.y().data());
      cv.start(cv.t(), cv.y(), cv.last_step());
    }
  }
  CHECK(events > 10);
  CHECK(worst < 1e-6 * e0);
}

TEST_CASE("CVODE agrees with the converged velocity-Verlet reference, which converges at first order") {
  protocol::RelaxOptions o;
  step(o).gamma0 = 1e-4;
  step(o).t_end = 20.0;
  o.samples_per_decade = 10;
  o.rtol = 1e-10;
  const auto ref = run_relax(packing16(), o);
  o.integrator = integrate::IntegratorKind::kVerlet;
  o.dt = 2e-3;
  const double e2 = max_rel_diff(run_relax(packing16(), o).samples, ref.samples);
  o.dt = 1e-3;
  const double e1 = max_rel_diff(run_relax(packing16(), o).samples, ref.samples);
  MESSAGE("Verlet error " << e2 << " at dt = 2e-3, " << e1 << " at dt = 1e-3");
  CHECK(e1 < 1e-3);
  CHECK(e2 / e1 > 1.7);
  CHECK(e2 / e1 < 2.5);
}

TEST_CASE("CVODE and ESDIRK reproduce the exact linear response from the normal modes") {
  protocol::RelaxOptions o;
  SUBCASE("BDF") {}
  SUBCASE("ESDIRK") { o.integrator = integrate::IntegratorKind::kEsdirk; }
  CAPTURE(name(o.integrator));
  step(o).gamma0 = 1e-9;
  step(o).t_end = 1e4;
  o.samples_per_decade = 5;
  o.rtol = 1e-10;
  o.scene.linearised = true;
  // The full dynamics at this strain resolve forces to ~1e-9 of their change: rtol 1e-8.
  integrate::Dynamics lin(packing16(), {2.0, 1.0}, step(o).gamma0, o.scene);
  const integrate::LinearResponse exact(lin);
  const auto cvode_lin = run_relax(packing16(), o);
  o.scene.linearised = false;
  o.rtol = 1e-8;
  const auto cvode_full = run_relax(packing16(), o);
  double worst_lin = 0.0, worst_full = 0.0;
  for (std::size_t k = 1; k < cvode_lin.samples.size(); ++k) {
    const auto& s = cvode_lin.samples[k];
    const Eigen::VectorXd y = exact.state(s.t);
    const double G = lin.observe(0.0, y.data()).dsigma(0, 1) / step(o).gamma0;
    worst_lin = std::max(worst_lin, std::abs(s.G_r - G) / std::abs(G));
    worst_full = std::max(worst_full, std::abs(cvode_full.samples[k].G_r - G) / std::abs(G));
  }
  MESSAGE("linearised scene vs modes " << worst_lin << ", full dynamics vs modes " << worst_full);
  CHECK(cvode_full.events.empty());
  CHECK(worst_lin < 1e-7);
  CHECK(worst_full < 1e-6);
}

TEST_CASE("G_r at long times equals G0 from the Hessian") {
  protocol::RelaxOptions o;
  step(o).gamma0 = 1e-8;
  step(o).t_end = 1e7;
  o.stop_when_relaxed = true;
  o.relaxed_tol = 1e-9;
  const auto r = run_relax(packing16(), o);
  CHECK(r.status == protocol::RunStatus::kRelaxed);
  CHECK(r.samples.back().t < step(o).t_end);
  CHECK(r.samples.back().G_r == doctest::Approx(r.G0).epsilon(1e-6));
  // And G_r(0+) is the affine modulus.
  CHECK(r.samples.front().G_r == doctest::Approx(r.G_affine).epsilon(1e-6));
  // Linear response about the packing: both limits to the precision of the solvers.
  o.scene.linearised = true;
  step(o).gamma0 = 1e-6;
  const auto l = run_relax(packing16(), o);
  CHECK(std::abs(l.samples.back().G_r / l.G0 - 1.0) < 1e-9);
  CHECK(std::abs(l.samples.front().G_r / l.G_affine - 1.0) < 1e-12);
}

TEST_CASE("at a strain of 1e-10 the full dynamics follow linear response once residual forces are subtracted") {
  const State s = packing(64, 1e-3, 7);
  protocol::RelaxOptions o;
  step(o).gamma0 = 1e-10;
  step(o).t_end = 1e5;
  o.samples_per_decade = 4;
  o.scene.subtract_residual_forces = true;
  const auto full = run_relax(s, o);
  o.scene.linearised = true;
  const auto lin = run_relax(s, o);
  const double d = max_rel_diff(full.samples, lin.samples);
  MESSAGE("full (residual forces subtracted) vs linearised at gamma0 = 1e-10: " << d);
  CHECK(full.events.empty());
  CHECK(d < 1e-6);
}

TEST_CASE("start-up at small strain is the superposition of step responses (Eq. 17)") {
  // Linear response: the elastic stress of start-up is gamma_dot int_0^t G_r(t') dt'. The
  // viscous stress is not: start-up begins with affine velocities and no spins, which relax to
  // the flow's own within ~tau0, while a step from rest has no such transient. It settles to a
  // constant, so at t >> tau0 sigma / gamma -> (1/t) int_0^t G_r (Eq. 17).
  protocol::RelaxOptions o;
  step(o).gamma0 = 1e-9;
  step(o).t_min = 0.01;
  step(o).t_end = 100.0;
  o.samples_per_decade = 400;
  o.rtol = 1e-9;
  const auto relax = run_relax(packing16(), o);
  o.loading = protocol::LinearShear{1e-9, 1e-9 * 0.01, 1e-9 * 100.0};
  o.samples_per_decade = 10;
  const auto start = run_relax(packing16(), o);
  REQUIRE(start.status == protocol::RunStatus::kFinished);
  CHECK(relax.events.empty());
  CHECK(start.events.empty());
  auto integral = [&](double t1, double t2) {
    double sum = 0.0;
    for (std::size_t k = 1; k + 1 < relax.samples.size(); ++k) {
      const auto& a = relax.samples[k];
      const auto& b = relax.samples[k + 1];
      if (a.t >= t1 - 1e-12 && b.t <= t2 + 1e-12) sum += 0.5 * (a.G_r + b.G_r) * (b.t - a.t);
    }
    return sum;
  };
  // Start-up samples lie on the relaxation grid (10 per decade divides 400).
  const auto& S = start.samples;
  auto elastic = [&](const protocol::RelaxSample& x) { return x.sigma_xy - x.sigma_xy_viscous; };
  double worst = 0.0;
  for (std::size_t k = 5; k < S.size(); k += 5) {
    const double lhs = (elastic(S[k]) - elastic(S[0])) / o.loading.strain_rate();
    const double rhs = integral(S[0].t, S[k].t);
    worst = std::max(worst, std::abs(lhs - rhs) / std::abs(rhs));
  }
  MESSAGE("elastic stress of start-up vs gamma_dot * integral of G_r: " << worst);
  CHECK(worst < 1e-5);
  // The viscous stress has settled by t = 10 (changes < 2 % of the elastic growth after).
  const auto& s10 = S[S.size() - 11];
  REQUIRE(s10.t == doctest::Approx(10.0));
  CHECK(std::abs(S.back().sigma_xy_viscous - s10.sigma_xy_viscous) < 0.02 * (elastic(S.back()) - elastic(s10)));
}

TEST_CASE("a run interrupted, written, read back and resumed equals the uninterrupted run") {
  const State s = packing(32, 1e-3, 5);
  protocol::RelaxOptions o;
  step(o).gamma0 = 1e-5;
  step(o).t_end = 1e3;
  o.rtol = 1e-9;
  SUBCASE("relaxation") {}
  SUBCASE("start-up") { o.loading = protocol::LinearShear{1e-6, 1e-6, 1e-3}; }
  CAPTURE(o.loading.protocol());
  const auto whole = run_relax(s, o);
  long steps = 0;
  protocol::RelaxCallbacks cb;
  cb.should_stop = [&] { return ++steps == 150; };
  protocol::RelaxRun part;
  part.options = o;
  protocol::relax(s, 2.0, part, cb);
  REQUIRE(part.status == protocol::RunStatus::kInterrupted);
  REQUIRE(part.samples.size() < whole.samples.size());
  const std::string path = "test_resume_relax.h5";
  io::write_relax(path, s, 2.0, part, {});
  auto back = io::read_relax(path);
  std::remove(path.c_str());
  // The loading comes back exactly; the other options are the resuming command's.
  CHECK(back.run.options.loading == o.loading);
  back.run.options = o;
  CHECK(back.run.y == part.y);
  protocol::relax(back.packing, back.alpha, back.run);
  CHECK(back.run.status == protocol::RunStatus::kFinished);
  const double diff = max_rel_diff(back.run.samples, whole.samples);
  MESSAGE("resumed vs uninterrupted: " << diff);
  CHECK(diff < 1e-6);
  CHECK(back.run.events.size() == whole.events.size());
}

TEST_CASE("a solver failure reports time and step size and keeps the data computed so far") {
  protocol::RelaxOptions o;
  step(o).gamma0 = 1e-6;
  step(o).t_end = 1e3;
  o.max_steps = 40;
  protocol::RelaxRun r;
  r.options = o;
  bool saved = false;
  protocol::RelaxCallbacks cb;
  cb.checkpoint = [&](const protocol::RelaxRun& rr) {
    saved = rr.status == protocol::RunStatus::kFailed && !rr.samples.empty();
  };
  try {
    protocol::relax(packing16(), 2.0, r, cb);
    FAIL("expected a ConvergenceError");
  } catch (const ConvergenceError& e) {
    const std::string msg = e.what();
    CHECK(msg.find("t = ") != std::string::npos);
    CHECK(msg.find("step size") != std::string::npos);
  }
  CHECK(saved);
  CHECK(r.status == protocol::RunStatus::kFailed);
  CHECK(r.samples.size() > 1);
}
