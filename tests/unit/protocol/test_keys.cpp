#include <doctest/doctest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/study.hpp"

using namespace jamrheo;
using protocol::OptionSpec;

namespace {

std::string study_error(const std::string& text) {
  return test::input_error_of([&] { protocol::parse_study(text, "s.toml"); });
}

}  // namespace

TEST_CASE("every key's default lies in its range, and its help names its type") {
  for (const auto& keys :
       {protocol::prepare_keys(), protocol::relax_keys(), protocol::startup_keys(), protocol::quasistatic_keys()}) {
    CAPTURE(keys.protocol());
    auto o = keys;
    for (const auto& s : keys.specs()) {
      CAPTURE(s.key);
      CHECK_FALSE(s.help.empty());
      CHECK_NOTHROW(o.set(s.key, s.default_value, "test"));
      CHECK_FALSE(protocol::type_label(s.type).empty());
      if (s.type == OptionSpec::Type::kReal || s.type == OptionSpec::Type::kInt) {
        CHECK_FALSE(protocol::interval_text(s).empty());
      } else {
        CHECK(protocol::interval_text(s).empty());
      }
    }
    CHECK(o.to_toml() == keys.to_toml());
  }
}

namespace {

/// The keys of `table` that none of the binders declares.
template <class... B>
std::vector<std::string> unbound(const protocol::Options& table, const B&... binders) {
  std::vector<std::string> out;
  for (const auto& s : table.specs()) {
    bool found = false;
    ((found = found || [&] {
       for (const auto& b : binders.bindings())
         if (b.spec.key == s.key) return true;
       return false;
     }()),
     ...);
    if (!found) out.push_back(s.key);
  }
  return out;
}

template <class L>
void check_loading_table(const protocol::RelaxOptions& expected) {
  const auto keys = L::keys();
  CAPTURE(keys.protocol());
  if (keys.protocol() == "oscillate")
    CHECK(unbound(keys, L::key_binder(), protocol::run_key_binder(), protocol::sweep_key_binder()).empty());
  else
    CHECK(unbound(keys, L::key_binder(), protocol::run_key_binder()).empty());
  const auto r = protocol::relax_from(keys, "test");
  // Every bound member of the loading and of the run, walked: the table's defaults are the structs'.
  CHECK(L::key_binder().differing(*r.loading.template as<L>(), L{}).empty());
  CHECK(protocol::run_key_binder().differing(r, expected).empty());
}

}  // namespace

TEST_CASE("the key tables resolve, at their defaults, to the library's default options") {
  // Every binding is walked: a key added to a struct's binder is checked with no test to edit.
  const protocol::RelaxOptions rd;
  check_loading_table<protocol::StepStrain>(rd);
  check_loading_table<protocol::LinearShear>(rd);
  check_loading_table<protocol::ShearReversal>(rd);
  // Oscillation and creep treat the packing as an exact equilibrium by default (their long times).
  auto equilibrium = rd;
  equilibrium.scene.subtract_residual_forces = true;
  check_loading_table<protocol::Oscillation>(equilibrium);
  check_loading_table<protocol::Creep>(equilibrium);
  CHECK(protocol::run_key_binder().differing(rd, equilibrium) == std::vector<std::string>{"subtract_residual_forces"});

  const auto p = protocol::prepare_from(protocol::prepare_keys());
  CHECK(unbound(protocol::prepare_keys(), protocol::prepare_key_binder()).empty());
  CHECK(protocol::prepare_key_binder().differing(p, minimize::PrepareOptions{}).empty());
  const auto q = protocol::quasistatic_from(protocol::quasistatic_keys(), "test");
  CHECK(unbound(protocol::quasistatic_keys(), protocol::quasistatic_key_binder()).empty());
  CHECK(protocol::quasistatic_key_binder().differing(q, protocol::QuasistaticOptions{}).empty());
  const auto sw = protocol::oscillation_sweep_from(protocol::oscillate_keys(), "test");
  const protocol::OscillationSweep swd;
  CHECK(protocol::sweep_key_binder().differing(sw, swd).empty());
  // The walk sees a member that differs.
  auto moved = rd;
  moved.max_steps = 7;
  moved.scene.skin = 0.5;
  CHECK(protocol::run_key_binder().differing(moved, rd) == std::vector<std::string>{"skin", "max_steps"});
}

