#pragma once
// The exact solution of the linearised dynamics y' = f0 + J0 y, y(0) = 0 (a step strain from
// rest), by the eigenmodes of the damped linear system: y(t) = Re V diag((e^(l t) - 1) / l) V^-1 f0.
// Zero modes that the step cannot excite (rigid translations, rattlers) are shifted to distinct
// negative eigenvalues first, so the eigenbasis is complete; this leaves y(t) unchanged because
// f0 has no component along them. Dense: O((5N)^3) once, then O((5N)^2) per time; meant for
// N up to a few hundred.
#include <Eigen/Core>
#include <complex>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/integrator.hpp"

namespace jamrheo::integrate {

class LinearResponse {
 public:
  /// `dyn` must be a linearised scene at a fixed strain (a step).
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

/// The complex shear modulus G*(omega) = G'(omega) + i G''(omega) of the linearised dynamics
/// `dyn` (a linearised scene) in the periodic steady state of gamma(t) = Re(gamma0 e^(i omega t)):
/// the stress change Re(G* gamma0 e^(i omega t)) that the exact solution of
/// (i omega - J0) y = b + i omega c carries (Dynamics::strain_forcing, rate_forcing), by a sparse
/// LU factorisation per frequency (measured at N = 1024, p = 1e-3: about 0.4 s a frequency). It is
/// i omega times the Fourier transform of the response to a true step, whose delta-function rate
/// also kicks the disks through the dashpots (protocol::relax's step leaves them at rest). For
/// sin(omega t): sigma = gamma0 (G' sin + G'' cos).
std::vector<std::complex<double>> complex_modulus(const Dynamics& dyn, const std::vector<double>& omegas);

/// The eigenmode solution behind the Integrator interface: advance_to(t) goes straight to t, and
/// interpolate() evaluates the solution at any time. The solution is a function of time alone:
/// start() takes its time and state only as where it is.
class ModeSolution final : public Integrator {
 public:
  explicit ModeSolution(const Dynamics& dyn) : modes_(dyn) {}
  void start(double t0, const Eigen::VectorXd& y0, double /*h0*/ = 0.0, double /*t_stop*/ = 0.0) override {
    t_ = t0;
    y_ = y0;
  }
  Outcome advance_to(double t_target) override {
    t_ = t_target;
    y_ = modes_.state(t_target);
    return Outcome::kReached;
  }
  void interpolate(double t, Eigen::VectorXd& out) const override { out = t == t_ ? y_ : modes_.state(t); }
  double last_step() const override { return 0.0; }
  SolverStats stats() const override { return {}; }

 private:
  LinearResponse modes_;
};

}  // namespace jamrheo::integrate
