#pragma once
// The exact solution of the linearised dynamics y' = f0 + J0 y, y(0) = 0 (a step strain from
// rest), by the eigenmodes of the damped linear system: y(t) = Re V diag((e^(l t) - 1) / l) V^-1 f0.
// Zero modes that the step cannot excite (rigid translations, rattlers) are shifted to distinct
// negative eigenvalues first, so the eigenbasis is complete; this leaves y(t) unchanged because
// f0 has no component along them. Dense: O((5N)^3) once, then O((5N)^2) per time; meant for
// N up to a few hundred.
#include <Eigen/Core>
#include <complex>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate {

class LinearResponse {
 public:
  /// `dyn` must be a linearised scene.
  explicit LinearResponse(const Dynamics& dyn);
  /// The unknowns at time t.
  Eigen::VectorXd state(double t) const;
  /// Slowest decay rate among the excited modes (-max Re l over modes with weight), 1/tau0.
  double slowest_rate() const { return slowest_rate_; }

 private:
  Eigen::MatrixXcd V_;
  Eigen::VectorXcd lambda_, z_;
  double slowest_rate_ = 0.0;
};

}  // namespace jamrheo::integrate
