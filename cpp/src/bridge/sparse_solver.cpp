#include "trainbridge/bridge/sparse_solver.hpp"

#include <cholmod.h>

#include <cstring>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

namespace {
// A CHOLMOD view of the lower triangle of a symmetric Eigen matrix, without copying.
cholmod_sparse view_lower(const SparseMatrix& a) {
  cholmod_sparse v;
  std::memset(&v, 0, sizeof(v));
  v.nrow = static_cast<size_t>(a.rows());
  v.ncol = static_cast<size_t>(a.cols());
  v.nzmax = static_cast<size_t>(a.nonZeros());
  v.p = const_cast<int*>(a.outerIndexPtr());
  v.i = const_cast<int*>(a.innerIndexPtr());
  v.x = const_cast<double*>(a.valuePtr());
  v.nz = nullptr;
  v.stype = -1;  // symmetric, lower part used (the full matrix is stored; CHOLMOD ignores the rest)
  v.itype = CHOLMOD_INT;
  v.xtype = CHOLMOD_REAL;
  v.dtype = CHOLMOD_DOUBLE;
  v.sorted = 1;
  v.packed = 1;
  return v;
}
}  // namespace

CholmodSolver::CholmodSolver(Mode mode) {
  common_ = new cholmod_common;
  cholmod_start(common_);
  common_->print = 0;  // errors are reported through exceptions, never printed
  common_->error_handler = nullptr;
  common_->supernodal = mode == Mode::automatic ? CHOLMOD_AUTO
                        : mode == Mode::simplicial ? CHOLMOD_SIMPLICIAL
                                                   : CHOLMOD_SUPERNODAL;
  common_->final_ll = 1;  // LL' keeps the supernodal factor in its natural form
  common_->quick_return_if_not_posdef = 1;
}

CholmodSolver::~CholmodSolver() {
  if (x_) cholmod_free_dense(&x_, common_);
  if (y_) cholmod_free_dense(&y_, common_);
  if (e_) cholmod_free_dense(&e_, common_);
  if (factor_) cholmod_free_factor(&factor_, common_);
  cholmod_finish(common_);
  delete common_;
}

void CholmodSolver::analyze(const SparseMatrix& a) {
  TB_CHECK_ARG(a.rows() == a.cols(), "solver: matrix must be square, got ", a.rows(), " x ", a.cols());
  TB_CHECK_ARG(a.isCompressed(), "solver: matrix must be compressed");
  if (factor_) cholmod_free_factor(&factor_, common_);
  cholmod_sparse view = view_lower(a);
  factor_ = cholmod_analyze(&view, common_);
  if (!factor_ || common_->status < CHOLMOD_OK)
    throw SolverError(detail::concat("CHOLMOD analysis failed (status ", common_->status, ")"));
  n_ = a.rows();
}

void CholmodSolver::factorize(const SparseMatrix& a) {
  if (!factor_ || a.rows() != n_) analyze(a);
  cholmod_sparse view = view_lower(a);
  failed_column_ = -1;
  const int ok = cholmod_factorize(&view, factor_, common_);
  if (!ok || common_->status == CHOLMOD_NOT_POSDEF || factor_->minor < factor_->n) {
    // minor is the column (in the permuted order) where LL' broke down; map it back.
    if (factor_->minor < factor_->n && factor_->Perm)
      failed_column_ = static_cast<const int*>(factor_->Perm)[factor_->minor];
    throw SolverError(detail::concat("matrix is not positive definite (CHOLMOD status ", common_->status,
                                     ", breakdown at column ", failed_column_, ")"));
  }
  if (common_->status < CHOLMOD_OK)
    throw SolverError(detail::concat("CHOLMOD factorisation failed (status ", common_->status, ")"));
}

void CholmodSolver::solve(const Vector& b, Vector& x) { solve_with_cholmod(b, x); }

