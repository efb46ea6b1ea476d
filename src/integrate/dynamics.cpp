#include "jamrheo/integrate/dynamics.hpp"

#include "jamrheo/physics/rattlers.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <stdexcept>

namespace jamrheo::integrate {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

/// The contact law continued to negative overlap as an odd force and even stiffness, so that a
/// pair held in contact by its mode while the root finder brackets the crossing sees a smooth
/// right-hand side (for alpha = 2: f = delta, k = 1 on both sides).
struct ExtendedLaw {
  const physics::PowerLawContact& law;
  double force(double d) const { return std::copysign(law.pow_(std::abs(d), law.alpha - 1.0), d); }
  double dforce(double d) const { return (law.alpha - 1.0) * law.pow_(std::abs(d), law.alpha - 2.0); }
  double stiffness(double d) const { return law.pow_(std::abs(d), law.alpha - 2.0); }
  /// d f_i / d dr of a pair's elastic force on i, f_i = -phi(delta) rhat, at overlap d, distance
  /// r, radius sum rs: (phi'/rs) n n^T - (phi / r)(1 - n n^T).
  Mat2 pair_stiffness(double d, double r, double rs, const Vec2& nh) const {
    const Mat2 nn = nh * nh.transpose();
    return (dforce(d) / rs) * nn - (force(d) / r) * (Mat2::Identity() - nn);
  }
  double dstiffness(double d) const {
    if (law.alpha == 2.0 || d == 0.0) return 0.0;
    return std::copysign((law.alpha - 2.0) * law.pow_(std::abs(d), law.alpha - 3.0), d);
  }
};

void add_block(Triplets& t, Index r, Index c, const Mat2& a, double scale = 1.0) {
  for (int p = 0; p < 2; ++p)
    for (int q = 0; q < 2; ++q) t.emplace_back(r + p, c + q, scale * a(p, q));
}
void add_col(Triplets& t, Index r, Index c, const Vec2& a, double scale = 1.0) {
  t.emplace_back(r, c, scale * a.x());
  t.emplace_back(r + 1, c, scale * a.y());
}
void add_row(Triplets& t, Index r, Index c, const Vec2& a, double scale = 1.0) {
  t.emplace_back(r, c, scale * a.x());
  t.emplace_back(r, c + 1, scale * a.y());
}

}  // namespace

Dynamics::Dynamics(const State& packing, const physics::PowerLawContact& law, double gamma, const SceneOptions& opt)
    : n_(packing.size()),
      law_(law),
      gamma_(gamma),
      gamma_start_(gamma),
      opt_(opt),
      box0_(packing.box),
      box_(packing.box) {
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
  size_ = static_cast<Index>(opt_.spins ? 5 * n_ : 4 * n_);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(size_);
  rebuild(zero.data());
  if (opt_.linearised) {
    // Linear response about the packing before the strain: contacts frozen as they are there,
    // less those of rattlers (a rattler touching a neighbour at vanishing force has a
    // tangential stiffness -f/r < 0, an unstable mode of the linear system that the nonlinear
    // dynamics resolve by separating), and f(y) = K (a + u) to first order, with
    // a the affine displacement of each pair, (gamma d0_y, 0), and f(packing) = 0.
    std::vector<neighbor::Pair> in;
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      mode_[k] = pairs_[k].delta0 > 0.0 ? 1 : 0;
      if (mode_[k]) in.push_back({pairs_[k].i, pairs_[k].j});
    }
    const auto net = physics::analyze_contacts(n_, in);
    for (std::size_t k = 0; k < pairs_.size(); ++k)
      if (net.rattler[static_cast<std::size_t>(pairs_[k].i)] || net.rattler[static_cast<std::size_t>(pairs_[k].j)])
        mode_[k] = 0;
    opt_.events = true;
    const double strain = gamma_;
    gamma_ = 0.0;
    // The packing's residual forces (~1e-15) are left out: this is the response to the strain alone.
    f0_ = Eigen::VectorXd::Zero(size_);
    J0_ = nonlinear_jacobian(zero.data());
    gamma_ = strain;
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      if (!mode_[k]) continue;
      const auto& p = pairs_[k];
      const Vec2 df = linear_stiffness(p) * Vec2(strain * p.d0.y(), 0.0);
      const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
      f0_[v_index(i)] += df.x() / mass_[i];
      f0_[v_index(i) + 1] += df.y() / mass_[i];
      f0_[v_index(j)] -= df.x() / mass_[j];
      f0_[v_index(j) + 1] -= df.y() / mass_[j];
    }
    opt_.events = false;
  }
}

