#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "helpers.hpp"
#include "jamrheo/integrate/triplet_assembly.hpp"

using namespace jamrheo;

TEST_CASE("triplet assembly: the matrix of setFromTriplets to the last bit, sorted only when the positions change") {
  using T = Eigen::Triplet<double>;
  physics::Rng rng(7);
  std::vector<T> t;
  for (int k = 0; k < 400; ++k) {
    const int r = static_cast<int>(rng.uniform() * 30), c = static_cast<int>(rng.uniform() * 20);
    t.emplace_back(r, c, rng.uniform() - 0.5);
  }
  // Signed zeros in row 30, which no other triplet reaches: -0 + -0 is -0, 0 + -0 would be +0.
  t.emplace_back(30, 20, -0.0);
  t.emplace_back(30, 20, -0.0);
  t.emplace_back(30, 3, -0.0);
  integrate::TripletAssembly a;
  Eigen::SparseMatrix<double> M;
  auto bitwise_equal = [](const Eigen::SparseMatrix<double>& x, const Eigen::SparseMatrix<double>& y) {
    if (x.nonZeros() != y.nonZeros() || x.rows() != y.rows() || x.cols() != y.cols()) return false;
    for (Index k = 0; k < x.outerSize(); ++k) {
      Eigen::SparseMatrix<double>::InnerIterator i(x, k), j(y, k);
      for (; i && j; ++i, ++j)
        if (i.row() != j.row() || i.value() != j.value() || std::signbit(i.value()) != std::signbit(j.value()))
          return false;
      if (i || j) return false;
    }
    return true;
  };
  for (int round = 0; round < 4; ++round) {
    CAPTURE(round);
    if (round > 0)
      for (auto& x : t)
        if (x.row() < 30) x = T(x.row(), x.col(), round == 3 ? x.value() : rng.uniform() - 0.5);
    if (round == 3) t.emplace_back(0, 0, 1.5);  // a new position: sorted again
    Eigen::SparseMatrix<double> ref(31, 21);
    ref.setFromTriplets(t.begin(), t.end());
    a.assemble(t, 31, 21, M);
    CHECK(bitwise_equal(M, ref));
    CHECK(a.sorts() == (round < 3 ? 1 : 2));
  }
  // A matrix whose pattern was changed behind the assembly's back gets the pattern back.
  M.coeffRef(1, 1) += 1.0;
  M.makeCompressed();
  Eigen::SparseMatrix<double> ref(31, 21);
  ref.setFromTriplets(t.begin(), t.end());
  a.assemble(t, 31, 21, M);
  CHECK(bitwise_equal(M, ref));
}
