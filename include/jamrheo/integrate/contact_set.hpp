#pragma once
// The candidate pairs of the dynamics and their contact state (docs/model.md "Contact events"):
// each pair's mode (in or out of contact) that the right-hand side reads instead of the sign of
// its overlap, whether its root function is retired (a grazing pair), the thresholds of the root
// functions, and where the list was built. Dynamics makes the pairs from the geometry; this type
// keeps their state across rebuilds, restarts and checkpoints.
#include <cstdint>
#include <vector>

#include "jamrheo/core/types.hpp"

namespace jamrheo::integrate {

/// One candidate pair: disks i < j, the image n of j, pair vector d0 in the packing before the
/// strain. Its length r0, overlap delta0 and elastic force f0 (on i, law continued to delta < 0)
/// are derived.
struct ReferencePair {
  std::int32_t i;
  std::int32_t j;
  int n;
  Vec2 d0;
  double r0 = 0.0;
  double delta0 = 0.0;
  Vec2 f0 = Vec2::Zero();
};

class ContactSet {
 public:
  /// eta: the half-width (in overlap) of the hysteresis of the modes (SceneOptions::hysteresis).
  explicit ContactSet(double eta = 0.0) : eta_(eta) {}

  std::size_t size() const { return pairs_.size(); }
  const std::vector<ReferencePair>& pairs() const { return pairs_; }
  const ReferencePair& operator[](std::size_t k) const { return pairs_[k]; }
  /// Contact mode of each pair (1 in contact, 0 not).
  const std::vector<std::uint8_t>& modes() const { return mode_; }
  bool in(std::size_t k) const { return mode_[k] != 0; }
  /// A pair whose root function is retired (grazing): its mode follows the sign of delta.
  bool sliding(std::size_t k) const { return sliding_[k] != 0; }
  const std::vector<std::uint8_t>& sliding_flags() const { return sliding_; }

  void set_mode(std::size_t k, bool in_contact);
  /// Give up root finding on a pair (grazing).
  void set_sliding(std::size_t k);
  /// Give a grazing pair its root function back, in the mode given.
  void reinstate(std::size_t k, bool in_contact);

  /// The root function of pair k at overlap delta: delta + eta in contact, delta - eta out of it;
  /// 1 for a sliding pair. Its mode is out of step with its overlap where this is negative.
  double switching(std::size_t k, double delta) const {
    if (sliding_[k]) return 1.0;
    return mode_[k] ? delta + eta_ : delta - eta_;
  }
  /// Root directions by mode: a pair in contact waits for delta to fall (-1), one out for it to rise (+1).
  std::vector<int> root_directions() const;

  /// A rebuilt list, sorted by (i, j), made with the displacements u_build: a pair that persists
  /// (same disks and image) keeps its mode and its retirement, a new one takes the mode
  /// mode_of_new(pair). Counts a build.
  template <class ModeOf>
  void replace(std::vector<ReferencePair> fresh, ModeOf&& mode_of_new, Vec2Array u_build);
  /// Pairs, modes, retirements and build displacements as a checkpoint saved them (not a build).
  void restore(std::vector<ReferencePair> pairs, std::vector<std::uint8_t> modes, std::vector<std::uint8_t> sliding,
               Vec2Array u_build);
  /// Set every mode to mode_of(k); returns how many changed.
  template <class ModeOf>
  std::size_t sync(ModeOf&& mode_of);

  /// Displacements at the last build (for the rebuild rule and checkpoints).
  const Vec2Array& u_build() const { return u_build_; }
  /// Builds so far (the first, of the packing, included).
  std::size_t builds() const { return builds_; }
  /// Incremented whenever the set of pairs in the Jacobian pattern may have changed.
  std::uint64_t version() const { return version_; }

 private:
  double eta_;
  std::vector<ReferencePair> pairs_;
  std::vector<std::uint8_t> mode_, sliding_;
  Vec2Array u_build_;
  std::size_t builds_ = 0;
  std::uint64_t version_ = 0;
};

template <class ModeOf>
void ContactSet::replace(std::vector<ReferencePair> fresh, ModeOf&& mode_of_new, Vec2Array u_build) {
  const auto old_pairs = std::move(pairs_);
  const auto old_mode = std::move(mode_);
  const auto old_sliding = std::move(sliding_);
  pairs_ = std::move(fresh);
  mode_.clear();
  sliding_.clear();
  mode_.reserve(pairs_.size());
  sliding_.reserve(pairs_.size());
  std::size_t o = 0;
  for (const auto& q : pairs_) {
    // Both lists are sorted by (i, j).
    while (o < old_pairs.size() && (old_pairs[o].i < q.i || (old_pairs[o].i == q.i && old_pairs[o].j < q.j))) ++o;
    const bool kept = o < old_pairs.size() && old_pairs[o].i == q.i && old_pairs[o].j == q.j && old_pairs[o].n == q.n;
    mode_.push_back(kept ? old_mode[o] : (mode_of_new(q) ? 1 : 0));
    sliding_.push_back(kept ? old_sliding[o] : 0);
  }
  u_build_ = std::move(u_build);
  ++builds_;
  ++version_;
}

template <class ModeOf>
std::size_t ContactSet::sync(ModeOf&& mode_of) {
  std::size_t changed = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint8_t m = mode_of(k) ? 1 : 0;
    if (m != mode_[k]) {
      mode_[k] = m;
      ++changed;
    }
  }
  if (changed > 0) ++version_;
  return changed;
}

}  // namespace jamrheo::integrate
