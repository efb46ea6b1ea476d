#include "jamrheo/integrate/dynamics.hpp"

#include "dynamics_kernel.hpp"
#include "linearised_scene.hpp"

namespace jamrheo::integrate {

using kernel::add_block;
using kernel::add_col;
using kernel::add_row;

Eigen::SparseMatrix<double> Dynamics::jacobian(double t, const double* y) const {
  at(t, y);
  if (linear_) return linear_->jacobian();
  return nonlinear_jacobian(y);
}

// Derivatives of the right-hand side, pair by pair, with dr = r_j - r_i, rhat = dr / r,
// t = Q rhat: d rhat/d dr = (1 - rhat rhat^T) / r, d t/d dr = -rhat t^T / r,
// d delta/d dr = -rhat^T / (R_i + R_j).
Eigen::SparseMatrix<double> Dynamics::nonlinear_jacobian(const double* y) const {
  const auto n2 = static_cast<Index>(2 * n_);
  const double* v = y + n2;
  const double* w = opt_.spins ? y + 2 * n2 : nullptr;
  Triplets t;
  t.reserve(static_cast<std::size_t>(n2) + contacts_.size() * 64);
  for (Index k = 0; k < n2; ++k) t.emplace_back(k, n2 + k, 1.0);
  const double tau0 = law_.tau0;
  // Stress control: the strain moves every pair by d0_y x (like u_j - u_i), its rate enters the
  // dashpots as -d0_y x (like v_i - v_j); the box row is -(1 / I_b) sum_pairs d0_y f_x.
  const Index G = control_ ? g_index() : 0, GD = control_ ? r_index() : 0;
  const double ib = control_ ? 1.0 / box_inertia_ : 0.0;
  if (control_) t.emplace_back(G, GD, 1.0);
  for_each_pair(y, [&](const PairState& ps) {
    if (!ps.acts()) return;
    const auto& [k, p, g, in, dp, i, j, band, band_law] = ps;
    const Vec2& nh = g.rhat;
    const Vec2 th(-nh.y(), nh.x());
    // A sliding pair's dashpot weight dp enters as a factor of its stiffness (its own derivative,
    // across the graze band, is left out).
    const double kk = dashpot_stiffness(ps);
    // Elastic: df_i/d dr = (phi'/S) n n^T - (phi / r)(1 - n n^T).
    Mat2 A = elastic_hessian(ps);
    const Vec2 dv = contact_velocity(p, th, v, w);
    const double W = w ? w[i] * radius_[i] + w[j] * radius_[j] : 0.0;
    const double kp = dashpot_stiffness_slope(ps);
    // Viscous: f^v = -tau0 k dv; d/d dr = tau0 k'/S dv n^T + tau0 k W n t^T / r.
    A += (tau0 * kp / g.rs) * dv * nh.transpose() + (tau0 * kk * W / g.r) * nh * th.transpose();
    const Index vi = v_index(i), vj = v_index(j), ui = u_index(i), uj = u_index(j);
    const double mi = 1.0 / mass_[i], mj = 1.0 / mass_[j];
    add_block(t, vi, ui, A, -mi);
    add_block(t, vi, uj, A, mi);
    add_block(t, vj, ui, A, mj);
    add_block(t, vj, uj, A, -mj);
    const double dy = p.d0.y();
    if (control_) {
      add_col(t, vi, G, A.col(0), dy * mi);
      add_col(t, vj, G, A.col(0), -dy * mj);
      add_row(t, GD, uj, A.row(0).transpose(), -dy * ib);
      add_row(t, GD, ui, A.row(0).transpose(), dy * ib);
      t.emplace_back(GD, G, -dy * dy * A(0, 0) * ib);
    }
    if (tau0 == 0.0) return;
    const double c = tau0 * kk;
    const Mat2 I2 = Mat2::Identity();
    add_block(t, vi, vi, I2, -c * mi);
    add_block(t, vi, vj, I2, c * mi);
    add_block(t, vj, vi, I2, c * mj);
    add_block(t, vj, vj, I2, -c * mj);
    if (control_) {
      // d f^v_i / d gamma_dot = c d0_y x; the box row: d f^v_x / d v_i = -c x.
      t.emplace_back(vi, GD, c * dy * mi);
      t.emplace_back(vj, GD, -c * dy * mj);
      t.emplace_back(GD, vi, c * dy * ib);
      t.emplace_back(GD, vj, -c * dy * ib);
      t.emplace_back(GD, GD, -c * dy * dy * ib);
    }
    if (!w) return;
    const Index wi = w_index(i), wj = w_index(j);
    const double Ri = radius_[i], Rj = radius_[j];
    add_col(t, vi, wi, th, -c * Ri * mi);
    add_col(t, vi, wj, th, -c * Rj * mi);
    add_col(t, vj, wi, th, c * Ri * mj);
    add_col(t, vj, wj, th, c * Rj * mj);
    if (control_) {
      // d f^v_x / d w = -c R t_x.
      t.emplace_back(GD, wi, c * Ri * th.x() * dy * ib);
      t.emplace_back(GD, wj, c * Rj * th.x() * dy * ib);
    }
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
      if (control_) {
        t.emplace_back(row, G, s * dtq.x() * dy);
        t.emplace_back(row, GD, c * s * th.x() * dy);
      }
    }
  });
  Eigen::SparseMatrix<double> J(size(), size());
  J.setFromTriplets(t.begin(), t.end());
  return J;
}

