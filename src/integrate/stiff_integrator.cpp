#include "jamrheo/integrate/stiff_integrator.hpp"

#include "stiff_backends.hpp"

namespace jamrheo::integrate {

Integrator::Outcome StiffIntegrator::advance_to(double t_target) {
  switch (step()) {
    case StepOutcome::kRoot:
      return Outcome::kEvent;
    case StepOutcome::kStop:
      return Outcome::kReached;
    case StepOutcome::kStep:
      break;
  }
  return t_ >= t_target ? Outcome::kReached : Outcome::kStep;
}

std::unique_ptr<StiffIntegrator> make_stiff_integrator(Dynamics& dyn, const StiffOptions& opt) {
  return opt.method == StiffMethod::kBdf ? detail::make_bdf(dyn, opt) : detail::make_esdirk(dyn, opt);
}

}  // namespace jamrheo::integrate
