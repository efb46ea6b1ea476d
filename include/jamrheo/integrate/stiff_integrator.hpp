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

enum class StiffMethod {
  kBdf,     ///< CVODE, variable-order BDF: a restart drops the history and begins at order 1
  kEsdirk,  ///< ARKODE, ESDIRK of order 3 (ARK324L2SA): a restart keeps the step size, there is no history to lose
};

struct StiffOptions {
  StiffMethod method = StiffMethod::kBdf;
  double rtol = 1e-8;
  Eigen::VectorXd atol;                   ///< absolute tolerance per unknown
  int max_order = 5;                      ///< BDF: order limit (1..5)
  bool stability_limit_detection = true;  ///< BDF only
  double max_step = 0.0;                  ///< 0: no limit
  bool roots = true;                      ///< root finding on the overlaps (needs Dynamics events)
};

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
  /// The current order.
  virtual int last_order() const = 0;

 protected:
  StiffIntegrator() = default;
  double t_stop_ = 0.0;
};

/// The integrator of `opt.method` over `dyn` (which must outlive it).
std::unique_ptr<StiffIntegrator> make_stiff_integrator(Dynamics& dyn, const StiffOptions& opt);

}  // namespace jamrheo::integrate