void Dynamics::newton_pair(Triplets& tk, Triplets& th, const ReferencePair& p, const PairGeometry& g, const Mat2& A,
                           double b, double c) const {
  const auto n2 = static_cast<Index>(2 * n_);
  const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
  const Vec2& nh = g.rhat;
  const Index ui = static_cast<Index>(2 * i), uj = static_cast<Index>(2 * j);
  add_block(th, ui, ui, A);
  add_block(th, uj, uj, A);
  add_block(th, ui, uj, A, -1.0);
  add_block(th, uj, ui, A, -1.0);
  const Mat2 Kb = c * b * Mat2::Identity() + c * c * A;
  add_block(tk, ui, ui, Kb);
  add_block(tk, uj, uj, Kb);
  add_block(tk, ui, uj, Kb, -1.0);
  add_block(tk, uj, ui, Kb, -1.0);
  const Vec2 tt(-nh.y(), nh.x());
  const Index wi = n2 + static_cast<Index>(i), wj = n2 + static_cast<Index>(j);
  const double Ri = radius_[i], Rj = radius_[j], cb = c * b;
  if (control_) {
    // The strain is a position like u_j - u_i along d0_y x, its rate a velocity like v_i - v_j:
    // H gains P_g = d0_y x (u_i: -1, u_j: +1), B gains the rate column of P, -d0_y x.
    const Index gh = n2, gk = reduced_size() - 1;
    const double dy = p.d0.y();
    const Vec2 ag = dy * A.col(0);
    add_col(th, ui, gh, ag, -1.0);
    add_col(th, uj, gh, ag);
    add_row(th, gh, ui, ag, -1.0);
    add_row(th, gh, uj, ag);
    th.emplace_back(gh, gh, dy * dy * A(0, 0));
    const Vec2 kg = -cb * dy * Vec2::UnitX() - c * c * ag;
    add_col(tk, ui, gk, kg);
    add_col(tk, uj, gk, kg, -1.0);
    add_row(tk, gk, ui, kg);
    add_row(tk, gk, uj, kg, -1.0);
    tk.emplace_back(gk, gk, cb * dy * dy + c * c * dy * dy * A(0, 0));
    if (opt_.spins) {
      const double kw = -cb * dy * tt.x();
      tk.emplace_back(wi, gk, kw * Ri);
      tk.emplace_back(wj, gk, kw * Rj);
      tk.emplace_back(gk, wi, kw * Ri);
      tk.emplace_back(gk, wj, kw * Rj);
    }
  }
  if (!opt_.spins) return;
  // B = tau0 k P^T P with P = [1 (v_i), -1 (v_j), R_i t (w_i), R_j t (w_j)].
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

void Dynamics::newton_start(Triplets& tk, Triplets& th) const {
  const Index m = reduced_size();
  tk.clear();
  th.clear();
  tk.reserve(static_cast<std::size_t>(m) + contacts_.size() * 36);
  th.reserve(contacts_.size() * 16);
  for (Index k = 0; k < m; ++k) tk.emplace_back(k, k, reduced_mass(k));
}

void Dynamics::newton_finish(NewtonBlocks& out) const {
  out.k_assembly.assemble(out.tk, reduced_size(), reduced_size(), out.K);
  out.h_assembly.assemble(out.th, position_size(), position_size(), out.H);
}

void Dynamics::newton_blocks(double t, const double* y, double c, Eigen::SparseMatrix<double>& K,
                             Eigen::SparseMatrix<double>& H) const {
  NewtonBlocks out;
  newton_blocks(t, y, c, out);
  K.swap(out.K);
  H.swap(out.H);
}

void Dynamics::newton_blocks(double t, const double* y, double c, NewtonBlocks& out) const {
  at(t, y);
  if (linear_) {
    linear_->newton_blocks(*this, c, out);
    return;
  }
  newton_start(out.tk, out.th);
  for_each_pair(y, [&](const PairState& ps) {
    // The pattern: pairs in contact by mode (events), or every candidate (sign-driven scenes).
    if (!(!opt_.events || contacts_.sliding(ps.k) || contacts_.in(ps.k))) return;
    newton_pair(out.tk, out.th, ps.p, ps.g, elastic_hessian(ps), law_.tau0 * dashpot_stiffness(ps), c);
  });
  newton_finish(out);
}

}  // namespace jamrheo::integrate
