#include "commands.hpp"

#include <fmt/format.h>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "jamrheo/core/error.hpp"
#include "jamrheo/io/packing_file.hpp"
#include "jamrheo/io/text_packing.hpp"
#include "jamrheo/minimize/prepare.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/modulus.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::cli {
namespace {

using T = protocol::OptionSpec::Type;

/// Fail early, before any computation, if `output` cannot be written.
void check_writable(const std::string& output) {
  const std::string probe = output + ".part";
  std::ofstream f(probe);
  if (!f)
    throw FileError(
        fmt::format("{}: cannot write the output here (does the folder exist and is it writable?)", output));
  f.close();
  std::remove(probe.c_str());
}

/// Live observables of a state: what `info` prints for any packing, prepared or imported.
struct Observables {
  double p, sigma_xy, phi, energy, max_force, mean_force;
  physics::ContactNetwork net;
  std::size_t contacts;
};

Observables observe(const State& s, double alpha) {
  neighbor::VerletCache nl;
  nl.update(s);
  const physics::PowerLawContact law{alpha, 1.0};
  const auto f = physics::compute_forces(s, nl.list(), law);
  const Mat2 sigma = f.stress(s.box.area());
  return {physics::pressure(sigma),
          sigma(0, 1),
          s.packing_fraction(),
          f.energy,
          f.max_force,
          f.mean_contact_force,
          physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list())),
          f.contacts};
}

void print_observables(const State& s, const Observables& o) {
  fmt::print("  N                 {}\n", s.size());
  fmt::print("  box               {:.10g} x {:.10g}, shear strain gamma = {:.10g}\n", s.box.Lx(), s.box.Ly(),
             s.box.gamma());
  fmt::print("  pressure p        {:.10e}\n", o.p);
  fmt::print("  shear stress      {:.3e}  (sigma_xy / p = {:.3e})\n", o.sigma_xy, o.p != 0 ? o.sigma_xy / o.p : 0.0);
  fmt::print("  packing fraction  {:.10f}\n", o.phi);
  fmt::print("  contacts          {} ({} between non-rattlers)\n", o.contacts, o.net.contacts_backbone);
  fmt::print("  z, delta z        {:.6f}, {:.6f}  (rattlers excluded, z_c = 4)\n", o.net.z, o.net.delta_z);
  fmt::print("  rattlers          {}\n", o.net.n_rattlers);
  fmt::print("  energy            {:.10e}\n", o.energy);
  fmt::print("  residual max|F|   {:.3e}  ({:.3e} of the mean contact force)\n", o.max_force,
             o.mean_force > 0 ? o.max_force / o.mean_force : 0.0);
}

}  // namespace

protocol::Options prepare_options() {
  return protocol::Options(
      "prepare",
      {
          {"N", T::kInt, "256", 2, 1e7, "", "number of disks (50:50 bidisperse, diameter ratio 1.4)"},
          {"pressure", T::kReal, "1e-3", 0, 1, "k0", "target pressure p", true},
          {"alpha", T::kReal, "2", 2, 10, "", "contact-law exponent: 2 harmonic, 2.5 Hertzian"},
          {"seed", T::kInt, "1", 0, 9.0e15, "", "seed of the random initial positions"},
          {"phi_init", T::kReal, "0.86", 0.05, 0.95, "", "area fraction of the random initial state"},
          {"fire_tol", T::kReal, "1e-4", 1e-14, 1, "", "FIRE hands over to Newton at max|F| < fire_tol p", true},
          {"pressure_tol", T::kReal, "1e-9", 1e-15, 1e-6, "", "final |p - P| / P"},
          {"shear_tol", T::kReal, "1e-9", 1e-15, 1e-6, "", "final |sigma_xy| / P"},
          {"max_fire_iterations", T::kInt, "50000000", 1, 1e12, "", "FIRE iteration budget"},
          {"skin", T::kReal, "0.3", 0, 1, "mean diameter", "neighbour-list skin", true},
          {"anneal_from", T::kReal, "1e-3", 0, 1, "k0",
           "below this pressure, start jammed at anneal_from and lower the target a decade at a time (0: quench "
           "directly)"},
      });
}

