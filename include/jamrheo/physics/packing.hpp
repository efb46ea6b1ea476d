#pragma once
#include <cmath>
#include <cstdint>
#include <optional>

#include "jamrheo/geometry/state.hpp"

namespace jamrheo::physics {

/// Diameters of the 50:50 bidisperse mixture with ratio 1.4 : 1 and mean diameter 1.
inline constexpr double kSmallDiameter = 2.0 / 2.4;
inline constexpr double kLargeDiameter = 2.8 / 2.4;

/// Portable seeded generator (splitmix64): the same seed gives the same packing on every
/// platform and standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t s_;
};

/// N disks, floor(N/2) small then the rest large, uniformly random in a square box sized to
/// area fraction `phi`, at rest, unsheared.
State random_bidisperse(std::size_t n, double phi, std::uint64_t seed);

/// Two disks whose centres are closer than this fraction of their radius sum (overlap
/// delta > 1 - kMinCentreSeparation) have no usable contact direction: at r -> 0 the pair force
/// has no direction and the pair never separates. Such configurations are rejected on input.
inline constexpr double kMinCentreSeparation = 1e-2;

/// Positions read from a file must lie within this many box sizes of the box: wrapping a
/// coordinate far beyond it loses its digits (at 1e16 box sizes, all of them).
inline constexpr double kMaxBoxesAway = 1e6;

/// Whether r is close enough to the box to be wrapped into it without losing digits.
inline bool near_box(const geometry::LeesEdwardsBox& box, const Vec2& r) {
  const double far = kMaxBoxesAway * (box.Lx() + box.Ly());
  return std::abs(r.x()) < far && std::abs(r.y()) < far;
}

struct CoincidentPair {
  std::size_t i = 0, j = 0;  ///< i < j
  double r = 0.0;            ///< centre distance (minimum image)
};

/// The first pair (in i, then j) whose centres are closer than kMinCentreSeparation (R_i + R_j).
std::optional<CoincidentPair> find_coincident_pair(const State& s);

}  // namespace jamrheo::physics
