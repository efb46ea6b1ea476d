#pragma once
// Velocity Verlet, the explicit reference integrator (the paper's method), on the same right-hand
// side as CVODE. Positions are second-order accurate; with velocity-dependent (viscous) forces
// the acceleration at the end of a step is evaluated with the half-step velocity, which makes
// the scheme first order in dt overall. The rotational damping of the smallest disks sets its
// stability limit (dt < ~0.034 tau0 for the harmonic model at k0 = tau0 = 1).
#include <Eigen/Core>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate {

class VelocityVerlet {
 public:
  VelocityVerlet(Dynamics& dyn, double dt);
  void start(double t0, const Eigen::VectorXd& y0);
  /// Step with dt until t_target, the last step shortened to land on it. Rebuilds the pair list
  /// when a disk has moved a quarter of the skin.
  void advance_to(double t_target);
  double t() const { return t_; }
  const Eigen::VectorXd& y() const { return y_; }
  long steps() const { return steps_; }
  long rhs_evals() const { return rhs_evals_; }
  double dt() const { return dt_; }

 private:
  void step(double h);
  Dynamics* dyn_;
  double dt_;
  double t_ = 0.0;
  Eigen::VectorXd y_, f_;
  long steps_ = 0, rhs_evals_ = 0;
};

}  // namespace jamrheo::integrate
