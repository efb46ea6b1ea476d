#pragma once
// Ensemble statistics: log-binned averages with standard errors, crossings of a level, power-law
// fits and the bootstrap over packings. Missing values are NaN and are skipped, never zero.
#include <cstdint>
#include <functional>
#include <vector>

namespace jamrheo::analysis {

/// One packing's series y(x) (x > 0; points with x <= 0 or non-finite y are ignored).
struct Curve {
  std::vector<double> x, y;
};

/// An ensemble average: at each bin the geometric-mean x of the points in it, the mean over
/// packings of each packing's bin mean, its standard error (standard deviation / sqrt(n); NaN
/// for n < 2) and the number n of packings that have points in the bin.
struct Averaged {
  std::vector<double> x, mean, se;
  std::vector<std::int64_t> n;
  std::vector<double> median;  ///< median over packings
  /// How far one packing carries the mean: the largest, over packings, of |mean - mean without it|
  /// in units of the standard error of the mean without it (NaN with fewer than three). Above 1
  /// the mean there is that one packing's (a single plastic event), not the ensemble's.
  std::vector<double> dominance;
  /// The middle 95 % of the bootstrap replicates of the mean (empty where not computed).
  std::vector<double> band_lo, band_hi;
};

/// Average curves over packings in bins of equal width in log10 x, `bins_per_decade` per
/// decade, bin centres at 10^(k / bins_per_decade): curves sampled on that grid (the default
/// output grids) are averaged point by point, other grids are binned.
Averaged log_bin_average(const std::vector<Curve>& curves, int bins_per_decade);

/// The first x at which y falls to `level` or below, after being above it, interpolated linearly
/// in (log x, y); NaN if y starts at or below the level or never reaches it.
double crossing_down(const std::vector<double>& x, const std::vector<double>& y, double level);

/// The x after which y stays at or below `level`: the last downward crossing, interpolated as
/// above; NaN if y starts at or below the level or ends above it. An early dip that recovers (one
/// packing's plastic event in a small ensemble) does not count.
double crossing_down_last(const std::vector<double>& x, const std::vector<double>& y, double level);

/// y = A x^b by least squares in log-log coordinates (points with x, y <= 0 or NaN skipped).
struct PowerLaw {
  double exponent = 0.0, prefactor = 0.0;
  std::size_t points = 0;
};
PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y);
/// The same, weighted: each point by 1 / (sy / y)^2, its variance in log y from the standard
/// error sy of y (points whose sy is not finite and positive are skipped).
PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& sy);

/// log y = c + sum_k b_k log x_k by least squares (one row per point, NaN rows skipped); returns
/// (b_1 ... b_m), or NaNs if the rows do not determine them.
std::vector<double> fit_log_linear(const std::vector<std::vector<double>>& xs, const std::vector<double>& y);

/// Mean and standard error (sd / sqrt(n)) of the finite values; NaN where undefined.
struct MeanSe {
  double mean = 0.0, se = 0.0;
  std::size_t n = 0;
};
MeanSe mean_se(const std::vector<double>& v);
/// Median of the finite values; NaN if none.
double median(std::vector<double> v);
/// The q-quantile (0 <= q <= 1) of the finite values, interpolated linearly between order
/// statistics (the sample at rank q (n - 1)); NaN if none.
double quantile(std::vector<double> v, double q);
/// Standard deviation of the finite values (n - 1 in the denominator); NaN for fewer than 2.
double std_dev(const std::vector<double>& v);

/// Resampling of packings with replacement, reproducible from a seed: draw(n) gives n indices
/// in [0, n).
class Resampler {
 public:
  explicit Resampler(std::uint64_t seed) : state_(seed) {}
  std::vector<std::size_t> draw(std::size_t n);

 private:
  std::uint64_t next();
  std::uint64_t state_;
};

}  // namespace jamrheo::analysis
