#pragma once
// The sheared periodic ("sliding brick") box of Lees & Edwards. This is the only code in the
// project that turns r_j - r_i into a displacement and that knows how images move.
#include <cmath>

#include "jamrheo/core/types.hpp"

namespace jamrheo::geometry {

/// The minimum-image separation of two disks: `dr` = r_j(image) - r_i, the image of j lying
/// `n` boxes above j's own box (n < 0: below), so its velocity is v_j + n * gamma_dot * Ly x̂.
struct Separation {
  Vec2 dr;
  int n = 0;
};

/// Box Lx x Ly (units of the mean diameter) with Lees–Edwards shear strain `gamma`: the image of
/// a disk one box up sits at (x + s, y + Ly) with offset s = gamma * Ly (taken mod Lx), and
/// moves with (v_x + gamma_dot * Ly, v_y).
class LeesEdwardsBox {
 public:
  LeesEdwardsBox() = default;
  LeesEdwardsBox(double Lx, double Ly, double gamma = 0.0, double gamma_dot = 0.0);

  double Lx() const { return Lx_; }
  double Ly() const { return Ly_; }
  double area() const { return Lx_ * Ly_; }
  /// Accumulated shear strain (not reduced mod Lx/Ly; it is the physical strain).
  double gamma() const { return gamma_; }
  double gamma_dot() const { return gamma_dot_; }
  /// Offset of the image one box up, reduced to [-Lx/2, Lx/2).
  double offset() const { return offset_; }

  void set_gamma(double gamma);
  void set_gamma_dot(double gamma_dot) { gamma_dot_ = gamma_dot; }
  /// Scale both box lengths (and so the offset) by `factor`.
  void scale(double factor);

  /// Minimum image (docs/model.md): n = round(dy/Ly); dy -= n Ly; dx -= n s; then wrap dx by Lx.
  Separation separation(const Vec2& ri, const Vec2& rj) const;
  /// Velocity of image `n` of a disk moving with v, relative to the disk itself: (n gamma_dot Ly, 0).
  Vec2 image_velocity_shift(int n) const { return {n * gamma_dot_ * Ly_, 0.0}; }
  /// Position of image `n` boxes up (and m boxes right) of r.
  Vec2 image_position(const Vec2& r, int n, int m = 0) const {
    return {r.x() + n * offset_ + m * Lx_, r.y() + n * Ly_};
  }

  /// Bring r into the primary box [0, Lx) x [0, Ly); a crossing of the top or bottom face shifts
  /// x by -/+ s and, if `v` is given, v_x by -/+ gamma_dot Ly.
  void wrap(Vec2& r, Vec2* v = nullptr) const;

  /// Largest distance `rc` for which the minimum image is unique for any pair: half of the
  /// smallest width of the sheared cell.
  double max_cutoff() const;

 private:
  double Lx_ = 1.0;
  double Ly_ = 1.0;
  double gamma_ = 0.0;
  double gamma_dot_ = 0.0;
  double offset_ = 0.0;
  void update_offset();
};

/// std::nearbyint in the default rounding mode (to nearest, ties to even) without a library call:
/// adding and subtracting 1.5 * 2^52 leaves x rounded to an integer wherever |x| < 2^51. Exact
/// IEEE arithmetic is assumed: a build with -ffast-math (which this one never sets) could fold
/// the two operations away.
inline double round_to_integer(double x) {
  constexpr double kShift = 6755399441055744.0;                       // 1.5 * 2^52
  if (!(std::abs(x) < 2251799813685248.0)) return std::nearbyint(x);  // 2^51, and NaN
  return (x + kShift) - kShift;
}

// Inline: the innermost call of every force, Jacobian and neighbour-list loop.
inline Separation LeesEdwardsBox::separation(const Vec2& ri, const Vec2& rj) const {
  double dx = rj.x() - ri.x();
  double dy = rj.y() - ri.y();
  const double n = round_to_integer(dy / Ly_);
  dy -= n * Ly_;
  dx -= n * offset_;
  dx -= Lx_ * round_to_integer(dx / Lx_);
  // The image used for j is -n boxes up.
  return {Vec2(dx, dy), -static_cast<int>(n)};
}

}  // namespace jamrheo::geometry
