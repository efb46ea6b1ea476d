#pragma once
#include "jamrheo/geometry/state.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"

namespace jamrheo::neighbor {

/// The rebuild rule of every pair list (VerletCache, and the Dynamics' candidate pairs): the most
/// the separation of a pair within the cut-off rc can have changed since the list was built,
/// 2 max_i |displacement_i| + |strain change| rc. A list is valid while this stays below its skin
/// (times a safety factor of its owner's).
inline double separation_change_bound(double max_displacement, double strain_change, double rc) {
  return 2.0 * max_displacement + (strain_change < 0.0 ? -strain_change : strain_change) * rc;
}

/// A neighbour list that knows when it is stale. Pair vectors are r_ij = h s_ij with
/// h = [[Lx, gamma Ly], [0, Ly]]; between the build (h0, s0) and now (h, s),
/// |dr_ij| <= 2 max_i |h ds_i| + ||h h0^-1 - 1|| rc, so the list is rebuilt when that bound
/// reaches the skin. This covers particle motion and any change of box size or shear.
class VerletCache {
 public:
  explicit VerletCache(double skin = 0.3) : skin_(skin) {}
  /// Rebuild if needed; returns true when it rebuilt.
  bool update(const State& s);
  void force_rebuild(const State& s);
  const NeighborList& list() const { return list_; }
  std::size_t builds() const { return builds_; }

 private:
  double skin_;
  NeighborList list_;
  Vec2Array frac0_;
  Mat2 h0_ = Mat2::Identity();
  double rc_ = 0.0;
  std::size_t builds_ = 0;
  bool valid_ = false;
};

}  // namespace jamrheo::neighbor
