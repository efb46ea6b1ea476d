#pragma once
// Verlet list of candidate pairs, built with a cell list in the sheared cell's own (fractional)
// coordinates, so it is O(N) and correct for any Lees–Edwards offset.
#include <cstdint>
#include <utility>
#include <vector>

#include "jamrheo/core/types.hpp"
#include "jamrheo/geometry/lees_edwards_box.hpp"

namespace jamrheo::neighbor {

struct Pair {
  std::int32_t i;
  std::int32_t j;
};

class NeighborList {
 public:
  /// Every pair with |r_ij| < R_i + R_j + skin (skin in units of the mean diameter), i < j,
  /// sorted. Throws InputError if the box is too small for the cut-off to have a unique image.
  void build(const geometry::LeesEdwardsBox& box, const Vec2Array& pos, const std::vector<double>& radius, double skin);

  const std::vector<Pair>& pairs() const { return pairs_; }
  double skin() const { return skin_; }
  /// Whether the last build used cells (false: all pairs checked, for small boxes).
  bool used_cells() const { return used_cells_; }

 private:
  std::vector<Pair> pairs_;
  double skin_ = 0.0;
  bool used_cells_ = false;
};

}  // namespace jamrheo::neighbor