void Dynamics::set_gamma_dot(double gamma_dot) {
  if (opt_.linearised && gamma_dot != 0.0)
    throw std::invalid_argument("the linearised scene is built for a fixed strain");
  gamma_dot_ = gamma_dot;
}

Mat2 Dynamics::linear_stiffness(const ReferencePair& p) const {
  const double rs = radius_[static_cast<std::size_t>(p.i)] + radius_[static_cast<std::size_t>(p.j)];
  return ExtendedLaw{law_}.pair_stiffness(p.delta0, p.r0, rs, p.d0 / p.r0);
}

double Dynamics::reduced_mass(Index k) const {
  const auto n2 = static_cast<Index>(2 * n_);
  return k < n2 ? mass_[static_cast<std::size_t>(k / 2)] : inertia_[static_cast<std::size_t>(k - n2)];
}

Vec2 Dynamics::position(std::size_t i, const double* y) const {
  const double* u = y + u_index(i);
  return {r0_[i].x() + gamma_ * r0_[i].y() + u[0], r0_[i].y() + u[1]};
}

void Dynamics::complete(ReferencePair& p) const {
  p.r0 = p.d0.norm();
  p.delta0 = 1.0 - p.r0 / (radius_[static_cast<std::size_t>(p.i)] + radius_[static_cast<std::size_t>(p.j)]);
  p.f0 = -ExtendedLaw{law_}.force(p.delta0) * (p.d0 / p.r0);
}

// Everything is computed as the packing before the strain plus the change that the strain and
// the displacements make, dr = d0 + D with D = (gamma d0_y, 0) + u_j - u_i:
//   delta = delta0 - (r - r0) / S,  r - r0 = (2 d0 . D + D . D) / (r + r0).
// Changes are then resolved to relative precision however small they are; computing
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
  g.delta = p.delta0 - (2.0 * p.d0.dot(g.delta_pos) + g.delta_pos.squaredNorm()) / ((g.r + p.r0) * g.rs);
  g.rhat = g.dr / g.r;
  return g;
}

/// Elastic force on i minus its value before the strain, f - f0, to relative precision:
/// f - f0 = -(phi(delta) - phi(delta0)) rhat - phi(delta0) (rhat - rhat0),
/// rhat - rhat0 = D / r - d0 (r - r0) / (r r0).
Vec2 Dynamics::force_change(const ReferencePair& p, const PairGeometry& g) const {
  const ExtendedLaw lw{law_};
  const double dd = g.delta - p.delta0;
  double dphi;
  if (law_.alpha == 2.0) {
    dphi = dd;
  } else if (p.delta0 != 0.0 && (g.delta > 0) == (p.delta0 > 0) && std::abs(dd) < 0.5 * std::abs(p.delta0)) {
    const double e = law_.alpha - 1.0;
    dphi = lw.force(p.delta0) * std::expm1(e * std::log1p(dd / p.delta0));
  } else {
    dphi = lw.force(g.delta) - lw.force(p.delta0);
  }
  const double dr = p.delta0 - g.delta;  // (r - r0) / S
  const Vec2 drhat = g.delta_pos / g.r - p.d0 * (dr * g.rs / (g.r * p.r0));
  return -dphi * g.rhat - lw.force(p.delta0) * drhat;
}

// The surface velocity of i relative to j at the contact (Eq. 4): v_i - v_j of the image, which
// in start-up differs from w_i - w_j by the affine flow across the pair, plus the spin term.
Vec2 Dynamics::contact_velocity(const ReferencePair& p, const Vec2& t, const double* v, const double* w) const {
  const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
  Vec2 dv(v[2 * i] - v[2 * j] - gamma_dot_ * p.d0.y(), v[2 * i + 1] - v[2 * j + 1]);
  if (w) dv += (w[i] * radius_[i] + w[j] * radius_[j]) * t;
  return dv;
}

