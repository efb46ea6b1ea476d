#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "helpers.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/relax.hpp"

using namespace jamrheo;

namespace {

protocol::RelaxRun creep(const State& s, const protocol::Creep& c, double alpha = 2.0,
                         const protocol::RelaxCallbacks& cb = {}) {
  protocol::RelaxRun run;
  run.options.loading = c;
  run.options.scene.subtract_residual_forces = true;
  run.options.samples_per_decade = 10;
  protocol::relax(s, alpha, run, cb);
  return run;
}

}  // namespace

TEST_CASE("creep below a tiny stress arrests at sigma / G0, whatever the box's inertia") {
  for (const double alpha : {2.0, 2.5}) {
    const State s = test::prepared(32, 1e-2, 4, alpha);
    for (const double inertia : {1.0, 0.01}) {
      CAPTURE(alpha);
      CAPTURE(inertia);
      const double sigma = 1e-10;
      const auto run = creep(s, {sigma, inertia, 0.01, 1e5}, alpha);
      REQUIRE(run.status == protocol::RunStatus::kFinished);
      REQUIRE(run.G0 > 0.0);
      const auto& first = run.samples.front();
      const auto& last = run.samples.back();
      CHECK(first.t == 0.0);
      CHECK(first.gamma == 0.0);
      // The strain of linear response: gamma = sigma / G0, G0 from the Hessian of the packing.
      CHECK(last.gamma * run.G0 / sigma == doctest::Approx(1.0).epsilon(1e-6));
      CHECK(std::abs(last.gamma_dot) < 1e-12 * last.gamma);
      // At rest in force balance the box's stress and Eq. 5's agree, and equal the imposed one.
      CHECK(last.box_stress == doctest::Approx(sigma).epsilon(1e-7));
      CHECK(last.sigma_xy - run.sigma_pre == doctest::Approx(sigma).epsilon(1e-4));
      CHECK(run.events.empty());
      // The strain rises from rest: it is positive from the first output on.
      CHECK(std::all_of(run.samples.begin() + 1, run.samples.end(), [](const auto& q) { return q.gamma > 0.0; }));
    }
  }
}

TEST_CASE("creep: below the yield stress the strain arrests, above it the packing flows") {
  const State s = test::prepared(32, 1e-2, 4);
  const double p = 1e-2;
  const auto below = creep(s, {0.01 * p, 1.0, 0.01, 1e4});
  const auto above = creep(s, {p, 1.0, 0.01, 200.0});
  REQUIRE(below.status == protocol::RunStatus::kFinished);
  REQUIRE(above.status == protocol::RunStatus::kFinished);
  const double lin_below = 0.01 * p / below.G0, lin_above = p / above.G0;
  // Arrest: the strain stays within a few per cent of linear response and no longer moves.
  const auto& end = below.samples.back();
  CHECK(end.gamma == doctest::Approx(lin_below).epsilon(0.05));
  CHECK(std::abs(end.gamma_dot) * end.t < 1e-6 * end.gamma);
  // Flow: the strain exceeds linear response many times over, still growing, and the contact
  // network has changed.
  const auto& last = above.samples.back();
  CHECK(last.gamma > 5.0 * lin_above);
  CHECK(last.gamma_dot > 1e-4);
  CHECK(last.n_make + last.n_break > static_cast<std::int64_t>(s.size()));
  CHECK(above.events.size() > 10);
}

TEST_CASE("a creep run interrupted, written, read back and resumed equals the uninterrupted run") {
  const State s = test::prepared(32, 1e-3, 5);
  const protocol::Creep c{1e-6, 1.0, 0.01, 1e4};
  const auto whole = creep(s, c);
  long steps = 0;
  protocol::RelaxCallbacks cb;
  cb.should_stop = [&] { return ++steps == 120; };
  auto part = creep(s, c, 2.0, cb);
  REQUIRE(part.status == protocol::RunStatus::kInterrupted);
  REQUIRE(part.samples.size() < whole.samples.size());
  const std::string path = "test_resume_creep.h5";
  io::write_relax(path, s, 2.0, part, {});
  auto back = io::read_relax(path);
  std::remove(path.c_str());
  CHECK(back.run.options.loading == part.options.loading);
  REQUIRE(back.run.y.size() == part.y.size());
  back.run.options = part.options;
  protocol::relax(back.packing, back.alpha, back.run);
  REQUIRE(back.run.samples.size() == whole.samples.size());
  double diff = 0.0;
  for (std::size_t k = 0; k < whole.samples.size(); ++k)
    diff = std::max(diff, std::abs(whole.samples[k].gamma - back.run.samples[k].gamma));
  CHECK(diff < 1e-6 * whole.samples.back().gamma);
  // The samples read back carry the strain rate and the box's stress.
  for (std::size_t k = 0; k < part.samples.size(); ++k) {
    CHECK(back.run.samples[k].gamma_dot == part.samples[k].gamma_dot);
    CHECK(back.run.samples[k].box_stress == part.samples[k].box_stress);
  }
}

TEST_CASE("creep keys: defaults from the options, and errors naming the key") {
  auto k = protocol::creep_keys();
  CHECK(k.get_bool("subtract_residual_forces"));
  const auto r = protocol::relax_from(k, "test");
  REQUIRE(r.loading.strain_is_unknown());
  CHECK(*r.loading.as<protocol::Creep>() == protocol::Creep{});
  CHECK(r.loading.keys().protocol() == "creep");
  CHECK(r.loading.strain_scale(0.1) == doctest::Approx(1e-6));
  CHECK_THROWS_AS(static_cast<void>(r.loading.strain_at(1.0)), std::logic_error);
  auto with = [](const char* key, const char* value) {
    auto o = protocol::creep_keys();
    return test::input_error_of([&] {
      o.set(key, value, "test");
      static_cast<void>(protocol::relax_from(o, "test"));
    });
  };
  CHECK(with("integrator", "verlet").find("integrator = 'verlet'") != std::string::npos);
  CHECK(with("integrator", "modes").find("stiff integrators") != std::string::npos);
  CHECK(with("sigma", "0").find("sigma = 0") != std::string::npos);
  CHECK(with("box_inertia", "0").find("box_inertia") != std::string::npos);
  CHECK(with("t_end", "0.001").find("t_end = 0.001 must be larger than t_min = 0.01") != std::string::npos);
}
