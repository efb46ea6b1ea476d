#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "helpers.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/interactions.hpp"

using namespace jamrheo;

namespace {
State two_disks(double r1, double r2, const Vec2& p1, const Vec2& p2, double L = 10.0) {
  State s;
  s.box = geometry::LeesEdwardsBox(L, L);
  s.pos = {p1, p2};
  s.radius = {r1, r2};
  s.set_at_rest();
  return s;
}
neighbor::NeighborList all_pairs(const State& s) {
  neighbor::NeighborList nl;
  nl.build(s.box, s.pos, s.radius, 0.5);
  return nl;
}
}  // namespace

TEST_CASE("elastic forces are minus the gradient of the energy (harmonic, Hertz, alpha = 3.2)") {
  for (double alpha : {2.0, 2.5, 3.2}) {
    const physics::PowerLawContact law{alpha, 1.0};
    State s = test::random_sheared_state(50, 0.92, 17, 0.31);
    const auto nl = all_pairs(s);
    const auto f = physics::compute_forces(s, nl, law);
    const double h = 1e-6;
    double worst = 0.0;
    for (std::size_t i = 0; i < s.size(); i += 3) {
      for (int a = 0; a < 2; ++a) {
        State p = s, m = s;
        p.pos[i][a] += h;
        m.pos[i][a] -= h;
        const double fd = -(physics::elastic_energy(p, nl, law) - physics::elastic_energy(m, nl, law)) / (2 * h);
        worst = std::max(worst, std::abs(fd - f.force[i][a]));
      }
    }
    CHECK(worst < 1e-8);
  }
}

TEST_CASE("the contact law's powers of the overlap agree with std::pow for every exponent") {
  // The harmonic and Hertzian exponents take products and square roots; any other goes to pow.
  for (double alpha : {2.0, 2.5, 2.2, 3.0, 3.5}) {
    const physics::PowerLawContact law{alpha, 1.0};
    double worst = 0.0;
    for (double delta = 1e-12; delta < 0.5; delta *= 1.37) {
      const double rs = 1.3;
      const auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
      worst = std::max(worst, rel(law.force(delta), std::pow(delta, alpha - 1.0)));
      worst = std::max(worst, rel(law.stiffness(delta), std::pow(delta, alpha - 2.0)));
      worst = std::max(worst, rel(law.energy(delta, rs), rs * std::pow(delta, alpha) / alpha));
      worst = std::max(worst, rel(law.curvature(delta, rs), (alpha - 1.0) * std::pow(delta, alpha - 2.0) / rs));
    }
    CAPTURE(alpha);
    CHECK(worst < 7e-16);  // three roundings of delta * delta * sqrt(delta) against pow's own
  }
}

