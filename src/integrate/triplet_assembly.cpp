#include "jamrheo/integrate/triplet_assembly.hpp"

#include <algorithm>

namespace jamrheo::integrate {

bool TripletAssembly::same_positions(const Triplets& t, Index rows, Index cols) const {
  if (rows != rows_ || cols != cols_ || t.size() != positions_.size()) return false;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (static_cast<std::int64_t>(t[k].row()) * cols + t[k].col() != positions_[k]) return false;
  return true;
}

void TripletAssembly::assemble(const Triplets& t, Index rows, Index cols, Eigen::SparseMatrix<double>& M) {
  if (!same_positions(t, rows, cols)) {
    ++sorts_;
    rows_ = rows;
    cols_ = cols;
    pattern_.resize(rows, cols);
    pattern_.setFromTriplets(t.begin(), t.end());
    pattern_.makeCompressed();
    positions_.resize(t.size());
    dest_.resize(t.size());
    first_.assign(t.size(), 0);
    std::vector<char> seen(static_cast<std::size_t>(pattern_.nonZeros()), 0);
    const int* outer = pattern_.outerIndexPtr();
    const int* inner = pattern_.innerIndexPtr();
    for (std::size_t k = 0; k < t.size(); ++k) {
      const int r = t[k].row(), c = t[k].col();
      positions_[k] = static_cast<std::int64_t>(r) * cols + c;
      const int* at = std::lower_bound(inner + outer[c], inner + outer[c + 1], r);
      const auto d = static_cast<int>(at - inner);
      dest_[k] = d;
      if (!seen[static_cast<std::size_t>(d)]) first_[k] = seen[static_cast<std::size_t>(d)] = 1;
    }
  }
  if (M.rows() != rows || M.cols() != cols || M.nonZeros() != pattern_.nonZeros() || !M.isCompressed() ||
      !std::equal(M.outerIndexPtr(), M.outerIndexPtr() + cols + 1, pattern_.outerIndexPtr()) ||
      !std::equal(M.innerIndexPtr(), M.innerIndexPtr() + M.nonZeros(), pattern_.innerIndexPtr()))
    M = pattern_;
  double* v = M.valuePtr();
  for (std::size_t k = 0; k < t.size(); ++k) {
    const auto d = static_cast<std::size_t>(dest_[k]);
    v[d] = first_[k] ? t[k].value() : v[d] + t[k].value();
  }
}

}  // namespace jamrheo::integrate
