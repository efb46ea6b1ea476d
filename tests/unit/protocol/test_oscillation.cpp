#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "helpers.hpp"
#include "jamrheo/integrate/linear_response.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/oscillation.hpp"

using namespace jamrheo;

namespace {

protocol::RelaxRun oscillate(const State& s, const protocol::Oscillation& osc, double rtol,
                             const protocol::RelaxCallbacks& cb = {}) {
  protocol::RelaxRun r;
  r.options.loading = osc;
  r.options.rtol = rtol;
  protocol::relax(s, 2.0, r, cb);
  return r;
}

std::complex<double> linear_modulus(const State& s, double omega) {
  integrate::SceneOptions sc;
  sc.linearised = true;
  const integrate::Dynamics d(s, {2.0, 1.0}, 0.0, sc);
  return integrate::complex_modulus(d, {omega}).front();
}

}  // namespace

TEST_CASE("the cycle analysis recovers a planted waveform: harmonics, dissipation, drift, events") {
  // sigma - sigma_pre = gamma0 (G' sin + G'' cos) + a3 sin(3 w t + 0.4) + a linear drift; the
  // harmonics come back to rounding, the drift is taken out.
  protocol::RelaxRun r;
  const protocol::Oscillation osc{1e-3, 0.02, 3, 64};
  r.options.loading = osc;
  r.sigma_pre = 0.25;
  const double Gs = 0.7, Gl = 0.3, a3 = 2e-5, drift = 1e-6, g0 = osc.gamma0, w = osc.omega;
  for (double t : protocol::output_times(r.options)) {
    protocol::RelaxSample x{};
    x.t = t;
    x.sigma_xy =
        r.sigma_pre + g0 * (Gs * std::sin(w * t) + Gl * std::cos(w * t)) + a3 * std::sin(3.0 * w * t + 0.4) + drift * t;
    x.steps = static_cast<std::int64_t>(10.0 * t);
    r.samples.push_back(x);
  }
  r.events.push_back({1.5 * osc.period(), 0.0, 0, 1, +1, 0.0, 0});
  r.events.push_back({1.6 * osc.period(), 0.0, 0, 1, -1, 0.0, 0});
  const auto c = protocol::cycle_results(r, 16);
  REQUIRE(c.size() == 3);
  for (const auto& k : c) {
    CHECK(k.G_storage == doctest::Approx(Gs).epsilon(1e-12));
    CHECK(k.G_loss == doctest::Approx(Gl).epsilon(1e-12));
    CHECK(k.I3 == doctest::Approx(a3 / (g0 * std::hypot(Gs, Gl))).epsilon(1e-10));
    CHECK(k.I5 < 1e-12);
    CHECK(k.sigma_drift == doctest::Approx(drift * osc.period()).epsilon(1e-9));
  }
  CHECK(c[0].makes + c[0].breaks == 0);
  CHECK(c[1].makes == 1);
  CHECK(c[1].breaks == 1);
  CHECK(c[2].steps == doctest::Approx(10.0 * osc.period()).epsilon(1e-3));
  CHECK_THROWS(protocol::cycle_results(protocol::RelaxRun{}, 16));
}

TEST_CASE("at small amplitude the time-domain oscillation equals G*(omega) of the linearised dynamics") {
  // omega tau* from ~1e-2 to ~1e2 (tau* ~ 10 at this pressure); the last of six cycles, with
  // the start's transient drift taken out, against the exact frequency-domain solution.
  const State s = test::prepared(32, 1e-2, 4);
  for (double omega : {1e-3, 1e-1, 10.0}) {
    CAPTURE(omega);
    const auto run = oscillate(s, {1e-9, omega, 6, 64}, 1e-10);
    const auto cycles = protocol::cycle_results(run, s.size());
    REQUIRE(cycles.size() == 6);
    const auto g = linear_modulus(s, omega);
    const double scale = std::abs(g);
    MESSAGE("omega " << omega << ": G' " << cycles.back().G_storage << " vs " << g.real() << ", G'' "
                     << cycles.back().G_loss << " vs " << g.imag());
    CHECK(std::abs(cycles.back().G_storage - g.real()) < 1e-4 * scale);
    CHECK(std::abs(cycles.back().G_loss - g.imag()) < 1e-4 * scale);
    CHECK(cycles.back().I3 < 1e-4);
    CHECK(run.events.empty());
  }
}

TEST_CASE("G*(omega) of the linearised dynamics: G' tends to G0 and G'' to zero as omega falls") {
  const State s = test::prepared(32, 1e-2, 4);
  const double G0 = physics::shear_modulus_hessian(s, {2.0, 1.0}).G0;
  const auto g = linear_modulus(s, 1e-8);
  CHECK(g.real() == doctest::Approx(G0).epsilon(1e-6));
  CHECK(g.imag() > 0.0);
  CHECK(g.imag() < 1e-5 * G0);
  // G'' grows with omega at low frequency (a viscosity): doubling omega doubles it.
  const auto g2 = linear_modulus(s, 2e-8);
  CHECK(g2.imag() == doctest::Approx(2.0 * g.imag()).epsilon(1e-3));
}

