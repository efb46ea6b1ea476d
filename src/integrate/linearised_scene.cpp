#include "linearised_scene.hpp"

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
  // c: the right-hand side at the packing at unit rate. Without the packing's own forces, which
  // the linearised scene leaves out, nothing else acts there, so this is the dashpot term exactly.
  const bool subtract = d.opt_.subtract_residual_forces;
  const double rate = d.gamma_dot_;
  d.opt_.subtract_residual_forces = true;
  d.gamma_dot_ = 1.0;
  c_ = Eigen::VectorXd::Zero(d.size());
  d.nonlinear_rhs(zero.data(), c_.data());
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
void LinearisedScene::newton_blocks(const Dynamics& d, double c, Eigen::SparseMatrix<double>& K,
                                    Eigen::SparseMatrix<double>& H) const {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.size());
  Dynamics::Triplets tk, th;
  d.newton_start(tk, th);
  for (std::size_t k = 0; k < d.contacts_.size(); ++k) {
    if (!d.contacts_.in(k)) continue;
    const auto& p = d.contacts_[k];
    d.newton_pair(tk, th, p, d.geometry(p, zero.data(), 0.0), true, 1.0, c);
  }
  d.newton_finish(tk, th, K, H);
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
