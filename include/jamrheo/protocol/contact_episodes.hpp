#pragma once
// The contact-change log read as episodes. A pair whose overlap passes through zero and goes
// on is one crossing; a pair that lingers at delta ~ 0 (a grazing pair: its equilibrium overlap
// passes slowly through zero, or the integrator's error at delta ~ 0 flips its sign back and
// forth) crosses again and again while |delta| never leaves a narrow band. Consecutive crossings
// of one pair whose excursions in between stay below the band are one episode; an episode with
// an odd number of crossings is one physical change (a make or a break), one with an even number
// changed nothing. Counted this way the changes converge as rtol falls, where raw crossings do not.
#include <cstdint>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

struct ContactEpisode {
  std::int32_t i, j;
  double t_start, t_end;          ///< first and last crossing, tau0
  double gamma_start, gamma_end;  ///< strain at them
  std::int64_t crossings;
  /// +1 made, -1 broken (odd crossings: the kind of the first), 0 nothing changed (even). A
  /// change is located at the episode's last crossing, the one the pair left the band after.
  std::int32_t change;
};

/// The band of |delta| below which crossings join one episode, by default: this fraction of the
/// mean overlap of the contacts of the packing before the strain (overlaps scale with pressure).
inline constexpr double kGrazingBandFraction = 1e-4;
/// Mean overlap of the contacts of a packing (0 if it has none).
double mean_contact_overlap(const State& packing);

/// Episodes of `events` (in time order) with band `band` (absolute, in delta), in order of their
/// first crossing. A crossing with unknown excursion (NaN: the first of its pair) opens an episode.
std::vector<ContactEpisode> contact_episodes(const std::vector<ContactEvent>& events, double band);

}  // namespace jamrheo::protocol
