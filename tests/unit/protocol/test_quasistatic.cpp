#include <doctest/doctest.h>

#include <cmath>

#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

using namespace jamrheo;

namespace {
const State& packing64() {
  static const State s = [] {
    minimize::PrepareOptions o;
    o.N = 64;
    o.pressure = 1e-3;
    o.seed = 11;
    return minimize::prepare_packing(o).state;
  }();
  return s;
}

/// Quasistatic shear on the log schedule: strain 0, then `steps` strains from g_min to g_max.
protocol::QuasistaticRun log_shear(const State& s, double alpha, double g_min, double g_max, std::int64_t steps) {
  protocol::QuasistaticRun run;
  run.options.schedule = protocol::StrainSchedule::kLog;
  run.options.gamma_min = g_min;
  run.options.gamma_max = g_max;
  run.options.steps = steps;
  protocol::quasistatic(s, alpha, run);
  return run;
}
}  // namespace

TEST_CASE("contact diffs: made and broken pairs of two sorted lists") {
  using P = std::vector<std::pair<std::int32_t, std::int32_t>>;
  const P before{{0, 1}, {0, 2}, {1, 3}, {2, 5}};
  const P after{{0, 1}, {1, 2}, {1, 3}, {4, 5}};
  const auto d = protocol::diff_contacts(before, after);
  CHECK(d.made == P{{1, 2}, {4, 5}});
  CHECK(d.broken == P{{0, 2}, {2, 5}});
}

TEST_CASE("the quasistatic initial slope is G0 from the Hessian") {
  const auto run = log_shear(packing64(), 2.0, 1e-9, 1e-7, 3);
  REQUIRE(run.status == protocol::RunStatus::kFinished);
  REQUIRE(run.steps.size() == 4);
  for (std::size_t k = 1; k < run.steps.size(); ++k) {
    const auto& st = run.steps[k];
    CAPTURE(st.gamma);
    CHECK(st.changed == 0);
    CHECK(st.dsigma_xy / (run.G0 * st.gamma) == doctest::Approx(1.0).epsilon(1e-5));
  }
}

TEST_CASE("a quasistatic step of zero strain changes nothing") {
  const auto run = log_shear(packing64(), 2.0, 1e-6, 1e-6, 3);  // strains 0, 1e-6, 1e-6, 1e-6
  REQUIRE(run.steps.size() == 4);
  for (std::size_t k = 2; k < run.steps.size(); ++k) {
    CHECK(run.steps[k].changed == 0);
    CHECK(run.steps[k].plastic == 0);
    CHECK(std::abs(run.steps[k].sigma_xy - run.steps[1].sigma_xy) < 1e-15);
    CHECK(std::abs(run.steps[k].energy - run.steps[1].energy) < 1e-14 * run.steps[1].energy);
  }
}

TEST_CASE("n_cc counts the contact changes against gamma = 0, consistently with the step log") {
  protocol::QuasistaticRun run;
  run.options.schedule = protocol::StrainSchedule::kFixed;
  run.options.gamma_step = 5e-3;
  run.options.gamma_max = 0.05;
  protocol::quasistatic(packing64(), 2.0, run);
  REQUIRE(run.status == protocol::RunStatus::kFinished);
  const auto c0 = run.steps[0].contacts;
  std::int64_t net = 0;
  std::size_t e = 0;
  bool any = false;
  for (std::size_t k = 1; k < run.steps.size(); ++k) {
    const auto& st = run.steps[k];
    // Made minus broken against gamma = 0 is the change in the number of contacts...
    CHECK(st.n_make - st.n_break == st.contacts - c0);
    CHECK(st.n_cc == doctest::Approx(static_cast<double>(st.n_make + st.n_break) / 64.0));
    // ... and so is the sum of the step-by-step log.
    std::int64_t changed = 0;
    for (; e < run.changes.size() && run.changes[e].step == static_cast<std::int64_t>(k); ++e) {
      net += run.changes[e].kind;
      ++changed;
    }
    CHECK(changed == st.changed);
    CHECK(net == st.contacts - c0);
    any = any || st.changed > 0;
  }
  CHECK(any);
  CHECK(run.first_change_gamma > 0.0);
  // Re-minimisation goes downhill from the affinely strained state, through plastic events too
  // (a Newton step across a soft mode once threw the packing into a distant, higher minimum).
  for (const auto& st : run.steps) CHECK(st.energy <= st.energy_affine * (1 + 1e-12));
}

