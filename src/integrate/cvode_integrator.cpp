// StiffMethod::kBdf: CVODE's variable-order BDF.
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>

#include <cmath>

#include "stiff_backends.hpp"
#include "sundials_common.hpp"

namespace jamrheo::integrate::detail {
namespace {

class CvodeBdf final : public StiffIntegrator {
 public:
  CvodeBdf(Dynamics& dyn, const StiffOptions& opt) : c_(dyn, opt) { y_ = Eigen::VectorXd::Zero(dyn.size()); }
  ~CvodeBdf() override {
    if (mem_) CVodeFree(&mem_);
  }
  void start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) override;
  StepOutcome step() override;
  void interpolate(double t, Eigen::VectorXd& out) const override;
  std::vector<int> roots_found() const override;
  double last_step() const override;
  SolverStats stats() const override;

 private:
  void check(int flag, const char* what) const {
    if (flag < 0) throw std::runtime_error(fmt::format("CVODE: {} failed (flag {}): {}", what, flag, c_.last_error));
  }
  SolverStats segment_stats() const;

  SundialsCommon c_;
  void* mem_ = nullptr;
  int nroots_ = 0;
  SolverStats total_;  ///< counters of finished segments (CVodeReInit resets CVODE's)
};

SolverStats CvodeBdf::segment_stats() const {
  SolverStats s;
  if (!mem_) return s;
  CVodeGetNumSteps(mem_, &s.steps);
  CVodeGetNumRhsEvals(mem_, &s.rhs_evals);
  CVodeGetNumLinSolvSetups(mem_, &s.linear_setups);
  CVodeGetNumNonlinSolvIters(mem_, &s.nonlinear_iterations);
  CVodeGetNumNonlinSolvConvFails(mem_, &s.nonlinear_failures);
  CVodeGetNumErrTestFails(mem_, &s.error_test_failures);
  if (c_.opt.stability_limit_detection) CVodeGetNumStabLimOrderReds(mem_, &s.order_reductions);
  if (nroots_ > 0) CVodeGetNumGEvals(mem_, &s.root_evals);
  return s;
}

void CvodeBdf::start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) {
  c_.load(t0, y0);
  const auto& opt = c_.opt;
  if (!mem_) {
    mem_ = CVodeCreate(CV_BDF, c_.ctx);
    if (!mem_) throw std::runtime_error("CVodeCreate failed");
    check(CVodeSetErrHandlerFn(mem_, error_callback, &c_), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem_, rhs_callback, t0, c_.y), "CVodeInit");
    check(CVodeSetUserData(mem_, &c_), "CVodeSetUserData");
    check(CVodeSVtolerances(mem_, opt.rtol, c_.atol), "CVodeSVtolerances");
    check(CVodeSetLinearSolver(mem_, c_.ls, c_.A), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem_, record_jacobian), "CVodeSetJacFn");
    check(CVodeSetMaxOrd(mem_, opt.max_order), "CVodeSetMaxOrd");
    check(CVodeSetStabLimDet(mem_, opt.stability_limit_detection ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet");
    check(CVodeSetMaxNumSteps(mem_, -1), "CVodeSetMaxNumSteps");
    if (opt.max_step > 0) check(CVodeSetMaxStep(mem_, opt.max_step), "CVodeSetMaxStep");
    check(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
  } else {
    total_ += segment_stats();
    ++total_.restarts;
    check(CVodeReInit(mem_, t0, c_.y), "CVodeReInit");
  }
  check(CVodeSetInitStep(mem_, h0), "CVodeSetInitStep");
  t_stop_ = t_stop;
  if (t_stop > t0) check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
  nroots_ = c_.root_count();
  if (nroots_ > 0) {
    check(CVodeRootInit(mem_, nroots_, root_callback), "CVodeRootInit");
    auto dirs = c_.dyn->contacts().root_directions();
    check(CVodeSetRootDirection(mem_, dirs.data()), "CVodeSetRootDirection");
  } else {
    check(CVodeRootInit(mem_, 0, nullptr), "CVodeRootInit");
  }
  t_ = t0;
  y_ = y0;
}

StiffIntegrator::StepOutcome CvodeBdf::step() {
  double tret = t_;
  c_.clear_errors();
  // In one-step mode tout only bounds CVODE's estimate of a first step: |h0| <= |tout - t| / 10.
  const double tout = t_stop_ > t_ ? t_stop_ : t_ + 1e3 * std::max(1.0, std::abs(t_));
  const int flag = CVode(mem_, tout, c_.y, &tret, CV_ONE_STEP);
  if (flag < 0) {
    double h = 0.0;
    CVodeGetCurrentStep(mem_, &h);
    throw c_.failure("CVODE", tret, h, flag);
  }
  t_ = tret;
  c_.solution(t_, c_.y, y_);
  if (flag == CV_ROOT_RETURN) return StepOutcome::kRoot;
  if (flag == CV_TSTOP_RETURN) return StepOutcome::kStop;
  return StepOutcome::kStep;
}

void CvodeBdf::interpolate(double t, Eigen::VectorXd& out) const {
  const int flag = CVodeGetDky(mem_, t, 0, c_.dky);
  if (flag < 0) throw std::runtime_error(fmt::format("CVodeGetDky at t = {:.6e} failed: {}", t, c_.last_error));
  c_.solution(t, c_.dky, out);
}

std::vector<int> CvodeBdf::roots_found() const {
  std::vector<int> r(static_cast<std::size_t>(nroots_), 0);
  if (nroots_ > 0) CVodeGetRootInfo(mem_, r.data());
  return r;
}

double CvodeBdf::last_step() const {
  double h = 0.0;
  CVodeGetLastStep(mem_, &h);
  return h;
}

SolverStats CvodeBdf::stats() const {
  SolverStats s = total_;
  s += segment_stats();
  c_.add_newton_stats(s);
  return s;
}

}  // namespace

std::unique_ptr<StiffIntegrator> make_bdf(Dynamics& dyn, const StiffOptions& opt) {
  return std::make_unique<CvodeBdf>(dyn, opt);
}

}  // namespace jamrheo::integrate::detail
