/**
 * @file SparseCholesky.h
 * @brief Sparse SPD factorization through CHOLMOD (supernodal LLT), VTK-free.
 *
 * The only unit that includes CHOLMOD. The symbolic analysis (fill-reducing ordering,
 * supernodes) is done once per sparsity pattern; each numeric factorization then reuses
 * it. A matrix that is not positive definite is reported as a failure, never ignored:
 * supernodal LLT reports NumericalIssue where LDL^T would silently succeed on an
 * indefinite matrix.
 */
#ifndef FoldRemoval_SparseCholesky_h
#define FoldRemoval_SparseCholesky_h

#include <Eigen/SparseCore>

#include <memory>

namespace foldremoval
{

class SparseCholesky
{
public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Symbolic analysis of the pattern of A (only the lower triangle is read).
  void analyzePattern(const Matrix& A);
  /// Numeric factorization of A, which must have the pattern given to analyzePattern.
  /// Returns false when A is not (numerically) positive definite.
  bool factorize(const Matrix& A);
  /// Solves A x = b with the last successful factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  bool isAnalyzed() const { return this->Analyzed; }
  bool isFactorized() const { return this->Factorized; }

private:
  struct Impl;
  std::unique_ptr<Impl> Internal;
  bool Analyzed = false;
  bool Factorized = false;
};

} // namespace foldremoval

#endif
