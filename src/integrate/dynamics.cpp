#include "jamrheo/integrate/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dynamics_kernel.hpp"
#include "linearised_scene.hpp"

namespace jamrheo::integrate {

Dynamics::Dynamics(const State& packing, const physics::PowerLawContact& law, double gamma, const SceneOptions& opt)
    : n_(packing.size()), law_(law), gamma_(gamma), path_{gamma}, opt_(opt), box0_(packing.box), box_(packing.box) {
  box_.set_gamma(box0_.gamma() + gamma);
  box_.set_gamma_dot(0.0);
  r0_ = packing.pos;
  radius_ = packing.radius;
  mass_.resize(n_);
  inertia_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    mass_[i] = packing.mass(i);
    inertia_[i] = packing.inertia(i);
  }
  if (opt_.linearised) opt_.events = false;
  if (!(opt_.smooth_band >= 0.0) || !std::isfinite(opt_.smooth_band))
    throw std::invalid_argument("SceneOptions::smooth_band must be finite and >= 0");
  if (opt_.smooth_band > 0.0 && opt_.graze_band > 0.0)
    throw std::invalid_argument("SceneOptions: smooth_band and graze_band exclude each other");
  if (!(opt_.hysteresis >= 0.0) || !std::isfinite(opt_.hysteresis))
    throw std::invalid_argument("SceneOptions::hysteresis must be finite and >= 0");
  layout_ = {n_, opt_.spins, false};
  contacts_ = ContactSet(opt_.hysteresis);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(layout_.size());
  rebuild(0.0, zero.data());  // the path is the fixed strain gamma
  for (const auto& p : contacts_.pairs())
    if (p.delta0 > 0.0) reference_contacts_.push_back({p.i, p.j, p.f0 * p.d0.transpose(), p.f0});
  if (opt_.linearised) linear_ = std::make_shared<const LinearisedScene>(*this);
}

void Dynamics::set_stress_control(const StressControl& c) {
  if (linear_) throw std::logic_error("set_stress_control: the linearised scene's strain is imposed");
  if (!(c.inertia > 0.0)) throw std::invalid_argument("set_stress_control: the box's inertia must be positive");
  layout_.control = true;
  control_ = true;
  control_opt_ = c;
  // The sample's own moment of inertia about its mid-plane, sum m_i (y_i - <y>)^2.
  double m = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    m += mass_[i];
    my += mass_[i] * r0_[i].y();
  }
  double I = 0.0;
  for (std::size_t i = 0; i < n_; ++i) I += mass_[i] * std::pow(r0_[i].y() - my / m, 2);
  box_inertia_ = c.inertia * I;
  gamma_dot_ = 0.0;
}

void Dynamics::set_gamma_dot(double gamma_dot) {
  StrainPath p = path_;
  p.rate = gamma_dot;
  set_path(p);
}

void Dynamics::set_path(const StrainPath& path) {
  path_ = path;
  gamma_dot_ = path_.rate_at(0.0);
}

Eigen::VectorXd Dynamics::strain_forcing() const {
  if (!linear_) throw std::logic_error("strain_forcing: the full dynamics are not linear in the strain");
  return linear_->strain_forcing();
}

Eigen::VectorXd Dynamics::rate_forcing() const {
  if (!linear_) throw std::logic_error("rate_forcing: the full dynamics are not linear in the strain");
  return linear_->rate_forcing();
}

physics::DurianPair Dynamics::reference_evaluator(const ReferencePair& p) const {
  const double rs = radius_[static_cast<std::size_t>(p.i)] + radius_[static_cast<std::size_t>(p.j)];
  return {law_, p.delta0, p.r0, rs, p.d0 / p.r0};
}

Mat2 Dynamics::linear_stiffness(const ReferencePair& p) const { return reference_evaluator(p).hessian(); }

double Dynamics::reduced_mass(Index k) const {
  const auto n2 = static_cast<Index>(2 * n_);
  if (control_ && k == reduced_size() - 1) return box_inertia_;
  return k < n2 ? mass_[static_cast<std::size_t>(k / 2)] : inertia_[static_cast<std::size_t>(k - n2)];
}

