#pragma once
// The linear quasistatic shear modulus G0 two ways (SPEC protocol 2): by a strain step and
// re-minimisation, and from the Hessian as the affine modulus minus the non-affine correction.
#include "jamrheo/core/state.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::physics {

struct HessianModulus {
  double G0 = 0.0;        ///< (H_gg - b^T H_uu^-1 b) / V at fixed volume, backbone contacts
  double G_affine = 0.0;  ///< H_gg / V of the backbone contacts
  std::size_t n_rattlers = 0;
  std::size_t rattler_contacts = 0;  ///< contacts that touch a rattler (left out: they carry no load)
};

/// G0 from the Hessian of a packing at a force minimum. Rattlers are zero modes of the full
/// Hessian: they and their contacts are eliminated exactly, and one backbone disk is pinned
/// against rigid translation. Exact for a minimum, whether or not rattlers touch a neighbour.
HessianModulus shear_modulus_hessian(const State& s, const PowerLawContact& law);

struct StepModulus {
  double G0 = 0.0;  ///< (sigma(+dgamma) - sigma(-dgamma)) / (2 dgamma)
  double dgamma = 0.0;
  double sigma_plus = 0.0, sigma_minus = 0.0;
  bool contacts_changed = false;  ///< a load-bearing (backbone) contact was made or broken by either step
  int newton_iterations = 0;
  double max_force = 0.0;  ///< worst residual of the two re-minimised states
  bool converged = false;
};

/// G0 by imposing +/- dgamma (affine step plus Lees–Edwards offset shift) and re-minimising the
/// disks at fixed box (Newton on the Hessian).
StepModulus shear_modulus_step(const State& s, const PowerLawContact& law, double dgamma);

}  // namespace jamrheo::physics
