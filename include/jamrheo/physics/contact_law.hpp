#pragma once
// The contact law of the Durian bubble model (Durian 1995; paper Eqs. 2-4) in units k0 = 1, and
// its pair evaluator: the one place where a pair's forces, energy and their derivatives are
// written, used by the forces and stress (physics/interactions), the Hessian and G0
// (physics/hessian), and the right-hand side and Jacobian of the dynamics (integrate/).
#include <cmath>

#include "jamrheo/core/types.hpp"

namespace jamrheo::physics {

/// k(delta) = k0 delta^(alpha-2) (Eq. 3): alpha = 2 harmonic, alpha = 5/2 Hertzian; any alpha >= 2.
/// Overlap delta = 1 - r / (R_i + R_j) is dimensionless.
///
/// Every function is continued to negative overlap as an odd force and an even stiffness and
/// energy: the dynamics holds a pair in contact by its mode while the root finder brackets the
/// crossing, and sees a smooth law there (for alpha = 2: phi = delta, k = 1 on both sides). At
/// positive overlap the continuation is the law itself, to the last bit.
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
  /// Contact stiffness k(delta) = |delta|^(alpha-2).
  double stiffness(double delta) const { return pow_(std::abs(delta), alpha - 2.0); }
  /// dk/d delta (odd); 0 for the harmonic law and at delta = 0.
  double dstiffness(double delta) const {
    if (alpha == 2.0 || delta == 0.0) return 0.0;
    return std::copysign((alpha - 2.0) * pow_(std::abs(delta), alpha - 3.0), delta);
  }
  /// The repulsive elastic force phi(delta) = k(delta) delta (odd).
  double force(double delta) const { return std::copysign(pow_(std::abs(delta), alpha - 1.0), delta); }
  /// d phi / d delta = (alpha - 1) |delta|^(alpha-2).
  double dforce(double delta) const { return (alpha - 1.0) * pow_(std::abs(delta), alpha - 2.0); }
  /// Pair energy U = (R_i + R_j) |delta|^alpha / alpha, so that f = -grad U.
  double energy(double delta, double radius_sum) const { return radius_sum * pow_(std::abs(delta), alpha) / alpha; }
  /// phi(delta0 + ddelta) - phi(delta0) to relative precision however small ddelta is (the
  /// dynamics' force changes under a strain of 1e-9): exact for the harmonic law, by expm1 and
  /// log1p of the ratio of overlaps for any other where both overlaps have one sign.
  double force_increment(double delta0, double ddelta) const {
    const double delta = delta0 + ddelta;
    if (alpha == 2.0) return ddelta;
    if (delta0 != 0.0 && (delta > 0) == (delta0 > 0) && std::abs(ddelta) < 0.5 * std::abs(delta0))
      return force(delta0) * std::expm1((alpha - 1.0) * std::log1p(ddelta / delta0));
    return force(delta) - force(delta0);
  }
  /// d^2U/dr^2 = (alpha - 1) |delta|^(alpha-2) / (R_i + R_j).
  double curvature(double delta, double radius_sum) const { return dforce(delta) / radius_sum; }

  /// The law across the smooth band |delta| < eps (docs/model.md "The smooth band"): the force
  /// phi and the dashpot's stiffness k, each the quintic that meets 0 (with its first two
  /// derivatives) at -eps and the real law (with its first two derivatives) at +eps, so that both
  /// are C^2 in delta everywhere; with the slopes d phi/d delta and dk/d delta and the energy
  /// (R_i + R_j) times the integral of phi from -eps.
  struct Band {
    double phi, dphi, k, dk, energy_per_radius_sum;
  };
  Band band(double delta, double eps) const {
    const double h = 2.0 * eps, s = (delta + eps) / h;
    // The real law and its first two derivatives at +eps.
    const double f1 = force(eps), d1 = dforce(eps);
    const double s1 = alpha == 2.0 ? 0.0 : (alpha - 1.0) * (alpha - 2.0) * pow_(eps, alpha - 3.0);
    const double k1 = stiffness(eps), kd1 = dstiffness(eps);
    const double ks1 = alpha == 2.0 || alpha == 3.0 ? 0.0 : (alpha - 2.0) * (alpha - 3.0) * pow_(eps, alpha - 4.0);
    Band b{};
    quintic(s, h, f1, h * d1, h * h * s1, b.phi, b.dphi, &b.energy_per_radius_sum);
    quintic(s, h, k1, h * kd1, h * h * ks1, b.k, b.dk, nullptr);
    return b;
  }

 private:
  /// F(s) = a s^3 + b s^4 + c s^5 on s in [0, 1] with F = F' = F'' = 0 at 0 and F = f1,
  /// dF/ds = D, d2F/ds2 = S at 1; value, its slope in delta (s = (delta + eps) / h), and
  /// h times its integral from 0.
  static void quintic(double s, double h, double f1, double D, double S, double& value, double& slope,
                      double* integral) {
    const double a = 10.0 * f1 - 4.0 * D + 0.5 * S;
    const double b = -15.0 * f1 + 7.0 * D - S;
    const double c = 6.0 * f1 - 3.0 * D + 0.5 * S;
    const double s2 = s * s, s3 = s2 * s;
    value = s3 * (a + s * (b + s * c));
    slope = s2 * (3.0 * a + s * (4.0 * b + s * 5.0 * c)) / h;
    if (integral) *integral = h * s3 * s * (a / 4.0 + s * (b / 5.0 + s * c / 6.0));
  }
};

/// The Hessian of a pair energy in dr with force phi and slope dphi = d phi / d delta:
/// U'' n n^T + (U' / r)(1 - n n^T), U' = -phi, U'' = dphi / (R_i + R_j).
inline Mat2 pair_hessian(double phi, double dphi, double radius_sum, double r, const Vec2& n) {
  const Mat2 nn = n * n.transpose();
  return (dphi / radius_sum) * nn + (-phi / r) * (Mat2::Identity() - nn);
}

/// One pair as every evaluation sees it (in the manner of HOOMD-blue's pair evaluators): made from
/// the law and the pair's geometry, it gives the pair's forces on disk i and the second
/// derivative of its energy. dr = r_j - r_i (the image of j), r = |dr|, n = dr / r.
struct DurianPair {
  const PowerLawContact& law;
  double delta;       ///< overlap 1 - r / (R_i + R_j); negative for a pair held in contact
  double r;           ///< centre distance
  double radius_sum;  ///< R_i + R_j
  Vec2 n;             ///< unit vector from i to j

  /// Eq. 2: the elastic force on i, -phi(delta) n (pointing away from j).
  Vec2 elastic_force() const { return -law.force(delta) * n; }
  /// Eq. 4: the viscous force on i for the relative surface velocity dv at the contact,
  /// -tau0 k(delta) dv.
  Vec2 viscous_force(const Vec2& dv) const { return -law.tau0 * law.stiffness(delta) * dv; }
  /// The pair's energy.
  double energy() const { return law.energy(delta, radius_sum); }
  /// The Hessian of the pair energy in dr, which is also d f_i / d dr of the elastic force:
  /// U'' n n^T + (U' / r)(1 - n n^T) with U' = -phi, U'' = phi' / (R_i + R_j).
  Mat2 hessian() const { return pair_hessian(law.force(delta), law.dforce(delta), radius_sum, r, n); }
};

}  // namespace jamrheo::physics
