#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "helpers.hpp"
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "touched_packings.hpp"

using namespace jamrheo;
using integrate::Dynamics;
using integrate::SceneOptions;

namespace {

/// A displaced, moving configuration of a Dynamics built on a random sheared state.
Eigen::VectorXd random_unknowns(const Dynamics& d, std::uint64_t seed, double du, double dv) {
  physics::Rng rng(seed);
  Eigen::VectorXd y(d.size());
  const Index n2 = static_cast<Index>(2 * d.particles());
  for (Index k = 0; k < y.size(); ++k) y[k] = (rng.uniform() - 0.5) * (k < n2 ? du : dv);
  return y;
}

Eigen::MatrixXd fd_jacobian(const Dynamics& d, const Eigen::VectorXd& y, double h) {
  const Index n = d.size();
  Eigen::MatrixXd J(n, n);
  Eigen::VectorXd fp(n), fm(n);
  for (Index k = 0; k < n; ++k) {
    Eigen::VectorXd yp = y, ym = y;
    yp[k] += h;
    ym[k] -= h;
    d.rhs(0.0, yp.data(), fp.data());
    d.rhs(0.0, ym.data(), fm.data());
    J.col(k) = (fp - fm) / (2 * h);
  }
  return J;
}

/// Two disks of radii R1 and R2 side by side along x at overlap delta, at rest.
State two_disks_apart(double R1, double R2, double delta) {
  State s;
  s.box = geometry::LeesEdwardsBox(10.0, 10.0);
  s.pos = {Vec2(3.0, 5.0), Vec2(3.0 + (R1 + R2) * (1.0 - delta), 5.0)};
  s.radius = {R1, R2};
  s.set_at_rest();
  return s;
}

}  // namespace

TEST_CASE("the right-hand side equals the tested force code (images, viscous forces, spins)") {
  // Dynamics at u = 0 reproduces compute_forces on the same configuration, strained by gamma.
  const double gamma = 0.07;
  State s = test::random_sheared_state(40, 0.9, 5, 0.23);
  const physics::PowerLawContact law{2.0, 1.0};
  Dynamics d(s, law, gamma, {});
  Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    y[d.v_index(i)] = s.vel[i].x();
    y[d.v_index(i) + 1] = s.vel[i].y();
    y[d.w_index(i)] = s.omega[i];
  }
  Eigen::VectorXd f(d.size());
  d.rhs(0.0, y.data(), f.data());
  // The same state with the strain applied by hand.
  State t = s;
  t.box.set_gamma(s.box.gamma() + gamma);
  for (auto& p : t.pos) p.x() += gamma * p.y();
  neighbor::NeighborList nl;
  nl.build(t.box, t.pos, t.radius, 0.3);
  const auto ref = physics::compute_forces(t, nl, law, {true, true, true});
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    worst = std::max(worst, std::abs(f[d.v_index(i)] * s.mass(i) - ref.force[i].x()));
    worst = std::max(worst, std::abs(f[d.v_index(i) + 1] * s.mass(i) - ref.force[i].y()));
    worst = std::max(worst, std::abs(f[d.w_index(i)] * s.inertia(i) - ref.torque[i]));
    scale = std::max(scale, ref.force[i].norm());
  }
  CHECK(scale > 0.1);
  CHECK(worst < 1e-12 * scale);
  const auto o = d.observe(0.0, y.data());
  const Mat2 sigma = ref.stress(t.box.area());
  CHECK((o.sigma - sigma).norm() < 1e-12 * sigma.norm());
}

TEST_CASE("the analytic Jacobian matches finite differences of the right-hand side") {
  for (double alpha : {2.0, 2.5}) {
    for (bool spins : {true, false}) {
      CAPTURE(alpha);
      CAPTURE(spins);
      // A sheared box: pairs across the Lees–Edwards boundary use images with offsets.
      State s = test::random_sheared_state(30, 0.92, 11, 0.37);
      SceneOptions opt;
      opt.spins = spins;
      Dynamics d(s, {alpha, 1.0}, 0.02, opt);
      const Eigen::VectorXd y = random_unknowns(d, 3, 1e-3, 0.5);
      const Eigen::MatrixXd J = Eigen::MatrixXd(d.jacobian(0.0, y.data()));
      const Eigen::MatrixXd Jfd = fd_jacobian(d, y, 1e-7);
      const double err = (J - Jfd).cwiseAbs().maxCoeff();
      CHECK(J.cwiseAbs().maxCoeff() > 0.5);
      CHECK(err < 1e-6 * J.cwiseAbs().maxCoeff());
    }
  }
}

