#pragma once
// Finite-size and pressure scaling collapses: curves y_k(x) rescaled as y_k w_k^e (or with their
// abscissae rescaled, x v_k^e) collapse onto one master curve for the right exponent e. The exponent minimises the
// collapse residual: the mean squared distance, in log y, between each point and the other curves interpolated (in
// log-log) at its x, over all pairs of curves that overlap in x (the measure of Bhattacharjee and
// Seno, J. Phys. A 34, 6375 (2001)).
#include <vector>

namespace jamrheo::analysis {

struct CollapseCurve {
  std::vector<double> x, y;  ///< points with x, y > 0 (others are ignored)
  double w = 1.0;            ///< scale factor raised to the exponent: y -> y w^e
  double v = 1.0;            ///< and that of the abscissa: x -> x v^e
};

/// The collapse residual at exponent e; +inf if no two curves overlap in x.
double collapse_residual(const std::vector<CollapseCurve>& curves, double e);

struct CollapseFit {
  double exponent = 0.0;
  double residual = 0.0;
  std::size_t overlaps = 0;  ///< point-curve pairs that entered the residual
};

/// The exponent in [lo, hi] with the smallest residual: a scan of `scan` points, then a golden
/// section search around the best. NaN if no two curves overlap. With `min_overlap` > 0 only
/// exponents at which at least that fraction of the scan's largest number of overlapping
/// point-curve pairs overlap count: where rescaled abscissae slide the curves apart, a residual
/// over the few points left is no evidence of a collapse.
CollapseFit fit_collapse(const std::vector<CollapseCurve>& curves, double lo, double hi, int scan = 201,
                         double min_overlap = 0.0);

}  // namespace jamrheo::analysis
