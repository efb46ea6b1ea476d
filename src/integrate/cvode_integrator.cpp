// StiffMethod::kBdf: CVODE's variable-order BDF.
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "jamrheo/core/error.hpp"
#include "reduced_newton.hpp"
#include "stiff_backends.hpp"

namespace jamrheo::integrate::detail {
namespace {

class CvodeBdf final : public StiffIntegrator {
 public:
  CvodeBdf(Dynamics& dyn, const StiffOptions& opt);
  ~CvodeBdf() override;
  void start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) override;
  Outcome step() override;
  void interpolate(double t, Eigen::VectorXd& out) const override;
  std::vector<int> roots_found() const override;
  double last_step() const override;
  int last_order() const override;
  CvodeStats stats() const override;
  double internal_time() const override;
  void error_weights(Eigen::VectorXd& w) const override;
  void continue_after_roots() override;
  void set_target(double t) override;
  double next_step() const override;

  Dynamics* dyn;
  StiffOptions opt;
  ReducedNewton newton;
  std::string last_error;  ///< CVODE's last message
  std::string callback_error;

 private:
  void check(int flag, const char* what) const {
    if (flag < 0) throw std::runtime_error(fmt::format("CVODE: {} failed (flag {}): {}", what, flag, last_error));
  }
  CvodeStats segment_stats() const;

