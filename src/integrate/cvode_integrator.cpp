#include "jamrheo/integrate/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>

#include "jamrheo/core/error.hpp"

namespace jamrheo::integrate {

namespace {

// CVODE's matrix-based linear-solver interface stores "J", copies it, and forms A = I - gamma J
// with SUNMatScaleAddI. The Jacobian is never formed: this matrix records the state y at which
// J was evaluated and the coefficients of A = s J + d I, and the linear solver builds the reduced
// matrix K(gamma) from them. CVODE's own heuristics (when to re-evaluate J, when to refactor,
// the solution scaling after a change of gamma) then apply unchanged.
struct JacobianImage {
  Eigen::VectorXd y;
  double t = 0.0;
  double s = 1.0, d = 0.0;
};
JacobianImage* image(SUNMatrix A) { return static_cast<JacobianImage*>(A->content); }
SUNMatrix new_image_matrix(SUNContext ctx, Index n);
SUNMatrix_ID mat_id(SUNMatrix) { return SUNMATRIX_CUSTOM; }
SUNMatrix mat_clone(SUNMatrix A) { return new_image_matrix(A->sunctx, image(A)->y.size()); }
void mat_destroy(SUNMatrix A) {
  delete image(A);
  A->content = nullptr;
  SUNMatFreeEmpty(A);
}
int mat_zero(SUNMatrix A) {
  image(A)->s = 0.0;
  image(A)->d = 0.0;
  return 0;
}
int mat_copy(SUNMatrix A, SUNMatrix B) {
  *image(B) = *image(A);
  return 0;
}
int mat_scaleaddi(double c, SUNMatrix A) {
  image(A)->s *= c;
  image(A)->d = c * image(A)->d + 1.0;
  return 0;
}
SUNMatrix new_image_matrix(SUNContext ctx, Index n) {
  SUNMatrix A = SUNMatNewEmpty(ctx);
  A->content = new JacobianImage{Eigen::VectorXd::Zero(n)};
  A->ops->getid = mat_id;
  A->ops->clone = mat_clone;
  A->ops->destroy = mat_destroy;
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scaleaddi;
  return A;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

struct CvodeIntegrator::Impl {
  Dynamics* dyn = nullptr;
  CvodeOptions opt;
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector atol = nullptr;
  N_Vector dky = nullptr;  ///< scratch of interpolate
  SUNLinearSolver ls = nullptr;
  SUNMatrix A = nullptr;
  bool initialised = false;
  int nroots = 0;
  std::string last_error;      ///< CVODE's last message
  std::string callback_error;  ///< an exception caught inside a callback
  CvodeStats total;            ///< counters of finished segments (CVodeReInit resets CVODE's)

  // The reduced Newton system, factorised at each setup.
  Eigen::SparseMatrix<double> K, H;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  std::uint64_t pattern = ~std::uint64_t{0};
  double gamma_setup = 0.0;
  Eigen::VectorXd rhs_reduced, x_reduced;
  long factorisations = 0, analyses = 0;
  double setup_seconds = 0.0, solve_seconds = 0.0;

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (ls) SUNLinSolFreeEmpty(ls);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (atol) N_VDestroy(atol);
    if (dky) N_VDestroy(dky);
    if (ctx) SUNContext_Free(&ctx);
  }

  void check(int flag, const char* what) const {
    if (flag < 0) throw std::runtime_error(fmt::format("CVODE: {} failed (flag {}): {}", what, flag, last_error));
  }

  // Setup of the Newton matrix A = I - gamma J, J evaluated at the state recorded in A.
  int setup(SUNMatrix Am) {
    const auto t0 = std::chrono::steady_clock::now();
    const JacobianImage& J = *image(Am);
    if (J.d != 1.0) {
      callback_error = "linear solver setup: the matrix is not of the form I - gamma J";
      return -1;
    }
    const double c = -J.s;
    try {
      dyn->set_time(J.t);
      dyn->newton_blocks(J.y.data(), c, K, H);
      if (dyn->pattern_version() != pattern) {
        ldlt.analyzePattern(K);
        pattern = dyn->pattern_version();
        ++analyses;
      }
      ldlt.factorize(K);
      ++factorisations;
    } catch (const std::exception& e) {
      callback_error = e.what();
      return -1;
    }
    gamma_setup = c;
    setup_seconds += seconds_since(t0);
    // A failed factorisation is recoverable: CVODE retries with a smaller step.
    return ldlt.info() == Eigen::Success ? 0 : 1;
  }

  // Solve (I - c J) x = b through K: x_v from K x_v = M b_v - c H b_u (spins: I b_w), then
  // x_u = b_u + c x_v, with c the gamma of the last setup (CVODE corrects for a change of gamma).
  int solve(N_Vector x, N_Vector b) {
    const auto t0 = std::chrono::steady_clock::now();
    const Index n2 = static_cast<Index>(2 * dyn->particles());
    const Index m = dyn->reduced_size();
    const double* bb = N_VGetArrayPointer(b);
    double* xx = N_VGetArrayPointer(x);
    const Eigen::Map<const Eigen::VectorXd> bu(bb, n2);
    rhs_reduced.resize(m);
    for (Index k = 0; k < m; ++k) rhs_reduced[k] = dyn->reduced_mass(k) * bb[n2 + k];
    const double c = gamma_setup;
    rhs_reduced.head(n2) -= c * (H * bu);
    x_reduced = ldlt.solve(rhs_reduced);
    if (ldlt.info() != Eigen::Success) return 1;
    for (Index k = 0; k < n2; ++k) xx[k] = bb[k] + c * x_reduced[k];
    for (Index k = 0; k < m; ++k) xx[n2 + k] = x_reduced[k];
    solve_seconds += seconds_since(t0);
    return 0;
  }

  CvodeStats segment_stats() const {
    CvodeStats s;
    if (!initialised) return s;
    CVodeGetNumSteps(mem, &s.steps);
    CVodeGetNumRhsEvals(mem, &s.rhs_evals);
    CVodeGetNumLinSolvSetups(mem, &s.linear_setups);
    CVodeGetNumNonlinSolvIters(mem, &s.nonlinear_iterations);
    CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures);
    CVodeGetNumErrTestFails(mem, &s.error_test_failures);
    if (opt.stability_limit_detection) CVodeGetNumStabLimOrderReds(mem, &s.order_reductions);
    if (nroots > 0) CVodeGetNumGEvals(mem, &s.root_evals);
    return s;
  }
};

namespace {

CvodeIntegrator::Impl* impl_of(void* p) { return static_cast<CvodeIntegrator::Impl*>(p); }

// dy/dt = f(t, y) of Dynamics::rhs (t enters through the reference strain in start-up).
int rhs_fn(double t, N_Vector y, N_Vector ydot, void* user) {
  auto* im = impl_of(user);
  try {
    im->dyn->set_time(t);
    im->dyn->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (const std::exception& e) {
    im->callback_error = e.what();
    return -1;
  }
  return 0;
}

// g_k(y) = delta_k, the overlap of candidate pair k.
int root_fn(double t, N_Vector y, double* g, void* user) {
  auto* im = impl_of(user);
  im->dyn->set_time(t);
  im->dyn->overlaps(N_VGetArrayPointer(y), g);
  return 0;
}

void err_fn(int, const char* module, const char* function, char* msg, void* user) {
  impl_of(user)->last_error = fmt::format("{} ({}): {}", function, module, msg);
}

// The Jacobian callback only records the state: K is assembled at setup.
int jac_fn(double t, N_Vector y, N_Vector, SUNMatrix J, void*, N_Vector, N_Vector, N_Vector) {
  auto* im = image(J);
  im->y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(y), im->y.size());
  im->t = t;
  im->s = 1.0;
  im->d = 0.0;
  return 0;
}

SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID ls_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int ls_initialize(SUNLinearSolver) { return 0; }
int ls_setup(SUNLinearSolver s, SUNMatrix A) { return impl_of(s->content)->setup(A); }
int ls_solve(SUNLinearSolver s, SUNMatrix, N_Vector x, N_Vector b, double) { return impl_of(s->content)->solve(x, b); }

}  // namespace

CvodeIntegrator::CvodeIntegrator(Dynamics& dyn, const CvodeOptions& opt) : impl_(std::make_unique<Impl>()) {
  auto& im = *impl_;
  im.dyn = &dyn;
  im.opt = opt;
  if (SUNContext_Create(nullptr, &im.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  const auto n = static_cast<sunindextype>(dyn.size());
  im.y = N_VNew_Serial(n, im.ctx);
  im.atol = N_VNew_Serial(n, im.ctx);
  im.dky = N_VNew_Serial(n, im.ctx);
  if (im.opt.atol.size() != dyn.size()) throw std::logic_error("CvodeOptions::atol has the wrong size");
  for (Index k = 0; k < dyn.size(); ++k) NV_Ith_S(im.atol, k) = im.opt.atol[k];
  y_ = Eigen::VectorXd::Zero(dyn.size());
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::start(double t0, const Eigen::VectorXd& y0, double h0, double t_stop) {
  auto& im = *impl_;
  for (Index k = 0; k < y0.size(); ++k) NV_Ith_S(im.y, k) = y0[k];
  if (!im.initialised) {
    im.mem = CVodeCreate(CV_BDF, im.ctx);
    if (!im.mem) throw std::runtime_error("CVodeCreate failed");
    im.check(CVodeSetErrHandlerFn(im.mem, err_fn, &im), "CVodeSetErrHandlerFn");
    im.check(CVodeInit(im.mem, rhs_fn, t0, im.y), "CVodeInit");
    im.check(CVodeSetUserData(im.mem, &im), "CVodeSetUserData");
    im.check(CVodeSVtolerances(im.mem, im.opt.rtol, im.atol), "CVodeSVtolerances");
    im.ls = SUNLinSolNewEmpty(im.ctx);
    im.ls->content = &im;
    im.ls->ops->gettype = ls_type;
    im.ls->ops->getid = ls_id;
    im.ls->ops->initialize = ls_initialize;
    im.ls->ops->setup = ls_setup;
    im.ls->ops->solve = ls_solve;
    im.A = new_image_matrix(im.ctx, im.dyn->size());
    im.check(CVodeSetLinearSolver(im.mem, im.ls, im.A), "CVodeSetLinearSolver");
    im.check(CVodeSetJacFn(im.mem, jac_fn), "CVodeSetJacFn");
    im.check(CVodeSetMaxOrd(im.mem, im.opt.max_order), "CVodeSetMaxOrd");
    im.check(CVodeSetStabLimDet(im.mem, im.opt.stability_limit_detection ? SUNTRUE : SUNFALSE), "CVodeSetStabLimDet");
    im.check(CVodeSetMaxNumSteps(im.mem, -1), "CVodeSetMaxNumSteps");
    if (im.opt.max_step > 0) im.check(CVodeSetMaxStep(im.mem, im.opt.max_step), "CVodeSetMaxStep");
    im.check(CVodeSetNoInactiveRootWarn(im.mem), "CVodeSetNoInactiveRootWarn");
    im.initialised = true;
  } else {
    im.total += im.segment_stats();
    ++im.total.restarts;
    im.check(CVodeReInit(im.mem, t0, im.y), "CVodeReInit");
  }
  im.check(CVodeSetInitStep(im.mem, h0), "CVodeSetInitStep");
  t_stop_ = t_stop;
  if (t_stop > t0) im.check(CVodeSetStopTime(im.mem, t_stop), "CVodeSetStopTime");
  im.nroots = 0;
  if (im.opt.roots && im.dyn->options().events && !im.dyn->pairs().empty()) {
    im.nroots = static_cast<int>(im.dyn->pairs().size());
    im.check(CVodeRootInit(im.mem, im.nroots, root_fn), "CVodeRootInit");
    auto dirs = im.dyn->root_directions();
    im.check(CVodeSetRootDirection(im.mem, dirs.data()), "CVodeSetRootDirection");
  } else {
    im.check(CVodeRootInit(im.mem, 0, nullptr), "CVodeRootInit");
  }
  // Force a fresh symbolic analysis when the pattern changed during the restart.
  t_ = t0;
  y_ = y0;
}

CvodeIntegrator::Outcome CvodeIntegrator::step() {
  auto& im = *impl_;
  double tret = t_;
  im.callback_error.clear();
  // In one-step mode tout only bounds CVODE's estimate of a first step: |h0| <= |tout - t| / 10.
  const double tout = t_stop_ > t_ ? t_stop_ : t_ + 1e3 * std::max(1.0, std::abs(t_));
  const int flag = CVode(im.mem, tout, im.y, &tret, CV_ONE_STEP);
  if (flag < 0) {
    double h = 0.0;
    CVodeGetCurrentStep(im.mem, &h);
    std::string why = im.callback_error.empty() ? im.last_error : im.callback_error;
    throw ConvergenceError(
        fmt::format("the CVODE integration failed at t = {:.6e} tau0 with step size {:.3e} (flag {}): {}. Try a looser "
                    "rtol, a larger atol_scale, or the Verlet integrator to check the scene",
                    tret, h, flag, why));
  }
  t_ = tret;
  const double* p = N_VGetArrayPointer(im.y);
  y_ = Eigen::Map<const Eigen::VectorXd>(p, y_.size());
  if (flag == CV_ROOT_RETURN) return Outcome::kRoot;
  if (flag == CV_TSTOP_RETURN) return Outcome::kStop;
  return Outcome::kStep;
}

void CvodeIntegrator::interpolate(double t, Eigen::VectorXd& out) const {
  auto& im = *impl_;
  const int flag = CVodeGetDky(im.mem, t, 0, im.dky);
  if (flag < 0) throw std::runtime_error(fmt::format("CVodeGetDky at t = {:.6e} failed: {}", t, im.last_error));
  out = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(im.dky), y_.size());
}

std::vector<int> CvodeIntegrator::roots_found() const {
  std::vector<int> r(static_cast<std::size_t>(impl_->nroots), 0);
  if (impl_->nroots > 0) CVodeGetRootInfo(impl_->mem, r.data());
  return r;
}

double CvodeIntegrator::last_step() const {
  double h = 0.0;
  CVodeGetLastStep(impl_->mem, &h);
  return h;
}

int CvodeIntegrator::last_order() const {
  int q = 0;
  CVodeGetLastOrder(impl_->mem, &q);
  return q;
}

CvodeStats CvodeIntegrator::stats() const {
  const auto& im = *impl_;
  CvodeStats s = im.total;
  s += im.segment_stats();
  s.factorisations = im.factorisations;
  s.analyses = im.analyses;
  s.setup_seconds = im.setup_seconds;
  s.solve_seconds = im.solve_seconds;
  s.nonzeros = im.ldlt.rows() > 0 ? static_cast<long>(im.ldlt.matrixL().nestedExpression().nonZeros()) : 0;
  return s;
}

}  // namespace jamrheo::integrate
