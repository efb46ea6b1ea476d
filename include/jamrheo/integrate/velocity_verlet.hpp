#pragma once
// Velocity Verlet, the explicit reference integrator (the paper's method), on the same right-hand
// side as CVODE. Positions are second-order accurate; with velocity-dependent (viscous) forces
// the acceleration at the end of a step is evaluated with the half-step velocity, which makes
// the scheme first order in dt overall. The rotational damping of the smallest disks sets its
// stability limit (dt < ~0.034 tau0 for the harmonic model at k0 = tau0 = 1). Contacts follow
// the sign of the overlap (no root finding).
#include <Eigen/Core>

#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/integrator.hpp"

namespace jamrheo::integrate {

class VelocityVerlet final : public Integrator {
 public:
  /// Steps taken by one advance_to() at most, so that a caller polls between them.
  static constexpr long kStepsPerAdvance = 2000;

  VelocityVerlet(Dynamics& dyn, double dt);
  /// h0 and t_stop are not used: the step is dt.
  void start(double t0, const Eigen::VectorXd& y0, double h0 = 0.0, double t_stop = 0.0) override;
  /// Step with dt towards t_target, at most kStepsPerAdvance steps; the last step is shortened to
  /// land on t_target. Rebuilds the pair list when it is stale (Dynamics::pairs_stale).
  Outcome advance_to(double t_target) override;
  /// Only at t() itself: Verlet keeps no dense output.
  void interpolate(double t, Eigen::VectorXd& out) const override;
  double last_step() const override { return dt_; }
  SolverStats stats() const override;

 private:
  void step(double h);
  Dynamics* dyn_;
  double dt_;
  Eigen::VectorXd f_;
  long steps_ = 0, rhs_evals_ = 0;
};

}  // namespace jamrheo::integrate
