#pragma once
// The pieces of the Dynamics implementation shared by its files (dynamics.cpp: geometry, the
// right-hand side, observation; dynamics_jacobian.cpp: the Jacobian and the Newton blocks):
// triplet helpers and the pair kernel (the contact law and its pair evaluator are physics::PowerLawContact
// and physics::DurianPair).
// Internal to src/integrate.
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate::kernel {

using Triplets = std::vector<Eigen::Triplet<double>>;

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
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    const auto& p = contacts_[k];
    const PairGeometry g = geometry(p, y, gamma_);
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    // One call of visit, so that the compiler inlines it into each loop over the pairs.
    const bool band =
        opt_.smooth_band > 0.0 && opt_.events && contacts_.sliding(k) && std::abs(g.delta) < opt_.smooth_band;
    const bool in = band || in_contact(k, g.delta);
    visit(PairState{k, p, g, in, band ? 1.0 : dashpot(k, g.delta, in), i, j, band,
                    band ? law_.band(g.delta, opt_.smooth_band) : physics::PowerLawContact::Band{}});
  }
}

}  // namespace jamrheo::integrate
