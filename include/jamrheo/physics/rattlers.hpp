#pragma once
#include <vector>

#include "jamrheo/neighbor/neighbor_list.hpp"

namespace jamrheo::physics {

/// Contact statistics of a packing with its rattlers removed.
struct ContactNetwork {
  std::vector<bool> rattler;  ///< disks with fewer than D + 1 = 3 contacts, removed recursively
  std::size_t n_rattlers = 0;
  std::size_t contacts_backbone = 0;  ///< contacts between non-rattlers
  double z = 0.0;                     ///< 2 * contacts_backbone / (N - n_rattlers)
  double delta_z = 0.0;               ///< z - z_c, z_c = 2D = 4
};

/// Recursive rattler removal on the overlapping pairs `contacts` of N disks.
ContactNetwork analyze_contacts(std::size_t n, const std::vector<neighbor::Pair>& contacts);

}  // namespace jamrheo::physics