// Reduced unknowns: v (2N), w (N), gamma_dot; positions: u (2N), gamma. The unknowns of y are
// u, v, w, gamma, gamma_dot.
void Dynamics::reduce(const double* b, double c, const Eigen::SparseMatrix<double>& H, Eigen::VectorXd& r) const {
  const auto n2 = static_cast<Index>(2 * n_);
  const Index m = reduced_size();
  const Index mv = control_ ? m - 1 : m;
  r.resize(m);
  for (Index k = 0; k < mv; ++k) r[k] = reduced_mass(k) * b[n2 + k];
  if (!control_) {
    r.head(n2) -= c * (H * Eigen::Map<const Eigen::VectorXd>(b, n2));
    return;
  }
  Eigen::VectorXd bp(n2 + 1);
  bp.head(n2) = Eigen::Map<const Eigen::VectorXd>(b, n2);
  bp[n2] = b[g_index()];
  r[m - 1] = box_inertia_ * b[r_index()];
  const Eigen::VectorXd hb = H * bp;
  r.head(n2) -= c * hb.head(n2);
  r[m - 1] -= c * hb[n2];
}

void Dynamics::expand(const double* b, double c, const Eigen::VectorXd& xr, double* x) const {
  const auto n2 = static_cast<Index>(2 * n_);
  const Index m = reduced_size();
  const Index mv = control_ ? m - 1 : m;
  for (Index k = 0; k < n2; ++k) x[k] = b[k] + c * xr[k];
  for (Index k = 0; k < mv; ++k) x[n2 + k] = xr[k];
  if (control_) {
    x[g_index()] = b[g_index()] + c * xr[m - 1];
    x[r_index()] = xr[m - 1];
  }
}

Vec2 Dynamics::position(std::size_t i, double t, const double* y) const {
  at(t, y);
  const double* u = y + u_index(i);
  return {r0_[i].x() + gamma_ * r0_[i].y() + u[0], r0_[i].y() + u[1]};
}

void Dynamics::complete(ReferencePair& p) const {
  p.r0 = p.d0.norm();
  p.delta0 = 1.0 - p.r0 / (radius_[static_cast<std::size_t>(p.i)] + radius_[static_cast<std::size_t>(p.j)]);
  p.f0 = -law_.force(p.delta0) * (p.d0 / p.r0);
}

// Everything is computed as the packing before the strain plus the change that the strain and
// the displacements make, dr = d0 + D with D = (gamma d0_y, 0) + u_j - u_i:
//   delta = delta0 - (r - r0) / S,  r - r0 = (2 d0 . D + D . D) / (r + r0).
// Changes are then resolved to relative precision however small they are, and the forces take
// the change delta - delta0 as computed, not as a difference of overlaps; computing
// 1 - |dr| / S directly resolves them only to ~1e-16 absolute, a relative noise of 1e-7 on
// the forces of a 1e-9 strain, which no integrator tolerance can get below.
Dynamics::PairGeometry Dynamics::geometry(const ReferencePair& p, const double* y, double gamma) const {
  const double* ui = y + u_index(static_cast<std::size_t>(p.i));
  const double* uj = y + u_index(static_cast<std::size_t>(p.j));
  PairGeometry g;
  g.rs = radius_[static_cast<std::size_t>(p.i)] + radius_[static_cast<std::size_t>(p.j)];
  g.delta_pos = Vec2(gamma * p.d0.y() + (uj[0] - ui[0]), uj[1] - ui[1]);
  g.dr = p.d0 + g.delta_pos;
  g.r = g.dr.norm();
  g.ddelta = -(2.0 * p.d0.dot(g.delta_pos) + g.delta_pos.squaredNorm()) / ((g.r + p.r0) * g.rs);
  g.delta = p.delta0 + g.ddelta;
  g.rhat = g.dr / g.r;
  return g;
}

/// Elastic force on i minus its value before the strain, f - f0, to relative precision:
/// f - f0 = -(phi(delta) - phi(delta0)) rhat - phi(delta0) (rhat - rhat0),
/// rhat - rhat0 = D / r - d0 (r - r0) / (r r0).
Vec2 Dynamics::force_change(const ReferencePair& p, const PairGeometry& g) const {
  const double dphi = law_.force_increment(p.delta0, g.ddelta);
  const double dr = -g.ddelta;  // (r - r0) / S
  const Vec2 drhat = g.delta_pos / g.r - p.d0 * (dr * g.rs / (g.r * p.r0));
  return -dphi * g.rhat - law_.force(p.delta0) * drhat;
}

