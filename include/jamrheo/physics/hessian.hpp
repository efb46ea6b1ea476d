#pragma once
// Derivatives of the enthalpy H = U + P V with respect to generalised coordinates: particle
// displacements u_i plus, optionally, the box's isotropic log-strain eps and its simple-shear
// strain g (Dagois-Bohy et al., PRL 109, 095703 (2012)). A step x = (u, eps, g) maps every pair
// vector to q = e^eps S(g) (r_ij + u_j - u_i), S(g) = [[1, g], [0, 1]].
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "jamrheo/geometry/state.hpp"
#include "jamrheo/neighbor/neighbor_list.hpp"
#include "jamrheo/physics/contact_law.hpp"

namespace jamrheo::physics {

/// Which coordinates are free. Fixed particles (rattlers, the disk pinned against rigid
/// translation) keep their position and have no row.
struct DofMap {
  std::vector<Index> first;  ///< per disk: index of its x coordinate, or -1 when fixed
  Index eps = -1;            ///< isotropic log-strain of the box, or -1
  Index shear = -1;          ///< simple-shear strain of the box, or -1
  Index size = 0;

  static DofMap make(const std::vector<bool>& fixed, bool with_eps, bool with_shear);
};

struct EnthalpyDerivatives {
  double enthalpy = 0.0;                ///< U + P V
  Eigen::VectorXd gradient;             ///< dH/dx at x = 0
  Eigen::SparseMatrix<double> hessian;  ///< d^2H/dx^2 at x = 0 (empty unless requested)
};

/// Gradient (and Hessian) of H = U + P V at the current state, in the coordinates of `dofs`.
/// dH/du_i = -F_i; dH/deps = 2 V (P - p); dH/dg = V sigma_xy.
/// With `inert` (one flag per disk), contacts that touch a flagged disk are left out: the
/// derivatives of the backbone alone (see shear_modulus_hessian).
EnthalpyDerivatives enthalpy_derivatives(const State& s, const neighbor::NeighborList& nl, const PowerLawContact& law,
                                         const DofMap& dofs, double pressure, bool want_hessian,
                                         const std::vector<bool>* inert = nullptr);

/// Apply x: add u to the free disks, then deform box and all disks by e^eps S(g).
void apply_step(State& s, const DofMap& dofs, const Eigen::VectorXd& x);

}  // namespace jamrheo::physics
