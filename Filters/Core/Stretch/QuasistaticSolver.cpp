#include "QuasistaticSolver.h"

#include "CapFlip.h"
#include "MeshCoarsening.h"
#include "SparseCholesky.h"
#include "StretchLoadPath.h"
#include "StretchMultilevel.h"
#include "StretchNewton.h"
#include "StretchProblem.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace foldremoval
{
namespace stretch
{
namespace
{
/// Coarser meshes have about this many times fewer points.
constexpr int CoarseningFactor = 6;
/// Largest typical (90th percentile) rest hinge angle of a coarse level, radians.
constexpr double MaximumCoarseHingeAngle = 0.17;
/// A coarse level refused by that bound is still used for nested iteration (the stop decided on
/// the finer mesh) when its hinges turn by at most this many times the finer mesh's own.
constexpr double RelaxedHingeAngleFactor = 1.5;
/// ... and whose area falls short of the finer mesh's by at most this many times the bound of
/// a simulation level (which is measured against the finest mesh).
constexpr double RelaxedAreaFactor = 2.0;

/// How a coarser level was accepted.
enum class CoarseningChoice
{
  None,   ///< no coarser level
  Strict, ///< within the bounds of a simulation level: the final state solved from its
  Relaxed ///< within the relaxed hinge bound only: nested iteration from it
};

/// The coarser level of a level solved from one, and what it passes on.
struct CoarserLevel
{
  MeshCoarsening Coarsening;
  QuasistaticStretchResult Result;
  LevelOutcome Outcome;
  bool Solved = false; ///< it followed the load: this level starts from its final state
  bool Nested = false; ///< this level solves nested from it (SolveNestedFromCoarser)
};

QuasistaticStretchResult RunLevel(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, const StretchProgressCallback& progress, LevelOutcome& outcome);

/// The 90th percentile (by edge length) of the rest dihedral angles' magnitudes of a mesh.
double CoarseHingeAngle(const TriangleMesh& mesh)
{
  const EdgeAdjacency adjacency = BuildEdgeAdjacency(mesh);
  std::vector<std::pair<double, double>> angleLength;
  angleLength.reserve(adjacency.Hinges.size());
  double total = 0.0;
  for (const Hinge& h : adjacency.Hinges)
  {
    Matrix34d x;
    for (int k = 0; k < 4; ++k)
    {
      x.col(k) = mesh.Points.row(h.Vertices[k]).transpose();
    }
    const double length = (x.col(1) - x.col(0)).norm();
    angleLength.emplace_back(std::abs(DihedralAngle(x)), length);
    total += length;
  }
  return WeightedPercentile(angleLength, 0.9 * total);
} // CoarseHingeAngle

/// Checks the mesh and the options and builds the problem; false (the result's message says
/// why) when the mesh cannot be stretched so.
bool SetUpLevel(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, QuasistaticStretchResult& result)
{
  const MeshCheck check = ValidateTriangleMesh(mesh, 0.0, false);
  if (!check.Ok)
  {
    result.Message = "cannot stretch this mesh: " + check.Problem;
    return false;
  }
  std::string problemText = ValidateOptions(o);
  if (problemText.empty())
  {
    problemText = BuildProblem(mesh, o, level.BandShift, P);
  }
  if (!problemText.empty())
  {
    result.Message = "cannot stretch this mesh: " + problemText;
    return false;
  }
  result.BendingRigidity = P.Rigidity;
  result.TotalEndForce = o.LoadMode == StretchLoadMode::EndForces ? P.TotalEndForceValue : 0.0;
  result.NumberOfFreeDofs = P.NumberOfFree;
  result.MatrixNonZeros = P.Matrix.nonZeros();
  result.LevelPoints.assign(1, mesh.NumberOfPoints());
  return true;
} // SetUpLevel

/// Coarsens the mesh for the next level: the coarse mesh must keep the folds' slack and
/// resolve their bends (a coarse facet is a chord of the fine arc, and the area it loses is
/// slack the coarse sheet lacks). A level is accepted (Strict) when its area falls short of the
/// finest mesh's by at most a fifth of the stop strain and its hinges turn by at most
/// MaximumCoarseHingeAngle (90th percentile by length); otherwise a milder coarsening is tried.
/// When neither passes, the first one whose area falls short of this mesh's by at most
/// RelaxedAreaFactor times that bound and whose hinges turn by at most RelaxedHingeAngleFactor
/// times this mesh's own is accepted as Relaxed (a noisy sheet, whose own hinges already turn
/// by more than the bound, and its coarser levels in turn); else none.
CoarseningChoice ChooseCoarsening(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  double finestArea, double levelArea, long long referencedPoints, MeshCoarsening& coarsening,
  QuasistaticStretchResult& result)
{
  const double allowedDeficit = 0.2 * (o.AutomaticStop ? o.StopStretch - 1.0 : 0.005);
  std::vector<std::pair<MeshCoarsening, double>> relaxable; // and their hinge angles
  for (int factor : { CoarseningFactor, CoarseningFactor / 2 })
  {
    Clock::time_point t0 = Clock::now();
    coarsening = CoarsenTriangleMesh(mesh, referencedPoints / factor);
    result.CoarseningSeconds += SecondsSince(t0);
    double coarseArea = 0.0;
    for (Eigen::Index t = 0; t < coarsening.Coarse.NumberOfTriangles(); ++t)
    {
      coarseArea += TriangleArea(coarsening.Coarse, t);
    }
    if (coarsening.Coarse.NumberOfPoints() >= mesh.NumberOfPoints() / 2)
    {
      continue;
    }
    const bool withinArea = 1.0 - coarseArea / finestArea <= allowedDeficit;
    if (!withinArea && 1.0 - coarseArea / levelArea > RelaxedAreaFactor * allowedDeficit)
    {
      continue;
    }
    const double hingeAngle = CoarseHingeAngle(coarsening.Coarse);
    if (withinArea && hingeAngle <= MaximumCoarseHingeAngle)
    {
      return CoarseningChoice::Strict;
    }
    relaxable.emplace_back(std::move(coarsening), hingeAngle);
  }
  if (!relaxable.empty())
  {
    const double relaxedAngle = RelaxedHingeAngleFactor * CoarseHingeAngle(mesh);
    for (std::pair<MeshCoarsening, double>& candidate : relaxable)
    {
      if (candidate.second <= relaxedAngle)
      {
        coarsening = std::move(candidate.first);
        return CoarseningChoice::Relaxed;
      }
    }
  }
  return CoarseningChoice::None;
} // ChooseCoarsening

/// The coarser levels, recursively: the load path traced on a coarser mesh with the same load
/// (this level's end force or band shift) and a stop window inside this level's. Their log
/// becomes this level's; says in note when they were aborted or could not follow the load.
void RunCoarserLevel(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, const Problem& P, const StretchProgressCallback& progress,
  long long referencedPoints, CoarserLevel& coarser, QuasistaticStretchResult& result,
  std::ostringstream& note)
{
  const double finestArea = level.Depth == 0 ? P.TotalArea : level.FinestArea;
  const CoarseningChoice choice = ChooseCoarsening(
    mesh, o, finestArea, P.TotalArea, referencedPoints, coarser.Coarsening, result);
  if (choice == CoarseningChoice::None)
  {
    return;
  }
  coarser.Nested = choice == CoarseningChoice::Relaxed || level.UniformStop;
  QuasistaticStretchOptions coarseOptions = o;
  coarseOptions.EndForce = P.TotalEndForceValue;
  coarseOptions.InitialDisplacement.resize(0, 3);
  if (o.GrowthDisplacement.rows() != 0)
  {
    coarseOptions.GrowthDisplacement.resize(coarser.Coarsening.Coarse.NumberOfPoints(), 3);
    for (Eigen::Index i = 0; i < coarseOptions.GrowthDisplacement.rows(); ++i)
    {
      coarseOptions.GrowthDisplacement.row(i) =
        o.GrowthDisplacement.row(coarser.Coarsening.CoarseToFine[i]);
    }
  }
  if (!o.PointStiffnessFactor.empty())
  {
    coarseOptions.PointStiffnessFactor.resize(
      static_cast<std::size_t>(coarser.Coarsening.Coarse.NumberOfPoints()));
    for (std::size_t i = 0; i < coarseOptions.PointStiffnessFactor.size(); ++i)
    {
      coarseOptions.PointStiffnessFactor[i] =
        o.PointStiffnessFactor[coarser.Coarsening.CoarseToFine[i]];
    }
  }
  coarseOptions.ExportLastMatrix = false;
  LevelSettings coarseLevel;
  coarseLevel.Depth = level.Depth + 1;
  coarseLevel.FinestArea = finestArea;
  coarseLevel.BandShift = P.BandShift;
  if (coarser.Nested)
  {
    // This level decides the stop at the uniform steps and needs the coarse states there.
    coarseLevel.UniformStop = true;
    coarseLevel.StopHigh = Infinity;
    coarseOptions.StoreStepPoints = true;
  }
  else
  {
    coarseLevel.StopLow = 0.05;
    coarseLevel.StopAim = 0.125;
    coarseLevel.StopHigh = 0.2;
  }
  coarser.Result =
    RunLevel(coarser.Coarsening.Coarse, coarseOptions, coarseLevel, progress, coarser.Outcome);
  const QuasistaticStretchResult& coarse = coarser.Result;
  result.CoarseningSeconds += coarse.CoarseningSeconds;
  result.AnalysisSeconds += coarse.AnalysisSeconds;
  result.LevelPoints.insert(
    result.LevelPoints.end(), coarse.LevelPoints.begin(), coarse.LevelPoints.end());
  result.Log = coarse.Log;
  if (coarse.Status == StretchStatus::Aborted)
  {
    result.Status = StretchStatus::Aborted;
    note << "aborted on the coarse simulation mesh; the output is the rest state";
  }
  coarser.Solved = coarse.Status == StretchStatus::Ok && !coarser.Outcome.AcceptedLoads.empty();
  if (!coarser.Solved && result.Status != StretchStatus::Aborted)
  {
    note << "the coarse simulation mesh (" << coarser.Coarsening.Coarse.NumberOfPoints()
         << " points) could not follow the load (" << coarse.Message
         << "), so this mesh was stretched from rest; ";
  }
} // RunCoarserLevel

/// This level's final state from the coarser level's. When it does not converge, the
/// coarser level's steps are marked not accepted and the caller runs the whole load path on
/// this mesh (false); an abort leaves the rest state.
bool SolveCarriedState(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx,
  const StretchProgressCallback& progress, const CoarserLevel& coarser,
  QuasistaticStretchResult& result, std::ostringstream& note, LevelOutcome& outcome,
  LevelState& state)
{
  const bool solved = coarser.Nested
    ? SolveNestedFromCoarser(mesh, o, level, P, ctx, progress, coarser.Coarsening, coarser.Result,
        coarser.Outcome, result, note, outcome, state)
    : SolveFromCoarser(mesh, o, level, P, ctx, coarser.Coarsening, coarser.Result, coarser.Outcome,
        result, outcome, state);
  if (ctx.Aborted && result.Status != StretchStatus::Aborted)
  {
    result.Status = StretchStatus::Aborted;
    note << "aborted; the output is the rest state";
    result.StepPoints.clear();
    state = LevelState();
    state.U = Eigen::VectorXd::Zero(3 * P.NumberOfPoints);
  }
  else if (!solved)
  {
    note << "the state carried over from the coarse simulation mesh did not converge on this "
            "mesh, so it was "
            "stretched from rest; ";
    for (StretchStepLog& log : result.Log)
    {
      log.Accepted = false;
    }
    result.StepPoints.clear();
    result.StepLoadFractions.clear();
    ctx.AdaptiveDamping = InitialDamping;
  }
  return solved;
} // SolveCarriedState

/// Solves this level with its linear solver: multilevel-preconditioned conjugate gradients
/// when it has a coarser level and IterativeSolverMinimumPoints points (a Cholesky factor of
/// it would not fit in memory), else Cholesky factorizations; a level of at most
/// FactorizationMaximumPoints points goes over to factorizations after a slow multilevel solve.
/// Passes on what a finer level needs. False when the Cholesky analysis failed (the result's
/// message says so).
bool SolveLevel(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, const StretchProgressCallback& progress,
  long long referencedPoints, CoarserLevel& coarser, QuasistaticStretchResult& result,
  std::ostringstream& note, LevelOutcome& outcome, LevelState& state)
{
  SparseCholesky cholesky;
  MultilevelPreconditioner multilevel;
  const bool useMultilevel = coarser.Solved && referencedPoints >= o.IterativeSolverMinimumPoints;
  if (useMultilevel)
  {
    MakeMultilevel(
      P, coarser.Coarsening, coarser.Outcome.FreeIndex, coarser.Outcome.Hierarchy, multilevel);
  }
  else
  {
    Clock::time_point t0 = Clock::now();
    cholesky.analyzePattern(P.Matrix);
    result.AnalysisSeconds += SecondsSince(t0);
    if (!cholesky.isAnalyzed())
    {
      result.Message = "the sparse Cholesky analysis failed (out of memory?): use a coarser mesh";
      return false;
    }
  }
  NewtonContext ctx;
  ctx.Cholesky = &cholesky;
  ctx.Multilevel = useMultilevel ? &multilevel : nullptr;
  ctx.Tolerance = o.Tolerance;
  ctx.MaximumIterations = o.MaximumNewtonIterations;
  ctx.DampingFloor = o.DampingFloor;
  ctx.ReuseFactorization = o.ReuseFactorization;
  ctx.FactorizeAfterKrylov =
    referencedPoints <= o.FactorizationMaximumPoints ? o.FactorizeAfterIterations : 0;
  ctx.Progress = &progress;
  ctx.LastRightHandSide = o.ExportLastMatrix ? &result.LastRightHandSide : nullptr;

  const bool solved = coarser.Solved &&
    SolveCarriedState(mesh, o, level, P, ctx, progress, coarser, result, note, outcome, state);
  if (!solved && result.Status != StretchStatus::Aborted)
  {
    result.StoppedAutomatically = false;
    RunContinuation(mesh, o, level, P, ctx, progress, result, note, outcome, state);
  }
  outcome.FinalDamping = ctx.AdaptiveDamping;
  outcome.FreeIndex = P.FreeIndex;
  for (SmoothingLevel& smoothing : multilevel.Levels)
  {
    outcome.Hierarchy.push_back(std::move(smoothing.Transfer));
  }
  return true;
} // SolveLevel

/// The message of a run that ended well: the steps, the levels, round-off limited steps and
/// the automatic stop.
void WriteSummary(const QuasistaticStretchOptions& o, const LevelSettings& level, bool nested,
  const QuasistaticStretchResult& result, const LevelState& state, std::ostringstream& note)
{
  note << state.AcceptedSteps << " load steps converged";
  if (result.LevelPoints.size() > 1)
  {
    note << " (the load path on coarser simulation meshes of";
    for (std::size_t k = 1; k < result.LevelPoints.size(); ++k)
    {
      note << (k > 1 ? "," : "") << " " << result.LevelPoints[k];
    }
    if (nested)
    {
      const long long own = std::count_if(result.Log.begin(), result.Log.end(),
        [&](const StretchStepLog& log) { return log.Accepted && log.Level == level.Depth; });
      note << " points, the last " << own << " on this mesh, which decided the stop)";
    }
    else
    {
      note << " points, the final state on this mesh)";
    }
  }
  int roundOffLimited = 0;
  for (const StretchStepLog& log : result.Log)
  {
    roundOffLimited += log.Accepted && log.RoundOffLimited ? 1 : 0;
  }
  if (roundOffLimited > 0)
  {
    note << " (" << roundOffLimited << " of them to the round-off of the forces, within "
         << RoundOffResidualFactor << " x Tolerance)";
  }
  if (result.StoppedAutomatically)
  {
    note << "; stopped automatically at load fraction " << state.Lambda << ", where the "
         << o.StopPercentile << "th percentile of the largest principal stretch reached "
         << state.Percentile << " (threshold " << o.StopStretch << ")";
  }
} // WriteSummary

/// The result's state outputs: positions, displacement, field outputs, the end force of the
/// last accepted step of this level, and the last matrix when asked for.
void FillLevelResult(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, const Problem& P, const LevelState& state,
  QuasistaticStretchResult& result)
{
  result.Points = InputFramePositions(P, state.U);
  result.Displacement = result.Points - mesh.Points;
  FillFieldOutputs(P, state.U, result);
  for (auto it = result.Log.rbegin(); it != result.Log.rend(); ++it)
  {
    if (it->Accepted && it->Level == level.Depth)
    {
      result.AppliedEndForce = it->EndForce;
      break;
    }
  }
  if (o.ExportLastMatrix)
  {
    result.LastMatrix = P.Matrix;
    result.LastMatrixFreeIndex = P.FreeIndex;
  }
} // FillLevelResult

/// With ExportLastMatrix, the hierarchy of the level's multilevel preconditioner, copied once
/// the preconditioner itself is gone (so that the copy does not raise the peak memory).
void ExportHierarchy(
  const QuasistaticStretchOptions& o, const LevelOutcome& outcome, QuasistaticStretchResult& result)
{
  if (o.ExportLastMatrix)
  {
    for (const ProlongationLevel& level : outcome.Hierarchy)
    {
      result.LastProlongations.push_back(level.Prolongation);
      result.LastDofBlocks.push_back(level.Blocks);
    }
  }
} // ExportHierarchy

/// One level: the coarser levels first (recursively) when the mesh is large enough, then this
/// mesh's final state from theirs, or the whole load path on this mesh.
QuasistaticStretchResult RunLevel(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, const StretchProgressCallback& progress, LevelOutcome& outcome)
{
  const Clock::time_point runStart = Clock::now();
  QuasistaticStretchResult result;
  result.Status = StretchStatus::Error;
  Problem P;
  if (!SetUpLevel(mesh, o, level, P, result))
  {
    return result;
  }
  std::ostringstream note;
  const long long referencedPoints = static_cast<long long>(std::count_if(P.LumpedArea.data(),
    P.LumpedArea.data() + P.NumberOfPoints, [](double area) { return area > 0.0; }));
  CoarserLevel coarser;
  if (o.Multilevel && !o.Inertial && referencedPoints >= o.MultilevelMinimumPoints)
  {
    RunCoarserLevel(mesh, o, level, P, progress, referencedPoints, coarser, result, note);
  }

  LevelState state;
  state.U = Eigen::VectorXd::Zero(3 * P.NumberOfPoints);
  if (result.Status != StretchStatus::Aborted &&
    !SolveLevel(
      mesh, o, level, P, progress, referencedPoints, coarser, result, note, outcome, state))
  {
    return result;
  }
  if (result.StepPoints.empty() && o.StoreStepPoints)
  {
    result.StepPoints.push_back(mesh.Points);
    result.StepLoadFractions.push_back(0.0);
  }
  if (result.Status == StretchStatus::Error)
  {
    result.Status = StretchStatus::Ok;
    WriteSummary(o, level, coarser.Solved && coarser.Nested, result, state, note);
  }
  result.Message = note.str();
  ApplyLoad(P, state.Lambda); // the rest shapes of the returned state
  FillLevelResult(mesh, o, level, P, state, result);
  ExportHierarchy(o, outcome, result);
  result.TotalSeconds = SecondsSince(runStart);
  return result;
} // RunLevel

/// The triangulation the stretch is solved on (SolverMaximumTriangleAngle): the input's points
/// with the long edges of its sliver caps flipped. None (FlippedEdges 0) when the angle is 0, or
/// for an angle or a mesh FlipCapEdges refuses (RunLevel reports those).
CapFlipResult SolverTriangulation(const TriangleMesh& mesh, const QuasistaticStretchOptions& o)
{
  if (!(o.SolverMaximumTriangleAngle > 0.0))
  {
    return CapFlipResult();
  }
  try
  {
    return FlipCapEdges(mesh, o.SolverMaximumTriangleAngle);
  }
  catch (const std::invalid_argument&)
  {
    return CapFlipResult();
  }
} // SolverTriangulation

/// The field outputs of a stretch solved on another triangulation of the mesh's points,
/// measured on the mesh's own triangles in the final state (at the last accepted load).
void MeasureFieldsOnInputTriangles(
  const TriangleMesh& mesh, const QuasistaticStretchOptions& o, QuasistaticStretchResult& result)
{
  if (result.Points.rows() != mesh.NumberOfPoints())
  {
    return;
  }
  double load = 0.0;
  for (const StretchStepLog& entry : result.Log)
  {
    if (entry.Level == 0 && entry.Accepted)
    {
      load = entry.LoadFraction;
    }
  }
  StretchFieldOutputs fields = ComputeStretchFields(mesh, o, result.Points, load);
  result.TriangleStretches = std::move(fields.TriangleStretches);
  result.TriangleEnergyDensity = std::move(fields.TriangleEnergyDensity);
  result.PointStretches = std::move(fields.PointStretches);
  result.PointEnergyDensity = std::move(fields.PointEnergyDensity);
} // MeasureFieldsOnInputTriangles
} // namespace
} // namespace stretch

//------------------------------------------------------------------------------
const char* StretchStatusName(StretchStatus status)
{
  switch (status)
  {
    case StretchStatus::Ok:
      return "ok";
    case StretchStatus::UnconvergedStep:
      return "unconverged step";
    case StretchStatus::Aborted:
      return "aborted";
    case StretchStatus::Error:
      return "error";
  }
  return "error";
}

//------------------------------------------------------------------------------
std::string CheckStretchInput(const TriangleMesh& mesh, const QuasistaticStretchOptions& o)
{
  stretch::Problem P;
  QuasistaticStretchResult result;
  return stretch::SetUpLevel(mesh, o, stretch::LevelSettings(), P, result) ? std::string()
                                                                           : result.Message;
}

//------------------------------------------------------------------------------
QuasistaticStretchResult RunQuasistaticStretch(const TriangleMesh& mesh,
  const QuasistaticStretchOptions& o, const StretchProgressCallback& progress)
{
  stretch::LevelOutcome outcome;
  const CapFlipResult flipped = stretch::SolverTriangulation(mesh, o);
  // A mesh or options the stretch refuses as they are (a flip would remove a triangle of zero
  // area, which the output keeps) get the refusal.
  if (flipped.FlippedEdges == 0 || !CheckStretchInput(mesh, o).empty())
  {
    return stretch::RunLevel(mesh, o, stretch::LevelSettings(), progress, outcome);
  }
  QuasistaticStretchResult result =
    stretch::RunLevel(flipped.Mesh, o, stretch::LevelSettings(), progress, outcome);
  result.SolverCapFlips = flipped.FlippedEdges;
  stretch::MeasureFieldsOnInputTriangles(mesh, o, result);
  return result;
}

} // namespace foldremoval
