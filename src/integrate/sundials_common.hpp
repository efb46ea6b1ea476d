#pragma once
// What the two SUNDIALS backends (CVODE's BDF, ARKODE's ESDIRK) share: the context, the state
// and tolerance vectors, the reduced Newton solver and its matrix, the callbacks (right-hand
// side, root functions, error messages) and the failure report. Internal to src/integrate.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <string>

#include "jamrheo/core/error.hpp"
#include "jamrheo/integrate/stiff_integrator.hpp"
#include "reduced_newton.hpp"

namespace jamrheo::integrate::detail {

struct SundialsCommon {
  SundialsCommon(Dynamics& dyn, const StiffOptions& opt);
  ~SundialsCommon();
  SundialsCommon(const SundialsCommon&) = delete;
  SundialsCommon& operator=(const SundialsCommon&) = delete;

  /// y0 at t0 into the state vector: y0 itself, or its deviation y0 - y_eq(t0) from the strained
  /// equilibrium where the scene has one (Dynamics::has_equilibrium).
  void load(double t0, const Eigen::VectorXd& y0);
  /// The solution y at t from the integrator's unknowns v there (y itself, or y_eq(t) + v).
  void solution(double t, N_Vector v, Eigen::VectorXd& out) const;
  /// Whether root functions are on for the dynamics' current pairs, and how many.
  int root_count() const;
  /// Clear the messages before a step; the reason of a failure after it.
  void clear_errors();
  std::string why() const;
  /// The linear solver's counters and timings into s.
  void add_newton_stats(SolverStats& s) const;
  /// ConvergenceError for a failed step of `method` at t with step h.
  ConvergenceError failure(const char* method, double t, double h, int flag) const;

  Dynamics* dyn;
  StiffOptions opt;
  bool deviation;  ///< the unknowns are the deviation from the strained equilibrium
  ReducedNewton newton;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr, dky = nullptr;
  SUNLinearSolver ls = nullptr;  ///< over `newton`
  SUNMatrix A = nullptr;         ///< the Jacobian image
  std::string last_error;        ///< the package's last message
  std::string callback_error;    ///< an exception caught inside a callback
};

// The callbacks; user data is the SundialsCommon.
/// dy/dt = f(t, y) of Dynamics::rhs (t enters through the reference strain in start-up), or dz/dt
/// of the deviation (Dynamics::deviation_rhs).
int rhs_callback(double t, N_Vector y, N_Vector ydot, void* user);
/// g_k(y) = delta_k, the overlap of candidate pair k.
int root_callback(double t, N_Vector y, double* g, void* user);
void error_callback(int, const char* module, const char* function, char* msg, void* user);

}  // namespace jamrheo::integrate::detail
