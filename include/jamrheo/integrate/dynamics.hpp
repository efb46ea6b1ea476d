#pragma once
// The particle equations of the Durian bubble model as a first-order ODE system (docs/model.md "Units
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
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/integrate/contact_set.hpp"
#include "jamrheo/integrate/triplet_assembly.hpp"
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
  /// A pair given up as grazing (set_sliding) sits on the switching surface delta = 0: its dashpot
  /// is engaged on one side and not on the other, and the motion chatters between them (a rattler
  /// carried by a neighbour at zero force). Its dashpot is engaged continuously across
  /// |delta| < graze_band, the Filippov sliding motion in the limit of a vanishing band; the
  /// elastic force still follows the sign of delta. 0: the dashpot too follows the sign.
  double graze_band = 0.0;
  /// A pair given up as grazing follows the smooth band across |delta| < smooth_band (in overlap;
  /// 0: off): its elastic force and its dashpot's stiffness are the quintics that join 0 at
  /// -smooth_band to the real law at +smooth_band, C^2 in delta (PowerLawContact::band), so that
  /// the integrator steps across delta = 0 without a discontinuity. Excludes graze_band.
  double smooth_band = 0.0;
  /// With contact events: the half-width eta (in overlap) of the hysteresis of the contact modes
  /// (docs/model.md "Contact events"). A pair in contact leaves it when delta falls to -eta, one
  /// out of contact enters when delta rises to +eta; in between its law is that of its mode (the
  /// continued law in contact, nothing out of it), an error of at most k(eta) eta in its force.
  /// A pair that grazes delta = 0 by less than eta (a rattler carried by a neighbour) then
  /// changes no mode and costs no restart. 0: modes switch at delta = 0.
  double hysteresis = 0.0;
};

struct Observation {
  Mat2 sigma = Mat2::Zero();          ///< stress tensor of Eq. 5, tension positive
  Mat2 dsigma = Mat2::Zero();         ///< sigma minus the stress of the packing before the strain
  Mat2 sigma_viscous = Mat2::Zero();  ///< its viscous part
  double energy = 0.0;                ///< elastic energy
  double kinetic = 0.0;               ///< kinetic energy, translational plus rotational
  std::size_t contacts = 0;           ///< pairs with positive overlap
  /// The shear stress the box feels under stress control, (dE/dgamma + dR/dgamma_dot) / A at
  /// fixed displacements and velocities (E the elastic energy, R the dissipation function), less
  /// its value before the strain; equal to dsigma_xy wherever the disks are at rest in force
  /// balance. 0 without stress control.
  double box_stress = 0.0;
};

/// Stress control (creep): the strain is an unknown, driven by the box law
///   I_b d^2gamma/dt^2 = A (sigma - S),
/// S the shear stress on the box (Observation::box_stress) and A the area: the plate of a
/// stress-controlled rheometer with moment of inertia I_b = inertia * sum_i m_i (y_i - <y>)^2,
/// in units of the sample's own (the inertia the affinely carried disks would give it).
struct StressControl {
  double sigma = 0.0;    ///< imposed shear stress beyond that of the packing, k0
  double inertia = 1.0;  ///< the box's moment of inertia in units of the sample's
};

/// The strain imposed on the reference as a function of time,
/// gamma(t) = gamma + rate (t - t0) + amplitude sin(omega t): a fixed strain (rate and amplitude
/// 0), a constant rate from t0 (start-up, a leg of a reversal) or an oscillation. Each leg of a
/// piecewise history is its own path, set when the integrator restarts at the leg's start, so
/// that the path is smooth wherever the integrator evaluates it.
struct StrainPath {
  double gamma = 0.0;
  double t0 = 0.0;
  double rate = 0.0;
  double amplitude = 0.0;
  double omega = 0.0;  ///< angular frequency, 1 / tau0
  double gamma_at(double t) const {
    const double g = gamma + rate * (t - t0);
    return amplitude == 0.0 ? g : g + amplitude * std::sin(omega * t);
  }
  double rate_at(double t) const { return amplitude == 0.0 ? rate : rate + amplitude * omega * std::cos(omega * t); }
};

