#pragma once
// Packings as other codes leave them (rattlers touching their neighbours), and G0 from a dense
// pseudo-inverse of the full Hessian: the references of the rattler tests.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <utility>

#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::test {

/// A packing as other codes leave it: every rattler that can be is moved onto its nearest
/// neighbour, or onto its two nearest at once, at overlap `overlap`, touching nothing else.
/// Returns how many rattlers now touch one and two neighbours.
inline std::pair<int, int> touch_rattlers(State& s, double overlap) {
  neighbor::VerletCache nl;
  nl.update(s);
  const auto net = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
  auto overlaps_other = [&](std::size_t r, const Vec2& x, std::size_t a, std::size_t b) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (k == r || k == a || k == b) continue;
      if (s.box.separation(x, s.pos[k]).dr.norm() < (s.radius[r] + s.radius[k]) * (1.0 + 1e-9)) return true;
    }
    return false;
  };
  int one = 0, two = 0;
  for (std::size_t r = 0; r < s.size(); ++r) {
    if (!net.rattler[r]) continue;
    // The two nearest disks by surface gap.
    std::size_t n1 = r, n2 = r;
    double g1 = 1e300, g2 = 1e300;
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (k == r) continue;
      const double g = s.box.separation(s.pos[r], s.pos[k]).dr.norm() - s.radius[r] - s.radius[k];
      if (g < g1) {
        n2 = n1, g2 = g1;
        n1 = k, g1 = g;
      } else if (g < g2) {
        n2 = k, g2 = g;
      }
    }
    const Vec2 d1 = s.box.separation(s.pos[r], s.pos[n1]).dr, d2 = s.box.separation(s.pos[r], s.pos[n2]).dr;
    const double l1 = (s.radius[r] + s.radius[n1]) * (1.0 - overlap);
    const double l2 = (s.radius[r] + s.radius[n2]) * (1.0 - overlap);
    // Two contacts: the rattler at distances l1, l2 from both centres (the circle intersection
    // nearer its present place), in the frame of the rattler's present position.
    bool placed = false;
    if (two <= one) {
      const double D = (d2 - d1).norm();
      const double a = (l1 * l1 - l2 * l2 + D * D) / (2.0 * D);
      const double h2 = l1 * l1 - a * a;
      if (h2 > 0.0) {
        const Vec2 ex = (d2 - d1) / D, ey(-ex.y(), ex.x());
        for (double sgn : {1.0, -1.0}) {
          const Vec2 x = d1 + a * ex + sgn * std::sqrt(h2) * ey;  // new place relative to the old
          // Generic geometry only: the two contact normals at least 30 degrees from collinear.
          const Vec2 e1 = (d1 - x).normalized(), e2 = (d2 - x).normalized();
          if (std::abs(e1.x() * e2.y() - e1.y() * e2.x()) < 0.5) continue;
          if (x.norm() > 0.3 || overlaps_other(r, s.pos[r] + x, n1, n2)) continue;
          s.pos[r] += x;
          s.box.wrap(s.pos[r]);
          ++two;
          placed = true;
          break;
        }
      }
    }
    if (placed) continue;
    const Vec2 x = d1 - l1 * d1.normalized();
    if (overlaps_other(r, s.pos[r] + x, n1, n1)) continue;
    s.pos[r] += x;
    s.box.wrap(s.pos[r]);
    ++one;
  }
  return {one, two};
}

/// G0 from a dense pseudo-inverse of the full Hessian: every disk free, every contact kept, the
/// non-affine correction solved on the space orthogonal to the (near-)zero modes.
inline double dense_pseudo_inverse_G0(const State& s, const physics::PowerLawContact& law) {
  neighbor::VerletCache nl;
  nl.update(s);
  const std::vector<bool> none(s.size(), false);
  const auto dofs = physics::DofMap::make(none, false, true);
  const Eigen::MatrixXd H = physics::enthalpy_derivatives(s, nl.list(), law, dofs, 0.0, true).hessian;
  const Index m = dofs.shear;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H.topLeftCorner(m, m));
  const Eigen::VectorXd b = H.block(0, m, m, 1);
  const Eigen::VectorXd c = eig.eigenvectors().transpose() * b;
  const double cut = 1e-10 * eig.eigenvalues().cwiseAbs().maxCoeff();
  double correction = 0.0;
  for (Index k = 0; k < m; ++k)
    if (std::abs(eig.eigenvalues()[k]) > cut) correction += c[k] * c[k] / eig.eigenvalues()[k];
  return (H(m, m) - correction) / s.box.area();
}

/// G0 with rattlers held where they are and their contacts kept: what a solver that deletes
/// the rattlers' rows but not their contacts computes.
inline double rattlers_pinned_G0(const State& s, const physics::PowerLawContact& law) {
  neighbor::VerletCache nl;
  nl.update(s);
  auto fixed = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list())).rattler;
  *std::find(fixed.begin(), fixed.end(), false) = true;
  const auto dofs = physics::DofMap::make(fixed, false, true);
  const Eigen::MatrixXd H = physics::enthalpy_derivatives(s, nl.list(), law, dofs, 0.0, true).hessian;
  const Index m = dofs.shear;
  const Eigen::VectorXd b = H.block(0, m, m, 1);
  return (H(m, m) - b.dot(H.topLeftCorner(m, m).ldlt().solve(b))) / s.box.area();
}

}  // namespace jamrheo::test
