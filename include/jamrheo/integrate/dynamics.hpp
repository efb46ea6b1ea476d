#pragma once
// The particle equations of the Durian bubble model as a first-order ODE system (SPEC "Units
// and model"), written in displacements from a reference configuration.
//
// Reference: the packing r0_i in its box, deformed affinely by the imposed strain gamma
// (x -> x + gamma y, Lees–Edwards offset shifted by gamma Ly). Unknowns, per disk:
//   u_i  displacement from the affinely strained reference (2),
//   v_i  velocity (2),
//   w_i  spin (1, absent when spins are off).
// Pair vectors are r_ij = S(gamma) d0_ij + u_j - u_i with d0_ij the reference pair vector of the
// image chosen when the pair list was built and S(gamma) = [[1, gamma], [0, 1]], so the imposed
// strain enters exactly (not through rounded absolute positions) and a strain of 1e-9 is
// resolved to the last digits of the displacements.
//
// Contacts are a hybrid system: each candidate pair carries a mode (in / out) that the
// right-hand side reads instead of the sign of the overlap; root functions on the overlaps
// locate the crossings, and the caller flips modes there and restarts the integrator.
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "jamrheo/core/state.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::integrate {

/// What the scene models. Everything not modelled is left out of the equations and reported.
struct SceneOptions {
  bool spins = true;           ///< disks rotate; the contact velocity has the spin term
  bool kinetic_stress = true;  ///< kinetic term of the stress (Eq. 5)
  bool events = true;          ///< contact modes switched at root-found crossings (else: sign of the overlap)
  bool linearised = false;     ///< dynamics linearised about the packing before the strain (contacts frozen)
  double skin = 0.3;           ///< neighbour-list skin, mean diameters
  /// Leave out the forces of the packing's contacts before the strain, so that the packing is an
  /// exact equilibrium: its residual forces (~1e-15 after preparation) then drive no motion.
  bool subtract_residual_forces = false;
};

/// One candidate pair: disks i < j, the image n of j, pair vector d0 in the packing before the
/// strain. Its length r0, overlap delta0 and elastic force f0 (on i, law continued to delta < 0)
/// are derived.
struct ReferencePair {
  std::int32_t i;
  std::int32_t j;
  int n;
  Vec2 d0;
  double r0 = 0.0;
  double delta0 = 0.0;
  Vec2 f0 = Vec2::Zero();
};

struct Observation {
  Mat2 sigma = Mat2::Zero();          ///< stress tensor of Eq. 5, tension positive
  Mat2 dsigma = Mat2::Zero();         ///< sigma minus the stress of the packing before the strain
  Mat2 sigma_viscous = Mat2::Zero();  ///< its viscous part
  double energy = 0.0;                ///< elastic energy
  double kinetic = 0.0;               ///< kinetic energy, translational plus rotational
  std::size_t contacts = 0;           ///< pairs with positive overlap
};

class Dynamics {
 public:
  /// The packing (at rest or not) is the reference; `gamma` is the strain imposed on it.
  Dynamics(const State& packing, const physics::PowerLawContact& law, double gamma, const SceneOptions& opt);

  std::size_t particles() const { return n_; }
  /// Number of unknowns: 4N, plus N with spins.
  Index size() const { return size_; }
  bool spins() const { return opt_.spins; }
  const SceneOptions& options() const { return opt_; }
  const physics::PowerLawContact& law() const { return law_; }
  double gamma() const { return gamma_; }
  /// Flow start-up: the reference strain grows as gamma(t) = gamma + gamma_dot t, images move
  /// with gamma_dot Ly, and velocities are taken relative to the affine flow of the reference,
  /// v_lab = gamma_dot y0 x + w. Zero (the default) is a fixed strain.
  void set_gamma_dot(double gamma_dot);
  double gamma_dot() const { return gamma_dot_; }
  /// Move the reference to time t (start-up); every evaluation uses the reference of the last call.
  void set_time(double t) const { gamma_ = gamma_start_ + gamma_dot_ * t; }
  double area() const { return box0_.area(); }
  Index u_index(std::size_t i) const { return static_cast<Index>(2 * i); }
  Index v_index(std::size_t i) const { return static_cast<Index>(2 * n_ + 2 * i); }
  Index w_index(std::size_t i) const { return static_cast<Index>(4 * n_ + i); }

  /// dy/dt = f(y): du/dt = v, m dv/dt = sum of contact forces, I dw/dt = sum of torques.
  void rhs(const double* y, double* ydot) const;
  /// The exact Jacobian df/dy (sparse, pattern of the pairs in contact).
  Eigen::SparseMatrix<double> jacobian(const double* y) const;

  /// The Newton matrix of an implicit step, I - c J, reduced to the velocities and spins by
  /// eliminating du = b_u + c dv: K(c) = diag(M, I) + c B + c^2 diag(H, 0), with B the damping
  /// matrix (from the dissipation function) and H the elastic Hessian. K is symmetric and
  /// positive definite; it drops the velocity-dependent parts of the position derivatives
  /// (exact at rest and for the linearised scene). Also returns H (2N x 2N).
  void newton_blocks(const double* y, double c, Eigen::SparseMatrix<double>& K, Eigen::SparseMatrix<double>& H) const;
  /// Unknowns of the reduced system: 2N velocities plus N spins (with spins).
  Index reduced_size() const { return static_cast<Index>(opt_.spins ? 3 * n_ : 2 * n_); }
  /// Mass of reduced unknown k (m_i for velocities, I_i for spins).
  double reduced_mass(Index k) const;

