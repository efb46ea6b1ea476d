#include <fmt/format.h>

#include <cmath>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/key_specs.hpp"
#include "jamrheo/protocol/loading.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

const Binder<Creep>& Creep::key_binder() {
  static const auto b =
      Binder<Creep>()
          .real("sigma", &Creep::sigma, -1, 1, "k0",
                "imposed shear stress beyond the packing's own (measured yield stresses: a few per cent of p)")
          .fixed()
          .real("box_inertia", &Creep::box_inertia, 0, 1e9, "",
                "the box's moment of inertia in units of the sample's, sum m_i (y_i - <y>)^2 (the plate of a "
                "stress-controlled rheometer)",
                true)
          .fixed()
          .real("t_min", &Creep::t_min, 0, 1e6, "tau0", "first output time after t = 0", true)
          .fixed()
          .real("t_end", &Creep::t_end, 0, 1e12, "tau0", "last output time", true);
  return b;
}

Options Creep::keys() {
  RunKeyChoices c;
  // As an oscillation's, a creep's long times would let the packing's residual forces move its
  // rattlers as much as the stress does.
  c.subtract_residual_forces = true;
  c.residual_forces_why = " (default true for creep: over long times they drive rattlers)";
  c.atol_help = "absolute tolerance = atol_scale * rtol * |sigma| / G0";
  c.stop_help =
      "stop once the strain has arrested: (sigma_xy - sigma_pre) / gamma changes by < relaxed_tol per decade";
  c.relaxed_help = "relative change over a decade that counts as arrested";
  return loading_table(kProtocol, key_binder().specs(), c);
}

Creep Creep::from_keys(const Options& o, const std::string& origin) {
  Creep k;
  key_binder().resolve(o, k, origin);
  if (k.t_end <= k.t_min)
    throw InputError(fmt::format("{}: t_end = {} must be larger than t_min = {}", origin, k.t_end, k.t_min));
  if (k.sigma == 0.0) throw InputError(fmt::format("{}: sigma = 0 imposes nothing; give a nonzero stress", origin));
  return k;
}

Creep Creep::from_attributes(const AttributeSource& a) {
  return {a.real("sigma"), a.real("box_inertia"), a.real("t_min"), a.real("t_end")};
}

std::vector<LoadingAttribute> Creep::attributes() const {
  return {{"sigma", sigma}, {"box_inertia", box_inertia}, {"t_min", t_min}, {"t_end", t_end}};
}

integrate::StrainPath Creep::path(double /*t*/) const { return {}; }

std::vector<double> Creep::output_times(int samples_per_decade) const {
  return log_output_times(t_min, t_end, samples_per_decade, true);
}

double Creep::strain_scale(double G0) const { return std::abs(sigma) / (G0 > 0.0 ? G0 : 1.0); }

double Creep::modulus(double dsigma, double gamma) const { return gamma != 0.0 ? dsigma / gamma : 0.0; }

void Creep::drive(integrate::Dynamics& dyn, double /*t*/) const { dyn.set_stress_control({sigma, box_inertia}); }

std::vector<SampleColumn> Creep::columns(double G0, std::size_t /*n_disks*/) const {
  const double s = sigma;
  return {
      {"gamma_dot", "1 / tau0", "strain rate", [](const RelaxSample& x) { return x.gamma_dot; }, {},
       &RelaxSample::gamma_dot, nullptr},
      {"compliance", "1 / k0", "creep compliance J(t) = gamma / sigma",
       [s](const RelaxSample& x) { return x.gamma / s; }, {}, nullptr, nullptr},
      {"compliance_times_G0", "", "J(t) G0: 1 where the strain arrests in linear response",
       [s, G0](const RelaxSample& x) { return x.gamma * G0 / s; }, {}, nullptr, nullptr},
      {"sigma_box", "k0",
       "shear stress the box feels, (dE/dgamma + dR/dgamma_dot) / A less the packing's (equals sigma_xy - "
       "sigma_pre at rest in force balance)",
       [](const RelaxSample& x) { return x.box_stress; }, {}, &RelaxSample::box_stress, nullptr},
  };
}

void Creep::check(integrate::IntegratorKind kind, const std::string& origin) const {
  if (kind != integrate::IntegratorKind::kCvode && kind != integrate::IntegratorKind::kEsdirk)
    throw InputError(fmt::format(
        "{}: integrator = '{}': under an imposed stress the strain is an unknown, which only the stiff integrators "
        "(cvode, esdirk) carry",
        origin, name(kind)));
}

std::string Creep::summary(const RelaxRun& r) const {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& last = r.samples.back();
  fmt::format_to(out, "  sigma             {:.6e} imposed, box inertia {} x the sample's; G0 (Hessian) {:.10e}\n",
                 sigma, box_inertia, r.G0);
  fmt::format_to(out,
                 "  at t = {:<10.4g} gamma = {:.10e}, J G0 = gamma G0 / sigma = {:.8f}, gamma_dot = {:.3e} / tau0\n",
                 last.t, last.gamma, last.gamma * r.G0 / sigma, last.gamma_dot);
  fmt::format_to(out, "  stress            sigma_xy - sigma_pre = {:.6e}, on the box {:.6e}; p = {:.6e}\n",
                 last.sigma_xy - r.sigma_pre, last.box_stress, last.p);
  fmt::format_to(out, "  n_cc              {:.4f} ({} made, {} broken against t = 0)\n",
                 contact_change_density(last.n_make, last.n_break, r.u_build.size()), last.n_make, last.n_break);
  return text;
}

}  // namespace jamrheo::protocol
