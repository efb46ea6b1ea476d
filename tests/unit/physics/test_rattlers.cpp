#include <doctest/doctest.h>

#include "jamrheo/physics/rattlers.hpp"

using namespace jamrheo;

TEST_CASE("rattlers are removed recursively") {
  // 0-1-2-3 form a K4 (3 contacts each); 4 touches 0, 1, 5; 5 touches 4 only.
  // 5 is a rattler (1 contact); then 4 is left with 2 and is one too.
  const std::vector<neighbor::Pair> c = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}, {0, 4}, {1, 4}, {4, 5}};
  const auto net = physics::analyze_contacts(7, c);  // disk 6 has no contact
  CHECK(net.n_rattlers == 3);
  CHECK(net.rattler[4]);
  CHECK(net.rattler[5]);
  CHECK(net.rattler[6]);
  CHECK_FALSE(net.rattler[0]);
  CHECK(net.contacts_backbone == 6);
  CHECK(net.z == doctest::Approx(2.0 * 6 / 4));
  CHECK(net.delta_z == doctest::Approx(3.0 - 4.0));
}
