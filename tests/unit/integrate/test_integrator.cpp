#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/integrator.hpp"
#include "jamrheo/integrate/linear_response.hpp"
#include "jamrheo/integrate/velocity_verlet.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/run_status.hpp"

using namespace jamrheo;

namespace {

using test::packing16;

/// Drive any integrator through `times` the way a protocol does: advance_to the next output,
/// interpolate every output it passed. The scene has no contact events.
std::vector<Eigen::VectorXd> drive(integrate::Integrator& in, const Eigen::VectorXd& y0,
                                   const std::vector<double>& times) {
  std::vector<Eigen::VectorXd> out;
  in.start(0.0, y0, 0.0, times.back());
  std::size_t next = 0;
  Eigen::VectorXd y;
  while (next < times.size()) {
    const double t_before = in.t();
    const auto o = in.advance_to(times[next]);
    REQUIRE(in.t() > t_before);
    CHECK(o != integrate::Integrator::Outcome::kEvent);  // no roots without contact events
    if (o == integrate::Integrator::Outcome::kReached) CHECK(in.t() >= times[next]);
    while (next < times.size() && times[next] <= in.t()) {
      in.interpolate(times[next], y);
      out.push_back(y);
      ++next;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("the name tables map every value to one name and back, and refuse others") {
  using integrate::IntegratorKind;
  for (const auto k :
       {IntegratorKind::kCvode, IntegratorKind::kEsdirk, IntegratorKind::kVerlet, IntegratorKind::kModes})
    CHECK(integrate::parse_integrator_kind(name(k)) == k);
  CHECK(integrate::integrator_kind_names() == "cvode, esdirk, verlet, modes");
  CHECK_FALSE(integrate::parse_integrator_kind("rk4").has_value());
  CHECK_FALSE(integrate::parse_integrator_kind("CVODE").has_value());
  using protocol::RunStatus;
  for (const auto s :
       {RunStatus::kRunning, RunStatus::kFinished, RunStatus::kRelaxed, RunStatus::kInterrupted, RunStatus::kFailed})
    CHECK(protocol::parse_run_status(name(s)) == s);
  CHECK(protocol::run_status_names() == "running, finished, relaxed, interrupted, failed");
  CHECK_FALSE(protocol::parse_run_status("done").has_value());
  CHECK(protocol::complete(RunStatus::kRelaxed));
  CHECK_FALSE(protocol::complete(RunStatus::kInterrupted));
  CHECK(protocol::parse_strain_schedule("log") == protocol::StrainSchedule::kLog);
  CHECK(protocol::parse_strain_schedule("fixed") == protocol::StrainSchedule::kFixed);
  CHECK(protocol::strain_schedule_names() == "fixed, log");
  using integrate::LinearSolverKind;
  for (const auto k : {LinearSolverKind::kAuto, LinearSolverKind::kSimplicial, LinearSolverKind::kSupernodal})
    CHECK(integrate::parse_linear_solver_kind(name(k)) == k);
  CHECK(integrate::linear_solver_kind_names() == "auto, simplicial, supernodal");
}

TEST_CASE("auto factorises supernodally from kSupernodalUnknowns unknowns on, the others as named") {
  using integrate::LinearSolverKind;
  const long n = integrate::kSupernodalUnknowns;
  CHECK_FALSE(integrate::supernodal(LinearSolverKind::kAuto, n - 1));
  CHECK(integrate::supernodal(LinearSolverKind::kAuto, n));
  CHECK(integrate::supernodal(LinearSolverKind::kSupernodal, 3));
  CHECK_FALSE(integrate::supernodal(LinearSolverKind::kSimplicial, 10 * n));
}

TEST_CASE("CHOLMOD's supernodal factorisation follows Eigen's simplicial one to round-off") {
  // The full scene (contacts by the sign of the overlap) after a large step.
  const double gamma0 = 1e-3;
  integrate::SceneOptions so;
  so.events = false;
  integrate::Dynamics d(packing16(), {2.0, 1.0}, gamma0, so);
  const std::vector<double> times{0.1, 1.0, 10.0, 100.0, 1000.0};
  const Eigen::VectorXd y0 = Eigen::VectorXd::Zero(d.size());
  auto G = [&](const Eigen::VectorXd& y) { return d.observe(0.0, y.data()).dsigma(0, 1) / gamma0; };
  integrate::IntegratorOptions io;
  io.stiff.rtol = 1e-10;
  io.stiff.atol = Eigen::VectorXd::Constant(d.size(), 1e-10 * gamma0);
  std::vector<std::vector<Eigen::VectorXd>> got;
  std::vector<integrate::SolverStats> stats;
  for (const auto kind : {integrate::LinearSolverKind::kSimplicial, integrate::LinearSolverKind::kSupernodal}) {
    io.stiff.linear_solver = kind;
    const auto in = integrate::make_integrator(d, io);
    got.push_back(drive(*in, y0, times));
    stats.push_back(in->stats());
  }
  REQUIRE(got[0].size() == times.size());
  REQUIRE(got[1].size() == times.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k)
    worst = std::max(worst, std::abs(G(got[0][k]) - G(got[1][k])) / std::abs(G(got[0][k])));
  MESSAGE("largest relative difference of G_r: " << worst);
  CHECK(worst < 1e-8);
  for (const auto& s : stats) {
    CHECK(s.factorisations > 0);
    CHECK(s.nonzeros > 0);
  }
}

TEST_CASE("make_integrator refuses an integrator its scene cannot carry") {
  integrate::IntegratorOptions io;
  integrate::Dynamics full(packing16(), {2.0, 1.0}, 1e-6, {});
  io.kind = integrate::IntegratorKind::kModes;
  CHECK_THROWS_AS(integrate::make_integrator(full, io), InputError);
  io.kind = integrate::IntegratorKind::kVerlet;  // events on: Verlet would never flip a mode
  CHECK_THROWS_AS(integrate::make_integrator(full, io), InputError);
  integrate::SceneOptions by_sign;
  by_sign.events = false;
  integrate::Dynamics sign(packing16(), {2.0, 1.0}, 1e-6, by_sign);
  CHECK_NOTHROW(integrate::make_integrator(sign, io));
}

TEST_CASE("Verlet lands on its targets, a bounded number of steps per call, and has no dense output") {
  integrate::SceneOptions so;
  so.events = false;
  integrate::Dynamics d(packing16(), {2.0, 1.0}, 1e-4, so);
  const double dt = 0.01;
  integrate::VelocityVerlet vv(d, dt);
  vv.start(0.0, Eigen::VectorXd::Zero(d.size()));
  const double far = 3.5 * static_cast<double>(integrate::VelocityVerlet::kStepsPerAdvance) * dt;
  int calls = 0;
  integrate::Integrator::Outcome o{};
  do {
    o = vv.advance_to(far);
    ++calls;
  } while (o == integrate::Integrator::Outcome::kStep);
  CHECK(calls == 4);
  CHECK(vv.t() == far);
  // Each landing may add one short step to the rounding of t.
  const auto n = static_cast<long>(std::round(far / dt));
  CHECK(vv.stats().steps >= n);
  CHECK(vv.stats().steps <= n + calls);
  Eigen::VectorXd y;
  vv.interpolate(far, y);
  CHECK(y == vv.y());
  CHECK_THROWS_AS(vv.interpolate(0.5 * far, y), std::logic_error);
}

TEST_CASE("through the one interface, BDF, ESDIRK and Verlet follow the eigenmode solution") {
  integrate::SceneOptions so;
  so.linearised = true;
  const double gamma0 = 1e-6;
  integrate::Dynamics d(packing16(), {2.0, 1.0}, gamma0, so);
  const std::vector<double> times{0.05, 0.3, 1.0, 2.0, 7.5, 30.0, 100.0};
  const Eigen::VectorXd y0 = Eigen::VectorXd::Zero(d.size());
  auto G = [&](const Eigen::VectorXd& y) { return d.observe(0.0, y.data()).dsigma(0, 1) / gamma0; };
  integrate::IntegratorOptions io;
  io.kind = integrate::IntegratorKind::kModes;
  const auto modes = integrate::make_integrator(d, io);
  const auto exact = drive(*modes, y0, times);
  const integrate::LinearResponse lr(d);
  for (std::size_t k = 0; k < times.size(); ++k) CHECK(exact[k] == lr.state(times[k]));
  io.stiff.rtol = 1e-10;
  io.stiff.atol = Eigen::VectorXd::Constant(d.size(), 1e-10 * gamma0);
  io.dt = 1e-3;
  for (const auto& [kind, tol] :
       {std::pair{integrate::IntegratorKind::kCvode, 1e-8}, std::pair{integrate::IntegratorKind::kEsdirk, 1e-8},
        std::pair{integrate::IntegratorKind::kVerlet, 2e-4}}) {
    CAPTURE(name(kind));
    io.kind = kind;
    const auto in = integrate::make_integrator(d, io);
    const auto got = drive(*in, y0, times);
    REQUIRE(got.size() == times.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < times.size(); ++k)
      worst = std::max(worst, std::abs(G(got[k]) - G(exact[k])) / std::abs(G(exact[k])));
    MESSAGE(name(kind) << ": largest relative error of G_r " << worst);
    CHECK(worst < tol);
    CHECK(in->stats().steps > 0);
  }
}

TEST_CASE("the rebuild rule: a quarter of the skin in the full scene, never in the linearised one") {
  integrate::SceneOptions so;
  integrate::Dynamics full(packing16(), {2.0, 1.0}, 0.0, so);
  so.linearised = true;
  integrate::Dynamics lin(packing16(), {2.0, 1.0}, 0.0, so);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(full.size());
  y[full.u_index(3)] = 0.24 * so.skin;
  CHECK_FALSE(full.pairs_stale(0.0, y.data()));
  y[full.u_index(3)] = 0.26 * so.skin;
  CHECK(full.pairs_stale(0.0, y.data()));
  CHECK_FALSE(lin.pairs_stale(0.0, y.data()));
}

TEST_CASE("a linearised relaxation to t = 1e9 ends on the strained equilibrium, the network's translation at rest") {
  // The stiff integrators integrate the deviation from the strained equilibrium: near it the
  // right-hand side has no rounding floor, and the rigid translation of the network (a free mode)
  // is not driven by the rounding of the forcing.
  integrate::SceneOptions so;
  so.linearised = true;
  const double gamma0 = 1e-6;
  integrate::Dynamics d(test::prepared(64, 1e-5, 2), {2.0, 1.0}, gamma0, so);
  REQUIRE(d.has_equilibrium());
  Eigen::VectorXd yeq(d.size());
  d.equilibrium(0.0, yeq.data());
  for (const auto kind : {integrate::IntegratorKind::kCvode, integrate::IntegratorKind::kEsdirk}) {
    CAPTURE(name(kind));
    integrate::IntegratorOptions io;
    io.kind = kind;
    io.stiff.atol = Eigen::VectorXd::Constant(d.size(), io.stiff.rtol * gamma0);
    const auto in = integrate::make_integrator(d, io);
    const auto got = drive(*in, Eigen::VectorXd::Zero(d.size()), {1e3, 1e6, 1e9});
    REQUIRE(got.size() == 3);
    const Eigen::VectorXd& y = got.back();
    const double G = d.observe(1e9, y.data()).dsigma(0, 1), Geq = d.observe(1e9, yeq.data()).dsigma(0, 1);
    CHECK(std::abs(G / Geq - 1.0) < 1e-9);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double mass = 0.0;
    for (std::size_t i = 0; i < d.particles(); ++i) {
      if (yeq[d.u_index(i)] == 0.0 && yeq[d.u_index(i) + 1] == 0.0) continue;  // outside the network
      const double m = d.reduced_mass(static_cast<Index>(2 * i));
      mean += m * Eigen::Vector2d(y[d.u_index(i)], y[d.u_index(i) + 1]);
      mass += m;
    }
    mean /= mass;
    MESSAGE(name(kind) << ": " << in->stats().steps << " steps; network translation " << mean.norm()
                       << " against |y_eq| " << yeq.lpNorm<Eigen::Infinity>());
    CHECK(mean.norm() < 1e-4 * yeq.lpNorm<Eigen::Infinity>());
  }
}
