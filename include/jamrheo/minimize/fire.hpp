#pragma once
// FIRE 2.0 (Bitzek et al., PRL 97, 170201 (2006); Guénolé et al., Comput. Mater. Sci. 175,
// 109584 (2020)) on the enthalpy H = U + P V, with the box's log-strain and shear as extra
// coordinates when asked (shear-stabilised preparation, Dagois-Bohy et al. 2012).
#include <cstddef>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::minimize {

/// What the minimiser may move, and the pressure it targets.
struct Target {
  double pressure = 0.0;    ///< P in H = U + P V (only enters with box_volume)
  bool box_volume = false;  ///< box area is a coordinate (target pressure P)
  bool box_shear = false;   ///< box shear strain is a coordinate (target sigma_xy = 0)
};

/// Residuals of a state, in the units the tolerances use.
struct Residual {
  double max_force = 0.0;       ///< max_i |F_i| over free disks, units k0
  double pressure = 0.0;        ///< p of the contact stress
  double pressure_error = 0.0;  ///< |p - P| / P (box_volume only)
  double sigma_xy = 0.0;        ///< shear stress
};

struct FireOptions {
  double dt_start = 0.1;     ///< initial step, tau0-free units of FIRE (unit masses)
  double dt_max_factor = 5;  ///< dt_max = factor * dt_start (larger is unstable for harmonic disks of unit mass)
  double dt_min_factor = 0.02;
  int n_delay = 20;
  double f_inc = 1.1;
  double f_dec = 0.5;
  double alpha_start = 0.25;
  double f_alpha = 0.99;
  std::size_t max_iterations = 10'000'000;
  double force_tol = 1e-12;    ///< stop when max |F_i| < force_tol ...
  double pressure_tol = 1e-6;  ///< ... and |p - P| < pressure_tol P ...
  double shear_tol = 1e-6;     ///< ... and |sigma_xy| < shear_tol P (box_shear only)
  /// Box coordinates enter as X = box_scale * sqrt(N) * (eps, g); 1 makes their curvature per
  /// unit X of order one like a disk's (d2H/deps2 and d2H/dg2 grow as N).
  double box_scale = 1.0;
};

struct FireResult {
  std::size_t iterations = 0;
  bool converged = false;
  Residual residual;
};

FireResult fire_minimize(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law, const Target& target,
                         const FireOptions& opt);

}  // namespace jamrheo::minimize
