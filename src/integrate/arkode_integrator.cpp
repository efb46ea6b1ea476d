// StiffMethod::kEsdirk: ARKODE's ARKStep with an implicit table only (ESDIRK, L-stable, stiffly
// accurate). A one-step method has no history: a restart at a contact event (ARKStepReset) keeps
// the step size the controller proposed and loses nothing else.
#include <arkode/arkode.h>
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_ls.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "jamrheo/core/error.hpp"
#include "reduced_newton.hpp"
#include "stiff_backends.hpp"

namespace jamrheo::integrate::detail {
namespace {

ARKODE_DIRKTableID table_of_order(int q) {
  switch (q) {
    case 3: return ARKODE_ARK324L2SA_DIRK_4_2_3;
    case 4: return ARKODE_ARK436L2SA_DIRK_6_3_4;
    case 5: return ARKODE_ARK548L2SAb_DIRK_8_4_5;
    default:
      throw InputError(fmt::format("the ESDIRK order is {}: allowed are 3, 4 and 5 (max_order)", q));
  }
}

class ArkodeEsdirk final : public StiffIntegrator {
 public:
  ArkodeEsdirk(Dynamics& dyn, const StiffOptions& opt);
  ~ArkodeEsdirk() override;
  void start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) override;
  Outcome step() override;
  void interpolate(double t, Eigen::VectorXd& out) const override;
  std::vector<int> roots_found() const override;
  double last_step() const override;
  int last_order() const override { return opt.max_order; }
  CvodeStats stats() const override;
  double internal_time() const override;
  void error_weights(Eigen::VectorXd& w) const override;
  void continue_after_roots() override;
  void set_target(double t) override;
  double next_step() const override;

  Dynamics* dyn;
  StiffOptions opt;
  ReducedNewton newton;
  std::string last_error;
  std::string callback_error;

 private:
  void check(int flag, const char* what) const {
    if (flag < 0) throw std::runtime_error(fmt::format("ARKODE: {} failed (flag {}): {}", what, flag, last_error));
  }

  SUNContext ctx_ = nullptr;
  void* mem_ = nullptr;
  N_Vector y_nv_ = nullptr, atol_ = nullptr, dky_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNMatrix A_ = nullptr;
  int nroots_ = 0;
  long continued_ = 0;
  double target_ = 0.0;  ///< end of the next step, 0 if none
  long restarts_ = 0;
};

ArkodeEsdirk* self(void* p) { return static_cast<ArkodeEsdirk*>(p); }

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

int root_fn(double t, N_Vector y, double* g, void* user) {
  auto* s = self(user);
  s->dyn->set_time(t);
  s->dyn->overlaps(N_VGetArrayPointer(y), g);
  return 0;
}

void err_fn(int, const char* module, const char* function, char* msg, void* user) {
  self(user)->last_error = fmt::format("{} ({}): {}", function, module, msg);
}

ArkodeEsdirk::ArkodeEsdirk(Dynamics& d, const StiffOptions& o)
    : StiffIntegrator(StiffMethod::kEsdirk), dyn(&d), opt(o), newton(d) {
  (void)table_of_order(opt.max_order);
  if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
  const auto n = static_cast<sunindextype>(d.size());
  y_nv_ = N_VNew_Serial(n, ctx_);
  atol_ = N_VNew_Serial(n, ctx_);
  dky_ = N_VNew_Serial(n, ctx_);
  if (opt.atol.size() != d.size()) throw std::logic_error("StiffOptions::atol has the wrong size");
  for (Index k = 0; k < d.size(); ++k) NV_Ith_S(atol_, k) = opt.atol[k];
  y_ = Eigen::VectorXd::Zero(d.size());
}

ArkodeEsdirk::~ArkodeEsdirk() {
  if (mem_) ARKStepFree(&mem_);
  if (ls_) SUNLinSolFreeEmpty(ls_);
  if (A_) SUNMatDestroy(A_);
  if (y_nv_) N_VDestroy(y_nv_);
  if (atol_) N_VDestroy(atol_);
  if (dky_) N_VDestroy(dky_);
  if (ctx_) SUNContext_Free(&ctx_);
}

void ArkodeEsdirk::start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) {
  for (Index k = 0; k < y0.size(); ++k) NV_Ith_S(y_nv_, k) = y0[k];
  if (!mem_) {
    mem_ = ARKStepCreate(nullptr, rhs_fn, t0, y_nv_, ctx_);
    if (!mem_) throw std::runtime_error("ARKStepCreate failed");
    check(ARKStepSetErrHandlerFn(mem_, err_fn, this), "ARKStepSetErrHandlerFn");
    // The best of the settings measured: the maximum-order predictor, up to six Newton iterations.
    check(ARKStepSetPredictorMethod(mem_, 1), "ARKStepSetPredictorMethod");
    check(ARKStepSetMaxNonlinIters(mem_, 6), "ARKStepSetMaxNonlinIters");
    check(ARKStepSetUserData(mem_, this), "ARKStepSetUserData");
    check(ARKStepSVtolerances(mem_, opt.rtol, atol_), "ARKStepSVtolerances");
    check(ARKStepSetTableNum(mem_, table_of_order(opt.max_order), ARKODE_ERK_NONE), "ARKStepSetTableNum");
    ls_ = newton.make_linear_solver(ctx_);
    A_ = new_jacobian_image(ctx_, dyn->size());
    check(ARKStepSetLinearSolver(mem_, ls_, A_), "ARKStepSetLinearSolver");
    check(ARKStepSetJacFn(mem_, record_jacobian), "ARKStepSetJacFn");
    if (opt.pcg) {
      check(ARKStepSetLinearSolutionScaling(mem_, SUNFALSE), "ARKStepSetLinearSolutionScaling");
      void* mem = mem_;
      newton.use_pcg(
          [mem] {
            double g = 0.0;
            ARKStepGetCurrentGamma(mem, &g);
            return g;
          },
          opt.pcg_tol, 100);
    }
    if (opt.setup_delta_gamma > 0) check(ARKStepSetDeltaGammaMax(mem_, opt.setup_delta_gamma), "ARKStepSetDeltaGammaMax");
    if (opt.setup_frequency > 0) check(ARKStepSetLSetupFrequency(mem_, static_cast<int>(opt.setup_frequency)), "ARKStepSetLSetupFrequency");
    check(ARKStepSetMaxNumSteps(mem_, -1), "ARKStepSetMaxNumSteps");
    if (opt.max_step > 0) check(ARKStepSetMaxStep(mem_, opt.max_step), "ARKStepSetMaxStep");
    check(ARKStepSetInitStep(mem_, h0), "ARKStepSetInitStep");
  } else {
    // Keeps the step size ARKODE proposed, its counters and its error history.
    ++restarts_;
    check(ARKStepReset(mem_, t0, y_nv_), "ARKStepReset");
  }
  t_stop_ = t_stop;
  target_ = 0.0;
  if (t_stop > t0) check(ARKStepSetStopTime(mem_, t_stop), "ARKStepSetStopTime");
  nroots_ = 0;
  if (opt.roots && dyn->options().events && !dyn->pairs().empty()) {
    nroots_ = static_cast<int>(dyn->pairs().size());
    check(ARKStepRootInit(mem_, nroots_, root_fn), "ARKStepRootInit");
    auto dirs = dyn->root_directions();
    check(ARKStepSetRootDirection(mem_, dirs.data()), "ARKStepSetRootDirection");
    check(ARKStepSetNoInactiveRootWarn(mem_), "ARKStepSetNoInactiveRootWarn");
  } else {
    check(ARKStepRootInit(mem_, 0, nullptr), "ARKStepRootInit");
  }
  t_ = t0;
  y_ = y0;
}

