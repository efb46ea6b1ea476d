#include <doctest/doctest.h>

#include <stdexcept>

#include "jamrheo/integrate/contact_set.hpp"

using namespace jamrheo;
using integrate::ContactSet;
using integrate::ReferencePair;

namespace {
ReferencePair pair(int i, int j, int n = 0) { return {i, j, n, Vec2(1.0, 0.0)}; }
Vec2Array zeros(std::size_t n) { return Vec2Array(n, Vec2::Zero()); }
}  // namespace

TEST_CASE("a contact set keeps the state of persisting pairs across a rebuild") {
  ContactSet c;
  c.replace(
      {pair(0, 1), pair(0, 2), pair(1, 2)}, [](const ReferencePair& p) { return p.j == 2; }, zeros(3));
  REQUIRE(c.size() == 3);
  CHECK(c.modes() == std::vector<std::uint8_t>{0, 1, 1});
  CHECK(c.builds() == 1);
  c.set_mode(0, true);
  c.set_sliding(2);
  const auto v = c.version();
  // (0, 1) persists in mode in, (0, 2) is gone, (1, 2) persists retired, (1, 3) is new, and (2, 3)
  // is the same disks through another image: new.
  c.replace(
      {pair(0, 1), pair(1, 2), pair(1, 3), pair(2, 3, 1)}, [](const ReferencePair&) { return false; }, zeros(4));
  CHECK(c.modes() == std::vector<std::uint8_t>{1, 1, 0, 0});
  CHECK(c.sliding_flags() == std::vector<std::uint8_t>{0, 1, 0, 0});
  CHECK(c.builds() == 2);
  CHECK(c.version() > v);
  c.replace(
      {pair(2, 3, 0)}, [](const ReferencePair&) { return true; }, zeros(4));
  CHECK(c.modes() == std::vector<std::uint8_t>{1});
}

TEST_CASE("a contact set's root functions, directions and syncs follow its modes") {
  ContactSet c(0.25);
  c.replace(
      {pair(0, 1), pair(0, 2)}, [](const ReferencePair& p) { return p.j == 1; }, zeros(3));
  // In contact the root is delta + eta, out of it delta - eta; a sliding pair has none (1).
  CHECK(c.switching(0, 0.1) == doctest::Approx(0.35));
  CHECK(c.switching(1, 0.1) == doctest::Approx(-0.15));
  CHECK(c.root_directions() == std::vector<int>{-1, 1});
  c.set_sliding(1);
  CHECK(c.switching(1, 0.1) == 1.0);
  c.reinstate(1, true);
  CHECK_FALSE(c.sliding(1));
  CHECK(c.in(1));
  auto v = c.version();
  CHECK(c.sync([](std::size_t) { return true; }) == 0);
  CHECK(c.version() == v);  // nothing changed, the pattern stands
  CHECK(c.sync([](std::size_t k) { return k == 1; }) == 1);
  CHECK(c.modes() == std::vector<std::uint8_t>{0, 1});
  CHECK(c.version() > v);
  v = c.version();
  CHECK_THROWS_AS(c.restore({pair(0, 1)}, {1, 0}, {0}, zeros(3)), std::invalid_argument);
  c.restore({pair(0, 1)}, {1}, {1}, zeros(3));
  CHECK(c.sliding(0));
  CHECK(c.builds() == 1);  // a checkpoint's pairs are not a build
  CHECK(c.version() > v);
}
