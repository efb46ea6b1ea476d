// Factorisation of the reduced Newton matrix K(c) of a packing: Eigen's simplicial LDL^T (what the
// integrators use) against CHOLMOD (simplicial and supernodal, AMD and METIS orderings).
// Built and run by benchmarks/factorisation.sh.
#include <Eigen/CholmodSupport>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cstdio>
#include "jamrheo/integrate/dynamics.hpp"
#include "jamrheo/io/packing_file.hpp"
using namespace jamrheo;
template <class F>
double timeit(F f, int reps) {
  auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
}
int main(int argc, char** argv) {
  const auto d = io::read_packing(argv[1]);
  integrate::Dynamics dyn(d.state, {2.0, 1.0}, 1e-6, {});
  Eigen::VectorXd y = Eigen::VectorXd::Zero(dyn.size());
  Eigen::SparseMatrix<double> K, H;
  dyn.newton_blocks(y.data(), 50.0, K, H);
  printf("n %ld nnz %ld\n", (long)K.rows(), (long)K.nonZeros());
  Eigen::VectorXd b = Eigen::VectorXd::Random(K.rows()), x;
  {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> s;
    s.analyzePattern(K);
    double tf = timeit([&] { s.factorize(K); }, 20), ts = timeit([&] { x = s.solve(b); }, 50);
    printf("Eigen SimplicialLDLT AMD: factor %.3f ms solve %.3f ms nnzL %ld\n", 1e3 * tf, 1e3 * ts,
           (long)s.matrixL().nestedExpression().nonZeros());
  }
  {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> s;
    s.analyzePattern(K);
    double tf = timeit([&] { s.factorize(K); }, 20), ts = timeit([&] { x = s.solve(b); }, 50);
    printf("CHOLMOD supernodal (default ordering): factor %.3f ms solve %.3f ms resid %.2e\n", 1e3 * tf, 1e3 * ts,
           (K * x - b).norm() / b.norm());
  }
  {
    Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>> s;
    s.analyzePattern(K);
    double tf = timeit([&] { s.factorize(K); }, 20), ts = timeit([&] { x = s.solve(b); }, 50);
    printf("CHOLMOD simplicial LDLT: factor %.3f ms solve %.3f ms\n", 1e3 * tf, 1e3 * ts);
  }
  {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> s;
    s.cholmod().nmethods = 1;
    s.cholmod().method[0].ordering = CHOLMOD_METIS;
    s.cholmod().postorder = 1;
    s.analyzePattern(K);
    double tf = timeit([&] { s.factorize(K); }, 20), ts = timeit([&] { x = s.solve(b); }, 50);
    printf("CHOLMOD supernodal METIS: factor %.3f ms solve %.3f ms\n", 1e3 * tf, 1e3 * ts);
  }
  {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> s;
    s.cholmod().nmethods = 1;
    s.cholmod().method[0].ordering = CHOLMOD_AMD;
    s.analyzePattern(K);
    double tf = timeit([&] { s.factorize(K); }, 20), ts = timeit([&] { x = s.solve(b); }, 50);
    printf("CHOLMOD supernodal AMD: factor %.3f ms solve %.3f ms\n", 1e3 * tf, 1e3 * ts);
  }
}