// The surface velocity of i relative to j at the contact (Eq. 4): v_i - v_j of the image, which
// in start-up differs from w_i - w_j by the affine flow across the pair, plus the spin term.
Vec2 Dynamics::contact_velocity(const ReferencePair& p, const Vec2& t, const double* v, const double* w) const {
  const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
  Vec2 dv(v[2 * i] - v[2 * j] - gamma_dot_ * p.d0.y(), v[2 * i + 1] - v[2 * j + 1]);
  if (w) dv += (w[i] * radius_[i] + w[j] * radius_[j]) * t;
  return dv;
}

Vec2 Dynamics::viscous_force(const ReferencePair& p, const physics::DurianPair& e, const double* v,
                             const double* w) const {
  const Vec2 t(-e.n.y(), e.n.x());
  return e.viscous_force(contact_velocity(p, t, v, w));
}

bool Dynamics::in_contact(std::size_t k, double delta) const {
  if (!opt_.events || contacts_.sliding(k)) return delta > 0.0;
  return contacts_.in(k);
}

double Dynamics::dashpot(std::size_t k, double delta, bool in) const {
  if (!(opt_.events && contacts_.sliding(k) && opt_.graze_band > 0.0)) return in ? 1.0 : 0.0;
  return std::clamp(0.5 + 0.5 * delta / opt_.graze_band, 0.0, 1.0);
}

Vec2 Dynamics::elastic_change(const PairState& ps) const {
  if (ps.band) return -ps.law.phi * ps.g.rhat - ps.p.f0;
  return ps.in ? force_change(ps.p, ps.g) : Vec2::Zero();
}

Mat2 Dynamics::elastic_hessian(const PairState& ps) const {
  if (ps.band) return physics::pair_hessian(ps.law.phi, ps.law.dphi, ps.g.rs, ps.g.r, ps.g.rhat);
  return ps.in ? evaluator(ps.g).hessian() : Mat2::Zero();
}

double Dynamics::dashpot_stiffness(const PairState& ps) const {
  if (ps.band) return ps.law.k;
  return ps.dp * law_.stiffness(ps.g.delta);
}

double Dynamics::dashpot_stiffness_slope(const PairState& ps) const {
  if (ps.band) return ps.law.dk;
  return ps.dp * law_.dstiffness(ps.g.delta);
}

void Dynamics::rhs(double t, const double* y, double* ydot) const {
  at(t, y);
  if (linear_) {
    linear_->rhs(*this, y, ydot);
    return;
  }
  nonlinear_rhs(y, ydot);
}

bool Dynamics::has_equilibrium() const { return linear_ && linear_->has_equilibrium(); }

void Dynamics::equilibrium(double t, double* out) const {
  const Eigen::VectorXd& u1 = linear_->equilibrium_per_strain();
  Eigen::Map<Eigen::VectorXd>(out, u1.size()) = path_.gamma_at(t) * u1;
}

void Dynamics::deviation_rhs(double t, const double* z, double* zdot) const {
  at(t, z);
  linear_->deviation_rhs(*this, z, zdot);
}

