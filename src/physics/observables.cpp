#include "jamrheo/physics/observables.hpp"

#include "jamrheo/core/error.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"

namespace jamrheo::physics {

PackingObservables observe_packing(const State& s, double alpha) {
  neighbor::VerletCache nl;
  nl.update(s);
  const PowerLawContact law{alpha, 1.0};
  const auto f = compute_forces(s, nl.list(), law);
  const Mat2 sigma = f.stress(s.box.area());
  return {pressure(sigma),
          sigma(0, 1),
          s.packing_fraction(),
          f.energy,
          f.max_force,
          f.mean_contact_force,
          analyze_contacts(s.size(), contact_pairs(s, nl.list())),
          f.contacts};
}

Vec2Array elastic_forces(const State& s, double alpha) {
  neighbor::VerletCache nl;
  nl.update(s);
  return compute_forces(s, nl.list(), {alpha, 1.0}).force;
}

void require_jammed(const State& s, const std::string& source, const std::string& what) {
  neighbor::VerletCache nl;
  nl.update(s);
  if (!is_jammed(analyze_contacts(s.size(), contact_pairs(s, nl.list()))))
    throw InputError(not_jammed_message(source, what, s.size()));
}

}  // namespace jamrheo::physics
