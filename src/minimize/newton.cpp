#include "jamrheo/minimize/newton.hpp"

#include <fmt/format.h>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"

namespace jamrheo::minimize {
namespace {

struct Merit {
  Residual residual;
  double mean_force = 0.0;
  double value = 0.0;  ///< the largest residual, each relative to its own scale
};

Merit measure(const State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law, const Target& t) {
  nl.update(s);
  physics::ForceOptions elastic_only;
  elastic_only.kinetic_stress = false;  // the enthalpy being minimised has no kinetic term
  const auto f = physics::compute_forces(s, nl.list(), law, elastic_only);
  Merit m;
  m.mean_force = f.mean_contact_force;
  const Mat2 sigma = f.stress(s.box.area());
  m.residual.max_force = f.max_force;
  m.residual.pressure = physics::pressure(sigma);
  m.residual.sigma_xy = sigma(0, 1);
  const double scale_p = t.box_volume ? t.pressure : std::max(m.residual.pressure, 1e-300);
  m.value = f.max_force / std::max(m.mean_force, 1e-300);
  if (t.box_volume) {
    m.residual.pressure_error = std::abs(m.residual.pressure - t.pressure) / t.pressure;
    m.value = std::max(m.value, m.residual.pressure_error);
  }
  if (t.box_shear) m.value = std::max(m.value, std::abs(m.residual.sigma_xy) / scale_p);
  return m;
}

}  // namespace

bool same_pairs(const std::vector<neighbor::Pair>& a, const std::vector<neighbor::Pair>& b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(),
                    [](const neighbor::Pair& x, const neighbor::Pair& y) { return x.i == y.i && x.j == y.j; });
}

std::size_t free_rattlers(State& s, neighbor::VerletCache& nl, const std::vector<bool>& rattler, double margin) {
  std::size_t stuck = 0;
  // The neighbour pairs with a rattler in them, in the list's order, kept while the list is.
  std::vector<neighbor::Pair> theirs;
  std::size_t list_build = 0;
  std::vector<physics::Contact> overl;
  for (int sweep = 0; sweep < 100; ++sweep) {
    nl.update(s);
    if (sweep == 0 || nl.builds() != list_build) {
      list_build = nl.builds();
      theirs.clear();
      for (const auto& p : nl.list().pairs())
        if (rattler[static_cast<std::size_t>(p.i)] || rattler[static_cast<std::size_t>(p.j)]) theirs.push_back(p);
    }
    overl.clear();
    physics::for_each_contact(s, theirs, [&](const physics::Contact& c) { overl.push_back(c); });
    if (overl.empty()) return 0;
    std::vector<bool> seen(s.size(), false);
    stuck = 0;
    for (const auto& c : overl) {
      // Move the rattler (j when both are) straight away from the other disk, recomputing the
      // separation since an earlier move in this sweep may have changed it.
      const bool move_j = rattler[static_cast<std::size_t>(c.j)];
      const auto m = static_cast<std::size_t>(move_j ? c.j : c.i);
      const auto o = static_cast<std::size_t>(move_j ? c.i : c.j);
      const auto sep = s.box.separation(s.pos[o], s.pos[m]);  // from the other disk to the mover
      const double r = sep.dr.norm();
      const double gap_needed = c.radius_sum * (1.0 + margin) - r;
      if (gap_needed > 0.0 && r > 0.0) s.pos[m] += (gap_needed / r) * sep.dr;
      s.box.wrap(s.pos[m]);
      if (!seen[m]) {
        seen[m] = true;
        ++stuck;
      }
    }
  }
  return stuck;
}