/// Where each unknown sits in the state vector y of a Dynamics: 2N displacements u from the
/// strained reference, 2N velocities v relative to the affine flow, N spins w (with spins), then
/// the strain and its rate (under stress control). The reduced unknowns of the Newton solve are
/// the velocities, the spins and the strain rate; the positions, the displacements and the strain.
struct StateLayout {
  std::size_t n = 0;     ///< disks
  bool spins = false;    ///< spins are unknowns
  bool control = false;  ///< the strain and its rate are unknowns (stress control)
  Index size() const { return static_cast<Index>((spins ? 5 * n : 4 * n) + (control ? 2 : 0)); }
  Index u(std::size_t i) const { return static_cast<Index>(2 * i); }
  Index v(std::size_t i) const { return static_cast<Index>(2 * n + 2 * i); }
  Index w(std::size_t i) const { return static_cast<Index>(4 * n + i); }
  Index g() const { return static_cast<Index>(spins ? 5 * n : 4 * n); }
  Index r() const { return g() + 1; }
  Index reduced_size() const { return static_cast<Index>((spins ? 3 * n : 2 * n) + (control ? 1 : 0)); }
  Index position_size() const { return static_cast<Index>(2 * n + (control ? 1 : 0)); }
};

class LinearisedScene;

/// The Newton blocks K and H of Dynamics::newton_blocks, with the triplets and assemblies they are
/// built from kept between calls (a pattern that did not change is not sorted again).
struct NewtonBlocks {
  Eigen::SparseMatrix<double> K, H;
  std::vector<Eigen::Triplet<double>> tk, th;
  TripletAssembly k_assembly, h_assembly;
};

class Dynamics {
 public:
  /// The packing (at rest or not) is the reference; `gamma` is the strain imposed on it.
  Dynamics(const State& packing, const physics::PowerLawContact& law, double gamma, const SceneOptions& opt);

  std::size_t particles() const { return n_; }
  /// Number of unknowns: 4N, plus N with spins, plus 2 under stress control.
  Index size() const { return layout_.size(); }
  const StateLayout& layout() const { return layout_; }
  bool spins() const { return opt_.spins; }
  const SceneOptions& options() const { return opt_; }
  const physics::PowerLawContact& law() const { return law_; }
  /// Flow start-up: the reference strain grows as gamma(t) = gamma + gamma_dot t, images move
  /// with gamma_dot Ly, and velocities are taken relative to the affine flow of the reference,
  /// v_lab = gamma_dot y0 x + w. Zero (the default) is a fixed strain.
  void set_gamma_dot(double gamma_dot);
  /// Any imposed strain history (StrainPath). The disks are carried by the affine flow of the
  /// reference, gamma_dot(t) y0 x, and their motion relative to it obeys Newton's equations with
  /// the contact forces (the homogeneous driving of start-up, for a rate that varies in time).
  void set_path(const StrainPath& path);
  const StrainPath& path() const { return path_; }
  /// Impose a shear stress instead of a strain (StressControl): two unknowns, the strain and its
  /// rate, join y after the spins (g_index, r_index). Before an integrator is made; not for the
  /// linearised scene (std::logic_error).
  void set_stress_control(const StressControl& c);
  bool stress_controlled() const { return control_; }
  const StressControl& stress_control() const { return control_opt_; }
  /// I_b of the box law.
  double box_inertia() const { return box_inertia_; }
  Index g_index() const { return layout_.g(); }
  Index r_index() const { return layout_.r(); }
  /// The strain and its rate at (t, y): the path's at t, or under stress control read from y.
  double strain(double t, const double* y) const {
    at(t, y);
    return gamma_;
  }
  double strain_rate(double t, const double* y) const {
    at(t, y);
    return gamma_dot_;
  }
  double area() const { return box0_.area(); }
  Index u_index(std::size_t i) const { return layout_.u(i); }
  Index v_index(std::size_t i) const { return layout_.v(i); }
  Index w_index(std::size_t i) const { return layout_.w(i); }

  // Every evaluation is at a time t and a state y, as SUNDIALS' f(t, y): the reference is strained
  // by the path at t (under stress control, by the strain that y holds).

