#include "linearised_scene.hpp"

#include <Eigen/SparseCholesky>
#include <cmath>

#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::integrate {

LinearisedScene::LinearisedScene(Dynamics& d) {
  const auto& pairs = d.contacts_.pairs();
  // The frozen modes: the packing's contacts, less those of rattlers.
  std::vector<neighbor::Pair> in;
  for (const auto& p : pairs)
    if (p.delta0 > 0.0) in.push_back({p.i, p.j});
  const auto net = physics::analyze_contacts(d.n_, in);
  d.contacts_.sync([&](std::size_t k) {
    const auto& p = pairs[k];
    return p.delta0 > 0.0 && !net.rattler[static_cast<std::size_t>(p.i)] && !net.rattler[static_cast<std::size_t>(p.j)];
  });
  // J0: the Jacobian of the full dynamics at the packing, with the frozen modes.
  d.opt_.events = true;
  const double strain = d.gamma_;
  f0_strain_ = strain != 0.0 ? strain : 1.0;
  d.gamma_ = 0.0;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.size());
  f0_ = Eigen::VectorXd::Zero(d.size());
  J0_ = d.nonlinear_jacobian(zero.data());
  // c: the right-hand side at the packing at unit rate less that at rest, the dashpot term. With
  // the packing's own forces left out, which the linearised scene does not model, what acts at
  // rest is the -f0 of the rattlers' contacts it leaves out, and the difference takes it out to
  // its rounding.
  const bool subtract = d.opt_.subtract_residual_forces;
  const double rate = d.gamma_dot_;
  d.opt_.subtract_residual_forces = true;
  Eigen::VectorXd rest = Eigen::VectorXd::Zero(d.size());
  d.gamma_dot_ = 0.0;
  d.nonlinear_rhs(zero.data(), rest.data());
  d.gamma_dot_ = 1.0;
  c_ = Eigen::VectorXd::Zero(d.size());
  d.nonlinear_rhs(zero.data(), c_.data());
  c_ -= rest;
  d.opt_.subtract_residual_forces = subtract;
  d.gamma_dot_ = rate;
  d.gamma_ = strain;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!d.contacts_.in(k)) continue;
    const auto& p = pairs[k];
    const Vec2 df = d.linear_stiffness(p) * Vec2(f0_strain_ * p.d0.y(), 0.0);
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    f0_[d.v_index(i)] += df.x() / d.mass_[i];
    f0_[d.v_index(i) + 1] += df.y() / d.mass_[i];
    f0_[d.v_index(j)] -= df.x() / d.mass_[j];
    f0_[d.v_index(j) + 1] -= df.y() / d.mass_[j];
  }
  d.opt_.events = false;
  solve_equilibrium(d);
}

// K U1 = -M b over the disks of the frozen network, K = M J0_vu the stiffness. Rattlers stay at
// 0; one disk is held fixed against the rigid translations, which are removed afterwards.
void LinearisedScene::solve_equilibrium(const Dynamics& d) {
  const std::size_t n = d.n_;
  std::vector<char> net(n, 0);
  for (std::size_t k = 0; k < d.contacts_.size(); ++k)
    if (d.contacts_.in(k))
      net[static_cast<std::size_t>(d.contacts_[k].i)] = net[static_cast<std::size_t>(d.contacts_[k].j)] = 1;
  std::size_t pinned = n;
  for (std::size_t i = 0; i < n && pinned == n; ++i)
    if (net[i]) pinned = i;
  if (pinned == n) return;
  // Unknown index of each displacement component, -1 where it is held at 0.
  std::vector<Index> col(2 * n, -1);
  Index m = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (net[i] && i != pinned) col[2 * i] = m++, col[2 * i + 1] = m++;
  const Eigen::VectorXd b = f0_ / f0_strain_;
  Eigen::VectorXd rhs(m);
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 2; ++a) {
      const Index row = col[2 * i + static_cast<std::size_t>(a)];
      if (row < 0) continue;
      rhs[row] = d.mass_[i] * b[d.v_index(i) + a];
    }
  // Row v of J0 for unknown `row`: column u(j) + c belongs to unknown col[2 j + c].
  for (Index c = 0; c < static_cast<Index>(2 * n); ++c) {
    const Index cc = col[static_cast<std::size_t>(c)];
    if (cc < 0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(J0_, d.u_index(0) + c); it; ++it) {
      const Index r = it.row() - d.v_index(0);
      if (r < 0 || r >= static_cast<Index>(2 * n)) continue;
      const Index rr = col[static_cast<std::size_t>(r)];
      if (rr >= 0) t.emplace_back(rr, cc, -d.mass_[static_cast<std::size_t>(r / 2)] * it.value());
    }
  }
  Eigen::SparseMatrix<double> A(m, m);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) return;
  Eigen::VectorXd x = ldlt.solve(rhs);
  x += ldlt.solve(rhs - A * x);  // one refinement against the unsymmetrised rows
  Eigen::VectorXd U = Eigen::VectorXd::Zero(J0_.rows());
  Vec2 mean = Vec2::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!net[i]) continue;
    const Vec2 u = i == pinned ? Vec2::Zero() : Vec2(x[col[2 * i]], x[col[2 * i + 1]]);
    U[d.u_index(i)] = u.x();
    U[d.u_index(i) + 1] = u.y();
    mean += d.mass_[i] * u;
    mass += d.mass_[i];
  }
  mean /= mass;
  for (std::size_t i = 0; i < n; ++i)
    if (net[i]) U[d.u_index(i)] -= mean.x(), U[d.u_index(i) + 1] -= mean.y();
  Eigen::VectorXd r = J0_ * U + b;
  // A floppy network leaves no unique equilibrium (a zero pivot): no deviation form then.
  if (!(r.lpNorm<Eigen::Infinity>() <= 1e-10 * b.lpNorm<Eigen::Infinity>())) return;
  // r is rounding; its net force would drive the network's rigid translation, a free mode, into
  // a drift that grows as t^2 over long relaxations. Take it out (rattlers have none: no terms).
  Vec2 net_force = Vec2::Zero();
  for (std::size_t i = 0; i < n; ++i)
    if (net[i]) net_force += d.mass_[i] * Vec2(r[d.v_index(i)], r[d.v_index(i) + 1]);
  const Vec2 a = net_force / mass;
  for (std::size_t i = 0; i < n; ++i)
    if (net[i]) r[d.v_index(i)] -= a.x(), r[d.v_index(i) + 1] -= a.y();
  U1_ = std::move(U);
  residual_ = std::move(r);
  rate_dev_ = c_ - U1_;
}

