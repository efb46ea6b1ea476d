#include "jamrheo/io/extxyz.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/text_packing.hpp"

namespace jamrheo::io {

void write_extxyz(const std::string& path, const std::vector<XyzFrame>& frames, double alpha) {
  if (frames.empty()) throw InputError(fmt::format("{}: no frames to write", path));
  std::string t;
  for (const auto& f : frames) {
    const auto& s = f.state;
    const auto& box = s.box;
    const double r_min = s.radius.empty() ? 0.0 : *std::min_element(s.radius.begin(), s.radius.end());
    t += fmt::format("{}\n", s.size());
    t += fmt::format(
        "Lattice=\"{:.17g} 0 0 {:.17g} {:.17g} 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3:forces:R:3 "
        "pbc=\"T T F\" Time={:.17g} gamma={:.17g} alpha={:.17g}\n",
        box.Lx(), box.offset(), box.Ly(), f.time, box.gamma(), alpha);
    for (std::size_t i = 0; i < s.size(); ++i)
      t += fmt::format("{} {:.17g} {:.17g} 0 {:.17g} {:.17g} {:.17g} 0 {:.17g} {:.17g} 0\n",
                       s.radius[i] > r_min ? "B" : "A", s.pos[i].x(), s.pos[i].y(), s.radius[i],
                       s.vel.empty() ? 0.0 : s.vel[i].x(), s.vel.empty() ? 0.0 : s.vel[i].y(),
                       f.force.empty() ? 0.0 : f.force[i].x(), f.force.empty() ? 0.0 : f.force[i].y());
  }
  write_text_atomically(path, t);
}

}  // namespace jamrheo::io
