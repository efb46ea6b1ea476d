#include "jamrheo/integrate/linear_response.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

namespace jamrheo::integrate {

LinearResponse::LinearResponse(const Dynamics& d) {
  if (!d.options().linearised) throw std::invalid_argument("LinearResponse needs a linearised scene");
  const Index n = d.size();
  const std::size_t np = d.particles();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd f0(n);
  d.rhs(zero.data(), f0.data());
  Eigen::MatrixXd J = Eigen::MatrixXd(d.jacobian(zero.data()));

  // Disks outside the frozen network (rattlers) have du/dt = v, dv/dt = 0: a Jordan block the
  // step cannot excite (no force on them). Damp them: du/dt -= b u, dv/dt -= a v.
  double mtot = 0.0;
  for (std::size_t i = 0; i < np; ++i) mtot += d.reduced_mass(static_cast<Index>(2 * i));
  for (std::size_t i = 0; i < np; ++i) {
    const Index v = d.v_index(i), u = d.u_index(i);
    const bool free = J.row(v).cwiseAbs().sum() == 0.0 && J.row(v + 1).cwiseAbs().sum() == 0.0;
    if (!free) continue;
    for (int c = 0; c < 2; ++c) {
      J(u + c, u + c) -= 0.29;
      J(v + c, v + c) -= 0.53;
    }
    if (d.spins()) J(d.w_index(i), d.w_index(i)) -= 0.61;
  }
  // Rigid translation of the whole packing, U = sum m u / M and P = sum m v / M, is another such
  // block (momentum is conserved and the step exerts no net force): dU/dt -= b U, dP/dt -= a P.
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = 0; j < np; ++j) {
      const double wj = d.reduced_mass(static_cast<Index>(2 * j)) / mtot;
      for (int c = 0; c < 2; ++c) {
        J(d.u_index(i) + c, d.u_index(j) + c) -= 0.23 * wj;
        J(d.v_index(i) + c, d.v_index(j) + c) -= 0.37 * wj;
      }
    }
  Eigen::EigenSolver<Eigen::MatrixXd> es(J);
  if (es.info() != Eigen::Success) throw std::runtime_error("LinearResponse: the eigen-decomposition failed");
  V_ = es.eigenvectors();
  lambda_ = es.eigenvalues();
  z_ = V_.partialPivLu().solve(f0.cast<std::complex<double>>());
  double wmax = 0.0;
  for (Index k = 0; k < n; ++k) wmax = std::max(wmax, std::abs(z_[k]) * V_.col(k).norm());
  slowest_rate_ = 1e300;
  for (Index k = 0; k < n; ++k)
    if (std::abs(z_[k]) * V_.col(k).norm() > 1e-10 * wmax) slowest_rate_ = std::min(slowest_rate_, -lambda_[k].real());
}

Eigen::VectorXd LinearResponse::state(double t) const {
  Eigen::VectorXcd c(z_.size());
  for (Index k = 0; k < z_.size(); ++k) {
    const std::complex<double> lt = lambda_[k] * t;
    // (e^(l t) - 1) / l, by its series where l t is small.
    const std::complex<double> phi =
        std::abs(lt) < 1e-5 ? t * (1.0 + lt / 2.0 + lt * lt / 6.0) : (std::exp(lt) - 1.0) / lambda_[k];
    c[k] = phi * z_[k];
  }
  return (V_ * c).real();
}

}  // namespace jamrheo::integrate
