#include <doctest/doctest.h>

#include <cmath>

#include "helpers.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"

using namespace jamrheo;

TEST_CASE("the particle block of the Hessian is minus the finite difference of the forces") {
  for (double alpha : {2.0, 2.5}) {
    const physics::PowerLawContact law{alpha, 1.0};
    State s = test::random_sheared_state(40, 0.9, 3, 0.13);
    neighbor::NeighborList nl;
    nl.build(s.box, s.pos, s.radius, 0.5);
    const std::vector<bool> none(s.size(), false);
    const auto dofs = physics::DofMap::make(none, false, false);
    const Eigen::MatrixXd H = physics::enthalpy_derivatives(s, nl, law, dofs, 0.0, true).hessian;
    const double h = 1e-7;
    double worst = 0.0, scale = H.cwiseAbs().maxCoeff();
    for (std::size_t j = 0; j < s.size(); ++j) {
      for (int b = 0; b < 2; ++b) {
        State p = s, m = s;
        p.pos[j][b] += h;
        m.pos[j][b] -= h;
        const auto fp = physics::compute_forces(p, nl, law), fm = physics::compute_forces(m, nl, law);
        for (std::size_t i = 0; i < s.size(); ++i)
          for (int a = 0; a < 2; ++a) {
            const double fd = -(fp.force[i][a] - fm.force[i][a]) / (2 * h);
            worst = std::max(worst, std::abs(fd - H(Index(2 * i) + a, Index(2 * j) + b)));
          }
      }
    }
    CHECK(worst < 1e-6 * scale);
  }
}

TEST_CASE("gradient and Hessian in the box coordinates match finite differences of the enthalpy") {
  for (double alpha : {2.0, 2.5}) {
    const physics::PowerLawContact law{alpha, 1.0};
    State s = test::random_sheared_state(40, 0.9, 5, 0.27);
    s.set_at_rest();  // no kinetic stress
    std::vector<bool> fixed(s.size(), false);
    fixed[3] = true;  // a fixed disk must change nothing in the formulas
    const auto dofs = physics::DofMap::make(fixed, true, true);
    neighbor::NeighborList nl;
    nl.build(s.box, s.pos, s.radius, 0.6);
    const double P = 0.02;
    const auto d = physics::enthalpy_derivatives(s, nl, law, dofs, P, true);
    auto H = [&](const Eigen::VectorXd& x) {
      State t = s;
      physics::apply_step(t, dofs, x);
      return physics::enthalpy_derivatives(t, nl, law, dofs, P, false).enthalpy;
    };
    const double h = 1e-4;
    physics::Rng rng(77);
    for (int trial = 0; trial < 6; ++trial) {
      // Random directions that always include the two box coordinates.
      Eigen::VectorXd a = Eigen::VectorXd::Zero(dofs.size), b = a;
      for (Index k = 0; k < dofs.size; ++k) {
        a[k] = rng.uniform() - 0.5;
        b[k] = rng.uniform() - 0.5;
      }
      a[dofs.eps] *= 0.1;
      b[dofs.shear] *= 0.3;
      const double g_fd = (H(h * a) - H(-h * a)) / (2 * h);
      CHECK(d.gradient.dot(a) == doctest::Approx(g_fd).epsilon(1e-7));
      const double h_fd = (H(h * (a + b)) - H(h * (a - b)) - H(h * (b - a)) + H(-h * (a + b))) / (4 * h * h);
      CHECK(a.dot(d.hessian * b) == doctest::Approx(h_fd).epsilon(1e-5));
    }
    // The box gradients are the stress residuals: dH/deps = 2V(P - p), dH/dg = V sigma_xy.
    const Mat2 sigma = physics::compute_forces(s, nl, law).stress(s.box.area());
    CHECK(d.gradient[dofs.eps] == doctest::Approx(2 * s.box.area() * (P - physics::pressure(sigma))));
    CHECK(d.gradient[dofs.shear] == doctest::Approx(s.box.area() * sigma(0, 1)));
  }
}
