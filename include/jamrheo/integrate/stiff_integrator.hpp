#pragma once
// The stiff integrators of the particle equations, behind one interface: SUNDIALS CVODE's BDF
// (variable order 1..5, a multistep history) and ARKODE's ESDIRK (one-step, L-stable, stiffly
// accurate tables), both with Newton iterations whose systems are solved by a sparse LDL^T
// factorisation of the reduced matrix K = diag(M, I) + c B + c^2 diag(H, 0) (see
// Dynamics::newton_blocks), and root finding on the pair overlaps (6.4 API). The two
// implementation files are the only code that includes <cvode/...> and <arkode/...>.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate {

enum class StiffMethod {
  kBdf,     ///< CVODE, variable-order BDF: a restart drops the history and begins at order 1
  kEsdirk,  ///< ARKODE, ESDIRK: a restart keeps the step size, there is no history to lose
};
/// "bdf" / "esdirk" (the names of files and options); throws InputError for anything else.
StiffMethod stiff_method_from_name(const std::string& name);
const char* name_of(StiffMethod m);

struct StiffOptions {
  StiffMethod method = StiffMethod::kBdf;
  double rtol = 1e-8;
  Eigen::VectorXd atol;  ///< absolute tolerance per unknown
  int max_order = 5;     ///< BDF: order limit (1..5); ESDIRK: the order of the table (3, 4 or 5)
  bool stability_limit_detection = true;  ///< BDF only
  double max_step = 0.0;                  ///< 0: no limit
  bool roots = true;                      ///< root finding on the overlaps (needs Dynamics events)
  /// Newton systems solved with the current gamma by conjugate gradients preconditioned by the
  /// last factorisation, so that a change of step size needs no new factorisation.
  bool pcg = false;
  double pcg_tol = 1e-10;       ///< relative residual of the conjugate gradients
  double setup_delta_gamma = 0;  ///< relative change of gamma that calls a new setup (0: the package's, 0.3 / 0.2)
  long setup_frequency = 0;      ///< steps between setups at most (0: the package's, 20)
};

/// Solver statistics, summed over restarts.
struct CvodeStats {
  long steps = 0, rhs_evals = 0, linear_setups = 0, factorisations = 0, analyses = 0, nonlinear_iterations = 0,
       nonlinear_failures = 0, error_test_failures = 0, order_reductions = 0, root_evals = 0, restarts = 0;
  long continuations = 0;  ///< roots crossed without a restart (continue_after_roots)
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
    continuations += b.continuations;
    setup_seconds += b.setup_seconds;
    solve_seconds += b.solve_seconds;
    nonzeros = b.nonzeros;
    return *this;
  }
};

class StiffIntegrator {
 public:
  virtual ~StiffIntegrator() = default;
  StiffIntegrator(const StiffIntegrator&) = delete;
  StiffIntegrator& operator=(const StiffIntegrator&) = delete;

  /// Start at t0 from y0, or restart there after a discontinuity of the right-hand side (a mode
  /// flipped, the pairs rebuilt): BDF begins again at order 1 with first step h0 (0: its own
  /// estimate), ESDIRK keeps its step size (h0 > 0 caps it). Root functions are re-initialised
  /// from the dynamics' current pairs and modes.
  virtual void start(double t0, const Eigen::VectorXd& y0, double h0 = 0.0, double t_stop = 0.0) = 0;

  enum class Outcome { kStep, kRoot, kStop };
  /// One internal step (or up to a root or the stop time). Throws ConvergenceError with the
  /// solver's message, the time and the step size when it fails.
  virtual Outcome step() = 0;
  double t() const { return t_; }
  const Eigen::VectorXd& y() const { return y_; }
  /// y at time t within the last step.
  virtual void interpolate(double t, Eigen::VectorXd& out) const = 0;
  /// Which root functions crossed at the last kRoot: +1 rising, -1 falling, 0 none.
  virtual std::vector<int> roots_found() const = 0;
  /// Size of the last step taken, and the current order.
  virtual double last_step() const = 0;
  virtual int last_order() const = 0;
  virtual CvodeStats stats() const = 0;
  /// The solver's own time: after a kRoot it has already stepped past t() to here, with the
  /// modes as they were before the root.
  virtual double internal_time() const = 0;
  /// End the next step at t (ahead of the solver's own time, before the stop time) without
  /// touching the history: step() then returns kStep there, or kRoot earlier.
  virtual void set_target(double t) = 0;
  /// The step size the solver will try next.
  virtual double next_step() const = 0;
  /// The weights of the local error test, 1 / (rtol |y| + atol), at the last step.
  virtual void error_weights(Eigen::VectorXd& w) const = 0;
  /// Go on after modes flipped at a root without a restart: the history is kept, the root
  /// directions are re-read from the modes, and the search for further roots resumes at t().
  virtual void continue_after_roots() = 0;
  StiffMethod method() const { return method_; }

 protected:
  explicit StiffIntegrator(StiffMethod m) : method_(m) {}
  StiffMethod method_;
  Eigen::VectorXd y_;
  double t_ = 0.0;
  double t_stop_ = 0.0;
};

/// The integrator of `opt.method` over `dyn` (which must outlive it).
std::unique_ptr<StiffIntegrator> make_stiff_integrator(Dynamics& dyn, const StiffOptions& opt);

}  // namespace jamrheo::integrate