TEST_CASE("the protocol files of the defaults hold exactly the defaults") {
  for (const auto& keys :
       {protocol::prepare_keys(), protocol::relax_keys(), protocol::startup_keys(), protocol::quasistatic_keys()}) {
    const std::string path = std::string(JAMRHEO_SOURCE_DIR) + "/protocols/" + keys.protocol() + ".toml";
    CAPTURE(path);
    auto o = keys;
    o.load_text(test::read_text(path), path);
    CHECK(o.to_toml() == keys.to_toml());
  }
}

TEST_CASE("the study parser takes N, pressure, alpha and gamma_dot in their key tables' ranges") {
  const std::string head = "[study]\nname = \"t\"\npackings = 1\n";
  CHECK(study_error(head + "N = 64\npressure = 1e-3\n").empty());
  const auto p0 = study_error(head + "N = 64\npressure = 0.0\n");
  CHECK(p0.find("pressure") != std::string::npos);
  CHECK(p0.find(protocol::interval_text(protocol::prepare_keys().spec("pressure"))) != std::string::npos);
  CHECK(study_error(head + "N = 64\npressure = 1e-13\n").empty());  // what prepare accepts, the study does
  CHECK(study_error(head + "N = 1\npressure = 1e-3\n").find("N = 1") != std::string::npos);
  CHECK(study_error(head + "N = 64\npressure = 1e-3\nalpha = 11.0\n").find("alpha") != std::string::npos);
  CHECK(study_error(head + "N = 64\npressure = 1e-3\n[startup]\ngamma_dot = 2.0\n").find("gamma_dot") !=
        std::string::npos);
  auto prepare = protocol::prepare_keys();
  CHECK_THROWS_AS(prepare.set("pressure", "0", "test"), InputError);
  CHECK_NOTHROW(prepare.set("pressure", "1e-13", "test"));
}

TEST_CASE("cross-key checks name the keys and where they came from") {
  auto r = protocol::relax_keys();
  r.set("t_min", "10", "test");
  r.set("t_end", "5", "test");
  CHECK(test::input_error_of([&] {
          protocol::relax_from(r, "r.toml");
        }).find("r.toml: t_end = 5 must be larger than t_min = 10") != std::string::npos);
  auto s = protocol::startup_keys();
  s.set("gamma_min", "0.5", "test");
  s.set("gamma_max", "0.1", "test");
  CHECK(test::input_error_of([&] {
          protocol::relax_from(s, "s.toml");
        }).find("s.toml: gamma_max = 0.1 must be larger than gamma_min = 0.5") != std::string::npos);
  auto i = protocol::relax_keys();
  i.set("integrator", "rk4", "test");
  CHECK(test::input_error_of([&] {
          protocol::relax_from(i, "i.toml");
        }).find("(allowed: cvode, esdirk, verlet, modes)") != std::string::npos);
  auto q = protocol::quasistatic_keys();
  q.set("gamma_min", "0.1", "test");
  q.set("gamma_max", "0.01", "test");
  CHECK_THROWS_AS(protocol::quasistatic_from(q, "q.toml"), InputError);
  q.set("schedule", "geometric", "test");
  CHECK_THROWS_AS(protocol::quasistatic_from(q, "q.toml"), InputError);
}

TEST_CASE("--resume keeps the keys that define a run, and only those") {
  std::set<std::string> fixed;
  for (const auto& keys : {protocol::relax_keys(), protocol::startup_keys()})
    for (const auto& s : keys.specs())
      if (s.fixed_on_resume) fixed.insert(s.key);
  const std::set<std::string> defining{"gamma0",
                                       "t_min",
                                       "gamma_dot",
                                       "gamma_min",
                                       "samples_per_decade",
                                       "integrator",
                                       "spins",
                                       "kinetic_stress",
                                       "events",
                                       "dynamics",
                                       "skin",
                                       "subtract_residual_forces",
                                       "graze_band",
                                       "smooth_band",
                                       "max_pair_events",
                                       "reinstate_band",
                                       "hysteresis",
                                       "linear_solver",
                                       "frame_every"};
  CHECK(fixed == defining);
  const auto stored = protocol::relax_keys();
  auto longer = stored;
  longer.set("t_end", "1e7", "test");
  longer.set("rtol", "1e-10", "test");
  CHECK_NOTHROW(protocol::check_resume(stored, longer, "f.h5"));
  auto other = stored;
  other.set("spins", "false", "test");
  CHECK(test::input_error_of([&] {
          protocol::check_resume(stored, other, "f.h5");
        }).find("f.h5: --resume continues the stored run, whose spins = true defines it (given false)") !=
        std::string::npos);
}
