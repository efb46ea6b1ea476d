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

namespace jamrheo::physics {

/// The contact law with a smooth band (docs/model.md "The smooth band"): outside |delta| < eps
/// it is the law itself (the force phi = delta^(alpha-1) and the dashpot's k = delta^(alpha-2)
/// for delta >= eps, nothing for delta <= -eps); inside, each of phi and k is the polynomial
/// P(s) = s^4 (b4 + b5 s + b6 s^2) in s = (delta + eps) / (2 eps) that meets the law with its
/// value, slope and curvature at delta = eps and vanishes to third order at delta = -eps. Force,
/// stiffness and dashpot are then C^2 in delta, so that an integrator steps through a contact
/// that makes or breaks, or a pair grazing at delta ~ 0, as through any smooth right-hand side.
/// For alpha = 2 and 5/2 both polynomials are positive and increasing on the band (tested): the
/// band adds no attraction. The force differs from the law by at most max(phi(eps), |P|) on
/// the band, 3 eps / 16 ... eps for alpha = 2 (bounds in docs/model.md, tested).
struct BandedContact {
  PowerLawContact law;
  double eps = 0.0;  ///< half-width of the band in overlap (> 0)

  BandedContact() = default;
  BandedContact(const PowerLawContact& l, double band) : law(l), eps(band) {
    const double a = law.alpha;
    // phi, phi', phi'' and k, k', k'' at eps, as derivatives in s (d/ds = 2 eps d/d delta).
    const double h = 2.0 * eps;
    set(force_, law.force(eps), h * (a - 1.0) * law.pow_(eps, a - 2.0),
        h * h * (a - 1.0) * (a - 2.0) * std::pow(eps, a - 3.0));
    set(damp_, law.stiffness(eps), h * (a - 2.0) * std::pow(eps, a - 3.0),
        h * h * (a - 2.0) * (a - 3.0) * std::pow(eps, a - 4.0));
    // Energy above the band: the law's plus the constant that makes it the integral of the force.
    energy_shift_ = h * (force_[0] / 5.0 + force_[1] / 6.0 + force_[2] / 7.0) - law.pow_(eps, a) / a;
  }

  /// Repulsive force magnitude phi(delta).
  double force(double d) const {
    if (d >= eps) return law.force(d);
    return d <= -eps ? 0.0 : value(force_, s_of(d));
  }
  /// d phi / d delta.
  double dforce(double d) const {
    if (d >= eps) return (law.alpha - 1.0) * law.pow_(d, law.alpha - 2.0);
    return d <= -eps ? 0.0 : slope(force_, s_of(d)) / (2.0 * eps);
  }
  /// The dashpot's k(delta) of Eq. 4.
  double stiffness(double d) const {
    if (d >= eps) return law.stiffness(d);
    return d <= -eps ? 0.0 : value(damp_, s_of(d));
  }
  /// dk / d delta.
  double dstiffness(double d) const {
    if (d >= eps) return law.alpha == 2.0 ? 0.0 : (law.alpha - 2.0) * law.pow_(d, law.alpha - 3.0);
    return d <= -eps ? 0.0 : slope(damp_, s_of(d)) / (2.0 * eps);
  }
  /// Pair energy, (R_i + R_j) times the integral of phi from -eps: the law's energy plus a
  /// constant of order eps^alpha above the band, so that the force is its gradient everywhere.
  double energy(double d, double radius_sum) const {
    if (d >= eps) return radius_sum * (law.pow_(d, law.alpha) / law.alpha + energy_shift_);
    if (d <= -eps) return 0.0;
    const double s = s_of(d);
    const auto& b = force_;
    return radius_sum * 2.0 * eps * s * s * s * s * s * (b[0] / 5.0 + s * (b[1] / 6.0 + s * b[2] / 7.0));
  }
  /// The coefficients b4, b5, b6 of the force's and the dashpot's polynomials.
  const double* force_coefficients() const { return force_; }
  const double* dashpot_coefficients() const { return damp_; }

 private:
  double force_[3] = {0.0, 0.0, 0.0};
  double damp_[3] = {0.0, 0.0, 0.0};
  double energy_shift_ = 0.0;
  double s_of(double d) const { return (d + eps) / (2.0 * eps); }
  /// b from P(1) = f, P'(1) = f1, P''(1) = f2.
  static void set(double* b, double f, double f1, double f2) {
    b[0] = 15.0 * f - 5.0 * f1 + 0.5 * f2;
    b[1] = -24.0 * f + 9.0 * f1 - f2;
    b[2] = 10.0 * f - 4.0 * f1 + 0.5 * f2;
  }
  static double value(const double* b, double s) { return s * s * s * s * (b[0] + s * (b[1] + s * b[2])); }
  static double slope(const double* b, double s) {
    return s * s * s * (4.0 * b[0] + s * (5.0 * b[1] + s * 6.0 * b[2]));
  }
};

}  // namespace jamrheo::physics