void SpdSolver::solve_in_place(Vector& x) {
  const Vector b = x;  // the generic path copies (solvers override it)
  solve(b, x);
}

void CholmodSolver::solve_in_place(Vector& x) {
  solve_with_cholmod(x, x);  // CHOLMOD reads b into its own workspace before it writes X
}

void CholmodSolver::use_natural_ordering() {
  common_->nmethods = 1;
  common_->method[0].ordering = CHOLMOD_NATURAL;
  common_->postorder = 0;
}

std::vector<int> CholmodSolver::fill_reducing_permutation(const SparseMatrix& a) {
  analyze(a);
  const int* p = static_cast<const int*>(factor_->Perm);
  std::vector<int> perm(static_cast<std::size_t>(n_));
  for (Index k = 0; k < n_; ++k) perm[static_cast<std::size_t>(k)] = p ? p[k] : static_cast<int>(k);
  cholmod_free_factor(&factor_, common_);
  return perm;
}

PermutedSolver::PermutedSolver(SpdSolver& permuted, std::vector<int> permutation)
    : inner_(permuted), perm_(std::move(permutation)), work_(static_cast<Index>(perm_.size())) {}

void PermutedSolver::analyze(const SparseMatrix&) {
  throw SolverError("this solver view is factorised by its owner (the bridge integrator)");
}

void PermutedSolver::factorize(const SparseMatrix&) {
  throw SolverError("this solver view is factorised by its owner (the bridge integrator)");
}

void PermutedSolver::solve(const Vector& b, Vector& x) {
  const Index n = static_cast<Index>(perm_.size());
  TB_CHECK_SIZE("solver: right-hand side length", n, b.size());
  if (x.size() != n) x.resize(n);
  for (Index k = 0; k < n; ++k) work_[k] = b[perm_[static_cast<std::size_t>(k)]];
  inner_.solve_in_place(work_);
  for (Index k = 0; k < n; ++k) x[perm_[static_cast<std::size_t>(k)]] = work_[k];
}

Index PermutedSolver::failed_column() const {
  const Index c = inner_.failed_column();
  return c >= 0 ? perm_[static_cast<std::size_t>(c)] : -1;
}

LowRankUpdatedSolver::LowRankUpdatedSolver(SpdSolver& base, Matrix basis)
    : base_(base), U_(std::move(basis)), z_(Vector::Zero(U_.cols())) {
  TB_CHECK_ARG(U_.allFinite(), "low-rank update: the basis is not finite");
  const Index n = U_.rows(), r = U_.cols();
  W_.resize(n, r);
  Vector column(n);
  for (Index j = 0; j < r; ++j) {
    column = U_.col(j);
    base_.solve_in_place(column);
    W_.col(j) = column;
  }
  Matrix cap = U_.transpose() * W_;
  cap = 0.5 * (cap + cap.transpose()).eval();  // symmetric to round-off; Cholesky reads one triangle
  cap.diagonal().array() += 1.0;
  capacitance_.compute(cap);
  TB_CHECK_ARG(capacitance_.info() == Eigen::Success,
               "low-rank update: the capacitance matrix I + U^T A^-1 U is not positive definite");
  r_ = r;
  // Exact zeros only (a mode without entries on a part; A^-1 keeps them zero when A does not
  // couple the parts). A sparse product costs about 3x a dense one per entry: sparse below 1/4.
  const Index nonzeros = (U_.array() != 0.0).count() + (W_.array() != 0.0).count();
  if (n > 0 && r > 0 && static_cast<double>(nonzeros) < 0.25 * 2.0 * static_cast<double>(n * r)) {
    Us_ = U_.sparseView();
    Ws_ = W_.sparseView();
    Us_.makeCompressed();
    Ws_.makeCompressed();
    sparse_ = true;
    U_.resize(0, 0);
    W_.resize(0, 0);
  }
}

void LowRankUpdatedSolver::project(const Vector& x, Vector& y) const {
  if (sparse_) y.noalias() = Us_.transpose() * x;
  else y.noalias() = U_.transpose() * x;
}

