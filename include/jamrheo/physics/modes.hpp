#pragma once
// The softest vibrational modes of a packing: the lowest non-trivial eigenvalues of the Hessian
// of the energy, d^2U/du du, with the rattlers and the two rigid translations removed. One of
// them reaching zero is a packing's approach to an instability (a plastic event under strain).
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::physics {

/// How many of them `info`, `modulus` and a quasistatic run's outputs report by default.
inline constexpr std::size_t kSoftModesReported = 4;

struct SoftModes {
  /// The lowest non-trivial eigenvalues, ascending [k0] (the Hessian of U in the displacements,
  /// unit masses). Negative: the packing is not at a stable minimum.
  std::vector<double> eigenvalues;
  std::size_t backbone = 0;  ///< disks that are not rattlers (the Hessian's size is 2 backbone)
  std::size_t iterations = 0;
};

/// The `count` non-trivial eigenvalues of the backbone Hessian nearest zero (the lowest, for a
/// stable packing; a negative one is among them once the packing is past an instability). The rattlers and their
/// contacts carry no stiffness and are left out (as in shear_modulus_hessian); the two
/// translations are removed exactly: with one backbone disk pinned, u = w - P_T w (P_T the
/// projection onto the translations) gives u.H.u = w.A.w and u.u = w.M.w, M = I - (1 / n) (1_x 1_x^T
/// + 1_y 1_y^T), so the non-trivial eigenvalues of H are those of A w = lambda M w. They are
/// found by Lanczos iteration on A^-1 M in the M inner product (shift-invert at 0, one sparse
/// LDL^T of A), with full reorthogonalisation, until the `count` lowest have converged to 1e-10
/// relative, or all of them (small packings) exactly.
SoftModes soft_modes(const State& s, const PowerLawContact& law, std::size_t count);

}  // namespace jamrheo::physics
