#include "jamrheo/io/drawing_file.hpp"

#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/io/packing_file.hpp"

namespace jamrheo::io {

void write_drawing(const std::string& path, const Drawing& d) {
  write_atomically(path, [&](Hdf5File& f) {
    f.set_attr("/", "schema", "jamrheo/drawing");
    f.set_attr("/", "schema_version", kDrawingSchemaVersion);
    f.set_attr("/", "source", d.source);
    f.set_attr("/", "what", d.what);
    f.set_attr("/", "Lx", d.Lx);
    f.set_attr("/", "Ly", d.Ly);
    f.set_attr("/", "offset", d.offset);
    f.set_attr("/", "gamma", d.gamma);
    f.set_attr("/", "time", d.time);
    f.set_attr("/", "alpha", d.alpha);
    auto w = [&](const std::string& name, const std::vector<double>& v, const char* units, const char* what) {
      f.write(name, v, {static_cast<std::uint64_t>(v.size())}, units, what);
    };
    auto wi = [&](const std::string& name, const std::vector<std::int64_t>& v, const char* what) {
      f.write(name, v, {static_cast<std::uint64_t>(v.size())}, "", what);
    };
    f.create_group("/disks");
    w("/disks/x", d.x, "mean diameter", "x in the primary box");
    w("/disks/y", d.y, "mean diameter", "y in the primary box");
    w("/disks/radius", d.radius, "mean diameter", "radius");
    wi("/disks/rattler", d.rattler, "1 for a rattler (fewer than 3 contacts, removed recursively)");
    f.create_group("/images");
    w("/images/x", d.image_x, "mean diameter", "x of the image");
    w("/images/y", d.image_y, "mean diameter", "y of the image");
    w("/images/radius", d.image_radius, "mean diameter", "radius");
    wi("/images/of", d.image_of, "the disk (index) this is an image of");
    auto segments = [&](const std::string& g, const Segments& s, bool force, bool kind) {
      f.create_group(g);
      wi(g + "/i", s.i, "first disk");
      wi(g + "/j", s.j, "second disk");
      w(g + "/x0", s.x0, "mean diameter", "start (at disk i)");
      w(g + "/y0", s.y0, "mean diameter", "start (at disk i)");
      w(g + "/x1", s.x1, "mean diameter", "end (at the minimum image of disk j)");
      w(g + "/y1", s.y1, "mean diameter", "end (at the minimum image of disk j)");
      if (force) w(g + "/force", s.value, "k0", "contact force magnitude k(delta) delta");
      if (kind) wi(g + "/kind", s.kind, "+1 made, -1 broken since the start");
    };
    segments("/contacts", d.contacts, true, false);
    segments("/changes", d.changes, false, true);
    if (!d.ux.empty()) {
      f.create_group("/displacement");
      w("/displacement/ux", d.ux, "mean diameter", "non-affine displacement since the start, x");
      w("/displacement/uy", d.uy, "mean diameter", "non-affine displacement since the start, y");
    }
  });
}

}  // namespace jamrheo::io