  /// dy/dt = f(t, y): du/dt = v, m dv/dt = sum of contact forces, I dw/dt = sum of torques.
  void rhs(double t, const double* y, double* ydot) const;
  /// The exact Jacobian df/dy (sparse, pattern of the pairs in contact).
  Eigen::SparseMatrix<double> jacobian(double t, const double* y) const;

  /// The Newton matrix of an implicit step, I - c J, reduced to the velocities and spins by
  /// eliminating du = b_u + c dv: K(c) = diag(M, I) + c B + c^2 diag(H, 0), with B the damping
  /// matrix (from the dissipation function) and H the elastic Hessian. K is symmetric and
  /// positive definite; it drops the velocity-dependent parts of the position derivatives
  /// (exact at rest and for the linearised scene). Also returns H (2N x 2N).
  void newton_blocks(double t, const double* y, double c, Eigen::SparseMatrix<double>& K,
                     Eigen::SparseMatrix<double>& H) const;
  /// The same into `out`, reusing its storage and patterns.
  void newton_blocks(double t, const double* y, double c, NewtonBlocks& out) const;
  /// Unknowns of the reduced system: 2N velocities, N spins (with spins), the strain rate (under
  /// stress control). H is over the positions: 2N displacements and the strain.
  Index reduced_size() const { return layout_.reduced_size(); }
  Index position_size() const { return layout_.position_size(); }
  /// Mass of reduced unknown k (m_i for velocities, I_i for spins, I_b for the strain rate).
  double reduced_mass(Index k) const;
  /// The reduced form of (I - c J) x = b: r = diag(M, I, I_b) b_vel - c H b_pos, H from
  /// newton_blocks at the same c (the strain rate's row with the strain's column of H).
  void reduce(const double* b, double c, const Eigen::SparseMatrix<double>& H, Eigen::VectorXd& r) const;
  /// x from the solution xr of K xr = r: velocities, spins and strain rate from xr, positions
  /// x_pos = b_pos + c xr (displacements from the velocities, the strain from its rate).
  void expand(const double* b, double c, const Eigen::VectorXd& xr, double* x) const;

  /// A linearised scene's forcing by the strain and by its rate, f = J0 y + gamma b + gamma_dot c:
  /// b (per unit strain) and c (per unit rate). std::logic_error for the full dynamics.
  Eigen::VectorXd strain_forcing() const;
  Eigen::VectorXd rate_forcing() const;

  /// The linearised scene's strained equilibrium y_eq(t) = gamma(t) U1 (J0 U1 + b = 0), where it
  /// has one: the stiff integrators then integrate the deviation z = y - y_eq(t), whose
  /// right-hand side has no rounding floor near equilibrium (src/integrate/linearised_scene.hpp).
  /// False for the full dynamics and for a floppy frozen network.
  bool has_equilibrium() const;
  /// y_eq at t into out (size() values); only where has_equilibrium().
  void equilibrium(double t, double* out) const;
  /// dz/dt of the deviation z at t; only where has_equilibrium().
  void deviation_rhs(double t, const double* z, double* zdot) const;

  /// Stress, energies and contacts at (t, y).
  Observation observe(double t, const double* y) const;

  /// Root functions: the overlap of every candidate pair less the threshold of its mode,
  /// delta + eta in contact and delta - eta out of it (SceneOptions::hysteresis; a pair that is
  /// sliding returns 1).
  void overlaps(double t, const double* y, double* g) const;
  /// Root function of one pair, as overlaps() gives it: its mode is out of step with its
  /// overlap where it is negative in contact or positive out of contact.
  double switching(std::size_t pair, double t, const double* y) const;
  double overlap(std::size_t pair, double t, const double* y) const;
  /// d delta / dt of a pair.
  double overlap_rate(std::size_t pair, double t, const double* y) const;

  /// The candidate pairs and their contact state (modes, retired root functions, the version
  /// of the Jacobian pattern). Modes are set through it; what needs the geometry is here.
  const ContactSet& contacts() const { return contacts_; }
  ContactSet& contacts() { return contacts_; }
  /// Give a grazing pair its root function back at y, in the mode of the sign of its overlap.
  void reinstate(std::size_t pair, double t, const double* y);
  /// Set every mode from the sign of the overlap at y; returns how many changed.
  std::size_t sync_modes(double t, const double* y);

