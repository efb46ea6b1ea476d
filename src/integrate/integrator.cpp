#include "jamrheo/integrate/integrator.hpp"

#include <fmt/format.h>

#include "jamrheo/core/error.hpp"
#include "jamrheo/core/names.hpp"
#include "jamrheo/integrate/linear_response.hpp"
#include "jamrheo/integrate/stiff_integrator.hpp"
#include "jamrheo/integrate/velocity_verlet.hpp"

namespace jamrheo::integrate {
namespace {

constexpr NameTable<IntegratorKind, 4> kNames{{{
    {IntegratorKind::kCvode, "cvode"},
    {IntegratorKind::kEsdirk, "esdirk"},
    {IntegratorKind::kVerlet, "verlet"},
    {IntegratorKind::kModes, "modes"},
}}};

constexpr NameTable<LinearSolverKind, 3> kSolverNames{{{
    {LinearSolverKind::kAuto, "auto"},
    {LinearSolverKind::kSimplicial, "simplicial"},
    {LinearSolverKind::kSupernodal, "supernodal"},
}}};

}  // namespace

std::string_view name(LinearSolverKind kind) { return kSolverNames.name(kind); }
std::optional<LinearSolverKind> parse_linear_solver_kind(std::string_view s) { return kSolverNames.parse(s); }
std::string linear_solver_kind_names() { return kSolverNames.list(); }

std::string_view name(IntegratorKind kind) { return kNames.name(kind); }
std::optional<IntegratorKind> parse_integrator_kind(std::string_view s) { return kNames.parse(s); }
std::string integrator_kind_names() { return kNames.list(); }

std::unique_ptr<Integrator> make_integrator(Dynamics& dyn, const IntegratorOptions& opt) {
  switch (opt.kind) {
    case IntegratorKind::kModes:
      if (!dyn.options().linearised)
        throw InputError(
            "integrator = 'modes' solves the linearised dynamics exactly; it needs dynamics = 'linearised'");
      return std::make_unique<ModeSolution>(dyn);
    case IntegratorKind::kVerlet:
      if (dyn.stress_controlled())
        throw InputError(
            "integrator = 'verlet' integrates imposed strains only; under an imposed stress (creep) use 'cvode' or "
            "'esdirk'");
      if (dyn.options().events)
        throw InputError(
            "integrator = 'verlet' has no root finding: its scene takes contacts from the sign of the overlap "
            "(events = false)");
      return std::make_unique<VelocityVerlet>(dyn, opt.dt);
    case IntegratorKind::kCvode:
    case IntegratorKind::kEsdirk: {
      StiffOptions so = opt.stiff;
      so.method = opt.kind == IntegratorKind::kEsdirk ? StiffMethod::kEsdirk : StiffMethod::kBdf;
      so.roots = dyn.options().events;
      return make_stiff_integrator(dyn, so);
    }
  }
  throw InputError(fmt::format("unknown integrator (allowed: {})", integrator_kind_names()));
}

}  // namespace jamrheo::integrate
