#pragma once
// What each cycle of an oscillation (protocol::Oscillation) shows: the first harmonic of the
// stress change against the strain and its rate (G', G''), the odd higher harmonics, the energy
// dissipated, the contact changes. A linear drift across the cycle (the part of a transient
// that has not died out) is removed before the harmonics. The samples of a cycle are points_per_cycle equally spaced
// times of one period, so the harmonics are their discrete Fourier transform (exact for a
// stress with no harmonic above points_per_cycle / 2) and the cycle integrals are spectrally
// accurate.
#include <cstdint>
#include <vector>

#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

struct CycleResult {
  std::int64_t cycle = 0;     ///< 0 for the first period
  double t_start = 0.0;       ///< tau0
  double G_storage = 0.0;     ///< G': the in-phase first harmonic of sigma_xy - sigma_pre, over gamma0
  double G_loss = 0.0;        ///< G'': the first harmonic in phase with the strain rate, over gamma0
  double I3 = 0.0, I5 = 0.0;  ///< |sigma_3| / |sigma_1|, |sigma_5| / |sigma_1|
  double sigma_mean = 0.0;    ///< mean of sigma_xy - sigma_pre over the cycle
  /// Change of sigma_xy from the cycle's start to its end (a transient or ageing; 0 in a periodic
  /// state), taken out as a linear drift before the harmonics.
  double sigma_drift = 0.0;
  double dissipated = 0.0;  ///< energy dissipated per unit area, the loop integral of sigma d gamma
  double n_cc = 0.0;        ///< contact changes at the cycle's end against the packing before t = 0, per disk
  std::int64_t makes = 0, breaks = 0;  ///< contact events logged within the cycle
  std::int64_t steps = 0;              ///< integrator steps the cycle took
  double wall = 0.0;                   ///< wall seconds the cycle took
};

/// The results of every complete cycle of an oscillation run (std::invalid_argument for another
/// loading), for a packing of n_disks.
std::vector<CycleResult> cycle_results(const RelaxRun& run, std::size_t n_disks);

}  // namespace jamrheo::protocol
