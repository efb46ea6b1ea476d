#pragma once
// Shear-stabilised packings at a target pressure (docs/model.md, protocol 1): random positions, then the
// enthalpy U + P V minimised over disk positions, box area and box shear (Dagois-Bohy et al.,
// PRL 109, 095703 (2012)) by FIRE, then polished by Newton to the floor of double precision.
#include <cstdint>

#include "jamrheo/minimize/newton.hpp"
#include "jamrheo/physics/modulus.hpp"

namespace jamrheo::minimize {

struct PrepareOptions {
  std::size_t N = 256;         ///< number of disks
  double pressure = 1e-3;      ///< target pressure, units k0
  double alpha = 2.0;          ///< contact-law exponent (2 harmonic, 2.5 Hertz)
  std::uint64_t seed = 1;      ///< seed of the random initial positions
  double phi_init = 0.86;      ///< area fraction of the random initial state
  double fire_tol = 1e-4;      ///< first FIRE stop at max|F| < fire_tol P (then Newton takes over)
  double pressure_tol = 1e-9;  ///< final |p - P| / P
  double shear_tol = 1e-9;     ///< final |sigma_xy| / P
  std::size_t max_fire_iterations = 50'000'000;  ///< FIRE budget over the whole preparation
  double skin = 0.3;  ///< neighbour-list skin, units of the mean diameter
  /// Below this pressure the packing is first made at anneal_from and the target is lowered a
  /// decade at a time (each stage starts jammed and near its minimum); 0 disables annealing.
  double anneal_from = 1e-3;
};

struct PrepareResult {
  State state;
  std::size_t fire_iterations = 0;
  int newton_iterations = 0;
  int attempts = 0;
  double seconds = 0.0;
  NewtonResult newton;
  physics::HessianModulus modulus;
  double energy = 0.0;
};

/// Throws ConvergenceError (naming the pressure, N and what to try) if the targets are not met.
PrepareResult prepare_packing(const PrepareOptions& opt);

}  // namespace jamrheo::minimize