TEST_CASE("the reduced Newton matrix reproduces the full implicit system at rest") {
  // At rest (v = w = 0) K(c) = diag(M, I) + c B + c^2 H is the exact elimination of I - c J; under
  // stress control too, with the strain among the positions and its rate among the velocities.
  for (const bool control : {false, true}) {
    for (const bool spins : {true, false}) {
      CAPTURE(control);
      CAPTURE(spins);
      State s = test::random_sheared_state(24, 0.92, 2, 0.1);
      SceneOptions opt;
      opt.spins = spins;
      Dynamics d(s, {2.0, 1.0}, 1e-3, opt);
      if (control) d.set_stress_control({1e-3, 0.7});
      Eigen::VectorXd y = random_unknowns(d, 4, 1e-4, 0.0);
      if (control) y[d.g_index()] = 2e-3;
      const double c = 0.37;
      const Eigen::MatrixXd J = Eigen::MatrixXd(d.jacobian(0.0, y.data()));
      const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(d.size(), d.size()) - c * J;
      physics::Rng rng(9);
      Eigen::VectorXd b(d.size());
      for (Index k = 0; k < b.size(); ++k) b[k] = rng.uniform() - 0.5;
      const Eigen::VectorXd x = A.partialPivLu().solve(b);
      Eigen::SparseMatrix<double> K, H;
      d.newton_blocks(0.0, y.data(), c, K, H);
      REQUIRE(K.rows() == d.reduced_size());
      REQUIRE(H.rows() == d.position_size());
      Eigen::VectorXd r;
      d.reduce(b.data(), c, H, r);
      const Eigen::VectorXd xr = Eigen::MatrixXd(K).ldlt().solve(r);
      Eigen::VectorXd xs(d.size());
      d.expand(b.data(), c, xr, xs.data());
      CHECK((Eigen::MatrixXd(K) - Eigen::MatrixXd(K).transpose()).norm() < 1e-14 * Eigen::MatrixXd(K).norm());
      CHECK((xs - x).norm() < 1e-10 * x.norm());
      if (control) CHECK(std::abs(x[d.r_index()]) > 1e-3 * x.norm());
    }
  }
}

TEST_CASE("stress control: the Jacobian of the strain and its rate matches finite differences") {
  for (double alpha : {2.0, 2.5}) {
    for (bool spins : {true, false}) {
      for (bool subtract : {false, true}) {
        CAPTURE(alpha);
        CAPTURE(spins);
        CAPTURE(subtract);
        State s = test::random_sheared_state(30, 0.92, 11, 0.37);
        SceneOptions opt;
        opt.spins = spins;
        opt.subtract_residual_forces = subtract;
        Dynamics d(s, {alpha, 1.0}, 0.02, opt);
        d.set_stress_control({3e-3, 0.5});
        Eigen::VectorXd y = random_unknowns(d, 3, 1e-3, 0.5);
        y[d.g_index()] = 0.011;
        y[d.r_index()] = 0.2;
        const Eigen::MatrixXd J = Eigen::MatrixXd(d.jacobian(0.0, y.data()));
        const Eigen::MatrixXd Jfd = fd_jacobian(d, y, 1e-7);
        const double err = (J - Jfd).cwiseAbs().maxCoeff();
        CHECK(J.cwiseAbs().maxCoeff() > 0.5);
        CHECK(err < 1e-6 * J.cwiseAbs().maxCoeff());
        // The strain's row and column are not empty.
        CHECK(J.col(d.g_index()).cwiseAbs().maxCoeff() > 1e-2);
        CHECK(J.row(d.r_index()).cwiseAbs().maxCoeff() > 1e-4);
      }
    }
  }
}

