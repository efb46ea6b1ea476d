#pragma once
// What can be measured on any packing, prepared here or imported: pressure, shear stress,
// packing fraction, energy, residual forces and the contact network (what `jamrheo info` shows).
#include <cstddef>
#include <string>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::physics {

struct PackingObservables {
  double p, sigma_xy, phi, energy, max_force, mean_force;
  ContactNetwork net;
  std::size_t contacts;
};

/// The observables of `s` under the power-law contact of exponent alpha (k0 = 1).
PackingObservables observe_packing(const State& s, double alpha);

/// The elastic contact force on each disk (the packing at rest), k0 = 1.
Vec2Array elastic_forces(const State& s, double alpha);

/// Refuses (InputError, not_jammed_message) a packing in which no contact carries load, before
/// a protocol `what` that measures its rigidity starts; `source` names the file.
void require_jammed(const State& s, const std::string& source, const std::string& what);

}  // namespace jamrheo::physics
