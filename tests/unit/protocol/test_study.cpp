#include <doctest/doctest.h>

#include <set>
#include <string>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/study.hpp"

using namespace jamrheo;
using protocol::parse_study;

namespace {
const char* kStudy = R"(
[study]
name = "t"
seed = 5
packings = 4
N = [64, 256]
pressure = [1e-2, 1e-4]
alpha = [2, 2.5]
protocols = ["quasistatic", "relax"]
[relax]
gamma0 = 1e-6
stop_when_relaxed = true
integrator = "cvode"
[startup]
gamma_dot = [1e-6, 1e-8]
gamma_max = 0.01
)";

std::string error_of(const std::string& text) {
  return test::input_error_of([&] { parse_study(text, "s.toml"); });
}
}  // namespace

TEST_CASE("a study lists every condition, its protocols in order, and its protocol keys as text") {
  const auto s = parse_study(kStudy, "s.toml");
  CHECK(s.conditions.size() == 8);
  CHECK(s.protocols == std::vector<std::string>{"relax", "quasistatic"});
  CHECK(s.gamma_dots == std::vector<double>{1e-6, 1e-8});
  REQUIRE(s.relax.size() == 3);
  auto value = [&](const std::string& k) {
    for (const auto& [key, v] : s.relax)
      if (key == k) return v;
    return std::string("(missing)");
  };
  CHECK(value("gamma0") == "1e-06");
  CHECK(value("stop_when_relaxed") == "true");
  CHECK(value("integrator") == "cvode");
  const auto all = protocol::study_samples(s);
  CHECK(all.size() == 32);
  // Round by round, the costliest first within a round: the larger N, then the lower pressure.
  CHECK(s.conditions[all.front().condition].N == 256);
  CHECK(s.conditions[all.front().condition].pressure == 1e-4);
  for (std::size_t k = 0; k < all.size(); ++k) CHECK(all[k].index == static_cast<std::int64_t>(k / 8));
  CHECK(s.conditions[all[7].condition].N == 64);
  CHECK(s.conditions[all[7].condition].pressure == 1e-2);
  CHECK(s.conditions[all[8].condition].N == 256);
}

TEST_CASE("[[conditions]] tables add their own products of N, pressure and alpha") {
  const auto s = parse_study(
      "[study]\npackings = 2\nN = [64, 128]\npressure = 1e-3\n[[conditions]]\nN = 256\npressure = [1e-2, 1e-3]\n"
      "alpha = 2.5\n",
      "s.toml");
  REQUIRE(s.conditions.size() == 4);
  CHECK(s.conditions[2].N == 256);
  CHECK(s.conditions[2].alpha == 2.5);
  CHECK(s.conditions[3].pressure == 1e-3);
  CHECK(protocol::study_samples(s).size() == 8);
}

TEST_CASE("a condition may set its own packings and protocols, and a protocol may run on a subset of packings") {
  const auto s = parse_study(
      "[study]\npackings = 6\nprotocols = [\"quasistatic\", \"relax\"]\nN = 64\npressure = [1e-2, 1e-3]\n"
      "[[conditions]]\nN = 256\npressure = 1e-4\npackings = 3\nprotocols = [\"startup\", \"relax\", \"quasistatic\"]\n"
      "[relax]\npackings = 4\ngamma0 = 1e-6\n[startup]\npackings = 2\ngamma_dot = 1e-6\n",
      "s.toml");
  REQUIRE(s.conditions.size() == 3);
  CHECK(protocol::condition_packings(s, 0) == 6);
  CHECK(protocol::condition_packings(s, 2) == 3);
  CHECK(s.relax.size() == 1);  // packings is the study's, not a relax key
  CHECK(s.protocol_packings.at("relax") == 4);
  CHECK(s.protocol_packings.at("startup") == 2);
  const auto all = protocol::study_samples(s);
  CHECK(all.size() == 15);
  using V = std::vector<std::string>;
  CHECK(protocol::sample_protocols(s, {0, 3, 0}) == V{"relax", "quasistatic"});
  CHECK(protocol::sample_protocols(s, {0, 4, 0}) == V{"quasistatic"});
  CHECK(protocol::sample_protocols(s, {2, 1, 0}) == V{"relax", "startup", "quasistatic"});
  CHECK(protocol::sample_protocols(s, {2, 2, 0}) == V{"relax", "quasistatic"});
  // The seeds of a condition do not depend on its packings.
  CHECK(all.front().seed == protocol::sample_seed(s.seed, s.conditions[2], 0));
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[[conditions]]\nN = 32\npressure = 1e-3\npackings = 0\n")
            .find("[conditions] packings = 0 is out of range") != std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[[conditions]]\nN = 32\npressure = 1e-3\nprotocols = [\"x\"]\n")
            .find("'x' is not a protocol of a study") != std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[quasistatic]\npackings = [1, 2]\n")
            .find("[quasistatic] packings must be one integer") != std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[[conditions]]\nN = 32\npressure = 1e-3\nseed = 1\n")
            .find("allowed: N, pressure, alpha, packings, protocols") != std::string::npos);
}

