// The tables of the run files' datasets (relax_file.hpp): per sample, per cycle and per event.
#include <fmt/format.h>

#include <stdexcept>

#include "jamrheo/io/relax_file.hpp"
#include "jamrheo/protocol/quasistatic.hpp"

namespace jamrheo::io {
namespace {

std::string scene_text(const protocol::RelaxOptions& o) {
  const auto& s = o.scene;
  return fmt::format("spins {}, kinetic stress {}, contact events {}, dynamics {}{}", s.spins ? "on" : "off",
                     s.kinetic_stress ? "on" : "off",
                     o.integrator == integrate::IntegratorKind::kVerlet
                         ? "off (Verlet: contacts by the sign of the overlap)"
                     : s.events && !s.linearised ? "on"
                                                 : "off",
                     s.linearised ? "linearised" : "full",
                     s.subtract_residual_forces ? ", residual forces of the packing subtracted" : "");
}

}  // namespace

std::vector<GroupAttribute<protocol::RelaxRun>> run_attributes() {
  using R = protocol::RelaxRun;
  using A = GroupAttribute<R>;
  auto written = [](const char* name, std::function<AttributeValue(const R&)> get) {
    return A{name, std::move(get), {}, false, {}};
  };
  return {
      {"gamma_dot",
       [](const R& r) { return AttributeValue(r.options.loading.strain_rate()); },
       {},
       false,
       [](const R& r) { return !r.options.loading.strain_is_unknown(); }},
      member_attribute("sigma_pre", &R::sigma_pre),
      member_attribute("p_pre", &R::p_pre),
      member_attribute("G0", &R::G0),
      member_attribute("G_affine", &R::G_affine),
      written("G_r_final", [](const R& r) { return AttributeValue(r.samples.empty() ? 0.0 : r.samples.back().G_r); }),
      status_attribute<R>(),
      member_attribute("message", &R::message),
      written("integrator", [](const R& r) { return AttributeValue(std::string(name(r.options.integrator))); }),
      written("scene", [](const R& r) { return AttributeValue(scene_text(r.options)); }),
      member_attribute("wall_seconds", &R::wall),
      member_attribute("sliding_pairs", &R::sliding_pairs),
      member_attribute("reinstated_pairs", &R::reinstated_pairs, true),
      member_attribute("missed_crossings", &R::missed_crossings),
      member_attribute("rebuilds", &R::rebuilds),
      member_attribute("recoveries", &R::recoveries, true),
  };
}

std::vector<GroupAttribute<protocol::RelaxRun>> solver_attributes() {
  using R = protocol::RelaxRun;
  using A = GroupAttribute<R>;
  // A counter of the stiff integrators' SolverStats (long), stored as a 64-bit integer.
  auto counter = [](const char* name, long integrate::SolverStats::*m) {
    return A{name,
             [m](const R& r) { return AttributeValue(static_cast<std::int64_t>(r.solver.*m)); },
             [m](R& r, const AttributeValue& v) { r.solver.*m = static_cast<long>(std::get<std::int64_t>(v)); },
             false,
             {}};
  };
  auto seconds = [](const char* name, double integrate::SolverStats::*m) {
    return A{name,
             [m](const R& r) { return AttributeValue(r.solver.*m); },
             [m](R& r, const AttributeValue& v) { r.solver.*m = std::get<double>(v); },
             false,
             {}};
  };
  auto written = [](const char* name, std::function<AttributeValue(const R&)> get) {
    return A{name, std::move(get), {}, false, {}};
  };
  using S = integrate::SolverStats;
  return {
      counter("steps", &S::steps),
      // The stiff integrators' right-hand sides and Verlet's, read back as one count.
      {"rhs_evals",
       [](const R& r) { return AttributeValue(static_cast<std::int64_t>(r.solver.rhs_evals + r.rhs_evals)); },
       [](R& r, const AttributeValue& v) { r.solver.rhs_evals = static_cast<long>(std::get<std::int64_t>(v)); },
       false,
       {}},
      counter("linear_setups", &S::linear_setups),
      counter("factorisations", &S::factorisations),
      counter("symbolic_analyses", &S::analyses),
      counter("nonlinear_iterations", &S::nonlinear_iterations),
      counter("nonlinear_failures", &S::nonlinear_failures),
      counter("error_test_failures", &S::error_test_failures),
      counter("order_reductions", &S::order_reductions),
      counter("root_evals", &S::root_evals),
      counter("restarts", &S::restarts),
      counter("factor_nonzeros", &S::nonzeros),
      {"verlet_steps",
       [](const R& r) { return AttributeValue(static_cast<std::int64_t>(r.verlet_steps)); },
       [](R& r, const AttributeValue& v) { r.verlet_steps = static_cast<long>(std::get<std::int64_t>(v)); },
       false,
       {}},
      seconds("setup_seconds", &S::setup_seconds),
      seconds("solve_seconds", &S::solve_seconds),
      written("rtol", [](const R& r) { return AttributeValue(r.options.rtol); }),
      written("atol", [](const R& r) { return AttributeValue(protocol::absolute_tolerance(r.options, r.G0)); }),
      written("dt", [](const R& r) { return AttributeValue(r.options.dt); }),
  };
}

std::vector<protocol::SampleColumn> sample_columns(const protocol::Loading& loading, double G0, std::size_t n_disks) {
  using S = protocol::RelaxSample;
  using C = protocol::SampleColumn;
  auto real = [](const char* name, const char* units, std::string what, double S::*m) {
    return C{name, units, std::move(what), [m](const S& s) { return s.*m; }, {}, m, nullptr};
  };
  auto count = [](const char* name, std::string what, std::int64_t S::*m) {
    return C{name, "", std::move(what), {}, [m](const S& s) { return s.*m; }, nullptr, m};
  };
  std::vector<C> c{
      real("t", "tau0", std::string(loading.time_meaning()), &S::t),
      real("gamma", "", loading.strain_is_unknown() ? "strain (an unknown of the dynamics)" : "strain", &S::gamma)};
  for (auto& x : loading.columns(G0, n_disks)) c.push_back(std::move(x));
  c.push_back({"sigma_over_G0_gamma", "", "effective modulus (sigma_xy - sigma_pre) / (G0 gamma)",
               [G0](const S& s) { return s.G_r / G0; }, {}, nullptr, nullptr});
  c.push_back({"n_cc", "", "(N_make + N_break) / N against the packing before t = 0",
               [n_disks](const S& s) { return protocol::contact_change_density(s.n_make, s.n_break, n_disks); }, {},
               nullptr, nullptr});
  c.push_back(count("n_make", "contacts made against t = 0", &S::n_make));
  c.push_back(count("n_break", "contacts broken against t = 0", &S::n_break));
  c.push_back(real("G_r", "k0", std::string(loading.modulus_meaning()), &S::G_r));
  c.push_back(real("sigma_xy", "k0", "shear stress (Eq. 5), tension positive", &S::sigma_xy));
  c.push_back(real("sigma_xx", "k0", "normal stress xx", &S::sigma_xx));
  c.push_back(real("sigma_yy", "k0", "normal stress yy", &S::sigma_yy));
  c.push_back(real("sigma_xy_viscous", "k0", "viscous part of the shear stress", &S::sigma_xy_viscous));
  c.push_back(real("p", "k0", "pressure -(sigma_xx + sigma_yy) / 2", &S::p));
  c.push_back(real("energy", "k0 (mean diameter)^2", "elastic energy", &S::energy));
  c.push_back(real("kinetic", "k0 (mean diameter)^2", "kinetic energy, translational and rotational", &S::kinetic));
  c.push_back(real("wall", "s", "wall time when the sample was taken", &S::wall));
  c.push_back(count("contacts", "pairs with positive overlap", &S::contacts));
  c.push_back(count("events", "contact events so far", &S::events));
  c.push_back(count("steps", "integrator steps so far", &S::steps));
  return c;
}

std::string run_group(const std::string& schema) { return schema.substr(std::string("jamrheo").size()); }
std::string run_group(const protocol::Loading& loading) { return run_group(std::string(loading.schema())); }

std::vector<CycleColumn> cycle_columns(double G0) {
  using R = protocol::CycleResult;
  auto real = [](const char* name, const char* units, const char* what, double R::*m) {
    return CycleColumn{name, units, what, [m](const R& r) { return r.*m; }, {}};
  };
  auto count = [](const char* name, const char* what, std::int64_t R::*m) {
    return CycleColumn{name, "", what, {}, [m](const R& r) { return r.*m; }};
  };
  return {
      count("cycle", "cycle (0: the first period)", &R::cycle),
      real("t_start", "tau0", "time the cycle starts", &R::t_start),
      real("G_storage", "k0", "G': first harmonic of sigma_xy - sigma_pre in phase with the strain, over gamma0",
           &R::G_storage),
      real("G_loss", "k0", "G'': first harmonic in phase with the strain rate, over gamma0", &R::G_loss),
      {"G_storage_over_G0", "", "G' / G0", [G0](const R& r) { return r.G_storage / G0; }, {}},
      {"G_loss_over_G0", "", "G'' / G0", [G0](const R& r) { return r.G_loss / G0; }, {}},
      real("I3_over_I1", "", "third harmonic over the first, |sigma_3| / |sigma_1|", &R::I3),
      real("I5_over_I1", "", "fifth harmonic over the first", &R::I5),
      real("sigma_mean", "k0", "mean of sigma_xy - sigma_pre over the cycle", &R::sigma_mean),
      real("sigma_drift", "k0",
           "change of sigma_xy across the cycle (a transient; removed as a linear drift before the harmonics)",
           &R::sigma_drift),
      real("dissipated", "k0", "energy dissipated per unit area in the cycle, the loop integral of sigma d gamma",
           &R::dissipated),
      real("n_cc", "", "(N_make + N_break) / N at the cycle's end against the packing before t = 0", &R::n_cc),
      count("makes", "contacts made (events) within the cycle", &R::makes),
      count("breaks", "contacts broken (events) within the cycle", &R::breaks),
      count("steps", "integrator steps within the cycle", &R::steps),
      real("wall", "s", "wall time of the cycle", &R::wall),
  };
}

std::string cycle_dataset(const protocol::Loading& loading, const std::string& column) {
  if (!loading.has_cycles()) throw std::logic_error(fmt::format("{} files have no cycles", loading.schema()));
  for (const auto& c : cycle_columns(1.0))
    if (c.name == column) return run_group(loading) + "/cycles/" + column;
  throw std::logic_error(fmt::format("{} files have no per-cycle dataset {}", loading.schema(), column));
}

std::string sample_dataset(const protocol::Loading& loading, const std::string& column) {
  for (const auto& c : sample_columns(loading, 1.0, 1))
    if (c.name == column) return run_group(loading) + "/" + column;
  throw std::logic_error(fmt::format("{} files have no per-sample dataset {}", loading.schema(), column));
}

std::vector<EventColumn> event_columns() {
  using E = protocol::ContactEvent;
  return {
      {"t", "tau0", "time of the crossing", [](const E& e) { return e.t; }, {}, [](E& e, double v) { e.t = v; }, {}},
      {"gamma", "", "strain at the crossing", [](const E& e) { return e.gamma; }, {},
       [](E& e, double v) { e.gamma = v; }, {}},
      {"i", "", "first disk (index)", {}, [](const E& e) { return std::int64_t{e.i}; }, {},
       [](E& e, std::int64_t v) { e.i = static_cast<std::int32_t>(v); }},
      {"j", "", "second disk (index)", {}, [](const E& e) { return std::int64_t{e.j}; }, {},
       [](E& e, std::int64_t v) { e.j = static_cast<std::int32_t>(v); }},
      {"kind", "", "+1 make, -1 break", {}, [](const E& e) { return std::int64_t{e.kind}; }, {},
       [](E& e, std::int64_t v) { e.kind = static_cast<std::int32_t>(v); }},
      {"rate", "1 / tau0", "d delta / dt at the crossing", [](const E& e) { return e.rate; }, {},
       [](E& e, double v) { e.rate = v; }, {}},
      {"graze", "", "1 if the pair had crossed earlier within a decade of time", {},
       [](const E& e) { return std::int64_t{e.graze}; }, {},
       [](E& e, std::int64_t v) { e.graze = static_cast<std::int32_t>(v); }},
      // Files written before the excursions and steps were logged hold neither: NaN and -1.
      {"excursion", "", "largest |delta| of the pair since its previous crossing (NaN: its first in the run)",
       [](const E& e) { return e.excursion; }, {}, [](E& e, double v) { e.excursion = v; }, {}, true},
      {"steps", "", "integrator steps taken before the crossing (-1: not recorded)", {},
       [](const E& e) { return e.steps; }, {}, [](E& e, std::int64_t v) { e.steps = v; }, true},
  };
}

}  // namespace jamrheo::io
