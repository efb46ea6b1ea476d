#pragma once
// Sparse matrices assembled from triplets again and again with the same positions (the Newton
// blocks of the stiff integrators between changes of the contact pattern). The first assembly
// sorts the triplets (Eigen's setFromTriplets) and records where each lands; later ones with the
// same positions scatter the values straight into the stored pattern. Duplicates are summed in
// the triplets' order, the first one assigned, exactly as setFromTriplets sums them, so the
// matrix is the same to the last bit.
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "jamrheo/core/types.hpp"

namespace jamrheo::integrate {

class TripletAssembly {
 public:
  using Triplets = std::vector<Eigen::Triplet<double>>;
  /// M (rows x cols) from t, reusing the pattern when t has the positions of the last call.
  void assemble(const Triplets& t, Index rows, Index cols, Eigen::SparseMatrix<double>& M);
  /// How many assemblies sorted the triplets (the others scattered).
  long sorts() const { return sorts_; }

 private:
  bool same_positions(const Triplets& t, Index rows, Index cols) const;
  Index rows_ = -1, cols_ = -1;
  std::vector<std::int64_t> positions_;  ///< row * cols + col of each triplet of the last sort
  std::vector<int> dest_;                ///< index into the values of each triplet
  std::vector<char> first_;              ///< the triplet that opens its entry's sum
  Eigen::SparseMatrix<double> pattern_;
  long sorts_ = 0;
};

}  // namespace jamrheo::integrate
