#pragma once
// RAII over SUNDIALS CVODE (6.4 API): BDF with Newton iterations, the Newton systems solved by a
// sparse LDL^T factorisation of the reduced matrix K = diag(M, I) + c B + c^2 diag(H, 0) (see
// Dynamics::newton_blocks), root finding on the pair overlaps. The only code that includes
// <cvode/...>.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate {

struct CvodeOptions {
  double rtol = 1e-8;
  Eigen::VectorXd atol;  ///< absolute tolerance per unknown
  int max_order = 5;     ///< BDF order limit (1..5)
  bool stability_limit_detection = true;
  double max_step = 0.0;  ///< 0: no limit
  bool roots = true;      ///< root finding on the overlaps (needs Dynamics events)
};

/// Solver statistics, summed over restarts.
struct CvodeStats {
  long steps = 0, rhs_evals = 0, linear_setups = 0, factorisations = 0, analyses = 0, nonlinear_iterations = 0,
       nonlinear_failures = 0, error_test_failures = 0, order_reductions = 0, root_evals = 0, restarts = 0;
  double setup_seconds = 0.0;  ///< building and factorising Newton matrices
  double solve_seconds = 0.0;  ///< triangular solves
  long nonzeros = 0;           ///< of the last factor

  /// Sum of two segments' counters (nonzeros: the later segment's).
  CvodeStats& operator+=(const CvodeStats& b) {
    steps += b.steps;
    rhs_evals += b.rhs_evals;
    linear_setups += b.linear_setups;
    factorisations += b.factorisations;
    analyses += b.analyses;
    nonlinear_iterations += b.nonlinear_iterations;
    nonlinear_failures += b.nonlinear_failures;
    error_test_failures += b.error_test_failures;
    order_reductions += b.order_reductions;
    root_evals += b.root_evals;
    restarts += b.restarts;
    setup_seconds += b.setup_seconds;
    solve_seconds += b.solve_seconds;
    nonzeros = b.nonzeros;
    return *this;
  }
};

class CvodeIntegrator {
 public:
  CvodeIntegrator(Dynamics& dyn, const CvodeOptions& opt);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// (Re)start at t0 from y0 with order 1. h0 > 0 proposes the first step (0: CVODE's estimate).
  /// Root functions are re-initialised from the dynamics' current pairs and modes.
  void start(double t0, const Eigen::VectorXd& y0, double h0 = 0.0, double t_stop = 0.0);

  enum class Outcome { kStep, kRoot, kStop };
  /// One internal step (or up to a root or the stop time). Throws ConvergenceError with CVODE's
  /// message, the time and the step size when the solver fails.
  Outcome step();
  double t() const { return t_; }
  const Eigen::VectorXd& y() const { return y_; }
  /// y at time t within the last step (CVodeGetDky).
  void interpolate(double t, Eigen::VectorXd& out) const;
  /// Which root functions crossed at the last kRoot: +1 rising, -1 falling, 0 none.
  std::vector<int> roots_found() const;
  /// Size of the last step taken, and the current order.
  double last_step() const;
  int last_order() const;
  CvodeStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  Eigen::VectorXd y_;
  double t_ = 0.0;
  double t_stop_ = 0.0;
};

}  // namespace jamrheo::integrate
