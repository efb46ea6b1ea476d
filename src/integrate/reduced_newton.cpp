#include "reduced_newton.hpp"

#include <chrono>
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
  const auto t0 = std::chrono::steady_clock::now();
  const JacobianImage& J = *image(Am);
  if (J.d != 1.0) {
    error = "linear solver setup: the matrix is not of the form I - gamma J";
    return -1;
  }
  const double c = -J.s;
  try {
    dyn_->newton_blocks(J.t, J.y.data(), c, blocks_);
    const auto& K = blocks_.K;  // compressed: CHOLMOD reads the arrays in place
    if (dyn_->contacts().version() != pattern_) {
      if (supernodal_)
        llt_.analyze(K);
      else
        ldlt_.analyzePattern(K);
      pattern_ = dyn_->contacts().version();
      ++analyses_;
    }
    if (supernodal_) {
      factored_ = llt_.factorize(K);
    } else {
      ldlt_.factorize(K);
      factored_ = ldlt_.info() == Eigen::Success;
    }
    ++factorisations_;
  } catch (const std::exception& e) {
    error = e.what();
    return -1;
  }
  gamma_setup_ = c;
  setup_seconds_ += seconds_since(t0);
  // A failed factorisation is recoverable: the integrator retries with a smaller step.
  return factored_ ? 0 : 1;
}

int ReducedNewton::solve(N_Vector x, N_Vector b) {
  const auto t0 = std::chrono::steady_clock::now();
  // c is the gamma of the last setup (the integrators correct for a change of gamma since).
  const double c = gamma_setup_;
  dyn_->reduce(N_VGetArrayPointer(b), c, blocks_.H, rhs_);
  if (!factored_) return 1;
  try {
    if (supernodal_) {
      llt_.solve(rhs_, x_);
    } else {
      x_ = ldlt_.solve(rhs_);
      if (ldlt_.info() != Eigen::Success) return 1;
    }
  } catch (const std::exception& e) {
    error = e.what();
    return -1;
  }
  dyn_->expand(N_VGetArrayPointer(b), c, x_, N_VGetArrayPointer(x));
  solve_seconds_ += seconds_since(t0);
  return 0;
}

long ReducedNewton::nonzeros() const {
  if (supernodal_) return llt_.nonzeros();
  return ldlt_.rows() > 0 ? static_cast<long>(ldlt_.matrixL().nestedExpression().nonZeros()) : 0;
}

}  // namespace jamrheo::integrate::detail
