#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "helpers.hpp"
#include "jamrheo/core/error.hpp"
#include "jamrheo/io/exchange.hpp"
#include "jamrheo/io/extxyz.hpp"
#include "jamrheo/io/lammps_data.hpp"
#include "jamrheo/physics/observables.hpp"

using namespace jamrheo;

namespace {

/// The FileError message of reading `text` as a LAMMPS data file ("" if it reads).
std::string lammps_error(const std::string& text) {
  const std::string path = "test_exchange_bad.data";
  test::write_text(path, text);
  std::string msg;
  try {
    io::read_lammps_data(path);
  } catch (const FileError& e) {
    msg = e.what();
  }
  std::remove(path.c_str());
  return msg;
}

const char* kHeader = "title\n\n2 atoms\n1 atom types\n\n0 3 xlo xhi\n0 3 ylo yhi\n-0.5 0.5 zlo zhi\n\n";

}  // namespace

TEST_CASE("a packing goes through a LAMMPS data file and back to the last digit") {
  State s = test::packing16();
  for (const double gamma : {0.0, 0.03, 0.7, -2.3}) {
    CAPTURE(gamma);
    s.box.set_gamma(gamma);  // 0.7 and -2.3: offsets beyond Lx / 2, so the tilt is reduced
    const std::string path = "test_exchange.data";
    io::write_lammps_data(path, s, 2.5);
    const auto d = io::read_lammps_data(path);
    std::remove(path.c_str());
    CHECK(d.alpha == 2.5);
    CHECK(d.state.box.Lx() == s.box.Lx());
    CHECK(d.state.box.Ly() == s.box.Ly());
    CHECK(d.state.box.gamma() == s.box.gamma());
    REQUIRE(d.state.size() == s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      CHECK(d.state.pos[i].x() == s.pos[i].x());
      CHECK(d.state.pos[i].y() == s.pos[i].y());
      CHECK(d.state.radius[i] == s.radius[i]);
    }
  }
}

TEST_CASE("a LAMMPS data file as LAMMPS writes it: shifted origin, tilt, image flags, velocities") {
  // Two disks of diameter 1 overlapping by 0.1 across the tilted top face: the image of disk 2
  // one box down sits at (x2 - xy, y2 - Ly).
  const std::string text = std::string("LAMMPS data file via write_data\n\n2 atoms\n1 atom types\n\n") +
                           "-1 2 xlo xhi\n10 13 ylo yhi\n-0.5 0.5 zlo zhi\n0.5 0 0 xy xz yz\n\n" +
                           "Atoms # sphere\n\n2 1 1 1.5 0.7 12.95 0 0 0 0\n1 1 1 1.5 0.0 10.05 0 1 -1 0\n\n" +
                           "Velocities\n\n1 0 0 0 0 0 0\n2 0 0 0 0 0 0\n";
  const std::string path = "test_exchange_lammps.data";
  test::write_text(path, text);
  const auto d = io::read_lammps_data(path);
  std::remove(path.c_str());
  CHECK(d.alpha == 2.0);
  CHECK(d.state.box.Lx() == 3.0);
  CHECK(d.state.box.gamma() == doctest::Approx(0.5 / 3.0));
  // Disk 1 (id 1) comes first; the origin moved to (0, 0).
  CHECK(d.state.pos[0].x() == doctest::Approx(1.0));
  CHECK(d.state.pos[0].y() == doctest::Approx(0.05));
  const auto sep = d.state.box.separation(d.state.pos[0], d.state.pos[1]);
  // r_2 - r_1 through the bottom face: (0.7 - 0.5 - 0.0, 12.95 - 3 - 10.05) = (0.2, -0.1).
  CHECK(sep.dr.x() == doctest::Approx(0.2));
  CHECK(sep.dr.y() == doctest::Approx(-0.1));
}

TEST_CASE("LAMMPS data this reader cannot take is refused, naming the line and what it takes") {
  const std::string atoms = "Atoms # sphere\n\n1 1 1 1 0.5 0.5 0\n2 1 1 1 1.5 1.5 0\n";
  CHECK(lammps_error(std::string(kHeader) + atoms).empty());
  CHECK(lammps_error(std::string(kHeader) + "Atoms # atomic\n\n1 1 0.5 0.5 0\n2 1 1.5 1.5 0\n")
            .find("atom style 'atomic'") != std::string::npos);
  CHECK(lammps_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1 1 0.5 0.5 0\n").find("atom 2") !=
        std::string::npos);
  CHECK(lammps_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1 1 0.5 0.5 0\n1 1 1 1 1.5 1.5 0\n")
            .find("given twice") != std::string::npos);
  CHECK(lammps_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 1 1 0.5 0.5 0.2\n2 1 1 1 1.5 1.5 0\n")
            .find("z = 0.2") != std::string::npos);
  CHECK(lammps_error(std::string(kHeader) + "0.5 1 0 xy xz yz\n" + atoms).find("xz or yz") != std::string::npos);
  CHECK(lammps_error(std::string(kHeader) + atoms + "\nBonds\n\n1 1 1 2\n").find("section 'Bonds'") !=
        std::string::npos);
  CHECK(lammps_error(std::string("t\n\n2 atoms\n") + atoms).find("xlo xhi") != std::string::npos);
  const std::string e = lammps_error(std::string(kHeader) + "Atoms # sphere\n\n1 1 -1 1 0.5 0.5 0\n2 1 1 1 1.5 1.5 0\n");
  CHECK(e.find(":12:") != std::string::npos);  // the file and the line
  CHECK(e.find("diameter") != std::string::npos);
}

