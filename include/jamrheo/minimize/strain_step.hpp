#pragma once
// Strain and re-minimise (docs/model.md, protocols 2 and 5): an affine shear step x -> x + dgamma y with
// the Lees–Edwards offset shifted by dgamma Ly, then the disks re-minimised at fixed box. Newton
// on the Hessian first (it crosses a few contact changes as semismooth steps); where it does not
// converge, the state it came in with goes to FIRE and Newton again; where Newton cycles across a
// contact at zero overlap (a degenerate minimum), FIRE alone to the floor of the residual force.
// Used by the step modulus and by quasistatic shear.
#include <cstddef>
#include <cstdint>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/minimize/newton.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::minimize {

/// The affine shear step of every disk and of the box at fixed area.
void affine_shear(State& s, double dgamma);

/// The shear step as the linear response of a minimum predicts it: the affine step plus the
/// non-affine displacements u = -H_uu^-1 H_ug dgamma of the backbone, from the Hessian of the
/// elastic energy without rattlers (they carry no load and move affinely). Newton then starts a
/// step of second order in dgamma from the new minimum, where after the affine step alone a
/// contact of small overlap can open and close again. Returns false, with the affine step taken,
/// where the backbone's Hessian is not positive definite or the prediction has more energy than
/// the affine step.
bool linear_response_shear(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law, double dgamma);

struct ReminimiseOptions {
  double fire_tol = 1e-8;                        ///< FIRE hands over to Newton at max|F| < fire_tol x mean force
  std::size_t max_fire_iterations = 10'000'000;  ///< FIRE budget of one re-minimisation
};

struct ReminimiseResult {
  NewtonResult newton;  ///< the final state's residual, network and convergence
  std::int64_t fire_iterations = 0;
  int newton_iterations = 0;
  bool converged = false;
};

/// Re-minimise `s` at fixed box (after a strain step).
ReminimiseResult reminimise(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law,
                            const ReminimiseOptions& opt = {});

struct StepModulus {
  double G0 = 0.0;  ///< (sigma(+dgamma) - sigma(-dgamma)) / (2 dgamma)
  double dgamma = 0.0;
  double sigma_plus = 0.0, sigma_minus = 0.0;
  bool contacts_changed = false;  ///< a load-bearing (backbone) contact was made or broken by either step
  int newton_iterations = 0;
  double max_force = 0.0;  ///< worst residual of the two re-minimised states
  bool converged = false;
};

/// G0 by imposing +/- dgamma and re-minimising the disks at fixed box.
StepModulus shear_modulus_step(const State& s, const physics::PowerLawContact& law, double dgamma);

}  // namespace jamrheo::minimize
