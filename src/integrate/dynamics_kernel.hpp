#pragma once
// The pieces of the Dynamics implementation shared by its files (dynamics.cpp: geometry, the
// right-hand side, observation; dynamics_jacobian.cpp: the Jacobian and the Newton blocks):
// the contact law continued to negative overlap, triplet helpers, and the pair kernel.
// Internal to src/integrate.
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate::kernel {

using Triplets = std::vector<Eigen::Triplet<double>>;

/// The contact law continued to negative overlap as an odd force and even stiffness, so that a
/// pair held in contact by its mode while the root finder brackets the crossing sees a smooth
/// right-hand side (for alpha = 2: f = delta, k = 1 on both sides).
struct ExtendedLaw {
  const physics::PowerLawContact& law;
  double force(double d) const { return std::copysign(law.pow_(std::abs(d), law.alpha - 1.0), d); }
  double dforce(double d) const { return (law.alpha - 1.0) * law.pow_(std::abs(d), law.alpha - 2.0); }
  double stiffness(double d) const { return law.pow_(std::abs(d), law.alpha - 2.0); }
  /// d f_i / d dr of a pair's elastic force on i, f_i = -phi(delta) rhat, at overlap d, distance
  /// r, radius sum rs: (phi'/rs) n n^T - (phi / r)(1 - n n^T).
  Mat2 pair_stiffness(double d, double r, double rs, const Vec2& nh) const {
    const Mat2 nn = nh * nh.transpose();
    return (dforce(d) / rs) * nn - (force(d) / r) * (Mat2::Identity() - nn);
  }
  double dstiffness(double d) const {
    if (law.alpha == 2.0 || d == 0.0) return 0.0;
    return std::copysign((law.alpha - 2.0) * law.pow_(std::abs(d), law.alpha - 3.0), d);
  }
};

inline void add_block(Triplets& t, Index r, Index c, const Mat2& a, double scale = 1.0) {
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) t.emplace_back(r + p, c + q, scale * a(p, q));
}
inline void add_col(Triplets& t, Index r, Index c, const Vec2& a, double scale = 1.0) {
  t.emplace_back(r, c, scale * a.x());
  t.emplace_back(r + 1, c, scale * a.y());
}
inline void add_row(Triplets& t, Index r, Index c, const Vec2& a, double scale = 1.0) {
  t.emplace_back(r, c, scale * a.x());
  t.emplace_back(r, c + 1, scale * a.y());
}

}  // namespace jamrheo::integrate::kernel

namespace jamrheo::integrate {

// The pair kernel: every evaluation over the pairs (right-hand side, Jacobian, Newton matrix,
// observation) sees each pair through this one loop, with its geometry, its contact state by
// mode or sign, and the engagement of its dashpot.
template <class F>
void Dynamics::for_each_pair(const double* y, F&& visit) const {
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto& p = pairs_[k];
    const PairGeometry g = geometry(p, y, gamma_);
    const bool in = in_contact(k, g.delta);
    visit(
        PairState{k, p, g, in, dashpot(k, g.delta, in), static_cast<std::size_t>(p.i), static_cast<std::size_t>(p.j)});
  }
}

}  // namespace jamrheo::integrate
