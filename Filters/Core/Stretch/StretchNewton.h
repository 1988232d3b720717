/**
 * @file StretchNewton.h
 * @brief Internal to the stretch: Newton-Raphson for the equilibrium of one load step, with
 * exact-then-projected stiffness, adaptive Levenberg-Marquardt damping, inexact linear solves
 * (a reused Cholesky factorization or the multilevel preconditioner for conjugate gradients,
 * truncated at negative curvature on the exact stiffness) and an Armijo line search on the
 * potential, VTK-free.
 *
 * See Documentation/Design/Stretch.md, sections "Stiffness", "Damping", "Linear solves",
 * "Line search" and "Convergence".
 *
 * @sa StretchAssembly.h, StretchMultilevel.h, SparseCholesky.h
 */
#ifndef FoldRemoval_StretchNewton_h
#define FoldRemoval_StretchNewton_h

#include "StretchAssembly.h"

#include <vector>

namespace foldremoval
{
class SparseCholesky;

namespace stretch
{
struct MultilevelPreconditioner;

/// Relative Levenberg-Marquardt damping at the start of a run and after a refined step.
constexpr double InitialDamping = 1e-3;
/// Convergence to round-off: a residual within RoundOffResidualFactor x Tolerance counts as
/// converged when the last Newton step's predicted energy decrease was negligible against the
/// round-off of the energy (see SolveStep).
constexpr double RoundOffResidualFactor = 100.0;

/// What the Newton iterations keep from one load step to the next.
struct NewtonContext
{
  SparseCholesky* Cholesky = nullptr;
  MultilevelPreconditioner* Multilevel = nullptr; ///< when set, used instead of factorizations
  /// When positive: a multilevel solve on the exact stiffness that needed more
  /// conjugate-gradient iterations than this clears Multilevel, so that this level's later
  /// solves use Cholesky factorizations.
  int FactorizeAfterKrylov = 0;
  double Tolerance = 1e-8;
  int MaximumIterations = 50;
  double DampingFloor = 1e-12;
  double AdaptiveDamping = InitialDamping;
  bool ReuseFactorization = true;
  bool RefactorizeNext = false;
  const StretchProgressCallback* Progress = nullptr;
  double ProgressFraction = 0.0;
  std::vector<double> BaseValues; ///< the undamped stiffness values
  BendingAssembly Bending;        ///< work space of the assembly's bending terms
  Eigen::VectorXd Gradient;       ///< at the returned state
  bool Aborted = false;
  bool BarrierBlocked = false; ///< the last failure was a line search stopped by the barrier
  Eigen::VectorXd* LastRightHandSide = nullptr; ///< when set, gets each linear solve's (benchmarks)
};

/// Newton-Raphson for one load step from u (constrained dofs already at their values): true
/// when it converged; u is the last accepted iterate either way. Fills the log's counts,
/// times and histories.
bool SolveStep(Problem& P, NewtonContext& ctx, Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, StretchStepLog& log);

} // namespace stretch
} // namespace foldremoval

#endif
