#include <doctest/doctest.h>

#include <cmath>

#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/stiff_integrator.hpp"
#include "jamrheo/protocol/contact_events.hpp"

using namespace jamrheo;

namespace {
State two_disks(double delta) {
  State s;
  s.box = geometry::LeesEdwardsBox(10.0, 10.0);
  const double R1 = 0.5, R2 = 0.7;
  s.pos = {Vec2(3.0, 5.0), Vec2(3.0 + (R1 + R2) * (1.0 - delta), 5.0)};
  s.radius = {R1, R2};
  s.set_at_rest();
  return s;
}
}  // namespace

TEST_CASE("a crossing flips the mode and is logged with its excursion; a pair crossing too often is given up") {
  const double delta = 1e-3;
  integrate::Dynamics d(two_disks(delta), {2.0, 1.0}, 0.0, {});
  REQUIRE(d.contacts().pairs().size() == 1);
  REQUIRE(d.contacts().modes()[0] == 1);
  protocol::ContactEventBook book(d, 3);
  std::vector<protocol::ContactEvent> log;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  CHECK_FALSE(book.cross(0, false, 1.0, 1e-3, y.data(), 7, log));
  REQUIRE(log.size() == 1);
  CHECK(d.contacts().modes()[0] == 0);
  CHECK(log[0].kind == -1);
  CHECK(log[0].steps == 7);
  CHECK(log[0].graze == 0);
  CHECK(std::isnan(log[0].excursion));  // the pair's first crossing
  // Its largest |delta| until the next crossing: the tracked states, here |delta| and then less.
  book.track(0.0, y.data());
  y[d.u_index(1)] = 0.3 * delta * 1.2;  // disk 1 moves away: delta falls to 0.7e-3
  book.track(0.0, y.data());
  CHECK_FALSE(book.cross(0, true, 2.0, 2e-3, y.data(), 9, log));
  CHECK(d.contacts().modes()[0] == 1);
  CHECK(log[1].excursion == doctest::Approx(delta).epsilon(1e-9));
  CHECK(log[1].graze == 1);
  CHECK_FALSE(book.cross(0, false, 3.0, 3e-3, y.data(), 9, log));
  // The fourth crossing within a decade of the first: given up as grazing.
  CHECK(book.cross(0, true, 4.0, 4e-3, y.data(), 9, log));
  CHECK(d.contacts().sliding(0));
  // A crossing more than a decade later opens a new window.
  integrate::Dynamics d2(two_disks(delta), {2.0, 1.0}, 0.0, {});
  protocol::ContactEventBook book2(d2, 1);
  CHECK_FALSE(book2.cross(0, false, 1.0, 0.0, y.data(), 0, log));
  CHECK_FALSE(book2.cross(0, true, 11.0, 0.0, y.data(), 0, log));
  CHECK(book2.cross(0, false, 12.0, 0.0, y.data(), 0, log));
}

TEST_CASE("the sweep logs and corrects every mode that disagrees with its overlap, skipping grazing pairs") {
  integrate::Dynamics d(two_disks(1e-3), {2.0, 1.0}, 0.0, {});
  protocol::ContactEventBook book(d, 20);
  std::vector<protocol::ContactEvent> log;
  const Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  std::int64_t retired = 0;
  CHECK(book.sweep(5.0, 0.0, y.data(), 3, log, retired) == 0);  // the mode agrees
  d.contacts().set_mode(0, false);                              // out, yet overlapping
  CHECK(book.sweep(5.0, 0.0, y.data(), 3, log, retired) == 1);
  REQUIRE(log.size() == 1);
  CHECK(log[0].kind == 1);
  CHECK(d.contacts().modes()[0] == 1);
  d.contacts().set_mode(0, false);
  d.contacts().set_sliding(0);
  CHECK(book.sweep(6.0, 0.0, y.data(), 3, log, retired) == 0);
  CHECK(retired == 0);
}

