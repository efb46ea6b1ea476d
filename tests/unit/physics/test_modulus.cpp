#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/minimize/strain_step.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/rattlers.hpp"
#include "touched_packings.hpp"

using namespace jamrheo;

TEST_CASE("G0 from the Hessian is right on packings whose rattlers touch their neighbours") {
  struct Case {
    std::size_t n;
    double p, alpha;
    std::uint64_t seed;
  };
  int touched_total = 0, compared_step = 0;
  for (const Case cs :
       {Case{64, 1e-3, 2.0, 5}, Case{128, 1e-3, 2.0, 2}, Case{128, 1e-4, 2.0, 3}, Case{96, 1e-3, 2.5, 4}}) {
    CAPTURE(cs.n);
    CAPTURE(cs.p);
    CAPTURE(cs.alpha);
    minimize::PrepareOptions o;
    o.N = cs.n;
    o.pressure = cs.p;
    o.alpha = cs.alpha;
    o.seed = cs.seed;
    const auto prepared = minimize::prepare_packing(o);
    const physics::PowerLawContact law{cs.alpha, 1.0};
    State s = prepared.state;
    neighbor::VerletCache nl;
    nl.update(s);
    const auto contacts_before = physics::contact_pairs(s, nl.list()).size();
    const auto [one, two] = test::touch_rattlers(s, 1e-13);
    nl.update(s);
    const auto contacts_after = physics::contact_pairs(s, nl.list()).size();
    const auto net = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
    double worst_rattler_overlap = 0.0;
    physics::for_each_contact(s, nl.list(), [&](const physics::Contact& c) {
      if (net.rattler[static_cast<std::size_t>(c.i)] || net.rattler[static_cast<std::size_t>(c.j)])
        worst_rattler_overlap = std::max(worst_rattler_overlap, c.delta);
    });
    CHECK(worst_rattler_overlap < 2e-13);  // touching, at vanishing force
    CAPTURE(one);
    CAPTURE(two);
    touched_total += one + two;
    const auto h = physics::shear_modulus_hessian(s, law);
    REQUIRE(h.n_rattlers == prepared.modulus.n_rattlers);  // touching leaves the rattlers rattlers
    CHECK(h.rattler_contacts == contacts_after - contacts_before);
    CHECK(contacts_after - contacts_before >= static_cast<std::size_t>(one + two));
    // The backbone is untouched, so is its modulus.
    CHECK(std::abs(h.G0 - prepared.modulus.G0) <= 1e-10 * h.G0);
    // Against the full Hessian's pseudo-inverse, with every disk and every contact.
    CHECK(std::abs(h.G0 - test::dense_pseudo_inverse_G0(s, law)) <= 1e-8 * h.G0);
    // Against a strain step and re-minimisation from the touching packing.
    const auto st = minimize::shear_modulus_step(s, law, 1e-8);
    REQUIRE(st.converged);
    if (!st.contacts_changed) {
      ++compared_step;
      CHECK(std::abs(st.G0 - h.G0) <= 1e-6 * h.G0);
    }
    // Harmonic contacts are stiff at any overlap: pinning touching rattlers is then visibly wrong.
    if (cs.alpha == 2.0 && one + two > 0) CHECK(test::rattlers_pinned_G0(s, law) > (1.0 + 1e-3) * h.G0);
  }
  CHECK(touched_total >= 8);
  CHECK(compared_step >= 2);
}