void LinearisedScene::deviation_rhs(const Dynamics& d, const double* z, double* zdot) const {
  Eigen::Map<const Eigen::VectorXd> zv(z, U1_.size());
  Eigen::Map<Eigen::VectorXd> out(zdot, U1_.size());
  out = J0_ * zv + d.gamma_ * residual_;
  if (d.gamma_dot_ != 0.0) out += d.gamma_dot_ * rate_dev_;
}

void LinearisedScene::rhs(const Dynamics& d, const double* y, double* ydot) const {
  Eigen::Map<const Eigen::VectorXd> yv(y, f0_.size());
  Eigen::Map<Eigen::VectorXd> out(ydot, f0_.size());
  if (d.gamma_ == f0_strain_)
    out = f0_ + J0_ * yv;
  else
    out = (d.gamma_ / f0_strain_) * f0_ + J0_ * yv;
  if (d.gamma_dot_ != 0.0) out += d.gamma_dot_ * c_;
}

// Every frozen contact is in the pattern, at the packing's geometry.
void LinearisedScene::newton_blocks(const Dynamics& d, double c, NewtonBlocks& out) const {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.size());
  d.newton_start(out.tk, out.th);
  for (std::size_t k = 0; k < d.contacts_.size(); ++k) {
    if (!d.contacts_.in(k)) continue;
    const auto& p = d.contacts_[k];
    const auto g = d.geometry(p, zero.data(), 0.0);
    d.newton_pair(out.tk, out.th, p, g, d.evaluator(g).hessian(), d.law_.tau0 * d.law_.stiffness(g.delta), c);
  }
  d.newton_finish(out);
}

// f dr - f0 d0 = f0 D + (K D) d0 over the frozen contacts, D = (gamma d0_y, 0) + u_j - u_i, with
// the viscous stress at the packing's geometry.
Observation LinearisedScene::observe(const Dynamics& d, const double* y) const {
  const auto n2 = static_cast<Index>(2 * d.n_);
  const double* v = y + n2;
  const double* w = d.opt_.spins ? y + 2 * n2 : nullptr;
  const auto& law = d.law_;
  Observation o;
  Mat2 vir = Mat2::Zero(), dvir = Mat2::Zero(), virv = Mat2::Zero();
  for (std::size_t k = 0; k < d.contacts_.size(); ++k) {
    const auto& p = d.contacts_[k];
    const auto g = d.geometry(p, y, d.gamma_);
    if (g.delta > 0.0) ++o.contacts;
    if (p.delta0 > 0.0) vir += p.f0 * p.d0.transpose();
    if (!d.contacts_.in(k)) {
      if (p.delta0 > 0.0) dvir -= p.f0 * p.d0.transpose();
      continue;
    }
    const Vec2 df = d.linear_stiffness(p) * g.delta_pos;
    dvir += p.f0 * g.delta_pos.transpose() + df * p.d0.transpose();
    o.energy += law.energy(g.delta, g.rs);
    if (law.tau0 != 0.0) virv += d.viscous_force(p, d.reference_evaluator(p), v, w) * p.d0.transpose();
  }
  d.kinetic_part(v, w, o);  // second order in the response: not in the linear stress
  const double V = d.box0_.area();
  o.dsigma = (dvir + virv) / V;
  o.sigma = vir / V + o.dsigma;
  o.sigma_viscous = virv / V;
  return o;
}

}  // namespace jamrheo::integrate
