#pragma once
// The two implementations behind make_stiff_integrator (internal to src/integrate).
#include <memory>

#include "jamrheo/integrate/stiff_integrator.hpp"

namespace jamrheo::integrate::detail {
std::unique_ptr<StiffIntegrator> make_bdf(Dynamics& dyn, const StiffOptions& opt);
std::unique_ptr<StiffIntegrator> make_esdirk(Dynamics& dyn, const StiffOptions& opt);
}  // namespace jamrheo::integrate::detail