void LowRankUpdatedSolver::add_basis(double alpha, const Vector& q, Vector& x) const {
  if (sparse_) x.noalias() += alpha * (Us_ * q);
  else x.noalias() += alpha * (U_ * q);
}

void LowRankUpdatedSolver::analyze(const SparseMatrix&) {
  throw SolverError("this low-rank solver view is set up by its owner (the bridge integrator)");
}

void LowRankUpdatedSolver::factorize(const SparseMatrix&) {
  throw SolverError("this low-rank solver view is set up by its owner (the bridge integrator)");
}

void LowRankUpdatedSolver::solve(const Vector& b, Vector& x) {
  TB_CHECK_SIZE("solver: right-hand side length", U_.rows(), b.size());
  if (x.size() != b.size()) x.resize(b.size());
  x = b;
  solve_in_place(x);
}

void LowRankUpdatedSolver::solve_in_place(Vector& x) {
  base_.solve_in_place(x);
  project(x, z_);
  capacitance_.solveInPlace(z_);
  if (sparse_) x.noalias() -= Ws_ * z_;
  else x.noalias() -= W_ * z_;
}

void CholmodSolver::solve_with_cholmod(const Vector& b, Vector& x) {
  TB_CHECK_SIZE("solver: right-hand side length", n_, b.size());
  if (x.size() != n_) x.resize(n_);
  cholmod_dense rhs;
  std::memset(&rhs, 0, sizeof(rhs));
  rhs.nrow = rhs.d = rhs.nzmax = static_cast<size_t>(n_);
  rhs.ncol = 1;
  rhs.x = const_cast<double*>(b.data());
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  if (y_ && !factor_->is_super) {
    // CHOLMOD's simplicial solve sizes its workspace Y as 4 x n and then reshapes it to 1 x n for a
    // single right-hand side (cholmod_solve.c, ptrans), so the next call would reallocate it; its
    // memory is still 4 n, so the shape it checks for is restored (CHOLMOD 3.0 of SuiteSparse 5.x;
    // the allocation test fails if a later CHOLMOD changes this).
    y_->nrow = y_->d = 4;
  }
  if (!cholmod_solve2(CHOLMOD_A, factor_, &rhs, nullptr, &x_, nullptr, &y_, &e_, common_))
    throw SolverError(detail::concat("CHOLMOD solve failed (status ", common_->status, ")"));
  std::memcpy(x.data(), x_->x, sizeof(double) * static_cast<size_t>(n_));
}

bool CholmodSolver::is_supernodal() const { return factor_ && factor_->is_super; }

double CholmodSolver::factor_nonzeros() const { return common_ ? common_->lnz : 0.0; }

void EigenLdltSolver::factorize(const SparseMatrix& a) {
  ldlt_.factorize(a);
  if (ldlt_.info() != Eigen::Success) throw SolverError("matrix is singular (Eigen LDLT failed)");
  // LDL' succeeds on indefinite matrices; positive definiteness is what the caller assumes.
  if ((ldlt_.vectorD().array() <= 0.0).any()) throw SolverError("matrix is not positive definite (Eigen LDLT)");
}

std::unique_ptr<SpdSolver> make_solver(const std::string& name) {
  if (name == "cholmod") return std::make_unique<CholmodSolver>();
  if (name == "cholmod_simplicial") return std::make_unique<CholmodSolver>(CholmodSolver::Mode::simplicial);
  if (name == "cholmod_supernodal") return std::make_unique<CholmodSolver>(CholmodSolver::Mode::supernodal);
  if (name == "eigen_ldlt") return std::make_unique<EigenLdltSolver>();
  throw InputError(detail::concat("unknown solver '", name, "': expected 'cholmod', 'cholmod_simplicial', 'cholmod_supernodal' or 'eigen_ldlt'"));
}

}  // namespace trainbridge::bridge
