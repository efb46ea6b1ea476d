#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>

#include "helpers.hpp"
#include "jamrheo/geometry/lees_edwards_box.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/interactions.hpp"

using namespace jamrheo;
using geometry::LeesEdwardsBox;

TEST_CASE("the minimum image's rounding is nearbyint: ties to even, signs, large and non-finite values") {
  const double big = std::ldexp(1.0, 51);
  for (double x : {0.0, -0.0, 0.3, -0.3, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994, 1e6 + 0.5,
                   -7.5000000000000009, big - 0.5, big, -big - 1.0, 1e300, -1e300}) {
    CAPTURE(x);
    CHECK(geometry::round_to_integer(x) == std::nearbyint(x));
  }
  CHECK(std::isnan(geometry::round_to_integer(std::nan(""))));
  CHECK(std::isinf(geometry::round_to_integer(INFINITY)));
  // Random arguments over the range separations use (|dy / Ly| and |dx / Lx| of order 1).
  std::uint64_t state = 12345;
  for (int k = 0; k < 100000; ++k) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double x = (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 8.0;
    if (geometry::round_to_integer(x) != std::nearbyint(x)) {
      CHECK(geometry::round_to_integer(x) == std::nearbyint(x));
      break;
    }
  }
}

TEST_CASE("minimum image equals the nearest of the explicitly replicated images") {
  for (double gamma : {0.0, 0.1, 0.37, -0.8, 2.3}) {
    const LeesEdwardsBox box(7.0, 5.0, gamma);
    physics::Rng rng(42);
    for (int k = 0; k < 200; ++k) {
      const Vec2 ri(rng.uniform() * 7.0, rng.uniform() * 5.0), rj(rng.uniform() * 7.0, rng.uniform() * 5.0);
      double best = 1e300;
      for (int n = -3; n <= 3; ++n)
        for (int m = -3; m <= 3; ++m) best = std::min(best, (box.image_position(rj, n, m) - ri).norm());
      const auto sep = box.separation(ri, rj);
      // Only the image used must be a real image (n boxes up, some m across).
      bool is_image = false;
      for (int m = -3; m <= 3; ++m)
        is_image = is_image || ((box.image_position(rj, sep.n, m) - ri) - sep.dr).norm() < 1e-12;
      CHECK(is_image);
      if (best < box.max_cutoff()) CHECK(sep.dr.norm() == doctest::Approx(best).epsilon(1e-12));
    }
  }
}

TEST_CASE("image position, displacement and velocity shift agree with the affine flow") {
  // Every disk moving with the affine flow v = (gamma_dot y, 0): then the relative velocity of
  // any pair, with the image's velocity shift, is the affine one, gamma_dot * dy.
  const double gamma_dot = 0.3;
  const LeesEdwardsBox box(6.0, 6.0, 0.21, gamma_dot);
  physics::Rng rng(7);
  for (int k = 0; k < 500; ++k) {
    const Vec2 ri(rng.uniform() * 6.0, rng.uniform() * 6.0), rj(rng.uniform() * 6.0, rng.uniform() * 6.0);
    const auto sep = box.separation(ri, rj);
    const Vec2 vi(gamma_dot * ri.y(), 0.0), vj(gamma_dot * rj.y(), 0.0);
    const Vec2 dv = vj + box.image_velocity_shift(sep.n) - vi;
    CHECK(dv.x() == doctest::Approx(gamma_dot * sep.dr.y()).epsilon(1e-12));
    CHECK(dv.y() == 0.0);
  }
  // Wrapping a disk that left through the top keeps position and velocity on the affine flow.
  Vec2 r(1.0, 6.5), v(gamma_dot * 6.5, 0.0);
  box.wrap(r, &v);
  CHECK(r.y() == doctest::Approx(0.5));
  const double x_expected = 1.0 - box.offset() - 6.0 * std::floor((1.0 - box.offset()) / 6.0);
  CHECK(r.x() == doctest::Approx(x_expected));
  CHECK(v.x() == doctest::Approx(gamma_dot * 0.5));
}

TEST_CASE("offset is gamma Ly reduced into [-Lx/2, Lx/2)") {
  LeesEdwardsBox box(4.0, 3.0, 0.0);
  box.set_gamma(1.5);  // s = 4.5 -> 0.5
  CHECK(box.offset() == doctest::Approx(0.5));
  box.set_gamma(-2.0);  // s = -6 -> -2
  CHECK(box.offset() == doctest::Approx(-2.0));
  CHECK(box.gamma() == -2.0);
}

TEST_CASE("forces in a sheared box equal those of the explicitly replicated system") {
  State s = test::random_sheared_state(40, 0.9, 3, 0.283, 0.05);
  const physics::PowerLawContact law{2.0, 1.0};
  neighbor::NeighborList nl;
  nl.build(s.box, s.pos, s.radius, 0.2);
  physics::ForceOptions opt;
  opt.viscous = true;
  const auto f = physics::compute_forces(s, nl, law, opt);
  // Replicate 5 x 5 images explicitly (positions and velocities of the moving images), then sum
  // all pair forces on the central copy by brute force, without any periodicity.
  for (std::size_t i = 0; i < s.size(); ++i) {
    Vec2 fi = Vec2::Zero();
    double ti = 0.0;
    for (std::size_t j = 0; j < s.size(); ++j) {
      for (int n = -2; n <= 2; ++n) {
        for (int m = -2; m <= 2; ++m) {
          if (i == j && n == 0 && m == 0) continue;
          const Vec2 rj = s.box.image_position(s.pos[j], n, m);
          const Vec2 vj = s.vel[j] + s.box.image_velocity_shift(n);
          const Vec2 dr = rj - s.pos[i];
          const double rs = s.radius[i] + s.radius[j], r = dr.norm();
          if (r >= rs) continue;
          const double delta = 1.0 - r / rs;
          const Vec2 e = dr / r, t(-e.y(), e.x());
          const Vec2 dv = s.vel[i] - vj + (s.omega[i] * s.radius[i] + s.omega[j] * s.radius[j]) * t;
          const Vec2 fv = -law.stiffness(delta) * dv;
          fi += -law.force(delta) * e + fv;
          ti += s.radius[i] * t.dot(fv);
        }
      }
    }
    CHECK((fi - f.force[i]).norm() < 1e-13);
    CHECK(std::abs(ti - f.torque[i]) < 1e-13);
  }
}
