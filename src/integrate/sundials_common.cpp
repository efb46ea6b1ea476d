#include "sundials_common.hpp"

#include <fmt/format.h>

namespace jamrheo::integrate::detail {

SundialsCommon::SundialsCommon(Dynamics& d, const StiffOptions& o)
    : dyn(&d), opt(o), deviation(d.has_equilibrium()), newton(d, o.linear_solver) {
  if (opt.atol.size() != d.size()) throw std::logic_error("StiffOptions::atol has the wrong size");
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  const auto n = static_cast<sunindextype>(d.size());
  y = N_VNew_Serial(n, ctx);
  atol = N_VNew_Serial(n, ctx);
  dky = N_VNew_Serial(n, ctx);
  for (Index k = 0; k < d.size(); ++k) NV_Ith_S(atol, k) = opt.atol[k];
  ls = newton.make_linear_solver(ctx);
  A = new_jacobian_image(ctx, d.size());
}

SundialsCommon::~SundialsCommon() {
  if (ls) SUNLinSolFreeEmpty(ls);
  if (A) SUNMatDestroy(A);
  if (y) N_VDestroy(y);
  if (atol) N_VDestroy(atol);
  if (dky) N_VDestroy(dky);
  if (ctx) SUNContext_Free(&ctx);
}

void SundialsCommon::load(double t0, const Eigen::VectorXd& y0) {
  Eigen::Map<Eigen::VectorXd> v(N_VGetArrayPointer(y), y0.size());
  if (deviation) {
    dyn->equilibrium(t0, v.data());
    v = y0 - v;
  } else {
    v = y0;
  }
}

void SundialsCommon::solution(double t, N_Vector v, Eigen::VectorXd& out) const {
  const Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(v), dyn->size());
  out.resize(x.size());
  if (deviation) {
    dyn->equilibrium(t, out.data());
    out += x;
  } else {
    out = x;
  }
}

int SundialsCommon::root_count() const {
  return opt.roots && dyn->options().events ? static_cast<int>(dyn->contacts().size()) : 0;
}

void SundialsCommon::clear_errors() {
  callback_error.clear();
  newton.error.clear();
}

std::string SundialsCommon::why() const {
  return !callback_error.empty() ? callback_error : !newton.error.empty() ? newton.error : last_error;
}

void SundialsCommon::add_newton_stats(SolverStats& s) const {
  s.factorisations = newton.factorisations();
  s.analyses = newton.analyses();
  s.setup_seconds = newton.setup_seconds();
  s.solve_seconds = newton.solve_seconds();
  s.nonzeros = newton.nonzeros();
}

ConvergenceError SundialsCommon::failure(const char* method, double t, double h, int flag) const {
  return ConvergenceError(
      fmt::format("the {} integration failed at t = {:.6e} tau0 with step size {:.3e} (flag {}): {}. Try a looser "
                  "rtol, a larger atol_scale, or the Verlet integrator to check the scene",
                  method, t, h, flag, why()));
}

int rhs_callback(double t, N_Vector y, N_Vector ydot, void* user) {
  auto* c = static_cast<SundialsCommon*>(user);
  try {
    if (c->deviation)
      c->dyn->deviation_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    else
      c->dyn->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (const std::exception& e) {
    c->callback_error = e.what();
    return -1;
  }
  return 0;
}

int root_callback(double t, N_Vector y, double* g, void* user) {
  auto* c = static_cast<SundialsCommon*>(user);
  c->dyn->overlaps(t, N_VGetArrayPointer(y), g);
  return 0;
}

void error_callback(int, const char* module, const char* function, char* msg, void* user) {
  static_cast<SundialsCommon*>(user)->last_error = fmt::format("{} ({}): {}", function, module, msg);
}

}  // namespace jamrheo::integrate::detail