TEST_CASE("the pair evaluator: forces and Hessian are derivatives of its energy, on both sides of contact") {
  // The evaluator of a pair at dr (from i to j): U(dr) = rs |1 - |dr| / rs|^alpha / alpha. Its
  // elastic force on i is dU/d dr (f_i = -dU/dr_i), its Hessian d f_i / d dr; the continuation to
  // delta < 0 (a pair held in contact by its mode) is odd in the force and even in the energy.
  const double rs = 1.2;
  const auto at = [&](const physics::PowerLawContact& law, const Vec2& dr) {
    const double r = dr.norm();
    return physics::DurianPair{law, 1.0 - r / rs, r, rs, dr / r};
  };
  for (double alpha : {2.0, 2.5, 3.0}) {
    const physics::PowerLawContact law{alpha, 0.7};
    for (const double r : {1.1, 1.17, 1.23, 1.3}) {  // delta from +0.083 to -0.083
      const Vec2 dr = r * Vec2(std::cos(0.7), std::sin(0.7));
      const auto e = at(law, dr);
      const double h = 1e-6;
      double worst_f = 0.0, worst_h = 0.0;
      for (int a = 0; a < 2; ++a) {
        Vec2 up = dr, dn = dr;
        up[a] += h;
        dn[a] -= h;
        const double dU = (at(law, up).energy() - at(law, dn).energy()) / (2 * h);
        worst_f = std::max(worst_f, std::abs(dU - e.elastic_force()[a]));
        const Vec2 dF = (at(law, up).elastic_force() - at(law, dn).elastic_force()) / (2 * h);
        for (int b = 0; b < 2; ++b) worst_h = std::max(worst_h, std::abs(dF[b] - e.hessian()(b, a)));
      }
      CAPTURE(alpha);
      CAPTURE(r);
      CHECK(worst_f < 1e-9);
      CHECK(worst_h < 1e-7);
      CHECK(e.hessian()(0, 1) == doctest::Approx(e.hessian()(1, 0)).epsilon(1e-15));
      // Eq. 4: linear in the contact velocity with the coefficient -tau0 k(delta).
      const Vec2 dv(0.3, -0.2);
      CHECK((e.viscous_force(dv) + 0.7 * law.stiffness(e.delta) * dv).norm() < 1e-15);
      // The continuation: odd force, even stiffness and energy; dk/d delta its derivative.
      CHECK(law.force(-e.delta) == -law.force(e.delta));
      CHECK(law.stiffness(-e.delta) == law.stiffness(e.delta));
      CHECK(law.energy(-e.delta, rs) == law.energy(e.delta, rs));
      const double dk = (law.stiffness(e.delta + h) - law.stiffness(e.delta - h)) / (2 * h);
      CHECK(std::abs(dk - law.dstiffness(e.delta)) < 1e-6);
    }
  }
}

