#include <fmt/format.h>

#include <cmath>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/key_specs.hpp"
#include "jamrheo/protocol/keys.hpp"
#include "jamrheo/protocol/loading.hpp"
#include "jamrheo/protocol/oscillation.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {

const Binder<Oscillation>& Oscillation::key_binder() {
  static const auto b =
      Binder<Oscillation>()
          .real("gamma0", &Oscillation::gamma0, 1e-12, 0.5, "", "strain amplitude (the first of an amplitude sweep)")
          .fixed()
          .real("omega", &Oscillation::omega, 1e-12, 10, "1 / tau0",
                "angular frequency (the first of a frequency sweep)")
          .fixed()
          .integer("cycles", &Oscillation::cycles, 1, 1e6, "periods 2 pi / omega")
          .fixed()
          .integer("points_per_cycle", &Oscillation::points_per_cycle, 64, 1e6,
                   "outputs per period (the stress waveform and the Lissajous curves)")
          .fixed();
  return b;
}

Options Oscillation::keys() {
  RunKeyChoices c;
  c.samples_per_decade = false;  // points_per_cycle per period
  // A cycle at omega = 1e-8 lasts 6e8 tau0, over which the packing's residual forces (~1e-15)
  // move its rattlers by as much as the strain moves the disks: spurious contact changes
  // and a G'' of the wrong sign. An oscillation treats the packing as an exact equilibrium.
  c.subtract_residual_forces = true;
  c.residual_forces_why = " (default true for an oscillation: over cycles of 1e8 tau0 and more they drive rattlers)";
  auto own = key_binder().specs();
  for (auto& s : oscillation_sweep_keys()) own.push_back(std::move(s));
  return loading_table(kProtocol, std::move(own), c);
}

Oscillation Oscillation::from_keys(const Options& o, const std::string& origin) {
  Oscillation os;
  key_binder().resolve(o, os, origin);
  return os;
}

Oscillation Oscillation::from_attributes(const AttributeSource& a) {
  return {a.real("gamma0"), a.real("omega"), a.integer("cycles"), a.integer("points_per_cycle")};
}

std::vector<LoadingAttribute> Oscillation::attributes() const {
  return {{"gamma0", gamma0},
          {"omega", omega},
          {"cycles", cycles},
          {"points_per_cycle", points_per_cycle},
          {"period", period()}};
}

integrate::StrainPath Oscillation::path(double /*t*/) const {
  integrate::StrainPath p;
  p.amplitude = gamma0;
  p.omega = omega;
  return p;
}

std::vector<double> Oscillation::output_times(int /*samples_per_decade*/) const {
  std::vector<double> t;
  const std::int64_t n = cycles * points_per_cycle;
  for (std::int64_t k = 0; k <= n; ++k)
    t.push_back(period() * (static_cast<double>(k) / static_cast<double>(points_per_cycle)));
  return t;
}

double Oscillation::strain_scale(double /*G0*/) const { return std::abs(gamma0); }

double Oscillation::modulus(double dsigma, double /*gamma*/) const { return dsigma / gamma0; }

void Oscillation::drive(integrate::Dynamics& dyn, double t) const { dyn.set_path(path(t)); }

std::vector<SampleColumn> Oscillation::columns(double /*G0*/, std::size_t /*n_disks*/) const {
  const Oscillation self = *this;
  return {{"gamma_dot", "1 / tau0", "strain rate gamma0 omega cos(omega t)",
           [self](const RelaxSample& x) { return self.path(x.t).rate_at(x.t); }, {}, &RelaxSample::gamma_dot,
           nullptr}};
}

void Oscillation::check(integrate::IntegratorKind kind, const std::string& origin) const {
  if (kind == integrate::IntegratorKind::kModes)
    throw InputError(fmt::format(
        "{}: integrator = 'modes' is the eigenmode solution of a step strain; an oscillation's linear response "
        "comes from `jamrheo oscillate --linear`",
        origin));
}

std::string Oscillation::summary(const RelaxRun& r) const {
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "  gamma0            {:.3e}, omega {:.3e} / tau0, {} cycles of {} outputs; G0 (Hessian) {:.10e}\n",
                 gamma0, omega, cycles, points_per_cycle, r.G0);
  const auto c = cycle_results(r, r.u_build.size());
  if (!c.empty())
    fmt::format_to(out, "  last cycle        G'/G0 = {:.6e}, G''/G0 = {:.6e}, I3/I1 = {:.3e}, n_cc {:.4f}\n",
                   c.back().G_storage / r.G0, c.back().G_loss / r.G0, c.back().I3, c.back().n_cc);
  return text;
}

}  // namespace jamrheo::protocol