TEST_CASE("a grazing pair gets its root function back once its overlap leaves the band, with a fresh budget") {
  const double delta = 1e-3;
  integrate::Dynamics d(two_disks(delta), {2.0, 1.0}, 0.0, {});
  protocol::ContactEventBook book(d, 1);
  std::vector<protocol::ContactEvent> log;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  CHECK_FALSE(book.cross(0, false, 1.0, 0.0, y.data(), 0, log));
  CHECK(book.cross(0, true, 2.0, 0.0, y.data(), 0, log));  // the second crossing: given up
  REQUIRE(d.contacts().sliding(0));
  std::vector<double> g(1);
  d.overlaps(0.0, y.data(), g.data());
  CHECK(g[0] == 1.0);  // a grazing pair has no root function
  // Inside the band (|delta| = 1e-3 < 2e-3) it stays given up; the band 0 never gives it back.
  CHECK(book.track(0.0, y.data(), 2e-3) == 0);
  CHECK(book.track(0.0, y.data(), 0.0) == 0);
  CHECK(d.contacts().sliding(0));
  // Disk 1 moves apart: delta = 1e-3 - 3e-3 = -2e-3, outside a band of 1.5e-3.
  y[d.u_index(1)] = 3e-3 * 1.2;
  REQUIRE(log.size() == 2);
  CHECK(book.track(3.0, y.data(), 1.5e-3, 0.5, 4, &log) == 1);
  CHECK_FALSE(d.contacts().sliding(0));
  CHECK(d.contacts().modes()[0] == 0);  // the mode of the sign of delta: out
  // Given up in contact, given back out: the crossing it made without a root function is logged.
  REQUIRE(log.size() == 3);
  CHECK(log[2].kind == -1);
  CHECK(log[2].graze == 1);
  CHECK(log[2].t == 3.0);
  CHECK(log[2].gamma == 0.5);
  CHECK(log[2].steps == 4);
  d.overlaps(0.0, y.data(), g.data());
  CHECK(g[0] == doctest::Approx(-2e-3).epsilon(1e-9));
  CHECK(d.contacts().root_directions()[0] == 1);  // waits for the overlap to rise
  // A fresh budget: the next crossing is not given up at once, the one after is.
  CHECK_FALSE(book.cross(0, true, 3.0, 0.0, y.data(), 0, log));
  CHECK(book.cross(0, false, 4.0, 0.0, y.data(), 0, log));
  // Pressed in: given back in contact.
  y[d.u_index(1)] = -3e-3 * 1.2;
  CHECK(book.track(0.0, y.data(), 1.5e-3, 0.0, -1, &log) == 1);
  CHECK(d.contacts().modes()[0] == 1);
  REQUIRE(log.size() == 6);
  CHECK(log[5].kind == 1);
  CHECK(d.contacts().root_directions()[0] == -1);
}

TEST_CASE("with a hysteresis eta a pair's root function is its overlap less its mode's threshold") {
  const double delta = 1e-3, eta = 2e-3;
  integrate::SceneOptions so;
  so.hysteresis = eta;
  integrate::Dynamics d(two_disks(delta), {2.0, 1.0}, 0.0, so);
  REQUIRE(d.contacts().modes()[0] == 1);
  const Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  std::vector<double> g(1);
  d.overlaps(0.0, y.data(), g.data());
  CHECK(g[0] == doctest::Approx(delta + eta).epsilon(1e-9));  // in contact: breaks at delta = -eta
  Eigen::VectorXd f(d.size());
  d.rhs(0.0, y.data(), f.data());
  CHECK(f.norm() > 0.0);
  d.contacts().set_mode(0, false);
  d.overlaps(0.0, y.data(), g.data());
  CHECK(g[0] == doctest::Approx(delta - eta).epsilon(1e-9));  // out: makes at delta = +eta
  // Overlapping by less than eta and out of contact: no force, nothing to correct; the
  // observables still count the overlap as a contact (they count by the sign of delta).
  d.rhs(0.0, y.data(), f.data());
  CHECK(f.norm() == 0.0);
  CHECK(d.observe(0.0, y.data()).contacts == 1);
  protocol::ContactEventBook book(d, 20);
  std::vector<protocol::ContactEvent> log;
  std::int64_t retired = 0;
  CHECK(book.sweep(1.0, 0.0, y.data(), 0, log, retired) == 0);
  // Beyond the threshold the sweep corrects the mode.
  integrate::SceneOptions narrow = so;
  narrow.hysteresis = 0.5 * delta;
  integrate::Dynamics d2(two_disks(delta), {2.0, 1.0}, 0.0, narrow);
  d2.contacts().set_mode(0, false);
  protocol::ContactEventBook book2(d2, 20);
  CHECK(book2.sweep(1.0, 0.0, y.data(), 0, log, retired) == 1);
  CHECK(d2.contacts().modes()[0] == 1);
}