Vec2 Dynamics::viscous_force(const ReferencePair& p, const Vec2& nhat, double delta, const double* v,
                             const double* w) const {
  const Vec2 t(-nhat.y(), nhat.x());
  return -law_.tau0 * ExtendedLaw{law_}.stiffness(delta) * contact_velocity(p, t, v, w);
}

bool Dynamics::in_contact(std::size_t k, double delta) const {
  if (!opt_.events || sliding_[k]) return delta > 0.0;
  return mode_[k] != 0;
}

std::size_t Dynamics::rebuild(const double* y) {
  box_.set_gamma(box0_.gamma() + gamma_);
  gamma_build_ = gamma_;
  Vec2Array p(n_);
  for (std::size_t i = 0; i < n_; ++i) p[i] = position(i, y);
  neighbor::NeighborList nl;
  nl.build(box_, p, radius_, opt_.skin);

  const auto old_pairs = std::move(pairs_);
  const auto old_mode = std::move(mode_);
  const auto old_sliding = std::move(sliding_);
  pairs_.clear();
  mode_.clear();
  sliding_.clear();
  pairs_.reserve(nl.pairs().size());
  const Vec2 up0(box0_.offset(), box0_.Ly());
  std::size_t o = 0;
  for (const auto& q : nl.pairs()) {
    const auto i = static_cast<std::size_t>(q.i), j = static_cast<std::size_t>(q.j);
    const auto now = box_.separation(p[i], p[j]);
    auto ref = box0_.separation(r0_[i], r0_[j]);
    Vec2 d0 = ref.dr;
    if (ref.n != now.n) d0 += static_cast<double>(now.n - ref.n) * up0;
    ReferencePair rp{q.i, q.j, now.n, d0};
    complete(rp);
    // Choose the x-image so that the reference vector reproduces the current separation.
    const PairGeometry g = geometry(rp, y, gamma_);
    rp.d0.x() += box0_.Lx() * std::nearbyint((now.dr.x() - g.dr.x()) / box0_.Lx());
    complete(rp);
    pairs_.push_back(rp);
    // Keep the mode of a pair that persists (pairs are sorted by (i, j) in both lists).
    while (o < old_pairs.size() && (old_pairs[o].i < q.i || (old_pairs[o].i == q.i && old_pairs[o].j < q.j))) ++o;
    const bool kept = o < old_pairs.size() && old_pairs[o].i == q.i && old_pairs[o].j == q.j && old_pairs[o].n == rp.n;
    if (kept) {
      mode_.push_back(old_mode[o]);
      sliding_.push_back(old_sliding[o]);
    } else {
      mode_.push_back(geometry(rp, y, gamma_).delta > 0.0 ? 1 : 0);
      sliding_.push_back(0);
    }
  }
  u_build_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) u_build_[i] = Vec2(y[u_index(i)], y[u_index(i) + 1]);
  ++pattern_version_;
  ++rebuilds_;
  return pairs_.size();
}

double Dynamics::max_displacement_since_build(const double* y) const {
  double m = 0.0;
  for (std::size_t i = 0; i < n_; ++i) m = std::max(m, (Vec2(y[u_index(i)], y[u_index(i) + 1]) - u_build_[i]).norm());
  // The reference shears too: across the largest candidate pair it moves by |dgamma| rc, which
  // counts like the relative displacement of two disks (twice one disk's).
  const double rc = 2.0 * *std::max_element(radius_.begin(), radius_.end()) + opt_.skin;
  return m + 0.5 * std::abs(gamma_ - gamma_build_) * rc;
}

void Dynamics::restore_pairs(std::vector<ReferencePair> pairs, std::vector<std::uint8_t> modes,
                             std::vector<std::uint8_t> sliding, Vec2Array u_build) {
  if (modes.size() != pairs.size() || sliding.size() != pairs.size() || u_build.size() != n_)
    throw std::invalid_argument("restore_pairs: inconsistent sizes");
  pairs_ = std::move(pairs);
  for (auto& p : pairs_) complete(p);
  mode_ = std::move(modes);
  sliding_ = std::move(sliding);
  u_build_ = std::move(u_build);
  ++pattern_version_;
}

