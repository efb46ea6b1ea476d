#include <doctest/doctest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/io/group_attributes.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/text_packing.hpp"
#include "jamrheo/physics/packing.hpp"

using namespace jamrheo;
namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path path;
  TempDir() : path(fs::temp_directory_path() / fs::path("jamrheo_test_" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
};
using test::write_text;
}  // namespace

TEST_CASE("HDF5 packing round trip is exact and carries its metadata") {
  TempDir tmp;
  State s = test::random_sheared_state(30, 0.8, 1, 0.123);
  io::Summary sum;
  sum.add("G0", 0.5);
  sum.add("n_rattlers", std::int64_t{3});
  io::Meta meta{"jamrheo prepare --N 30", "[prepare]\nN = 30\n", "", 99, "", ""};
  const auto path = tmp.file("p.h5");
  io::write_packing(path, s, 2.5, &sum, meta);
  CHECK_FALSE(fs::exists(path + ".part"));
  const auto d = io::read_packing(path);
  REQUIRE(d.state.size() == s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    CHECK(d.state.pos[i] == s.pos[i]);
    CHECK(d.state.vel[i] == s.vel[i]);
    CHECK(d.state.radius[i] == s.radius[i]);
  }
  CHECK(d.state.box.gamma() == s.box.gamma());
  CHECK(d.alpha == 2.5);
  CHECK(d.meta.seed == 99);
  CHECK(d.meta.argv == meta.argv);
  REQUIRE(d.summary.has_value());
  CHECK(d.summary->at("G0") == 0.5);
  CHECK(d.summary->at("n_rattlers") == 3.0);
}

TEST_CASE("reading a missing, truncated, foreign or inconsistent file is a FileError") {
  TempDir tmp;
  CHECK_THROWS_AS(io::read_packing(tmp.file("missing.h5")), FileError);
  State s = test::random_sheared_state(30, 0.8, 1, 0.0);
  const auto good = tmp.file("good.h5");
  io::write_packing(good, s, 2.0, nullptr, {});
  // Truncated: the first half of the bytes.
  const auto size = fs::file_size(good);
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes(size / 2, '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    std::ofstream(tmp.file("trunc.h5"), std::ios::binary) << bytes;
  }
  CHECK_THROWS_AS(io::read_packing(tmp.file("trunc.h5")), FileError);
  write_text(tmp.file("text.h5"), "not hdf5\n");
  CHECK_THROWS_AS(io::read_packing(tmp.file("text.h5")), FileError);
  {  // Another schema version.
    io::Hdf5File f(tmp.file("v2.h5"), io::Hdf5File::Mode::kCreate);
    f.set_attr("/", "schema", "jamrheo/packing");
    f.set_attr("/", "schema_version", std::int64_t{2});
  }
  try {
    io::read_packing(tmp.file("v2.h5"));
    FAIL("no error");
  } catch (const FileError& e) {
    CHECK(std::string(e.what()).find("schema version 2") != std::string::npos);
  }
  {  // N says 31, the datasets hold 30.
    io::Hdf5File f(tmp.file("bad2.h5"), io::Hdf5File::Mode::kCreate);
    f.set_attr("/", "schema", "jamrheo/packing");
    f.set_attr("/", "schema_version", io::kPackingSchemaVersion);
    f.create_group("/packing");
    f.set_attr("/packing", "N", std::int64_t{31});
    f.set_attr("/packing", "alpha", 2.0);
    f.write("/packing/position", std::vector<double>(60, 0.5), {30, 2});
  }
  CHECK_THROWS_AS(io::read_packing(tmp.file("bad2.h5")), FileError);
}

TEST_CASE("a failed write leaves nothing under the final name") {
  CHECK_THROWS_AS(
      io::write_packing("/nonexistent-folder/p.h5", test::random_sheared_state(4, 0.5, 1, 0), 2, nullptr, {}),
      FileError);
  CHECK_FALSE(fs::exists("/nonexistent-folder/p.h5"));
}

TEST_CASE("text format round trip is exact; positions outside the box are wrapped") {
  TempDir tmp;
  State s = test::random_sheared_state(25, 0.8, 4, 0.317);
  io::write_text_packing(tmp.file("p.txt"), s, 2.5);
  const auto d = io::read_text_packing(tmp.file("p.txt"));
  REQUIRE(d.state.size() == s.size());
  for (std::size_t i = 0; i < s.size(); ++i) CHECK(d.state.pos[i] == s.pos[i]);
  CHECK(d.state.box.gamma() == s.box.gamma());
  CHECK(d.alpha == 2.5);
  write_text(tmp.file("w.txt"), "# box 10 10 0.1\n0.5 11.0 0.4\n-0.5 3 0.4\n");
  const auto w = io::read_text_packing(tmp.file("w.txt"));
  // (0.5, 11) is the image one box up of (0.5 - s, 1) with s = 1.
  CHECK(w.state.pos[0].y() == doctest::Approx(1.0));
  CHECK(w.state.pos[0].x() == doctest::Approx(9.5));
  CHECK(w.state.pos[1].x() == doctest::Approx(9.5));
}

