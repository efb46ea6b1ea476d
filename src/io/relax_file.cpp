#include "jamrheo/io/relax_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <variant>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/h5md.hpp"
#include "jamrheo/io/hdf5_file.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/oscillation.hpp"
#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::io {
namespace {

template <class T, class F>
std::vector<double> column(const std::vector<T>& rows, F f) {
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(static_cast<double>(f(r)));
  return out;
}
template <class T, class F>
std::vector<std::int64_t> icolumn(const std::vector<T>& rows, F f) {
  std::vector<std::int64_t> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(static_cast<std::int64_t>(f(r)));
  return out;
}

void write_cycles(Hdf5File& f, const std::string& C, const std::vector<protocol::CycleResult>& R, double G0) {
  const auto nc = static_cast<std::uint64_t>(R.size());
  f.create_group(C);
  for (const auto& c : cycle_columns(G0)) {
    if (c.real)
      f.write(C + "/" + c.name, column(R, c.real), {nc}, c.units, c.what);
    else
      f.write(C + "/" + c.name, icolumn(R, c.count), {nc}, c.units, c.what);
  }
}

}  // namespace

void write_relax(const std::string& path, const State& packing, double alpha, const protocol::RelaxRun& run,
                 const Meta& meta) {
  write_atomically(path, [&](Hdf5File& f) {
    const protocol::Loading& loading = run.options.loading;
    const std::string schema(loading.schema());
    const std::string G = run_group(schema);
    f.set_attr("/", "schema", schema);
    f.set_attr("/", "schema_version", kRelaxSchemaVersion);
    write_meta(f, meta);
    write_packing_group(f, "/packing", packing, alpha);
    const auto& S = run.samples;
    const auto ns = static_cast<std::uint64_t>(S.size());
    f.create_group(G);
    // The imposed strain, exactly as run (the other options are in /meta/protocol).
    for (const auto& a : loading.attributes()) std::visit([&](auto v) { f.set_attr(G, a.name, v); }, a.value);
    if (loading.has_turns()) {
      const auto turns = loading.turns();
      f.write(G + "/turns", turns, {static_cast<std::uint64_t>(turns.size())}, "tau0", "times the rate reverses");
    }
    write_attributes(f, G, run_attributes(), run);
    for (const auto& c : sample_columns(loading, run.G0, packing.size())) {
      if (c.real)
        f.write(G + "/" + c.name, column(S, c.real), {ns}, c.units, c.what);
      else
        f.write(G + "/" + c.name, icolumn(S, c.count), {ns}, c.units, c.what);
    }

    if (loading.has_cycles()) write_cycles(f, G + "/cycles", protocol::cycle_results(run, packing.size()), run.G0);

    const auto& E = run.events;
    const auto ne = static_cast<std::uint64_t>(E.size());
    f.create_group("/events");
    for (const auto& c : event_columns()) {
      if (c.real)
        f.write("/events/" + c.name, column(E, c.real), {ne}, c.units, c.what);
      else
        f.write("/events/" + c.name, icolumn(E, c.count), {ne}, c.units, c.what);
    }

    std::vector<std::int64_t> frame_steps;
    for (const auto& fr : run.frames) {
      const auto k = static_cast<std::size_t>(fr.sample);
      frame_steps.push_back(k < S.size() ? S[k].steps : 0);
    }
    write_frames(f, G, run.frames, frame_steps, run.options.scene.spins);

    f.create_group("/solver");
    write_attributes(f, "/solver", solver_attributes(), run);

    if (run.y.size() > 0) {
      f.create_group("/checkpoint");
      f.set_attr("/checkpoint", "t", run.t);
      f.set_attr("/checkpoint", "last_step", run.last_step);
      f.set_attr("/checkpoint", "next_sample", static_cast<std::int64_t>(run.next_sample));
      f.write("/checkpoint/y", std::vector<double>(run.y.data(), run.y.data() + run.y.size()),
              {static_cast<std::uint64_t>(run.y.size())}, "",
              loading.strain_is_unknown() ? "unknowns u, v, w, gamma, gamma_dot (see Dynamics)"
                                          : "unknowns u, v, w (see Dynamics)");
      const auto& P = run.pairs;
      const auto np = static_cast<std::uint64_t>(P.size());
      f.write("/checkpoint/pair_i", icolumn(P, [](auto& p) { return p.i; }), {np});
      f.write("/checkpoint/pair_j", icolumn(P, [](auto& p) { return p.j; }), {np});
      f.write("/checkpoint/pair_n", icolumn(P, [](auto& p) { return p.n; }), {np});
      std::vector<double> d0;
      for (const auto& p : P) {
        d0.push_back(p.d0.x());
        d0.push_back(p.d0.y());
      }
      f.write("/checkpoint/pair_d0", d0, {np, 2});
      f.write("/checkpoint/mode", icolumn(run.modes, [](auto m) { return m; }), {np});
      f.write("/checkpoint/sliding", icolumn(run.sliding, [](auto m) { return m; }), {np});
      std::vector<double> ub;
      for (const auto& u : run.u_build) {
        ub.push_back(u.x());
        ub.push_back(u.y());
      }
      f.write("/checkpoint/u_build", ub, {static_cast<std::uint64_t>(run.u_build.size()), 2});
      if (loading.has_turns()) {
        const auto nt = static_cast<std::uint64_t>(run.turn_contacts.size());
        f.write("/checkpoint/turn_i", icolumn(run.turn_contacts, [](auto& q) { return q.first; }), {nt});
        f.write("/checkpoint/turn_j", icolumn(run.turn_contacts, [](auto& q) { return q.second; }), {nt});
      }
    }
  });
}

