#pragma once
// What `jamrheo draw` draws, as data (schema jamrheo/drawing): written next to the picture, read
// by src/analysis/draw.py, and by tests that check the picture's content without its pixels.
//   /  attrs  schema, schema_version, source (the file drawn), what (e.g. "relaxation at t = 1e5"),
//             Lx, Ly, offset (Lees–Edwards, gamma Ly mod Lx), gamma, time, alpha
//   /disks/x, y, radius, rattler        every disk in the primary box [0, Lx) x [0, Ly)
//   /images/x, y, radius, of            disks crossing a face, drawn again where their images sit
//   /contacts/i, j, x0, y0, x1, y1, force   one segment per contact, from i to j's minimum image
//   /changes/i, j, kind, x0, y0, x1, y1     contacts made (+1) and broken (-1) since the start
//   /displacement/ux, uy                non-affine displacement of each disk since the start
// Units: mean diameter; forces in k0.
#include <cstdint>
#include <string>
#include <vector>

namespace jamrheo::io {

inline constexpr std::int64_t kDrawingSchemaVersion = 1;

struct Segments {
  std::vector<std::int64_t> i, j, kind;
  std::vector<double> x0, y0, x1, y1, value;
};

struct Drawing {
  std::string source, what;
  double Lx = 0, Ly = 0, offset = 0, gamma = 0, time = 0, alpha = 2;
  std::vector<double> x, y, radius;
  std::vector<std::int64_t> rattler;
  std::vector<double> image_x, image_y, image_radius;
  std::vector<std::int64_t> image_of;
  Segments contacts;           ///< value: the contact force
  Segments changes;            ///< kind: +1 made, -1 broken
  std::vector<double> ux, uy;  ///< empty: not drawn
};

void write_drawing(const std::string& path, const Drawing& d);

}  // namespace jamrheo::io