TEST_CASE("stress control: the box's stress is the strain derivative of the energy, and drives the strain") {
  State s = test::random_sheared_state(30, 0.92, 5, 0.1);
  s.set_at_rest();
  Dynamics d(s, {2.5, 1.0}, 0.0, {});
  const double sigma = 2e-3;
  d.set_stress_control({sigma, 1.0});
  // I_b: the sample's moment of inertia about its mid-plane.
  double m = 0.0, my = 0.0, I = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    m += s.mass(i);
    my += s.mass(i) * s.pos[i].y();
  }
  for (std::size_t i = 0; i < s.size(); ++i) I += s.mass(i) * std::pow(s.pos[i].y() - my / m, 2);
  CHECK(d.box_inertia() == doctest::Approx(I).epsilon(1e-14));
  Eigen::VectorXd y = random_unknowns(d, 6, 2e-3, 0.0);
  d.sync_modes(0.0, y.data());
  // dE/dgamma at fixed u, less its value in the packing: central differences of the energy.
  auto dEdg = [&](Eigen::VectorXd z, double g) {
    const double h = 1e-6;
    z[d.g_index()] = g + h;
    const double ep = d.observe(0.0, z.data()).energy;
    z[d.g_index()] = g - h;
    const double em = d.observe(0.0, z.data()).energy;
    return (ep - em) / (2 * h);
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.size());
  for (const double g : {0.0, 4e-3}) {
    CAPTURE(g);
    y[d.g_index()] = g;
    const double want = (dEdg(y, g) - dEdg(zero, 0.0)) / d.area();
    const auto o = d.observe(0.0, y.data());
    CHECK(std::abs(want) > 1e-5);
    CHECK(o.box_stress == doctest::Approx(want).epsilon(1e-6));
    Eigen::VectorXd f(d.size());
    d.rhs(0.0, y.data(), f.data());
    CHECK(f[d.g_index()] == 0.0);
    CHECK(f[d.r_index()] == doctest::Approx(d.area() * (sigma - o.box_stress) / d.box_inertia()).epsilon(1e-12));
  }
  // The strain and its rate come from y: the time does not move them.
  y[d.g_index()] = 0.25;
  y[d.r_index()] = -0.5;
  CHECK(d.strain(7.0, y.data()) == 0.25);
  CHECK(d.strain_rate(7.0, y.data()) == -0.5);
  CHECK_THROWS_AS(Dynamics(s, {2.0, 1.0}, 0.0,
                           [] {
                             SceneOptions o;
                             o.linearised = true;
                             return o;
                           }())
                      .set_stress_control({1e-3, 1.0}),
                  std::logic_error);
}

TEST_CASE("a contact of the packing that leaves the pair list still counts as broken in the stress") {
  // Pull one disk far from its neighbours: after the rebuild its contacts of the packing are no
  // longer candidate pairs, and the stress change must still subtract their forces.
  State s = test::prepared(32, 1e-2, 4);
  Dynamics d(s, {2.0, 1.0}, 0.0, {});
  const Mat2 ref = d.reference_stress();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  // The disk with the most contacts moves by a diameter and a half along x.
  std::vector<int> z(s.size(), 0);
  for (const auto& p : d.contacts().pairs())
    if (p.delta0 > 0.0) ++z[static_cast<std::size_t>(p.i)], ++z[static_cast<std::size_t>(p.j)];
  const auto k = static_cast<std::size_t>(std::max_element(z.begin(), z.end()) - z.begin());
  REQUIRE(z[k] >= 3);
  y[d.u_index(k) + 1] = 1.5;
  std::vector<std::pair<std::int32_t, std::int32_t>> mine;
  for (const auto& p : d.contacts().pairs())
    if (p.delta0 > 0.0 && (static_cast<std::size_t>(p.i) == k || static_cast<std::size_t>(p.j) == k))
      mine.emplace_back(p.i, p.j);
  d.sync_modes(0.0, y.data());
  d.rebuild(0.0, y.data());
  const auto after = d.observe(0.0, y.data());
  std::size_t gone = 0;
  for (const auto& q : mine)
    gone += std::none_of(d.contacts().pairs().begin(), d.contacts().pairs().end(),
                         [&](const auto& p) { return p.i == q.first && p.j == q.second; });
  CHECK(gone >= 2);
  CHECK((after.dsigma - (after.sigma - ref)).norm() < 1e-12 * ref.norm());
}

TEST_CASE("rebuilding the pair list keeps the forces and the modes") {
  State s = test::random_sheared_state(60, 0.9, 8, 0.2);
  Dynamics d(s, {2.0, 1.0}, 0.05, {});
  const Eigen::VectorXd y = random_unknowns(d, 5, 0.02, 0.1);
  Eigen::VectorXd f1(d.size()), f2(d.size());
  d.sync_modes(0.0, y.data());
  d.rhs(0.0, y.data(), f1.data());
  d.rebuild(0.0, y.data());
  d.rhs(0.0, y.data(), f2.data());
  CHECK((f1 - f2).cwiseAbs().maxCoeff() < 1e-13);
  CHECK(d.max_displacement_since_build(0.0, y.data()) == 0.0);
}