TEST_CASE("the mass LAMMPS derives from the written density is the model's pi R^2") {
  const State& s = test::packing16();
  const std::string path = "test_exchange_mass.data";
  io::write_lammps_data(path, s, 2.0);
  std::istringstream in(test::read_text(path));
  std::remove(path.c_str());
  std::string line;
  while (std::getline(in, line) && line.rfind("Atoms", 0) != 0) {
  }
  std::size_t n = 0;
  while (std::getline(in, line)) {
    long id = 0, type = 0;
    double diameter = 0, density = 0, x = 0, y = 0, z = 1;
    if (!(std::istringstream(line) >> id >> type >> diameter >> density >> x >> y >> z)) continue;
    const double R = 0.5 * diameter;
    const double mass = density * 4.0 / 3.0 * M_PI * R * R * R;  // LAMMPS atom style sphere
    CHECK(mass == doctest::Approx(M_PI * R * R).epsilon(1e-15));
    CHECK(type == (R > 0.45 ? 2 : 1));
    CHECK(z == 0.0);
    ++n;
  }
  CHECK(n == s.size());
}

TEST_CASE("extended XYZ frames carry the sheared cell as their lattice and every disk") {
  State s = test::packing16();
  s.box.set_gamma(0.05);
  const std::string path = "test_exchange.xyz";
  const auto f = physics::elastic_forces(s, 2.0);
  io::write_extxyz(path, {{s, 0.0, f}, {s, 2.5, {}}}, 2.0);
  std::istringstream in(test::read_text(path));
  std::remove(path.c_str());
  for (int frame = 0; frame < 2; ++frame) {
    std::string line;
    std::getline(in, line);
    CHECK(std::stoul(line) == s.size());
    std::getline(in, line);
    std::ostringstream lattice;
    lattice.precision(17);
    lattice << "Lattice=\"" << s.box.Lx() << " 0 0 " << s.box.offset() << " " << s.box.Ly() << " 0 0 0 1\"";
    CHECK(line.find(lattice.str()) == 0);
    CHECK(line.find(frame == 0 ? "Time=0 " : "Time=2.5 ") != std::string::npos);
    CHECK(line.find("Properties=species:S:1:tags:I:1:pos:R:3:radius:R:1:velo:R:3:forces:R:3") != std::string::npos);
    for (std::size_t i = 0; i < s.size(); ++i) {
      std::getline(in, line);
      std::string species;
      int tag = 0;
      double x = 0, y = 0, z = 1, r = 0, vx = 1, vy = 1, vz = 1, fx = 1, fy = 1;
      std::istringstream(line) >> species >> tag >> x >> y >> z >> r >> vx >> vy >> vz >> fx >> fy;
      CHECK(fx == (frame == 0 ? f[i].x() : 0.0));
      CHECK(fy == (frame == 0 ? f[i].y() : 0.0));
      CHECK(x == s.pos[i].x());
      CHECK(y == s.pos[i].y());
      CHECK(r == s.radius[i]);
      CHECK(species == "X");
      CHECK(tag == (r > 0.45 ? 2 : 1));
    }
  }
}

TEST_CASE("the exchange format follows the file name unless named, and XYZ is export only") {
  CHECK(io::exchange_format_for("a/b.data") == io::ExchangeFormat::kLammps);
  CHECK(io::exchange_format_for("b.lmp") == io::ExchangeFormat::kLammps);
  CHECK(io::exchange_format_for("b.xyz") == io::ExchangeFormat::kXyz);
  CHECK(io::exchange_format_for("b.txt") == io::ExchangeFormat::kText);
  CHECK(io::exchange_format("b.txt", "lammps") == io::ExchangeFormat::kLammps);
  CHECK(test::input_error_of([] { io::exchange_format("b.txt", "pdb"); }).find("text, lammps, xyz") !=
        std::string::npos);
  CHECK_THROWS_AS(io::import_packing("b.xyz", io::ExchangeFormat::kXyz), InputError);
}
