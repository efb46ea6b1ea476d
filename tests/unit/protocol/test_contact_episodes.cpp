#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <map>

#include "helpers.hpp"
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/protocol/contact_episodes.hpp"
#include "jamrheo/protocol/relax.hpp"

using namespace jamrheo;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
protocol::ContactEvent crossing(double t, std::int32_t i, std::int32_t j, int kind, double excursion) {
  return {t, 1e-3 * t, i, j, kind, kind * 1e-9, 0, excursion};
}
}  // namespace

TEST_CASE("crossings of a pair that never leaves the band are one episode; its parity is the change") {
  const double band = 1e-8;
  const std::vector<protocol::ContactEvent> log{
      crossing(1.0, 0, 1, +1, kNaN),   // A opens
      crossing(2.0, 2, 3, +1, kNaN),   // B opens
      crossing(3.0, 0, 1, -1, 1e-12),  // A grazes back
      crossing(4.0, 2, 3, -1, 5e-3),   // B left the band in between: a new episode
      crossing(5.0, 0, 1, +1, 1e-13),  // A once more: three crossings, a make
      crossing(6.0, 4, 5, -1, kNaN),   // C opens
      crossing(7.0, 4, 5, +1, 2e-9),   // C grazes back: nothing changed
      crossing(8.0, 0, 1, -1, 2e-8),   // A: excursion above the band, a new episode
  };
  const auto ep = protocol::contact_episodes(log, band);
  REQUIRE(ep.size() == 5);
  CHECK(ep[0].i == 0);
  CHECK(ep[0].crossings == 3);
  CHECK(ep[0].change == +1);
  CHECK(ep[0].t_start == 1.0);
  CHECK(ep[0].t_end == 5.0);
  CHECK(ep[0].gamma_end == doctest::Approx(5e-3));
  CHECK(ep[1].i == 2);
  CHECK(ep[1].crossings == 1);
  CHECK(ep[1].change == +1);
  CHECK(ep[2].i == 2);
  CHECK(ep[2].change == -1);
  CHECK(ep[2].t_start == 4.0);
  CHECK(ep[3].i == 4);
  CHECK(ep[3].crossings == 2);
  CHECK(ep[3].change == 0);
  CHECK(ep[4].i == 0);
  CHECK(ep[4].change == -1);
  // A band below every excursion: each crossing its own episode; above all: one per pair.
  CHECK(protocol::contact_episodes(log, 0.0).size() == log.size());
  CHECK(protocol::contact_episodes(log, 1.0).size() == 3);
}

TEST_CASE("the changes of the episodes carry each pair from its mode after the step to its mode at the end") {
  const State s = test::prepared(32, 1e-3, 5);
  protocol::RelaxRun run;
  const protocol::StepStrain step{2e-2, 0.01, 1e3};  // large enough for contacts to make, break and graze
  run.options.loading = step;
  run.options.rtol = 1e-8;
  protocol::relax(s, 2.0, run);
  REQUIRE(run.status == protocol::RunStatus::kFinished);
  REQUIRE(run.events.size() > 4);
  std::map<std::pair<int, int>, int> first_kind, net;
  std::int64_t steps_before = 0;
  for (const auto& e : run.events) {
    // The step count at each crossing: recorded, non-decreasing, at most the run's.
    CHECK(e.steps >= steps_before);
    CHECK(e.steps <= run.solver.steps);
    steps_before = e.steps;
    const auto k = std::make_pair(e.i, e.j);
    if (first_kind.count(k) == 0) {
      first_kind[k] = e.kind;
      CHECK(std::isnan(e.excursion));  // no excursion before a pair's first crossing
    } else {
      CHECK(e.excursion >= 0.0);
    }
  }
  // Modes after the affine step (the log starts there) and at the end of the run.
  const integrate::Dynamics d0(s, {2.0, 1.0}, step.gamma0, run.options.scene);
  std::map<std::pair<int, int>, int> mode0, mode1;
  for (std::size_t k = 0; k < d0.contacts().pairs().size(); ++k)
    mode0[{d0.contacts().pairs()[k].i, d0.contacts().pairs()[k].j}] = d0.contacts().modes()[k];
  for (std::size_t k = 0; k < run.pairs.size(); ++k) mode1[{run.pairs[k].i, run.pairs[k].j}] = run.modes[k];
  REQUIRE(run.sliding_pairs == 0);
  for (const double band : {0.0, 1e-10, 1e-7, 1e-4, 1.0}) {
    CAPTURE(band);
    const auto ep = protocol::contact_episodes(run.events, band);
    std::int64_t crossings = 0;
    std::map<std::pair<int, int>, int> change;
    for (const auto& x : ep) {
      crossings += x.crossings;
      CHECK(x.t_start <= x.t_end);
      if (x.crossings % 2 == 0) CHECK(x.change == 0);
      change[{x.i, x.j}] += x.change;
    }
    CHECK(crossings == static_cast<std::int64_t>(run.events.size()));
    for (const auto& [k, c] : change) {
      CAPTURE(k.first);
      CAPTURE(k.second);
      // A pair's changes alternate: their sum is 0 or the kind of its first crossing, and it
      // takes the pair from its mode after the step to its mode at the end.
      CHECK((c == 0 || c == first_kind[k]));
      CHECK(mode0[k] + c == mode1[k]);
    }
  }
}
