#pragma once
// The contact law of the Durian bubble model (Durian 1995; paper Eqs. 2-4) in units k0 = 1.
#include <cmath>

namespace jamrheo::physics {

/// k(delta) = k0 delta^(alpha-2) (Eq. 3): alpha = 2 harmonic, alpha = 5/2 Hertzian; any alpha >= 2.
/// Overlap delta = 1 - r / (R_i + R_j) is dimensionless.
struct PowerLawContact {
  double alpha = 2.0;
  double tau0 = 1.0;  ///< viscous time of Eq. 4; 0 switches damping off

  /// delta^e, the exponents of the harmonic (0, 1, 2) and Hertzian (1/2, 3/2, 5/2) laws without
  /// a call to pow, which costs as much as the rest of a contact's force evaluation.
  double pow_(double delta, double e) const {
    if (e == 0.0) return 1.0;
    if (e == 1.0) return delta;
    if (e == 2.0) return delta * delta;
    if (e == 0.5) return std::sqrt(delta);
    if (e == 1.5) return delta * std::sqrt(delta);
    if (e == 2.5) return delta * delta * std::sqrt(delta);
    return std::pow(delta, e);
  }
  /// Contact stiffness k(delta).
  double stiffness(double delta) const { return pow_(delta, alpha - 2.0); }
  /// Magnitude of the repulsive elastic force, k(delta) delta.
  double force(double delta) const { return pow_(delta, alpha - 1.0); }
  /// Pair energy U = (R_i + R_j) delta^alpha / alpha, so that f = -grad U.
  double energy(double delta, double radius_sum) const { return radius_sum * pow_(delta, alpha) / alpha; }
  /// d^2U/dr^2 = (alpha - 1) delta^(alpha-2) / (R_i + R_j).
  double curvature(double delta, double radius_sum) const {
    return (alpha - 1.0) * pow_(delta, alpha - 2.0) / radius_sum;
  }
};

}  // namespace jamrheo::physics
