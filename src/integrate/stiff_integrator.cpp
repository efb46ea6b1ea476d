#include "jamrheo/integrate/stiff_integrator.hpp"

#include <fmt/format.h>

#include "jamrheo/core/error.hpp"
#include "stiff_backends.hpp"

namespace jamrheo::integrate {

StiffMethod stiff_method_from_name(const std::string& name) {
  if (name == "bdf") return StiffMethod::kBdf;
  if (name == "esdirk") return StiffMethod::kEsdirk;
  throw InputError(fmt::format("unknown stiff method \"{}\": allowed are \"bdf\" and \"esdirk\"", name));
}

const char* name_of(StiffMethod m) { return m == StiffMethod::kBdf ? "bdf" : "esdirk"; }

std::unique_ptr<StiffIntegrator> make_stiff_integrator(Dynamics& dyn, const StiffOptions& opt) {
  return opt.method == StiffMethod::kBdf ? detail::make_bdf(dyn, opt) : detail::make_esdirk(dyn, opt);
}

}  // namespace jamrheo::integrate
