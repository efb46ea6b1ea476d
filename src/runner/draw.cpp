#include "jamrheo/runner/draw.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/quasistatic_file.hpp"
#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::runner {
namespace {

using PairList = std::vector<std::pair<std::int32_t, std::int32_t>>;

/// The contacts of `s`, sorted (protocol::diff_contacts compares two such lists).
PairList contacts_of(const State& s) {
  neighbor::VerletCache nl;
  nl.update(s);
  PairList out;
  for (const auto& p : physics::contact_pairs(s, nl.list())) out.emplace_back(p.i, p.j);
  return out;
}

/// A segment from disk i along d (to the minimum image of disk j).
void add_segment(io::Segments& seg, const State& s, std::int32_t i, std::int32_t j, const Vec2& d) {
  const auto a = static_cast<std::size_t>(i);
  seg.i.push_back(i);
  seg.j.push_back(j);
  seg.x0.push_back(s.pos[a].x());
  seg.y0.push_back(s.pos[a].y());
  seg.x1.push_back(s.pos[a].x() + d.x());
  seg.y1.push_back(s.pos[a].y() + d.y());
}

/// A segment from disk i to the minimum image of disk j, with its kind.
void add_change(io::Segments& seg, const State& s, std::int32_t i, std::int32_t j, std::int64_t kind) {
  add_segment(seg, s, i, j,
              s.box.separation(s.pos[static_cast<std::size_t>(i)], s.pos[static_cast<std::size_t>(j)]).dr);
  seg.kind.push_back(kind);
}

/// The disks, their images across the faces, rattlers and the contacts with their forces.
io::Drawing draw_state(const State& s, double alpha) {
  io::Drawing d;
  d.Lx = s.box.Lx();
  d.Ly = s.box.Ly();
  d.offset = s.box.offset();
  d.gamma = s.box.gamma();
  d.time = s.time;
  d.alpha = alpha;
  neighbor::VerletCache nl;
  nl.update(s);
  const auto net = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
  for (std::size_t i = 0; i < s.size(); ++i) {
    d.x.push_back(s.pos[i].x());
    d.y.push_back(s.pos[i].y());
    d.radius.push_back(s.radius[i]);
    d.rattler.push_back(net.rattler[i] ? 1 : 0);
    // Images one box up or down (shifted by the offset) and left or right that reach into the box.
    for (int n = -1; n <= 1; ++n)
      for (int m = -2; m <= 2; ++m) {
        if (n == 0 && m == 0) continue;
        const Vec2 r = s.box.image_position(s.pos[i], n, m);
        const double R = s.radius[i];
        if (r.x() + R <= 0 || r.x() - R >= d.Lx || r.y() + R <= 0 || r.y() - R >= d.Ly) continue;
        d.image_x.push_back(r.x());
        d.image_y.push_back(r.y());
        d.image_radius.push_back(R);
        d.image_of.push_back(static_cast<std::int64_t>(i));
      }
  }
  const physics::PowerLawContact law{alpha, 1.0};
  physics::for_each_contact(s, nl.list(), [&](const physics::Contact& c) {
    add_segment(d.contacts, s, c.i, c.j, c.dr);
    d.contacts.value.push_back(law.force(c.delta));
  });
  return d;
}

/// The contacts made and broken between `packing` and `s`.
void add_net_changes(io::Drawing& d, const State& packing, const State& s) {
  const auto changed = protocol::diff_contacts(contacts_of(packing), contacts_of(s));
  for (const auto& [i, j] : changed.made) add_change(d.changes, s, i, j, 1);
  for (const auto& [i, j] : changed.broken) add_change(d.changes, s, i, j, -1);
}

/// u = r - (r0 + gamma y0 x): the non-affine displacement at imposed strain gamma, as the
/// minimum image in the drawn box (|u| < half the box).
void add_displacements(io::Drawing& d, const State& packing, const State& s, double gamma) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec2& r0 = packing.pos[i];
    const Vec2 u = s.box.separation(Vec2(r0.x() + gamma * r0.y(), r0.y()), s.pos[i]).dr;
    d.ux.push_back(u.x());
    d.uy.push_back(u.y());
  }
}