TEST_CASE("with a hysteresis eta two disks that approach make contact where delta reaches +eta, not 0") {
  // Apart by a gap, disk 1 moving towards disk 0: the root finder stops at delta = eta.
  const double eta = 1e-4;
  integrate::SceneOptions so;
  so.hysteresis = eta;
  so.spins = false;
  integrate::Dynamics d(two_disks(-1e-3), {2.0, 1.0}, 0.0, so);
  REQUIRE(d.contacts().modes()[0] == 0);
  integrate::StiffOptions co;
  co.rtol = 1e-10;
  co.atol = Eigen::VectorXd::Constant(d.size(), 1e-14);
  const auto in = integrate::make_stiff_integrator(d, co);
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(d.size());
  y0[d.v_index(1)] = -1e-3;  // closes the gap of 1.2e-3 in about 1.2 tau0
  in->start(0.0, y0);
  integrate::StiffIntegrator::StepOutcome out{};
  while ((out = in->step()) != integrate::StiffIntegrator::StepOutcome::kRoot) REQUIRE(in->t() < 10.0);
  REQUIRE(in->roots_found()[0] == 1);
  CHECK(d.overlap(0, in->t(), in->y().data()) == doctest::Approx(eta).epsilon(1e-6));
  CHECK(d.contacts().modes()[0] == 0);  // the caller flips the mode
}

TEST_CASE("with the smooth band a pair crossing back within the band is given up at once, and its exit is logged") {
  const double delta = 1e-3;
  integrate::SceneOptions opt;
  opt.smooth_band = 1e-4;
  integrate::Dynamics d(two_disks(delta), {2.0, 1.0}, 0.0, opt);
  protocol::ContactEventBook book(d, 20, 2e-3);
  std::vector<protocol::ContactEvent> log;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  // The first crossing: no excursion yet, not given up. Then |delta| stays at 1e-3 <= 2e-3.
  CHECK_FALSE(book.cross(0, false, 1.0, 0.0, y.data(), 0, log));
  CHECK(book.track(1.5, y.data(), 2e-3, 0.0, 5, &log) == 0);
  CHECK(book.cross(0, true, 2.0, 0.0, y.data(), 0, log));
  CHECK(d.contacts().sliding(0));
  CHECK(d.contacts().in(0));
  REQUIRE(log.size() == 2);
  // It leaves the band out of contact: given back out, and the crossing it made in the band is logged.
  y[d.u_index(1)] = 3e-3 * 1.2;
  CHECK(book.track(3.0, y.data(), 2e-3, 0.25, 9, &log) == 1);
  CHECK_FALSE(d.contacts().sliding(0));
  CHECK_FALSE(d.contacts().in(0));
  REQUIRE(log.size() == 3);
  CHECK(log[2].kind == -1);
  CHECK(log[2].t == 3.0);
  CHECK(log[2].gamma == 0.25);
  CHECK(log[2].steps == 9);
  CHECK(log[2].graze == 1);
  CHECK(log[2].excursion == doctest::Approx(2e-3).epsilon(1e-9));
  // A pair that crosses back after leaving the band is not given up.
  y[d.u_index(1)] = 0.0;
  CHECK_FALSE(book.cross(0, true, 4.0, 0.0, y.data(), 0, log));
  CHECK_FALSE(d.contacts().sliding(0));
  // Given back in the mode it was given up in: nothing to log.
  y[d.u_index(1)] = 1.5e-3 * 1.2;  // delta -5e-4: within the band
  CHECK(book.track(4.5, y.data(), 2e-3, 0.0, 0, &log) == 0);
  CHECK(book.cross(0, false, 5.0, 0.0, y.data(), 0, log));  // back within the band: given up, out
  y[d.u_index(1)] = 4e-3 * 1.2;
  const auto before = log.size();
  CHECK(book.track(6.0, y.data(), 2e-3, 0.0, 0, &log) == 1);
  CHECK(log.size() == before);
}
