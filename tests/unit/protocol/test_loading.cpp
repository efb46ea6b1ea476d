#include <doctest/doctest.h>
#include <fmt/format.h>

#include <map>
#include <set>
#include <string>

#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/loading.hpp"

using namespace jamrheo;
using protocol::Loading;

namespace {

// One non-default value of each loading, so that a field lost on the way shows.
std::vector<Loading> examples() {
  return {protocol::StepStrain{2e-5, 0.05, 3e4}, protocol::LinearShear{3e-7, 2e-6, 0.03},
          protocol::Oscillation{4e-6, 2e-3, 3, 128}, protocol::ShearReversal{2e-6, 3e-6, 0.02, -0.01, 3},
          protocol::Creep{-2e-7, 3.0, 0.02, 5e4}};
}

/// The attributes a run file holds for `l`: its own, and the imposed rate (written by the file for
/// every loading whose strain is imposed).
protocol::AttributeSource source_of(const Loading& l, std::map<std::string, double>& reals,
                                    std::map<std::string, std::int64_t>& ints) {
  for (const auto& a : l.attributes()) {
    if (const auto* v = std::get_if<double>(&a.value)) reals[a.name] = *v;
    if (const auto* v = std::get_if<std::int64_t>(&a.value)) ints[a.name] = *v;
  }
  if (!l.strain_is_unknown()) reals["gamma_dot"] = l.strain_rate();
  return {[&reals](const char* k) { return reals.at(k); }, [&ints](const char* k) { return ints.at(k); }};
}

}  // namespace

TEST_CASE("each loading's key table resolves, at its defaults, to the loading's own defaults") {
  const std::vector<Loading> defaults{protocol::StepStrain{}, protocol::LinearShear{}, protocol::Oscillation{},
                                      protocol::ShearReversal{}, protocol::Creep{}};
  std::set<std::string> names;
  for (const auto& d : defaults) {
    CAPTURE(d.protocol());
    const auto keys = d.keys();
    CHECK(keys.protocol() == d.protocol());
    CHECK(Loading::from_keys(keys, "test") == d);
    CHECK(protocol::relax_from(keys, "test").loading == d);
    CHECK(Loading::keys_of_schema(d.schema()).protocol() == d.protocol());
    names.insert(std::string(d.protocol()));
  }
  CHECK(names.size() == defaults.size());
  CHECK(Loading::schemas().size() == defaults.size());
  CHECK_THROWS_AS(static_cast<void>(Loading::from_keys(protocol::quasistatic_keys(), "test")), std::invalid_argument);
  CHECK_THROWS_AS(static_cast<void>(Loading::keys_of_schema("jamrheo/packing")), std::invalid_argument);
}

TEST_CASE("a loading set by its keys and read back from its run-file attributes is the same loading") {
  for (const auto& l : examples()) {
    CAPTURE(l.protocol());
    // Through the key table, as a protocol file sets it.
    auto keys = l.keys();
    std::map<std::string, double> reals;
    std::map<std::string, std::int64_t> ints;
    const auto src = source_of(l, reals, ints);
    for (const auto& [k, v] : reals)
      if (keys.has(k) && k != "gamma_dot") keys.set(k, fmt::format("{}", v), "test");
    for (const auto& [k, v] : ints)
      if (keys.has(k)) keys.set(k, fmt::format("{}", v), "test");
    if (keys.has("gamma_dot")) keys.set("gamma_dot", fmt::format("{}", reals.at("gamma_dot")), "test");
    CHECK(Loading::from_keys(keys, "test") == l);
    // Through the attributes, as a run file stores it.
    CHECK(Loading::from_attributes(l.schema(), src) == l);
  }
}

TEST_CASE("the loadings' strain paths, output grids and scales") {
  for (const auto& l : examples()) {
    CAPTURE(l.protocol());
    const auto t = l.output_times(10);
    REQUIRE(t.size() > 2);
    for (std::size_t k = 1; k < t.size(); ++k) CHECK(t[k] > t[k - 1]);
    CHECK(t.back() == doctest::Approx(l.last_output_time()).epsilon(1e-12));
    // A grid starts at 0 where the loading is imposed at once, at its first output otherwise.
    CHECK((t.front() == 0.0 || t.front() == doctest::Approx(l.first_output_time()).epsilon(1e-12)));
    CHECK(l.strain_scale(0.1) > 0.0);
    if (l.strain_is_unknown()) {
      CHECK_THROWS_AS(static_cast<void>(l.strain_at(1.0)), std::logic_error);
      CHECK(l.initial_strain() == 0.0);
      continue;
    }
    // The path's rate is the derivative of its strain, leg by leg (central difference inside a leg).
    std::vector<double> cuts = l.turns();
    cuts.push_back(l.last_output_time());
    double from = 0.0;
    for (double to : cuts) {
      const double tm = 0.5 * (from + to), h = 1e-4 * (to - from);
      const double fd = (l.strain_at(tm + h) - l.strain_at(tm - h)) / (2 * h);
      CHECK(l.path(tm).rate_at(tm) == doctest::Approx(fd).epsilon(1e-6).scale(1e-12));
      from = to;
    }
    // Continuous across a turn.
    for (double b : l.turns())
      CHECK(l.strain_at(b * (1 - 1e-13)) == doctest::Approx(l.strain_at(b)).epsilon(1e-9));
  }
  // The step strain is held; the reversal ends where it says; the oscillation's grid is its cycles'.
  const protocol::ShearReversal rv{2e-6, 3e-6, 0.02, -0.01, 3};
  const Loading r = rv;
  REQUIRE(r.turns().size() == 2);
  CHECK(r.strain_at(r.turns()[0]) == doctest::Approx(0.02).epsilon(1e-12));
  CHECK(r.strain_at(r.turns()[1]) == doctest::Approx(-0.01).epsilon(1e-12));
  CHECK(r.strain_at(r.last_output_time()) == doctest::Approx(0.02).epsilon(1e-12));
  const Loading step = protocol::StepStrain{2e-5, 0.05, 3e4};
  CHECK(step.strain_held());
  CHECK(step.strain_at(0.0) == 2e-5);
  CHECK(step.strain_at(1e4) == 2e-5);
  const protocol::Oscillation os{4e-6, 2e-3, 3, 128};
  CHECK(Loading(os).output_times(20).size() == 3 * 128 + 1);
}

TEST_CASE("each loading's G_r normalisation") {
  CHECK(Loading(protocol::StepStrain{1e-3, 0.01, 1.0}).modulus(2e-4, 1e-3) == doctest::Approx(0.2));
  CHECK(Loading(protocol::LinearShear{}).modulus(2e-4, 0.0) == 0.0);  // at rest, before any strain
  CHECK(Loading(protocol::Oscillation{1e-3, 1e-2, 1, 64}).modulus(2e-4, -5e-4) == doctest::Approx(0.2));
  CHECK(Loading(protocol::ShearReversal{1e-6, 1e-6, 4e-3, 0.0, 2}).modulus(2e-4, 1e-3) == doctest::Approx(0.05));
  CHECK(Loading(protocol::Creep{}).modulus(2e-4, -1e-3) == doctest::Approx(-0.2));
}
