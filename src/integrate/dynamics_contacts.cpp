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

  const auto old_pairs = std::move(pairs_);
  const auto old_mode = std::move(mode_);
  const auto old_sliding = std::move(sliding_);
  pairs_.clear();
  mode_.clear();
  sliding_.clear();
  pairs_.reserve(nl.pairs().size());
  const Vec2 up0(box0_.offset(), box0_.Ly());
  std::size_t o = 0;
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
    pairs_.push_back(rp);
    // Keep the mode of a pair that persists (pairs are sorted by (i, j) in both lists).
    while (o < old_pairs.size() && (old_pairs[o].i < q.i || (old_pairs[o].i == q.i && old_pairs[o].j < q.j))) ++o;
    const bool kept = o < old_pairs.size() && old_pairs[o].i == q.i && old_pairs[o].j == q.j && old_pairs[o].n == rp.n;
    if (kept) {
      mode_.push_back(old_mode[o]);
      sliding_.push_back(old_sliding[o]);
    } else {
      mode_.push_back(geometry(rp, y, gamma_).delta > 0.0 ? 1 : 0);
      sliding_.push_back(0);
    }
  }
  u_build_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) u_build_[i] = Vec2(y[u_index(i)], y[u_index(i) + 1]);
  count_dropped();
  ++pattern_version_;
  ++rebuilds_;
  return pairs_.size();
}

void Dynamics::count_dropped() {
  std::vector<std::pair<std::int32_t, std::int32_t>> now;
  now.reserve(pairs_.size());
  for (const auto& p : pairs_) now.emplace_back(p.i, p.j);
  std::sort(now.begin(), now.end());
  dropped_virial_ = Mat2::Zero();
  for (const auto& c : reference_contacts_)
    if (!std::binary_search(now.begin(), now.end(), std::pair{c.i, c.j})) dropped_virial_ += c.virial;
}

double Dynamics::max_displacement_since_build(double t, const double* y) const {
  at(t, y);
  double m = 0.0;
  for (std::size_t i = 0; i < n_; ++i) m = std::max(m, (Vec2(y[u_index(i)], y[u_index(i) + 1]) - u_build_[i]).norm());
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
  if (modes.size() != pairs.size() || sliding.size() != pairs.size() || u_build.size() != n_)
    throw std::invalid_argument("restore_pairs: inconsistent sizes");
  pairs_ = std::move(pairs);
  for (auto& p : pairs_) complete(p);
  mode_ = std::move(modes);
  sliding_ = std::move(sliding);
  u_build_ = std::move(u_build);
  count_dropped();
  ++pattern_version_;
}

void Dynamics::set_mode(std::size_t pair, bool in_contact) {
  mode_[pair] = in_contact ? 1 : 0;
  ++pattern_version_;
}

void Dynamics::set_sliding(std::size_t pair) {
  sliding_[pair] = 1;
  ++pattern_version_;
}

void Dynamics::reinstate(std::size_t pair, double t, const double* y) {
  at(t, y);
  sliding_[pair] = 0;
  mode_[pair] = overlap(pair, t, y) > 0.0 ? 1 : 0;
  ++pattern_version_;
}

std::size_t Dynamics::sync_modes(double t, const double* y) {
  at(t, y);
  std::size_t changed = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint8_t m = geometry(pairs_[k], y, gamma_).delta > 0.0 ? 1 : 0;
    if (m != mode_[k]) {
      mode_[k] = m;
      ++changed;
    }
  }
  if (changed > 0) ++pattern_version_;
  return changed;
}

double Dynamics::overlap(std::size_t pair, double t, const double* y) const {
  at(t, y);
  return geometry(pairs_[pair], y, gamma_).delta;
}

double Dynamics::overlap_rate(std::size_t pair, double t, const double* y) const {
  at(t, y);
  const auto& p = pairs_[pair];
  const auto g = geometry(p, y, gamma_);
  const Vec2 vi(y[v_index(static_cast<std::size_t>(p.i))], y[v_index(static_cast<std::size_t>(p.i)) + 1]);
  const Vec2 vj(y[v_index(static_cast<std::size_t>(p.j))], y[v_index(static_cast<std::size_t>(p.j)) + 1]);
  // delta = 1 - r / (R_i + R_j), dr/dt = rhat . (v_j - v_i + gamma_dot d0_y x).
  return -g.rhat.dot(vj - vi + Vec2(gamma_dot_ * p.d0.y(), 0.0)) / g.rs;
}

void Dynamics::overlaps(double t, const double* y, double* g) const {
  at(t, y);
  // A sliding pair's value needs no geometry.
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    g[k] = sliding_[k] ? 1.0 : switching_at(k, geometry(pairs_[k], y, gamma_).delta);
}

double Dynamics::switching(std::size_t pair, double t, const double* y) const {
  return switching_at(pair, overlap(pair, t, y));
}

std::vector<int> Dynamics::root_directions() const {
  std::vector<int> d(pairs_.size());
  for (std::size_t k = 0; k < pairs_.size(); ++k) d[k] = mode_[k] ? -1 : 1;
  return d;
}

}  // namespace jamrheo::integrate
