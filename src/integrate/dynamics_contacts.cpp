// The Dynamics' candidate pairs: rebuilding the list, their modes and the root functions.
#include "jamrheo/integrate/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dynamics_kernel.hpp"
#include "jamrheo/neighbor/verlet_cache.hpp"
#include "linearised_scene.hpp"

namespace jamrheo::integrate {

std::size_t Dynamics::rebuild(double t, const double* y) {
  at(t, y);
  box_.set_gamma(box0_.gamma() + gamma_);
  gamma_build_ = gamma_;
  Vec2Array p(n_);
  for (std::size_t i = 0; i < n_; ++i) p[i] = position(i, t, y);
  neighbor::NeighborList nl;
  nl.build(box_, p, radius_, opt_.skin);

  std::vector<ReferencePair> fresh;
  fresh.reserve(nl.pairs().size());
  const Vec2 up0(box0_.offset(), box0_.Ly());
  for (const auto& q : nl.pairs()) {
    const auto i = static_cast<std::size_t>(q.i), j = static_cast<std::size_t>(q.j);
    const auto now = box_.separation(p[i], p[j]);
    auto ref = box0_.separation(r0_[i], r0_[j]);
    Vec2 d0 = ref.dr;
    if (ref.n != now.n) d0 += static_cast<double>(now.n - ref.n) * up0;
    ReferencePair rp{q.i, q.j, now.n, d0};
    complete(rp);
    // Choose the x-image so that the reference vector reproduces the current separation.
    const PairGeometry g = geometry(rp, y, gamma_);
    rp.d0.x() += box0_.Lx() * std::nearbyint((now.dr.x() - g.dr.x()) / box0_.Lx());
    complete(rp);
    fresh.push_back(rp);
  }
  Vec2Array u_build(n_);
  for (std::size_t i = 0; i < n_; ++i) u_build[i] = Vec2(y[u_index(i)], y[u_index(i) + 1]);
  contacts_.replace(
      std::move(fresh), [&](const ReferencePair& rp) { return geometry(rp, y, gamma_).delta > 0.0; },
      std::move(u_build));
  count_dropped();
  return contacts_.size();
}

void Dynamics::count_dropped() {
  std::vector<std::pair<std::int32_t, std::int32_t>> now;
  now.reserve(contacts_.size());
  for (const auto& p : contacts_.pairs()) now.emplace_back(p.i, p.j);
  std::sort(now.begin(), now.end());
  dropped_virial_ = Mat2::Zero();
  dropped_.clear();
  for (const auto& c : reference_contacts_) {
    if (std::binary_search(now.begin(), now.end(), std::pair{c.i, c.j})) continue;
    dropped_virial_ += c.virial;
    dropped_.push_back(c);
  }
}

double Dynamics::max_displacement_since_build(double t, const double* y) const {
  at(t, y);
  double m = 0.0;
  for (std::size_t i = 0; i < n_; ++i)
    m = std::max(m, (Vec2(y[u_index(i)], y[u_index(i) + 1]) - contacts_.u_build()[i]).norm());
  // The reference shears too: across the largest candidate pair it moves by |dgamma| rc. Half the
  // bound of the rule every pair list follows (neighbor::separation_change_bound).
  const double rc = 2.0 * *std::max_element(radius_.begin(), radius_.end()) + opt_.skin;
  return 0.5 * neighbor::separation_change_bound(m, gamma_ - gamma_build_, rc);
}

bool Dynamics::pairs_stale(double t, const double* y) const {
  return !opt_.linearised && max_displacement_since_build(t, y) > 0.25 * opt_.skin;
}

void Dynamics::restore_pairs(std::vector<ReferencePair> pairs, std::vector<std::uint8_t> modes,
                             std::vector<std::uint8_t> sliding, Vec2Array u_build) {
  if (u_build.size() != n_) throw std::invalid_argument("restore_pairs: inconsistent sizes");
  for (auto& p : pairs) complete(p);
  contacts_.restore(std::move(pairs), std::move(modes), std::move(sliding), std::move(u_build));
  count_dropped();
}

void Dynamics::reinstate(std::size_t pair, double t, const double* y) {
  contacts_.reinstate(pair, overlap(pair, t, y) > 0.0);
}

std::size_t Dynamics::sync_modes(double t, const double* y) {
  at(t, y);
  return contacts_.sync([&](std::size_t k) { return geometry(contacts_[k], y, gamma_).delta > 0.0; });
}

double Dynamics::overlap(std::size_t pair, double t, const double* y) const {
  at(t, y);
  return geometry(contacts_[pair], y, gamma_).delta;
}

double Dynamics::overlap_rate(std::size_t pair, double t, const double* y) const {
  at(t, y);
  const auto& p = contacts_[pair];
  const auto g = geometry(p, y, gamma_);
  const Vec2 vi(y[v_index(static_cast<std::size_t>(p.i))], y[v_index(static_cast<std::size_t>(p.i)) + 1]);
  const Vec2 vj(y[v_index(static_cast<std::size_t>(p.j))], y[v_index(static_cast<std::size_t>(p.j)) + 1]);
  // delta = 1 - r / (R_i + R_j), dr/dt = rhat . (v_j - v_i + gamma_dot d0_y x).
  return -g.rhat.dot(vj - vi + Vec2(gamma_dot_ * p.d0.y(), 0.0)) / g.rs;
}

void Dynamics::overlaps(double t, const double* y, double* g) const {
  at(t, y);
  // A sliding pair's value needs no geometry.
  for (std::size_t k = 0; k < contacts_.size(); ++k)
    g[k] = contacts_.sliding(k) ? 1.0 : contacts_.switching(k, geometry(contacts_[k], y, gamma_).delta);
}

double Dynamics::switching(std::size_t pair, double t, const double* y) const {
  return contacts_.switching(pair, overlap(pair, t, y));
}

}  // namespace jamrheo::integrate
