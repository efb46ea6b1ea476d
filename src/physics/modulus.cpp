#include "jamrheo/physics/modulus.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>

#include "jamrheo/core/error.hpp"
#include "jamrheo/minimize/newton.hpp"
#include "jamrheo/physics/hessian.hpp"
#include "jamrheo/physics/interactions.hpp"
#include "jamrheo/physics/rattlers.hpp"

namespace jamrheo::physics {

HessianModulus shear_modulus_hessian(const State& s, const PowerLawContact& law) {
  neighbor::VerletCache nl;
  nl.update(s);
  const auto net = analyze_contacts(s.size(), contact_pairs(s, nl.list()));
  HessianModulus out;
  out.n_rattlers = net.n_rattlers;
  if (net.n_rattlers == s.size()) throw ConvergenceError("G0 from the Hessian: every disk is a rattler");
  for_each_contact(s, nl.list(), [&](const Contact& c) {
    if (net.rattler[static_cast<std::size_t>(c.i)] || net.rattler[static_cast<std::size_t>(c.j)])
      ++out.rattler_contacts;
  });
  // A rattler cluster (each disk left with at most two contacts as the clusters are peeled off)
  // can follow any motion of the backbone with none of its contacts stretched to first order:
  // its disks are zero modes of the full Hessian, and eliminating them (the Schur complement)
  // removes every term of their contacts from H_gg, b and the backbone block alike. The backbone
  // Hessian without those contacts is therefore the full problem on the space orthogonal to the
  // rattlers' zero modes; one pinned disk removes the two rigid translations. Holding rattlers
  // fixed while keeping their contacts would tether each neighbour to a fixed point by a spring
  // of stiffness k(delta) (k0 for harmonic disks, however small the overlap).
  std::vector<bool> fixed = net.rattler;
  *std::find(fixed.begin(), fixed.end(), false) = true;
  const auto dofs = DofMap::make(fixed, false, true);
  const auto d = enthalpy_derivatives(s, nl.list(), law, dofs, 0.0, true, &net.rattler);
  const Index m = dofs.shear;  // the shear coordinate is last
  const Eigen::SparseMatrix<double> Huu = d.hessian.topLeftCorner(m, m);
  const Eigen::VectorXd b = d.hessian.block(0, m, m, 1);
  const double Hgg = d.hessian.coeff(m, m);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Huu);
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 0.0)
    throw ConvergenceError("G0 from the Hessian: the Hessian of the backbone is not positive definite");
  const Eigen::VectorXd x = ldlt.solve(b);
  const double area = s.box.area();
  out.G_affine = Hgg / area;
  out.G0 = (Hgg - b.dot(x)) / area;
  return out;
}

StepModulus shear_modulus_step(const State& s, const PowerLawContact& law, double dgamma) {
  StepModulus out;
  out.dgamma = dgamma;
  neighbor::VerletCache nl0;
  nl0.update(s);
  // Contacts of rattlers carry no load and re-minimisation moves rattlers off their neighbours:
  // a change of the contact network is a change among the load-bearing contacts.
  auto backbone = [&](const std::vector<neighbor::Pair>& pairs) {
    const auto net = analyze_contacts(s.size(), pairs);
    std::vector<neighbor::Pair> out_pairs;
    for (const auto& p : pairs)
      if (!net.rattler[static_cast<std::size_t>(p.i)] && !net.rattler[static_cast<std::size_t>(p.j)])
        out_pairs.push_back(p);
    return out_pairs;
  };
  const auto base = backbone(contact_pairs(s, nl0.list()));
  auto strained = [&](double dg, double& sigma) {
    State t = s;
    const std::vector<bool> all_fixed(t.size(), true);
    const auto dofs = DofMap::make(all_fixed, false, true);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(dofs.size);
    x[dofs.shear] = dg;
    apply_step(t, dofs, x);
    neighbor::VerletCache nl;
    auto r = minimize::newton_polish(t, nl, law, minimize::Target{});
    out.newton_iterations += r.iterations;
    if (!r.converged) {  // a contact at the edge of breaking: FIRE, then Newton again
      const auto rr = minimize::relax_to_minimum(t, nl, law, minimize::Target{}, 1e-8, 10'000'000);
      out.newton_iterations += rr.newton_iterations;
      r = rr.newton;
    }
    out.max_force = std::max(out.max_force, r.residual.max_force);
    nl.update(t);
    sigma = compute_forces(t, nl.list(), law).stress(t.box.area())(0, 1);
    const auto after = backbone(contact_pairs(t, nl.list()));
    out.contacts_changed = out.contacts_changed || !minimize::same_pairs(after, base);
    return r.converged;
  };
  const bool ok_plus = strained(dgamma, out.sigma_plus);
  const bool ok_minus = strained(-dgamma, out.sigma_minus);
  out.converged = ok_plus && ok_minus;
  out.G0 = (out.sigma_plus - out.sigma_minus) / (2.0 * dgamma);
  return out;
}

}  // namespace jamrheo::physics
