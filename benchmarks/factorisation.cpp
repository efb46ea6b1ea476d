// Factorisation of the reduced Newton matrix K(c) of a packing: Eigen's simplicial LDL^T (what the
// integrators use) against CHOLMOD (simplicial and supernodal, AMD and METIS orderings), with
// the relative residual of each solve. Built and run by benchmarks/factorisation.sh.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cstdio>

#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/io/packing_file.hpp"

using namespace jamrheo;
using Sparse = Eigen::SparseMatrix<double>;

template <class F>
double milliseconds(F f, int reps) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) f();
  return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
}

template <class Solver>
void measure(const char* name, Solver& s, const Sparse& K, const Eigen::VectorXd& b) {
  Eigen::VectorXd x;
  s.analyzePattern(K);
  const double tf = milliseconds([&] { s.factorize(K); }, 20);
  const double ts = milliseconds([&] { x = s.solve(b); }, 50);
  std::printf("%-40s factor %7.3f ms  solve %6.3f ms  residual %.1e\n", name, tf, ts, (K * x - b).norm() / b.norm());
}

template <class Solver>
void cholmod_ordering(Solver& s, int ordering) {
  s.cholmod().nmethods = 1;
  s.cholmod().method[0].ordering = ordering;
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: factorisation PACKING.h5\n");
    return 2;
  }
  const auto d = io::read_packing(argv[1]);
  const integrate::Dynamics dyn(d.state, {2.0, 1.0}, 1e-6, {});
  const Eigen::VectorXd y = Eigen::VectorXd::Zero(dyn.size());
  Sparse K, H;
  dyn.newton_blocks(y.data(), 50.0, K, H);
  std::printf("K: %ld unknowns, %ld nonzeros\n", static_cast<long>(K.rows()), static_cast<long>(K.nonZeros()));
  const Eigen::VectorXd b = Eigen::VectorXd::Random(K.rows());
  Eigen::SimplicialLDLT<Sparse> eigen_ldlt;
  measure("Eigen simplicial LDL^T (AMD)", eigen_ldlt, K, b);
  Eigen::CholmodSimplicialLDLT<Sparse> simplicial;
  measure("CHOLMOD simplicial LDL^T", simplicial, K, b);
  Eigen::CholmodSupernodalLLT<Sparse> supernodal;
  measure("CHOLMOD supernodal LL^T (its choice)", supernodal, K, b);
  Eigen::CholmodSupernodalLLT<Sparse> amd;
  cholmod_ordering(amd, CHOLMOD_AMD);
  measure("CHOLMOD supernodal LL^T (AMD)", amd, K, b);
  Eigen::CholmodSupernodalLLT<Sparse> metis;
  cholmod_ordering(metis, CHOLMOD_METIS);
  measure("CHOLMOD supernodal LL^T (METIS)", metis, K, b);
}