void Dynamics::set_mode(std::size_t pair, bool in_contact) {
  mode_[pair] = in_contact ? 1 : 0;
  ++pattern_version_;
}

void Dynamics::set_sliding(std::size_t pair) {
  sliding_[pair] = 1;
  ++pattern_version_;
}

std::size_t Dynamics::sync_modes(const double* y) {
  std::size_t changed = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint8_t m = geometry(pairs_[k], y, gamma_).delta > 0.0 ? 1 : 0;
    if (m != mode_[k]) {
      mode_[k] = m;
      ++changed;
    }
  }
  if (changed > 0) ++pattern_version_;
  return changed;
}

double Dynamics::overlap(std::size_t pair, const double* y) const { return geometry(pairs_[pair], y, gamma_).delta; }

double Dynamics::overlap_rate(std::size_t pair, const double* y) const {
  const auto& p = pairs_[pair];
  const auto g = geometry(p, y, gamma_);
  const Vec2 vi(y[v_index(static_cast<std::size_t>(p.i))], y[v_index(static_cast<std::size_t>(p.i)) + 1]);
  const Vec2 vj(y[v_index(static_cast<std::size_t>(p.j))], y[v_index(static_cast<std::size_t>(p.j)) + 1]);
  // delta = 1 - r / (R_i + R_j), dr/dt = rhat . (v_j - v_i + gamma_dot d0_y x).
  return -g.rhat.dot(vj - vi + Vec2(gamma_dot_ * p.d0.y(), 0.0)) / g.rs;
}

double Dynamics::time_to_next_crossing(const double* y) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (sliding_[k]) continue;
    const double d = geometry(pairs_[k], y, gamma_).delta;
    const double rate = overlap_rate(k, y);
    // In contact: waits for delta to fall through zero; out: for it to rise through zero.
    const bool heading = mode_[k] ? (rate < 0.0 && d > 0.0) : (rate > 0.0 && d < 0.0);
    if (heading) best = std::min(best, -d / rate);
  }
  return best;
}

void Dynamics::overlaps(const double* y, double* g) const {
  for (std::size_t k = 0; k < pairs_.size(); ++k) g[k] = sliding_[k] ? 1.0 : geometry(pairs_[k], y, gamma_).delta;
}

std::vector<int> Dynamics::root_directions() const {
  std::vector<int> d(pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k) d[k] = mode_[k] ? -1 : 1;
  return d;
}

void Dynamics::rhs(const double* y, double* ydot) const {
  if (opt_.linearised) {
    Eigen::Map<const Eigen::VectorXd> yv(y, size_);
    Eigen::Map<Eigen::VectorXd> out(ydot, size_);
    out = f0_ + J0_ * yv;
    return;
  }
  nonlinear_rhs(y, ydot);
}

// Newton's equations (SPEC): m_i dv_i/dt = sum_j f_ij^el + f_ij^visc, I_i dw_i/dt = sum_j T_i, with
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
  std::fill(a, a + n2, 0.0);
  if (alpha) std::fill(alpha, alpha + n_, 0.0);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto& p = pairs_[k];
    const auto g = geometry(p, y, gamma_);
    if (!in_contact(k, g.delta)) continue;
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    if (!(opt_.subtract_residual_forces && p.delta0 > 0.0)) {
      base_[2 * i] += p.f0.x();
      base_[2 * i + 1] += p.f0.y();
      base_[2 * j] -= p.f0.x();
      base_[2 * j + 1] -= p.f0.y();
    }
    Vec2 f = force_change(p, g);
    if (law_.tau0 != 0.0) {
      const Vec2 t(-g.rhat.y(), g.rhat.x());
      const Vec2 fv = viscous_force(p, g.rhat, g.delta, v, w);
      f += fv;
      if (alpha) {
        const double tq = t.dot(fv);
        alpha[i] += radius_[i] * tq;
        alpha[j] += radius_[j] * tq;
      }
    }
    a[2 * i] += f.x();
    a[2 * i + 1] += f.y();
    a[2 * j] -= f.x();
    a[2 * j + 1] -= f.y();
  }
  for (std::size_t i = 0; i < n_; ++i) {
    a[2 * i] = (a[2 * i] + base_[2 * i]) / mass_[i];
    a[2 * i + 1] = (a[2 * i + 1] + base_[2 * i + 1]) / mass_[i];
    if (alpha) alpha[i] /= inertia_[i];
  }
}

