#include "jamrheo/physics/hessian.hpp"

#include <array>
#include <cmath>

#include "jamrheo/physics/interactions.hpp"

namespace jamrheo::physics {

DofMap DofMap::make(const std::vector<bool>& fixed, bool with_eps, bool with_shear) {
  DofMap d;
  d.first.assign(fixed.size(), -1);
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    if (!fixed[i]) {
      d.first[i] = d.size;
      d.size += 2;
    }
  }
  if (with_eps) d.eps = d.size++;
  if (with_shear) d.shear = d.size++;
  return d;
}

EnthalpyDerivatives enthalpy_derivatives(const State& s, const neighbor::NeighborList& nl, const PowerLawContact& law,
                                         const DofMap& dofs, double pressure, bool want_hessian,
                                         const std::vector<bool>* inert) {
  EnthalpyDerivatives out;
  out.gradient = Eigen::VectorXd::Zero(dofs.size);
  const double area = s.box.area();
  out.enthalpy = pressure * area;
  std::vector<Eigen::Triplet<double>> trip;
  if (want_hessian) trip.reserve(nl.pairs().size() * 36);

  for_each_contact(s, nl, [&](const Contact& c) {
    if (inert && ((*inert)[static_cast<std::size_t>(c.i)] || (*inert)[static_cast<std::size_t>(c.j)])) return;
    const DurianPair pair{law, c.delta, c.r, c.radius_sum, c.rhat};
    out.enthalpy += pair.energy();
    const double u1 = -law.force(c.delta);  // U'(r)
    const Vec2& e = c.rhat;
    // dH/da = U' e . dq/da for the coordinates a = u_ix, u_iy, u_jx, u_jy, eps, g, with
    // dq/da = -x, -y, x, y, dr and (dr_y, 0).
    const auto fi = dofs.first[static_cast<std::size_t>(c.i)];
    const auto fj = dofs.first[static_cast<std::size_t>(c.j)];
    if (fi >= 0) {
      out.gradient[fi] -= u1 * e.x();
      out.gradient[fi + 1] -= u1 * e.y();
    }
    if (fj >= 0) {
      out.gradient[fj] += u1 * e.x();
      out.gradient[fj + 1] += u1 * e.y();
    }
    if (dofs.eps >= 0) out.gradient[dofs.eps] += u1 * e.dot(c.dr);
    if (dofs.shear >= 0) out.gradient[dofs.shear] += u1 * (e.x() * c.dr.y());
    if (!want_hessian) return;
    // Local coordinates and dq/da, as above, for the second derivatives.
    const std::array<Index, 6> idx = {
        fi < 0 ? -1 : fi, fi < 0 ? -1 : fi + 1, fj < 0 ? -1 : fj, fj < 0 ? -1 : fj + 1, dofs.eps, dofs.shear};
    const std::array<Vec2, 6> dq = {Vec2(-1, 0), Vec2(0, -1), Vec2(1, 0), Vec2(0, 1), c.dr, Vec2(c.dr.y(), 0)};
    // K, the Hessian of U(|q|) in q.
    const Mat2 K = pair.hessian();
    // U' e . d^2q/(da db), nonzero only for pairs with a box coordinate.
    auto second = [&](std::size_t a, std::size_t b) -> double {
      if (a > b) std::swap(a, b);
      if (b == 4) {  // with eps: d2q/(da deps) = dq/da
        return u1 * e.dot(dq[a]);
      }
      if (b == 5) {  // with g: d2q/(da dg) = S'(g) dq/da = (dq_a.y, 0)
        return a == 5 ? 0.0 : u1 * e.x() * dq[a].y();
      }
      return 0.0;
    };
    for (std::size_t a = 0; a < 6; ++a) {
      if (idx[a] < 0) continue;
      const Vec2 Ka = K * dq[a];
      for (std::size_t b = 0; b < 6; ++b) {
        if (idx[b] < 0) continue;
        const double h = Ka.dot(dq[b]) + second(a, b);
        if (h != 0.0) trip.emplace_back(idx[a], idx[b], h);
      }
    }
  });
  if (dofs.eps >= 0) out.gradient[dofs.eps] += 2.0 * pressure * area;
  if (want_hessian) {
    if (dofs.eps >= 0) trip.emplace_back(dofs.eps, dofs.eps, 4.0 * pressure * area);
    out.hessian.resize(dofs.size, dofs.size);
    out.hessian.setFromTriplets(trip.begin(), trip.end());
  }
  return out;
}

void apply_step(State& s, const DofMap& dofs, const Eigen::VectorXd& x) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Index f = dofs.first[i];
    if (f >= 0) s.pos[i] += Vec2(x[f], x[f + 1]);
  }
  const double eps = dofs.eps >= 0 ? x[dofs.eps] : 0.0;
  const double g = dofs.shear >= 0 ? x[dofs.shear] : 0.0;
  if (eps != 0.0 || g != 0.0) {
    const double scale = std::exp(eps);
    for (auto& r : s.pos) r = scale * Vec2(r.x() + g * r.y(), r.y());
    s.box.scale(scale);
    s.box.set_gamma(s.box.gamma() + g);
  }
  for (std::size_t i = 0; i < s.size(); ++i) s.box.wrap(s.pos[i], s.vel.empty() ? nullptr : &s.vel[i]);
}

}  // namespace jamrheo::physics
