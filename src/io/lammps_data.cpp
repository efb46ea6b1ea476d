#include "jamrheo/io/lammps_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/version.hpp"
#include "jamrheo/io/text_packing.hpp"

namespace jamrheo::io {
namespace {

/// The line without its comment ('#' to the end), and the comment.
std::pair<std::string, std::string> split_comment(const std::string& line) {
  const auto k = line.find('#');
  if (k == std::string::npos) return {line, ""};
  return {line.substr(0, k), line.substr(k + 1)};
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

bool parse_double(const std::string& s, double& v) {
  try {
    std::size_t used = 0;
    v = std::stod(s, &used);
    return used == s.size() && std::isfinite(v);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

void write_lammps_data(const std::string& path, const State& s, double alpha) {
  const auto& box = s.box;
  std::vector<double> radii = s.radius;
  std::sort(radii.begin(), radii.end());
  radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
  std::string t = fmt::format(
      "LAMMPS data file (atom style sphere, 2D) written by jamrheo {}: jamrheo alpha {:.17g} gamma {:.17g}\n\n",
      software_version(), alpha, box.gamma());
  t += fmt::format("{} atoms\n{} atom types\n\n", s.size(), radii.size());
  t += fmt::format("0 {:.17g} xlo xhi\n0 {:.17g} ylo yhi\n-0.5 0.5 zlo zhi\n{:.17g} 0 0 xy xz yz\n\n", box.Lx(),
                   box.Ly(), box.offset());
  t += "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double R = s.radius[i];
    const auto type = std::lower_bound(radii.begin(), radii.end(), R) - radii.begin() + 1;
    // mass = density 4/3 pi R^3 = pi R^2
    t += fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} 0\n", i + 1, type, 2.0 * R, 0.75 / R, s.pos[i].x(),
                     s.pos[i].y());
  }
  write_text_atomically(path, t);
}

PackingData read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(fmt::format("{}: cannot open the file", path));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::size_t k = 0;
  auto bad = [&](const std::string& what) { return FileError(fmt::format("{}:{}: {}", path, k + 1, what)); };
  if (lines.empty()) throw FileError(fmt::format("{}: empty file (a LAMMPS data file starts with a title line)", path));

  PackingData d;
  double gamma_title = std::nan("");
  {
    const auto w = words(lines[0]);
    for (std::size_t j = 0; j + 1 < w.size(); ++j) {
      if (w[j] != "jamrheo") continue;
      for (std::size_t m = j + 1; m + 1 < w.size(); m += 2) {
        double v = 0.0;
        if (!parse_double(w[m + 1], v)) break;
        if (w[m] == "alpha") d.alpha = v;
        if (w[m] == "gamma") gamma_title = v;
      }
    }
    if (!(d.alpha >= 2.0)) throw FileError(fmt::format("{}:1: jamrheo alpha = {} (allowed: >= 2)", path, d.alpha));
  }
  long n_atoms = -1;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0, xy = 0;
  bool have_x = false, have_y = false;
  // The header: up to the first section name.
  for (k = 1; k < lines.size(); ++k) {
    const auto w = words(split_comment(lines[k]).first);
    if (w.empty()) continue;
    double a = 0, b = 0, c = 0;
    if (w.size() == 2 && w[1] == "atoms") {
      if (!parse_double(w[0], a) || a < 2 || a > 1e12 || a != std::floor(a))
        throw bad("'<N> atoms' needs an integer N, 2 <= N <= 1e12");
      n_atoms = static_cast<long>(a);
    } else if (w.size() == 4 && w[2] == "xlo" && w[3] == "xhi") {
      if (!parse_double(w[0], xlo) || !parse_double(w[1], xhi) || !(xhi > xlo)) throw bad("'xlo xhi' needs xhi > xlo");
      have_x = true;
    } else if (w.size() == 4 && w[2] == "ylo" && w[3] == "yhi") {
      if (!parse_double(w[0], ylo) || !parse_double(w[1], yhi) || !(yhi > ylo)) throw bad("'ylo yhi' needs yhi > ylo");
      have_y = true;
    } else if (w.size() == 6 && w[3] == "xy" && w[4] == "xz" && w[5] == "yz") {
      if (!parse_double(w[0], xy) || !parse_double(w[1], b) || !parse_double(w[2], c))
        throw bad("'xy xz yz' needs three numbers");
      if (b != 0.0 || c != 0.0) throw bad("a 2D packing has no xz or yz tilt (both must be 0)");
    } else if ((w.size() == 4 && w[2] == "zlo" && w[3] == "zhi") || (w.size() >= 2 && w.back() == "types")) {
      // the z extent of a 2D system is free; atom (bond, ...) types are labels here
    } else if (std::isalpha(static_cast<unsigned char>(w[0][0]))) {
      break;  // a section
    } else {
      throw bad(fmt::format("'{}' is not a header line this reader knows", lines[k]));
    }
  }
  if (n_atoms < 0) throw FileError(fmt::format("{}: no '<N> atoms' header line", path));
  if (static_cast<std::size_t>(n_atoms) > lines.size())
    throw FileError(
        fmt::format("{}: {} atoms in the header, but the file has only {} lines", path, n_atoms, lines.size()));
  if (!have_x || !have_y) throw FileError(fmt::format("{}: no 'xlo xhi' or 'ylo yhi' header line", path));
  const double Lx = xhi - xlo, Ly = yhi - ylo;
  // The accumulated strain: the title's, when it gives this tilt (mod Lx, to rounding).
  double gamma = xy / Ly;
  if (std::isfinite(gamma_title)) {
    const double off = std::remainder(gamma_title * Ly - xy, Lx);
    if (std::abs(off) <= 1e-9 * Lx) gamma = gamma_title;
  }
  d.state.box = geometry::LeesEdwardsBox(Lx, Ly, gamma);

