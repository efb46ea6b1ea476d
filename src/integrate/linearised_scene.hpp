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
//
// Its strained equilibrium is y_eq(gamma) = gamma U1, with U1 the displacements per unit strain
// that balance the forcing (J0 U1 + b = 0, velocities and spins 0), solved once. The stiff
// integrators integrate the deviation z = y - gamma(t) U1 instead of y (deviation_rhs):
//   dz/dt = J0 z + gamma(t) r + gamma_dot(t) (c - U1),   r = J0 U1 + b (its rounding, ~1e-16 |b|).
// Near equilibrium the terms of J0 y cancel and leave a rounding of ~eps |J0| |y| that an implicit
// step turns into a correction of ~eps (h / tau0) |y|, which no Newton iteration shrinks: the step
// stops growing (benchmarks/results/rounding_floor.md). The terms of J0 z are of order |z|, which
// vanishes with the deviation, and the floor with it.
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
  void newton_blocks(const Dynamics& d, double c, NewtonBlocks& out) const;
  /// The stress to first order about the packing before the strain.
  Observation observe(const Dynamics& d, const double* y) const;
  /// Whether U1 was found: the frozen network less rattlers is rigid but for its translations
  /// (a floppy network has no unique equilibrium; its scene integrates y itself).
  bool has_equilibrium() const { return U1_.size() != 0; }
  /// U1, the equilibrium per unit strain (empty without one).
  const Eigen::VectorXd& equilibrium_per_strain() const { return U1_; }
  /// dz/dt of the deviation z = y - gamma U1, at the strain and rate d holds.
  void deviation_rhs(const Dynamics& d, const double* z, double* zdot) const;

 private:
  Eigen::VectorXd f0_;
  double f0_strain_ = 1.0;  ///< the strain f0_ is built at (1 for a scene built at zero strain)
  Eigen::VectorXd c_;
  Eigen::SparseMatrix<double> J0_;
  Eigen::VectorXd U1_;        ///< equilibrium per unit strain (empty: none)
  Eigen::VectorXd residual_;  ///< J0 U1 + b
  Eigen::VectorXd rate_dev_;  ///< c - U1
  void solve_equilibrium(const Dynamics& d);
};

}  // namespace jamrheo::integrate