  /// Stress, energies and contacts at y.
  Observation observe(const double* y) const;

  /// Root functions: the overlap delta of every candidate pair (a pair that is sliding returns 1).
  void overlaps(const double* y, double* g) const;
  double overlap(std::size_t pair, const double* y) const;
  /// d delta / dt of a pair.
  double overlap_rate(std::size_t pair, const double* y) const;
  /// The soonest crossing ahead, by linear extrapolation of each overlap with its rate at y: the
  /// time from now until the first pair (not sliding) reaches zero in the direction its mode waits
  /// for; infinity if none is heading there.
  double time_to_next_crossing(const double* y) const;
  /// Root directions by mode: a pair in contact waits for delta to fall (-1), one out for it to rise (+1).
  std::vector<int> root_directions() const;

  const std::vector<ReferencePair>& pairs() const { return pairs_; }
  /// Contact mode of each candidate pair (1 in contact, 0 not).
  const std::vector<std::uint8_t>& modes() const { return mode_; }
  void set_mode(std::size_t pair, bool in_contact);
  /// Give up root finding on a pair (grazing): its mode then follows the sign of delta.
  void set_sliding(std::size_t pair);
  bool sliding(std::size_t pair) const { return sliding_[pair] != 0; }
  /// Set every mode from the sign of the overlap at y; returns how many changed.
  std::size_t sync_modes(const double* y);
  /// Incremented whenever the set of pairs in the Jacobian pattern may have changed.
  std::uint64_t pattern_version() const { return pattern_version_; }

  /// Rebuild the candidate pairs at y. Modes of persisting pairs are kept, new pairs start in
  /// the mode of their sign; returns the number of candidate pairs.
  std::size_t rebuild(const double* y);
  /// max_i |u_i - u_i(at the last rebuild)| plus the affine displacement of the reference across
  /// a pair since then; the list is stale once this reaches skin / 2.
  double max_displacement_since_build(const double* y) const;
  std::size_t rebuilds() const { return rebuilds_; }
  /// Displacements at the last rebuild (for checkpoints).
  const Vec2Array& u_at_build() const { return u_build_; }
  /// Put back pairs, modes and build displacements saved by a checkpoint.
  void restore_pairs(std::vector<ReferencePair> pairs, std::vector<std::uint8_t> modes,
                     std::vector<std::uint8_t> sliding, Vec2Array u_build);

  /// Absolute position of disk i (not wrapped).
  Vec2 position(std::size_t i, const double* y) const;
  /// The current configuration as a State (positions wrapped into the box).
  State state(const double* y, double time) const;
  /// Stress of the unstrained, unmoved reference (the pre-step stress of the packing).
  Mat2 reference_stress() const;

 private:
  struct PairGeometry {
    Vec2 dr, rhat, delta_pos;  ///< delta_pos: dr - d0, the affine plus non-affine change
    double r, rs, delta;
  };
  PairGeometry geometry(const ReferencePair& p, const double* y, double gamma) const;
  void complete(ReferencePair& p) const;
  Vec2 force_change(const ReferencePair& p, const PairGeometry& g) const;
  /// d f_i / d dr of a pair's elastic force at the packing before the strain.
  Mat2 linear_stiffness(const ReferencePair& p) const;
  /// Relative surface velocity at the contact of pair p with tangent t (v, w point into y).
  Vec2 contact_velocity(const ReferencePair& p, const Vec2& t, const double* v, const double* w) const;
  /// Viscous force on disk i of pair p, f^v = -tau0 k(delta) dv^c (Eq. 4), for contact normal
  /// nhat (tangent its left perpendicular) and overlap delta.
  Vec2 viscous_force(const ReferencePair& p, const Vec2& nhat, double delta, const double* v, const double* w) const;
  Observation observe_linear(const double* y) const;
  /// Kinetic energy into o; returns sum_i m_i v~_i v~_i^T (v, w point into y).
  Mat2 kinetic_part(const double* v, const double* w, Observation& o) const;
  bool in_contact(std::size_t k, double delta) const;
  void nonlinear_rhs(const double* y, double* ydot) const;
  Eigen::SparseMatrix<double> nonlinear_jacobian(const double* y) const;

  std::size_t n_ = 0;
  Index size_ = 0;
  physics::PowerLawContact law_;
  mutable double gamma_ = 0.0;  ///< current strain of the reference
  double gamma_start_ = 0.0;
  double gamma_dot_ = 0.0;
  double gamma_build_ = 0.0;  ///< reference strain at the last rebuild
  SceneOptions opt_;
  geometry::LeesEdwardsBox box0_;  ///< box of the reference packing
  geometry::LeesEdwardsBox box_;   ///< box strained by gamma
  Vec2Array r0_;
  std::vector<double> radius_, mass_, inertia_;
  std::vector<ReferencePair> pairs_;
  std::vector<std::uint8_t> mode_, sliding_;
  mutable std::vector<double> base_;  ///< scratch of rhs: forces before the strain
  Vec2Array u_build_;
  std::uint64_t pattern_version_ = 0;
  std::size_t rebuilds_ = 0;
  // Linearised scene: f(y) = f0 + J0 y.
  Eigen::VectorXd f0_;
  Eigen::SparseMatrix<double> J0_;
};

}  // namespace jamrheo::integrate