TEST_CASE("start-up: forces in the moving reference equal the tested lab-frame forces with moving images") {
  // Dynamics in flow start-up at time t versus compute_forces on the same configuration in the
  // lab frame: velocities gamma_dot y0 + w, box strain gamma_dot t, images moving with gamma_dot Ly.
  State s = test::random_sheared_state(40, 0.9, 12, 0.17);
  Dynamics d(s, {2.0, 1.0}, 0.0, {});
  d.set_gamma_dot(0.3);
  const double t = 0.25;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.size());
  d.rebuild(t, zero.data());
  const Eigen::VectorXd y = random_unknowns(d, 8, 1e-3, 0.2);
  d.sync_modes(t, y.data());
  Eigen::VectorXd f(d.size());
  d.rhs(t, y.data(), f.data());
  const State lab = d.state(t, y.data());
  CHECK(lab.box.gamma() == doctest::Approx(0.17 + 0.3 * t));
  CHECK(lab.box.gamma_dot() == 0.3);
  neighbor::NeighborList nl;
  nl.build(lab.box, lab.pos, lab.radius, 0.3);
  const auto ref = physics::compute_forces(lab, nl, {2.0, 1.0}, {true, true, true});
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    worst = std::max(worst, (Vec2(f[d.v_index(i)], f[d.v_index(i) + 1]) * s.mass(i) - ref.force[i]).norm());
    worst = std::max(worst, std::abs(f[d.w_index(i)] * s.inertia(i) - ref.torque[i]));
    scale = std::max(scale, ref.force[i].norm());
  }
  CHECK(scale > 0.1);
  CHECK(worst < 1e-11 * scale);
  // The stress, with the kinetic term relative to the affine flow at each disk's position.
  const auto o = d.observe(t, y.data());
  CHECK((o.sigma - ref.stress(lab.box.area())).norm() < 1e-11 * o.sigma.norm());
}

TEST_CASE("start-up: a contact-free gas follows the affine flow with zero force and zero stress") {
  // A square lattice of spacing 2: gaps of at least 0.83 between neighbours, which an affine
  // strain of 0.1 cannot close.
  State s;
  s.box = geometry::LeesEdwardsBox(10.0, 12.0, 0.05);
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 6; ++b) {
      s.pos.emplace_back(2.0 * a + 0.3 * b, 2.0 * b + 0.5);
      s.radius.push_back((a + b) % 2 ? 2.8 / 4.8 : 2.0 / 4.8);
    }
  s.set_at_rest();
  Dynamics d(s, {2.0, 1.0}, 0.0, {});
  d.set_gamma_dot(1e-2);
  const Eigen::VectorXd y = Eigen::VectorXd::Zero(d.size());
  for (double t : {0.0, 3.0, 10.0}) {
    Eigen::VectorXd f(d.size());
    d.rhs(t, y.data(), f.data());
    CHECK(f.cwiseAbs().maxCoeff() == 0.0);
    const auto o = d.observe(t, y.data());
    CHECK(o.contacts == 0);
    CHECK(o.sigma.norm() == 0.0);
    CHECK(o.kinetic == 0.0);
  }
}

