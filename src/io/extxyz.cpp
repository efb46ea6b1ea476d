#include "jamrheo/io/extxyz.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/text_packing.hpp"

namespace jamrheo::io {

void write_extxyz(const std::string& path, const std::vector<XyzFrame>& frames, double alpha) {
  if (frames.empty()) throw InputError(fmt::format("{}: no frames to write", path));
  std::string t;
  for (const auto& f : frames) {
    const auto& s = f.state;
    const auto& box = s.box;
    std::vector<double> radii = s.radius;
    std::sort(radii.begin(), radii.end());
    radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
    t += fmt::format("{}\n", s.size());
    t += fmt::format(
        "Lattice=\"{:.17g} 0 0 {:.17g} {:.17g} 0 0 0 1\" "
        "Properties=species:S:1:tags:I:1:pos:R:3:radius:R:1:velo:R:3:forces:R:3 "
        "pbc=\"T T F\" Time={:.17g} gamma={:.17g} alpha={:.17g}\n",
        box.Lx(), box.offset(), box.Ly(), f.time, box.gamma(), alpha);
    for (std::size_t i = 0; i < s.size(); ++i)
      // Species X (ASE's dummy element, which its reader maps to atomic number 0), the size in the
      // tags column: the rank of the radius, 1 the smallest (the LAMMPS data file's atom types).
      t +=
          fmt::format("X {} {:.17g} {:.17g} 0 {:.17g} {:.17g} {:.17g} 0 {:.17g} {:.17g} 0\n",
                      std::lower_bound(radii.begin(), radii.end(), s.radius[i]) - radii.begin() + 1, s.pos[i].x(),
                      s.pos[i].y(), s.radius[i], s.vel.empty() ? 0.0 : s.vel[i].x(), s.vel.empty() ? 0.0 : s.vel[i].y(),
                      f.force.empty() ? 0.0 : f.force[i].x(), f.force.empty() ? 0.0 : f.force[i].y());
  }
  write_text_atomically(path, t);
}

}  // namespace jamrheo::io