  SUNContext ctx_ = nullptr;
  void* mem_ = nullptr;
  N_Vector y_nv_ = nullptr, atol_ = nullptr, dky_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNMatrix A_ = nullptr;
  bool initialised_ = false;
  int nroots_ = 0;
  long continued_ = 0;
  double target_ = 0.0;  ///< end of the next step, 0 if none
  CvodeStats total_;  ///< counters of finished segments (CVodeReInit resets CVODE's)
};

CvodeBdf* self(void* p) { return static_cast<CvodeBdf*>(p); }

// dy/dt = f(t, y) of Dynamics::rhs (t enters through the reference strain in start-up).
int rhs_fn(double t, N_Vector y, N_Vector ydot, void* user) {
  auto* s = self(user);
  try {
    s->dyn->set_time(t);
    s->dyn->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (const std::exception& e) {
    s->callback_error = e.what();
    return -1;
  }
  return 0;
}

// g_k(y) = delta_k, the overlap of candidate pair k.
int root_fn(double t, N_Vector y, double* g, void* user) {
  auto* s = self(user);
  s->dyn->set_time(t);
  s->dyn->overlaps(N_VGetArrayPointer(y), g);
  return 0;
}

void err_fn(int, const char* module, const char* function, char* msg, void* user) {
  self(user)->last_error = fmt::format("{} ({}): {}", function, module, msg);
}

CvodeBdf::CvodeBdf(Dynamics& d, const StiffOptions& o) : StiffIntegrator(StiffMethod::kBdf), dyn(&d), opt(o), newton(d) {
  if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
  const auto n = static_cast<sunindextype>(d.size());
  y_nv_ = N_VNew_Serial(n, ctx_);
  atol_ = N_VNew_Serial(n, ctx_);
  dky_ = N_VNew_Serial(n, ctx_);
  if (opt.atol.size() != d.size()) throw std::logic_error("StiffOptions::atol has the wrong size");
  for (Index k = 0; k < d.size(); ++k) NV_Ith_S(atol_, k) = opt.atol[k];
  y_ = Eigen::VectorXd::Zero(d.size());
}

CvodeBdf::~CvodeBdf() {
  if (mem_) CVodeFree(&mem_);
  if (ls_) SUNLinSolFreeEmpty(ls_);
  if (A_) SUNMatDestroy(A_);
  if (y_nv_) N_VDestroy(y_nv_);
  if (atol_) N_VDestroy(atol_);
  if (dky_) N_VDestroy(dky_);
  if (ctx_) SUNContext_Free(&ctx_);
}

CvodeStats CvodeBdf::segment_stats() const {
  CvodeStats s;
  if (!initialised_) return s;
  CVodeGetNumSteps(mem_, &s.steps);
  CVodeGetNumRhsEvals(mem_, &s.rhs_evals);
  CVodeGetNumLinSolvSetups(mem_, &s.linear_setups);
  CVodeGetNumNonlinSolvIters(mem_, &s.nonlinear_iterations);
  CVodeGetNumNonlinSolvConvFails(mem_, &s.nonlinear_failures);
  CVodeGetNumErrTestFails(mem_, &s.error_test_failures);
  if (opt.stability_limit_detection) CVodeGetNumStabLimOrderReds(mem_, &s.order_reductions);
  if (nroots_ > 0) CVodeGetNumGEvals(mem_, &s.root_evals);
  return s;
}

void CvodeBdf::start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) {
  for (Index k = 0; k < y0.size(); ++k) NV_Ith_S(y_nv_, k) = y0[k];
  if (!initialised_) {
    mem_ = CVodeCreate(CV_BDF, ctx_);
    if (!mem_) throw std::runtime_error("CVodeCreate failed");
    check(CVodeSetErrHandlerFn(mem_, err_fn, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem_, rhs_fn, t0, y_nv_), "CVodeInit");
    check(CVodeSetUserData(mem_, this), "CVodeSetUserData");
    check(CVodeSVtolerances(mem_, opt.rtol, atol_), "CVodeSVtolerances");
    ls_ = newton.make_linear_solver(ctx_);
    A_ = new_jacobian_image(ctx_, dyn->size());
    check(CVodeSetLinearSolver(mem_, ls_, A_), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem_, record_jacobian), "CVodeSetJacFn");
    if (opt.pcg) {
      check(CVodeSetLinearSolutionScaling(mem_, SUNFALSE), "CVodeSetLinearSolutionScaling");
      void* mem = mem_;
      newton.use_pcg(
          [mem] {
            double g = 0.0;
            CVodeGetCurrentGamma(mem, &g);
            return g;
          },
          opt.pcg_tol, 100);
    }
    if (opt.setup_delta_gamma > 0) check(CVodeSetDeltaGammaMaxLSetup(mem_, opt.setup_delta_gamma), "CVodeSetDeltaGammaMaxLSetup");
    if (opt.setup_frequency > 0) check(CVodeSetLSetupFrequency(mem_, opt.setup_frequency), "CVodeSetLSetupFrequency");
    check(CVodeSetMaxOrd(mem_, opt.max_order), "CVodeSetMaxOrd");
    check(CVodeSetStabLimDet(mem_, opt.stability_limit_detection ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet");
    check(CVodeSetMaxNumSteps(mem_, -1), "CVodeSetMaxNumSteps");
    if (opt.max_step > 0) check(CVodeSetMaxStep(mem_, opt.max_step), "CVodeSetMaxStep");
    check(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
    initialised_ = true;
  } else {
    total_ += segment_stats();
    ++total_.restarts;
    check(CVodeReInit(mem_, t0, y_nv_), "CVodeReInit");
  }
  check(CVodeSetInitStep(mem_, h0), "CVodeSetInitStep");
  t_stop_ = t_stop;
  target_ = 0.0;
  if (t_stop > t0) check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
  nroots_ = 0;
  if (opt.roots && dyn->options().events && !dyn->pairs().empty()) {
    nroots_ = static_cast<int>(dyn->pairs().size());
    check(CVodeRootInit(mem_, nroots_, root_fn), "CVodeRootInit");
    auto dirs = dyn->root_directions();
    check(CVodeSetRootDirection(mem_, dirs.data()), "CVodeSetRootDirection");
  } else {
    check(CVodeRootInit(mem_, 0, nullptr), "CVodeRootInit");
  }
  t_ = t0;
  y_ = y0;
}

StiffIntegrator::Outcome CvodeBdf::step() {
  double tret = t_;
  callback_error.clear();
  newton.error.clear();
  // In one-step mode tout only bounds CVODE's estimate of a first step: |h0| <= |tout - t| / 10.
  const double tout = t_stop_ > t_ ? t_stop_ : t_ + 1e3 * std::max(1.0, std::abs(t_));
  const int flag = CVode(mem_, tout, y_nv_, &tret, CV_ONE_STEP);
  if (flag < 0) {
    double h = 0.0;
    CVodeGetCurrentStep(mem_, &h);
    std::string why = !callback_error.empty() ? callback_error : !newton.error.empty() ? newton.error : last_error;
    throw ConvergenceError(
        fmt::format("the CVODE integration failed at t = {:.6e} tau0 with step size {:.3e} (flag {}): {}. Try a looser "
                    "rtol, a larger atol_scale, or the Verlet integrator to check the scene",
                    tret, h, flag, why));
  }
  t_ = tret;
  y_ = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y_nv_), y_.size());
  if (flag == CV_ROOT_RETURN) return Outcome::kRoot;
  if (flag == CV_TSTOP_RETURN) {
    if (target_ == 0.0) return Outcome::kStop;
    // A target, not the stop time: re-arm the stop time (it stays set once reached).
    target_ = 0.0;
    check(CVodeSetStopTime(mem_, t_stop_ > t_ ? t_stop_ : t_ + 1e30 * std::max(1.0, std::abs(t_))), "CVodeSetStopTime");
    return Outcome::kStep;
  }
  return Outcome::kStep;
}

void CvodeBdf::interpolate(double t, Eigen::VectorXd& out) const {
  const int flag = CVodeGetDky(mem_, t, 0, dky_);
  if (flag < 0) throw std::runtime_error(fmt::format("CVodeGetDky at t = {:.6e} failed: {}", t, last_error));
  out = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(dky_), y_.size());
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

int CvodeBdf::last_order() const {
  int q = 0;
  CVodeGetLastOrder(mem_, &q);
  return q;
}

CvodeStats CvodeBdf::stats() const {
  CvodeStats s = total_;
  s += segment_stats();
  s.continuations = continued_;
  s.factorisations = newton.factorisations();
  s.analyses = newton.analyses();
  s.setup_seconds = newton.setup_seconds();
  s.solve_seconds = newton.solve_seconds();
  s.nonzeros = newton.nonzeros();
  return s;
}

double CvodeBdf::internal_time() const {
  double t = 0.0;
  CVodeGetCurrentTime(mem_, &t);
  return t;
}

void CvodeBdf::error_weights(Eigen::VectorXd& w) const {
  check(CVodeGetErrWeights(mem_, dky_), "CVodeGetErrWeights");
  w = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(dky_), y_.size());
}

void CvodeBdf::continue_after_roots() {
  if (nroots_ == 0) return;
  if (static_cast<std::size_t>(nroots_) != dyn->pairs().size())
    throw std::logic_error("continue_after_roots: the pairs changed; restart instead");
  auto dirs = dyn->root_directions();
  check(CVodeSetRootDirection(mem_, dirs.data()), "CVodeSetRootDirection");
  ++continued_;
}

void CvodeBdf::set_target(double t) {
  if (t_stop_ > 0.0 && t >= t_stop_) return;
  target_ = t;
  check(CVodeSetStopTime(mem_, t), "CVodeSetStopTime");
}

double CvodeBdf::next_step() const {
  double h = 0.0;
  CVodeGetCurrentStep(mem_, &h);
  return h;
}

}  // namespace

std::unique_ptr<StiffIntegrator> make_bdf(Dynamics& dyn, const StiffOptions& opt) {
  return std::make_unique<CvodeBdf>(dyn, opt);
}

}  // namespace jamrheo::integrate::detail
