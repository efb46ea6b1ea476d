#pragma once
#include <string>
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

/// Whether any disk carries load (the backbone is not empty): a packing below jamming has none.
inline bool is_jammed(const ContactNetwork& net) { return net.n_rattlers < net.rattler.size(); }

/// The InputError for a packing below jamming, for `what` (a protocol) on `source` (a file).
std::string not_jammed_message(const std::string& source, const std::string& what, std::size_t n);

}  // namespace jamrheo::physics
