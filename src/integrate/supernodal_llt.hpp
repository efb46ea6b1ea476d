#pragma once
// CHOLMOD's supernodal Cholesky factorisation L L^T of a sparse symmetric positive definite
// matrix, with METIS ordering: the dense kernels of its supernodes run on the BLAS, which makes it
// faster than a simplicial factorisation once the factor is large (benchmarks/results/
// factorisation.md). Internal to src/integrate: only supernodal_llt.cpp includes cholmod.h.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

namespace jamrheo::integrate::detail {

class SupernodalLLT {
 public:
  SupernodalLLT();
  ~SupernodalLLT();
  SupernodalLLT(const SupernodalLLT&) = delete;
  SupernodalLLT& operator=(const SupernodalLLT&) = delete;

  /// The ordering and symbolic factorisation of K's pattern (its lower triangle is read).
  void analyze(const Eigen::SparseMatrix<double>& K);
  /// The numeric factorisation of K (the pattern analysed last); false if K is not positive
  /// definite.
  bool factorize(const Eigen::SparseMatrix<double>& K);
  /// x = K^{-1} b with the last factorisation.
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x);
  /// The entries the factor stores (its supernodes' dense blocks; 0 before a factorisation).
  long nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jamrheo::integrate::detail
