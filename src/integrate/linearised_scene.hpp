#pragma once
// The linearised scene (SceneOptions::linearised): linear response about the packing before the
// strain, f(y) = f0 + J0 y. Contacts are frozen as they are in the packing, less those of rattlers
// (a rattler touching a neighbour at vanishing force has a tangential stiffness -f/r < 0, an
// unstable mode of the linear system that the nonlinear dynamics resolve by separating); f0 is
// K a with a the affine displacement of each pair, (gamma d0_y, 0), and f(packing) = 0 (the
// packing's residual forces, ~1e-15, are left out: this is the response to the strain alone).
// Under an imposed strain history (Dynamics::set_path) f = (gamma(t) / gamma_f0) f0 + J0 y +
// gamma_dot(t) c, with c the dashpot forces of the affine flow at unit rate across the frozen
// contacts: the system is linear in the strain and its rate.
// Internal to src/integrate: Dynamics owns one and hands its evaluations to it.
#include <Eigen/SparseCore>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate {

class LinearisedScene {
 public:
  /// Freezes the modes of `d` (built, not yet linearised) and builds f0 and J0 at its strain.
  explicit LinearisedScene(Dynamics& d);
  /// f at y, at the strain and rate d holds (Dynamics::rhs sets them for its t first).
  void rhs(const Dynamics& d, const double* y, double* ydot) const;
  const Eigen::SparseMatrix<double>& jacobian() const { return J0_; }
  /// The forcing per unit strain (b) and per unit strain rate (c): f = J0 y + gamma b + gamma_dot c.
  Eigen::VectorXd strain_forcing() const { return f0_ / f0_strain_; }
  const Eigen::VectorXd& rate_forcing() const { return c_; }
  /// The Newton blocks of Dynamics::newton_blocks at the packing (exact here: J is constant).
  void newton_blocks(const Dynamics& d, double c, Eigen::SparseMatrix<double>& K, Eigen::SparseMatrix<double>& H) const;
  /// The stress to first order about the packing before the strain.
  Observation observe(const Dynamics& d, const double* y) const;

 private:
  Eigen::VectorXd f0_;
  double f0_strain_ = 1.0;  ///< the strain f0_ is built at (1 for a scene built at zero strain)
  Eigen::VectorXd c_;
  Eigen::SparseMatrix<double> J0_;
};

}  // namespace jamrheo::integrate
