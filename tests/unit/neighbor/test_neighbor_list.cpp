#include <doctest/doctest.h>

#include <set>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"

using namespace jamrheo;

namespace {
std::set<std::pair<int, int>> brute_force(const State& s, double skin) {
  std::set<std::pair<int, int>> out;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double cut = s.radius[i] + s.radius[j] + skin;
      if (s.box.separation(s.pos[i], s.pos[j]).dr.norm() < cut) out.insert({int(i), int(j)});
    }
  return out;
}
std::set<std::pair<int, int>> as_set(const std::vector<neighbor::Pair>& v) {
  std::set<std::pair<int, int>> out;
  for (const auto& p : v) out.insert({p.i, p.j});
  return out;
}
}  // namespace

TEST_CASE("cell list finds exactly the pairs of the brute-force search, for any offset") {
  for (double gamma : {0.0, 0.13, 0.5, -0.49, 3.7}) {
    State s = test::random_sheared_state(600, 0.85, 11, gamma);
    neighbor::NeighborList nl;
    nl.build(s.box, s.pos, s.radius, 0.3);
    CHECK(nl.used_cells());
    CHECK(as_set(nl.pairs()) == brute_force(s, 0.3));
  }
}

TEST_CASE("small boxes fall back to all pairs; too small boxes are an error") {
  State s = test::random_sheared_state(16, 0.85, 2, 0.4);
  neighbor::NeighborList nl;
  nl.build(s.box, s.pos, s.radius, 0.3);
  CHECK_FALSE(nl.used_cells());
  CHECK(as_set(nl.pairs()) == brute_force(s, 0.3));
  State tiny = test::random_sheared_state(3, 0.85, 2, 0.0);
  CHECK_THROWS_AS(nl.build(tiny.box, tiny.pos, tiny.radius, 0.3), InputError);
}

TEST_CASE("the Verlet cache never misses a contact under motion, box shear and compression") {
  State s = test::random_sheared_state(300, 0.86, 5, 0.0);
  neighbor::VerletCache cache(0.3);
  physics::Rng rng(9);
  const std::vector<bool> none(s.size(), false);
  const auto dofs = physics::DofMap::make(none, true, true);
  for (int step = 0; step < 300; ++step) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(dofs.size);
    for (Index k = 0; k < dofs.eps; ++k) x[k] = 0.02 * (rng.uniform() - 0.5);
    x[dofs.eps] = 0.004 * (rng.uniform() - 0.5);
    x[dofs.shear] = 0.01 * rng.uniform();
    physics::apply_step(s, dofs, x);
    cache.update(s);
    const auto cached = as_set(physics::contact_pairs(s, cache.list()));
    std::set<std::pair<int, int>> truth;
    for (const auto& p : brute_force(s, 0.0)) truth.insert(p);
    REQUIRE(cached == truth);
  }
  CHECK(cache.builds() > 1);
  CHECK(cache.builds() < 300);
}