TEST_CASE("a grazing pair's dashpot is engaged across the graze band, its elastic force by the sign of delta") {
  const double band = 1e-4, R1 = 0.5, R2 = 0.7;
  auto two = [&](double delta) { return two_disks_apart(R1, R2, delta); };
  for (const double delta : {-2.0 * band, -0.3 * band, 0.3 * band, 2.0 * band}) {
    CAPTURE(delta);
    const State s = two(delta);
    SceneOptions opt;
    opt.graze_band = band;
    Dynamics slide(s, {2.0, 1.0}, 0.0, opt), in(s, {2.0, 1.0}, 0.0, opt), elastic(s, {2.0, 0.0}, 0.0, opt);
    REQUIRE(slide.contacts().pairs().size() == 1);
    slide.contacts().set_sliding(0);
    in.contacts().set_mode(0, true);
    elastic.contacts().set_mode(0, true);
    // Moving: relative normal and tangential velocity, and spins.
    Eigen::VectorXd y = Eigen::VectorXd::Zero(slide.size());
    y[slide.v_index(0)] = 0.02;
    y[slide.v_index(1) + 1] = -0.03;
    y[slide.w_index(0)] = 0.01;
    Eigen::VectorXd fs(slide.size()), fi(slide.size()), fe(slide.size());
    slide.rhs(0.0, y.data(), fs.data());
    in.rhs(0.0, y.data(), fi.data());
    elastic.rhs(0.0, y.data(), fe.data());
    // Viscous part of the pair in contact, engaged by w; elastic part only where delta > 0.
    const double w = std::clamp(0.5 + 0.5 * slide.overlap(0, 0.0, y.data()) / band, 0.0, 1.0);
    const auto n2 = static_cast<Index>(2 * s.size());
    Eigen::VectorXd want = w * (fi - fe);
    if (delta > 0.0)
      want += fe;
    else
      want.head(n2) = fe.head(n2);  // du/dt = v; no elastic force
    CHECK((fs - want).norm() <= 1e-14 * fi.norm());
    CHECK((fi - fe).norm() > 1e-3);
    // At rest the band's own slope multiplies a zero relative velocity: the Jacobian is exact.
    if (std::abs(delta) < band) {
      const Eigen::VectorXd rest = Eigen::VectorXd::Zero(slide.size());
      const Eigen::MatrixXd J = Eigen::MatrixXd(slide.jacobian(0.0, rest.data()));
      const Eigen::MatrixXd Jfd = fd_jacobian(slide, rest, 1e-8 * band);
      CHECK((J - Jfd).cwiseAbs().maxCoeff() < 1e-6 * J.cwiseAbs().maxCoeff());
      CHECK(J.cwiseAbs().maxCoeff() > 0.1);
    }
  }
}

TEST_CASE("the state layout puts every unknown at its own index, and the Dynamics uses it") {
  for (bool spins : {false, true})
    for (bool control : {false, true}) {
      CAPTURE(spins);
      CAPTURE(control);
      const integrate::StateLayout l{7, spins, control};
      std::vector<int> seen(static_cast<std::size_t>(l.size()), 0);
      for (std::size_t i = 0; i < l.n; ++i) {
        ++seen[static_cast<std::size_t>(l.u(i))];
        ++seen[static_cast<std::size_t>(l.u(i) + 1)];
        ++seen[static_cast<std::size_t>(l.v(i))];
        ++seen[static_cast<std::size_t>(l.v(i) + 1)];
        if (spins) ++seen[static_cast<std::size_t>(l.w(i))];
      }
      if (control) {
        ++seen[static_cast<std::size_t>(l.g())];
        ++seen[static_cast<std::size_t>(l.r())];
      }
      CHECK(std::count(seen.begin(), seen.end(), 1) == l.size());
      // The Newton solve's reduced unknowns and the positions it eliminates are all of them.
      CHECK(l.reduced_size() + l.position_size() == l.size());
    }
  State s = test::random_sheared_state(12, 0.9, 3, 0.0);
  SceneOptions o;
  o.spins = true;
  Dynamics d(s, {2.0, 1.0}, 0.0, o);
  CHECK(d.layout().size() == d.size());
  CHECK(d.size() == 5 * 12);
  d.set_stress_control({1e-6, 1.0});
  CHECK(d.layout().control);
  CHECK(d.size() == 5 * 12 + 2);
  CHECK(d.g_index() == 5 * 12);
}

