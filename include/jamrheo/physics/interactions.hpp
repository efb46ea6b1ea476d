#pragma once
// The pair loop, written once: every observable that sums over contacts goes through
// `for_each_contact`.
#include <utility>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::physics {

/// One overlapping pair: dr = r_j - r_i (minimum image, image of j `n` boxes up), r = |dr|,
/// unit vector rhat from i to j, overlap delta > 0.
struct Contact {
  std::int32_t i;
  std::int32_t j;
  Vec2 dr;
  Vec2 rhat;
  double r;
  double radius_sum;
  double delta;
  int n;
};

/// Calls f on every overlapping pair among `pairs`, in their order.
template <class F>
void for_each_contact(const State& s, const std::vector<neighbor::Pair>& pairs, F&& f) {
  for (const auto& p : pairs) {
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const auto sep = s.box.separation(s.pos[i], s.pos[j]);
    const double rs = s.radius[i] + s.radius[j];
    const double r2 = sep.dr.squaredNorm();
    if (r2 >= rs * rs) continue;
    const double r = std::sqrt(r2);
    f(Contact{p.i, p.j, sep.dr, sep.dr / r, r, rs, 1.0 - r / rs, sep.n});
  }
}

template <class F>
void for_each_contact(const State& s, const neighbor::NeighborList& nl, F&& f) {
  for_each_contact(s, nl.pairs(), std::forward<F>(f));
}

/// What a scene includes in the force and stress evaluation.
struct ForceOptions {
  bool viscous = false;        ///< the viscous force of Eq. 4 (needs velocities)
  bool spins = true;           ///< spin terms in the contact velocity and torques
  bool kinetic_stress = true;  ///< the kinetic term of Eq. 5
};

struct Forces {
  Vec2Array force;                     ///< total contact force on each disk
  std::vector<double> torque;          ///< viscous torque on each disk (zero without spins)
  double energy = 0.0;                 ///< elastic energy, sum of U_ij
  Mat2 virial_elastic = Mat2::Zero();  ///< sum over pairs of f_ij,a r_ij,b (elastic part)
  Mat2 virial_viscous = Mat2::Zero();  ///< same, viscous part
  Mat2 kinetic = Mat2::Zero();         ///< sum_i m_i v~_a v~_b, v~ relative to the affine flow
  std::size_t contacts = 0;
  double max_force = 0.0;           ///< max_i |force_i|
  double mean_contact_force = 0.0;  ///< mean magnitude of the elastic contact forces

  /// Stress tensor of Eq. 5 (tension positive): (virial_el + virial_visc - kinetic) / V.
  Mat2 stress(double area) const { return (virial_elastic + virial_viscous - kinetic) / area; }
};

/// Pressure p = -(sigma_xx + sigma_yy) / 2 of a stress tensor.
inline double pressure(const Mat2& sigma) { return -0.5 * sigma.trace(); }

Forces compute_forces(const State& s, const neighbor::NeighborList& nl, const PowerLawContact& law,
                      const ForceOptions& opt = {});

/// Elastic energy only (cheaper than compute_forces).
double elastic_energy(const State& s, const neighbor::NeighborList& nl, const PowerLawContact& law);

/// Indices (i, j) of the overlapping pairs, i < j, sorted.
std::vector<neighbor::Pair> contact_pairs(const State& s, const neighbor::NeighborList& nl);

}  // namespace jamrheo::physics
