/**
 * @file StretchConjugateGradient.h
 * @brief Internal to the stretch: preconditioned conjugate gradients on a symmetric positive
 * definite system, with the reason a solve ended, VTK-free.
 *
 * Used by the stretch's Newton iterations (StretchNewton.cpp) with a multilevel preconditioner
 * or an earlier Cholesky factorization, and by the unit tests of the preconditioners.
 */
#ifndef FoldRemoval_StretchConjugateGradient_h
#define FoldRemoval_StretchConjugateGradient_h

#include <Eigen/Core>

namespace foldremoval
{
namespace stretch
{

/// How a conjugate-gradient solve ended.
enum class KrylovOutcome
{
  Converged,
  Breakdown, ///< the matrix is not positive definite along a search direction
  OutOfIterations
};

/// Conjugate gradients on A x = b (multiply(x, y) sets y = A x) with a symmetric positive
/// definite preconditioner (precondition(r, z) sets z), from x = precondition(b), to the
/// relative residual tolerance; iterations is the number of products with A after the first.
template <class Operator, class Preconditioner>
KrylovOutcome PreconditionedConjugateGradient(const Operator& multiply,
  const Preconditioner& precondition, const Eigen::VectorXd& b, double tolerance,
  int maximumIterations, Eigen::VectorXd& x, int& iterations)
{
  iterations = 0;
  const double target = tolerance * b.norm();
  precondition(b, x);
  Eigen::VectorXd Ap(b.size());
  multiply(x, Ap);
  Eigen::VectorXd r = b - Ap;
  if (r.norm() <= target)
  {
    return KrylovOutcome::Converged;
  }
  // The work vectors live through the whole solve: a fresh vector per iteration would cost a
  // page fault per 4 KB.
  Eigen::VectorXd z(b.size());
  precondition(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (iterations = 1; iterations <= maximumIterations; ++iterations)
  {
    multiply(p, Ap);
    const double pAp = p.dot(Ap);
    if (!(pAp > 0.0))
    {
      return KrylovOutcome::Breakdown;
    }
    const double step = rz / pAp;
    x += step * p;
    r -= step * Ap;
    if (r.norm() <= target)
    {
      // The updated residual drifts from b - A x on ill-conditioned systems: check the true one
      // and go on from it when it is not small enough yet.
      multiply(x, Ap);
      r = b - Ap;
      if (r.norm() <= target)
      {
        return KrylovOutcome::Converged;
      }
    }
    precondition(r, z);
    const double rzNext = r.dot(z);
    p = z + (rzNext / rz) * p;
    rz = rzNext;
  }
  return KrylovOutcome::OutOfIterations;
} // PreconditionedConjugateGradient

} // namespace stretch
} // namespace foldremoval

#endif
