// Opt-in validation (ctest -L validation): G0 from the Hessian against a strain step with
// re-minimisation and against a dense pseudo-inverse of the full Hessian, on packings whose
// rattlers touch their neighbours, N = 64 ... 1024. Prints the table of the README.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>

#include "../unit/touched_packings.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/minimize/strain_step.hpp"
#include "jamrheo/physics/modulus.hpp"

using namespace jamrheo;

TEST_CASE("G0 on packings with touching rattlers, N = 64 ... 1024: Hessian = step = dense pseudo-inverse") {
  fmt::print("{:>5} {:>6} {:>5} {:>9} {:>9} {:>18} {:>10} {:>10} {:>10} {:>10}\n", "N", "p", "alpha", "rattlers",
             "touching", "G0 Hessian", "step", "dense pinv", "freed", "pinned");
  for (const double alpha : {2.0, 2.5}) {
    for (const std::size_t n : {64, 128, 256, 512, 1024}) {
      minimize::PrepareOptions o;
      o.N = n;
      o.pressure = 1e-3;
      o.alpha = alpha;
      o.seed = 7;
      const auto prepared = minimize::prepare_packing(o);
      State s = prepared.state;
      const auto [one, two] = test::touch_rattlers(s, 1e-13);
      const physics::PowerLawContact law{alpha, 1.0};
      const auto h = physics::shear_modulus_hessian(s, law);
      // The smallest step that stands above the round-off of the stress difference and makes
      // or breaks no backbone contact.
      minimize::StepModulus st;
      for (double dg : {1e-8, 3e-9, 1e-9}) {
        st = minimize::shear_modulus_step(s, law, dg);
        if (!st.contacts_changed) break;
      }
      const double pinv = test::dense_pseudo_inverse_G0(s, law);
      fmt::print("{:>5} {:>6.0e} {:>5} {:>9} {:>4}+{:<4} {:>18.12e} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e}{}\n", n,
                 o.pressure, alpha, h.n_rattlers, one, two, h.G0, std::abs(st.G0 - h.G0) / h.G0,
                 std::abs(pinv - h.G0) / h.G0, std::abs(prepared.modulus.G0 - h.G0) / h.G0,
                 (test::rattlers_pinned_G0(s, law) - h.G0) / h.G0,
                 st.contacts_changed ? "  (step changed a contact)" : "");
      CHECK(std::abs(pinv - h.G0) <= 1e-8 * h.G0);
      CHECK(std::abs(prepared.modulus.G0 - h.G0) <= 1e-10 * h.G0);
      if (!st.contacts_changed) CHECK(std::abs(st.G0 - h.G0) <= 1e-5 * h.G0);
    }
  }
}