NewtonResult newton_polish(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law,
                           const Target& target, const NewtonOptions& opt) {
  NewtonResult out;
  int forced_steps = 0;
  const State entry = opt.restore_on_failure ? s : State{};
  Merit cur = measure(s, nl, law, target);
  auto converged = [&](const Merit& m) {
    const bool force_ok = m.residual.max_force <= std::max(opt.force_tol_rel * m.mean_force, opt.force_tol_abs);
    const bool p_ok = !target.box_volume || m.residual.pressure_error <= opt.pressure_tol;
    const double pscale = target.box_volume ? target.pressure : m.residual.pressure;
    const bool s_ok = !target.box_shear || std::abs(m.residual.sigma_xy) <= opt.shear_tol * pscale;
    return force_ok && p_ok && s_ok;
  };
  std::vector<double> merits;  // after each accepted step
  for (int it = 0; it < opt.max_iterations; ++it) {
    out.iterations = it;
    nl.update(s);
    out.network = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
    out.rattlers_in_contact = free_rattlers(s, nl, out.network.rattler, opt.rattler_margin);
    cur = measure(s, nl, law, target);
    if (out.network.n_rattlers == s.size()) {
      out.message = "no disk carries load (every disk is a rattler): the packing is not jammed";
      break;
    }
    std::vector<bool> fixed = out.network.rattler;
    const auto pin = static_cast<std::size_t>(std::find(fixed.begin(), fixed.end(), false) - fixed.begin());
    fixed[pin] = true;
    const auto dofs = physics::DofMap::make(fixed, target.box_volume, target.box_shear);
    const auto d = physics::enthalpy_derivatives(s, nl.list(), law, dofs, target.pressure, true);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(d.hessian);
    if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 0.0) {
      out.positive_definite = false;
      out.message = "the Hessian is not positive definite: the state is not at a stable minimum";
      break;
    }
    const Eigen::VectorXd step = -ldlt.solve(d.gradient);
    // Backtracking on the residual merit: at a minimum the full step is taken. A full step that
    // makes or breaks a contact leaves the quadratic model it came from, so it is taken as it is
    // (a semismooth Newton step) and the next iteration works with the new contact network.
    const auto contacts_before = physics::contact_pairs(s, nl.list());
    // Once converged, a step is taken only while it still divides the residual by floor_gain:
    // short of the floor of double precision, and a state at it is left as it is.
    const bool polishing = opt.floor_gain > 0.0 && converged(cur);
    bool improved = false, at_floor = false;
    for (double lambda = 1.0; lambda > 1e-3; lambda *= 0.5) {
      State trial = s;
      physics::apply_step(trial, dofs, lambda * step);
      // Rattlers are held fixed; the backbone moving towards one would count as a residual.
      free_rattlers(trial, nl, out.network.rattler, opt.rattler_margin);
      const Merit m = measure(trial, nl, law, target);
      if (polishing && !(m.value * opt.floor_gain < cur.value)) {
        at_floor = true;
        break;
      }
      const bool network_changed = lambda == 1.0 && forced_steps < opt.max_network_changes &&
                                   !same_pairs(contacts_before, physics::contact_pairs(trial, nl.list()));
      if (m.value < cur.value || network_changed) {
        forced_steps += (m.value < cur.value) ? 0 : 1;
        s = std::move(trial);
        cur = m;
        improved = true;
        break;
      }
    }
    // No decrease along the Newton direction: the floor of double precision is reached.
    if (!improved || at_floor) break;
    out.iterations = it + 1;
    merits.push_back(cur.value);
    const auto w = static_cast<std::size_t>(opt.stall_window);
    if (w > 0 && !converged(cur) && merits.size() > w && cur.value * opt.stall_gain > merits[merits.size() - 1 - w])
      break;
  }
  // Final bookkeeping on the state as returned.
  nl.update(s);
  out.network = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
  cur = measure(s, nl, law, target);
  out.residual = cur.residual;
  out.mean_contact_force = cur.mean_force;
  out.converged = out.positive_definite && converged(cur);
  if (!out.converged && out.message.empty())
    out.message = fmt::format("residual stalled at max|F| = {:.3e} (mean contact force {:.3e})", cur.residual.max_force,
                              cur.mean_force);
  if (!out.converged && opt.restore_on_failure) {
    s = entry;
    nl.force_rebuild(s);
  }
  return out;
}

RelaxResult relax_to_minimum(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law,
                             const Target& target, double fire_tol, std::size_t max_fire_iterations,
                             const NewtonOptions& nopt, int max_rounds) {
  RelaxResult out;
  double tol = fire_tol, last_force_tol = -1.0;
  for (out.rounds = 1; out.rounds <= max_rounds; ++out.rounds, tol *= 1e-2) {
    double scale = target.pressure;
    if (!target.box_volume) {
      nl.update(s);
      scale = physics::compute_forces(s, nl.list(), law).mean_contact_force;
    }
    FireOptions fopt;
    // Never below what FIRE can reach: the residual force has a floor of a few 1e-15 (round-off
    // of absolute coordinates), and Newton finishes from well above it.
    fopt.force_tol = std::max(tol * scale, 2.0 * nopt.force_tol_abs);
    if (fopt.force_tol == last_force_tol) break;  // at the floor already: another round would repeat this one
    last_force_tol = fopt.force_tol;
    fopt.pressure_tol = tol;
    fopt.shear_tol = tol;
    fopt.max_iterations = max_fire_iterations - out.fire_iterations;
    const auto fr = fire_minimize(s, nl, law, target, fopt);
    out.fire_iterations += fr.iterations;
    if (!fr.converged) {
      out.fire_exhausted = true;
      out.newton.residual = fr.residual;
      out.newton.message = fmt::format("FIRE did not reach max|F| < {:.3g} within {} iterations (residual {:.3e})",
                                       fopt.force_tol, max_fire_iterations, fr.residual.max_force);
      return out;
    }
    out.newton = newton_polish(s, nl, law, target, nopt);
    out.newton_iterations += out.newton.iterations;
    if (out.newton.converged) return out;
  }
  out.rounds = std::min(out.rounds, max_rounds);
  return out;
}

}  // namespace jamrheo::minimize
