#include "jamrheo/physics/packing.hpp"

#include <algorithm>
#include <cmath>

#include "jamrheo/neighbor/neighbor_list.hpp"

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

namespace jamrheo::physics {

std::optional<CoincidentPair> find_coincident_pair(const State& s) {
  neighbor::NeighborList nl;
  nl.build(s.box, s.pos, s.radius, 0.0);
  std::optional<CoincidentPair> first;
  for (const auto& p : nl.pairs()) {
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const double r = s.box.separation(s.pos[i], s.pos[j]).dr.norm();
    if (!(r >= kMinCentreSeparation * (s.radius[i] + s.radius[j]))) {
      const CoincidentPair c{std::min(i, j), std::max(i, j), r};
      if (!first || c.i < first->i || (c.i == first->i && c.j < first->j)) first = c;
    }
  }
  return first;
}

}  // namespace jamrheo::physics