TEST_CASE(
    "the linearised scene's strained equilibrium balances the forcing; the deviation's rate is y's less its motion") {
  SceneOptions so;
  so.linearised = true;
  State touched = test::prepared(64, 1e-4, 5);
  const auto [one, two] = test::touch_rattlers(touched, 1e-13);
  CHECK(one + two > 0);
  for (const State* s : {&test::packing16(), static_cast<const State*>(&touched)}) {
    Dynamics d(*s, {2.0, 1.0}, 1e-6, so);
    REQUIRE(d.has_equilibrium());
    CHECK_FALSE(Dynamics(*s, {2.0, 1.0}, 1e-6, {}).has_equilibrium());
    const Index n = d.size();
    const Eigen::VectorXd b = d.strain_forcing();
    // A step: the equilibrium is at rest, f(y_eq) = 0 to the rounding of its terms.
    Eigen::VectorXd yeq(n), f(n);
    d.equilibrium(0.0, yeq.data());
    d.rhs(0.0, yeq.data(), f.data());
    CHECK(f.lpNorm<Eigen::Infinity>() <= 1e-12 * 1e-6 * b.lpNorm<Eigen::Infinity>());
    CHECK(yeq.lpNorm<Eigen::Infinity>() > 0.0);
    // Disks outside the frozen network stay where they are; the network is not translated.
    const Eigen::SparseMatrix<double> J = d.jacobian(0.0, yeq.data());
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    int free = 0;
    for (std::size_t i = 0; i < d.particles(); ++i) {
      const Index v = d.v_index(i), u = d.u_index(i);
      double row = 0.0;
      for (Index c = 0; c < n; ++c) row += std::abs(J.coeff(v, c)) + std::abs(J.coeff(v + 1, c));
      if (row == 0.0) {
        ++free;
        CHECK(yeq[u] == 0.0);
        CHECK(yeq[u + 1] == 0.0);
      } else {
        mean += d.reduced_mass(static_cast<Index>(2 * i)) * Eigen::Vector2d(yeq[u], yeq[u + 1]);
      }
    }
    if (s == &touched) CHECK(free > 0);
    CHECK(mean.norm() <= 1e-13 * static_cast<double>(d.particles()) * yeq.lpNorm<Eigen::Infinity>());
    // An oscillation: dz/dt at z equals f(z + gamma(t) U1) - gamma_dot(t) U1.
    d.set_path(integrate::StrainPath{1e-6, 0.0, 0.0, 4e-7, 0.3});
    const double t = 1.7;
    const double g = d.path().gamma_at(t), gd = d.path().rate_at(t);
    d.equilibrium(t, yeq.data());
    const Eigen::VectorXd U1 = yeq / g;
    const Eigen::VectorXd z = random_unknowns(d, 11, 1e-7, 1e-8);
    Eigen::VectorXd zdot(n), fy(n);
    d.deviation_rhs(t, z.data(), zdot.data());
    const Eigen::VectorXd y = z + yeq;
    d.rhs(t, y.data(), fy.data());
    const Eigen::VectorXd expect = fy - gd * U1;
    CHECK((zdot - expect).lpNorm<Eigen::Infinity>() <= 1e-12 * expect.lpNorm<Eigen::Infinity>());
  }
}

TEST_CASE("the right-hand side exerts no net force on any cluster of touching disks beyond the rounding of the disks' own") {
  // Every pair force acts on both its disks, so each cluster's net force is zero; computed, it
  // carries the rounding of the sum of the pair forces, which would drive the cluster's rigid
  // translation (a free mode). Near force balance the disks' own net forces are far smaller.
  State touched = test::prepared(64, 1e-3, 4);
  test::touch_rattlers(touched, 1e-12);
  for (const State* s : {&test::packing16(), static_cast<const State*>(&touched)}) {
    for (const double gamma : {0.0, 1e-9}) {
      CAPTURE(gamma);
      Dynamics d(*s, {2.0, 1.0}, gamma, {});
      const Index n = d.size();
      const Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
      Eigen::VectorXd f(n);
      d.rhs(0.0, y.data(), f.data());
      // Clusters of the pairs in contact.
      std::vector<std::size_t> root(d.particles());
      for (std::size_t i = 0; i < root.size(); ++i) root[i] = i;
      auto find = [&](std::size_t i) {
        while (root[i] != i) i = root[i];
        return i;
      };
      double sum_f0 = 0.0;
      for (std::size_t k = 0; k < d.contacts().size(); ++k) {
        const auto& p = d.contacts()[k];
        if (d.overlap(k, 0.0, y.data()) <= 0.0) continue;
        root[find(static_cast<std::size_t>(p.i))] = find(static_cast<std::size_t>(p.j));
        sum_f0 += p.f0.norm();
      }
      std::vector<Eigen::Vector2d> net(root.size(), Eigen::Vector2d::Zero());
      std::vector<double> own(root.size(), 0.0);
      for (std::size_t i = 0; i < root.size(); ++i) {
        const double m = d.reduced_mass(static_cast<Index>(2 * i));
        const Eigen::Vector2d F = m * Eigen::Vector2d(f[d.v_index(i)], f[d.v_index(i) + 1]);
        net[find(i)] += F;
        own[find(i)] += F.norm();
      }
      const double eps = std::numeric_limits<double>::epsilon();
      int clusters = 0;
      for (std::size_t r = 0; r < root.size(); ++r) {
        if (own[r] == 0.0) continue;
        ++clusters;
        CHECK(net[r].norm() <= 8.0 * eps * own[r]);
      }
      CHECK(clusters > 0);
      // The disks' net forces are far below the pair forces here: the bound is not trivial.
      double total_own = 0.0;
      for (double x : own) total_own += x;
      CHECK(total_own < 1e-6 * sum_f0);
    }
  }
}

