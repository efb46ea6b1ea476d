#include <doctest/doctest.h>

#include <cmath>

#include "../helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/minimize/strain_step.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"

using namespace jamrheo;

namespace {
struct Checked {
  minimize::PrepareResult r;
  double p, sigma_xy, max_force, mean_force;
};
Checked prepare_and_check(std::size_t n, double pressure, double alpha, std::uint64_t seed) {
  minimize::PrepareOptions o;
  o.N = n;
  o.pressure = pressure;
  o.alpha = alpha;
  o.seed = seed;
  Checked c{minimize::prepare_packing(o), 0, 0, 0, 0};
  // Independent check of the result with the plain force code.
  neighbor::VerletCache nl;
  nl.update(c.r.state);
  const auto f = physics::compute_forces(c.r.state, nl.list(), {alpha, 1.0});
  const Mat2 sigma = f.stress(c.r.state.box.area());
  c.p = physics::pressure(sigma);
  c.sigma_xy = sigma(0, 1);
  c.max_force = f.max_force;
  c.mean_force = f.mean_contact_force;
  return c;
}
}  // namespace

TEST_CASE("prepared packings meet the pressure, shear-stress and residual-force targets") {
  struct Case {
    std::size_t n;
    double p, alpha;
  };
  for (const Case cs : {Case{64, 1e-2, 2.0}, Case{128, 1e-3, 2.0}, Case{64, 1e-3, 2.5}, Case{32, 1e-4, 2.0},
                        Case{16, 1e-3, 2.0}, Case{64, 1e-1, 2.0}, Case{32, 1e-6, 2.0}, Case{32, 1e-5, 2.5}}) {
    CAPTURE(cs.n);
    CAPTURE(cs.p);
    CAPTURE(cs.alpha);
    const auto c = prepare_and_check(cs.n, cs.p, cs.alpha, 3);
    CHECK(std::abs(c.p - cs.p) <= 1e-6 * cs.p);
    CHECK(std::abs(c.sigma_xy) <= 1e-9 * cs.p);
    // The floor of double precision with absolute coordinates: a few 1e-15.
    CHECK(c.max_force < 2e-14);
    CHECK(c.r.modulus.G0 > 0.0);
    CHECK(c.r.modulus.G0 < c.r.modulus.G_affine);
  }
}

TEST_CASE("preparation is deterministic: same seed, same packing to the last bit") {
  const auto a = prepare_and_check(48, 1e-2, 2.0, 11), b = prepare_and_check(48, 1e-2, 2.0, 11);
  REQUIRE(a.r.state.size() == b.r.state.size());
  bool same = a.r.state.box.Lx() == b.r.state.box.Lx() && a.r.state.box.gamma() == b.r.state.box.gamma();
  for (std::size_t i = 0; i < a.r.state.size(); ++i) same = same && a.r.state.pos[i] == b.r.state.pos[i];
  CHECK(same);
  const auto c = prepare_and_check(48, 1e-2, 2.0, 12);
  CHECK(c.r.state.pos[0] != a.r.state.pos[0]);
}

TEST_CASE("G0 by strain step and re-minimisation equals G0 from the Hessian") {
  struct Case {
    std::size_t n;
    double p, alpha;
    std::uint64_t seed;
  };
  int compared = 0;
  for (const Case cs :
       {Case{64, 1e-2, 2.0, 1}, Case{128, 1e-3, 2.0, 2}, Case{64, 1e-3, 2.5, 4}, Case{64, 1e-4, 2.0, 5}}) {
    CAPTURE(cs.n);
    CAPTURE(cs.p);
    const auto c = prepare_and_check(cs.n, cs.p, cs.alpha, cs.seed);
    const physics::PowerLawContact law{cs.alpha, 1.0};
    const auto st = minimize::shear_modulus_step(c.r.state, law, 1e-8);
    REQUIRE(st.converged);
    if (st.contacts_changed) continue;
    ++compared;
    CHECK(std::abs(st.G0 - c.r.modulus.G0) <= 1e-6 * c.r.modulus.G0);
  }
  CHECK(compared >= 3);
}

TEST_CASE("a pressure the minimiser cannot reach within its budget is a clear error") {
  minimize::PrepareOptions o;
  o.N = 64;
  o.pressure = 1e-6;
  o.max_fire_iterations = 100;
  CHECK_THROWS_AS(minimize::prepare_packing(o), ConvergenceError);
}

TEST_CASE("the reported FIRE iterations are all the budget a preparation needs, annealing included") {
  minimize::PrepareOptions o;
  o.N = 32;
  o.pressure = 1e-5;  // three annealing stages before the target
  o.seed = 8;
  const auto r = minimize::prepare_packing(o);
  o.max_fire_iterations = r.fire_iterations;
  CHECK(minimize::prepare_packing(o).fire_iterations == r.fire_iterations);
  o.max_fire_iterations = r.fire_iterations - 1;
  CHECK_THROWS_AS(minimize::prepare_packing(o), ConvergenceError);
}

TEST_CASE(
    "the linear-response shear step misses the re-minimised state at second order in the strain, the affine at first") {
  minimize::PrepareOptions o;
  o.N = 128;
  o.pressure = 1e-2;
  o.seed = 5;
  const State s = minimize::prepare_packing(o).state;
  const physics::PowerLawContact law{2.0, 1.0};
  neighbor::VerletCache nl0;
  nl0.update(s);
  const auto net = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl0.list()));
  // Largest distance over the backbone: rattlers are held by Newton and only pushed off.
  auto distance = [&](const State& a, const State& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!net.rattler[i]) d = std::max(d, a.box.separation(a.pos[i], b.pos[i]).dr.norm());
    return d;
  };
  std::vector<double> miss_linear, miss_affine;
  for (const double dg : {1e-6, 1e-7}) {
    State predicted = s, affine = s;
    neighbor::VerletCache nl;
    CHECK(minimize::linear_response_shear(predicted, nl, law, dg));
    minimize::affine_shear(affine, dg);
    CHECK(predicted.box.gamma() == affine.box.gamma());
    State minimum = predicted;
    const auto r = minimize::reminimise(minimum, nl, law);
    REQUIRE(r.converged);
    nl.update(minimum);
    const auto after = physics::analyze_contacts(s.size(), physics::contact_pairs(minimum, nl.list()));
    REQUIRE(after.z == doctest::Approx(net.z));  // no contact change: the response is smooth
    miss_linear.push_back(distance(predicted, minimum));
    miss_affine.push_back(distance(affine, minimum));
    MESSAGE("dgamma = " << dg << ": linear response misses by " << miss_linear.back() << ", affine by "
                        << miss_affine.back());
  }
  CHECK(miss_affine[0] / miss_affine[1] == doctest::Approx(10.0).epsilon(0.2));
  CHECK(miss_linear[0] / miss_linear[1] > 50.0);
  CHECK(miss_linear[1] < 1e-3 * miss_affine[1]);
}

TEST_CASE("the linear-response shear step of a packing without a backbone is the affine step") {
  State s = test::random_sheared_state(32, 0.3, 3, 0.0);  // dilute: no disk carries load
  neighbor::VerletCache nl;
  State affine = s;
  minimize::affine_shear(affine, 1e-3);
  CHECK_FALSE(minimize::linear_response_shear(s, nl, {2.0, 1.0}, 1e-3));
  for (std::size_t i = 0; i < s.size(); ++i) CHECK(s.pos[i] == affine.pos[i]);
}
