#pragma once
// One interface for the time integrators of the particle equations: the stiff integrators
// (CVODE's BDF, ARKODE's ESDIRK; stiff_integrator.hpp), velocity Verlet (the explicit reference)
// and the exact eigenmode solution of the linearised scene. A protocol drives any of them with
// one loop: start, then advance_to(t) until done, reading the solution at its output times
// through interpolate(), handling kEvent (contact crossings located by root finding) and
// restarting after it changed the right-hand side. A failure throws ConvergenceError.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "jamrheo/integrate/dynamics.hpp"

namespace jamrheo::integrate {

enum class IntegratorKind {
  kCvode,   ///< CVODE's variable-order BDF with root-found contact events (the default)
  kEsdirk,  ///< ARKODE's ESDIRK of order 3 with root-found contact events
  kVerlet,  ///< velocity Verlet at a fixed step; contacts by the sign of the overlap
  kModes,   ///< the exact solution of the linearised scene from its eigenmodes
};
/// The name of a kind as written in protocol files and HDF5 attributes ("cvode", ...).
std::string_view name(IntegratorKind kind);
/// The kind of a name; nullopt if there is none.
std::optional<IntegratorKind> parse_integrator_kind(std::string_view name);
/// The names, comma separated, for error messages and help.
std::string integrator_kind_names();

/// Solver statistics, summed over restarts.
struct SolverStats {
  long steps = 0, rhs_evals = 0, linear_setups = 0, factorisations = 0, analyses = 0, nonlinear_iterations = 0,
       nonlinear_failures = 0, error_test_failures = 0, order_reductions = 0, root_evals = 0, restarts = 0;
  double setup_seconds = 0.0;  ///< building and factorising Newton matrices
  double solve_seconds = 0.0;  ///< triangular solves
  long nonzeros = 0;           ///< of the last factor

  /// Sum of two segments' counters (nonzeros: the later segment's).
  SolverStats& operator+=(const SolverStats& b) {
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

class Integrator {
 public:
  virtual ~Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// Start at t0 from y0, or restart there after a discontinuity of the right-hand side (a mode
  /// flipped, the pairs rebuilt). h0 > 0 suggests the first step; t_stop, when past t0, is a
  /// time not to step beyond.
  virtual void start(double t0, const Eigen::VectorXd& y0, double h0 = 0.0, double t_stop = 0.0) = 0;

  enum class Outcome {
    kStep,     ///< progress made; t() < t_target
    kReached,  ///< t() >= t_target: the solution at t_target is available through interpolate()
    kEvent,    ///< a root (contact crossing) at t(); see roots_found()
  };
  /// Advance towards t_target: one internal step (stiff integrators, which may pass t_target and
  /// interpolate back), a run of fixed steps that lands on it (Verlet), or straight there (modes).
  /// Afterwards the solution at any output time in (t before the call, t()] is available through
  /// interpolate(). Throws ConvergenceError with the solver's message, the time and the step size
  /// when it fails.
  virtual Outcome advance_to(double t_target) = 0;
  double t() const { return t_; }
  const Eigen::VectorXd& y() const { return y_; }
  /// y at time t within the last advance.
  virtual void interpolate(double t, Eigen::VectorXd& out) const = 0;
  /// Which root functions crossed at the last kEvent: +1 rising, -1 falling, 0 none.
  virtual std::vector<int> roots_found() const { return {}; }
  /// Size of the last step taken (0 where there are no steps).
  virtual double last_step() const = 0;
  virtual SolverStats stats() const = 0;

 protected:
  Integrator() = default;
  Eigen::VectorXd y_;
  double t_ = 0.0;
};

enum class StiffMethod {
  kBdf,     ///< CVODE, variable-order BDF: a restart drops the history and begins at order 1
  kEsdirk,  ///< ARKODE, ESDIRK of order 3 (ARK324L2SA): a restart keeps the step size, there is no history to lose
};

/// The factorisation of the stiff integrators' Newton matrix (the reduced system K, 3N unknowns).
enum class LinearSolverKind {
  kAuto,        ///< simplicial below kSupernodalUnknowns unknowns, supernodal from there
  kSimplicial,  ///< Eigen's simplicial LDL^T with AMD ordering: fastest up to a few thousand disks
  kSupernodal,  ///< CHOLMOD's supernodal LL^T with METIS ordering on the BLAS: faster for large N
};
/// From this many unknowns (N = 8192 disks) kAuto factorises supernodally
/// (benchmarks/results/factorisation.md: the crossover lies between N = 4096 and 16384).
inline constexpr long kSupernodalUnknowns = 3L * 8192L;
std::string_view name(LinearSolverKind kind);
std::optional<LinearSolverKind> parse_linear_solver_kind(std::string_view s);
std::string linear_solver_kind_names();
/// Whether `kind` factorises a system of `unknowns` supernodally.
inline bool supernodal(LinearSolverKind kind, long unknowns) {
  return kind == LinearSolverKind::kSupernodal || (kind == LinearSolverKind::kAuto && unknowns >= kSupernodalUnknowns);
}

struct StiffOptions {
  StiffMethod method = StiffMethod::kBdf;
  LinearSolverKind linear_solver = LinearSolverKind::kAuto;
  double rtol = 1e-8;
  Eigen::VectorXd atol;                   ///< absolute tolerance per unknown
  int max_order = 5;                      ///< BDF: order limit (1..5)
  bool stability_limit_detection = true;  ///< BDF only
  double max_step = 0.0;                  ///< 0: no limit
  bool roots = true;                      ///< root finding on the overlaps (needs Dynamics events)
};

/// What make_integrator builds.
struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::kCvode;
  /// The stiff integrators' settings; make_integrator sets `method` from `kind` and `roots` from
  /// the scene.
  StiffOptions stiff;
  double dt = 0.01;  ///< Verlet: the time step, tau0
};

/// The integrator of `opt.kind` over `dyn` (which must outlive it). Root finding on the overlaps
/// is on wherever the scene has contact events. Throws InputError for kModes on a scene that is
/// not linearised, and for Verlet on a scene with contact events.
std::unique_ptr<Integrator> make_integrator(Dynamics& dyn, const IntegratorOptions& opt);

}  // namespace jamrheo::integrate
