#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace jamrheo {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Index = std::ptrdiff_t;

/// Per-particle 2-vectors (positions, velocities, forces) as one contiguous array.
using Vec2Array = std::vector<Vec2, Eigen::aligned_allocator<Vec2>>;

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace jamrheo
