#pragma once
// Ensembles of oscillations: the mean G'(omega, gamma0) and G''(omega, gamma0) over packings and
// the crossover frequency where G'' = G' of the mean curves.
#include <cstddef>
#include <map>
#include <vector>

namespace jamrheo::analysis {

/// One packing's result at one point of a sweep (its last cycle).
struct OscillationPoint {
  double omega = 0.0, gamma0 = 0.0, G_storage = 0.0, G_loss = 0.0;
};

struct OscillationAverage {
  /// One entry per (omega, gamma0) any packing has, ordered by gamma0 then omega.
  std::vector<double> omega, gamma0, G_storage, G_loss;
  std::vector<std::size_t> n;        ///< packings behind each mean (NaN values are skipped)
  std::map<double, double> omega_c;  ///< gamma0 -> crossover frequency of the means (NaN: not bracketed)
};

/// The lowest frequency where G'' overtakes G' (G'' < G' below it), by linear interpolation of
/// log(G'' / G') in log(omega) between the two points that bracket it; NaN if none does.
/// `omega` ascending.
double crossover_frequency(const std::vector<double>& omega, const std::vector<double>& G_storage,
                           const std::vector<double>& G_loss);

/// The means over packings (`samples`: one list of points per packing) at each (omega, gamma0).
OscillationAverage average_oscillations(const std::vector<const std::vector<OscillationPoint>*>& samples);

}  // namespace jamrheo::analysis
