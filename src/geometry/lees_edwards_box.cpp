#include "jamrheo/geometry/lees_edwards_box.hpp"

#include <cmath>

namespace jamrheo::geometry {

LeesEdwardsBox::LeesEdwardsBox(double Lx, double Ly, double gamma, double gamma_dot)
    : Lx_(Lx), Ly_(Ly), gamma_(gamma), gamma_dot_(gamma_dot) {
  update_offset();
}

void LeesEdwardsBox::update_offset() {
  const double s = gamma_ * Ly_;
  offset_ = s - Lx_ * std::floor(s / Lx_ + 0.5);
}

void LeesEdwardsBox::set_gamma(double gamma) {
  gamma_ = gamma;
  update_offset();
}

void LeesEdwardsBox::scale(double factor) {
  Lx_ *= factor;
  Ly_ *= factor;
  update_offset();
}

void LeesEdwardsBox::wrap(Vec2& r, Vec2* v) const {
  const double n = std::floor(r.y() / Ly_);
  if (n != 0.0) {
    r.y() -= n * Ly_;
    r.x() -= n * offset_;
    if (v != nullptr) v->x() -= n * gamma_dot_ * Ly_;
    if (r.y() >= Ly_) r.y() -= Ly_;  // guards the rounding of r.y() just below a multiple of Ly
    if (r.y() < 0.0) r.y() = 0.0;
  }
  r.x() -= Lx_ * std::floor(r.x() / Lx_);
  if (r.x() >= Lx_) r.x() -= Lx_;
}

double LeesEdwardsBox::max_cutoff() const {
  // Widths of the cell spanned by a1 = (Lx, 0) and a2 = (s, Ly): Ly across a1, and
  // Lx * Ly / |a2| across a2.
  const double width_x = Lx_ * Ly_ / std::hypot(offset_, Ly_);
  return 0.5 * std::fmin(width_x, Ly_);
}

}  // namespace jamrheo::geometry
