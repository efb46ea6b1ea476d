#include "jamrheo/minimize/fire.hpp"

#include <algorithm>
#include <cmath>

#include "jamrheo/physics/hessian.hpp"

namespace jamrheo::minimize {

FireResult fire_minimize(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law, const Target& target,
                         const FireOptions& opt) {
  const std::vector<bool> none_fixed(s.size(), false);
  const auto dofs = physics::DofMap::make(none_fixed, target.box_volume, target.box_shear);
  const double box_scale = opt.box_scale * std::sqrt(static_cast<double>(s.size()));
  const double dt_max = opt.dt_max_factor * opt.dt_start, dt_min = opt.dt_min_factor * opt.dt_start;

  Eigen::VectorXd v = Eigen::VectorXd::Zero(dofs.size), F(dofs.size), step(dofs.size);
  auto evaluate = [&](Residual& res) {
    nl.update(s);
    const auto d = physics::enthalpy_derivatives(s, nl.list(), law, dofs, target.pressure, false);
    F = -d.gradient;
    const double area = s.box.area();
    res = Residual{};
    double max_f2 = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto f = dofs.first[i];
      max_f2 = std::max(max_f2, F[f] * F[f] + F[f + 1] * F[f + 1]);
    }
    res.max_force = std::sqrt(max_f2);
    if (dofs.eps >= 0) {
      res.pressure = target.pressure - d.gradient[dofs.eps] / (2.0 * area);
      res.pressure_error = std::abs(res.pressure - target.pressure) / target.pressure;
      F[dofs.eps] /= box_scale;
    }
    if (dofs.shear >= 0) {
      res.sigma_xy = d.gradient[dofs.shear] / area;
      F[dofs.shear] /= box_scale;
    }
  };
  auto done = [&](const Residual& r) {
    return r.max_force < opt.force_tol && (!target.box_volume || r.pressure_error < opt.pressure_tol) &&
           (!target.box_shear || std::abs(r.sigma_xy) < opt.shear_tol * target.pressure);
  };
  auto move = [&](double dt, const Eigen::VectorXd& vel) {
    step = dt * vel;
    if (dofs.eps >= 0) step[dofs.eps] /= box_scale;
    if (dofs.shear >= 0) step[dofs.shear] /= box_scale;
    physics::apply_step(s, dofs, step);
  };

  FireResult out;
  evaluate(out.residual);
  double dt = opt.dt_start, alpha = opt.alpha_start;
  int n_pos = 0;
  for (std::size_t it = 0; it < opt.max_iterations; ++it) {
    if (done(out.residual)) {
      out.converged = true;
      out.iterations = it;
      return out;
    }
    const double P = F.dot(v);
    if (P > 0.0) {
      if (++n_pos > opt.n_delay) {
        dt = std::min(dt * opt.f_inc, dt_max);
        alpha *= opt.f_alpha;
      }
    } else {
      n_pos = 0;
      if (it >= static_cast<std::size_t>(opt.n_delay)) {  // FIRE 2.0 initial delay
        dt = std::max(dt * opt.f_dec, dt_min);
        alpha = opt.alpha_start;
      }
      move(-0.5 * dt, v);  // FIRE 2.0 correction: step back half a step
      v.setZero();
    }
    // Semi-implicit Euler with the FIRE mixing of the velocity towards the force.
    v += dt * F;
    const double fn = F.norm();
    if (fn > 0.0) v = (1.0 - alpha) * v + alpha * v.norm() / fn * F;
    move(dt, v);
    evaluate(out.residual);
    out.iterations = it + 1;
  }
  out.converged = done(out.residual);
  return out;
}

}  // namespace jamrheo::minimize
