#include "jamrheo/physics/modes.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "jamrheo/core/error.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::physics {

SoftModes soft_modes(const State& s, const PowerLawContact& law, std::size_t count) {
  SoftModes out;
  if (count == 0) return out;
  neighbor::VerletCache nl;
  nl.update(s);
  const auto net = analyze_contacts(s.size(), contact_pairs(s, nl.list()));
  out.backbone = s.size() - net.n_rattlers;
  if (out.backbone < 2) throw ConvergenceError("soft modes: fewer than two disks carry load");
  std::vector<bool> fixed = net.rattler;
  *std::find(fixed.begin(), fixed.end(), false) = true;  // pinned: the translations' gauge
  const auto dofs = DofMap::make(fixed, false, false);
  const auto d = enthalpy_derivatives(s, nl.list(), law, dofs, 0.0, true, &net.rattler);
  const Eigen::SparseMatrix<double>& A = d.hessian;
  const Index n = dofs.size;
  const double nb = static_cast<double>(out.backbone);
  // M x = x - (1/n_b) (sum of x components, sum of y components) on each disk.
  auto apply_M = [&](const Eigen::VectorXd& x) {
    double sx = 0.0, sy = 0.0;
    for (Index i = 0; i < n; i += 2) {
      sx += x[i];
      sy += x[i + 1];
    }
    Eigen::VectorXd y = x;
    for (Index i = 0; i < n; i += 2) {
      y[i] -= sx / nb;
      y[i + 1] -= sy / nb;
    }
    return y;
  };
  const std::size_t want = std::min<std::size_t>(count, static_cast<std::size_t>(n));
  if (n <= 400) {
    // Small: the whole generalised problem, densely.
    Eigen::MatrixXd Ad(A), Md(n, n);
    for (Index j = 0; j < n; ++j) Md.col(j) = apply_M(Eigen::VectorXd::Unit(n, j));
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ad, Md, Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success) throw ConvergenceError("soft modes: the dense eigensolver failed");
    std::vector<double> ev(es.eigenvalues().data(), es.eigenvalues().data() + n);
    std::sort(ev.begin(), ev.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
    ev.resize(want);
    std::sort(ev.begin(), ev.end());
    out.eigenvalues = ev;
    return out;
  }
  // Shift-invert about sigma slightly below zero, so that a floppy mode (lambda = 0, a singular A)
  // is found too: the eigenvalues of (A - sigma M)^-1 M are 1 / (lambda - sigma).
  double diag = 0.0;
  for (Index i = 0; i < n; ++i) diag += A.coeff(i, i);
  const double sigma = -1e-10 * diag / static_cast<double>(n);
  Eigen::SparseMatrix<double> shifted = A;
  {
    // M = I - (1/n_b) (1_x 1_x^T + 1_y 1_y^T) is dense; its identity part shifts the diagonal, and
    // the rank-2 part is applied inside the solve (Sherman-Morrison-Woodbury) below.
    for (Index i = 0; i < n; ++i) shifted.coeffRef(i, i) -= sigma;
  }
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(shifted);
  // (A - sigma M) = (A - sigma I) + (sigma / n_b) U U^T with U = (1_x, 1_y): Woodbury with the
  // factor of A - sigma I.
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(n, 2);
  for (Index i = 0; i < n; i += 2) {
    U(i, 0) = 1.0;
    U(i + 1, 1) = 1.0;
  }
  if (ldlt.info() != Eigen::Success) throw ConvergenceError("soft modes: the backbone Hessian cannot be factorised");
  const Eigen::MatrixXd Z = ldlt.solve(U);  // (A - sigma I)^-1 U
  const Eigen::Matrix2d cap = Eigen::Matrix2d::Identity() * (nb / sigma) + U.transpose() * Z;
  const Eigen::Matrix2d cap_inv = cap.inverse();
  auto solve = [&](const Eigen::VectorXd& r) -> Eigen::VectorXd {
    const Eigen::VectorXd x = ldlt.solve(r);
    return x - Z * (cap_inv * (U.transpose() * x));
  };
  // Lanczos on T = (A - sigma M)^-1 M, self-adjoint in <x, y> = x.M.y; its eigenvalues of largest
  // magnitude are 1 / (lambda - sigma) of the lambda nearest sigma.
  std::vector<Eigen::VectorXd> Q;
  std::vector<double> alpha, beta;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  for (Index i = 0; i < n; ++i) q[i] = std::sin(1.0 + 7.0 * static_cast<double>(i));  // fixed start: deterministic
  auto m_norm = [&](const Eigen::VectorXd& x) { return std::sqrt(x.dot(apply_M(x))); };
  q /= m_norm(q);
  const std::size_t max_steps = std::min<std::size_t>(static_cast<std::size_t>(n), 40 + 20 * want);
  std::vector<double> prev;
  for (std::size_t j = 0; j < max_steps; ++j) {
    Q.push_back(q);
    Eigen::VectorXd w = solve(apply_M(q));
    const double a = w.dot(apply_M(q));
    alpha.push_back(a);
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& v : Q) w -= v.dot(apply_M(w)) * v;
    const double b = m_norm(w);
    ++out.iterations;
    // The Ritz values every few steps: stop once the wanted ones have settled.
    if ((j + 1) % 5 == 0 || j + 1 == max_steps || b < 1e-14 * std::abs(a)) {
      const Index m = static_cast<Index>(alpha.size());
      Eigen::MatrixXd Tm = Eigen::MatrixXd::Zero(m, m);
      for (Index i = 0; i < m; ++i) {
        Tm(i, i) = alpha[static_cast<std::size_t>(i)];
        if (i + 1 < m) Tm(i, i + 1) = Tm(i + 1, i) = beta[static_cast<std::size_t>(i)];
      }
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Tm, Eigen::EigenvaluesOnly);
      // The Ritz values largest in magnitude: the eigenvalues nearest zero, a negative one (a
      // packing past an instability) included.
      std::vector<double> theta(es.eigenvalues().data(), es.eigenvalues().data() + m);
      std::sort(theta.begin(), theta.end(), [](double x, double y) { return std::abs(x) > std::abs(y); });
      std::vector<double> lam;
      for (std::size_t i = 0; i < theta.size() && lam.size() < want; ++i) lam.push_back(sigma + 1.0 / theta[i]);
      std::sort(lam.begin(), lam.end());
      bool settled = prev.size() == lam.size() && lam.size() == want;
      for (std::size_t k = 0; settled && k < lam.size(); ++k)
        settled = std::abs(lam[k] - prev[k]) <= 1e-10 * std::abs(lam[k]) + 1e-3 * std::abs(sigma);
      prev = lam;
      if (settled || j + 1 == max_steps || b < 1e-14 * std::abs(a)) break;
    }
    beta.push_back(b);
    q = w / b;
  }
  out.eigenvalues = prev;
  return out;
}

}  // namespace jamrheo::physics
