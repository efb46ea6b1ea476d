#include "jamrheo/io/text_packing.hpp"

#include <fmt/format.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/physics/packing.hpp"

namespace jamrheo::io {

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string part = path + ".part";
  {
    std::ofstream f(part);
    if (!f)
      throw FileError(fmt::format("{}: cannot create the file (does the folder exist and is it writable?)", path));
    f << text;
    if (!f.flush()) {
      std::remove(part.c_str());
      throw FileError(fmt::format("{}: write failed", path));
    }
  }
  std::error_code ec;
  std::filesystem::rename(part, path, ec);
  if (ec) {
    std::remove(part.c_str());
    throw FileError(fmt::format("{}: cannot write the output ({})", path, ec.message()));
  }
}

void write_text_packing(const std::string& path, const State& s, double alpha) {
  std::string text = "# jamrheo packing, text format 1: x y radius per line (units: mean diameter)\n";
  text += fmt::format("# box {:.17g} {:.17g} {:.17g}\n", s.box.Lx(), s.box.Ly(), s.box.gamma());
  text += fmt::format("# alpha {:.17g}\n", alpha);
  for (std::size_t i = 0; i < s.size(); ++i)
    text += fmt::format("{:.17g} {:.17g} {:.17g}\n", s.pos[i].x(), s.pos[i].y(), s.radius[i]);
  write_text_atomically(path, text);
}

void finish_import(PackingData& d, const std::string& path, const std::vector<std::size_t>& disk_line) {
  const auto& box = d.state.box;
  for (std::size_t i = 0; i < d.state.size(); ++i) {
    if (!physics::near_box(box, d.state.pos[i]))
      throw FileError(fmt::format("{}:{}: the disk at ({}, {}) is more than {:g} box sizes away from the {} x {} box",
                                  path, disk_line[i], d.state.pos[i].x(), d.state.pos[i].y(), physics::kMaxBoxesAway,
                                  box.Lx(), box.Ly()));
    box.wrap(d.state.pos[i]);
  }
  d.state.set_at_rest();
  if (const auto c = physics::find_coincident_pair(d.state))
    throw FileError(
        fmt::format("{}: the disks on lines {} and {} are {:.3g} apart, closer than {} of their radius sum "
                    "(coincident disks have no contact direction)",
                    path, disk_line[c->i], disk_line[c->j], c->r, physics::kMinCentreSeparation));
}

PackingData read_text_packing(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(fmt::format("{}: cannot open the file", path));
  PackingData d;
  bool have_box = false;
  double Lx = 0, Ly = 0, gamma = 0;
  std::string line;
  std::size_t lineno = 0;
  std::vector<std::size_t> disk_line;  // the line each disk was read from
  auto bad = [&](const std::string& what) { return FileError(fmt::format("{}:{}: {}", path, lineno, what)); };
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;  // blank line
    if (first[0] == '#') {
      std::string key = first.size() > 1 ? first.substr(1) : "";
      if (key.empty()) ls >> key;
      if (key == "box") {
        if (!(ls >> Lx >> Ly >> gamma) || !(Lx > 0) || !(Ly > 0) || !std::isfinite(gamma))
          throw bad("'# box <Lx> <Ly> <gamma>' needs Lx > 0, Ly > 0 and a finite gamma");
        have_box = true;
      } else if (key == "alpha") {
        if (!(ls >> d.alpha) || !(d.alpha >= 2.0)) throw bad("'# alpha <alpha>' needs alpha >= 2");
      }
      continue;
    }
    std::istringstream ds(line);
    double x, y, r;
    std::string extra;
    if (!(ds >> x >> y >> r) || (ds >> extra)) throw bad("expected three numbers 'x y radius'");
    if (!std::isfinite(x) || !std::isfinite(y) || !(r > 0)) throw bad("need finite x, y and radius > 0");
    d.state.pos.emplace_back(x, y);
    d.state.radius.push_back(r);
    disk_line.push_back(lineno);
  }
  if (!have_box) throw FileError(fmt::format("{}: no '# box <Lx> <Ly> <gamma>' header line", path));
  if (d.state.size() < 2) throw FileError(fmt::format("{}: {} disks (need at least 2)", path, d.state.size()));
  d.state.box = geometry::LeesEdwardsBox(Lx, Ly, gamma);
  finish_import(d, path, disk_line);
  return d;
}

}  // namespace jamrheo::io