TEST_CASE("subtracting the residual forces leaves the packing's residual forces out and nothing else, also for broken contacts") {
  // F(subtracted) = F - R with R_i the packing's residual force on disk i, whichever of the
  // packing's contacts are in contact now, have broken, or have left the pair list.
  SceneOptions sub;
  sub.subtract_residual_forces = true;
  for (const double du : {1e-4, 0.08, 1.0}) {
    CAPTURE(du);
    const State& s = test::packing16();
    Dynamics plain(s, {2.0, 1.0}, 1e-3, {}), less(s, {2.0, 1.0}, 1e-3, sub);
    const Index n = plain.size();
    // R / m: the right-hand side of the unstrained packing at rest.
    Dynamics rest(s, {2.0, 1.0}, 0.0, {});
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd R(n);
    rest.rhs(0.0, zero.data(), R.data());
    const Eigen::VectorXd y = random_unknowns(plain, 21, du, 1e-3);
    for (Dynamics* d : {&plain, &less}) {
      d->rebuild(0.0, y.data());
      d->sync_modes(0.0, y.data());
    }
    Eigen::VectorXd f(n), g(n);
    plain.rhs(0.0, y.data(), f.data());
    less.rhs(0.0, y.data(), g.data());
    Eigen::VectorXd expect = f;
    for (std::size_t i = 0; i < plain.particles(); ++i)
      for (int c = 0; c < 2; ++c) expect[plain.v_index(i) + c] -= R[plain.v_index(i) + c];
    int broken = 0;
    for (std::size_t k = 0; k < less.contacts().size(); ++k)
      if (less.contacts()[k].delta0 > 0.0 && less.overlap(k, 0.0, y.data()) <= 0.0) ++broken;
    // Contacts of the packing no longer among the candidate pairs.
    int left = 0;
    for (std::size_t k = 0; k < rest.contacts().size(); ++k) {
      const auto& p = rest.contacts()[k];
      if (p.delta0 <= 0.0) continue;
      bool listed = false;
      for (std::size_t m = 0; m < less.contacts().size(); ++m)
        listed = listed || (less.contacts()[m].i == p.i && less.contacts()[m].j == p.j);
      if (!listed) ++left;
    }
    MESSAGE("du " << du << ": " << broken << " contacts of the packing broken, " << left << " left the pair list");
    if (du > 0.05) CHECK(broken > 0);
    if (du > 0.5) CHECK(left > 0);
    CHECK((g - expect).lpNorm<Eigen::Infinity>() <= 1e-12 * f.lpNorm<Eigen::Infinity>());
  }
}

