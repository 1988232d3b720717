/**
 * @file SparseCholesky.h
 * @brief Sparse SPD factorization through CHOLMOD (supernodal LLT), VTK-free.
 *
 * The only unit that includes CHOLMOD. The symbolic analysis (fill-reducing ordering,
 * supernodes) is done once per sparsity pattern; each numeric factorization then reuses
 * it. A matrix that is not positive definite is reported as a failure, never ignored:
 * supernodal LLT reports NumericalIssue where LDL^T would silently succeed on an
 * indefinite matrix.
 *
 * When OpenBLAS is the BLAS, factorizations and solves of fewer than 100,000 rows run it on one
 * thread (its thread count is restored after each call): its idle threads poll for work
 * after a threaded call, which on small matrices cost more CPU time than the threads saved.
 */
#ifndef FoldRemoval_SparseCholesky_h
#define FoldRemoval_SparseCholesky_h

#include <Eigen/SparseCore>

#include <memory>

namespace foldremoval
{

/// OpenBLAS's thread count when OpenBLAS is the BLAS loaded, else 0.
int BlasThreadCount();
/// Sets OpenBLAS's thread count (threads > 0; nothing without OpenBLAS).
void SetBlasThreadCount(int threads);

/// Limits OpenBLAS to one thread while it lives (when active), and restores its thread count
/// afterwards. After a threaded call OpenBLAS's idle threads keep polling for work
/// (sched_yield) for a while; on the small matrices of the multilevel solve's coarsest level,
/// factorized and solved between the stretch's own two-thread products, that polling took a
/// fifth of the process's CPU time on 100k points and gained nothing
/// (Documentation/Performance.md, "Quasistatic Stretch on smooth sheets").
class BlasThreadLimit
{
public:
  explicit BlasThreadLimit(bool active);
  ~BlasThreadLimit();
  BlasThreadLimit(const BlasThreadLimit&) = delete;
  BlasThreadLimit& operator=(const BlasThreadLimit&) = delete;

private:
  int Previous = 0;
  bool Limited = false;
};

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
  /// BlasThreadCount() during the last factorize or solve.
  int lastCallBlasThreads() const { return this->LastCallBlasThreads; }

private:
  struct Impl;
  std::unique_ptr<Impl> Internal;
  bool Analyzed = false;
  bool Factorized = false;
  mutable int LastCallBlasThreads = 0;
};

} // namespace foldremoval

#endif
