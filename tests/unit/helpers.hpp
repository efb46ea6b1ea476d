#pragma once
// Small configurations shared by the unit tests.
#include "jamrheo/core/state.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/physics/packing.hpp"

namespace jamrheo::test {

/// A random, strongly overlapping configuration in a sheared box, with random velocities and spins.
inline State random_sheared_state(std::size_t n, double phi, std::uint64_t seed, double gamma, double gamma_dot = 0.0) {
  State s = physics::random_bidisperse(n, phi, seed);
  s.box.set_gamma(gamma);
  s.box.set_gamma_dot(gamma_dot);
  physics::Rng rng(seed + 1000);
  for (std::size_t i = 0; i < n; ++i) {
    s.vel[i] = Vec2(rng.uniform() - 0.5, rng.uniform() - 0.5);
    s.omega[i] = rng.uniform() - 0.5;
  }
  return s;
}

/// A packing prepared at pressure p (prepare's defaults otherwise).
inline State prepared(std::size_t n, double p, std::uint64_t seed, double alpha = 2.0) {
  minimize::PrepareOptions o;
  o.N = n;
  o.pressure = p;
  o.seed = seed;
  o.alpha = alpha;
  return minimize::prepare_packing(o).state;
}

}  // namespace jamrheo::test
