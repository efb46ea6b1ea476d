#include "jamrheo/io/packing_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/version.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/physics/packing.hpp"

namespace jamrheo::io {
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double seconds_since(const std::string& utc) {
  std::tm tm{};
  const char* end = strptime(utc.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  if (end == nullptr || *end != '\0') return std::nan("");
  return std::difftime(std::time(nullptr), timegm(&tm));
}

namespace {

std::vector<double> flatten(const Vec2Array& v) {
  std::vector<double> out;
  out.reserve(2 * v.size());
  for (const auto& x : v) {
    out.push_back(x.x());
    out.push_back(x.y());
  }
  return out;
}

}  // namespace

void write_meta(Hdf5File& f, const Meta& meta) {
  f.create_group("/meta");
  f.set_attr("/meta", "software_version", software_version());
  f.set_attr("/meta", "library_versions", library_versions());
  f.set_attr("/meta", "units", "contact stiffness k0 = 1, time tau0 = 1, mean particle diameter = 1");
  f.set_attr("/meta", "seed", meta.seed);
  f.set_attr("/meta", "argv", meta.argv);
  f.set_attr("/meta", "protocol", meta.protocol);
  f.set_attr("/meta", "protocol_file", meta.protocol_file);
  const std::string now = utc_now();
  f.set_attr("/meta", "created", meta.created.empty() ? now : meta.created);
  f.set_attr("/meta", "written", now);
}

void write_packing_group(Hdf5File& f, const std::string& group, const State& s, double alpha) {
  const auto n = static_cast<std::uint64_t>(s.size());
  f.create_group(group);
  f.set_attr(group, "N", static_cast<std::int64_t>(n));
  f.set_attr(group, "Lx", s.box.Lx());
  f.set_attr(group, "Ly", s.box.Ly());
  f.set_attr(group, "gamma", s.box.gamma());
  f.set_attr(group, "alpha", alpha);
  f.write(group + "/position", flatten(s.pos), {n, 2}, "mean diameter",
          "disk centres in the primary box [0, Lx) x [0, Ly)");
  f.write(group + "/radius", s.radius, {n}, "mean diameter", "disk radii");
  Vec2Array vel = s.vel;
  vel.resize(s.size(), Vec2::Zero());
  std::vector<double> omega = s.omega;
  omega.resize(s.size(), 0.0);
  f.write(group + "/velocity", flatten(vel), {n, 2}, "mean diameter / tau0", "lab-frame velocities");
  f.write(group + "/omega", omega, {n}, "1 / tau0", "spins");
}

void write_packing(const std::string& path, const State& s, double alpha, const Summary* summary, const Meta& meta) {
  write_atomically(path, [&](Hdf5File& f) {
    f.set_attr("/", "schema", "jamrheo/packing");
    f.set_attr("/", "schema_version", kPackingSchemaVersion);
    write_meta(f, meta);
    write_packing_group(f, "/packing", s, alpha);
    if (summary != nullptr) {
      const auto n = static_cast<std::uint64_t>(s.size());
      f.create_group("/summary");
      for (const auto& kv : summary->values)
        std::visit([&](auto x) { f.set_attr("/summary", kv.first, x); }, kv.second);
      if (!summary->rattler.empty())
        f.write("/summary/rattler", summary->rattler, {n}, "", "1 for rattlers (fewer than 3 contacts, recursively)");
    }
  });
}

void write_atomically(const std::string& path, const std::function<void(Hdf5File&)>& body) {
  const std::string tmp = path + ".part";
  try {
    {
      Hdf5File f(tmp, Hdf5File::Mode::kCreate);
      body(f);
      f.close();
    }
    // On disk before it replaces the previous file: a crash now leaves one or the other whole.
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
      const int err = errno;
      if (fd >= 0) ::close(fd);
      throw FileError(fmt::format("{}: cannot write the output ({})", path, std::strerror(err)));
    }
    ::close(fd);
    std::filesystem::rename(tmp, path);
  } catch (const std::filesystem::filesystem_error& e) {
    std::remove(tmp.c_str());
    throw FileError(fmt::format("{}: cannot write the output ({})", path, e.code().message()));
  } catch (const FileError& e) {
    std::remove(tmp.c_str());
    throw FileError(fmt::format("{}; {} is left as it was", e.what(), path));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

State read_packing_group(const Hdf5File& f, const std::string& group, double* alpha) {
  const std::string& path = f.path();
  const auto n = f.attr_int(group, "N");
  if (n < 2) throw FileError(fmt::format("{}: {} N = {} (need N >= 2)", path, group, n));
  if (alpha) *alpha = f.attr_double(group, "alpha");
  State st;
  std::vector<std::uint64_t> dims;
  const auto pos = f.read_doubles(group + "/position", &dims);
  if (dims.size() != 2 || dims[0] != static_cast<std::uint64_t>(n) || dims[1] != 2)
    throw FileError(fmt::format("{}: {}/position has the wrong shape (expected {} x 2)", path, group, n));
  st.radius = f.read_doubles(group + "/radius", &dims);
  if (dims.size() != 1 || dims[0] != static_cast<std::uint64_t>(n))
    throw FileError(
        fmt::format("{}: {}/radius has {} entries, {} N = {}", path, group, dims.empty() ? 0 : dims[0], group, n));
  const double Lx = f.attr_double(group, "Lx"), Ly = f.attr_double(group, "Ly"), gamma = f.attr_double(group, "gamma");
  if (!(Lx > 0.0 && Ly > 0.0 && std::isfinite(Lx) && std::isfinite(Ly) && std::isfinite(gamma)))
    throw FileError(fmt::format("{}: {} box Lx = {}, Ly = {}, gamma = {} (need finite Lx > 0, Ly > 0 and gamma)", path,
                                group, Lx, Ly, gamma));
  st.box = geometry::LeesEdwardsBox(Lx, Ly, gamma);
  const auto un = static_cast<std::size_t>(n);
  st.pos.resize(un);
  for (std::size_t i = 0; i < un; ++i) {
    st.pos[i] = Vec2(pos[2 * i], pos[2 * i + 1]);
    if (!physics::near_box(st.box, st.pos[i]) || !(st.radius[i] > 0.0) || !(st.radius[i] < Lx + Ly))
      throw FileError(
          fmt::format("{}: {} disk {} at ({}, {}) with radius {} (need positions near the {} x {} box and "
                      "a radius > 0)",
                      path, group, i, st.pos[i].x(), st.pos[i].y(), st.radius[i], Lx, Ly));
  }
  if (const auto c = physics::find_coincident_pair(st))
    throw FileError(
        fmt::format("{}: {} disks {} and {} are {:.3g} apart, closer than {} of their radius sum "
                    "(coincident disks have no contact direction)",
                    path, group, c->i, c->j, c->r, physics::kMinCentreSeparation));
  st.set_at_rest();
  if (f.exists(group + "/velocity")) {
    const auto vel = f.read_doubles(group + "/velocity", &dims);
    if (vel.size() != 2 * un) throw FileError(fmt::format("{}: {}/velocity has the wrong size", path, group));
    for (std::size_t i = 0; i < un; ++i) st.vel[i] = Vec2(vel[2 * i], vel[2 * i + 1]);
  }
  if (f.exists(group + "/omega")) {
    st.omega = f.read_doubles(group + "/omega", &dims);
    if (st.omega.size() != un) throw FileError(fmt::format("{}: {}/omega has the wrong size", path, group));
  }
  return st;
}

Meta read_meta(const Hdf5File& f) {
  Meta m;
  if (f.exists("/meta")) {
    if (f.has_attr("/meta", "argv")) m.argv = f.attr_string("/meta", "argv");
    if (f.has_attr("/meta", "protocol")) m.protocol = f.attr_string("/meta", "protocol");
    if (f.has_attr("/meta", "protocol_file")) m.protocol_file = f.attr_string("/meta", "protocol_file");
    if (f.has_attr("/meta", "seed")) m.seed = f.attr_int("/meta", "seed");
    if (f.has_attr("/meta", "created")) m.created = f.attr_string("/meta", "created");
    if (f.has_attr("/meta", "written")) m.written = f.attr_string("/meta", "written");
  }
  return m;
}

std::string schema_of(const std::string& path) {
  const Hdf5File f(path, Hdf5File::Mode::kRead);
  return f.has_attr("/", "schema") ? f.attr_string("/", "schema") : "";
}

RunStamp read_run_stamp(const std::string& path) {
  const Hdf5File f(path, Hdf5File::Mode::kRead);
  RunStamp r;
  r.schema = f.has_attr("/", "schema") ? f.attr_string("/", "schema") : "";
  // A run's group is named after its schema ("jamrheo/startup" -> /startup) and holds its status.
  const std::string group = r.schema.rfind("jamrheo/", 0) == 0 ? r.schema.substr(7) : "";
  if (!group.empty() && group != "/packing" && f.exists(group) && f.has_attr(group, "status"))
    r.status = f.attr_string(group, "status");
  const Meta m = read_meta(f);
  r.created = m.created;
  r.written = m.written;
  return r;
}

PackingData read_packing(const std::string& path) {
  Hdf5File f(path, Hdf5File::Mode::kRead);
  if (!f.has_attr("/", "schema") || f.attr_string("/", "schema") != "jamrheo/packing")
    throw FileError(fmt::format("{}: not a jamrheo packing file (attribute /schema is not 'jamrheo/packing')", path));
  const auto version = f.attr_int("/", "schema_version");
  if (version != kPackingSchemaVersion)
    throw FileError(fmt::format("{}: packing schema version {} is not supported (this build reads version {})", path,
                                version, kPackingSchemaVersion));
  PackingData d;
  d.state = read_packing_group(f, "/packing", &d.alpha);
  d.meta = read_meta(f);
  if (f.exists("/summary")) {
    std::map<std::string, double> m;
    for (const char* key : {"pressure_target", "p", "phi", "z", "delta_z", "energy", "max_force", "max_force_rel",
                            "sigma_xy", "G0", "G_affine", "seconds"})
      if (f.has_attr("/summary", key)) m[key] = f.attr_double("/summary", key);
    for (const char* key : {"n_rattlers", "fire_iterations", "newton_iterations"})
      if (f.has_attr("/summary", key)) m[key] = static_cast<double>(f.attr_int("/summary", key));
    d.summary = m;
  }
  return d;
}

}  // namespace jamrheo::io