TEST_CASE("the force increment is phi(delta0 + d) - phi(delta0) to relative precision, however small d") {
  for (double alpha : {2.0, 2.5, 3.0}) {
    const physics::PowerLawContact law{alpha, 1.0};
    double worst = 0.0;
    for (double delta0 : {0.03, -0.002, 1e-4}) {
      for (double d : {1e-15, -3e-13, 1e-10, -1e-8, 2e-6, 1e-3, -0.05}) {
        // The reference in long double: phi(delta0) ((1 + d / delta0)^(alpha - 1) - 1) where the
        // overlaps share a sign, the plain difference of the continued law otherwise.
        const long double a = delta0, b = static_cast<long double>(delta0) + d;
        const auto phi = [&](long double x) {
          return std::copysign(std::pow(std::fabs(x), static_cast<long double>(alpha) - 1.0L), x);
        };
        const long double ref = (b > 0) == (a > 0) ? phi(a) * std::expm1((static_cast<long double>(alpha) - 1.0L) *
                                                                         std::log1p(static_cast<long double>(d) / a))
                                                   : phi(b) - phi(a);
        const double got = law.force_increment(delta0, d);
        worst = std::max(worst, static_cast<double>(std::fabs((got - ref) / ref)));
      }
    }
    CAPTURE(alpha);
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("two-disk contact: force, energy and virial by hand") {
  // Radii 0.5 and 0.7 at distance 1.1: delta = 1 - 1.1/1.2 = 1/12.
  State s = two_disks(0.5, 0.7, Vec2(2.0, 3.0), Vec2(3.1, 3.0));
  const auto nl = all_pairs(s);
  const double delta = 1.0 - 1.1 / 1.2;
  SUBCASE("harmonic") {
    const auto f = physics::compute_forces(s, nl, {2.0, 1.0});
    CHECK(f.force[0].x() == doctest::Approx(-delta));  // pushed away from disk 1 (in -x)
    CHECK(f.force[1].x() == doctest::Approx(delta));
    CHECK(f.energy == doctest::Approx(1.2 * delta * delta / 2.0));
    // sigma_xx = f_x r_x / V with f = -delta x-hat, r = 1.1 x-hat; p = -(sigma_xx + sigma_yy) / 2.
    const Mat2 sigma = f.stress(100.0);
    CHECK(sigma(0, 0) == doctest::Approx(-delta * 1.1 / 100.0));
    CHECK(sigma(1, 1) == doctest::Approx(0.0));
    CHECK(physics::pressure(sigma) == doctest::Approx(delta * 1.1 / 200.0));
  }
  SUBCASE("Hertz") {
    const auto f = physics::compute_forces(s, nl, {2.5, 1.0});
    CHECK(f.force[1].x() == doctest::Approx(std::pow(delta, 1.5)));
    CHECK(f.energy == doctest::Approx(1.2 * std::pow(delta, 2.5) / 2.5));
  }
}

TEST_CASE("three-disk virial by hand, across a sheared boundary") {
  // Disk 0 near the top, disks 1 and 2 near the bottom; with offset s the image of 1 one box up
  // sits at (x1 + s, y1 + L). All radii 0.5 (sum 1).
  const double L = 10.0, gamma = 0.03;  // s = 0.3
  State s;
  s.box = geometry::LeesEdwardsBox(L, L, gamma);
  s.pos = {Vec2(5.0, 9.6), Vec2(4.7 + 0.0, 0.2), Vec2(6.0, 9.9)};
  s.radius = {0.5, 0.5, 0.5};
  s.set_at_rest();
  const auto nl = all_pairs(s);
  const auto f = physics::compute_forces(s, nl, {2.0, 1.0});
  // Pair (0,1): r = (4.7 + 0.3 - 5.0, 0.2 + 10 - 9.6) = (0, 0.6): delta = 0.4, f_on_0 = -0.4 y-hat.
  // Pair (0,2): r = (1.0, 0.3): |r| = sqrt(1.09) > 1, no contact.
  // Pair (1,2): r = (6.0 - 4.7 - 0.3, 9.9 - 10 - 0.2) = (1.0, -0.3), no contact.
  CHECK(f.contacts == 1);
  CHECK(f.force[0].y() == doctest::Approx(-0.4));
  CHECK(f.force[1].y() == doctest::Approx(0.4));
  const Mat2 sigma = f.stress(L * L);
  CHECK(sigma(1, 1) == doctest::Approx(-0.4 * 0.6 / 100.0));
  CHECK(sigma(0, 1) == doctest::Approx(0.0).epsilon(1e-14));
  // Move disk 2 into contact with disk 0 along x: r = (0.9, 0.0), delta = 0.1.
  s.pos[2] = Vec2(5.9, 9.6);
  const auto f2 = physics::compute_forces(s, all_pairs(s), {2.0, 1.0});
  CHECK(f2.contacts == 2);
  const Mat2 sig2 = f2.stress(L * L);
  CHECK(sig2(0, 0) == doctest::Approx(-0.1 * 0.9 / 100.0));
  CHECK(sig2(1, 1) == doctest::Approx(-0.4 * 0.6 / 100.0));
}

TEST_CASE("shear stress and pressure are the strain and volume derivatives of the energy") {
  const physics::PowerLawContact law{2.0, 1.0};
  State s = test::random_sheared_state(60, 0.9, 23, 0.1);
  s.set_at_rest();  // no kinetic stress
  const auto nl = all_pairs(s);
  const Mat2 sigma = physics::compute_forces(s, nl, law).stress(s.box.area());
  const double h = 1e-6, V = s.box.area();
  auto sheared = [&](double g) {
    State t = s;
    for (auto& r : t.pos) r.x() += g * r.y();
    t.box.set_gamma(t.box.gamma() + g);
    return physics::elastic_energy(t, nl, law);
  };
  CHECK(sigma(0, 1) == doctest::Approx((sheared(h) - sheared(-h)) / (2 * h * V)).epsilon(1e-7));
  auto scaled = [&](double e) {
    State t = s;
    for (auto& r : t.pos) r *= std::exp(e);
    t.box.scale(std::exp(e));
    return physics::elastic_energy(t, nl, law);
  };
  // dU/deps = dU/dV * dV/deps = -p * 2V.
  CHECK(physics::pressure(sigma) == doctest::Approx(-(scaled(h) - scaled(-h)) / (2 * h * 2 * V)).epsilon(1e-7));
}

TEST_CASE("contact forces conserve momentum, with viscous and spin terms") {
  State s = test::random_sheared_state(80, 0.9, 31, 0.2, 0.1);
  physics::ForceOptions opt;
  opt.viscous = true;
  const auto f = physics::compute_forces(s, all_pairs(s), {2.5, 1.0}, opt);
  Vec2 total = Vec2::Zero();
  double scale = 0.0;
  for (const auto& x : f.force) {
    total += x;
    scale += x.norm();
  }
  CHECK(total.norm() < 1e-14 * scale);
}

TEST_CASE("viscous force and torques of one contact by hand") {
  // Disks along x, i at left: rhat = x-hat, t = y-hat. Relative contact velocity
  // dv = v_i - v_j + (w_i R_i + w_j R_j) t.
  State s = two_disks(0.5, 0.5, Vec2(2.0, 2.0), Vec2(2.9, 2.0));
  s.vel = {Vec2(0.1, 0.2), Vec2(-0.05, 0.0)};
  s.omega = {0.3, -0.1};
  physics::ForceOptions opt;
  opt.viscous = true;
  const auto f = physics::compute_forces(s, all_pairs(s), {2.0, 1.0}, opt);
  const double delta = 0.1;
  const Vec2 dv(0.1 + 0.05, 0.2 + (0.3 * 0.5 - 0.1 * 0.5));
  const Vec2 fv = -1.0 * dv;  // tau0 k(delta) = 1 for harmonic
  CHECK(f.force[0].x() == doctest::Approx(-delta + fv.x()));
  CHECK(f.force[0].y() == doctest::Approx(fv.y()));
  CHECK(f.torque[0] == doctest::Approx(0.5 * fv.y()));
  CHECK(f.torque[1] == doctest::Approx(0.5 * fv.y()));
  // Both torques oppose the spins' sum (w_i R_i + w_j R_j > 0 here): both negative.
  CHECK(f.torque[0] < 0.0);
  SUBCASE("spins off") {
    opt.spins = false;
    const auto g = physics::compute_forces(s, all_pairs(s), {2.0, 1.0}, opt);
    CHECK(g.force[0].y() == doctest::Approx(-0.2));
    CHECK(g.torque[0] == 0.0);
  }
}

TEST_CASE("kinetic stress uses velocities relative to the affine flow, and can be switched off") {
  State s = two_disks(0.5, 0.5, Vec2(2.0, 4.0), Vec2(7.0, 4.0));
  s.box.set_gamma_dot(0.01);
  s.vel = {Vec2(0.04 + 0.3, 0.2), Vec2(0.04, 0.0)};  // affine velocity at y = 4 is 0.04
  const auto f = physics::compute_forces(s, all_pairs(s), {2.0, 1.0});
  const double m = kPi * 0.25;
  const Mat2 sigma = f.stress(100.0);
  CHECK(sigma(0, 0) == doctest::Approx(-m * 0.3 * 0.3 / 100.0));
  CHECK(sigma(0, 1) == doctest::Approx(-m * 0.3 * 0.2 / 100.0));
  physics::ForceOptions off;
  off.kinetic_stress = false;
  CHECK(physics::compute_forces(s, all_pairs(s), {2.0, 1.0}, off).stress(100.0).norm() == 0.0);
}

TEST_CASE("the smooth band: C2 quintics joined to 0 at -eps and to the real law at +eps, within the stated bounds") {
  // Bounds in units of phi(eps) = k(eps) eps and k(eps) (docs/model.md "The smooth band").
  struct Case {
    double alpha, phi_bound, phi_min, k_bound;
  };
  for (const Case c : {Case{2.0, 0.1875, 0.0, 0.5}, Case{2.5, 0.0850, -3.1e-4, 0.3282}}) {
    CAPTURE(c.alpha);
    const physics::PowerLawContact law{c.alpha, 1.0};
    const double eps = 1e-6, rs = 1.2;
    const double phi_e = law.force(eps), k_e = law.stiffness(eps);
    // The edges: value and slope exactly, the second derivative by differences of the slope.
    const auto lo = law.band(-eps, eps), hi = law.band(eps, eps);
    CHECK(lo.phi == 0.0);
    CHECK(lo.dphi == 0.0);
    CHECK(lo.k == 0.0);
    CHECK(lo.dk == 0.0);
    CHECK(lo.energy_per_radius_sum == 0.0);
    CHECK(hi.phi == doctest::Approx(phi_e).epsilon(1e-13));
    CHECK(hi.dphi == doctest::Approx(law.dforce(eps)).epsilon(1e-12));
    CHECK(hi.k == doctest::Approx(k_e).epsilon(1e-13));
    CHECK(hi.dk == doctest::Approx(law.dstiffness(eps)).epsilon(1e-12));
    const double h = 1e-5 * eps;
    const double d2_in = (law.band(eps, eps).dphi - law.band(eps - h, eps).dphi) / h;
    const double d2_out = (law.dforce(eps + h) - law.dforce(eps)) / h;
    CHECK(d2_in == doctest::Approx(d2_out).epsilon(1e-3).scale(law.dforce(eps) / eps));
    const double k2_in = (law.band(eps, eps).dk - law.band(eps - h, eps).dk) / h;
    const double k2_out = (law.dstiffness(eps + h) - law.dstiffness(eps)) / h;
    CHECK(k2_in == doctest::Approx(k2_out).epsilon(1e-3).scale(k_e / (eps * eps)));
    // The second derivative vanishes at -eps: the slope grows as (delta + eps)^2.
    CHECK(std::abs(law.band(-eps + h, eps).dphi / h) < 1e-4 * law.dforce(eps) / eps);
    // Inside: slopes and the energy's slope against central differences, and the bounds.
    double worst_phi = 0.0, worst_k = 0.0, lowest = 0.0;
    for (int m = -99; m <= 99; ++m) {
      const double d = eps * m / 100.0;
      CAPTURE(d);
      const auto b = law.band(d, eps);
      const auto bp = law.band(d + h, eps), bm = law.band(d - h, eps);
      CHECK(b.dphi == doctest::Approx((bp.phi - bm.phi) / (2 * h)).epsilon(1e-6).scale(law.dforce(eps)));
      CHECK(b.dk == doctest::Approx((bp.k - bm.k) / (2 * h)).epsilon(1e-6).scale(std::max(1.0, k_e / eps)));
      CHECK(
          b.phi ==
          doctest::Approx((bp.energy_per_radius_sum - bm.energy_per_radius_sum) / (2 * h)).epsilon(1e-6).scale(phi_e));
      const double real_phi = d > 0.0 ? law.force(d) : 0.0, real_k = d > 0.0 ? law.stiffness(d) : 0.0;
      worst_phi = std::max(worst_phi, std::abs(b.phi - real_phi) / phi_e);
      worst_k = std::max(worst_k, std::abs(b.k - real_k) / k_e);
      lowest = std::min(lowest, b.phi / phi_e);
      CHECK(b.k >= 0.0);
      CHECK(b.k <= k_e * (1.0 + 1e-12));
    }
    CHECK(worst_phi <= c.phi_bound * (1.0 + 1e-9));
    CHECK(worst_phi > 0.9 * c.phi_bound);  // the bound is reached: it is the stated one
    CHECK(worst_k <= c.k_bound * (1.0 + 1e-3));
    CHECK(lowest >= c.phi_min * (1.0 + 1e-3) - 1e-15);
    // The energy at +eps differs from the real law's by at most (R_i + R_j) phi(eps) eps.
    CHECK(std::abs(rs * hi.energy_per_radius_sum - law.energy(eps, rs)) <= rs * phi_e * eps);
  }
}