  std::vector<std::size_t> disk_line(static_cast<std::size_t>(n_atoms), 0);
  d.state.pos.assign(static_cast<std::size_t>(n_atoms), Vec2(0.0, 0.0));
  d.state.radius.assign(static_cast<std::size_t>(n_atoms), 0.0);
  bool have_atoms = false;
  while (k < lines.size()) {
    const auto [body, comment] = split_comment(lines[k]);
    const auto w = words(body);
    if (w.empty()) {
      ++k;
      continue;
    }
    const std::string section = w.size() == 1 ? w[0] : body;
    long rows = n_atoms;
    if (section == "Atoms") {
      const auto style = words(comment);
      if (!style.empty() && style[0] != "sphere")
        throw bad(fmt::format("atom style '{}' (this reader takes sphere: id type diameter density x y z)", style[0]));
      have_atoms = true;
    } else if (section != "Velocities") {
      throw bad(fmt::format("section '{}' (this reader takes Atoms, in style sphere, and Velocities)", section));
    }
    ++k;
    for (long read = 0; read < rows && k < lines.size(); ++k) {
      const auto v = words(split_comment(lines[k]).first);
      if (v.empty()) continue;
      ++read;
      if (section != "Atoms") continue;  // a packing is at rest: velocities are not read
      if (v.size() != 7 && v.size() != 10) throw bad("expected 'id type diameter density x y z [ix iy iz]'");
      double id = 0, diameter = 0, x = 0, y = 0, z = 0, unused = 0;
      if (!parse_double(v[0], id) || id < 1 || id > static_cast<double>(n_atoms) || id != std::floor(id))
        throw bad(fmt::format("atom id '{}' (allowed: 1 to {})", v[0], n_atoms));
      if (!parse_double(v[2], diameter) || !(diameter > 0)) throw bad("the diameter must be > 0");
      if (!parse_double(v[3], unused) || !parse_double(v[4], x) || !parse_double(v[5], y) || !parse_double(v[6], z))
        throw bad("density, x, y and z must be finite numbers");
      if (z != 0.0) throw bad(fmt::format("z = {} (a 2D packing has z = 0)", z));
      const auto i = static_cast<std::size_t>(id) - 1;
      if (disk_line[i] != 0) throw bad(fmt::format("atom id {} is given twice", v[0]));
      disk_line[i] = k + 1;
      d.state.pos[i] = Vec2(x - xlo, y - ylo);
      d.state.radius[i] = 0.5 * diameter;
    }
  }
  if (!have_atoms) throw FileError(fmt::format("{}: no 'Atoms # sphere' section", path));
  for (std::size_t i = 0; i < disk_line.size(); ++i)
    if (disk_line[i] == 0)
      throw FileError(
          fmt::format("{}: atom {} of the {} in the header is missing from the Atoms section", path, i + 1, n_atoms));
  finish_import(d, path, disk_line);
  return d;
}

}  // namespace jamrheo::io
