#include <fmt/format.h>

#include <cmath>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/key_specs.hpp"
#include "jamrheo/protocol/loading.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

const Binder<StepStrain>& StepStrain::key_binder() {
  static const auto b = Binder<StepStrain>()
                            .real("gamma0", &StepStrain::gamma0, 1e-12, 0.5, "", "step strain")
                            .fixed()
                            .real("t_min", &StepStrain::t_min, 0, 1e6, "tau0", "first output time after t = 0", true)
                            .fixed()
                            .real("t_end", &StepStrain::t_end, 0, 1e12, "tau0", "last output time", true);
  return b;
}

Options StepStrain::keys() {
  RunKeyChoices c;
  c.dynamics = true;
  c.stop_help = "stop once G_r changes by < relaxed_tol per decade";
  c.relaxed_help = "relative change of G_r over a decade that counts as relaxed";
  return loading_table(kProtocol, key_binder().specs(), c);
}

StepStrain StepStrain::from_keys(const Options& o, const std::string& origin) {
  StepStrain st;
  key_binder().resolve(o, st, origin);
  if (st.t_end <= st.t_min)
    throw InputError(fmt::format("{}: t_end = {} must be larger than t_min = {}", origin, st.t_end, st.t_min));
  return st;
}

StepStrain StepStrain::from_attributes(const AttributeSource& a) {
  return {a.real("gamma0"), a.real("t_min"), a.real("t_end")};
}

std::vector<LoadingAttribute> StepStrain::attributes() const {
  return {{"gamma0", gamma0}, {"t_min", t_min}, {"t_end", t_end}};
}

integrate::StrainPath StepStrain::path(double /*t*/) const {
  integrate::StrainPath p;
  p.gamma = gamma0;
  return p;
}

std::vector<double> StepStrain::output_times(int samples_per_decade) const {
  return log_output_times(t_min, t_end, samples_per_decade, true);
}

double StepStrain::strain_scale(double /*G0*/) const { return std::abs(path(t_end).gamma_at(t_end)); }

double StepStrain::modulus(double dsigma, double gamma) const {
  return gamma != 0.0 && gamma > 0.0 ? dsigma / gamma : 0.0;
}

// The strain is the Dynamics' own, fixed since construction (initial_strain).
void StepStrain::drive(integrate::Dynamics& /*dyn*/, double /*t*/) const {}

std::string StepStrain::summary(const RelaxRun& r) const {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& first = r.samples.size() > 1 ? r.samples[1] : r.samples[0];
  const auto& last = r.samples.back();
  fmt::format_to(out, "  gamma0            {:.3e}\n", path(0.0).gamma_at(0.0));
  fmt::format_to(out, "  G_r(0)            {:.10e}   (affine modulus from the Hessian {:.10e})\n", r.samples[0].G_r,
                 r.G_affine);
  fmt::format_to(out, "  G_r({:.3g})       {:.10e}\n", first.t, first.G_r);
  fmt::format_to(out, "  G_r({:.3g})       {:.10e}\n", last.t, last.G_r);
  fmt::format_to(out, "  G0 (Hessian)      {:.10e}   G_r(t_end) / G0 - 1 = {:.3e}\n", r.G0, last.G_r / r.G0 - 1.0);
  fmt::format_to(out, "  pressure          {:.10e} (before the step {:.10e})\n", last.p, r.p_pre);
  return text;
}

}  // namespace jamrheo::protocol
