// Factorisation of the reduced Newton matrix K(c) of a packing: Eigen's simplicial LDL^T (what the
// integrators use) against CHOLMOD (simplicial and supernodal, AMD and METIS orderings), with
// the relative residual of each solve; and the low-rank update of CHOLMOD's simplicial LDL^T
// factor (cholmod_updown) by one contact's change of K, against refactorising. Built and run by
// benchmarks/factorisation.sh.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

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

/// One contact (i, j) made or broken changes K by +-c^2 times its stiffness block in the velocity
/// rows of i and j: a rank-2 update w w^T + u u^T with w = c sqrt(k) (n on i, -n on j) and u the
/// same along the tangent (here k = 1, the harmonic stiffness, a change of the size a contact
/// makes). Times cholmod_updown of CHOLMOD's simplicial LDL^T factor (an update, then the downdate
/// that undoes it) against a full numeric factorisation, and checks the updated factor's solve.
void updown(const integrate::Dynamics& dyn, const Sparse& K, double c, const Eigen::VectorXd& b) {
  cholmod_common cc;
  cholmod_start(&cc);
  cc.supernodal = CHOLMOD_SIMPLICIAL;
  cc.final_ll = 0;
  auto A = Eigen::viewAsCholmod(K.selfadjointView<Eigen::Lower>());
  cholmod_factor* L = cholmod_analyze(&A, &cc);
  const double tf = milliseconds([&] { cholmod_factorize(&A, L, &cc); }, 20);
  // The pair of the first contact of the packing at rest (or disks 0 and 1).
  std::size_t i = 0, j = 1;
  for (const auto& p : dyn.pairs())
    if (p.delta0 > 0.0) {
      i = static_cast<std::size_t>(p.i);
      j = static_cast<std::size_t>(p.j);
      break;
    }
  const Vec2 n = dyn.pairs().empty() ? Vec2(1.0, 0.0) : dyn.pairs().front().d0.normalized();
  const Vec2 t(-n.y(), n.x());
  const auto rows = static_cast<std::size_t>(K.rows());
  cholmod_sparse* C0 = cholmod_allocate_sparse(rows, 2, 8, 1, 1, 0, CHOLMOD_REAL, &cc);
  auto* cp = static_cast<int*>(C0->p);
  auto* ci = static_cast<int*>(C0->i);
  auto* cx = static_cast<double*>(C0->x);
  int k = 0;
  for (int col = 0; col < 2; ++col) {
    const Vec2 e = col == 0 ? n : t;
    cp[col] = k;
    std::vector<std::pair<int, double>> entries{{static_cast<int>(2 * i), c * e.x()},
                                                {static_cast<int>(2 * i + 1), c * e.y()},
                                                {static_cast<int>(2 * j), -c * e.x()},
                                                {static_cast<int>(2 * j + 1), -c * e.y()}};
    std::sort(entries.begin(), entries.end());
    for (const auto& [r, v] : entries) {
      ci[k] = r;
      cx[k++] = v;
    }
  }
  cp[2] = k;
  // cholmod_updown takes C in the factor's permuted order.
  cholmod_sparse* C = cholmod_submatrix(C0, static_cast<int*>(L->Perm), static_cast<std::int64_t>(L->n), nullptr,
                                        -1, 1, 1, &cc);
  constexpr int kReps = 20;
  const double tu = milliseconds(
                        [&] {
                          cholmod_updown(1, C, L, &cc);
                          cholmod_updown(0, C, L, &cc);
                        },
                        kReps) /
                    2.0;
  // The updated factor solves K + C C^T.
  cholmod_updown(1, C, L, &cc);
  Eigen::VectorXd bb = b;
  auto B = Eigen::viewAsCholmod(bb);
  cholmod_dense* X = cholmod_solve(CHOLMOD_A, L, &B, &cc);
  const Eigen::Map<Eigen::VectorXd> x(static_cast<double*>(X->x), K.rows());
  Sparse Cm(K.rows(), 2);
  for (int col = 0; col < 2; ++col)
    for (int q = cp[col]; q < cp[col + 1]; ++q) Cm.insert(ci[q], col) = cx[q];
  const Sparse Kfull = K.selfadjointView<Eigen::Lower>();
  const Sparse Kup = Kfull + Sparse(Cm * Cm.transpose());
  std::printf("%-40s update %7.4f ms  (refactor %7.3f ms, %.0fx)  residual %.1e  factor nonzeros %ld\n",
              "CHOLMOD simplicial LDL^T, rank-2 updown", tu, tf, tf / tu, (Kup * x - b).norm() / b.norm(),
              static_cast<long>(cc.lnz));
  cholmod_free_dense(&X, &cc);
  cholmod_free_sparse(&C, &cc);
  cholmod_free_sparse(&C0, &cc);
  cholmod_free_factor(&L, &cc);
  cholmod_finish(&cc);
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
  const double c = 50.0;
  dyn.newton_blocks(0.0, y.data(), c, K, H);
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
  updown(dyn, K, c, b);
}
