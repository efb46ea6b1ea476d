#include "reduced_newton.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

namespace jamrheo::integrate::detail {
namespace {

struct JacobianImage {
  Eigen::VectorXd y;
  double t = 0.0;
  double s = 1.0, d = 0.0;
};
JacobianImage* image(SUNMatrix A) { return static_cast<JacobianImage*>(A->content); }
SUNMatrix_ID mat_id(SUNMatrix) { return SUNMATRIX_CUSTOM; }
SUNMatrix mat_clone(SUNMatrix A) { return new_jacobian_image(A->sunctx, image(A)->y.size()); }
void mat_destroy(SUNMatrix A) {
  delete image(A);
  A->content = nullptr;
  SUNMatFreeEmpty(A);
}
int mat_zero(SUNMatrix A) {
  image(A)->s = 0.0;
  image(A)->d = 0.0;
  return 0;
}
int mat_copy(SUNMatrix A, SUNMatrix B) {
  *image(B) = *image(A);
  return 0;
}
int mat_scaleaddi(double c, SUNMatrix A) {
  image(A)->s *= c;
  image(A)->d = c * image(A)->d + 1.0;
  return 0;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

ReducedNewton* solver_of(SUNLinearSolver s) { return static_cast<ReducedNewton*>(s->content); }
SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID ls_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int ls_initialize(SUNLinearSolver) { return 0; }
int ls_setup(SUNLinearSolver s, SUNMatrix A) { return solver_of(s)->setup(A); }
int ls_solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, double) { return solver_of(s)->solve(x, b); }

}  // namespace

SUNMatrix new_jacobian_image(SUNContext ctx, Index n) {
  SUNMatrix A = SUNMatNewEmpty(ctx);
  A->content = new JacobianImage{Eigen::VectorXd::Zero(n)};
  A->ops->getid = mat_id;
  A->ops->clone = mat_clone;
  A->ops->destroy = mat_destroy;
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scaleaddi;
  return A;
}

int record_jacobian(double t, N_Vector y, N_Vector, SUNMatrix J, void*, N_Vector, N_Vector, N_Vector) {
  auto* im = image(J);
  im->y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y), im->y.size());
  im->t = t;
  im->s = 1.0;
  im->d = 0.0;
  return 0;
}

SUNLinearSolver ReducedNewton::make_linear_solver(SUNContext ctx) {
  SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
  ls->content = this;
  ls->ops->gettype = ls_type;
  ls->ops->getid = ls_id;
  ls->ops->initialize = ls_initialize;
  ls->ops->setup = ls_setup;
  ls->ops->solve = ls_solve;
  return ls;
}

int ReducedNewton::setup(SUNMatrix Am) {
  const JacobianImage& J = *image(Am);
  if (J.d != 1.0) {
    error = "linear solver setup: the matrix is not of the form I - gamma J";
    return -1;
  }
  t_J_ = J.t;
  y_J_ = J.y;
  return factorise(-J.s);
}

int ReducedNewton::factorise(double c) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    dyn_->set_time(t_J_);
    dyn_->newton_blocks(y_J_.data(), c, K_, H_);
    if (dyn_->pattern_version() != pattern_) {
      ldlt_.analyzePattern(K_);
      pattern_ = dyn_->pattern_version();
      ++analyses_;
    }
    ldlt_.factorize(K_);
    ++factorisations_;
  } catch (const std::exception& e) {
    error = e.what();
    return -1;
  }
  gamma_setup_ = c;
  setup_seconds_ += seconds_since(t0);
  // A failed factorisation is recoverable: the integrator retries with a smaller step.
  return ldlt_.info() == Eigen::Success ? 0 : 1;
}

int ReducedNewton::solve(N_Vector x, N_Vector b) {
  // Contact modes changed since the factorisation (an event, handled by a restart that does not
  // force a setup): the factor would lack or keep whole contacts, so refactorise at the same
  // state and gamma rather than let Newton iterate with it.
  if (dyn_->pattern_version() != pattern_) {
    const int r = factorise(gamma_setup_);
    if (r != 0) return r;
    ++refreshes_;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Index n2 = static_cast<Index>(2 * dyn_->particles());
  const Index m = dyn_->reduced_size();
  const double* bb = N_VGetArrayPointer(b);
  double* xx = N_VGetArrayPointer(x);
  const Eigen::Map<const Eigen::VectorXd> bu(bb, n2);
  if (mass_.size() != m) {
    mass_.resize(m);
    for (Index k = 0; k < m; ++k) mass_[k] = dyn_->reduced_mass(k);
  }
  rhs_ = mass_.cwiseProduct(Eigen::Map<const Eigen::VectorXd>(bb + n2, m));
  // c: the gamma of the last setup (the integrator corrects for a change of gamma since), or
  // with conjugate gradients the gamma of now.
  const double c = gamma_now_ ? gamma_now_() : gamma_setup_;
  rhs_.head(n2) -= c * (H_ * bu);
  if (gamma_now_ && c != gamma_setup_) {
    if (!pcg(c, rhs_, x_)) return 1;
  } else {
    x_ = ldlt_.solve(rhs_);
    if (ldlt_.info() != Eigen::Success) return 1;
  }
  for (Index k = 0; k < n2; ++k) xx[k] = bb[k] + c * x_[k];
  for (Index k = 0; k < m; ++k) xx[n2 + k] = x_[k];
  solve_seconds_ += seconds_since(t0);
  return 0;
}

void ReducedNewton::apply_K(double c, const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  const double r = c / gamma_setup_;
  const Index n2 = H_.rows();
  y = r * (K_ * x) + (1.0 - r) * mass_.cwiseProduct(x);
  y.head(n2) += (c * (c - gamma_setup_)) * (H_ * x.head(n2));
}

bool ReducedNewton::pcg(double c, const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
  ++pcg_solves_;
  const double target = pcg_tol_ * rhs.norm();
  x = ldlt_.solve(rhs);
  apply_K(c, x, q_);
  r_ = rhs - q_;
  if (r_.norm() <= target) return true;
  z_ = ldlt_.solve(r_);
  p_ = z_;
  double rz = r_.dot(z_);
  for (int it = 0; it < pcg_max_; ++it) {
    ++pcg_iterations_;
    apply_K(c, p_, q_);
    const double pq = p_.dot(q_);
    if (!(pq > 0.0)) return false;
    const double a = rz / pq;
    x += a * p_;
    r_ -= a * q_;
    if (r_.norm() <= target) return true;
    z_ = ldlt_.solve(r_);
    const double rz_new = r_.dot(z_);
    p_ = z_ + (rz_new / rz) * p_;
    rz = rz_new;
  }
  return false;
}

long ReducedNewton::nonzeros() const {
  return ldlt_.rows() > 0 ? static_cast<long>(ldlt_.matrixL().nestedExpression().nonZeros()) : 0;
}

}  // namespace jamrheo::integrate::detail
