#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "helpers.hpp"
#include "jamrheo/io/study_folder.hpp"
#include "jamrheo/protocol/study.hpp"
#include "jamrheo/runner/cost_model.hpp"

using namespace jamrheo;
namespace fs = std::filesystem;

namespace {

const char* kStudy = R"(
[study]
name = "cost"
seed = 3
packings = 4
protocols = ["relax", "quasistatic"]
N = [64, 256]
pressure = [1e-2, 1e-4]
[[conditions]]
N = 1024
pressure = 1e-3
packings = 2
protocols = ["startup", "quasistatic"]
[startup]
gamma_dot = [1e-5, 1e-7]
gamma_max = 0.02
[quasistatic]
schedule = "log"
steps = 50
)";

/// A planted cost: seconds = k N^1.3 p^-0.4 gamma_dot^-0.5 x work, k per protocol.
double planted(const runner::CostRun& r) {
  const double k = r.task == "prepare" ? 1e-3 : r.task == "relax" ? 2e-3 : r.task == "quasistatic" ? 1e-4 : 1e-6;
  return k * std::pow(r.N, 1.3) * std::pow(r.pressure, -0.4) * (r.task == "startup" ? std::pow(r.rate, -0.5) : 1.0) *
         r.work;
}

}  // namespace

TEST_CASE("a sample's planned runs carry their protocol's work: strains, the final strain of a start-up, else 1") {
  const auto st = protocol::parse_study(kStudy, "cost.toml");
  const auto o = protocol::sample_options(st, nullptr);
  const auto runs = runner::planned_runs(st, protocol::Sample{0, 0, 0}, o);
  REQUIRE(runs.size() == 3);
  CHECK(runs[0].key == "prepare");
  CHECK(runs[1].key == "relax");
  CHECK(runs[1].work == 1.0);
  CHECK(runs[2].key == "quasistatic");
  CHECK(runs[2].work == 50.0);
  const auto su = runner::planned_runs(st, protocol::Sample{4, 1, 0}, o);
  REQUIRE(su.size() == 4);
  CHECK(su[1].key == "startup_g1e-05");
  CHECK(su[1].task == "startup");
  CHECK(su[1].rate == 1e-5);
  CHECK(su[1].work == 0.02);
  CHECK(su[2].key == "startup_g1e-07");
  CHECK(su[0].N == 1024.0);
}

TEST_CASE("the cost model recovers a planted cost law and says where it extrapolates") {
  const auto st = protocol::parse_study(kStudy, "cost.toml");
  const auto o = protocol::sample_options(st, nullptr);
  std::vector<runner::CostRun> measured;
  for (const auto& smp : protocol::study_samples(st))
    for (auto r : runner::planned_runs(st, smp, o)) {
      r.seconds = planted(r);
      measured.push_back(r);
    }
  const runner::CostModel m(measured);
  REQUIRE(m.fits().count("quasistatic") == 1);
  const auto& q = m.fits().at("quasistatic");
  // The weak priors pull a little (a few 1e-3) where the runs span a factor 16 in N.
  CHECK(q.a == doctest::Approx(1.3).epsilon(1e-2));
  CHECK(q.b == doctest::Approx(-0.4).epsilon(1e-2));
  CHECK(q.scatter < 1e-2);
  // Relaxation ran at N = 64 and 256 only; start-up at one N and pressure: there the priors hold
  // (N^1, p^0) and the rates set r.
  const auto& s = m.fits().at("startup");
  CHECK(s.r == doctest::Approx(-0.5).epsilon(1e-2));
  CHECK(s.a == doctest::Approx(1.0).epsilon(1e-3));
  runner::CostRun probe = measured.back();
  bool ex = true;
  CHECK(m.predict(probe, &ex) == doctest::Approx(planted(probe)).epsilon(1e-2));
  CHECK_FALSE(ex);
  probe.N = 4096;
  CHECK(m.predict(probe, &ex) > 0.0);
  CHECK(ex);
  probe.task = "creep";
  CHECK(std::isnan(m.predict(probe)));
}

TEST_CASE("a study's cost estimate: measured samples stand for their condition, the model for the rest") {
  const fs::path dir = fs::temp_directory_path() / "jamrheo_cost_report";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto st = protocol::parse_study(kStudy, (dir / "cost.toml").string());
  const io::StudyFolder folder(dir.string());
  folder.adopt(st);
  const auto o = protocol::sample_options(st, nullptr);
  // Every sample of the first two conditions finished, with the planted times ...
  for (const auto& smp : protocol::study_samples(st)) {
    if (smp.condition > 1) continue;
    io::SampleMarker m;
    m.status = "done";
    for (const auto& r : runner::planned_runs(st, smp, o)) {
      m.protocol_seconds.emplace_back(r.key, planted(r));
      m.seconds += planted(r);
    }
    const std::string sd = folder.sample_dir(st, smp);
    fs::create_directories(sd);
    io::StudyFolder::write_marker(sd, st, smp, m);
  }
  const auto back = runner::measured_runs(dir.string());
  CHECK(back.size() == 8 * 3);
  const auto plan = folder.plan(st, true);
  const auto text = runner::cost_report(st, plan, dir.string(), {}, 2);
  CHECK(text.find("(this study) (24 runs)") != std::string::npos);
  CHECK(text.find("| N64_p1.000e-02_a2 | 4 | 4 |") != std::string::npos);
  CHECK(text.find("finished") != std::string::npos);
  // ... and the rest lacks a start-up run to calibrate on: said, not counted as zero.
  CHECK(text.find("not counted: startup") != std::string::npos);
  CHECK(text.find("total: more than ") != std::string::npos);
  CHECK(text.find("model, extrapolated") != std::string::npos);
  // The study's own folder given again to calibrate on is counted once.
  const auto twice = runner::cost_report(st, plan, dir.string(), {dir.string()}, 2);
  CHECK(twice.find("(24 runs);\n") != std::string::npos);
  CHECK(twice.find("(24 runs); ") == std::string::npos);
  CHECK_THROWS_AS(runner::measured_runs((dir / "nothing").string()), FileError);
  fs::remove_all(dir);
}
