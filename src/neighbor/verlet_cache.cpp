#include "jamrheo/neighbor/verlet_cache.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace jamrheo::neighbor {
namespace {
Mat2 cell_matrix(const geometry::LeesEdwardsBox& b) {
  Mat2 h;
  h << b.Lx(), b.gamma() * b.Ly(), 0.0, b.Ly();
  return h;
}
}  // namespace

void VerletCache::force_rebuild(const State& s) {
  list_.build(s.box, s.pos, s.radius, skin_);
  h0_ = cell_matrix(s.box);
  const Mat2 hinv = h0_.inverse();
  frac0_.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) frac0_[i] = hinv * s.pos[i];
  rc_ = 2.0 * *std::max_element(s.radius.begin(), s.radius.end()) + skin_;
  ++builds_;
  valid_ = true;
}

bool VerletCache::update(const State& s) {
  if (!valid_ || frac0_.size() != s.size()) {
    force_rebuild(s);
    return true;
  }
  const Mat2 h = cell_matrix(s.box);
  const Mat2 hinv = h.inverse();
  double max_disp2 = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    Vec2 ds = hinv * s.pos[i] - frac0_[i];
    ds.x() -= std::nearbyint(ds.x());
    ds.y() -= std::nearbyint(ds.y());
    max_disp2 = std::max(max_disp2, (h * ds).squaredNorm());
  }
  // Spectral norm bounded by the Frobenius norm.
  const double box_strain = (h * h0_.inverse() - Mat2::Identity()).norm();
  if (separation_change_bound(std::sqrt(max_disp2), box_strain, rc_) < skin_) return false;
  force_rebuild(s);
  return true;
}

}  // namespace jamrheo::neighbor
