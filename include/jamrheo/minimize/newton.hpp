#pragma once
// Newton polish on the sparse Hessian of H = U + P V, for a state already near a minimum
// (after FIRE). Rattlers are pushed off their neighbours and held fixed, one backbone disk is
// pinned against rigid translation; the rest, plus the box coordinates of `target`, form a
// positive-definite system at a stable minimum, factorised by sparse LDL^T.
#include <string>

#include "jamrheo/minimize/fire.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::minimize {

struct NewtonOptions {
  int max_iterations = 60;
  /// A rattler pushed off a neighbour is left at gap rattler_margin * (R_i + R_j): far below any
  /// length of the packing, above the displacements of a strain step of 1e-7.
  double rattler_margin = 1e-6;
  /// Converged when max |F| <= max(force_tol_rel * mean contact force, force_tol_abs) and
  /// |p - P| <= pressure_tol P and |sigma_xy| <= shear_tol P (when those are coordinates).
  double force_tol_rel = 1e-9;
  double force_tol_abs = 1e-13;
  double pressure_tol = 1e-9;
  double shear_tol = 1e-9;
  /// Full steps that change the contact network are taken even when the residual grows, at most
  /// this many times.
  int max_network_changes = 6;
  /// Once converged, Newton goes on towards the floor of double precision while a step still
  /// divides the residual by more than floor_gain (0: until a step no longer decreases it).
  double floor_gain = 0.0;
  /// Not converged, it gives up when stall_window iterations have divided the residual by less
  /// than stall_gain: a line search crawling across contact changes, where FIRE does better
  /// (0: never).
  int stall_window = 0;
  double stall_gain = 10.0;
  /// Give back the state as it came in when Newton does not converge. Semismooth steps across
  /// contact changes can land far from the minimum (after a plastic event the Hessian has soft
  /// modes), and a minimiser continuing from there may find another, distant minimum.
  bool restore_on_failure = false;
};

struct NewtonResult {
  int iterations = 0;
  bool converged = false;
  bool positive_definite = true;  ///< every factorisation had a positive diagonal
  Residual residual;
  double mean_contact_force = 0.0;
  physics::ContactNetwork network;
  std::size_t rattlers_in_contact = 0;  ///< rattlers that could not be freed of all contacts
  std::string message;
};

NewtonResult newton_polish(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law,
                           const Target& target, const NewtonOptions& opt = {});

/// FIRE to a loose tolerance, then Newton; while Newton cannot finish (the contact network is
/// not yet the final one), FIRE continues to a tolerance 100x tighter, up to `max_rounds` times.
/// FIRE stops at max|F| < fire_tol * (P, or the mean contact force at fixed box).
struct RelaxResult {
  std::size_t fire_iterations = 0;
  int newton_iterations = 0;
  int rounds = 0;
  NewtonResult newton;
  bool fire_exhausted = false;  ///< FIRE hit max_fire_iterations
};
RelaxResult relax_to_minimum(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law,
                             const Target& target, double fire_tol, std::size_t max_fire_iterations,
                             const NewtonOptions& nopt = {}, int max_rounds = 5);

/// Whether two sorted pair lists are the same.
bool same_pairs(const std::vector<neighbor::Pair>& a, const std::vector<neighbor::Pair>& b);

/// Move rattlers off every neighbour they overlap (they carry no load at a minimum, so this only
/// removes overlaps of the size of the residual force). Returns the number still in contact.
std::size_t free_rattlers(State& s, neighbor::VerletCache& nl, const std::vector<bool>& rattler, double margin);

}  // namespace jamrheo::minimize