Eigen::SparseMatrix<double> Dynamics::jacobian(const double* y) const {
  if (opt_.linearised) return J0_;
  return nonlinear_jacobian(y);
}

// Derivatives of the right-hand side, pair by pair, with dr = r_j - r_i, rhat = dr / r,
// t = Q rhat: d rhat/d dr = (1 - rhat rhat^T) / r, d t/d dr = -rhat t^T / r,
// d delta/d dr = -rhat^T / (R_i + R_j).
Eigen::SparseMatrix<double> Dynamics::nonlinear_jacobian(const double* y) const {
  const ExtendedLaw lw{law_};
  const auto n2 = static_cast<Index>(2 * n_);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  Triplets t;
  t.reserve(static_cast<std::size_t>(n2) + pairs_.size() * 64);
  for (Index k = 0; k < n2; ++k) t.emplace_back(k, n2 + k, 1.0);
  const double tau0 = law_.tau0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto& p = pairs_[k];
    const auto g = geometry(p, y, gamma_);
    if (!in_contact(k, g.delta)) continue;
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const Vec2& nh = g.rhat;
    const Vec2 th(-nh.y(), nh.x());
    const double kk = lw.stiffness(g.delta);
    // Elastic: df_i/d dr = (phi'/S) n n^T - (phi / r)(1 - n n^T).
    Mat2 A = lw.pair_stiffness(g.delta, g.r, g.rs, nh);
    const Vec2 dv = contact_velocity(p, th, v, w);
    const double W = w ? w[i] * radius_[i] + w[j] * radius_[j] : 0.0;
    const double kp = lw.dstiffness(g.delta);
    // Viscous: f^v = -tau0 k dv; d/d dr = tau0 k'/S dv n^T + tau0 k W n t^T / r.
    A += (tau0 * kp / g.rs) * dv * nh.transpose() + (tau0 * kk * W / g.r) * nh * th.transpose();
    const Index vi = v_index(i), vj = v_index(j), ui = u_index(i), uj = u_index(j);
    const double mi = 1.0 / mass_[i], mj = 1.0 / mass_[j];
    add_block(t, vi, ui, A, -mi);
    add_block(t, vi, uj, A, mi);
    add_block(t, vj, ui, A, mj);
    add_block(t, vj, uj, A, -mj);
    if (tau0 == 0.0) continue;
    const double c = tau0 * kk;
    const Mat2 I2 = Mat2::Identity();
    add_block(t, vi, vi, I2, -c * mi);
    add_block(t, vi, vj, I2, c * mi);
    add_block(t, vj, vi, I2, c * mj);
    add_block(t, vj, vj, I2, -c * mj);
    if (!w) continue;
    const Index wi = w_index(i), wj = w_index(j);
    const double Ri = radius_[i], Rj = radius_[j];
    add_col(t, vi, wi, th, -c * Ri * mi);
    add_col(t, vi, wj, th, -c * Rj * mi);
    add_col(t, vj, wi, th, c * Ri * mj);
    add_col(t, vj, wj, th, c * Rj * mj);
    // Torque factor tq = t . f^v: d tq/d dr = -(f^v . n) t^T / r + tau0 k'/S (t . dv) n^T.
    const Vec2 fv = -c * dv;
    const Vec2 dtq = (-fv.dot(nh) / g.r) * th + (tau0 * kp / g.rs) * th.dot(dv) * nh;
    for (const auto& [row, R, I] : {std::tuple{wi, Ri, inertia_[i]}, std::tuple{wj, Rj, inertia_[j]}}) {
      const double s = R / I;
      add_row(t, row, ui, dtq, -s);
      add_row(t, row, uj, dtq, s);
      add_row(t, row, vi, th, -c * s);
      add_row(t, row, vj, th, c * s);
      t.emplace_back(row, wi, -c * Ri * s);
      t.emplace_back(row, wj, -c * Rj * s);
    }
  }
  Eigen::SparseMatrix<double> J(size_, size_);
  J.setFromTriplets(t.begin(), t.end());
  return J;
}

