#include "jamrheo/io/quasistatic_file.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/h5md.hpp"
#include "jamrheo/io/hdf5_file.hpp"

namespace jamrheo::io {

std::vector<StepColumn> step_columns() {
  using S = protocol::QuasistaticStep;
  auto real = [](const char* name, double S::*field, const char* units, const char* what) {
    StepColumn c;
    c.name = name;
    c.units = units;
    c.what = what;
    c.real = field;
    return c;
  };
  auto count = [](const char* name, std::int64_t S::*field, const char* what) {
    StepColumn c;
    c.name = name;
    c.what = what;
    c.count = field;
    return c;
  };
  StepColumn ratio;
  ratio.name = "sigma_over_G0_gamma";
  ratio.what = "effective modulus (sigma - sigma(0)) / (G0 gamma)";
  ratio.derived = [](const S& s, double G0) { return s.gamma > 0 ? s.dsigma_xy / (G0 * s.gamma) : 1.0; };
  return {
      real("gamma", &S::gamma, "", "accumulated shear strain"),
      real("sigma_xy", &S::sigma_xy, "k0", "shear stress (Eq. 5)"),
      real("dsigma_xy", &S::dsigma_xy, "k0", "shear stress minus its value at gamma = 0"),
      ratio,
      real("p", &S::p, "k0", "pressure"),
      real("energy", &S::energy, "k0 (mean diameter)^2", "elastic energy"),
      real("soft_mode", &S::soft_mode, "k0",
           "lowest non-trivial eigenvalue of the backbone Hessian (rattlers, translations removed; NaN: not computed)"),
      real("energy_affine", &S::energy_affine, "k0 (mean diameter)^2",
           "elastic energy right after the affine step, before re-minimisation"),
      real("z", &S::z, "", "contact number without rattlers"),
      real("n_cc", &S::n_cc, "", "(N_make + N_break) / N against gamma = 0"),
      real("max_force", &S::max_force, "k0", "residual max|F| after re-minimisation"),
      count("contacts", &S::contacts, "overlapping pairs"),
      count("n_make", &S::n_make, "contacts present now and not at gamma = 0"),
      count("n_break", &S::n_break, "contacts present at gamma = 0 and not now"),
      count("changed", &S::changed, "contacts made or broken since the previous step"),
      count("fire_iterations", &S::fire_iterations, "FIRE iterations of the step"),
      count("newton_iterations", &S::newton_iterations, "Newton iterations of the step"),
      count("plastic", &S::plastic, "1 if the elastic energy dropped in the step"),
  };
}

std::string step_dataset(const std::string& column) {
  for (const auto& c : step_columns())
    if (c.name == column) return "/quasistatic/" + column;
  throw std::logic_error("quasistatic files have no dataset " + column);
}

std::vector<GroupAttribute<protocol::QuasistaticRun>> quasistatic_attributes() {
  using R = protocol::QuasistaticRun;
  return {
      member_attribute("G0", &R::G0),
      member_attribute("first_change_gamma", &R::first_change_gamma),
      member_attribute("plastic_events", &R::plastic_events),
      member_attribute("unjammed_steps", &R::unjammed_steps),
      member_attribute("first_unjammed_gamma", &R::first_unjammed_gamma),
      status_attribute<R>(),
      member_attribute("message", &R::message),
      member_attribute("wall_seconds", &R::wall),
      enum_attribute<R>(
          "schedule", [](auto& r) -> auto& { return r.options.schedule; }, protocol::parse_strain_schedule,
          protocol::strain_schedule_names),
  };
}

void write_quasistatic(const std::string& path, const State& packing, double alpha, const protocol::QuasistaticRun& run,
                       const Meta& meta) {
  write_atomically(path, [&](Hdf5File& f) {
    f.set_attr("/", "schema", "jamrheo/quasistatic");
    f.set_attr("/", "schema_version", kQuasistaticSchemaVersion);
    write_meta(f, meta);
    write_packing_group(f, "/packing", packing, alpha);
    const auto& S = run.steps;
    const auto n = static_cast<std::uint64_t>(S.size());
    const std::string g = "/quasistatic";
    f.create_group(g);
    write_attributes(f, g, quasistatic_attributes(), run);
    for (const auto& c : step_columns()) {
      if (c.count) {
        std::vector<std::int64_t> v;
        v.reserve(S.size());
        for (const auto& st : S) v.push_back(st.*c.count);
        f.write(g + "/" + c.name, v, {n}, c.units, c.what);
      } else {
        std::vector<double> v;
        v.reserve(S.size());
        for (const auto& st : S) v.push_back(c.real ? st.*c.real : c.derived(st, run.G0));
        f.write(g + "/" + c.name, v, {n}, c.units, c.what);
      }
    }
    const auto& E = run.changes;
    const auto ne = static_cast<std::uint64_t>(E.size());
    f.create_group("/events");
    std::vector<std::int64_t> step, i, j, kind;
    std::vector<double> gam;
    for (const auto& e : E) {
      step.push_back(e.step);
      gam.push_back(e.gamma);
      i.push_back(e.i);
      j.push_back(e.j);
      kind.push_back(e.kind);
    }
    f.write("/events/step", step, {ne}, "", "strain step index");
    f.write("/events/gamma", gam, {ne}, "", "strain of the step");
    f.write("/events/i", i, {ne}, "", "first disk");
    f.write("/events/j", j, {ne}, "", "second disk");
    f.write("/events/kind", kind, {ne}, "", "+1 made, -1 broken since the previous step");
    // Frames: H5MD step = the strain step, time = the strain (a quasistatic run has no time).
    std::vector<std::int64_t> frame_steps;
    for (const auto& fr : run.frames) frame_steps.push_back(fr.sample);
    write_frames(f, g, run.frames, frame_steps, false, nullptr);
  });
}

namespace {

void require_quasistatic(const std::string& path) {
  if (schema_of(path) != "jamrheo/quasistatic")
    throw FileError(
        fmt::format("{}: not a jamrheo quasistatic file (attribute /schema is not 'jamrheo/quasistatic')", path));
}

}  // namespace

QuasistaticFile read_quasistatic(const std::string& path) {
  require_quasistatic(path);
  const Hdf5File f(path, Hdf5File::Mode::kRead);
  QuasistaticFile q;
  q.meta = read_meta(f);
  q.packing = read_packing_group(f, "/packing", &q.alpha);
  auto& r = q.run;
  const std::string g = "/quasistatic";
  read_attributes(f, g, quasistatic_attributes(), r);
  const std::size_t n = f.read_doubles(g + "/gamma").size();
  r.steps.assign(n, protocol::QuasistaticStep{});
  for (const auto& c : step_columns()) {
    if (!c.real && !c.count) continue;  // derived
    const std::string name = g + "/" + c.name;
    if (c.count) {
      const auto v = f.read_ints(name);
      if (v.size() != n) throw FileError(fmt::format("{}:{}: {} values for {} steps", path, name, v.size(), n));
      for (std::size_t k = 0; k < n; ++k) r.steps[k].*c.count = v[k];
    } else {
      const auto v = f.read_doubles(name);
      if (v.size() != n) throw FileError(fmt::format("{}:{}: {} values for {} steps", path, name, v.size(), n));
      for (std::size_t k = 0; k < n; ++k) r.steps[k].*c.real = v[k];
    }
  }
  const auto step = f.read_ints("/events/step"), i = f.read_ints("/events/i"), j = f.read_ints("/events/j"),
             kind = f.read_ints("/events/kind");
  const auto gam = f.read_doubles("/events/gamma");
  const std::size_t ne = step.size();
  if (i.size() != ne || j.size() != ne || kind.size() != ne || gam.size() != ne)
    throw FileError(fmt::format("{}:/events: its datasets differ in length", path));
  for (std::size_t k = 0; k < ne; ++k)
    r.changes.push_back({step[k], gam[k], static_cast<std::int32_t>(i[k]), static_cast<std::int32_t>(j[k]),
                         static_cast<std::int32_t>(kind[k])});
  r.frames = read_frames(f, g, q.packing, 0.0, n);
  return q;
}

QuasistaticFrames read_quasistatic_frames(const std::string& path) {
  require_quasistatic(path);
  const Hdf5File f(path, Hdf5File::Mode::kRead);
  QuasistaticFrames q;
  q.packing = read_packing_group(f, "/packing", &q.alpha);
  q.frames = read_frames(f, "/quasistatic", q.packing, 0.0, f.read_doubles("/quasistatic/gamma").size());
  return q;
}

}  // namespace jamrheo::io