/// The stored frame nearest `time` (a strain for quasistatic runs).
const protocol::Frame& nearest_frame(const std::vector<protocol::Frame>& frames, double time, const std::string& file) {
  if (frames.empty())
    throw FileError(
        fmt::format("{}: the run stored no frames to draw at {} (run it with --frame-every K)", file, time));
  const auto* best = &frames.front();
  for (const auto& fr : frames)
    if (std::abs(fr.state.time - time) < std::abs(best->state.time - time)) best = &fr;
  return *best;
}

/// A quasistatic file: its packing, or a stored frame (the last by default).
io::Drawing draw_quasistatic(const std::string& file, const DrawOptions& o) {
  if (o.events_t_max > o.events_t_min)
    throw InputError(fmt::format("{}: --events windows a time; a quasistatic run has strain steps instead", file));
  const auto q = io::read_quasistatic_frames(file);
  const State& packing = q.packing;
  const auto& frames = q.frames;
  const double alpha = q.alpha;
  if (o.at == "start") {
    if (o.displacements) throw InputError(fmt::format("{}: --at start has no displacements (it is the start)", file));
    auto d = draw_state(packing, alpha);
    d.source = file;
    d.what = "quasistatic shear: the packing at gamma = 0";
    return d;
  }
  if (frames.empty())
    throw FileError(fmt::format("{}: the run stored no frames to draw (run it with --frame-every K)", file));
  const auto& fr = o.time >= 0.0 ? nearest_frame(frames, o.time, file) : frames.back();
  auto d = draw_state(fr.state, alpha);
  d.source = file;
  d.what = fmt::format("quasistatic shear at gamma = {:.4g} (step {}, frame {} of {})", fr.state.time, fr.sample,
                       &fr - frames.data(), frames.size());
  add_net_changes(d, packing, fr.state);
  if (o.displacements) add_displacements(d, packing, fr.state, fr.state.time);
  return d;
}

}  // namespace

const protocol::Binder<DrawOptions>& draw_key_binder() {
  using D = DrawOptions;
  static const auto b =
      protocol::Binder<D>()
          .text("at", &D::at, "a run's last state (its checkpoint) or its start")
          .real("time", &D::time, -1, 1e308, "tau0",
                "a run's stored frame nearest this time (the strain for quasistatic runs; runs with frame_every); -1: "
                "none")
          // One key, T1:T2, for the window's two ends.
          .custom(protocol::text_key("events", "",
                                     "T1:T2: the pairs whose contact made or broke at times in [T1, T2] (tau0) instead "
                                     "of the net changes since the start"),
                  [](D& d) { return std::tie(d.events_t_min, d.events_t_max); },
                  [](const protocol::Options& o, const std::string& k, const std::string&) {
                    const std::string w = o.get_string(k);
                    return w.empty() ? std::pair<double, double>{0.0, 0.0} : parse_time_window(w, "--events");
                  });
  return b;
}

protocol::Options draw_keys() { return protocol::Options("draw", draw_key_binder().specs()); }

DrawOptions draw_from(const protocol::Options& k) {
  DrawOptions o;
  draw_key_binder().resolve(k, o, "draw options");
  return o;
}

std::pair<double, double> parse_time_window(const std::string& text, const std::string& what) {
  const auto colon = text.find(':');
  double a = -1, b = -1;
  try {
    if (colon != std::string::npos) {
      std::size_t ua = 0, ub = 0;
      a = std::stod(text.substr(0, colon), &ua);
      b = std::stod(text.substr(colon + 1), &ub);
      if (ua != colon || ub != text.size() - colon - 1) a = b = -1;
    }
  } catch (const std::exception&) {
    a = b = -1;
  }
  if (!(a >= 0.0 && b > a && std::isfinite(b)))
    throw InputError(fmt::format("{} = '{}' (allowed: T1:T2 with 0 <= T1 < T2, in tau0)", what, text));
  return {a, b};
}