TEST_CASE("start-up at a slow rate approaches the quasistatic stress-strain curve") {
  const auto qs = log_shear(packing64(), 2.0, 1e-5, 1e-3, 21);
  REQUIRE(qs.status == protocol::RunStatus::kFinished);
  double worst_slow = 0.0, worst_fast = 0.0;
  for (double rate : {1e-9, 1e-4}) {
    protocol::RelaxRun run;
    run.options.loading = protocol::LinearShear{rate, 1e-5, 1e-3};
    run.options.samples_per_decade = 10;
    run.options.rtol = 1e-7;
    protocol::relax(packing64(), 2.0, run);
    REQUIRE(run.status == protocol::RunStatus::kFinished);
    REQUIRE(run.samples.size() == qs.steps.size() - 1);
    double worst = 0.0;
    // Once the strain is past gamma_dot tau* (tau* ~ 1e3 here) the slow start-up is quasistatic.
    for (std::size_t k = 10; k < run.samples.size(); ++k) {
      const auto& q = qs.steps[k + 1];
      REQUIRE(run.samples[k].gamma == doctest::Approx(q.gamma).epsilon(1e-9));
      worst = std::max(worst, std::abs(run.samples[k].G_r - q.dsigma_xy / q.gamma) / std::abs(q.dsigma_xy / q.gamma));
    }
    (rate < 1e-5 ? worst_slow : worst_fast) = worst;
  }
  MESSAGE("sigma/gamma of start-up vs quasistatic, gamma >= 1e-4: " << worst_slow << " at 1e-9, " << worst_fast
                                                                    << " at 1e-4");
  CHECK(worst_slow < 0.02);
  CHECK(worst_fast > 10 * worst_slow);
}

TEST_CASE("Hertzian packings relax to G0 and shear quasistatically") {
  minimize::PrepareOptions po;
  po.N = 32;
  po.pressure = 1e-3;
  po.alpha = 2.5;
  po.seed = 4;
  const State s = minimize::prepare_packing(po).state;
  protocol::RelaxRun r;
  r.options.loading = protocol::StepStrain{1e-8, 0.01, 1e7};
  r.options.stop_when_relaxed = true;
  r.options.relaxed_tol = 1e-9;
  r.options.scene.subtract_residual_forces = true;
  protocol::relax(s, 2.5, r);
  CHECK(r.samples.back().G_r == doctest::Approx(r.G0).epsilon(1e-5));
  const auto q = log_shear(s, 2.5, 1e-9, 1e-3, 7);
  CHECK(q.status == protocol::RunStatus::kFinished);
  CHECK(q.steps[1].dsigma_xy / (q.G0 * q.steps[1].gamma) == doctest::Approx(1.0).epsilon(1e-5));
}

TEST_CASE("quasistatic shear through plastic events stays on its energy landscape (regression)") {
  // On this packing the 292nd of 300 log steps once took a Newton step across a soft mode after a
  // plastic event and ended in a distant minimum of 60x the energy and 6x the pressure.
  minimize::PrepareOptions po;
  po.N = 256;
  po.pressure = 1e-3;
  po.seed = 1;
  const State s = minimize::prepare_packing(po).state;
  protocol::QuasistaticRun run;
  run.options.steps = 300;
  protocol::quasistatic(s, 2.0, run);
  REQUIRE(run.status == protocol::RunStatus::kFinished);
  for (const auto& st : run.steps) CHECK(st.energy <= st.energy_affine * (1 + 1e-12));
  // A strain of 1e-2 changes the pressure by far less than 20 % (the failure multiplied it by 6).
  for (const auto& st : run.steps) CHECK(std::abs(st.p / run.steps[0].p - 1.0) < 0.2);
  CHECK(run.plastic_events > 0);
}
