#include "jamrheo/io/h5md.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/version.hpp"

namespace jamrheo::io {
namespace {

constexpr const char* kAll = "/particles/all";

/// A time-dependent H5MD element: step, time and value.
void element(Hdf5File& f, const std::string& g, const std::vector<std::int64_t>& step, const std::vector<double>& time,
             const std::vector<double>& value, const std::vector<std::uint64_t>& dims, const char* unit,
             const char* time_unit) {
  f.create_group(g);
  const auto nf = static_cast<std::uint64_t>(step.size());
  f.write(g + "/step", step, {nf});
  f.write(g + "/time", time, {nf});
  if (time_unit != nullptr) f.set_attr(g + "/time", "unit", time_unit);
  f.write(g + "/value", value, dims);
  f.set_attr(g + "/value", "unit", unit);
}

}  // namespace

void write_frames(Hdf5File& f, const std::string& group, const std::vector<protocol::Frame>& frames,
                  const std::vector<std::int64_t>& step, bool spins, const char* time_unit) {
  if (frames.empty()) return;
  f.create_group("/h5md");
  f.set_attr("/h5md", "version", std::vector<std::int64_t>{1, 1});
  f.create_group("/h5md/author");
  const char* user = std::getenv("USER");
  f.set_attr("/h5md/author", "name", user != nullptr && *user != '\0' ? user : "unknown");
  f.create_group("/h5md/creator");
  f.set_attr("/h5md/creator", "name", "jamrheo");
  f.set_attr("/h5md/creator", "version", software_version());
  if (!f.exists("/particles")) f.create_group("/particles");
  f.create_group(kAll);
  const std::string all = kAll;
  f.create_group(all + "/box");
  f.set_attr(all + "/box", "dimension", std::int64_t{2});
  f.set_attr(all + "/box", "boundary", std::vector<std::string>{"periodic", "periodic"});
  f.set_attr(all + "/box", "lees_edwards",
             "edges rows are (Lx, 0) and (s, Ly): the image one box up sits at (x + s, y + Ly), s = gamma Ly mod Lx");
  const std::size_t n = frames.front().state.size();
  const auto nf = static_cast<std::uint64_t>(frames.size());
  std::vector<std::int64_t> sample;
  std::vector<double> time, box_gamma, edges, pos, vel, omega;
  for (const auto& fr : frames) {
    const State& s = fr.state;
    if (s.size() != n) throw InputError("H5MD frames of different sizes");
    sample.push_back(fr.sample);
    time.push_back(s.time);
    box_gamma.push_back(s.box.gamma());
    edges.insert(edges.end(), {s.box.Lx(), 0.0, s.box.offset(), s.box.Ly()});
    for (std::size_t i = 0; i < n; ++i) {
      pos.insert(pos.end(), {s.pos[i].x(), s.pos[i].y()});
      vel.insert(vel.end(), {s.vel[i].x(), s.vel[i].y()});
      if (spins) omega.push_back(s.omega[i]);
    }
  }
  element(f, all + "/box/edges", step, time, edges, {nf, 2, 2}, "mean diameter", time_unit);
  element(f, all + "/position", step, time, pos, {nf, n, 2}, "mean diameter", time_unit);
  element(f, all + "/velocity", step, time, vel, {nf, n, 2}, "mean diameter / tau0", time_unit);
  if (spins) element(f, all + "/angular_velocity", step, time, omega, {nf, n}, "1 / tau0", time_unit);
  f.write(all + "/radius", frames.front().state.radius, {n});
  f.set_attr(all + "/radius", "unit", "mean diameter");
  f.write(group + "/frame_sample", sample, {nf}, "", "the output or strain step of each frame in /particles/all");
  f.write(group + "/frame_gamma", box_gamma, {nf}, "",
          "the Lees-Edwards strain of each frame's box (the packing's plus the imposed strain)");
}

bool has_frames(const Hdf5File& f, const std::string& group) { return f.exists(group + "/frame_sample"); }

std::vector<protocol::Frame> read_frames(const Hdf5File& f, const std::string& group, const State& packing,
                                         double gamma_dot, std::size_t n_outputs) {
  std::vector<protocol::Frame> out;
  if (!has_frames(f, group)) return out;
  const std::string all = kAll;
  const std::size_t n = packing.size();
  const auto sample = f.read_ints(group + "/frame_sample");
  const auto box_gamma = f.read_doubles(group + "/frame_gamma");
  const auto time = f.read_doubles(all + "/position/time");
  const std::size_t nf = sample.size();
  std::vector<std::uint64_t> dp, dv, de, dw;
  const auto pos = f.read_doubles(all + "/position/value", &dp);
  const auto vel = f.read_doubles(all + "/velocity/value", &dv);
  const auto edges = f.read_doubles(all + "/box/edges/value", &de);
  const bool spins = f.exists(all + "/angular_velocity");
  const auto omega = spins ? f.read_doubles(all + "/angular_velocity/value", &dw) : std::vector<double>{};
  const std::vector<std::uint64_t> want{nf, n, 2};
  if (box_gamma.size() != nf || time.size() != nf || dp != want || dv != want ||
      de != std::vector<std::uint64_t>{nf, 2, 2} || (spins && dw != std::vector<std::uint64_t>{nf, n}))
    throw FileError(fmt::format("{}: {}/frame_sample and the {} datasets do not hold {} frames of {} disks", f.path(),
                                group, all, nf, n));
  for (std::size_t k = 0; k < nf; ++k) {
    if (sample[k] < 0 || static_cast<std::size_t>(sample[k]) >= n_outputs)
      throw FileError(fmt::format("{}: frame {} is of output {} (the file has {})", f.path(), k, sample[k], n_outputs));
    protocol::Frame frame;
    frame.sample = sample[k];
    State& s = frame.state;
    s = packing;
    s.time = time[k];
    s.box = geometry::LeesEdwardsBox(edges[4 * k], edges[4 * k + 3], box_gamma[k], gamma_dot);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t o = 2 * (k * n + i);
      s.pos[i] = Vec2(pos[o], pos[o + 1]);
      s.vel[i] = Vec2(vel[o], vel[o + 1]);
      s.omega[i] = spins ? omega[k * n + i] : 0.0;
    }
    out.push_back(std::move(frame));
  }
  return out;
}

}  // namespace jamrheo::io