void Dynamics::newton_blocks(const double* y_in, double c, Eigen::SparseMatrix<double>& K,
                             Eigen::SparseMatrix<double>& H) const {
  const ExtendedLaw lw{law_};
  const Eigen::VectorXd zero = opt_.linearised ? Eigen::VectorXd::Zero(size_) : Eigen::VectorXd();
  const double* y = opt_.linearised ? zero.data() : y_in;
  // The linearised scene keeps the contacts of t = 0: every pair of the pattern is in.
  const bool frozen = opt_.linearised;
  const auto n2 = static_cast<Index>(2 * n_);
  const Index m = reduced_size();
  Triplets tk, th;
  tk.reserve(static_cast<std::size_t>(m) + pairs_.size() * 36);
  th.reserve(pairs_.size() * 16);
  for (Index k = 0; k < m; ++k) tk.emplace_back(k, k, reduced_mass(k));
  const double tau0 = law_.tau0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto& p = pairs_[k];
    // The linearised scene's Jacobian is that of the packing before the strain.
    const auto g = geometry(p, y, frozen ? 0.0 : gamma_);
    // The pattern: pairs in contact by mode (events), or every candidate (sign-driven scenes).
    const bool pattern = frozen ? (mode_[k] != 0) : (!opt_.events || sliding_[k] || mode_[k]);
    if (!pattern) continue;
    const bool in = frozen ? true : in_contact(k, g.delta);
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const Vec2& nh = g.rhat;
    const Mat2 A = in ? lw.pair_stiffness(g.delta, g.r, g.rs, nh) : Mat2::Zero();
    const Index ui = static_cast<Index>(2 * i), uj = static_cast<Index>(2 * j);
    add_block(th, ui, ui, A);
    add_block(th, uj, uj, A);
    add_block(th, ui, uj, A, -1.0);
    add_block(th, uj, ui, A, -1.0);
    const double b = in ? tau0 * lw.stiffness(g.delta) : 0.0;
    const Mat2 Kb = c * b * Mat2::Identity() + c * c * A;
    add_block(tk, ui, ui, Kb);
    add_block(tk, uj, uj, Kb);
    add_block(tk, ui, uj, Kb, -1.0);
    add_block(tk, uj, ui, Kb, -1.0);
    if (!opt_.spins) continue;
    // B = tau0 k P^T P with P = [1 (v_i), -1 (v_j), R_i t (w_i), R_j t (w_j)].
    const Vec2 tt(-nh.y(), nh.x());
    const Index wi = n2 + static_cast<Index>(i), wj = n2 + static_cast<Index>(j);
    const double Ri = radius_[i], Rj = radius_[j], cb = c * b;
    add_col(tk, ui, wi, tt, cb * Ri);
    add_col(tk, ui, wj, tt, cb * Rj);
    add_col(tk, uj, wi, tt, -cb * Ri);
    add_col(tk, uj, wj, tt, -cb * Rj);
    add_row(tk, wi, ui, tt, cb * Ri);
    add_row(tk, wj, ui, tt, cb * Rj);
    add_row(tk, wi, uj, tt, -cb * Ri);
    add_row(tk, wj, uj, tt, -cb * Rj);
    tk.emplace_back(wi, wi, cb * Ri * Ri);
    tk.emplace_back(wj, wj, cb * Rj * Rj);
    tk.emplace_back(wi, wj, cb * Ri * Rj);
    tk.emplace_back(wj, wi, cb * Ri * Rj);
  }
  K.resize(m, m);
  K.setFromTriplets(tk.begin(), tk.end());
  H.resize(n2, n2);
  H.setFromTriplets(th.begin(), th.end());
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