TEST_CASE("bad text packings name the file and line") {
  TempDir tmp;
  write_text(tmp.file("nobox.txt"), "1 2 0.5\n3 4 0.5\n");
  CHECK_THROWS_AS(io::read_text_packing(tmp.file("nobox.txt")), FileError);
  write_text(tmp.file("badline.txt"), "# box 5 5 0\n1 2 0.5\n3 4\n");
  try {
    io::read_text_packing(tmp.file("badline.txt"));
    FAIL("no error");
  } catch (const FileError& e) {
    CHECK(std::string(e.what()).find("badline.txt:3") != std::string::npos);
  }
  write_text(tmp.file("negr.txt"), "# box 5 5 0\n1 2 -0.5\n3 4 0.5\n");
  CHECK_THROWS_AS(io::read_text_packing(tmp.file("negr.txt")), FileError);
}

TEST_CASE("a file jamrheo wrote is sealed: a changed byte anywhere, or a cut, is refused before HDF5 reads it") {
  TempDir tmp;
  const State s = test::random_sheared_state(30, 0.8, 4, 0.05);
  const auto path = tmp.file("sealed.h5");
  io::write_packing(path, s, 2.0, nullptr, {});
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  REQUIRE(bytes.size() > 4096);
  CHECK(bytes.compare(0, 16, "jamrheo-checksum") == 0);
  int refused = 0, tried = 0;
  for (std::size_t at = 512; at < bytes.size(); at += bytes.size() / 17) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    const auto p = tmp.file("flipped.h5");
    std::ofstream(p, std::ios::binary) << bad;
    ++tried;
    try {
      io::read_packing(p);
    } catch (const FileError& e) {
      refused += std::string(e.what()).find("checksum does not match") != std::string::npos;
    }
  }
  CHECK(refused == tried);
  const auto cut = tmp.file("cut.h5");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 1);
  CHECK_THROWS_WITH_AS(io::read_packing(cut), doctest::Contains("cut short"), FileError);
  // The seal blanked: the file is read as one from another tool, and is intact.
  std::string blank = bytes;
  std::fill(blank.begin(), blank.begin() + 64, '\0');
  const auto unsealed = tmp.file("unsealed.h5");
  std::ofstream(unsealed, std::ios::binary) << blank;
  CHECK(io::read_packing(unsealed).state.pos[7] == s.pos[7]);
}

TEST_CASE("coincident disks are found across the sheared periodic boundary") {
  State s = test::random_sheared_state(2, 0.05, 1, 0.0);
  s.box = geometry::LeesEdwardsBox(10.0, 10.0, 0.3);  // offset 3
  s.radius = {0.5, 0.5};
  // Disk 1's image one box down sits at (x - offset, y - Ly) = (1.003, -0.001).
  s.pos = {Vec2(1.0, 0.002), Vec2(1.0 + 3.0 + 0.003, 9.999)};
  const auto c = physics::find_coincident_pair(s);
  REQUIRE(c.has_value());
  CHECK(c->i == 0);
  CHECK(c->j == 1);
  CHECK(c->r == doctest::Approx(std::hypot(0.003, 0.003)).epsilon(1e-6));
  s.pos[1].x() += 0.02;  // now 0.023 apart: 2.3 % of the radius sum
  CHECK_FALSE(physics::find_coincident_pair(s).has_value());
}

TEST_CASE(
    "group attributes: written and read back by their table; a refused or missing one names file, group and key") {
  TempDir tmp;
  struct R {
    double x = 0.0;
    std::int64_t n = 0;
    std::string text;
    protocol::RunStatus status = protocol::RunStatus::kRunning;
    std::int64_t later = -1;
  };
  const std::vector<io::GroupAttribute<R>> table{
      io::member_attribute("x", &R::x),
      io::member_attribute("n", &R::n),
      io::member_attribute("text", &R::text),
      io::status_attribute<R>(),
      io::member_attribute("later", &R::later, true),
      {"twice_x", [](const R& r) { return io::AttributeValue(2.0 * r.x); }, {}, false, {}},  // written only
  };
  const auto path = tmp.file("a.h5");
  {
    io::Hdf5File f(path, io::Hdf5File::Mode::kCreate);
    f.create_group("/g");
    R r{0.25, 7, "hello", protocol::RunStatus::kFinished, 3};
    io::write_attributes(f, "/g", table, r);
    CHECK(f.attr_double("/g", "twice_x") == 0.5);
    f.create_group("/h");
    io::write_attributes(f, "/h", {table[0], table[1], table[2], table[3]}, r);  // no "later": an older file
    f.set_attr("/h", "status", std::string("sleeping"));
  }
  const io::Hdf5File f(path, io::Hdf5File::Mode::kRead);
  R back;
  io::read_attributes(f, "/g", table, back);
  CHECK(back.x == 0.25);
  CHECK(back.n == 7);
  CHECK(back.text == "hello");
  CHECK(back.status == protocol::RunStatus::kFinished);
  CHECK(back.later == 3);
  R old;
  // The optional attribute is absent, so the record keeps its default; the status is refused.
  CHECK_THROWS_WITH_AS(io::read_attributes(f, "/h", table, old), doctest::Contains("/h attribute status: 'sleeping'"),
                       FileError);
  CHECK(old.later == -1);
  CHECK_THROWS_AS(io::read_attributes(f, "/g", {io::member_attribute("absent", &R::x)}, back), FileError);
}
