#pragma once
// The state of a packing as a plain, copyable value. Derived data (neighbour lists, contact
// sets) live beside it, never inside.
#include <vector>

#include "jamrheo/core/types.hpp"
#include "jamrheo/geometry/lees_edwards_box.hpp"

namespace jamrheo {

struct State {
  geometry::LeesEdwardsBox box;
  Vec2Array pos;               ///< centres in the primary box [0, Lx) x [0, Ly), units of the mean diameter
  Vec2Array vel;               ///< lab-frame velocities, diameter / tau0
  std::vector<double> omega;   ///< spins, 1 / tau0
  std::vector<double> radius;  ///< radii, units of the mean diameter
  double time = 0.0;           ///< tau0

  std::size_t size() const { return pos.size(); }
  /// Mass m_i = pi R_i^2 (unit areal density).
  double mass(std::size_t i) const { return kPi * radius[i] * radius[i]; }
  /// Moment of inertia of a uniform disk, I_i = m_i R_i^2 / 2.
  double inertia(std::size_t i) const { return 0.5 * mass(i) * radius[i] * radius[i]; }
  /// Area fraction of the disks (overlaps not subtracted, the usual convention).
  double packing_fraction() const;
  /// Resize velocities and spins to N and set them to zero.
  void set_at_rest();
};

}  // namespace jamrheo