TEST_CASE("a contact-free gas has G' = G'' = 0, in the time domain and in the frequency domain") {
  State gas;
  gas.box = geometry::LeesEdwardsBox(10.0, 10.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      gas.pos.emplace_back(1.0 + 2.5 * i, 1.0 + 2.5 * j);
      gas.radius.push_back((i + j) % 2 ? 0.5 : 0.7);
    }
  gas.set_at_rest();
  const auto run = oscillate(gas, {1e-3, 0.1, 2, 64}, 1e-8);
  for (const auto& c : protocol::cycle_results(run, gas.size())) {
    CHECK(c.G_storage == 0.0);
    CHECK(c.G_loss == 0.0);
  }
  CHECK(run.events.empty());
  const auto g = linear_modulus(gas, 0.1);
  CHECK(g.real() == 0.0);
  CHECK(g.imag() == 0.0);
}

TEST_CASE("an oscillation interrupted, written, read back and resumed equals the uninterrupted run") {
  const State s = test::prepared(32, 1e-3, 5);
  const protocol::Oscillation osc{1e-5, 1e-2, 2, 64};
  const auto whole = oscillate(s, osc, 1e-9);
  long steps = 0;
  protocol::RelaxCallbacks cb;
  cb.should_stop = [&] { return ++steps == 150; };
  auto part = oscillate(s, osc, 1e-9, cb);
  REQUIRE(part.status == protocol::RunStatus::kInterrupted);
  const std::string path = "test_resume_oscillation.h5";
  io::write_relax(path, s, 2.0, part, {});
  auto back = io::read_relax(path);
  std::remove(path.c_str());
  CHECK(back.run.options.loading == part.options.loading);
  back.run.options = part.options;
  protocol::relax(back.packing, back.alpha, back.run);
  REQUIRE(back.run.samples.size() == whole.samples.size());
  double smax = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < whole.samples.size(); ++k) {
    smax = std::max(smax, std::abs(whole.samples[k].G_r));
    diff = std::max(diff, std::abs(whole.samples[k].G_r - back.run.samples[k].G_r));
  }
  CHECK(diff < 1e-6 * smax);
  const auto a = protocol::cycle_results(whole, s.size()), b = protocol::cycle_results(back.run, s.size());
  REQUIRE(a.size() == b.size());
  CHECK(b.back().G_storage == doctest::Approx(a.back().G_storage).epsilon(1e-6));
}

TEST_CASE("oscillation keys: the sweep grid, and errors naming the key and the range") {
  auto k = protocol::oscillate_keys();
  k.set("omega", "1e-3", "test");
  k.set("omega_max", "1", "test");
  k.set("omegas_per_decade", "1", "test");
  k.set("gamma0", "1e-6", "test");
  k.set("gamma0_max", "1e-5", "test");
  k.set("gamma0s_per_decade", "1", "test");
  const auto sw = protocol::oscillation_sweep_from(k, "test");
  REQUIRE(sw.points.size() == 8);  // 4 frequencies x 2 amplitudes, frequencies fastest
  CHECK(sw.points[0].omega == 1e-3);
  CHECK(sw.points[3].omega == doctest::Approx(1.0));
  CHECK(sw.points[4].gamma0 == doctest::Approx(1e-5));
  CHECK(sw.sweeps());
  const auto o = protocol::relax_from(k, "test");
  REQUIRE(o.loading.has_cycles());
  CHECK(o.loading.strain_scale(0.1) == 1e-6);
  CHECK(protocol::output_times(o).size() == 5 * 64 + 1);
  CHECK(o.loading.last_output_time() == doctest::Approx(5.0 * 2.0 * kPi / 1e-3));

  k.set("omega_max", "1e-4", "test");
  CHECK(test::input_error_of([&] { protocol::oscillation_sweep_from(k, "test"); }).find("omega_max") !=
        std::string::npos);
  auto m = protocol::oscillate_keys();
  m.set("integrator", "modes", "test");
  CHECK(test::input_error_of([&] { protocol::relax_from(m, "test"); }).find("--linear") != std::string::npos);
  CHECK(test::input_error_of([&] { m.set("points_per_cycle", "32", "test"); }).find("points_per_cycle") !=
        std::string::npos);
}

namespace {

protocol::RelaxRun run_loading(const State& s, protocol::Loading l, double rtol, bool linearised = false,
                               int samples_per_decade = 20, const protocol::RelaxCallbacks& cb = {}) {
  protocol::RelaxRun r;
  r.options.loading = l;
  r.options.rtol = rtol;
  r.options.samples_per_decade = samples_per_decade;
  r.options.scene.linearised = linearised;
  protocol::relax(s, 2.0, r, cb);
  return r;
}

/// sigma_xy - sigma_pre of a run at time t, by quadratic interpolation in log t between outputs.
double stress_at(const protocol::RelaxRun& r, double t) {
  const auto& S = r.samples;
  std::size_t k = 1;
  while (k + 2 < S.size() && S[k + 1].t < t) ++k;
  const double x = std::log(t), x0 = std::log(S[k - 1].t), x1 = std::log(S[k].t), x2 = std::log(S[k + 1].t);
  const double y0 = S[k - 1].sigma_xy, y1 = S[k].sigma_xy, y2 = S[k + 1].sigma_xy;
  const double v = y0 * (x - x1) * (x - x2) / ((x0 - x1) * (x0 - x2)) +
                   y1 * (x - x0) * (x - x2) / ((x1 - x0) * (x1 - x2)) +
                   y2 * (x - x0) * (x - x1) / ((x2 - x0) * (x2 - x1));
  return v - r.sigma_pre;
}

}  // namespace