io::Drawing drawing(const std::string& file, const DrawOptions& o) {
  const bool window = o.events_t_max > o.events_t_min;
  if (o.time >= 0.0 && o.at == "start")
    throw InputError("--time picks a frame of the run; it cannot go with --at start");
  if (o.at != "last" && o.at != "start") throw InputError(fmt::format("--at = '{}' (allowed: last, start)", o.at));
  const std::string schema = io::schema_of(file);
  if (schema == "jamrheo/packing") {
    if (o.displacements || window || o.time >= 0.0)
      throw InputError(
          fmt::format("{}: a packing has no frames, displacements or events to draw (it is its own start)", file));
    const auto p = io::read_packing(file);
    auto d = draw_state(p.state, p.alpha);
    d.source = file;
    d.what = "packing";
    return d;
  }
  if (schema == "jamrheo/quasistatic") return draw_quasistatic(file, o);
  if (!io::is_relax_schema(schema))
    throw FileError(fmt::format("{}: schema '{}' is not drawn (allowed: jamrheo/packing, {}, jamrheo/quasistatic)",
                                file, schema, io::relax_schema_names()));
  const auto r = io::read_relax(file);
  const protocol::Loading& loading = r.run.options.loading;
  const bool creep = loading.strain_is_unknown();
  if (o.at == "start") {
    if (o.displacements || window)
      throw InputError(
          fmt::format("{}: --at start has no displacements or events (it is the start); draw them --at last", file));
    auto d = draw_state(r.packing, r.alpha);
    d.source = file;
    d.what = loading.start_text();
    return d;
  }
  // The run's scene (spins, the strain) from the options it ran with.
  protocol::Options keys = loading.keys();
  keys.load_text(r.meta.protocol, file + ":/meta/protocol");
  auto opt = protocol::relax_from(keys, file);
  opt.loading = loading;
  State s;
  double t = r.run.t;
  double gamma = 0.0;  // the strain at t
  std::string which(name(r.run.status));
  if (o.time >= 0.0) {
    const auto* best = &nearest_frame(r.run.frames, o.time, file);
    s = best->state;
    t = s.time;
    // Creep's strain is the unknown, which the frame's box holds.
    gamma = creep ? s.box.gamma() - r.packing.box.gamma() : loading.strain_at(t);
    which = fmt::format("frame {} of {}", best - r.run.frames.data(), r.run.frames.size());
  } else {
    if (r.run.y.size() == 0)
      throw FileError(fmt::format("{}: has no /checkpoint (the run's last state) to draw", file));
    const physics::PowerLawContact law{r.alpha, 1.0};
    integrate::Dynamics dyn(r.packing, law, loading.initial_strain(), opt.scene);
    loading.drive(dyn, t);
    if (r.run.y.size() != dyn.size())
      throw FileError(
          fmt::format("{}: /checkpoint holds {} unknowns, the run's scene {}", file, r.run.y.size(), dyn.size()));
    s = dyn.state(t, r.run.y.data());
    gamma = creep ? dyn.strain(t, r.run.y.data()) : loading.strain_at(t);
  }
  auto d = draw_state(s, r.alpha);
  d.source = file;
  d.what = fmt::format("{} at t = {:.4g} tau0, strain {:.4g} ({})", loading.what(), t, gamma, which);
  if (window) {
    // The pairs that crossed in the window, with the kind of their last crossing there.
    std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> last;
    for (const auto& e : r.run.events)
      if (e.t >= o.events_t_min && e.t <= o.events_t_max) last[{e.i, e.j}] = e.kind;
    for (const auto& [pair, kind] : last) add_change(d.changes, s, pair.first, pair.second, kind);
    d.what += fmt::format("; events at {:.4g} <= t <= {:.4g}", o.events_t_min, o.events_t_max);
  } else {
    add_net_changes(d, r.packing, s);
  }
  if (o.displacements) add_displacements(d, r.packing, s, gamma);
  return d;
}

}  // namespace jamrheo::runner