  /// Rebuild the candidate pairs at y. Modes of persisting pairs are kept, new pairs start in
  /// the mode of their sign; returns the number of candidate pairs.
  std::size_t rebuild(double t, const double* y);
  /// max_i |u_i - u_i(at the last rebuild)| plus the affine displacement of the reference across
  /// a pair since then; the list is invalid once this reaches skin / 2.
  double max_displacement_since_build(double t, const double* y) const;
  /// The rebuild rule: the pairs are rebuilt once max_displacement_since_build reaches a quarter
  /// of the skin (half the bound, for safety). Never for the linearised scene, whose contacts and
  /// Jacobian are frozen at the packing.
  bool pairs_stale(double t, const double* y) const;
  /// Put back pairs, modes and build displacements saved by a checkpoint.
  void restore_pairs(std::vector<ReferencePair> pairs, std::vector<std::uint8_t> modes,
                     std::vector<std::uint8_t> sliding, Vec2Array u_build);

  /// Absolute position of disk i (not wrapped).
  Vec2 position(std::size_t i, double t, const double* y) const;
  /// The current configuration as a State (positions wrapped into the box).
  State state(double t, const double* y) const;
  /// Stress of the unstrained, unmoved reference (the pre-step stress of the packing).
  Mat2 reference_stress() const;

 private:
  friend class LinearisedScene;
  using Triplets = std::vector<Eigen::Triplet<double>>;
  struct PairGeometry {
    Vec2 dr, rhat, delta_pos;  ///< delta_pos: dr - d0, the affine plus non-affine change
    double r, rs, delta;
    /// delta - delta0 from delta_pos itself, not as a difference of the two overlaps (which
    /// would leave it an absolute error of ~1e-16 delta0, not a relative one).
    double ddelta;
  };
  /// A pair as every evaluation sees it: its geometry, whether it is in contact (by mode, or by
  /// sign), the engagement of its dashpot (0..1), and its disks.
  struct PairState {
    std::size_t k;
    const ReferencePair& p;
    PairGeometry g;
    bool in;
    double dp;
    std::size_t i, j;
    /// Inside the smooth band (SceneOptions::smooth_band): `in` is then true, and the pair's law
    /// is `law`, PowerLawContact::band at its overlap, not the law continued by its mode.
    bool band = false;
    physics::PowerLawContact::Band law{};
    /// Exerts a force: in contact, or its dashpot engaged.
    bool acts() const { return in || dp != 0.0; }
  };
  /// A pair's elastic force on i less f0 (force_change, or the band's), its Hessian in dr
  /// (d f_i / d dr), its dashpot's coefficient k (dp times the law's stiffness, or the band's)
  /// and the slope dk / d delta.
  Vec2 elastic_change(const PairState& ps) const;
  Mat2 elastic_hessian(const PairState& ps) const;
  double dashpot_stiffness(const PairState& ps) const;
  double dashpot_stiffness_slope(const PairState& ps) const;
  /// The pair kernel: visit(PairState) for every candidate pair at state y (after at(t, y)).
  template <class F>
  void for_each_pair(const double* y, F&& visit) const;
  /// One pair's terms of the Newton blocks K and H (triplets), and the blocks' start and end.
  /// A = d f_i / d dr of the elastic force, b = tau0 k of the dashpot.
  void newton_pair(Triplets& tk, Triplets& th, const ReferencePair& p, const PairGeometry& g, const Mat2& A, double b,
                   double c) const;
  void newton_start(Triplets& tk, Triplets& th) const;
  void newton_finish(NewtonBlocks& out) const;
  PairGeometry geometry(const ReferencePair& p, const double* y, double gamma) const;
  void complete(ReferencePair& p) const;
  Vec2 force_change(const ReferencePair& p, const PairGeometry& g) const;
  /// d f_i / d dr of a pair's elastic force at the packing before the strain.
  Mat2 linear_stiffness(const ReferencePair& p) const;
  /// Relative surface velocity at the contact of pair p with tangent t (v, w point into y).
  Vec2 contact_velocity(const ReferencePair& p, const Vec2& t, const double* v, const double* w) const;
  /// The pair evaluator of a pair at its geometry, and at the packing before the strain.
  physics::DurianPair evaluator(const PairGeometry& g) const { return {law_, g.delta, g.r, g.rs, g.rhat}; }
  physics::DurianPair reference_evaluator(const ReferencePair& p) const;
  /// Viscous force on disk i of pair p, f^v = -tau0 k(delta) dv^c (Eq. 4), at the normal and
  /// overlap of its evaluator (the tangent is the normal's left perpendicular).
  Vec2 viscous_force(const ReferencePair& p, const physics::DurianPair& e, const double* v, const double* w) const;
  /// Kinetic energy into o; returns sum_i m_i v~_i v~_i^T (v, w point into y).
  Mat2 kinetic_part(const double* v, const double* w, Observation& o) const;
  bool in_contact(std::size_t k, double delta) const;
  /// The reference at (t, y): the strain and its rate of the path at t, or under stress control
  /// those y holds. Every public evaluation starts here.
  void at(double t, const double* y) const {
    if (control_) {
      gamma_ = y[g_index()];
      gamma_dot_ = y[r_index()];
      return;
    }
    gamma_ = path_.gamma_at(t);
    gamma_dot_ = path_.rate_at(t);
  }
  /// A pair's term of the force on the box, (f_i change) . x d0_y: f_change the pair's force on i
  /// less f0 (elastic change and viscous force), plus f0 where the packing's force of the pair is
  /// applied now and was not before the strain, or the reverse.
  double box_term(const PairState& ps, const Vec2& f_change) const;
  /// Engagement of the dashpot of pair k, 0..1: 1 in contact, 0 out, a ramp across the graze
  /// band for sliding pairs.
  double dashpot(std::size_t k, double delta, bool in) const;
  void nonlinear_rhs(const double* y, double* ydot) const;
  Eigen::SparseMatrix<double> nonlinear_jacobian(const double* y) const;

