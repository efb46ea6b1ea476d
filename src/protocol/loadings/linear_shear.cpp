#include <fmt/format.h>

#include <cmath>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/key_specs.hpp"
#include "jamrheo/protocol/loading.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

const Binder<LinearShear>& LinearShear::key_binder() {
  static const auto b = Binder<LinearShear>()
                            .real("gamma_dot", &LinearShear::gamma_dot, 1e-14, 1, "1 / tau0", "imposed strain rate")
                            .fixed()
                            .real("gamma_min", &LinearShear::gamma_min, 0, 10, "", "first output strain", true)
                            .fixed()
                            .real("gamma_max", &LinearShear::gamma_max, 0, 10, "", "final strain", true);
  return b;
}

Options LinearShear::keys() { return loading_table(kProtocol, key_binder().specs(), {}); }

LinearShear LinearShear::from_keys(const Options& o, const std::string& origin) {
  LinearShear su;
  key_binder().resolve(o, su, origin);
  if (su.gamma_max <= su.gamma_min)
    throw InputError(
        fmt::format("{}: gamma_max = {} must be larger than gamma_min = {}", origin, su.gamma_max, su.gamma_min));
  return su;
}

LinearShear LinearShear::from_attributes(const AttributeSource& a) {
  return {a.real("gamma_dot"), a.real("gamma_min"), a.real("gamma_max")};
}

std::vector<LoadingAttribute> LinearShear::attributes() const {
  return {{"gamma_min", gamma_min}, {"gamma_max", gamma_max}};
}

integrate::StrainPath LinearShear::path(double /*t*/) const {
  integrate::StrainPath p;
  p.rate = gamma_dot;
  return p;
}

std::vector<double> LinearShear::output_times(int samples_per_decade) const {
  return log_output_times(first_output_time(), last_output_time(), samples_per_decade, false);
}

double LinearShear::strain_scale(double /*G0*/) const {
  const double t = last_output_time();
  return std::abs(path(t).gamma_at(t));
}

double LinearShear::modulus(double dsigma, double gamma) const {
  return gamma != 0.0 && gamma > 0.0 ? dsigma / gamma : 0.0;
}

void LinearShear::drive(integrate::Dynamics& dyn, double t) const { dyn.set_path(path(t)); }

std::string LinearShear::summary(const RelaxRun& r) const {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& first = r.samples.front();
  const auto& last = r.samples.back();
  fmt::format_to(out, "  gamma_dot         {:.3e} / tau0, G0 (Hessian) {:.10e}\n", path(0.0).rate_at(0.0), r.G0);
  fmt::format_to(out, "  sigma/(G0 gamma)  {:.8f} at gamma = {:.3e};  {:.8f} at gamma = {:.3e}\n", first.G_r / r.G0,
                 first.gamma, last.G_r / r.G0, last.gamma);
  fmt::format_to(out, "  sigma_xy          {:.6e} (viscous part {:.3e}), p = {:.6e}\n", last.sigma_xy,
                 last.sigma_xy_viscous, last.p);
  fmt::format_to(out, "  n_cc              {:.4f} ({} made, {} broken against t = 0)\n",
                 contact_change_density(last.n_make, last.n_break, r.u_build.size()), last.n_make, last.n_break);
  return text;
}

}  // namespace jamrheo::protocol