TEST_CASE("a grazing pair in the smooth band: forces of the band's law, an exact Jacobian, and no jump at its edges") {
  const double band = 1e-4, R1 = 0.5, R2 = 0.7;
  auto two = [&](double delta) { return two_disks_apart(R1, R2, delta); };
  for (const double alpha : {2.0, 2.5}) {
    const physics::PowerLawContact law{alpha, 1.0};
    for (const double delta : {-1.5 * band, -0.6 * band, -0.1 * band, 0.4 * band, 0.95 * band, 1.5 * band}) {
      CAPTURE(alpha);
      CAPTURE(delta);
      const State s = two(delta);
      SceneOptions opt;
      opt.smooth_band = band;
      Dynamics slide(s, law, 0.0, opt);
      REQUIRE(slide.contacts().pairs().size() == 1);
      slide.contacts().set_sliding(0);
      Eigen::VectorXd y = Eigen::VectorXd::Zero(slide.size());
      y[slide.v_index(0)] = 0.02;
      y[slide.v_index(1) + 1] = -0.03;
      y[slide.w_index(0)] = 0.01;
      Eigen::VectorXd f(slide.size());
      slide.rhs(0.0, y.data(), f.data());
      // By hand: f_0 = -phi n - tau0 k dv, dv = v_0 - v_1 + (w_0 R_0 + w_1 R_1) t, n = x, t = y.
      const double d = slide.overlap(0, 0.0, y.data());
      double phi = 0.0, k = 0.0;
      if (std::abs(d) < band) {
        const auto b = law.band(d, band);
        phi = b.phi;
        k = b.k;
      } else if (d > 0.0) {
        phi = law.force(d);
        k = law.stiffness(d);
      }
      const Vec2 dv(0.02, 0.03 + 0.01 * R1);
      const Vec2 f0 = Vec2(-phi, 0.0) - k * dv;
      const double m0 = s.mass(0);
      CHECK(f[slide.v_index(0)] == doctest::Approx(f0.x() / m0).epsilon(1e-12).scale(1e-3 * band));
      CHECK(f[slide.v_index(0) + 1] == doctest::Approx(f0.y() / m0).epsilon(1e-12).scale(1e-3 * band));
      CHECK(f[slide.w_index(0)] == doctest::Approx(R1 * f0.y() / s.inertia(0)).epsilon(1e-12).scale(1e-3 * band));
      // The Jacobian, with the band's own slopes, against finite differences while moving.
      const Eigen::MatrixXd J = Eigen::MatrixXd(slide.jacobian(0.0, y.data()));
      const Eigen::MatrixXd Jfd = fd_jacobian(slide, y, 1e-4 * band);
      CHECK((J - Jfd).cwiseAbs().maxCoeff() < 1e-6 * J.cwiseAbs().maxCoeff());
      if (std::abs(delta) < band) CHECK(J.cwiseAbs().maxCoeff() > 1e-2);
    }
    // No jump at the edges: the right-hand side and its Jacobian just inside and outside agree.
    for (const double edge : {-band, band}) {
      CAPTURE(edge);
      Eigen::VectorXd f_in, f_out;
      Eigen::MatrixXd J_in, J_out;
      for (const double side : {-1.0, 1.0}) {
        const State s = two(edge * (1.0 + side * 1e-9));
        SceneOptions opt;
        opt.smooth_band = band;
        Dynamics slide(s, law, 0.0, opt);
        slide.contacts().set_sliding(0);
        Eigen::VectorXd y = Eigen::VectorXd::Zero(slide.size());
        y[slide.v_index(0)] = 0.02;
        Eigen::VectorXd f(slide.size());
        slide.rhs(0.0, y.data(), f.data());
        const bool inside = side * edge < 0.0;
        (inside ? f_in : f_out) = f;
        (inside ? J_in : J_out) = Eigen::MatrixXd(slide.jacobian(0.0, y.data()));
      }
      CHECK((f_in - f_out).cwiseAbs().maxCoeff() < 1e-6 * f_in.cwiseAbs().maxCoeff() + 1e-14);
      CHECK((J_in - J_out).cwiseAbs().maxCoeff() < 1e-6 * J_in.cwiseAbs().maxCoeff());
    }
  }
}

TEST_CASE("the smooth band over a whole packing: the Jacobian of grazing pairs matches finite differences") {
  for (double alpha : {2.0, 2.5}) {
    CAPTURE(alpha);
    State s = test::random_sheared_state(30, 0.92, 11, 0.37);
    SceneOptions opt;
    opt.smooth_band = 0.15;  // wide: many pairs lie in it
    Dynamics d(s, {alpha, 1.0}, 0.02, opt);
    for (std::size_t k = 0; k < d.contacts().size(); ++k)
      if (k % 3 != 0) d.contacts().set_sliding(k);
    const Eigen::VectorXd y = random_unknowns(d, 3, 1e-3, 0.5);
    int in_band = 0;
    for (std::size_t k = 0; k < d.contacts().size(); ++k)
      if (d.contacts().sliding(k) && std::abs(d.overlap(k, 0.0, y.data())) < opt.smooth_band) ++in_band;
    CHECK(in_band >= 5);
    const Eigen::MatrixXd J = Eigen::MatrixXd(d.jacobian(0.0, y.data()));
    const Eigen::MatrixXd Jfd = fd_jacobian(d, y, 1e-7);
    CHECK(J.cwiseAbs().maxCoeff() > 0.5);
    CHECK((J - Jfd).cwiseAbs().maxCoeff() < 1e-6 * J.cwiseAbs().maxCoeff());
  }
}
