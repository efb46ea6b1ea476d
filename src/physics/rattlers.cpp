#include "jamrheo/physics/rattlers.hpp"

#include <fmt/format.h>

namespace jamrheo::physics {

ContactNetwork analyze_contacts(std::size_t n, const std::vector<neighbor::Pair>& contacts) {
  constexpr int kMinContacts = 3;  // D + 1 in two dimensions
  ContactNetwork net;
  net.rattler.assign(n, false);
  std::vector<int> count(n, 0);
  std::vector<std::vector<std::size_t>> adj(n);
  for (const auto& c : contacts) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    ++count[i];
    ++count[j];
    adj[i].push_back(j);
    adj[j].push_back(i);
  }
  std::vector<std::size_t> stack;
  for (std::size_t i = 0; i < n; ++i)
    if (count[i] < kMinContacts) {
      net.rattler[i] = true;
      stack.push_back(i);
    }
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    for (std::size_t j : adj[i]) {
      if (net.rattler[j]) continue;
      if (--count[j] < kMinContacts) {
        net.rattler[j] = true;
        stack.push_back(j);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) net.n_rattlers += net.rattler[i] ? 1 : 0;
  for (const auto& c : contacts)
    if (!net.rattler[static_cast<std::size_t>(c.i)] && !net.rattler[static_cast<std::size_t>(c.j)])
      ++net.contacts_backbone;
  const std::size_t nb = n - net.n_rattlers;
  net.z = nb > 0 ? 2.0 * static_cast<double>(net.contacts_backbone) / static_cast<double>(nb) : 0.0;
  net.delta_z = net.z - 4.0;
  return net;
}

std::string not_jammed_message(const std::string& source, const std::string& what, std::size_t n) {
  return fmt::format(
      "{}: the packing is not jammed: all {} disks are rattlers (no contact carries load), so it has no shear "
      "modulus and {} has nothing to measure; prepare one above jamming with `jamrheo prepare`, or check the "
      "positions and radii of an imported packing",
      source, n, what);
}

}  // namespace jamrheo::physics
