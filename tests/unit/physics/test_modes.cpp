#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "helpers.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modes.hpp"
#include "jamrheo/physics/rattlers.hpp"

using namespace jamrheo;

namespace {

/// The `k` non-trivial eigenvalues nearest zero, ascending.
std::vector<double> nearest_zero(std::vector<double> ev, std::size_t k) {
  ev.resize(k);
  std::sort(ev.begin(), ev.end());
  return ev;
}

/// The reference: the whole backbone Hessian (every non-rattler disk free, rattler contacts left
/// out), diagonalised densely; its two translations are the two eigenvalues nearest zero.
std::vector<double> dense_nontrivial(const State& s, const physics::PowerLawContact& law) {
  neighbor::VerletCache nl;
  nl.update(s);
  const auto net = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
  const auto dofs = physics::DofMap::make(net.rattler, false, false);
  const auto d = physics::enthalpy_derivatives(s, nl.list(), law, dofs, 0.0, true, &net.rattler);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(d.hessian), Eigen::EigenvaluesOnly);
  std::vector<double> ev(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  // The two translations: the eigenvalues smallest in magnitude, rounding-level (checked below).
  std::sort(ev.begin(), ev.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
  CHECK(std::abs(ev[0]) < 1e-10 * std::abs(ev.back()));
  CHECK(std::abs(ev[1]) < 1e-10 * std::abs(ev.back()));
  ev.erase(ev.begin(), ev.begin() + 2);
  return ev;  // by magnitude, nearest zero first
}

}  // namespace

TEST_CASE("the soft modes are the backbone Hessian's lowest non-trivial eigenvalues, translations removed") {
  const physics::PowerLawContact law{2.0, 1.0};
  // N = 64: the dense path; N = 256 (about 480 unknowns): Lanczos on A^-1 M.
  for (const std::size_t n : {std::size_t{64}, std::size_t{256}}) {
    INFO("N = " << n);
    const State s = test::prepared(n, 1e-3, 11);
    const auto all = dense_nontrivial(s, law);
    const auto ref = nearest_zero(all, 6);
    const auto m = physics::soft_modes(s, law, 6);
    REQUIRE(m.eigenvalues.size() == 6);
    for (std::size_t k = 0; k < 6; ++k) CHECK(m.eigenvalues[k] == doctest::Approx(ref[k]).epsilon(1e-8));
    CHECK(m.eigenvalues.front() > 0.0);  // a prepared packing is a stable minimum
    CHECK(2 * m.backbone == all.size() + 2);
  }
  // Hertzian contacts, and a state that is no minimum (random positions, overlapping): negative
  // eigenvalues nearest zero are found as well, on both paths.
  const physics::PowerLawContact hertz{2.5, 1.0};
  const State h = test::prepared(256, 1e-3, 5, 2.5);
  const auto mh = physics::soft_modes(h, hertz, 4);
  const auto rh = nearest_zero(dense_nontrivial(h, hertz), 4);
  for (std::size_t k = 0; k < 4; ++k) CHECK(mh.eigenvalues[k] == doctest::Approx(rh[k]).epsilon(1e-8));
  for (const std::size_t n : {std::size_t{40}, std::size_t{300}}) {
    INFO("random positions, overlapping, no minimum: N = " << n);
    const State r = test::random_sheared_state(n, 0.9, 3, 0.0);
    const auto all = dense_nontrivial(r, law);
    const auto ref = nearest_zero(all, 5);
    const auto m = physics::soft_modes(r, law, 5);
    REQUIRE(m.eigenvalues.size() == 5);
    const double scale = std::abs(*std::max_element(all.begin(), all.end(), [](double a, double b) {
      return std::abs(a) < std::abs(b);
    }));
    for (std::size_t k = 0; k < 5; ++k) CHECK(std::abs(m.eigenvalues[k] - ref[k]) <= 1e-8 * scale);
    CHECK(*std::min_element(all.begin(), all.end()) < -1e-3 * scale);  // it has unstable directions
  }
  CHECK(physics::soft_modes(test::prepared(64, 1e-3, 11), law, 0).eigenvalues.empty());
}