TEST_CASE("a reversal whose reversed leg has no length is the start-up, bit for bit") {
  const State s = test::prepared(32, 1e-3, 5);
  const auto su = run_loading(s, protocol::LinearShear{1e-5, 1e-6, 5e-4}, 1e-8);
  const auto rv = run_loading(s, protocol::ShearReversal{1e-5, 1e-6, 5e-4, 5e-4, 2}, 1e-8);
  CHECK(rv.options.loading.turns().empty());
  REQUIRE(rv.samples.size() == su.samples.size());
  for (std::size_t k = 0; k < su.samples.size(); ++k) {
    CHECK(rv.samples[k].t == su.samples[k].t);
    CHECK(rv.samples[k].sigma_xy == su.samples[k].sigma_xy);
  }
  CHECK(rv.events.size() == su.events.size());
  CHECK(rv.solver.steps == su.solver.steps);
}

TEST_CASE("in linear response a reversal is the superposition of two start-ups, sigma(t) = S(t) - 2 S(t - t1)") {
  // Linearised dynamics: forward at 1e-7 to 1e-6 (t1 = 10 tau0, inside the transient), back to 0.
  const State s = test::prepared(32, 1e-2, 4);
  const double rate = 1e-7, g1 = 1e-6, t1 = g1 / rate;
  const auto su = run_loading(s, protocol::LinearShear{rate, 1e-10, 2.5 * g1}, 1e-11, true, 400);
  const auto rv = run_loading(s, protocol::ShearReversal{rate, 1e-9, g1, 0.0, 2}, 1e-11, true, 5);
  REQUIRE(rv.options.loading.turns().size() == 1);
  CHECK(rv.options.loading.turns()[0] == doctest::Approx(t1).epsilon(1e-14));
  double worst = 0.0, scale = 0.0;
  std::size_t compared = 0;
  for (const auto& x : rv.samples) {
    const double dsig = x.sigma_xy - rv.sigma_pre;
    scale = std::max(scale, std::abs(dsig));
    if (x.t <= t1 * (1.0 + 1e-3)) {
      worst = std::max(worst, std::abs(dsig - stress_at(su, x.t)));
    } else {
      worst = std::max(worst, std::abs(dsig - (stress_at(su, x.t) - 2.0 * stress_at(su, x.t - t1))));
      ++compared;
    }
  }
  MESSAGE("largest departure from superposition: " << worst / scale << " of the largest stress change");
  CHECK(compared > 10);
  CHECK(worst < 1e-5 * scale);
  CHECK(std::abs(rv.samples.back().gamma) < 1e-18);
}

TEST_CASE("a reversal interrupted after its turn, written, read back and resumed equals the uninterrupted run") {
  const State s = test::prepared(32, 1e-3, 5);
  const protocol::ShearReversal rv{1e-4, 1e-5, 1e-2, -1e-2, 3};
  const auto whole = run_loading(s, rv, 1e-8);
  REQUIRE(whole.options.loading.turns().size() == 2);
  long steps = 0;
  protocol::RelaxCallbacks cb;
  const long stop_at = whole.solver.steps / 2;  // past the first turn (a third of the way)
  cb.should_stop = [&] { return ++steps == stop_at; };
  auto part = run_loading(s, rv, 1e-8, false, 20, cb);
  REQUIRE(part.status == protocol::RunStatus::kInterrupted);
  REQUIRE(part.t > whole.options.loading.turns()[0]);
  const std::string path = "test_resume_reversal.h5";
  io::write_relax(path, s, 2.0, part, {});
  auto back = io::read_relax(path);
  std::remove(path.c_str());
  CHECK(back.run.options.loading == part.options.loading);
  CHECK(back.run.turn_contacts == part.turn_contacts);
  back.run.options = part.options;
  protocol::relax(back.packing, back.alpha, back.run);
  REQUIRE(back.run.samples.size() == whole.samples.size());
  double smax = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < whole.samples.size(); ++k) {
    smax = std::max(smax, std::abs(whole.samples[k].sigma_xy - whole.sigma_pre));
    diff = std::max(diff, std::abs(whole.samples[k].sigma_xy - back.run.samples[k].sigma_xy));
  }
  CHECK(diff < 1e-5 * smax);
  CHECK(back.run.samples.back().n_make_turn + back.run.samples.back().n_break_turn ==
        whole.samples.back().n_make_turn + whole.samples.back().n_break_turn);
  CHECK(whole.samples.back().n_make_turn + whole.samples.back().n_break_turn > 0);
}
