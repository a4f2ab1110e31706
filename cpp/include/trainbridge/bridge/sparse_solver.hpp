#pragma once
// Symmetric positive definite sparse solvers behind one interface: analyse the pattern once,
// factorise when the values change, solve every step without allocating.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include "trainbridge/common/types.hpp"

struct cholmod_common_struct;
struct cholmod_factor_struct;
struct cholmod_dense_struct;

namespace trainbridge::bridge {

class SpdSolver {
 public:
  virtual ~SpdSolver() = default;
  virtual void analyze(const SparseMatrix& a) = 0;
  // Throws SolverError naming `what` if the matrix is not positive definite.
  virtual void factorize(const SparseMatrix& a) = 0;
  // x = A^{-1} b; b and x must not alias; no allocation after the first call.
  virtual void solve(const Vector& b, Vector& x) = 0;
  // x = A^{-1} x in place (the default copies once; CHOLMOD solves in place where it can).
  virtual void solve_in_place(Vector& x);
  // Index (in the matrix's own numbering) of the column where factorisation broke down, or -1.
  virtual Index failed_column() const = 0;
  virtual std::string name() const = 0;
};

// CHOLMOD (SuiteSparse) with its automatic supernodal/simplicial choice and fill-reducing
// ordering; the solve reuses CHOLMOD's workspace (cholmod_solve2).
class CholmodSolver final : public SpdSolver {
 public:
  enum class Mode { automatic, simplicial, supernodal };
  explicit CholmodSolver(Mode mode = Mode::automatic);
  ~CholmodSolver() override;
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  void analyze(const SparseMatrix& a) override;
  void factorize(const SparseMatrix& a) override;
  void solve(const Vector& b, Vector& x) override;
  void solve_in_place(Vector& x) override;
  Index failed_column() const override { return failed_column_; }
  std::string name() const override { return "cholmod"; }
  // Factorise later matrices in their own order (no fill-reducing permutation, no postorder):
  // for a matrix that is already permuted by fill_reducing_permutation(), the solves then need
  // no permutation passes.
  void use_natural_ordering();
  // CHOLMOD's fill-reducing ordering of a (AMD/METIS, postordered): entry k is the original
  // index of the k-th row of the permuted matrix.
  std::vector<int> fill_reducing_permutation(const SparseMatrix& a);
  bool is_supernodal() const;
  // cholmod_solve2 on the factor with reused workspace (what solve() does; named for benchmarks).
  void solve_with_cholmod(const Vector& b, Vector& x);
  double factor_nonzeros() const;

 private:
  cholmod_common_struct* common_ = nullptr;
  cholmod_factor_struct* factor_ = nullptr;
  cholmod_dense_struct* x_ = nullptr;
  cholmod_dense_struct* y_ = nullptr;
  cholmod_dense_struct* e_ = nullptr;
  Vector work_;
  Index n_ = 0;
  Index failed_column_ = -1;
};

// Eigen's simplicial LDL^T: an independent second solver for cross-checks and small models.
class EigenLdltSolver final : public SpdSolver {
 public:
  void analyze(const SparseMatrix& a) override { ldlt_.analyzePattern(a); }
  void factorize(const SparseMatrix& a) override;
  void solve(const Vector& b, Vector& x) override { x = ldlt_.solve(b); }
  Index failed_column() const override { return -1; }
  std::string name() const override { return "eigen_ldlt"; }

 private:
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> ldlt_;
};

// A solver for A seen through a symmetric permutation: it holds a solver of P A P^T (factorised
// by its owner) and solves A x = b by permuting b in and x out.
class PermutedSolver final : public SpdSolver {
 public:
  PermutedSolver(SpdSolver& permuted, std::vector<int> permutation);
  void analyze(const SparseMatrix&) override;
  void factorize(const SparseMatrix&) override;
  void solve(const Vector& b, Vector& x) override;
  Index failed_column() const override;
  std::string name() const override { return inner_.name(); }
  SpdSolver& inner() { return inner_; }

 private:
  SpdSolver& inner_;
  std::vector<int> perm_;  // perm_[k] = original index of permuted row k
  Vector work_;
};

// A solver of A + U U^T (U dense n x r, r small: a low-rank term such as modal damping) from a
// solver of A, by the Woodbury identity
//   (A + U U^T)^{-1} b = y - W (I + U^T W)^{-1} U^T y,   y = A^{-1} b,  W = A^{-1} U.
// W costs r solves with A once; the capacitance I + U^T W is symmetric positive definite (A is) and
// is factorised once (Cholesky). A solve is one solve with A plus 4 n r + r^2 flops; no allocation.
class LowRankUpdatedSolver final : public SpdSolver {
 public:
  // `base` must be factorised and outlive this object.
  LowRankUpdatedSolver(SpdSolver& base, Matrix basis);
  void analyze(const SparseMatrix&) override;
  void factorize(const SparseMatrix&) override;
  void solve(const Vector& b, Vector& x) override;
  void solve_in_place(Vector& x) override;
  Index failed_column() const override { return base_.failed_column(); }
  std::string name() const override { return base_.name() + "+woodbury"; }
  Index rank() const { return r_; }
  // y = U^T x (y of length r) and x += alpha U q, allocation-free.
  void project(const Vector& x, Vector& y) const;
  void add_basis(double alpha, const Vector& q, Vector& x) const;
  // U and W held sparse: when their exact zeros are most of them (modes that each live on one
  // part of the structure, e.g. one span of a chain), the products cost their nonzeros only.
  bool is_sparse() const { return sparse_; }

 private:
  SpdSolver& base_;
  Index r_ = 0;
  bool sparse_ = false;
  Matrix U_, W_;           // dense form
  SparseMatrix Us_, Ws_;   // sparse form
  Eigen::LLT<Matrix> capacitance_;
  Vector z_;
};

std::unique_ptr<SpdSolver> make_solver(const std::string& name);

}  // namespace trainbridge::bridge
