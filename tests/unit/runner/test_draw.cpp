#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/physics/observables.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/runner/draw.hpp"
#include "jamrheo/io/exchange.hpp"
#include "jamrheo/runner/runs.hpp"

using namespace jamrheo;
namespace fs = std::filesystem;

namespace {

/// A fresh folder and a packing in it (N = 64, p = 1e-3) at <folder>/p.h5.
runner::Prepared packing_in(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto keys = protocol::prepare_keys();
  keys.set("N", "64", "test");
  keys.set("pressure", "1e-3", "test");
  return runner::prepare(keys, (dir / "p.h5").string(), "test");
}

}  // namespace

TEST_CASE("a packing's drawing holds its disks, contacts, forces, rattlers and boundary images") {
  const fs::path dir = fs::temp_directory_path() / "jamrheo_draw_packing";
  const auto prepared = packing_in(dir);
  const std::string path = (dir / "p.h5").string();
  const auto& o = prepared.observables;
  const auto d = runner::drawing(path, {});
  CHECK(d.x.size() == 64);
  CHECK(d.contacts.i.size() == o.contacts);
  std::size_t rattlers = 0;
  for (auto r : d.rattler) rattlers += static_cast<std::size_t>(r);
  CHECK(rattlers == o.net.n_rattlers);
  // Each contact segment is as long as the pair's separation, and its force is delta^(alpha-1).
  for (std::size_t k = 0; k < d.contacts.i.size(); ++k) {
    const auto i = static_cast<std::size_t>(d.contacts.i[k]), j = static_cast<std::size_t>(d.contacts.j[k]);
    const double len = std::hypot(d.contacts.x1[k] - d.contacts.x0[k], d.contacts.y1[k] - d.contacts.y0[k]);
    const double rs = d.radius[i] + d.radius[j];
    CHECK(len < rs);
    CHECK(d.contacts.value[k] == doctest::Approx(1.0 - len / rs).epsilon(1e-9));
  }
  // The images: every disk that crosses a face has one, each a lattice translate of its disk.
  const auto& s = prepared.result.state;
  std::set<std::int64_t> imaged(d.image_of.begin(), d.image_of.end());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double R = s.radius[i];
    const bool crosses = s.pos[i].x() < R || s.pos[i].x() > d.Lx - R || s.pos[i].y() < R || s.pos[i].y() > d.Ly - R;
    CHECK(crosses == (imaged.count(static_cast<std::int64_t>(i)) == 1));
  }
  for (std::size_t k = 0; k < d.image_of.size(); ++k) {
    const auto i = static_cast<std::size_t>(d.image_of[k]);
    const double n = std::round((d.image_y[k] - s.pos[i].y()) / d.Ly);
    const double m = (d.image_x[k] - s.pos[i].x() - n * d.offset) / d.Lx;
    CHECK(std::abs(m - std::round(m)) < 1e-12);
  }
  CHECK(d.changes.i.empty());
  runner::DrawOptions with_u;
  with_u.displacements = true;
  CHECK(test::input_error_of([&] { runner::drawing(path, with_u); }).find("no frames, displacements") !=
        std::string::npos);
  runner::DrawOptions middle;
  middle.at = "middle";
  CHECK(test::input_error_of([&] { runner::drawing(path, middle); }).find("last, start") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a start-up's drawing shows its last state, the contacts changed and the non-affine displacements") {
  const fs::path dir = fs::temp_directory_path() / "jamrheo_draw_startup";
  const auto p = packing_in(dir);
  const std::string packing = (dir / "p.h5").string(), out = (dir / "s.h5").string();
  auto su = protocol::startup_keys();
  su.set("gamma_dot", "1e-4", "test");
  su.set("gamma_max", "0.05", "test");
  su.set("frame_every", "20", "test");
  const auto run = runner::relax({packing, out, su, false, {}, "test"}).run;
  runner::DrawOptions last;
  last.displacements = true;
  const auto d = runner::drawing(out, last);
  CHECK(d.gamma == doctest::Approx(p.result.state.box.gamma() + 0.05).epsilon(1e-12));
  // The contacts shown are those of the final state; the changes net those of the run's samples.
  CHECK(static_cast<std::int64_t>(d.contacts.i.size()) == run.samples.back().contacts);
  std::int64_t made = 0, broken = 0;
  for (auto k : d.changes.kind) (k > 0 ? made : broken)++;
  CHECK(made == run.samples.back().n_make);
  CHECK(broken == run.samples.back().n_break);
  CHECK(made + broken > 0);
  REQUIRE(d.ux.size() == 64);
  // The displacement drawn is the integrator's u (to rounding in the positions, ~1e-15 L).
  for (std::size_t i = 0; i < 64; ++i) {
    CHECK(std::abs(d.ux[i] - run.y[static_cast<Eigen::Index>(2 * i)]) < 1e-12);
    CHECK(std::abs(d.uy[i] - run.y[static_cast<Eigen::Index>(2 * i + 1)]) < 1e-12);
  }
  // The last frame is the last state: the same picture.
  REQUIRE(run.frames.size() >= 3);
  runner::DrawOptions at_end = last;
  at_end.time = 1e9;
  const auto df = runner::drawing(out, at_end);
  CHECK(df.contacts.i == d.contacts.i);
  CHECK(df.changes.kind == d.changes.kind);
  for (std::size_t i = 0; i < 64; ++i) CHECK(std::abs(df.ux[i] - d.ux[i]) < 1e-12);
  // A middle frame: its time, and fewer contact changes than at the end.
  runner::DrawOptions mid;
  mid.time = run.frames[1].state.time;
  const auto dm = runner::drawing(out, mid);
  CHECK(dm.time == run.frames[1].state.time);
  CHECK(dm.changes.kind.size() <= d.changes.kind.size());
  // At the start: the packing, nothing changed.
  runner::DrawOptions start;
  start.at = "start";
  const auto d0 = runner::drawing(out, start);
  CHECK(d0.contacts.i.size() == p.observables.contacts);
  CHECK(d0.changes.i.empty());
  fs::remove_all(dir);
}

TEST_CASE("a quasistatic run's frames: the last drawn with the run's contacts and changes, exported as XYZ") {
  const fs::path dir = fs::temp_directory_path() / "jamrheo_draw_quasistatic";
  packing_in(dir);
  const std::string packing = (dir / "p.h5").string(), out = (dir / "q.h5").string();
  auto qk = protocol::quasistatic_keys();
  qk.set("gamma_max", "0.05", "test");
  qk.set("steps", "30", "test");
  qk.set("frame_every", "8", "test");
  const auto run = runner::quasistatic(packing, qk, out, "test");
  REQUIRE(run.frames.size() == 5);  // steps 0, 8, 16, 24 and the last, 30
  CHECK(run.frames.back().sample == 30);
  const auto d = runner::drawing(out, {});
  CHECK(d.time == run.steps.back().gamma);
  CHECK(static_cast<std::int64_t>(d.contacts.i.size()) == run.steps.back().contacts);
  std::int64_t made = 0, broken = 0;
  for (auto k : d.changes.kind) (k > 0 ? made : broken)++;
  CHECK(made == run.steps.back().n_make);
  CHECK(broken == run.steps.back().n_break);
  const auto e = runner::export_file(out, (dir / "q.xyz").string(), io::ExchangeFormat::kXyz);
  CHECK(e.frames == 5);
  CHECK(e.disks == 64);
  fs::remove_all(dir);
}
