#include "jamrheo/physics/interactions.hpp"

namespace jamrheo::physics {

Forces compute_forces(const State& s, const neighbor::NeighborList& nl, const PowerLawContact& law,
                      const ForceOptions& opt) {
  const std::size_t n = s.size();
  Forces out;
  out.force.assign(n, Vec2::Zero());
  out.torque.assign(n, 0.0);
  const bool viscous = opt.viscous && law.tau0 != 0.0;
  const bool spins = opt.spins && !s.omega.empty();
  double sum_f = 0.0;
  for_each_contact(s, nl, [&](const Contact& c) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    const DurianPair pair{law, c.delta, c.r, c.radius_sum, c.rhat};
    const Vec2 fel = pair.elastic_force();
    out.force[i] += fel;
    out.force[j] -= fel;
    out.energy += pair.energy();
    out.virial_elastic += fel * c.dr.transpose();
    sum_f += law.force(c.delta);
    ++out.contacts;
    if (viscous) {
      // Eq. 4 with the surface velocities at the contact:
      // dv = v_i - v_j(image) + (omega_i R_i + omega_j R_j) t, t = z x rhat.
      const Vec2 t(-c.rhat.y(), c.rhat.x());
      Vec2 dv = s.vel[i] - s.vel[j] - s.box.image_velocity_shift(c.n);
      if (spins) dv += (s.omega[i] * s.radius[i] + s.omega[j] * s.radius[j]) * t;
      const Vec2 fv = pair.viscous_force(dv);
      out.force[i] += fv;
      out.force[j] -= fv;
      out.virial_viscous += fv * c.dr.transpose();
      if (spins) {
        const double tq = t.dot(fv);
        out.torque[i] += s.radius[i] * tq;
        out.torque[j] += s.radius[j] * tq;
      }
    }
  });
  if (opt.kinetic_stress && s.vel.size() == n) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 vt = s.vel[i] - Vec2(s.box.gamma_dot() * s.pos[i].y(), 0.0);
      out.kinetic += s.mass(i) * vt * vt.transpose();
    }
  }
  for (const auto& f : out.force) out.max_force = std::max(out.max_force, f.norm());
  out.mean_contact_force = out.contacts > 0 ? sum_f / static_cast<double>(out.contacts) : 0.0;
  return out;
}

double elastic_energy(const State& s, const neighbor::NeighborList& nl, const PowerLawContact& law) {
  double e = 0.0;
  for_each_contact(s, nl, [&](const Contact& c) { e += law.energy(c.delta, c.radius_sum); });
  return e;
}

std::vector<neighbor::Pair> contact_pairs(const State& s, const neighbor::NeighborList& nl) {
  std::vector<neighbor::Pair> out;
  for_each_contact(s, nl, [&](const Contact& c) { out.push_back({c.i, c.j}); });
  return out;
}

}  // namespace jamrheo::physics
