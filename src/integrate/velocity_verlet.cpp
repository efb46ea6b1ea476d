#include "jamrheo/integrate/velocity_verlet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jamrheo::integrate {

VelocityVerlet::VelocityVerlet(Dynamics& dyn, double dt) : dyn_(&dyn), dt_(dt) {}

void VelocityVerlet::start(double t0, const Eigen::VectorXd& y0, double /*h0*/, double /*t_stop*/) {
  t_ = t0;
  y_ = y0;
  f_.resize(y_.size());
  dyn_->rhs(t0, y_.data(), f_.data());
  ++rhs_evals_;
}

// u += h v + h^2/2 a;  v += h/2 a;  a' = a(u, v);  v += h/2 a'  (spins like velocities).
void VelocityVerlet::step(double h) {
  const Index n2 = static_cast<Index>(2 * dyn_->particles());
  const Index nv = y_.size() - n2;  // velocities and spins
  y_.head(n2) += h * y_.segment(n2, n2) + (0.5 * h * h) * f_.segment(n2, n2);
  y_.tail(nv) += (0.5 * h) * f_.tail(nv);
  dyn_->rhs(t_ + h, y_.data(), f_.data());
  ++rhs_evals_;
  y_.tail(nv) += (0.5 * h) * f_.tail(nv);
  t_ += h;
  ++steps_;
  if (dyn_->pairs_stale(t_, y_.data())) {
    dyn_->rebuild(t_, y_.data());
    dyn_->rhs(t_, y_.data(), f_.data());
    ++rhs_evals_;
  }
}

Integrator::Outcome VelocityVerlet::advance_to(double t_target) {
  const double target = std::min(t_target, t_ + static_cast<double>(kStepsPerAdvance) * dt_);
  while (t_ < target) {
    const double remaining = target - t_;
    if (remaining <= dt_ * (1.0 + 1e-12)) {
      step(remaining);
      t_ = target;
    } else {
      step(dt_);
    }
  }
  return t_ >= t_target ? Outcome::kReached : Outcome::kStep;
}

void VelocityVerlet::interpolate(double t, Eigen::VectorXd& out) const {
  if (t != t_)
    throw std::logic_error(fmt::format("Verlet has no dense output: asked for t = {:.17g} at t = {:.17g}", t, t_));
  out = y_;
}

SolverStats VelocityVerlet::stats() const {
  SolverStats s;
  s.steps = steps_;
  s.rhs_evals = rhs_evals_;
  return s;
}

}  // namespace jamrheo::integrate