TEST_CASE("sample seeds depend on the study seed, the condition and the index only") {
  const auto s = parse_study(kStudy, "s.toml");
  std::set<std::uint64_t> seeds;
  for (const auto& smp : protocol::study_samples(s)) {
    seeds.insert(smp.seed);
    CHECK(smp.seed < (std::uint64_t{1} << 53));
    CHECK(smp.seed == protocol::sample_seed(5, s.conditions[smp.condition], smp.index));
  }
  CHECK(seeds.size() == 32);
  // Another condition list leaves the seeds of a shared condition as they were.
  std::string other = kStudy;
  other.replace(other.find("N = [64, 256]"), 13, "N = [256]");
  const auto s2 = parse_study(other, "s.toml");
  const protocol::Condition c{256, 1e-4, 2.5, 0, {}};
  CHECK(protocol::sample_seed(s2.seed, c, 3) == protocol::sample_seed(s.seed, c, 3));
  CHECK(protocol::sample_seed(6, c, 3) != protocol::sample_seed(5, c, 3));
  CHECK(protocol::retry_seed(17) != 17);
  CHECK(protocol::retry_seed(17) < (std::uint64_t{1} << 53));
}

TEST_CASE("a list of relaxation amplitudes gives one run per amplitude, the first the sample's relaxation") {
  const auto s =
      parse_study("[study]\nN = 64\npressure = 1e-3\n[relax]\ngamma0 = [1e-7, 1e-5]\nt_end = 100\n", "s.toml");
  CHECK(s.gamma0s == std::vector<double>{1e-7, 1e-5});
  const auto o = protocol::sample_options(s, nullptr);
  CHECK(o.relax.get_real("gamma0") == 1e-7);
  REQUIRE(o.relax_amplitudes.size() == 1);
  CHECK(o.relax_amplitudes[0].get_real("gamma0") == 1e-5);
  CHECK(o.relax_amplitudes[0].get_real("t_end") == 100);
  CHECK(protocol::relax_amplitude_file_name(1e-5) == "relax_g0_1e-05.h5");
  // One value stays the single relaxation.
  const auto one = parse_study("[study]\nN = 64\npressure = 1e-3\n[relax]\ngamma0 = 1e-5\n", "s.toml");
  CHECK(one.gamma0s.empty());
  CHECK(protocol::sample_options(one, nullptr).relax.get_real("gamma0") == 1e-5);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[relax]\ngamma0 = [1e-5, 1e-5]\n").find("listed twice") !=
        std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[relax]\ngamma0 = [1e-5, 2]\n")
            .find("[relax] gamma0 = 2 is out of range") != std::string::npos);
}

TEST_CASE("a [startup] key given as a list has one value per rate, in gamma_dot's order") {
  const auto s = parse_study(
      "[study]\nN = 64\npressure = 1e-3\n[startup]\ngamma_dot = [1e-6, 1e-9, 1e-10]\n"
      "gamma_max = [1e-2, 1e-3, 2e-3]\nrtol = 1e-7\n",
      "s.toml");
  const auto o = protocol::sample_options(s, nullptr);
  REQUIRE(o.startup.size() == 3);
  const std::vector<double> g_max{1e-2, 1e-3, 2e-3};
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(o.startup[k].get_real("gamma_dot") == s.gamma_dots[k]);
    CHECK(o.startup[k].get_real("gamma_max") == g_max[k]);
    CHECK(o.startup[k].get_real("rtol") == 1e-7);  // one value: every rate's
  }
  // Without gamma_dot the one default rate takes a one-entry list.
  const auto one = parse_study("[study]\nN = 64\npressure = 1e-3\n[startup]\ngamma_max = [3e-3]\n", "s.toml");
  REQUIRE(protocol::sample_options(one, nullptr).startup.size() == 1);
  CHECK(protocol::sample_options(one, nullptr).startup[0].get_real("gamma_max") == 3e-3);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[startup]\ngamma_dot = [1e-6, 1e-8]\ngamma_max = [1e-2]\n")
            .find("s.toml:6: [startup] gamma_max is a list of 1; give one value, or a list of 2, one per rate of "
                  "gamma_dot") != std::string::npos);
  const std::string range = test::input_error_of([] {
    protocol::sample_options(
        parse_study("[study]\nN = 64\npressure = 1e-3\n[startup]\ngamma_dot = [1e-6, 1e-8]\ngamma_max = [1e-2, 20]\n",
                    "s.toml"),
        nullptr);
  });
  CHECK(range.find("[startup] (the value for gamma_dot = 1e-08): gamma_max = '20' is out of range") !=
        std::string::npos);
}

TEST_CASE("bad studies name the file, the table and the key") {
  CHECK(error_of("[study]\nN = 64\n").find("[study] needs both N and pressure") != std::string::npos);
  CHECK(error_of("[study]\nname = \"x\"\n").find("or [[conditions]] tables") != std::string::npos);
  CHECK(error_of("[study]\n[[conditions]]\nN = 64\npressure = 1e-3\nz = 1\n").find("[conditions] z: unknown key") !=
        std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 2\n").find("s.toml:3: [study] pressure = 2 is out of range") !=
        std::string::npos);
  CHECK(error_of("[study]\nN = 64.5\npressure = 1e-3\n").find("[study] N must be an integer") != std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\nsamples = 3\n").find("[study] samples: unknown key") !=
        std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\nprotocols = [\"flow\"]\n").find("'flow' is not a protocol") !=
        std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[prepare]\nseed = 3\n").find("[prepare] seed: set by the study") !=
        std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = [1e-3, 1e-3]\n").find("listed twice") != std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\n[flow]\nx = 1\n").find("'flow' is not a table") !=
        std::string::npos);
  CHECK(error_of("[study\n").find("s.toml:1:") != std::string::npos);
  CHECK(error_of("[study]\nN = 64\npressure = 1e-3\ncontinue_after = -1\n")
            .find("[study] continue_after = -1 is out of range (allowed 0 ... 1000000000)") != std::string::npos);
}