  std::size_t n_ = 0;
  StateLayout layout_;
  physics::PowerLawContact law_;
  mutable double gamma_ = 0.0;      ///< current strain of the reference
  mutable double gamma_dot_ = 0.0;  ///< current strain rate
  StrainPath path_;
  double gamma_build_ = 0.0;  ///< reference strain at the last rebuild
  SceneOptions opt_;
  geometry::LeesEdwardsBox box0_;  ///< box of the reference packing
  geometry::LeesEdwardsBox box_;   ///< box strained by gamma
  Vec2Array r0_;
  std::vector<double> radius_, mass_, inertia_;
  ContactSet contacts_;
  mutable std::vector<double> base_;  ///< scratch of rhs: forces before the strain
  /// Scratch of rhs: the clusters of disks joined by acting pairs (union-find), with their net
  /// forces and masses by root.
  struct Clusters {
    std::vector<std::size_t> parent;
    std::vector<Vec2> net;
    std::vector<double> mass;
    void reset(std::size_t n) {
      parent.resize(n);
      for (std::size_t i = 0; i < n; ++i) parent[i] = i;
    }
    std::size_t find(std::size_t i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    }
    void join(std::size_t i, std::size_t j) {
      const std::size_t a = find(i), b = find(j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  };
  mutable Clusters clusters_;
  /// The packing's contacts before the strain (delta0 > 0), sorted by (i, j), with f0 d0^T; and the
  /// sum of f0 d0^T over those no longer among the candidate pairs (separated by more than the
  /// skin), which the stress and the box force still count as broken.
  struct ReferenceContact {
    std::int32_t i, j;
    Mat2 virial;
    Vec2 f0;  ///< its force on disk i at the packing
  };
  std::vector<ReferenceContact> reference_contacts_;
  /// The contacts of the packing no longer among the candidate pairs, and their virial.
  std::vector<ReferenceContact> dropped_;
  Mat2 dropped_virial_ = Mat2::Zero();
  void count_dropped();
  bool control_ = false;
  StressControl control_opt_;
  double box_inertia_ = 0.0;
  /// The linearised scene's f0 and J0 (null for the full dynamics).
  std::shared_ptr<const LinearisedScene> linear_;
};

}  // namespace jamrheo::integrate
