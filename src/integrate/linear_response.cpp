#include "jamrheo/integrate/linear_response.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SparseLU>
#include <cmath>
#include <stdexcept>

namespace jamrheo::integrate {

LinearResponse::LinearResponse(const Dynamics& d) {
  if (!d.options().linearised) throw std::invalid_argument("LinearResponse needs a linearised scene");
  if (d.path().rate != 0.0 || d.path().amplitude != 0.0)
    throw std::invalid_argument("LinearResponse: the eigenmode solution is that of a step strain");
  const Index n = d.size();
  const std::size_t np = d.particles();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd f0(n);
  d.rhs(0.0, zero.data(), f0.data());  // a fixed strain: the same at every t
  Eigen::MatrixXd J = Eigen::MatrixXd(d.jacobian(0.0, zero.data()));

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

std::vector<std::complex<double>> complex_modulus(const Dynamics& dyn, const std::vector<double>& omegas) {
  if (!dyn.options().linearised) throw std::invalid_argument("complex_modulus needs a linearised scene");
  using Cplx = std::complex<double>;
  using SpC = Eigen::SparseMatrix<Cplx>;
  const Index n = dyn.size();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const Eigen::SparseMatrix<double> J = dyn.jacobian(0.0, zero.data());
  const Eigen::VectorXd b = dyn.strain_forcing(), c = dyn.rate_forcing();
  // The stress change is linear in (y, gamma, gamma_dot) less a constant (the stress of contacts
  // the linearised scene leaves out): evaluate it on a copy at a chosen strain and rate.
  Dynamics e = dyn;
  auto dsigma = [&](const Eigen::VectorXd& y, double gamma, double rate) {
    e.set_path(StrainPath{gamma, 0.0, rate});
    return e.observe(0.0, y.data()).dsigma(0, 1);
  };
  const double s00 = dsigma(zero, 0.0, 0.0);
  SpC I(n, n);
  I.setIdentity();
  const SpC Jc = J.cast<Cplx>();
  Eigen::SparseLU<SpC> lu;
  std::vector<Cplx> out;
  out.reserve(omegas.size());
  bool analysed = false;
  for (double w : omegas) {
    if (!(w > 0.0) || !std::isfinite(w)) throw std::invalid_argument("complex_modulus: omega must be positive");
    const SpC A = Cplx(0.0, w) * I - Jc;
    if (!analysed) {
      lu.analyzePattern(A);
      analysed = true;
    }
    lu.factorize(A);
    if (lu.info() != Eigen::Success) throw std::runtime_error("complex_modulus: the sparse LU factorisation failed");
    const Eigen::VectorXcd rhs = b.cast<Cplx>() + Cplx(0.0, w) * c.cast<Cplx>();
    const Eigen::VectorXcd y = lu.solve(rhs);
    const double re = dsigma(y.real(), 1.0, 0.0) - s00;
    const double im = dsigma(y.imag(), 0.0, w) - s00;
    out.emplace_back(re, im);
  }
  return out;
}

}  // namespace jamrheo::integrate
