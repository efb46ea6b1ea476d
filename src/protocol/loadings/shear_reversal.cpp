#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "jamrheo/core/error.hpp"
#include "jamrheo/protocol/binder.hpp"
#include "jamrheo/protocol/key_specs.hpp"
#include "jamrheo/protocol/loading.hpp"
#include "jamrheo/protocol/quasistatic.hpp"
#include "jamrheo/protocol/relax.hpp"

namespace jamrheo::protocol {
namespace {

/// A reversal's legs (each leg's path and the time it starts; legs of zero length left out) and
/// the time the last one ends.
struct Legs {
  std::vector<std::pair<double, integrate::StrainPath>> legs;
  double t_end = 0.0;
};
Legs legs_of(const ShearReversal& r) {
  Legs out;
  integrate::StrainPath p;
  p.rate = r.gamma_dot;
  out.legs.emplace_back(0.0, p);
  double t = r.gamma_reverse / r.gamma_dot;
  const double ends[] = {r.gamma_end, r.gamma_reverse};
  for (std::int64_t k = 1; k < r.legs; ++k) {
    const double from = out.legs.back().second.gamma_at(t), to = ends[k - 1];
    if (to == from) continue;
    integrate::StrainPath q;
    q.gamma = from;  // continuous across the turn to the last digit
    q.t0 = t;
    q.rate = to > from ? r.gamma_dot : -r.gamma_dot;
    out.legs.emplace_back(t, q);
    t += std::abs(to - from) / r.gamma_dot;
  }
  out.t_end = t;
  return out;
}

}  // namespace

const Binder<ShearReversal>& ShearReversal::key_binder() {
  using R = ShearReversal;
  static const auto b =
      Binder<R>()
          .real("gamma_dot", &R::gamma_dot, 1e-14, 1, "1 / tau0", "magnitude of the imposed strain rate")
          .fixed()
          .real("gamma_min", &R::gamma_min, 0, 10, "", "first output, in strain travelled since a leg's start", true)
          .fixed()
          .real("gamma_reverse", &R::gamma_reverse, 0, 10, "", "the strain where the rate reverses", true)
          .fixed()
          .real("gamma_end", &R::gamma_end, -10, 10, "", "the strain where the reversed leg ends")
          .fixed()
          .integer("legs", &R::legs, 2, 3, "2: forward and back; 3: and forward again to gamma_reverse")
          .fixed();
  return b;
}

Options ShearReversal::keys() { return loading_table(kProtocol, key_binder().specs(), {}); }

ShearReversal ShearReversal::from_keys(const Options& o, const std::string& origin) {
  ShearReversal rv;
  key_binder().resolve(o, rv, origin);
  if (rv.gamma_reverse <= rv.gamma_min)
    throw InputError(fmt::format("{}: gamma_reverse = {} must be larger than gamma_min = {}", origin, rv.gamma_reverse,
                                 rv.gamma_min));
  return rv;
}

ShearReversal ShearReversal::from_attributes(const AttributeSource& a) {
  return {a.real("gamma_dot"), a.real("gamma_min"), a.real("gamma_reverse"), a.real("gamma_end"), a.integer("legs")};
}

std::vector<LoadingAttribute> ShearReversal::attributes() const {
  return {{"gamma_min", gamma_min}, {"gamma_reverse", gamma_reverse}, {"gamma_end", gamma_end}, {"legs", legs}};
}

integrate::StrainPath ShearReversal::path(double t) const {
  const auto l = legs_of(*this).legs;
  integrate::StrainPath p = l.front().second;
  for (const auto& [t0, q] : l)
    if (t >= t0) p = q;
  return p;
}

std::vector<double> ShearReversal::turns() const {
  std::vector<double> t;
  for (const auto& [t0, p] : legs_of(*this).legs)
    if (t0 > 0.0) t.push_back(t0);
  return t;
}

double ShearReversal::last_output_time() const { return legs_of(*this).t_end; }

std::vector<double> ShearReversal::output_times(int samples_per_decade) const {
  // Each leg: log-spaced in the strain travelled since its start, and its end.
  std::vector<double> t;
  auto ends = turns();
  ends.push_back(last_output_time());
  const double t_min = first_output_time();
  double start = 0.0;
  for (double end : ends) {
    // As a start-up's outputs, from the leg's start; a turn is an output itself.
    const double dec = std::log10((end - start) / t_min);
    const auto n = static_cast<long>(std::floor(dec * samples_per_decade + 1e-9));
    for (long k = 0; k <= n; ++k) {
      const double tk = start + t_min * std::pow(10.0, static_cast<double>(k) / samples_per_decade);
      t.push_back(tk >= end * (1.0 - 1e-12) ? end : tk);
    }
    if (t.back() < end) t.push_back(end);
    start = end;
  }
  return t;
}

double ShearReversal::strain_scale(double /*G0*/) const { return std::max(std::abs(gamma_reverse), std::abs(gamma_end)); }

double ShearReversal::modulus(double dsigma, double /*gamma*/) const { return dsigma / gamma_reverse; }

void ShearReversal::drive(integrate::Dynamics& dyn, double t) const { dyn.set_path(path(t)); }

std::vector<SampleColumn> ShearReversal::columns(double /*G0*/, std::size_t n_disks) const {
  const ShearReversal self = *this;
  return {
      {"gamma_dot", "1 / tau0", "strain rate (at a turn: that of the leg it starts)",
       [self](const RelaxSample& x) { return self.path(x.t).rate_at(x.t); }, {}, &RelaxSample::gamma_dot, nullptr},
      {"n_make_turn", "", "contacts made against the network at the last turn (0 before the first)", {},
       [](const RelaxSample& x) { return x.n_make_turn; }, nullptr, &RelaxSample::n_make_turn},
      {"n_break_turn", "", "contacts broken against the network at the last turn", {},
       [](const RelaxSample& x) { return x.n_break_turn; }, nullptr, &RelaxSample::n_break_turn},
      {"n_cc_turn", "", "(N_make + N_break) / N against the network at the last turn",
       [n_disks](const RelaxSample& x) { return contact_change_density(x.n_make_turn, x.n_break_turn, n_disks); },
       {}, nullptr, nullptr},
  };
}

std::string ShearReversal::summary(const RelaxRun& r) const {
  std::string text;
  auto out = std::back_inserter(text);
  const auto& last = r.samples.back();
  fmt::format_to(out, "  gamma_dot         {:.3e} / tau0, reversed at gamma = {:.4g} (t = {}), G0 (Hessian) {:.10e}\n",
                 gamma_dot, gamma_reverse, fmt::join(turns(), ", "), r.G0);
  fmt::format_to(out,
                 "  at the end        gamma = {:.6g}, sigma_xy - sigma_pre = {:.6e}, n_cc {:.4f} against t = 0, "
                 "{:.4f} against the last turn\n",
                 last.gamma, last.sigma_xy - r.sigma_pre,
                 contact_change_density(last.n_make, last.n_break, r.u_build.size()),
                 contact_change_density(last.n_make_turn, last.n_break_turn, r.u_build.size()));
  return text;
}

}  // namespace jamrheo::protocol
