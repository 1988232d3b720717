/**
 * @file ConjugateGradient.h
 * @brief Preconditioned conjugate gradients on Eigen vectors, VTK-free: the stretch's Newton
 * solves and BenchmarkStretch's comparison of preconditioners run this one loop, the Newton
 * solves on the exact (possibly indefinite) stiffness in its truncated (Steihaug) form.
 */
#ifndef FoldRemoval_ConjugateGradient_h
#define FoldRemoval_ConjugateGradient_h

#include <Eigen/Core>

namespace foldremoval
{

/// Why conjugate gradients stopped.
enum class ConjugateGradientStop
{
  Converged,         ///< |b - A x| <= tolerance |b|
  NegativeCurvature, ///< a search direction p with p^T A p <= 0 (or r^T M^-1 r <= 0)
  IterationLimit     ///< maximumIterations made without meeting the tolerance
};

namespace detail
{
/// The loop of PreconditionedConjugateGradient and TruncatedConjugateGradient: with truncate,
/// a preconditioned residual with r^T z <= 0 (the preconditioner not positive definite there)
/// also counts as negative curvature; without it, only p^T A p <= 0 does. residual gets
/// |r| / |b| for the returned x (r the recursively updated residual b - A x).
template <class Operator, class Preconditioner>
ConjugateGradientStop ConjugateGradient(const Operator& multiply,
  const Preconditioner& precondition, const Eigen::VectorXd& b, double tolerance,
  int maximumIterations, bool truncate, Eigen::VectorXd& x, int& iterations, double& residual)
{
  iterations = 0;
  const double bNorm = b.norm();
  const double target = tolerance * bNorm;
  precondition(b, x);
  Eigen::VectorXd Ap(b.size());
  multiply(x, Ap);
  Eigen::VectorXd r = b - Ap;
  residual = bNorm > 0.0 ? r.norm() / bNorm : 0.0;
  if (r.norm() <= target)
  {
    return ConjugateGradientStop::Converged;
  }
  // The work vectors live through the whole solve: a fresh vector per iteration would cost a
  // page fault per 4 KB.
  Eigen::VectorXd z(b.size());
  precondition(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (iterations = 1; iterations <= maximumIterations; ++iterations)
  {
    if (truncate && !(rz > 0.0))
    {
      --iterations; // the direction's product was not formed
      return ConjugateGradientStop::NegativeCurvature;
    }
    multiply(p, Ap);
    const double pAp = p.dot(Ap);
    if (!(pAp > 0.0))
    {
      return ConjugateGradientStop::NegativeCurvature;
    }
    const double step = rz / pAp;
    x += step * p;
    r -= step * Ap;
    residual = r.norm() / bNorm;
    if (r.norm() <= target)
    {
      // The updated residual drifts from b - A x on ill-conditioned systems: check the true one
      // and go on from it when it is not small enough yet.
      multiply(x, Ap);
      r = b - Ap;
      residual = r.norm() / bNorm;
      if (r.norm() <= target)
      {
        return ConjugateGradientStop::Converged;
      }
    }
    precondition(r, z);
    const double rzNext = r.dot(z);
    p = z + (rzNext / rz) * p;
    rz = rzNext;
  }
  iterations = maximumIterations;
  return ConjugateGradientStop::IterationLimit;
} // ConjugateGradient
} // namespace detail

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
  double residual = 0.0;
  return detail::ConjugateGradient(multiply, precondition, b, tolerance, maximumIterations, false,
           x, iterations, residual) == ConjugateGradientStop::Converged;
}

/// Truncated conjugate gradients (Steihaug; truncated Newton) for a Newton step on a symmetric
/// matrix that may be indefinite: the iterations of PreconditionedConjugateGradient, which at
/// the first direction of non-positive curvature stop and leave x at the iterate so far (the
/// start M^-1 b, the preconditioned steepest-descent direction, when it is the first
/// direction). The iterate so far minimises the quadratic model over the start plus the
/// directions searched, all of positive curvature; the caller checks that it descends (b^T x > 0
/// for a gradient -b), which CG from a non-zero start does not guarantee. residual gets the
/// relative linear residual |b - A x| / |b| of the returned x (the recursively updated one),
/// by which the caller judges an iterate stopped early.
template <class Operator, class Preconditioner>
ConjugateGradientStop TruncatedConjugateGradient(const Operator& multiply,
  const Preconditioner& precondition, const Eigen::VectorXd& b, double tolerance,
  int maximumIterations, Eigen::VectorXd& x, int& iterations, double& residual)
{
  return detail::ConjugateGradient(
    multiply, precondition, b, tolerance, maximumIterations, true, x, iterations, residual);
}

} // namespace foldremoval

#endif
