#pragma once
// The stiff integrators of the particle equations, behind one interface: SUNDIALS CVODE's BDF
// (variable order 1..5, a multistep history) and ARKODE's ESDIRK (one-step, L-stable, stiffly
// accurate tables), both with Newton iterations whose systems are solved by a sparse LDL^T
// factorisation of the reduced matrix K = diag(M, I) + c B + c^2 diag(H, 0) (see
// Dynamics::newton_blocks), and root finding on the pair overlaps (6.4 API). The two
// implementation files are the only code that includes <cvode/...> and <arkode/...>.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "jamrheo/integrate/integrator.hpp"

namespace jamrheo::integrate {

/// A restart (start() after the first) of BDF begins again at order 1 with first step h0 (0: its
/// own estimate); ESDIRK keeps its step size (h0 > 0 caps it). Root functions are re-initialised
/// from the dynamics' current pairs and modes.
class StiffIntegrator : public Integrator {
 public:
  enum class StepOutcome { kStep, kRoot, kStop };
  /// One internal step (or up to a root or the stop time).
  virtual StepOutcome step() = 0;
  /// One internal step: kReached once it has passed t_target or stopped at t_stop.
  Outcome advance_to(double t_target) final;

 protected:
  StiffIntegrator() = default;
  double t_stop_ = 0.0;
};

/// The integrator of `opt.method` over `dyn` (which must outlive it).
std::unique_ptr<StiffIntegrator> make_stiff_integrator(Dynamics& dyn, const StiffOptions& opt);

}  // namespace jamrheo::integrate
