/**
 * @file StretchLoadPath.h
 * @brief Internal to the stretch: the load path of one mesh level (uniform load steps with
 * predictors, step refinement and the automatic stop), the final state of a level solved from
 * a coarser level's, and the field outputs, VTK-free.
 *
 * See Documentation/Design/Stretch.md, sections "Load path", "Automatic stop" and
 * "Multilevel solve".
 *
 * @sa StretchNewton.h, QuasistaticSolver.cpp (RunLevel, which calls these)
 */
#ifndef FoldRemoval_StretchLoadPath_h
#define FoldRemoval_StretchLoadPath_h

#include "StretchMultilevel.h"
#include "StretchNewton.h"

#include <functional>
#include <limits>
#include <sstream>
#include <vector>

namespace foldremoval
{
struct MeshCoarsening;

namespace stretch
{

/// Settings of one level of the multilevel solve.
struct LevelSettings
{
  int Depth = 0; ///< 0 = the caller's mesh
  /// PrescribedStretch: the band shift of the finest level (mm), so that every level pulls alike.
  double BandShift = std::numeric_limits<double>::quiet_NaN();
  /// Stop window above StopStretch, in units of (StopStretch - 1): stop at or above Low, re-solve
  /// when above High, aiming at Aim. A coarse level aims inside the finest level's window, so
  /// that the finer mesh's own statistic, which differs a little, usually lands in it at once.
  double StopLow = 0.0, StopAim = 0.0, StopHigh = 0.25;
  double FinestArea = 0.0; ///< rest area of the finest mesh (coarser levels)
  /// Nested iteration below: a finer level decides the stop itself at the uniform load steps,
  /// so this level stops at its first uniform step at or above the threshold (no re-solve
  /// inside a window) and, when it has a coarser level, is solved nested from it too.
  bool UniformStop = false;
};

/// What a finer level takes from a coarser one besides its result.
struct LevelOutcome
{
  double FinalDamping = InitialDamping;
  std::vector<int> FreeIndex; ///< the level's free dof numbering
  /// The levels of the level's multilevel preconditioner (empty when it was solved directly),
  /// finest first: a finer level's preconditioner continues with them.
  std::vector<ProlongationLevel> Hierarchy;
  std::vector<double> AcceptedLoads, AcceptedPercentiles, AcceptedSeparations;
};

/// The accepted state of a level.
struct LevelState
{
  Eigen::VectorXd U;
  double Lambda = 0.0;
  double Percentile = 1.0;
  int AcceptedSteps = 0;
};

/// The load path on this mesh alone: uniform increments from rest with predictors, step
/// refinement and the stop rule. Appends to result's log and time steps, sets its status when
/// the run was aborted or a step did not converge, and writes what happened to note.
void RunContinuation(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx,
  const StretchProgressCallback& progress, QuasistaticStretchResult& result,
  std::ostringstream& note, LevelOutcome& outcome, LevelState& state);

/// This level's final state, solved from the coarser level's carried over, then the load moved
/// (secant steps) until this mesh's own stop statistic lies in the stop window. Returns false
/// when the first solve fails (the caller then runs the continuation on this mesh).
bool SolveFromCoarser(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx, const MeshCoarsening& coarsening,
  const QuasistaticStretchResult& coarse, const LevelOutcome& coarseOutcome,
  QuasistaticStretchResult& result, LevelOutcome& outcome, LevelState& state);

/// Nested iteration: this level's load path from the coarser level's, with the stop decided on
/// this mesh. The uniform load step before the coarser level's stop crossing is solved here
/// from the coarser state carried over (one uniform step further back while this mesh's own
/// stop statistic has already reached the threshold there), then the load path goes on here
/// as on this mesh alone (uniform steps, refinement, the stop rule), the coarser level's
/// states carried over as one more predictor. The coarser level's earlier steps become the
/// time steps before the start. False when the first solve fails without an abort (the caller
/// then runs the load path on this mesh from rest).
bool SolveNestedFromCoarser(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx,
  const StretchProgressCallback& progress, const MeshCoarsening& coarsening,
  const QuasistaticStretchResult& coarse, const LevelOutcome& coarseOutcome,
  QuasistaticStretchResult& result, std::ostringstream& note, LevelOutcome& outcome,
  LevelState& state);

/// Principal stretches and energy density (J/m^3) per triangle and averaged to the points, of
/// the state whose triangles' displacements triangleDisplacements(t) gives.
void MembraneFieldOutputs(const std::vector<MembraneElement>& membranes,
  const MembraneMaterial& material, const TriangleMatrix& triangles, Eigen::Index numberOfPoints,
  const std::function<Eigen::Matrix3d(Eigen::Index)>& triangleDisplacements,
  StretchFieldOutputs& fields);

/// The field outputs of the solver's state u, into result.
void FillFieldOutputs(const Problem& P, const Eigen::VectorXd& u, QuasistaticStretchResult& result);

} // namespace stretch
} // namespace foldremoval

#endif
