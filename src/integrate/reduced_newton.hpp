#pragma once
// The Newton systems of the implicit integrators (CVODE's BDF, ARKODE's ESDIRK), solved through
// the reduced matrix K(c) = diag(M, I) + c B + c^2 diag(H, 0) of Dynamics::newton_blocks by a sparse
// LDL^T factorisation. Internal to src/integrate: the only code besides the two integrators that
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
#include <functional>
#include <string>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate::detail {

/// A matrix of the form s J(t, y) + d I, J recorded by its state.
SUNMatrix new_jacobian_image(SUNContext ctx, Index n);
/// The Jacobian callback of both packages: records (t, y) in the image, sets it to J.
int record_jacobian(double t, N_Vector y, N_Vector fy, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector);

class ReducedNewton {
 public:
  explicit ReducedNewton(Dynamics& dyn) : dyn_(&dyn) {}
  /// Solve with the gamma the integrator uses now, by conjugate gradients on K(gamma) preconditioned
  /// by the factor of K(gamma at setup), instead of the factor alone with the integrator's scaling
  /// correction. `gamma_now` returns the integrator's current gamma; the integrator must then turn
  /// its solution scaling off. A change of step size then needs no new factorisation.
  void use_pcg(std::function<double()> gamma_now, double rel_tol, int max_iterations) {
    gamma_now_ = std::move(gamma_now);
    pcg_tol_ = rel_tol;
    pcg_max_ = max_iterations;
  }
  /// A SUNLinearSolver (direct, custom) over this object; the caller frees it with SUNLinSolFreeEmpty.
  SUNLinearSolver make_linear_solver(SUNContext ctx);
  /// Set up A = I - c J: assemble K(c) at the recorded state and factorise it (0 ok, 1 recoverable).
  int setup(SUNMatrix A);
  /// x = A^{-1} b through K (refactorised first if the contact modes changed since the setup): x_v from K x_v = M b_v - c H b_u (spins: I b_w), then x_u = b_u + c x_v.
  int solve(N_Vector x, N_Vector b);

  long factorisations() const { return factorisations_; }
  long analyses() const { return analyses_; }
  double setup_seconds() const { return setup_seconds_; }
  double solve_seconds() const { return solve_seconds_; }
  long nonzeros() const;
  /// Conjugate-gradient iterations, and solves that needed any.
  long pcg_iterations() const { return pcg_iterations_; }
  long pcg_solves() const { return pcg_solves_; }
  /// Factorisations done by solve because the modes had changed since the setup.
  long refreshes() const { return refreshes_; }
  /// The message of an exception caught in a callback (empty if none since the last clear).
  std::string error;

 private:
  Dynamics* dyn_;
  int factorise(double c);
  /// y = K(c) x from the factored K(c_s): (1 - r) M x + r K(c_s) x + c (c - c_s) H x (velocities), r = c / c_s.
  void apply_K(double c, const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// x = K(c)^{-1} rhs by preconditioned CG; false if it did not converge.
  bool pcg(double c, const Eigen::VectorXd& rhs, Eigen::VectorXd& x);

  std::function<double()> gamma_now_;
  double pcg_tol_ = 1e-10;
  int pcg_max_ = 50;
  long pcg_iterations_ = 0, pcg_solves_ = 0;
  Eigen::VectorXd mass_, r_, z_, p_, q_, hx_;

  Eigen::SparseMatrix<double> K_, H_;
  double t_J_ = 0.0;
  Eigen::VectorXd y_J_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  std::uint64_t pattern_ = ~std::uint64_t{0};
  double gamma_setup_ = 0.0;
  Eigen::VectorXd rhs_, x_;
  long factorisations_ = 0, analyses_ = 0, refreshes_ = 0;
  double setup_seconds_ = 0.0, solve_seconds_ = 0.0;
};

}  // namespace jamrheo::integrate::detail