bool is_relax_schema(const std::string& schema) {
  for (const auto s : protocol::Loading::schemas())
    if (schema == s) return true;
  return false;
}

std::string relax_schema_names() { return fmt::format("{}", fmt::join(protocol::Loading::schemas(), ", ")); }

RelaxFile read_relax(const std::string& path) {
  Hdf5File f(path, Hdf5File::Mode::kRead);
  const std::string schema = f.has_attr("/", "schema") ? f.attr_string("/", "schema") : "";
  if (!is_relax_schema(schema))
    throw FileError(
        fmt::format("{}: not a jamrheo relaxation, start-up, reversal, oscillation or creep file (attribute /schema "
                    "is not one of {})",
                    path, relax_schema_names()));
  const std::string G = run_group(schema);
  if (f.attr_int("/", "schema_version") != kRelaxSchemaVersion)
    throw FileError(fmt::format("{}: relax schema version {} is not supported (this build reads version {})", path,
                                f.attr_int("/", "schema_version"), kRelaxSchemaVersion));
  RelaxFile d;
  d.meta = read_meta(f);
  d.packing = read_packing_group(f, "/packing", &d.alpha);
  auto& r = d.run;
  // Files written before the loading was stored whole hold the rest of it in /meta/protocol.
  std::optional<protocol::Options> stored;  // parsed once, if an attribute is missing
  auto stored_keys = [&]() -> const protocol::Options& {
    if (!stored) {
      stored = protocol::Loading::keys_of_schema(schema);
      stored->load_text(d.meta.protocol, path + ":/meta/protocol");
    }
    return *stored;
  };
  r.options.loading = protocol::Loading::from_attributes(
      schema,
      {[&](const char* key) { return f.has_attr(G, key) ? f.attr_double(G, key) : stored_keys().get_real(key); },
       [&](const char* key) { return f.has_attr(G, key) ? f.attr_int(G, key) : stored_keys().get_int(key); }});
  const protocol::Loading& loading = r.options.loading;
  read_attributes(f, G, run_attributes(), r);
  // Every stored per-sample dataset, by the table the writer uses.
  const auto columns = sample_columns(loading, r.G0, d.packing.size());
  // The first column (t) sets the number of samples; every other has as many.
  std::size_t ns = 0;
  bool rate_stored = false;
  for (const auto& col : columns) {
    if (col.real_field) {
      const auto v = f.read_doubles(G + "/" + col.name);
      if (&col == &columns.front()) {
        ns = v.size();
        r.samples.assign(ns, protocol::RelaxSample{});
      }
      if (v.size() != ns) throw FileError(fmt::format("{}: {} datasets of different lengths", path, G));
      for (std::size_t i = 0; i < ns; ++i) r.samples[i].*col.real_field = v[i];
      rate_stored = rate_stored || col.real_field == &protocol::RelaxSample::gamma_dot;
    } else if (col.count_field) {
      const auto v = f.read_ints(G + "/" + col.name);
      if (v.size() != ns) throw FileError(fmt::format("{}: {} datasets of different lengths", path, G));
      for (std::size_t i = 0; i < ns; ++i) r.samples[i].*col.count_field = v[i];
    }
  }
  // The strain rate where the loading does not store it: the imposed one.
  if (!rate_stored)
    for (auto& x : r.samples) x.gamma_dot = loading.path(x.t).rate_at(x.t);
  // The events, by the writer's table; files written before a column was logged read its default.
  // The first column (t) sets the number of events.
  const auto ecolumns = event_columns();
  std::size_t ne = 0;
  for (const auto& col : ecolumns) {
    const std::string at = "/events/" + col.name;
    if (col.optional && !f.exists(at)) continue;
    if (col.real) {
      const auto v = f.read_doubles(at);
      if (&col == &ecolumns.front()) {
        ne = v.size();
        r.events.assign(ne, protocol::ContactEvent{});
      }
      if (v.size() != ne) throw FileError(fmt::format("{}: /events datasets of different lengths", path));
      for (std::size_t i = 0; i < ne; ++i) col.set_real(r.events[i], v[i]);
    } else {
      const auto v = f.read_ints(at);
      if (v.size() != ne) throw FileError(fmt::format("{}: /events datasets of different lengths", path));
      const bool disk = col.name == "i" || col.name == "j";
      for (std::size_t i = 0; i < ne; ++i) {
        if (disk && (v[i] < 0 || v[i] >= static_cast<std::int64_t>(d.packing.size())))
          throw FileError(fmt::format("{}: /events entry {} names disk {} (N = {})", path, i, v[i], d.packing.size()));
        col.set_count(r.events[i], v[i]);
      }
    }
  }
  read_attributes(f, "/solver", solver_attributes(), r);
  r.frames = read_frames(f, G, d.packing, loading.strain_rate(), r.samples.size());
  if (f.exists("/checkpoint")) {
    r.t = f.attr_double("/checkpoint", "t");
    r.last_step = f.attr_double("/checkpoint", "last_step");
    r.next_sample = static_cast<std::size_t>(f.attr_int("/checkpoint", "next_sample"));
    const auto y = f.read_doubles("/checkpoint/y");
    r.y = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Index>(y.size()));
    const auto pi = f.read_ints("/checkpoint/pair_i"), pj = f.read_ints("/checkpoint/pair_j"),
               pn = f.read_ints("/checkpoint/pair_n"), m = f.read_ints("/checkpoint/mode"),
               sl = f.read_ints("/checkpoint/sliding");
    const auto d0 = f.read_doubles("/checkpoint/pair_d0"), ub = f.read_doubles("/checkpoint/u_build");
    if (pj.size() != pi.size() || pn.size() != pi.size() || m.size() != pi.size() || sl.size() != pi.size() ||
        d0.size() != 2 * pi.size() || ub.size() != 2 * d.packing.size())
      throw FileError(fmt::format("{}: /checkpoint is inconsistent (datasets of different lengths)", path));
    const auto n = d.packing.size();
    const bool creep = loading.strain_is_unknown();
    const std::size_t extra = creep ? 2 : 0;
    if (y.size() != 4 * n + extra && y.size() != 5 * n + extra)
      throw FileError(fmt::format("{}: /checkpoint/y has {} entries (need 4N{} or 5N{}, N = {})", path, y.size(),
                                  creep ? " + 2" : "", creep ? " + 2" : "", n));
    if (!std::isfinite(r.t) || r.t < 0.0 || !std::isfinite(r.last_step) || r.next_sample > ns)
      throw FileError(
          fmt::format("{}: /checkpoint attributes t = {}, last_step = {}, next_sample = {} are not those "
                      "of a run with {} samples",
                      path, r.t, r.last_step, r.next_sample, ns));
    for (double v : y)
      if (!std::isfinite(v)) throw FileError(fmt::format("{}: /checkpoint/y holds a non-finite value", path));
    for (std::size_t i = 0; i < pi.size(); ++i) {
      const auto ni = static_cast<std::int64_t>(n);
      if (pi[i] < 0 || pi[i] >= ni || pj[i] < 0 || pj[i] >= ni || pi[i] == pj[i] || (m[i] != 0 && m[i] != 1) ||
          (sl[i] != 0 && sl[i] != 1) || !std::isfinite(d0[2 * i]) || !std::isfinite(d0[2 * i + 1]))
        throw FileError(
            fmt::format("{}: /checkpoint pair {} ({}, {}, image {}, mode {}, sliding {}) is not a pair of "
                        "two of the N = {} disks",
                        path, i, pi[i], pj[i], pn[i], m[i], sl[i], n));
    }
    for (std::size_t i = 0; i < pi.size(); ++i) {
      r.pairs.push_back({static_cast<std::int32_t>(pi[i]), static_cast<std::int32_t>(pj[i]), static_cast<int>(pn[i]),
                         Vec2(d0[2 * i], d0[2 * i + 1])});
      r.modes.push_back(static_cast<std::uint8_t>(m[i]));
      r.sliding.push_back(static_cast<std::uint8_t>(sl[i]));
    }
    for (std::size_t i = 0; i < d.packing.size(); ++i) r.u_build.emplace_back(ub[2 * i], ub[2 * i + 1]);
    if (loading.has_turns() && f.exists("/checkpoint/turn_i")) {
      const auto ti = f.read_ints("/checkpoint/turn_i"), tj = f.read_ints("/checkpoint/turn_j");
      if (tj.size() != ti.size())
        throw FileError(fmt::format("{}: /checkpoint/turn_i and turn_j differ in length", path));
      for (std::size_t i = 0; i < ti.size(); ++i) {
        const auto ni = static_cast<std::int64_t>(n);
        if (ti[i] < 0 || ti[i] >= ni || tj[i] < 0 || tj[i] >= ni)
          throw FileError(
              fmt::format("{}: /checkpoint/turn_i, turn_j entry {} is not a pair of the N = {} disks", path, i, n));
        r.turn_contacts.emplace_back(static_cast<std::int32_t>(ti[i]), static_cast<std::int32_t>(tj[i]));
      }
    }
  }
  return d;
}

}  // namespace jamrheo::io
