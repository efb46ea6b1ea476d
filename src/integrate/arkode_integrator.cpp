// StiffMethod::kEsdirk: ARKODE's ARKStep with an implicit table only (ESDIRK of order 3, L-stable,
// stiffly accurate). A one-step method has no history: a restart at a contact event (ARKStepReset)
// keeps the step size the controller proposed and loses nothing else.
#include <arkode/arkode.h>
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_ls.h>
#include <fmt/format.h>

#include <cmath>

#include "stiff_backends.hpp"
#include "sundials_common.hpp"

namespace jamrheo::integrate::detail {
namespace {

class ArkodeEsdirk final : public StiffIntegrator {
 public:
  ArkodeEsdirk(Dynamics& dyn, const StiffOptions& opt) : c_(dyn, opt) { y_ = Eigen::VectorXd::Zero(dyn.size()); }
  ~ArkodeEsdirk() override {
    if (mem_) ARKStepFree(&mem_);
  }
  void start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) override;
  StepOutcome step() override;
  void interpolate(double t, Eigen::VectorXd& out) const override;
  std::vector<int> roots_found() const override;
  double last_step() const override;
  SolverStats stats() const override;

 private:
  void check(int flag, const char* what) const {
    if (flag < 0) throw std::runtime_error(fmt::format("ARKODE: {} failed (flag {}): {}", what, flag, c_.last_error));
  }

  SundialsCommon c_;
  void* mem_ = nullptr;
  int nroots_ = 0;
  long restarts_ = 0;
};

void ArkodeEsdirk::start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) {
  c_.load(t0, y0);
  const auto& opt = c_.opt;
  if (!mem_) {
    mem_ = ARKStepCreate(nullptr, rhs_callback, t0, c_.y, c_.ctx);
    if (!mem_) throw std::runtime_error("ARKStepCreate failed");
    check(ARKStepSetErrHandlerFn(mem_, error_callback, &c_), "ARKStepSetErrHandlerFn");
    check(ARKStepSetUserData(mem_, &c_), "ARKStepSetUserData");
    check(ARKStepSVtolerances(mem_, opt.rtol, c_.atol), "ARKStepSVtolerances");
    // Order 3. The order-4 and -5 tables (ARK436L2SA, ARK548L2SAb) were measured too: in slow
    // start-up their outputs were off by up to several times G_r at some samples, at every rtol.
    check(ARKStepSetTableNum(mem_, ARKODE_ARK324L2SA_DIRK_4_2_3, ARKODE_ERK_NONE), "ARKStepSetTableNum");
    // The best of the settings measured: the maximum-order predictor, up to six Newton iterations.
    check(ARKStepSetPredictorMethod(mem_, 1), "ARKStepSetPredictorMethod");
    check(ARKStepSetMaxNonlinIters(mem_, 6), "ARKStepSetMaxNonlinIters");
    check(ARKStepSetLinearSolver(mem_, c_.ls, c_.A), "ARKStepSetLinearSolver");
    check(ARKStepSetJacFn(mem_, record_jacobian), "ARKStepSetJacFn");
    check(ARKStepSetMaxNumSteps(mem_, -1), "ARKStepSetMaxNumSteps");
    if (opt.max_step > 0) check(ARKStepSetMaxStep(mem_, opt.max_step), "ARKStepSetMaxStep");
    check(ARKStepSetInitStep(mem_, h0), "ARKStepSetInitStep");
  } else {
    // Keeps the step size ARKODE proposed, its counters and its error history.
    ++restarts_;
    check(ARKStepReset(mem_, t0, c_.y), "ARKStepReset");
  }
  t_stop_ = t_stop;
  if (t_stop > t0) check(ARKStepSetStopTime(mem_, t_stop), "ARKStepSetStopTime");
  nroots_ = c_.root_count();
  if (nroots_ > 0) {
    check(ARKStepRootInit(mem_, nroots_, root_callback), "ARKStepRootInit");
    auto dirs = c_.dyn->contacts().root_directions();
    check(ARKStepSetRootDirection(mem_, dirs.data()), "ARKStepSetRootDirection");
    check(ARKStepSetNoInactiveRootWarn(mem_), "ARKStepSetNoInactiveRootWarn");
  } else {
    check(ARKStepRootInit(mem_, 0, nullptr), "ARKStepRootInit");
  }
  t_ = t0;
  y_ = y0;
}

StiffIntegrator::StepOutcome ArkodeEsdirk::step() {
  double tret = t_;
  c_.clear_errors();
  const double tout = t_stop_ > t_ ? t_stop_ : t_ + 1e3 * std::max(1.0, std::abs(t_));
  const int flag = ARKStepEvolve(mem_, tout, c_.y, &tret, ARK_ONE_STEP);
  if (flag < 0) {
    double h = 0.0;
    ARKStepGetCurrentStep(mem_, &h);
    throw c_.failure("ESDIRK", tret, h, flag);
  }
  t_ = tret;
  c_.solution(t_, c_.y, y_);
  if (flag == ARK_ROOT_RETURN) return StepOutcome::kRoot;
  if (flag == ARK_TSTOP_RETURN) return StepOutcome::kStop;
  return StepOutcome::kStep;
}

void ArkodeEsdirk::interpolate(double t, Eigen::VectorXd& out) const {
  const int flag = ARKStepGetDky(mem_, t, 0, c_.dky);
  if (flag < 0) throw std::runtime_error(fmt::format("ARKStepGetDky at t = {:.6e} failed: {}", t, c_.last_error));
  c_.solution(t, c_.dky, out);
}

std::vector<int> ArkodeEsdirk::roots_found() const {
  std::vector<int> r(static_cast<std::size_t>(nroots_), 0);
  if (nroots_ > 0) ARKStepGetRootInfo(mem_, r.data());
  return r;
}

double ArkodeEsdirk::last_step() const {
  double h = 0.0;
  ARKStepGetLastStep(mem_, &h);
  return h;
}

SolverStats ArkodeEsdirk::stats() const {
  SolverStats s;
  if (mem_) {
    long nfe = 0, nfi = 0;
    ARKStepGetNumSteps(mem_, &s.steps);
    ARKStepGetNumRhsEvals(mem_, &nfe, &nfi);
    s.rhs_evals = nfe + nfi;
    ARKStepGetNumLinSolvSetups(mem_, &s.linear_setups);
    ARKStepGetNumNonlinSolvIters(mem_, &s.nonlinear_iterations);
    ARKStepGetNumNonlinSolvConvFails(mem_, &s.nonlinear_failures);
    ARKStepGetNumErrTestFails(mem_, &s.error_test_failures);
    if (nroots_ > 0) ARKStepGetNumGEvals(mem_, &s.root_evals);
  }
  s.restarts = restarts_;
  c_.add_newton_stats(s);
  return s;
}

}  // namespace

std::unique_ptr<StiffIntegrator> make_esdirk(Dynamics& dyn, const StiffOptions& opt) {
  return std::make_unique<ArkodeEsdirk>(dyn, opt);
}

}  // namespace jamrheo::integrate::detail