int run_prepare(const protocol::Options& opt, const std::string& output, const std::string& argv) {
  check_writable(output);
  minimize::PrepareOptions p;
  p.N = static_cast<std::size_t>(opt.get_int("N"));
  p.pressure = opt.get_real("pressure");
  p.alpha = opt.get_real("alpha");
  p.seed = static_cast<std::uint64_t>(opt.get_int("seed"));
  p.phi_init = opt.get_real("phi_init");
  p.fire_tol = opt.get_real("fire_tol");
  p.pressure_tol = opt.get_real("pressure_tol");
  p.shear_tol = opt.get_real("shear_tol");
  p.max_fire_iterations = static_cast<std::size_t>(opt.get_int("max_fire_iterations"));
  p.skin = opt.get_real("skin");
  p.anneal_from = opt.get_real("anneal_from");
  const auto r = minimize::prepare_packing(p);

  const auto o = observe(r.state, p.alpha);
  io::Summary sum;
  sum.add("pressure_target", p.pressure);
  sum.add("p", o.p);
  sum.add("phi", o.phi);
  sum.add("z", o.net.z);
  sum.add("delta_z", o.net.delta_z);
  sum.add("n_rattlers", static_cast<std::int64_t>(o.net.n_rattlers));
  sum.add("energy", o.energy);
  sum.add("max_force", o.max_force);
  sum.add("max_force_rel", o.max_force / o.mean_force);
  sum.add("sigma_xy", o.sigma_xy);
  sum.add("G0", r.modulus.G0);
  sum.add("G_affine", r.modulus.G_affine);
  sum.add("fire_iterations", static_cast<std::int64_t>(r.fire_iterations));
  sum.add("newton_iterations", static_cast<std::int64_t>(r.newton_iterations));
  sum.add("seconds", r.seconds);
  for (bool b : o.net.rattler) sum.rattler.push_back(b ? 1 : 0);
  io::Meta meta{argv, opt.to_toml(), opt.file_text(), opt.get_int("seed")};
  io::write_packing(output, r.state, p.alpha, &sum, meta);

  fmt::print("prepared {} (alpha = {}, seed = {}, target pressure {:.6g})\n", output, p.alpha, p.seed, p.pressure);
  print_observables(r.state, o);
  fmt::print("  |p - P| / P       {:.3e}\n", std::abs(o.p - p.pressure) / p.pressure);
  fmt::print("  G0 (Hessian)      {:.10e}   affine {:.6e}\n", r.modulus.G0, r.modulus.G_affine);
  fmt::print("  minimiser         {} FIRE + {} Newton iterations ({} rounds), {:.3f} s\n", r.fire_iterations,
             r.newton_iterations, r.attempts, r.seconds);
  return kExitOk;
}

int run_info(const std::string& path) {
  const auto d = io::read_packing(path);
  fmt::print("{}\n", path);
  print_observables(d.state, observe(d.state, d.alpha));
  fmt::print("  alpha             {}\n", d.alpha);
  if (d.summary) {
    const auto& s = *d.summary;
    if (s.count("pressure_target")) fmt::print("  target pressure   {:.6g}\n", s.at("pressure_target"));
    if (s.count("G0")) fmt::print("  G0 (Hessian)      {:.10e}\n", s.at("G0"));
    if (s.count("seconds"))
      fmt::print("  prepared in       {:.3f} s ({:.0f} FIRE + {:.0f} Newton iterations)\n", s.at("seconds"),
                 s.count("fire_iterations") ? s.at("fire_iterations") : 0.0,
                 s.count("newton_iterations") ? s.at("newton_iterations") : 0.0);
  }
  if (d.meta.seed >= 0) fmt::print("  seed              {}\n", d.meta.seed);
  return kExitOk;
}

int run_modulus(const std::string& path, double dgamma) {
  const auto d = io::read_packing(path);
  const physics::PowerLawContact law{d.alpha, 1.0};
  const auto o = observe(d.state, d.alpha);
  if (o.max_force > 1e-9 * o.mean_force && o.max_force > 1e-12)
    fmt::print(stderr, "warning: {} is not at a force minimum (max|F| = {:.3e}); G0 assumes one\n", path, o.max_force);
  const auto h = physics::shear_modulus_hessian(d.state, law);
  const auto st = physics::shear_modulus_step(d.state, law, dgamma);
  fmt::print("{}\n", path);
  fmt::print("  G0 (Hessian: affine - non-affine)   {:.12e}   (affine {:.6e}, rattlers {})\n", h.G0, h.G_affine,
             h.n_rattlers);
  fmt::print("  G0 (step +/-{:.1e}, re-minimised)   {:.12e}   (Newton iterations {}, max|F| {:.2e})\n", dgamma, st.G0,
             st.newton_iterations, st.max_force);
  fmt::print("  relative difference                 {:.3e}\n", std::abs(st.G0 - h.G0) / std::abs(h.G0));
  if (st.contacts_changed)
    fmt::print("  note: the step made or broke a contact; the two need not agree (use a smaller --dgamma)\n");
  if (!st.converged) {
    fmt::print(stderr, "error: re-minimisation after the strain step did not converge (max|F| = {:.3e})\n",
               st.max_force);
    return kExitConvergence;
  }
  return kExitOk;
}

int run_export(const std::string& path, const std::string& output) {
  const auto d = io::read_packing(path);
  io::write_text_packing(output, d.state, d.alpha);
  fmt::print("wrote {} disks to {}\n", d.state.size(), output);
  return kExitOk;
}

int run_import(const std::string& path, const std::string& output, const std::string& argv) {
  check_writable(output);
  const auto d = io::read_text_packing(path);
  io::Meta meta;
  meta.argv = argv;
  io::write_packing(output, d.state, d.alpha, nullptr, meta);
  fmt::print("imported {} disks from {} into {}\n", d.state.size(), path, output);
  return kExitOk;
}

}  // namespace jamrheo::cli
