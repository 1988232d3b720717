/**
 * @file ConjugateGradient.h
 * @brief Preconditioned conjugate gradients on Eigen vectors, VTK-free: the stretch's Newton
 * solves and BenchmarkStretch's comparison of preconditioners run this one loop.
 */
#ifndef FoldRemoval_ConjugateGradient_h
#define FoldRemoval_ConjugateGradient_h

#include <Eigen/Core>

namespace foldremoval
{

/// Conjugate gradients on A x = b (multiply(x, y) sets y = A x) with a symmetric positive
/// definite preconditioner (precondition(r, z) sets z), from x = M^-1 b, until
/// |b - A x| <= tolerance |b| (Euclidean norms). Returns false on breakdown (A not positive
/// definite along a search direction) or when the tolerance is not met within
/// maximumIterations; iterations is the number of iterations made (0: the start was enough).
template <class Operator, class Preconditioner>
bool PreconditionedConjugateGradient(const Operator& multiply, const Preconditioner& precondition,
  const Eigen::VectorXd& b, double tolerance, int maximumIterations, Eigen::VectorXd& x,
  int& iterations)
{
  iterations = 0;
  const double target = tolerance * b.norm();
  precondition(b, x);
  Eigen::VectorXd Ap(b.size());
  multiply(x, Ap);
  Eigen::VectorXd r = b - Ap;
  if (r.norm() <= target)
  {
    return true;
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
      return false;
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
        return true;
      }
    }
    precondition(r, z);
    const double rzNext = r.dot(z);
    p = z + (rzNext / rz) * p;
    rz = rzNext;
  }
  return false;
} // PreconditionedConjugateGradient

} // namespace foldremoval

#endif
