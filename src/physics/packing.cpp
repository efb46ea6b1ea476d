#include "jamrheo/physics/packing.hpp"

#include <cmath>

namespace jamrheo {

double State::packing_fraction() const {
  double a = 0.0;
  for (double r : radius) a += kPi * r * r;
  return a / box.area();
}

void State::set_at_rest() {
  vel.assign(pos.size(), Vec2::Zero());
  omega.assign(pos.size(), 0.0);
}

}  // namespace jamrheo

namespace jamrheo::physics {

std::uint64_t Rng::next() {
  std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

State random_bidisperse(std::size_t n, double phi, std::uint64_t seed) {
  State s;
  s.radius.resize(n);
  double area = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    s.radius[i] = 0.5 * (i < n / 2 ? kSmallDiameter : kLargeDiameter);
    area += kPi * s.radius[i] * s.radius[i];
  }
  const double L = std::sqrt(area / phi);
  s.box = geometry::LeesEdwardsBox(L, L);
  Rng rng(seed);
  s.pos.resize(n);
  for (auto& r : s.pos) {
    const double x = rng.uniform() * L;
    r = Vec2(x, rng.uniform() * L);
  }
  s.set_at_rest();
  return s;
}

}  // namespace jamrheo::physics
