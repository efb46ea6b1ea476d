#pragma once
// The Newton systems of the implicit integrators (CVODE's BDF, ARKODE's ESDIRK), solved through
// the reduced matrix K(c) = diag(M, I) + c B + c^2 diag(H, 0) of Dynamics::newton_blocks by a sparse
// factorisation: Eigen's simplicial LDL^T, or CHOLMOD's supernodal LL^T for large systems
// (LinearSolverKind). Internal to src/integrate: the only code besides the two integrators that
// sees SUNDIALS types.
//
// Both packages' matrix-based linear-solver interfaces store "J", copy it, and form
// A = I - gamma J with SUNMatScaleAddI. The Jacobian is never formed: the custom matrix records
// the state y at which J was evaluated and the coefficients of A = s J + d I, and the linear solver
// builds K(gamma) from them, so the packages' own heuristics (when to re-evaluate J, when to
// refactor, the solution scaling after a change of gamma) apply unchanged.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cstdint>
#include <string>

#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/integrate/integrator.hpp"
#include "supernodal_llt.hpp"

namespace jamrheo::integrate::detail {

/// A matrix of the form s J(t, y) + d I, J recorded by its state.
SUNMatrix new_jacobian_image(SUNContext ctx, Index n);
/// The Jacobian callback of both packages: records (t, y) in the image, sets it to J.
int record_jacobian(double t, N_Vector y, N_Vector fy, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector);

class ReducedNewton {
 public:
  ReducedNewton(Dynamics& dyn, LinearSolverKind kind)
      : dyn_(&dyn), supernodal_(supernodal(kind, static_cast<long>(dyn.reduced_size()))) {}
  /// A SUNLinearSolver (direct, custom) over this object; the caller frees it with SUNLinSolFreeEmpty.
  SUNLinearSolver make_linear_solver(SUNContext ctx);
  /// Set up A = I - c J: assemble K(c) at the recorded state and factorise it (0 ok, 1 recoverable).
  int setup(SUNMatrix A);
  /// x = A^{-1} b through K (Dynamics::reduce, Dynamics::expand): x_v from K x_v = M b_v - c H b_u
  /// (spins: I b_w), then x_u = b_u + c x_v.
  int solve(N_Vector x, N_Vector b);

  long factorisations() const { return factorisations_; }
  long analyses() const { return analyses_; }
  double setup_seconds() const { return setup_seconds_; }
  double solve_seconds() const { return solve_seconds_; }
  long nonzeros() const;
  /// Whether the factorisation is CHOLMOD's supernodal one.
  bool is_supernodal() const { return supernodal_; }
  /// The message of an exception caught in a callback (empty if none since the last clear).
  std::string error;

 private:
  Dynamics* dyn_;
  NewtonBlocks blocks_;
  bool supernodal_ = false;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  SupernodalLLT llt_;
  bool factored_ = false;
  std::uint64_t pattern_ = ~std::uint64_t{0};
  double gamma_setup_ = 0.0;
  Eigen::VectorXd rhs_, x_;
  long factorisations_ = 0, analyses_ = 0;
  double setup_seconds_ = 0.0, solve_seconds_ = 0.0;
};

}  // namespace jamrheo::integrate::detail
