#include "jamrheo/protocol/contact_episodes.hpp"

#include <cmath>
#include <unordered_map>

#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/interactions.hpp"

namespace jamrheo::protocol {

double mean_contact_overlap(const State& packing) {
  neighbor::NeighborList nl;
  nl.build(packing.box, packing.pos, packing.radius, 0.0);
  double sum = 0.0;
  std::size_t n = 0;
  physics::for_each_contact(packing, nl, [&](const physics::Contact& c) {
    sum += c.delta;
    ++n;
  });
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

std::vector<ContactEpisode> contact_episodes(const std::vector<ContactEvent>& events, double band) {
  std::vector<ContactEpisode> out;
  std::unordered_map<std::uint64_t, std::size_t> open;  // pair -> its latest episode
  for (const auto& e : events) {
    const auto k = pair_key(e.i, e.j);
    const auto it = open.find(k);
    // NaN compares false: an unknown excursion opens an episode.
    if (it != open.end() && e.excursion < band) {
      auto& ep = out[it->second];
      ++ep.crossings;
      ep.t_end = e.t;
      ep.gamma_end = e.gamma;
      // A pair's crossings alternate (each flips its mode): an odd one has the kind of the first.
      ep.change = ep.crossings % 2 == 1 ? (e.kind > 0 ? 1 : -1) : 0;
      continue;
    }
    open[k] = out.size();
    out.push_back({e.i, e.j, e.t, e.t, e.gamma, e.gamma, 1, e.kind > 0 ? 1 : -1});
  }
  return out;
}

}  // namespace jamrheo::protocol
