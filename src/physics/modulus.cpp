#include "jamrheo/physics/modulus.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>

#include "jamrheo/core/error.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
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

}  // namespace jamrheo::physics
