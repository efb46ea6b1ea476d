#include "jamrheo/io/quasistatic_file.hpp"

#include <fmt/format.h>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/h5md.hpp"
#include "jamrheo/io/hdf5_file.hpp"

namespace jamrheo::io {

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
    f.set_attr(g, "G0", run.G0);
    f.set_attr(g, "first_change_gamma", run.first_change_gamma);
    f.set_attr(g, "plastic_events", run.plastic_events);
    f.set_attr(g, "unjammed_steps", run.unjammed_steps);
    f.set_attr(g, "first_unjammed_gamma", run.first_unjammed_gamma);
    f.set_attr(g, "status", std::string(name(run.status)));
    f.set_attr(g, "message", run.message);
    f.set_attr(g, "wall_seconds", run.wall);
    f.set_attr(g, "schedule", std::string(name(run.options.schedule)));
    auto real = [&](const char* name, auto get, const char* units, const char* what) {
      std::vector<double> v;
      v.reserve(S.size());
      for (const auto& s : S) v.push_back(get(s));
      f.write(g + "/" + name, v, {n}, units, what);
    };
    auto integer = [&](const char* name, auto get, const char* what) {
      std::vector<std::int64_t> v;
      v.reserve(S.size());
      for (const auto& s : S) v.push_back(get(s));
      f.write(g + "/" + name, v, {n}, "", what);
    };
    real(
        "gamma", [](auto& s) { return s.gamma; }, "", "accumulated shear strain");
    real(
        "sigma_xy", [](auto& s) { return s.sigma_xy; }, "k0", "shear stress (Eq. 5)");
    real(
        "dsigma_xy", [](auto& s) { return s.dsigma_xy; }, "k0", "shear stress minus its value at gamma = 0");
    const double G0 = run.G0;
    real(
        "sigma_over_G0_gamma", [G0](auto& s) { return s.gamma > 0 ? s.dsigma_xy / (G0 * s.gamma) : 1.0; }, "",
        "effective modulus (sigma - sigma(0)) / (G0 gamma)");
    real(
        "p", [](auto& s) { return s.p; }, "k0", "pressure");
    real(
        "energy", [](auto& s) { return s.energy; }, "k0 (mean diameter)^2", "elastic energy");
    real(
        "soft_mode", [](auto& s) { return s.soft_mode; }, "k0",
        "lowest non-trivial eigenvalue of the backbone Hessian (rattlers, translations removed; NaN: not computed)");
    real(
        "energy_affine", [](auto& s) { return s.energy_affine; }, "k0 (mean diameter)^2",
        "elastic energy right after the affine step, before re-minimisation");
    real(
        "z", [](auto& s) { return s.z; }, "", "contact number without rattlers");
    real(
        "n_cc", [](auto& s) { return s.n_cc; }, "", "(N_make + N_break) / N against gamma = 0");
    real(
        "max_force", [](auto& s) { return s.max_force; }, "k0", "residual max|F| after re-minimisation");
    integer(
        "contacts", [](auto& s) { return s.contacts; }, "overlapping pairs");
    integer(
        "n_make", [](auto& s) { return s.n_make; }, "contacts present now and not at gamma = 0");
    integer(
        "n_break", [](auto& s) { return s.n_break; }, "contacts present at gamma = 0 and not now");
    integer(
        "changed", [](auto& s) { return s.changed; }, "contacts made or broken since the previous step");
    integer(
        "fire_iterations", [](auto& s) { return s.fire_iterations; }, "FIRE iterations of the step");
    integer(
        "newton_iterations", [](auto& s) { return s.newton_iterations; }, "Newton iterations of the step");
    integer(
        "plastic", [](auto& s) { return s.plastic; }, "1 if the elastic energy dropped in the step");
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

QuasistaticFrames read_quasistatic_frames(const std::string& path) {
  if (schema_of(path) != "jamrheo/quasistatic")
    throw FileError(
        fmt::format("{}: not a jamrheo quasistatic file (attribute /schema is not 'jamrheo/quasistatic')", path));
  const Hdf5File f(path, Hdf5File::Mode::kRead);
  QuasistaticFrames q;
  q.packing = read_packing_group(f, "/packing", &q.alpha);
  q.frames = read_frames(f, "/quasistatic", q.packing, 0.0, f.read_doubles("/quasistatic/gamma").size());
  return q;
}

}  // namespace jamrheo::io
