#include "jamrheo/minimize/strain_step.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <vector>

#include "jamrheo/minimize/fire.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::minimize {

void affine_shear(State& s, double dgamma) {
  const std::vector<bool> all_fixed(s.size(), true);
  const auto dofs = physics::DofMap::make(all_fixed, false, true);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(dofs.size);
  x[dofs.shear] = dgamma;
  physics::apply_step(s, dofs, x);
}

bool linear_response_shear(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law, double dgamma) {
  nl.update(s);
  const auto net = physics::analyze_contacts(s.size(), physics::contact_pairs(s, nl.list()));
  State affine = s;
  affine_shear(affine, dgamma);
  if (net.n_rattlers == s.size()) {
    s = std::move(affine);
    return false;
  }
  std::vector<bool> fixed = net.rattler;
  fixed[static_cast<std::size_t>(std::find(fixed.begin(), fixed.end(), false) - fixed.begin())] = true;
  const auto dofs = physics::DofMap::make(fixed, false, true);
  const auto d = physics::enthalpy_derivatives(s, nl.list(), law, dofs, 0.0, true, &net.rattler);
  // [H_uu 0; 0 1] x = [-H_ug dgamma; dgamma]: x holds u and the shear step itself.
  const Index g = dofs.shear;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(d.hessian.nonZeros()));
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(dofs.size);
  for (Index c = 0; c < d.hessian.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(d.hessian, c); it; ++it) {
      if (it.col() == g && it.row() != g) rhs[it.row()] -= it.value() * dgamma;
      if (it.row() != g && it.col() != g) trip.emplace_back(it.row(), it.col(), it.value());
    }
  trip.emplace_back(g, g, 1.0);
  rhs[g] = dgamma;
  Eigen::SparseMatrix<double> m(dofs.size, dofs.size);
  m.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(m);
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 0.0) {
    s = std::move(affine);
    return false;
  }
  const Eigen::VectorXd x = ldlt.solve(rhs);
  State predicted = s;
  physics::apply_step(predicted, dofs, x);
  nl.update(affine);
  const double e_affine = physics::elastic_energy(affine, nl.list(), law);
  nl.update(predicted);
  const double e_predicted = physics::elastic_energy(predicted, nl.list(), law);
  const bool better = e_predicted <= e_affine;
  s = better ? std::move(predicted) : std::move(affine);
  return better;
}

ReminimiseResult reminimise(State& s, neighbor::VerletCache& nl, const physics::PowerLawContact& law,
                            const ReminimiseOptions& opt) {
  ReminimiseResult out;
  NewtonOptions nopt;
  nopt.restore_on_failure = true;
  // A strain step starts near a minimum, and most steps end in a few Newton iterations: stop
  // near the floor of the residual rather than after the last step that still lowers it, and
  // give a crawl across contact changes to FIRE early.
  nopt.floor_gain = 4.0;
  nopt.stall_window = 8;
  auto r = newton_polish(s, nl, law, Target{}, nopt);
  out.newton_iterations = r.iterations;
  if (!r.converged) {
    const auto rr = relax_to_minimum(s, nl, law, Target{}, opt.fire_tol, opt.max_fire_iterations, nopt);
    out.fire_iterations = static_cast<std::int64_t>(rr.fire_iterations);
    out.newton_iterations += rr.newton_iterations;
    r = rr.newton;
    if (!r.converged && !rr.fire_exhausted) {
      // Newton cycles across a contact at zero overlap (a degenerate minimum). FIRE alone
      // reaches the floor of the residual force there; its state is the minimum.
      FireOptions fo;
      fo.force_tol = 2e-13;
      fo.max_iterations = opt.max_fire_iterations;
      const auto fr = fire_minimize(s, nl, law, Target{}, fo);
      out.fire_iterations += static_cast<std::int64_t>(fr.iterations);
      r.residual = fr.residual;
      r.converged = fr.converged;
      r.message = fr.converged ? "FIRE to the force floor (Newton cycled)" : "FIRE did not reach the force floor";
    }
  }
  out.converged = r.converged;
  out.newton = std::move(r);
  return out;
}

StepModulus shear_modulus_step(const State& s, const physics::PowerLawContact& law, double dgamma) {
  StepModulus out;
  out.dgamma = dgamma;
  neighbor::VerletCache nl0;
  nl0.update(s);
  // Contacts of rattlers carry no load and re-minimisation moves rattlers off their neighbours:
  // a change of the contact network is a change among the load-bearing contacts.
  auto backbone = [&](const std::vector<neighbor::Pair>& pairs) {
    const auto net = physics::analyze_contacts(s.size(), pairs);
    std::vector<neighbor::Pair> out_pairs;
    for (const auto& p : pairs)
      if (!net.rattler[static_cast<std::size_t>(p.i)] && !net.rattler[static_cast<std::size_t>(p.j)])
        out_pairs.push_back(p);
    return out_pairs;
  };
  const auto base = backbone(physics::contact_pairs(s, nl0.list()));
  auto strained = [&](double dg, double& sigma) {
    State t = s;
    affine_shear(t, dg);
    neighbor::VerletCache nl;
    const auto r = reminimise(t, nl, law);
    out.newton_iterations += r.newton_iterations;
    out.max_force = std::max(out.max_force, r.newton.residual.max_force);
    nl.update(t);
    sigma = physics::compute_forces(t, nl.list(), law).stress(t.box.area())(0, 1);
    const auto after = backbone(physics::contact_pairs(t, nl.list()));
    out.contacts_changed = out.contacts_changed || !same_pairs(after, base);
    return r.converged;
  };
  const bool ok_plus = strained(dgamma, out.sigma_plus);
  const bool ok_minus = strained(-dgamma, out.sigma_minus);
  out.converged = ok_plus && ok_minus;
  out.G0 = (out.sigma_plus - out.sigma_minus) / (2.0 * dgamma);
  return out;
}

}  // namespace jamrheo::minimize