Observation Dynamics::observe(const double* y) const {
  if (opt_.linearised) return observe_linear(y);
  const auto n2 = static_cast<Index>(2 * n_);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  Observation o;
  // vir: the full elastic virial; dvir: its change from the packing before the strain,
  // f dr - f0 d0 = f0 D + (f - f0) dr summed over pairs in contact now, plus f0 d0 of pairs
  // that were in contact before and are not now (with sign -), or the reverse.
  Mat2 vir = Mat2::Zero(), dvir = Mat2::Zero(), virv = Mat2::Zero();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto& p = pairs_[k];
    const auto g = geometry(p, y, gamma_);
    if (g.delta > 0.0) ++o.contacts;
    const bool in = in_contact(k, g.delta);
    const bool before = p.delta0 > 0.0;
    if (!in) {
      if (before) dvir -= p.f0 * p.d0.transpose();
      continue;
    }
    if (!before) dvir += p.f0 * p.d0.transpose();
    const Vec2 df = force_change(p, g);
    vir += (p.f0 + df) * g.dr.transpose();
    dvir += p.f0 * g.delta_pos.transpose() + df * g.dr.transpose();
    o.energy += g.rs * std::pow(std::abs(g.delta), law_.alpha) / law_.alpha;
    if (law_.tau0 != 0.0) virv += viscous_force(p, g.rhat, g.delta, v, w) * g.dr.transpose();
  }
  const Mat2 kin = kinetic_part(v, w, o);
  const double V = box0_.area();
  const Mat2 rest = virv - (opt_.kinetic_stress ? kin : Mat2::Zero());
  o.sigma = (vir + rest) / V;
  o.dsigma = (dvir + rest) / V;
  o.sigma_viscous = virv / V;
  return o;
}

// The stress to first order about the packing before the strain (linearised scene):
// f dr - f0 d0 = f0 D + (K D) d0 over the frozen contacts, D = (gamma d0_y, 0) + u_j - u_i, with
// the viscous stress at the packing's geometry.
Observation Dynamics::observe_linear(const double* y) const {
  const auto n2 = static_cast<Index>(2 * n_);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  Observation o;
  Mat2 vir = Mat2::Zero(), dvir = Mat2::Zero(), virv = Mat2::Zero();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const auto& p = pairs_[k];
    const auto g = geometry(p, y, gamma_);
    if (g.delta > 0.0) ++o.contacts;
    if (p.delta0 > 0.0) vir += p.f0 * p.d0.transpose();
    if (!mode_[k]) {
      if (p.delta0 > 0.0) dvir -= p.f0 * p.d0.transpose();
      continue;
    }
    const Vec2 df = linear_stiffness(p) * g.delta_pos;
    dvir += p.f0 * g.delta_pos.transpose() + df * p.d0.transpose();
    o.energy += g.rs * std::pow(std::abs(g.delta), law_.alpha) / law_.alpha;
    if (law_.tau0 != 0.0) virv += viscous_force(p, p.d0 / p.r0, p.delta0, v, w) * p.d0.transpose();
  }
  kinetic_part(v, w, o);  // second order in the response: not in the linear stress
  const double V = box0_.area();
  o.dsigma = (dvir + virv) / V;
  o.sigma = vir / V + o.dsigma;
  o.sigma_viscous = virv / V;
  return o;
}

Mat2 Dynamics::reference_stress() const {
  Mat2 vir = Mat2::Zero();
  for (const auto& p : pairs_)
    if (p.delta0 > 0.0) vir += p.f0 * p.d0.transpose();
  return vir / box0_.area();
}

State Dynamics::state(const double* y, double time) const {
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
    s.pos[i] = position(i, y);
    s.vel[i] = Vec2(y[n2 + static_cast<Index>(2 * i)] + gamma_dot_ * r0_[i].y(), y[n2 + static_cast<Index>(2 * i) + 1]);
    if (opt_.spins) s.omega[i] = y[2 * n2 + static_cast<Index>(i)];
    s.box.wrap(s.pos[i], &s.vel[i]);
  }
  return s;
}

}  // namespace jamrheo::integrate
