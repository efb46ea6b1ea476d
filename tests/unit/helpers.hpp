#pragma once
// Small configurations and helpers shared by the unit tests.
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "jamrheo/core/error.hpp"
#include "jamrheo/geometry/state.hpp"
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

/// The small packing many tests share: N = 16, p = 1e-2, seed 3 (prepared once).
inline const State& packing16() {
  static const State s = prepared(16, 1e-2, 3);
  return s;
}

/// The message of the InputError that f throws ("" if it throws none).
inline std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

inline void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
inline std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace jamrheo::test