// Newton's equations (docs/model.md): m_i dv_i/dt = sum_j f_ij^el + f_ij^visc, I_i dw_i/dt = sum_j T_i, with
// f^el = -k(delta) delta rhat (Eq. 2), f^visc = -tau0 k(delta) dv^c (Eq. 4),
// dv^c = v_i - v_j + (w_i R_i + w_j R_j) t, t = z x rhat, T_i = R_i t . f^visc.
void Dynamics::nonlinear_rhs(const double* y, double* ydot) const {
  const auto n2 = static_cast<Index>(2 * n_);
  for (Index k = 0; k < n2; ++k) ydot[k] = y[n2 + k];  // du/dt = v
  double* a = ydot + n2;
  double* alpha = opt_.spins ? ydot + 2 * n2 : nullptr;
  // The forces of the packing before the strain (the same sum of the same numbers at every call
  // while the contacts stand, so they add no noise) are kept apart from the changes.
  base_.assign(static_cast<std::size_t>(n2), 0.0);
  clusters_.reset(n_);
  std::fill(a, a + n2, 0.0);
  if (alpha) std::fill(alpha, alpha + n_, 0.0);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  double box = 0.0;  // the force on the box, A S (Observation::box_stress)
  const bool subtract = opt_.subtract_residual_forces;
  for_each_pair(y, [&](const PairState& ps) {
    const auto& [k, p, g, in, dp, i, j, band, band_law] = ps;
    // The pair's force at the packing, f0, where it is in contact. With the residual forces
    // subtracted, the packing's contact forces are left out: f0 then enters only for a pair in
    // contact now and not before (+), and for one in contact before and not now (-, as if it
    // still pushed with f0 otherwise).
    const bool before = p.delta0 > 0.0;
    if (subtract ? in != before : in) {
      const Vec2 f0 = in ? p.f0 : Vec2(-p.f0);
      base_[2 * i] += f0.x();
      base_[2 * i + 1] += f0.y();
      base_[2 * j] -= f0.x();
      base_[2 * j + 1] -= f0.y();
      clusters_.join(i, j);
    }
    if (!ps.acts()) {
      if (control_) box += box_term(ps, Vec2::Zero());
      return;
    }
    clusters_.join(i, j);
    Vec2 f = elastic_change(ps);
    if (law_.tau0 != 0.0) {
      const Vec2 t(-g.rhat.y(), g.rhat.x());
      const Vec2 fv = ps.band ? Vec2(-law_.tau0 * dashpot_stiffness(ps) * contact_velocity(p, t, v, w))
                              : Vec2(dp * viscous_force(p, evaluator(g), v, w));
      f += fv;
      if (alpha) {
        const double tq = t.dot(fv);
        alpha[i] += radius_[i] * tq;
        alpha[j] += radius_[j] * tq;
      }
    }
    if (control_) box += box_term(ps, f);
    a[2 * i] += f.x();
    a[2 * i + 1] += f.y();
    a[2 * j] -= f.x();
    a[2 * j + 1] -= f.y();
  });
  if (subtract) {
    // Contacts of the packing that left the pair list are not in contact now either.
    for (const auto& c : dropped_) {
      const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
      base_[2 * i] -= c.f0.x();
      base_[2 * i + 1] -= c.f0.y();
      base_[2 * j] += c.f0.x();
      base_[2 * j + 1] += c.f0.y();
      clusters_.join(i, j);
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    a[2 * i] += base_[2 * i];
    a[2 * i + 1] += base_[2 * i + 1];
  }
  // The net force on each cluster of disks joined by acting pairs (or by a packing contact's
  // -f0) is zero, every pair force acting on both its disks, but its rounding, of order eps times
  // the sum of the pair forces, is not. It drives the cluster's rigid translation, a free mode: a
  // Newton correction of ~c^2 times it that no iteration shrinks, which stops the step size from
  // growing where the forces are in near balance over long steps. It is taken out as a uniform
  // acceleration of the cluster; what remains is the rounding of the disks' net forces, which
  // vanish there.
  clusters_.net.assign(n_, Vec2::Zero());
  clusters_.mass.assign(n_, 0.0);
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t r = clusters_.find(i);
    clusters_.net[r] += Vec2(a[2 * i], a[2 * i + 1]);
    clusters_.mass[r] += mass_[i];
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t r = clusters_.find(i);
    const Vec2 drift = clusters_.net[r] / clusters_.mass[r];
    a[2 * i] = a[2 * i] / mass_[i] - drift.x();
    a[2 * i + 1] = a[2 * i + 1] / mass_[i] - drift.y();
    if (alpha) alpha[i] /= inertia_[i];
  }
  if (control_) {
    box -= dropped_virial_(0, 1);
    ydot[g_index()] = gamma_dot_;
    ydot[r_index()] = (box0_.area() * control_opt_.sigma - box) / box_inertia_;
  }
}

// The generalised force on the strain, -(dE/dgamma + dR/dgamma_dot) at fixed u and v: a pair's
// separation moves by d0_y x per unit strain and its dashpot's velocity by -d0_y x per unit rate,
// so that each pair adds its force on i along x times d0_y (f_i = dE/d dr, f^v_i = dR/d gamma_dot
// / d0_y along x).
// The residual forces of the packing, subtracted or not, are forces on the disks and not on the
// box: its force is the same either way.
double Dynamics::box_term(const PairState& ps, const Vec2& f_change) const {
  const bool before = ps.p.delta0 > 0.0;
  double fx = f_change.x();
  if (ps.in != before) fx += ps.in ? ps.p.f0.x() : -ps.p.f0.x();
  return fx * ps.p.d0.y();
}

