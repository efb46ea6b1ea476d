#include "jamrheo/integrate/stiff_integrator.hpp"

#include "stiff_backends.hpp"

namespace jamrheo::integrate {

std::unique_ptr<StiffIntegrator> make_stiff_integrator(Dynamics& dyn, const StiffOptions& opt) {
  return opt.method == StiffMethod::kBdf ? detail::make_bdf(dyn, opt) : detail::make_esdirk(dyn, opt);
}

}  // namespace jamrheo::integrate
