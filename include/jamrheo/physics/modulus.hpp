#pragma once
// The linear quasistatic shear modulus G0 from the Hessian (docs/model.md, protocol 2): the affine modulus
// minus the non-affine correction. The other way, by a strain step and re-minimisation, is
// minimize::shear_modulus_step (strain_step.hpp).
#include "jamrheo/geometry/state.hpp"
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

}  // namespace jamrheo::physics
