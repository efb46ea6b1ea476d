#include "supernodal_llt.hpp"

#include <cholmod.h>

#include <stdexcept>

namespace jamrheo::integrate::detail {

struct SupernodalLLT::Impl {
  cholmod_common c{};
  cholmod_factor* L = nullptr;
  Impl() {
    cholmod_start(&c);
    c.print = 0;  // a matrix that is not positive definite is reported by the return value
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_METIS;
    c.postorder = 1;
    c.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~Impl() {
    if (L) cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

namespace {

/// K as CHOLMOD's compressed-column view of its lower triangle (no copy).
cholmod_sparse view(const Eigen::SparseMatrix<double>& K) {
  if (!K.isCompressed()) throw std::logic_error("SupernodalLLT: the matrix must be compressed");
  cholmod_sparse A{};
  A.nrow = static_cast<std::size_t>(K.rows());
  A.ncol = static_cast<std::size_t>(K.cols());
  A.nzmax = static_cast<std::size_t>(K.nonZeros());
  A.p = const_cast<int*>(K.outerIndexPtr());
  A.i = const_cast<int*>(K.innerIndexPtr());
  A.x = const_cast<double*>(K.valuePtr());
  A.stype = -1;
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  return A;
}

}  // namespace

SupernodalLLT::SupernodalLLT() : impl_(std::make_unique<Impl>()) {}
SupernodalLLT::~SupernodalLLT() = default;

void SupernodalLLT::analyze(const Eigen::SparseMatrix<double>& K) {
  auto& m = *impl_;
  if (m.L) cholmod_free_factor(&m.L, &m.c);
  cholmod_sparse A = view(K);
  m.L = cholmod_analyze(&A, &m.c);
  if (!m.L) throw std::runtime_error("CHOLMOD: the analysis of the Newton matrix failed (out of memory?)");
}

bool SupernodalLLT::factorize(const Eigen::SparseMatrix<double>& K) {
  auto& m = *impl_;
  if (!m.L) analyze(K);
  cholmod_sparse A = view(K);
  cholmod_factorize(&A, m.L, &m.c);
  if (m.c.status == CHOLMOD_OUT_OF_MEMORY) throw std::runtime_error("CHOLMOD: out of memory in the factorisation");
  return m.c.status != CHOLMOD_NOT_POSDEF && m.L->minor == m.L->n;
}

void SupernodalLLT::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  auto& m = *impl_;
  cholmod_dense B{};
  B.nrow = static_cast<std::size_t>(b.size());
  B.ncol = 1;
  B.nzmax = B.nrow;
  B.d = B.nrow;
  B.x = const_cast<double*>(b.data());
  B.xtype = CHOLMOD_REAL;
  B.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* X = cholmod_solve(CHOLMOD_A, m.L, &B, &m.c);
  if (!X) throw std::runtime_error("CHOLMOD: the solve failed (out of memory?)");
  x = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(X->x), b.size());
  cholmod_free_dense(&X, &m.c);
}

long SupernodalLLT::nonzeros() const {
  const auto* L = impl_->L;
  return L && L->is_super ? static_cast<long>(L->xsize) : 0;
}

}  // namespace jamrheo::integrate::detail
