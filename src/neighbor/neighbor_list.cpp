#include "jamrheo/neighbor/neighbor_list.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "jamrheo/core/error.hpp"

namespace jamrheo::neighbor {

void NeighborList::build(const geometry::LeesEdwardsBox& box, const Vec2Array& pos, const std::vector<double>& radius,
                         double skin) {
  skin_ = skin;
  pairs_.clear();
  const auto n = static_cast<std::int32_t>(pos.size());
  if (n < 2) return;
  const double r_max = *std::max_element(radius.begin(), radius.end());
  const double rc = 2.0 * r_max + skin;
  if (rc >= box.max_cutoff()) {
    throw InputError(
        fmt::format("box {:.6g} x {:.6g} (offset {:.6g}) is too small for the interaction range {:.6g}: "
                    "need range < {:.6g}; use more disks or a smaller neighbour skin",
                    box.Lx(), box.Ly(), box.offset(), rc, box.max_cutoff()));
  }
  auto within = [&](std::int32_t i, std::int32_t j) {
    const double cut = radius[static_cast<std::size_t>(i)] + radius[static_cast<std::size_t>(j)] + skin;
    return box.separation(pos[static_cast<std::size_t>(i)], pos[static_cast<std::size_t>(j)]).dr.squaredNorm() <
           cut * cut;
  };

  // Fractional coordinates r = u a1 + v a2 with a1 = (Lx, 0), a2 = (s, Ly); cells in (u, v)
  // whose perpendicular widths are at least rc hold every neighbour in the 3 x 3 block around.
  const double width_u = box.Lx() * box.Ly() / std::hypot(box.offset(), box.Ly());
  // Fewer, wider cells are as correct; more cells than about 4 per disk only cost memory (and a
  // box far larger than its disks would overflow the count).
  const double max_cells = 2.0 * std::sqrt(static_cast<double>(n)) + 3.0;
  const int nu = static_cast<int>(std::min(std::floor(width_u / rc), max_cells));
  const int nv = static_cast<int>(std::min(std::floor(box.Ly() / rc), max_cells));
  used_cells_ = nu >= 3 && nv >= 3;
  if (!used_cells_) {
    for (std::int32_t i = 0; i < n; ++i)
      for (std::int32_t j = i + 1; j < n; ++j)
        if (within(i, j)) pairs_.push_back({i, j});
    return;
  }
  const auto ncell = static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv);
  std::vector<std::int32_t> head(ncell, -1), next(static_cast<std::size_t>(n), -1);
  auto cell_of = [&](const Vec2& r, int& cu, int& cv) {
    const double v = r.y() / box.Ly();
    double u = (r.x() - v * box.offset()) / box.Lx();
    u -= std::floor(u);
    cu = std::min(nu - 1, std::max(0, static_cast<int>(u * nu)));
    cv = std::min(nv - 1, std::max(0, static_cast<int>((v - std::floor(v)) * nv)));
  };
  std::vector<int> cu_of(static_cast<std::size_t>(n)), cv_of(static_cast<std::size_t>(n));
  for (std::int32_t i = n - 1; i >= 0; --i) {
    const auto si = static_cast<std::size_t>(i);
    cell_of(pos[si], cu_of[si], cv_of[si]);
    const auto c =
        static_cast<std::size_t>(cv_of[si]) * static_cast<std::size_t>(nu) + static_cast<std::size_t>(cu_of[si]);
    next[si] = head[c];
    head[c] = i;
  }
  for (std::int32_t i = 0; i < n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int cu = (cu_of[si] + du + nu) % nu;
        const int cv = (cv_of[si] + dv + nv) % nv;
        for (std::int32_t j =
                 head[static_cast<std::size_t>(cv) * static_cast<std::size_t>(nu) + static_cast<std::size_t>(cu)];
             j >= 0; j = next[static_cast<std::size_t>(j)]) {
          if (j > i && within(i, j)) pairs_.push_back({i, j});
        }
      }
    }
  }
  std::sort(pairs_.begin(), pairs_.end(),
            [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
}

}  // namespace jamrheo::neighbor