// Velocities relative to the affine flow at the disk's position: v_lab - gamma_dot y x with
// v_lab = gamma_dot y0 x + v, so v~ = v - gamma_dot u_y x.
Mat2 Dynamics::kinetic_part(const double* v, const double* w, Observation& o) const {
  Mat2 kin = Mat2::Zero();
  const double* u = v - 2 * static_cast<Index>(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    const Vec2 vi(v[2 * i] - gamma_dot_ * u[2 * i + 1], v[2 * i + 1]);
    kin += mass_[i] * vi * vi.transpose();
    o.kinetic += 0.5 * mass_[i] * vi.squaredNorm();
    if (w) o.kinetic += 0.5 * inertia_[i] * w[i] * w[i];
  }
  return kin;
}

Observation Dynamics::observe(double t, const double* y) const {
  at(t, y);
  if (linear_) return linear_->observe(*this, y);
  const auto n2 = static_cast<Index>(2 * n_);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  Observation o;
  // vir: the full elastic virial; dvir: its change from the packing before the strain,
  // f dr - f0 d0 = f0 D + (f - f0) dr summed over pairs in contact now, plus f0 d0 of pairs
  // that were in contact before and are not now (with sign -), or the reverse.
  // Reference contacts no longer among the candidate pairs count as broken.
  Mat2 vir = Mat2::Zero(), dvir = -dropped_virial_, virv = Mat2::Zero();
  double box = control_ ? -dropped_virial_(0, 1) : 0.0;
  for_each_pair(y, [&](const PairState& ps) {
    const auto& [k, p, g, in, dp, i, j, band, band_law] = ps;
    if (g.delta > 0.0) ++o.contacts;
    const bool before = p.delta0 > 0.0;
    Vec2 fv = Vec2::Zero();
    if (ps.band && law_.tau0 != 0.0)
      fv = -law_.tau0 * dashpot_stiffness(ps) * contact_velocity(p, Vec2(-g.rhat.y(), g.rhat.x()), v, w);
    else if (dp > 0.0 && law_.tau0 != 0.0)
      fv = dp * viscous_force(p, evaluator(g), v, w);
    virv += fv * g.dr.transpose();
    // A pair that exerts no force has fv = 0 and is out: its box term is that of f_change = 0.
    const Vec2 df = elastic_change(ps);
    if (control_) box += box_term(ps, df + fv);
    if (!in) {
      if (before) dvir -= p.f0 * p.d0.transpose();
      return;
    }
    if (!before) dvir += p.f0 * p.d0.transpose();
    vir += (p.f0 + df) * g.dr.transpose();
    dvir += p.f0 * g.delta_pos.transpose() + df * g.dr.transpose();
    o.energy += ps.band ? g.rs * ps.law.energy_per_radius_sum : law_.energy(g.delta, g.rs);
  });
  const Mat2 kin = kinetic_part(v, w, o);
  const double V = box0_.area();
  const Mat2 rest = virv - (opt_.kinetic_stress ? kin : Mat2::Zero());
  o.sigma = (vir + rest) / V;
  o.dsigma = (dvir + rest) / V;
  o.sigma_viscous = virv / V;
  o.box_stress = box / V;
  return o;
}

Mat2 Dynamics::reference_stress() const {
  Mat2 vir = Mat2::Zero();
  for (const auto& p : contacts_.pairs())
    if (p.delta0 > 0.0) vir += p.f0 * p.d0.transpose();
  return vir / box0_.area();
}

State Dynamics::state(double time, const double* y) const {
  at(time, y);
  State s;
  s.box = box_;
  s.radius = radius_;
  s.time = time;
  s.pos.resize(n_);
  s.vel.resize(n_);
  s.omega.assign(n_, 0.0);
  const auto n2 = static_cast<Index>(2 * n_);
  s.box.set_gamma(box0_.gamma() + gamma_);
  s.box.set_gamma_dot(gamma_dot_);
  for (std::size_t i = 0; i < n_; ++i) {
    s.pos[i] = position(i, time, y);
    s.vel[i] = Vec2(y[n2 + static_cast<Index>(2 * i)] + gamma_dot_ * r0_[i].y(), y[n2 + static_cast<Index>(2 * i) + 1]);
    if (opt_.spins) s.omega[i] = y[2 * n2 + static_cast<Index>(i)];
    s.box.wrap(s.pos[i], &s.vel[i]);
  }
  return s;
}

}  // namespace jamrheo::integrate