StiffIntegrator::Outcome ArkodeEsdirk::step() {
  double tret = t_;
  callback_error.clear();
  newton.error.clear();
  const double tout = t_stop_ > t_ ? t_stop_ : t_ + 1e3 * std::max(1.0, std::abs(t_));
  const int flag = ARKStepEvolve(mem_, tout, y_nv_, &tret, ARK_ONE_STEP);
  if (flag < 0) {
    double h = 0.0;
    ARKStepGetCurrentStep(mem_, &h);
    std::string why = !callback_error.empty() ? callback_error : !newton.error.empty() ? newton.error : last_error;
    throw ConvergenceError(
        fmt::format("the ESDIRK integration failed at t = {:.6e} tau0 with step size {:.3e} (flag {}): {}. Try a "
                    "looser rtol, a larger atol_scale, or the Verlet integrator to check the scene",
                    tret, h, flag, why));
  }
  t_ = tret;
  y_ = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y_nv_), y_.size());
  if (flag == ARK_ROOT_RETURN) return Outcome::kRoot;
  if (flag == ARK_TSTOP_RETURN) {
    if (target_ == 0.0) return Outcome::kStop;
    // A target, not the stop time: re-arm the stop time (it stays set once reached).
    target_ = 0.0;
    check(ARKStepSetStopTime(mem_, t_stop_ > t_ ? t_stop_ : t_ + 1e30 * std::max(1.0, std::abs(t_))), "ARKStepSetStopTime");
    return Outcome::kStep;
  }
  return Outcome::kStep;
}

void ArkodeEsdirk::interpolate(double t, Eigen::VectorXd& out) const {
  const int flag = ARKStepGetDky(mem_, t, 0, dky_);
  if (flag < 0) throw std::runtime_error(fmt::format("ARKStepGetDky at t = {:.6e} failed: {}", t, last_error));
  out = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(dky_), y_.size());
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

CvodeStats ArkodeEsdirk::stats() const {
  CvodeStats s;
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
  s.continuations = continued_;
  s.factorisations = newton.factorisations();
  s.analyses = newton.analyses();
  s.setup_seconds = newton.setup_seconds();
  s.solve_seconds = newton.solve_seconds();
  s.nonzeros = newton.nonzeros();
  return s;
}

double ArkodeEsdirk::internal_time() const {
  double t = 0.0;
  ARKStepGetCurrentTime(mem_, &t);
  return t;
}

void ArkodeEsdirk::error_weights(Eigen::VectorXd& w) const {
  check(ARKStepGetErrWeights(mem_, dky_), "ARKStepGetErrWeights");
  w = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(dky_), y_.size());
}

void ArkodeEsdirk::continue_after_roots() {
  if (nroots_ == 0) return;
  if (static_cast<std::size_t>(nroots_) != dyn->pairs().size())
    throw std::logic_error("continue_after_roots: the pairs changed; restart instead");
  auto dirs = dyn->root_directions();
  check(ARKStepSetRootDirection(mem_, dirs.data()), "ARKStepSetRootDirection");
  ++continued_;
}

void ArkodeEsdirk::set_target(double t) {
  if (t_stop_ > 0.0 && t >= t_stop_) return;
  target_ = t;
  check(ARKStepSetStopTime(mem_, t), "ARKStepSetStopTime");
}

double ArkodeEsdirk::next_step() const {
  double h = 0.0;
  ARKStepGetCurrentStep(mem_, &h);
  return h;
}

}  // namespace

std::unique_ptr<StiffIntegrator> make_esdirk(Dynamics& dyn, const StiffOptions& opt) {
  return std::make_unique<ArkodeEsdirk>(dyn, opt);
}

}  // namespace jamrheo::integrate::detail
