#include "StretchNewton.h"

#include "ConjugateGradient.h"
#include "SparseCholesky.h"
#include "StretchMultilevel.h"

#include <algorithm>
#include <cmath>

namespace foldremoval
{
namespace stretch
{
namespace
{
/// Damping beyond this ends the step's iterations (the step is refined).
constexpr double MaximumDamping = 1e8;
/// Conjugate-gradient iterations allowed with a reused factorization before refactorizing.
constexpr int MaximumKrylovIterations = 30;
/// After the exact stiffness failed at residual r, projected stiffnesses are used until the
/// residual is below this fraction of r (the projected iteration converges only linearly).
constexpr double ExactRetryResidualDrop = 0.1;
/// Conjugate-gradient iterations allowed with the multilevel preconditioner.
constexpr int MaximumMultilevelIterations = 300;
/// A multilevel solve on the exact stiffness stopped by negative curvature or the iteration
/// limit gives the Newton direction (truncated Newton) only when its relative linear residual
/// is at most this, the loosest forcing term: an iterate stopped in the first CG iterations, far
/// from equilibrium, is little more than a preconditioned gradient, and the projected
/// stiffness gives the better step there.
constexpr double MaximumTruncatedResidual = 0.1;
/// Largest relative linear residual asked of conjugate gradients (the inexact Newton forcing
/// term while the force residual r is above it): with the multilevel preconditioner, and with
/// a reused factorization, where a Newton iteration costs an assembly and often a
/// factorization.
constexpr double MaximumForcing = 0.1;
constexpr double MaximumReuseForcing = 1e-2;
/// No linear solve is asked for a linear residual below this fraction of the tolerance (with
/// the multilevel preconditioner, and with a reused factorization): the step then brings the
/// force residual below the tolerance, with room for its quadratic term. A reused
/// factorization's few extra iterations are cheap, and its small meshes' results stay exact to
/// 1e-10 (the patch and quadratic-convergence tests).
constexpr double FinalForcingShare = 0.5;
constexpr double FinalReuseForcingShare = 0.1;
/// Energy rises below this fraction of the summed terms are round-off (up to
/// EnergyRoundOffTerms terms; the round-off of a sum grows like the square root of its number
/// of terms, so larger meshes allow sqrt(terms / EnergyRoundOffTerms) times as much).
constexpr double EnergyRoundOff = 4e-15;
constexpr double EnergyRoundOffTerms = 1e4;
/// A Newton step whose predicted energy decrease is below this many round-offs of the energy
/// is negligible (see RoundOffResidualFactor).
constexpr double NegligibleSlopeFactor = 1e-3;

/// The state of one load step's Newton iterations.
struct NewtonIterate
{
  HessianMode Mode = HessianMode::Exact; ///< the element stiffnesses of this iteration
  double ExactFailedAt = Infinity;       ///< the residual at which the exact matrix failed
  bool Projected = false;                ///< since the exact matrix failed at ExactFailedAt
  double Residual = Infinity;
  bool LastStepNegligible = false; ///< the last step could not change the energy
  EnergyValue Energy;
  Eigen::VectorXd G; ///< the free dofs' gradient
  std::vector<Eigen::Vector3d> ReferenceNormals;
};

/// The gradient and stiffness at u, exact unless the exact matrix failed earlier in this step
/// and the residual has not dropped ExactRetryResidualDrop-fold since: the retry rule reads
/// this state's residual, so the gradient alone is assembled first. Records the residual and
/// energy.
void AssembleIteration(Problem& P, NewtonContext& ctx, const Eigen::VectorXd& u,
  double loadFraction, const Inertia* inertia, int iteration, NewtonIterate& it,
  StretchStepLog& log)
{
  it.Mode = HessianMode::Exact;
  const Clock::time_point t0 = Clock::now();
  if (it.Projected)
  {
    Assemble(P, u, loadFraction, inertia, HessianMode::Exact, ctx.Gradient, nullptr, ctx.Bending);
    it.Projected = FreePart(P, ctx.Gradient).norm() / LoadScale(P, ctx.Gradient, loadFraction) >=
      ExactRetryResidualDrop * it.ExactFailedAt;
    it.Mode = it.Projected ? HessianMode::Projected : HessianMode::Exact;
  }
  it.Energy =
    Assemble(P, u, loadFraction, inertia, it.Mode, ctx.Gradient, &ctx.BaseValues, ctx.Bending);
  log.AssemblySeconds += SecondsSince(t0);
  it.G = FreePart(P, ctx.Gradient);
  it.Residual = it.G.norm() / LoadScale(P, ctx.Gradient, loadFraction);
  log.ResidualHistory.push_back(it.Residual);
  log.EnergyHistory.push_back(it.Energy.Total);
  log.Iterations = iteration;
  log.Residual = it.Residual;
  log.Energy = it.Energy.Total;
} // AssembleIteration

/// Whether the iterations end at this state: converged, aborted by the progress callback, out
/// of iterations, or (cannot happen from an accepted state) an infinite energy.
bool StepFinished(
  NewtonContext& ctx, const NewtonIterate& it, int iteration, StretchStepLog& log, bool& converged)
{
  if (!std::isfinite(it.Energy.Total))
  {
    return true;
  }
  if (ctx.Progress && *ctx.Progress && !(*ctx.Progress)(ctx.ProgressFraction))
  {
    ctx.Aborted = true;
    return true;
  }
  if (it.Residual <= ctx.Tolerance)
  {
    converged = true;
    return true;
  }
  // The force residual is a sum of element forces that cancel at equilibrium, so it cannot be
  // computed more finely than their round-off, which on large noisy sheets lies above the
  // tolerance. A residual near the tolerance after a step that could not change the energy is
  // that floor: converged.
  if (it.LastStepNegligible && it.Residual <= RoundOffResidualFactor * ctx.Tolerance)
  {
    converged = true;
    log.RoundOffLimited = true;
    return true;
  }
  return iteration >= ctx.MaximumIterations;
} // StepFinished

/// The triangle normals at u, against which the line search detects flipped triangles.
void SetReferenceNormals(
  const Problem& P, const Eigen::VectorXd& u, NewtonIterate& it, StretchStepLog& log)
{
  const Clock::time_point t0 = Clock::now();
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    it.ReferenceNormals[t] = TriangleNormal(P, u, t);
  }
  log.LineSearchSeconds += SecondsSince(t0);
} // SetReferenceNormals

/// The relative damping eps of a solve: near the solution it falls with the squared residual;
/// once this iteration had to raise it, the raised value applies.
double DampingFor(const NewtonContext& ctx, double residual, int dampingIncreases)
{
  return dampingIncreases == 0
    ? std::max(ctx.DampingFloor, std::min(ctx.AdaptiveDamping, residual * residual))
    : std::max(ctx.DampingFloor, ctx.AdaptiveDamping);
}

/// The matrix values: the undamped stiffness plus eps times the damping diagonal.
void SetDampedMatrix(Problem& P, const NewtonContext& ctx, double eps)
{
  double* values = P.Matrix.valuePtr();
  std::copy(ctx.BaseValues.begin(), ctx.BaseValues.end(), values);
  for (int c = 0; c < P.NumberOfFree; ++c)
  {
    values[P.DiagonalSlot[c]] += eps * P.DampingDiagonal[c];
  }
}

/// Inexact Newton: the linear residual relative to the force residual r, min(forcing cap, r),
/// keeps the convergence quadratic; near the end the step need only bring the force residual
/// below the tolerance, so no linear solve is asked for more than FinalForcingShare of it.
double KrylovTolerance(const NewtonContext& ctx, double residual)
{
  return std::max(std::min(ctx.Multilevel ? MaximumForcing : MaximumReuseForcing, residual),
    (ctx.Multilevel ? FinalForcingShare : FinalReuseForcingShare) * ctx.Tolerance / residual);
}

/// After a multilevel solve on the exact stiffness of more than ctx.FactorizeAfterKrylov
/// iterations: this level's later solves use Cholesky factorizations (the pattern analysed
/// here, once, its time counted in the step's FactorizationSeconds: the step log has no
/// analysis column), when the analysis succeeds. Only exact solves count: they come near the
/// equilibrium, where one factorization serves several Newton iterations; the projected
/// iterations before them change the matrix too much for that.
void HandSlowSolvesToFactorizations(
  Problem& P, NewtonContext& ctx, bool exact, int krylov, StretchStepLog& log)
{
  if (!exact || ctx.FactorizeAfterKrylov <= 0 || krylov <= ctx.FactorizeAfterKrylov)
  {
    return;
  }
  if (!ctx.Cholesky->isAnalyzed())
  {
    const Clock::time_point t0 = Clock::now();
    ctx.Cholesky->analyzePattern(P.Matrix);
    log.FactorizationSeconds += SecondsSince(t0);
  }
  if (ctx.Cholesky->isAnalyzed())
  {
    ctx.Multilevel = nullptr;
    ctx.RefactorizeNext = true;
  }
}

/// Conjugate gradients with the multilevel preconditioner (which refreshes its coarse levels
/// when due). False on a breakdown or a direction that does not descend: the matrix is not
/// positive definite, as for a failed factorization. On the exact stiffness (truncate) the
/// solve stops at the first direction of negative curvature, and its iterate so far, there or
/// at the iteration limit, is the direction when its linear residual is within
/// MaximumTruncatedResidual and it descends.
bool SolveMultilevel(Problem& P, NewtonContext& ctx, const Eigen::VectorXd& g, double tolerance,
  bool truncate, Eigen::VectorXd& dx, StretchStepLog& log)
{
  auto multiply = [&P](const Eigen::VectorXd& x, Eigen::VectorXd& y)
  { P.Product.Multiply(P.Matrix, x, y); };
  MultilevelPreconditioner& multilevel = *ctx.Multilevel;
  const Clock::time_point t0 = Clock::now();
  int krylov = 0;
  bool haveDirection = false;
  const int factorizationsBefore = multilevel.Factorizations;
  const double factorizationSecondsBefore = multilevel.FactorizationSeconds;
  if (multilevel.SetMatrix(P.Matrix))
  {
    double linearResidual = 1.0;
    const ConjugateGradientStop stop = truncate
      ? TruncatedConjugateGradient(multiply, multilevel, -g, tolerance, MaximumMultilevelIterations,
          dx, krylov, linearResidual)
      : (PreconditionedConjugateGradient(
           multiply, multilevel, -g, tolerance, MaximumMultilevelIterations, dx, krylov)
            ? ConjugateGradientStop::Converged
            : ConjugateGradientStop::IterationLimit);
    // Truncated (Steihaug), at negative curvature or out of iterations, the iterate so far is
    // the direction when it is an inexact Newton step.
    const bool truncated = stop != ConjugateGradientStop::Converged && truncate &&
      linearResidual <= MaximumTruncatedResidual;
    haveDirection = (stop == ConjugateGradientStop::Converged || truncated) && g.dot(dx) < 0.0;
    log.TruncatedSolves += haveDirection && truncated ? 1 : 0;
  }
  const double coarseSeconds = multilevel.FactorizationSeconds - factorizationSecondsBefore;
  log.FactorizationSeconds += coarseSeconds;
  log.SolveSeconds += SecondsSince(t0) - coarseSeconds;
  log.KrylovIterations += krylov;
  log.KrylovHistory.back() += krylov;
  log.CoarseFactorizations += multilevel.Factorizations - factorizationsBefore;
  log.PreconditionerLevels = static_cast<int>(multilevel.Levels.size());
  // A coarsest matrix that was not positive definite is formed again from the next matrix
  // (projected or damped after this failure); otherwise only after many iterations.
  multilevel.RefreshCoarse =
    !multilevel.Coarse.isFactorized() || krylov > MultilevelPreconditioner::RefreshAfterIterations;
  HandSlowSolvesToFactorizations(P, ctx, truncate, krylov, log);
  return haveDirection;
} // SolveMultilevel

/// Conjugate gradients preconditioned by the last factorization (of an earlier matrix). False
/// when they fail or do not descend; the next solve refactorizes after a failure or many
/// iterations.
bool SolveWithReusedFactorization(Problem& P, NewtonContext& ctx, const Eigen::VectorXd& g,
  double tolerance, Eigen::VectorXd& dx, StretchStepLog& log)
{
  auto multiply = [&P](const Eigen::VectorXd& x, Eigen::VectorXd& y)
  { P.Product.Multiply(P.Matrix, x, y); };
  const Clock::time_point t0 = Clock::now();
  int krylov = 0;
  bool haveDirection = PreconditionedConjugateGradient(
    multiply, [&ctx](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = ctx.Cholesky->solve(r); },
    -g, tolerance, MaximumKrylovIterations, dx, krylov);
  haveDirection = haveDirection && g.dot(dx) < 0.0;
  log.SolveSeconds += SecondsSince(t0);
  log.KrylovIterations += krylov;
  log.KrylovHistory.back() += krylov;
  log.ReusedFactorizations += haveDirection ? 1 : 0;
  ctx.RefactorizeNext = !haveDirection || krylov > MaximumKrylovIterations / 2;
  return haveDirection;
} // SolveWithReusedFactorization

/// A fresh Cholesky factorization and its solve. False when the matrix is not positive
/// definite.
bool SolveWithNewFactorization(Problem& P, NewtonContext& ctx, const Eigen::VectorXd& g,
  Eigen::VectorXd& dx, StretchStepLog& log)
{
  Clock::time_point t0 = Clock::now();
  const bool factorized = ctx.Cholesky->factorize(P.Matrix);
  log.FactorizationSeconds += SecondsSince(t0);
  ++log.Factorizations;
  ctx.RefactorizeNext = false;
  if (factorized)
  {
    t0 = Clock::now();
    dx = ctx.Cholesky->solve(-g);
    log.SolveSeconds += SecondsSince(t0);
  }
  return factorized;
} // SolveWithNewFactorization

/// The Newton direction dx of the damped matrix: multilevel-preconditioned conjugate gradients
/// on a level with a coarser one, else a reused factorization first (cheap when the stiffness
/// changed little) and a fresh one when that fails. False when the matrix is not positive
/// definite (with exact, the matrix of exact element stiffnesses: then the multilevel solve is
/// truncated at negative curvature and fails only when its iterate does not descend).
bool SolveForDirection(Problem& P, NewtonContext& ctx, const Eigen::VectorXd& g, double residual,
  bool exact, Eigen::VectorXd& dx, StretchStepLog& log)
{
  const double tolerance = KrylovTolerance(ctx, residual);
  if (ctx.LastRightHandSide)
  {
    *ctx.LastRightHandSide = -g;
  }
  if (ctx.Multilevel)
  {
    return SolveMultilevel(P, ctx, g, tolerance, exact, dx, log);
  }
  if (ctx.ReuseFactorization && ctx.Cholesky->isFactorized() && !ctx.RefactorizeNext &&
    SolveWithReusedFactorization(P, ctx, g, tolerance, dx, log))
  {
    return true;
  }
  return SolveWithNewFactorization(P, ctx, g, dx, log);
} // SolveForDirection

/// After a failed exact solve: projected element stiffnesses for this iteration and, until the
/// residual has dropped, the next ones.
void SwitchToProjected(Problem& P, NewtonContext& ctx, const Eigen::VectorXd& u,
  double loadFraction, const Inertia* inertia, NewtonIterate& it, StretchStepLog& log)
{
  it.Mode = HessianMode::Projected;
  it.ExactFailedAt = it.Residual;
  it.Projected = true;
  const Clock::time_point t0 = Clock::now();
  Eigen::VectorXd unusedGradient;
  Assemble(P, u, loadFraction, inertia, it.Mode, unusedGradient, &ctx.BaseValues, ctx.Bending);
  log.AssemblySeconds += SecondsSince(t0);
}

/// After a failed solve or line search: ten times the damping (at least 1e-6).
void RaiseDamping(NewtonContext& ctx, int& dampingIncreases, StretchStepLog& log)
{
  ctx.AdaptiveDamping = std::max(10.0 * ctx.AdaptiveDamping, 1e-6);
  ++dampingIncreases;
  ++log.DampingIncreases;
}

struct LineSearchResult
{
  bool Accepted = false;
  bool Barrier = false; ///< a trial state had infinite energy (collapse or flip)
  double Alpha = 1.0;   ///< the accepted fraction of the step
};

/// Armijo back-tracking on the potential along dx from u into trial (at most 40 halvings),
/// with an allowance for the energy's round-off. Also records whether the step's predicted
/// energy change is negligible against that round-off.
LineSearchResult LineSearch(const Problem& P, const Eigen::VectorXd& u, const Eigen::VectorXd& dx,
  double loadFraction, const Inertia* inertia, NewtonIterate& it, Eigen::VectorXd& trial,
  StretchStepLog& log)
{
  const Clock::time_point t0 = Clock::now();
  const double slope = it.G.dot(dx);
  const double terms =
    static_cast<double>(P.Triangles.rows() + (P.Rigidity > 0.0 ? P.Hinges.size() : 0));
  const double roundOff = EnergyRoundOff * std::sqrt(std::max(1.0, terms / EnergyRoundOffTerms));
  it.LastStepNegligible = -slope <= NegligibleSlopeFactor * roundOff * it.Energy.Magnitude;
  const EnergyValue& energy = it.Energy;
  trial = u;
  LineSearchResult result;
  double alpha = 1.0;
  for (int ls = 0; ls < 40 && slope < 0.0; ++ls, alpha *= 0.5)
  {
    for (std::size_t d = 0; d < P.FreeIndex.size(); ++d)
    {
      if (P.FreeIndex[d] >= 0)
      {
        trial[d] = u[d] + alpha * dx[P.FreeIndex[d]];
      }
    }
    const EnergyValue e = EvaluatePotential(P, trial, loadFraction, inertia, &it.ReferenceNormals);
    if (!std::isfinite(e.Total))
    {
      result.Barrier = true;
      ++log.LineSearchBacktracks;
      continue;
    }
    if (e.Total <=
      energy.Total + 1e-4 * alpha * slope + roundOff * std::max(energy.Magnitude, e.Magnitude))
    {
      result.Accepted = true;
      break;
    }
    ++log.LineSearchBacktracks;
  }
  result.Alpha = alpha;
  log.LineSearchSeconds += SecondsSince(t0);
  return result;
} // LineSearch

/// Records an accepted step and adapts the damping to its length: a tenth after a full step,
/// four times after one cut below 1/8.
void AcceptStep(NewtonContext& ctx, const NewtonIterate& it, double alpha, StretchStepLog& log)
{
  log.StepLengthHistory.back() = alpha;
  log.ProjectedIterations += it.Mode == HessianMode::Projected ? 1 : 0;
  log.ProjectedHistory.back() = it.Mode == HessianMode::Projected ? 1 : 0;
  if (alpha == 1.0)
  {
    ctx.AdaptiveDamping = std::max(ctx.DampingFloor, 0.1 * ctx.AdaptiveDamping);
  }
  else if (alpha < 0.125)
  {
    ctx.AdaptiveDamping *= 4.0;
  }
}

/// One Newton iteration's step from u: solve, line search, and on failure projected
/// stiffnesses (once) or more damping, until a step is accepted or the damping exceeds
/// MaximumDamping. False when no step was taken.
bool TryStep(Problem& P, NewtonContext& ctx, Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, NewtonIterate& it, StretchStepLog& log)
{
  log.StepLengthHistory.push_back(0.0);
  log.DampingHistory.push_back(0.0);
  log.KrylovHistory.push_back(0);
  log.ProjectedHistory.push_back(0);
  log.IterationSecondsHistory.push_back(0.0);
  int dampingIncreases = 0;
  while (ctx.AdaptiveDamping <= MaximumDamping)
  {
    const double eps = DampingFor(ctx, it.Residual, dampingIncreases);
    log.DampingHistory.back() = eps;
    SetDampedMatrix(P, ctx, eps);
    Eigen::VectorXd dx;
    if (!SolveForDirection(P, ctx, it.G, it.Residual, it.Mode == HessianMode::Exact, dx, log))
    {
      ++log.FactorizationFailures;
      if (it.Mode == HessianMode::Exact)
      {
        SwitchToProjected(P, ctx, u, loadFraction, inertia, it, log);
      }
      else
      {
        RaiseDamping(ctx, dampingIncreases, log);
      }
      continue;
    }
    Eigen::VectorXd trial;
    const LineSearchResult search = LineSearch(P, u, dx, loadFraction, inertia, it, trial, log);
    if (!search.Accepted)
    {
      ctx.BarrierBlocked = search.Barrier;
      RaiseDamping(ctx, dampingIncreases, log);
      continue;
    }
    u.swap(trial);
    AcceptStep(ctx, it, search.Alpha, log);
    return true;
  }
  return false;
} // TryStep
} // namespace

//------------------------------------------------------------------------------
bool SolveStep(Problem& P, NewtonContext& ctx, Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, StretchStepLog& log)
{
  const Clock::time_point stepStart = Clock::now();
  ctx.BaseValues.resize(P.Matrix.nonZeros());
  // The assembly's second thread sums into the matrix's values, which SetDampedMatrix
  // overwrites before every solve (so no third copy of the values is held).
  ctx.Bending.ValuesScratch = P.Matrix.valuePtr();
  ctx.BarrierBlocked = false;
  NewtonIterate it;
  it.ReferenceNormals.resize(P.Triangles.rows());
  bool converged = false;
  for (int iteration = 0;; ++iteration)
  {
    const Clock::time_point iterationStart = Clock::now();
    AssembleIteration(P, ctx, u, loadFraction, inertia, iteration, it, log);
    if (StepFinished(ctx, it, iteration, log, converged))
    {
      break;
    }
    SetReferenceNormals(P, u, it, log);
    const bool stepped = TryStep(P, ctx, u, loadFraction, inertia, it, log);
    log.IterationSecondsHistory.back() = SecondsSince(iterationStart);
    if (!stepped)
    {
      break;
    }
  }
  // The matrix holds the last assembled stiffness again, damped as its solve would be.
  ctx.Bending.ValuesScratch = nullptr;
  if (std::isfinite(it.Energy.Total))
  {
    SetDampedMatrix(P, ctx, DampingFor(ctx, it.Residual, 0));
  }
  log.Converged = converged;
  log.TotalSeconds = SecondsSince(stepStart);
  return converged;
}

} // namespace stretch
} // namespace foldremoval
