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

TEST_CASE("the key tables resolve, at their defaults, to the library's default options") {
  const auto p = protocol::prepare_from(protocol::prepare_keys());
  const minimize::PrepareOptions pd;
  CHECK(p.N == pd.N);
  CHECK(p.pressure == pd.pressure);
  CHECK(p.alpha == pd.alpha);
  CHECK(p.seed == pd.seed);
  CHECK(p.phi_init == pd.phi_init);
  CHECK(p.fire_tol == pd.fire_tol);
  CHECK(p.pressure_tol == pd.pressure_tol);
  CHECK(p.shear_tol == pd.shear_tol);
  CHECK(p.max_fire_iterations == pd.max_fire_iterations);
  CHECK(p.skin == pd.skin);
  CHECK(p.anneal_from == pd.anneal_from);

  const protocol::RelaxOptions rd;
  auto same_integrator_and_scene = [&](const protocol::RelaxOptions& r) {
    CHECK(r.samples_per_decade == rd.samples_per_decade);
    CHECK(r.integrator == rd.integrator);
    CHECK(r.rtol == rd.rtol);
    CHECK(r.atol_scale == rd.atol_scale);
    CHECK(r.max_order == rd.max_order);
    CHECK(r.stability_limit_detection == rd.stability_limit_detection);
    CHECK(r.dt == rd.dt);
    CHECK(r.scene.spins == rd.scene.spins);
    CHECK(r.scene.kinetic_stress == rd.scene.kinetic_stress);
    CHECK(r.scene.events == rd.scene.events);
    CHECK(r.scene.linearised == rd.scene.linearised);
    CHECK(r.scene.skin == rd.scene.skin);
    CHECK(r.scene.subtract_residual_forces == rd.scene.subtract_residual_forces);
    CHECK(r.graze_band == rd.graze_band);
    CHECK(r.max_pair_events == rd.max_pair_events);
    CHECK(r.reinstate_band == rd.reinstate_band);
    CHECK(r.frame_every == rd.frame_every);
    CHECK(r.checkpoint_interval == rd.checkpoint_interval);
    CHECK(r.max_steps == rd.max_steps);
  };
  const auto r = protocol::relax_from(protocol::relax_keys(), "test");
  same_integrator_and_scene(r);
  CHECK(r.loading == protocol::Loading{protocol::StepStrain{}});
  CHECK(r.stop_when_relaxed == rd.stop_when_relaxed);
  CHECK(r.relaxed_tol == rd.relaxed_tol);

  const auto su = protocol::relax_from(protocol::startup_keys(), "test");
  same_integrator_and_scene(su);
  CHECK(su.loading == protocol::Loading{protocol::LinearShear{}});

  const auto q = protocol::quasistatic_from(protocol::quasistatic_keys(), "test");
  const protocol::QuasistaticOptions qd;
  CHECK(q.schedule == qd.schedule);
  CHECK(q.gamma_step == qd.gamma_step);
  CHECK(q.gamma_min == qd.gamma_min);
  CHECK(q.gamma_max == qd.gamma_max);
  CHECK(q.steps == qd.steps);
  CHECK(q.fire_tol == qd.fire_tol);
  CHECK(q.max_fire_iterations == qd.max_fire_iterations);
  CHECK(q.plastic_tol == qd.plastic_tol);
  CHECK(q.frame_every == qd.frame_every);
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
                                       "max_pair_events",
                                       "reinstate_band",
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
