#include "StretchLoadPath.h"

#include "MeshCoarsening.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

namespace foldremoval
{
namespace stretch
{
namespace
{
//------------------------------------------------------------------------------
// State measures and predictors.

/// The axial coordinates at u of the minus and the plus band's centroids.
std::pair<double, double> BandCentroids(const Problem& P, const Eigen::VectorXd& u)
{
  double minus = 0.0, plus = 0.0;
  for (int i : P.MinusBand)
  {
    minus += P.Rest(i, 0) + u[3 * i];
  }
  for (int i : P.PlusBand)
  {
    plus += P.Rest(i, 0) + u[3 * i];
  }
  return { minus / P.MinusBand.size(), plus / P.PlusBand.size() };
}

/// The end bands' separation over its rest value.
double SeparationRatio(const Problem& P, const Eigen::VectorXd& u)
{
  const std::pair<double, double> centroids = BandCentroids(P, u);
  return (centroids.second - centroids.first) / P.RestSeparation;
}

/// Per-triangle principal stretches and the area-weighted percentile of the largest.
double StretchPercentile(const Problem& P, const Eigen::VectorXd& u, double percentile)
{
  std::vector<std::pair<double, double>> stretchArea(P.Triangles.rows());
  double totalArea = 0.0;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    stretchArea[t] = { MembranePrincipalStretches(
                         P.Membranes[t], TriangleDisplacements(P, u, t))[0],
      P.Membranes[t].RestArea };
    totalArea += P.Membranes[t].RestArea;
  }
  return WeightedPercentile(stretchArea, percentile / 100.0 * totalArea);
}

/// The stop rule's statistic at u (the median when the automatic stop is off).
double StopStatistic(const Problem& P, const QuasistaticStretchOptions& o, const Eigen::VectorXd& u)
{
  return StretchPercentile(P, u, o.AutomaticStop ? o.StopPercentile : 50.0);
}

/// u scaled along the axis about the midpoint of the two band centroids by ratio.
Eigen::VectorXd ScaledAlongAxis(const Problem& P, const Eigen::VectorXd& u, double ratio)
{
  const std::pair<double, double> centroids = BandCentroids(P, u);
  const double c = 0.5 * (centroids.first + centroids.second);
  Eigen::VectorXd scaled = u;
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    const double x = P.Rest(i, 0) + u[3 * i];
    scaled[3 * i] = c + ratio * (x - c) - P.Rest(i, 0);
  }
  return scaled;
}

/// Removes the axial rigid translation of each piece that its pinned vertex would not allow
/// (EndForces), so that constraining the pin does not move that one vertex alone.
void RemovePinnedTranslation(const Problem& P, Eigen::VectorXd& u)
{
  if (P.PinOf.empty())
  {
    return;
  }
  std::vector<double> shift(P.NumberOfPoints, 0.0);
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    shift[i] = P.PinOf[i] >= 0 ? u[3 * P.PinOf[i]] : 0.0;
  }
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    u[3 * i] -= shift[i];
  }
}

/// Puts every candidate start state on the constraints of loadFraction and copies the one of
/// lowest potential to u (the first one when u is still empty). Returns that potential
/// (+infinity when none is finite).
double LowestEnergyCandidate(const Problem& P, std::vector<Eigen::VectorXd>& candidates,
  double loadFraction, const Inertia* inertia, Eigen::VectorXd& u)
{
  double bestEnergy = Infinity;
  for (Eigen::VectorXd& candidate : candidates)
  {
    SetConstrained(P, candidate, loadFraction);
    const double e = EvaluatePotential(P, candidate, loadFraction, inertia, nullptr).Total;
    if (e < bestEnergy || u.size() == 0)
    {
      bestEnergy = e;
      u = candidate;
    }
  }
  return bestEnergy;
} // LowestEnergyCandidate

//------------------------------------------------------------------------------
// The steps of RunContinuation.

/// The load path's state between load steps.
struct Continuation
{
  Eigen::VectorXd UConverged, UPrevious, Velocity;
  Eigen::VectorXd U; ///< the state being solved (kept from step to step)
  double LambdaConverged = 0.0, LambdaPrevious = 0.0;
  double SeparationConverged = 1.0, SeparationPrevious = 1.0;
  double PercentileConverged = 1.0;
  bool HasPrevious = false;
  double Increment = 0.0, CurrentIncrement = 0.0;
  int Halvings = 0;
  int StopRefinements = 0;
  double OvershootLambda = -1.0, OvershootPercentile = 0.0; ///< a step past the stop window
  int AcceptedSteps = 0;
  double StopUnit = 0.0, StopAt = 0.0, StopAim = 0.0;
};

/// The rest state, the uniform increment and the stop window of this level.
Continuation StartContinuation(
  const QuasistaticStretchOptions& o, const LevelSettings& level, int n)
{
  Continuation c;
  c.UConverged = Eigen::VectorXd::Zero(3 * n);
  c.UPrevious = c.UConverged;
  c.Velocity = Eigen::VectorXd::Zero(3 * n);
  c.Increment = 1.0 / o.NumberOfLoadSteps;
  c.CurrentIncrement = c.Increment;
  c.StopUnit = o.StopStretch - 1.0;
  c.StopAt = o.StopStretch + level.StopLow * c.StopUnit;
  c.StopAim = o.StopStretch + level.StopAim * c.StopUnit;
  return c;
}

/// The next step's load fraction: one increment on, or after an overshoot of the stop window
/// regula falsi between the last state below the threshold and the overshoot.
double NextLoad(const Continuation& c)
{
  double target = std::min(1.0, c.LambdaConverged + c.CurrentIncrement);
  if (c.OvershootLambda > 0.0)
  {
    const double f =
      (c.StopAim - c.PercentileConverged) / (c.OvershootPercentile - c.PercentileConverged);
    target = c.StopRefinements < 4
      ? c.LambdaConverged + std::clamp(f, 0.05, 0.95) * (c.OvershootLambda - c.LambdaConverged)
      : c.OvershootLambda;
  }
  return target;
}

/// The ratio by which the axial-scaling predictor stretches the last state: the prescribed
/// stretch, the separations' secant, or (first step) a flat strip's uniaxial estimate.
double PredictedAxialRatio(const Problem& P, const QuasistaticStretchOptions& o,
  const Continuation& c, double target, double stepFraction)
{
  if (o.LoadMode == StretchLoadMode::PrescribedStretch)
  {
    const double full = (o.StretchRatio - 1.0);
    return (1.0 + PullFraction(P, target) * full) /
      (1.0 + PullFraction(P, c.LambdaConverged) * full);
  }
  if (c.HasPrevious)
  {
    return 1.0 +
      (c.SeparationConverged / c.SeparationPrevious - 1.0) * stepFraction /
      (c.LambdaConverged - c.LambdaPrevious);
  }
  const double q = PullFraction(P, target) * P.TotalEndForceValue /
    (P.Material.Mu * o.Thickness * P.CrossSectionWidth);
  return 0.5 * (q + std::sqrt(q * q + 4.0));
}

/// The step's start-state candidates: the previous state, the optional initial displacement
/// (first step), the secant extrapolation, the axial scaling and the inertial target.
std::vector<Eigen::VectorXd> Predictors(const Problem& P, const QuasistaticStretchOptions& o,
  const Continuation& c, double target, double stepFraction, const Inertia& inertia)
{
  std::vector<Eigen::VectorXd> candidates;
  candidates.push_back(c.UConverged);
  if (c.AcceptedSteps == 0 && o.InitialDisplacement.rows() == P.NumberOfPoints)
  {
    candidates.push_back(SolverFrameDisplacement(P, o.InitialDisplacement));
  }
  if (c.HasPrevious)
  {
    candidates.push_back(c.UConverged +
      (c.UConverged - c.UPrevious) * (stepFraction / (c.LambdaConverged - c.LambdaPrevious)));
  }
  candidates.push_back(
    ScaledAlongAxis(P, c.UConverged, PredictedAxialRatio(P, o, c, target, stepFraction)));
  if (o.Inertial)
  {
    candidates.push_back(inertia.Target);
  }
  return candidates;
} // Predictors

/// After a step that did not converge: retry from the last converged state with half the
/// increment, while refinements are left (true); false when none are.
bool RefineStep(
  const QuasistaticStretchOptions& o, NewtonContext& ctx, double stepFraction, Continuation& c)
{
  if (c.Halvings >= o.MaximumStepRefinements)
  {
    return false;
  }
  // The failed attempt may have raised the damping to its limit, where the next one could not
  // take a single step.
  ctx.AdaptiveDamping = InitialDamping;
  ++c.Halvings;
  c.CurrentIncrement = 0.5 * stepFraction;
  c.OvershootLambda = -1.0;
  return true;
}

/// What to say when a step did not converge even at the finest increment: the likely causes
/// found (collapsing triangles, no bending, needle triangles) and what to try.
void WriteUnconvergedNote(const Problem& P, const QuasistaticStretchOptions& o,
  const NewtonContext& ctx, const StretchStepLog& log, bool predictorFinite, double lambdaConverged,
  std::ostringstream& note)
{
  note << "load step " << log.Step << " (load fraction " << log.LoadFraction
       << ") did not converge after " << o.MaximumStepRefinements
       << " step refinements (relative residual " << log.Residual << "); ";
  if (ctx.BarrierBlocked || !predictorFinite)
  {
    note << "triangles collapse or flip at this load, which is too large for this mesh; ";
  }
  if (P.Rigidity == 0.0)
  {
    note << "a pure membrane (bending length 0) has no stiffness against unfolding a fold, so "
            "use a "
            "bending length > 0 (e.g. 0.1 mm); ";
  }
  const NeedleCount needles = CountNeedleTriangles(P);
  if (needles.Count > 0)
  {
    note << "the mesh has " << needles.Count << " needle triangle(s) (quality below "
         << NeedleQuality << ", the smallest " << needles.SmallestArea
         << " mm^2), on which Newton's iterations stall: collapse "
            "their short edges (Colon Lumen Surface's Minimum Edge Length does for CT surfaces); ";
  }
  note << "the output is the last converged step (load fraction " << lambdaConverged
       << "). Try more load steps, a lower load, a larger bending length or a cleaner mesh";
} // WriteUnconvergedNote

enum class StopDecision
{
  Continue, ///< below the stop threshold
  Stop,     ///< in the stop window: accept and stop
  Overshoot ///< too far past it: re-solve closer to it from the last state below it
};

/// The stop rule on a converged step; an overshoot is recorded in c.
StopDecision CheckStop(const Problem& P, const QuasistaticStretchOptions& o,
  const LevelSettings& level, double target, double stepFraction, const StretchStepLog& log,
  Continuation& c)
{
  const bool growing = P.GrowthShare > 0.0 && GrowthFraction(P, target) < 1.0;
  if (!o.AutomaticStop || growing || !(log.StretchPercentile >= c.StopAt))
  {
    return StopDecision::Continue;
  }
  const bool overshoot = log.StretchPercentile - o.StopStretch > level.StopHigh * c.StopUnit;
  if (!o.Inertial && overshoot && c.StopRefinements < 4 && stepFraction > 1e-9)
  {
    c.OvershootLambda = target;
    c.OvershootPercentile = log.StretchPercentile;
    ++c.StopRefinements;
    return StopDecision::Overshoot;
  }
  return StopDecision::Stop;
}

/// Accepts the converged step at target: the log, the outcome's accepted loads, the state
/// history (velocity in the inertial mode), the next increment and the time step's points.
void AcceptLoadStep(const Problem& P, const QuasistaticStretchOptions& o, double target,
  double stepFraction, const Inertia& inertia, StretchStepLog& log, Continuation& c,
  QuasistaticStretchResult& result, LevelOutcome& outcome)
{
  log.Accepted = true;
  result.Log.push_back(log);
  ++c.AcceptedSteps;
  outcome.AcceptedLoads.push_back(target);
  outcome.AcceptedPercentiles.push_back(log.StretchPercentile);
  outcome.AcceptedSeparations.push_back(log.SeparationRatio);
  if (o.Inertial)
  {
    c.Velocity = (c.U - c.UConverged) / inertia.TimeStep;
  }
  c.UPrevious = c.UConverged;
  c.LambdaPrevious = c.LambdaConverged;
  c.SeparationPrevious = c.SeparationConverged;
  c.UConverged = c.U;
  c.LambdaConverged = target;
  c.SeparationConverged = log.SeparationRatio;
  c.PercentileConverged = log.StretchPercentile;
  c.HasPrevious = true;
  if (c.OvershootLambda > 0.0 && c.LambdaConverged >= c.OvershootLambda - 1e-15)
  {
    c.OvershootLambda = -1.0;
  }
  if (c.Halvings > 0 && c.OvershootLambda < 0.0)
  {
    --c.Halvings;
    c.CurrentIncrement = std::min(c.Increment, 2.0 * stepFraction);
  }
  else if (c.OvershootLambda < 0.0)
  {
    c.CurrentIncrement = c.Increment;
  }
  if (o.StoreStepPoints)
  {
    result.StepPoints.push_back(InputFramePositions(P, c.UConverged));
    result.StepLoadFractions.push_back(c.LambdaConverged);
  }
} // AcceptLoadStep

//------------------------------------------------------------------------------
// The steps of SolveFromCoarser.

/// A state of this level solved at a load, and its log entry.
struct SolvedState
{
  Eigen::VectorXd X;
  double Lambda = 0.0;
  double Percentile = 1.0;
  double Separation = 1.0;
  std::size_t AcceptedLog = 0; ///< its entry in the result's log
};

/// Newton from x at load fraction target; logs the attempt (with the stop statistic when it
/// converged).
bool SolveAtLoad(Problem& P, const QuasistaticStretchOptions& o, NewtonContext& ctx,
  const LevelSettings& level, double target, Eigen::VectorXd& x, QuasistaticStretchResult& result)
{
  StretchStepLog log;
  log.Level = level.Depth;
  log.LoadFraction = target;
  ctx.ProgressFraction = target;
  const double pull = ApplyLoad(P, target);
  log.GrowthFraction = P.GrowthApplied;
  SetConstrained(P, x, pull);
  const bool ok = std::isfinite(EvaluatePotential(P, x, pull, nullptr, nullptr).Total) &&
    SolveStep(P, ctx, x, pull, nullptr, log);
  log.SeparationRatio = SeparationRatio(P, x);
  log.EndForce = EndForce(P, ctx.Gradient, pull);
  if (ok)
  {
    log.StretchPercentile = StopStatistic(P, o, x);
  }
  result.Log.push_back(log);
  return ok;
} // SolveAtLoad

/// Secant steps on the load (up to 4) until this mesh's stop statistic lies in the stop
/// window; the slopes per load fraction of the statistic and of the separation start from
/// the coarser level's last two accepted steps. Sets whether the run stopped automatically.
void MoveIntoStopWindow(Problem& P, const QuasistaticStretchOptions& o, NewtonContext& ctx,
  const LevelSettings& level, const LevelOutcome& coarseOutcome, SolvedState& s,
  QuasistaticStretchResult& result)
{
  const std::size_t coarseSteps = coarseOutcome.AcceptedLoads.size();
  const double unit = o.StopStretch - 1.0;
  const double low = o.StopStretch + level.StopLow * unit,
               high = o.StopStretch + level.StopHigh * unit;
  const double aim = o.StopStretch + 0.5 * (level.StopLow + level.StopHigh) * unit;
  double slope = s.Lambda > 0.0 ? (s.Percentile - 1.0) / s.Lambda : 0.0;
  double separationSlope = s.Lambda > 0.0 ? (s.Separation - 1.0) / s.Lambda : 0.0;
  if (coarseSteps >= 2)
  {
    const double dl =
      coarseOutcome.AcceptedLoads[coarseSteps - 1] - coarseOutcome.AcceptedLoads[coarseSteps - 2];
    slope = (coarseOutcome.AcceptedPercentiles[coarseSteps - 1] -
              coarseOutcome.AcceptedPercentiles[coarseSteps - 2]) /
      dl;
    separationSlope = (coarseOutcome.AcceptedSeparations[coarseSteps - 1] -
                        coarseOutcome.AcceptedSeparations[coarseSteps - 2]) /
      dl;
  }
  for (int attempt = 0; attempt < 4; ++attempt)
  {
    const bool below = s.Percentile<low, above = s.Percentile> high;
    if ((!below && !above) || (below && s.Lambda >= 1.0 - 1e-12) || !(slope > 0.0))
    {
      break;
    }
    // Never back into the growth (the stop rule waits for it to complete).
    const double lowest = std::max(0.5 * s.Lambda, P.GrowthShare);
    const double next = std::clamp(s.Lambda + (aim - s.Percentile) / slope, lowest, 1.0);
    // Predictors: the current state and the current state scaled to the expected separation.
    std::vector<Eigen::VectorXd> candidates = { s.X,
      ScaledAlongAxis(P, s.X, 1.0 + separationSlope * (next - s.Lambda) / s.Separation) };
    Eigen::VectorXd y;
    LowestEnergyCandidate(P, candidates, ApplyLoad(P, next), nullptr, y);
    if (!SolveAtLoad(P, o, ctx, level, next, y, result))
    {
      break; // keep the last converged state
    }
    const double newPercentile = result.Log.back().StretchPercentile;
    const double newSeparation = result.Log.back().SeparationRatio;
    if (next != s.Lambda && (newPercentile - s.Percentile) / (next - s.Lambda) > 0.0)
    {
      slope = (newPercentile - s.Percentile) / (next - s.Lambda);
      separationSlope = (newSeparation - s.Separation) / (next - s.Lambda);
    }
    s.X.swap(y);
    s.Lambda = next;
    s.Percentile = newPercentile;
    s.Separation = newSeparation;
    s.AcceptedLog = result.Log.size() - 1;
  }
  result.StoppedAutomatically = s.Percentile >= low;
} // MoveIntoStopWindow

/// The coarser level's displacement carried over to this level's points. With Fold Growth,
/// the coarser level grew the growth displacement of its own points only, and the growth's
/// detail between them (a polyp's rigid motion blending into the fold's growth over less than
/// the coarse spacing, the wall's floor under it) is added at the growth fraction of load:
/// the state then starts on this level's own grown shape, where Newton converges.
PointMatrix CarryDisplacement(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const Problem& P, const MeshCoarsening& coarsening, const PointMatrix& coarseDisplacement,
  double load)
{
  PointMatrix u = ProlongDisplacement(coarsening, mesh.Points, coarseDisplacement);
  const double growth = GrowthFraction(P, load);
  if (growth > 0.0 && o.GrowthDisplacement.rows() == mesh.NumberOfPoints())
  {
    PointMatrix coarseGrowth(coarsening.Coarse.NumberOfPoints(), 3);
    for (Eigen::Index i = 0; i < coarseGrowth.rows(); ++i)
    {
      coarseGrowth.row(i) = o.GrowthDisplacement.row(coarsening.CoarseToFine[i]);
    }
    u +=
      growth * (o.GrowthDisplacement - ProlongDisplacement(coarsening, mesh.Points, coarseGrowth));
  }
  return u;
}

/// The time steps: the coarser level's accepted states below the final load (kept of them),
/// carried over, then this level's final state.
void CarryStepPoints(const TriangleMesh& mesh, const QuasistaticStretchOptions& o, const Problem& P,
  const MeshCoarsening& coarsening, const QuasistaticStretchResult& coarse, std::size_t kept,
  const SolvedState& s, QuasistaticStretchResult& result)
{
  result.StepPoints.assign(1, mesh.Points);
  result.StepLoadFractions.assign(1, 0.0);
  for (std::size_t k = 1; k <= kept && k < coarse.StepPoints.size(); ++k)
  {
    const PointMatrix coarseDisplacement = coarse.StepPoints[k] - coarsening.Coarse.Points;
    result.StepPoints.push_back(mesh.Points +
      CarryDisplacement(mesh, o, P, coarsening, coarseDisplacement, coarse.StepLoadFractions[k]));
    result.StepLoadFractions.push_back(coarse.StepLoadFractions[k]);
  }
  result.StepPoints.push_back(InputFramePositions(P, s.X));
  result.StepLoadFractions.push_back(s.Lambda);
} // CarryStepPoints

/// The log: the coarser level's accepted steps past the kept ones are superseded by this
/// level's solve, whose attempts (from firstLog on) count as step kept + 1.
void RenumberLog(const LevelSettings& level, std::size_t firstLog, std::size_t kept,
  const SolvedState& s, QuasistaticStretchResult& result)
{
  for (std::size_t r = 0; r < firstLog; ++r)
  {
    if (result.Log[r].Level == level.Depth + 1 && result.Log[r].Step > static_cast<int>(kept))
    {
      result.Log[r].Accepted = false;
    }
  }
  for (std::size_t r = firstLog; r < result.Log.size(); ++r)
  {
    result.Log[r].Step = static_cast<int>(kept) + 1;
  }
  result.Log[s.AcceptedLog].Accepted = true;
} // RenumberLog

/// Carried starts of the nested iteration that may fail (each one uniform step earlier than
/// the last) before this mesh starts its load path from rest.
constexpr int MaximumCarriedStartRetries = 2;

/// A coarser level's state at a load fraction carried over to this level (false when that
/// level has no state there): one more predictor of the load path.
using CarriedState = std::function<bool(double loadFraction, Eigen::VectorXd& u)>;

/// The load path on from the converged state in c: uniform increments with predictors (and
/// the carried state, when given), step refinement and the stop rule.
void ContinueLoadPath(const QuasistaticStretchOptions& o, const LevelSettings& level, Problem& P,
  NewtonContext& ctx, const StretchProgressCallback& progress, const CarriedState& carried,
  Continuation& c, QuasistaticStretchResult& result, std::ostringstream& note,
  LevelOutcome& outcome, LevelState& state)
{
  while (c.LambdaConverged < 1.0 - 1e-12)
  {
    const double target = NextLoad(c);
    const double stepFraction = target - c.LambdaConverged;
    const double pull = ApplyLoad(P, target);
    Inertia inertia;
    const Inertia* inertiaPtr = nullptr;
    if (o.Inertial)
    {
      inertia.TimeStep = o.Duration * stepFraction;
      inertia.Target = c.UConverged + inertia.TimeStep * c.Velocity;
      inertiaPtr = &inertia;
    }
    std::vector<Eigen::VectorXd> candidates = Predictors(P, o, c, target, stepFraction, inertia);
    if (carried)
    {
      Eigen::VectorXd x;
      if (carried(target, x))
      {
        candidates.push_back(std::move(x));
      }
    }
    const double bestEnergy = LowestEnergyCandidate(P, candidates, pull, inertiaPtr, c.U);
    if (!std::isfinite(bestEnergy))
    {
      c.U = candidates.front();
    }

    StretchStepLog log;
    log.Step = c.AcceptedSteps + 1;
    log.Level = level.Depth;
    log.LoadFraction = target;
    log.GrowthFraction = P.GrowthApplied;
    ctx.ProgressFraction = c.LambdaConverged;
    const bool converged =
      std::isfinite(bestEnergy) && SolveStep(P, ctx, c.U, pull, inertiaPtr, log);
    log.SeparationRatio = SeparationRatio(P, c.U);
    log.EndForce = EndForce(P, ctx.Gradient, pull);
    if (ctx.Aborted)
    {
      result.Log.push_back(log);
      result.Status = StretchStatus::Aborted;
      note << "aborted at load fraction " << c.LambdaConverged
           << "; the output is the last converged step";
      break;
    }
    if (!converged)
    {
      result.Log.push_back(log);
      if (RefineStep(o, ctx, stepFraction, c))
      {
        continue;
      }
      result.Status = StretchStatus::UnconvergedStep;
      WriteUnconvergedNote(P, o, ctx, log, std::isfinite(bestEnergy), c.LambdaConverged, note);
      break;
    }
    log.StretchPercentile = StopStatistic(P, o, c.U);
    const StopDecision stop = CheckStop(P, o, level, target, stepFraction, log, c);
    if (stop == StopDecision::Overshoot)
    {
      result.Log.push_back(log);
      continue;
    }
    AcceptLoadStep(P, o, target, stepFraction, inertia, log, c, result, outcome);
    if (progress && !progress(c.LambdaConverged))
    {
      result.Status = StretchStatus::Aborted;
      note << "aborted at load fraction " << c.LambdaConverged;
      break;
    }
    if (stop == StopDecision::Stop)
    {
      result.StoppedAutomatically = true;
      break;
    }
  }
  state.U = c.UConverged;
  state.Lambda = c.LambdaConverged;
  state.Percentile = c.PercentileConverged;
  state.AcceptedSteps = c.AcceptedSteps;
} // ContinueLoadPath
} // namespace

//------------------------------------------------------------------------------
void RunContinuation(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx,
  const StretchProgressCallback& progress, QuasistaticStretchResult& result,
  std::ostringstream& note, LevelOutcome& outcome, LevelState& state)
{
  Continuation c = StartContinuation(o, level, P.NumberOfPoints);
  if (o.StoreStepPoints)
  {
    result.StepPoints.push_back(mesh.Points);
    result.StepLoadFractions.push_back(0.0);
  }
  ContinueLoadPath(o, level, P, ctx, progress, CarriedState(), c, result, note, outcome, state);
}

//------------------------------------------------------------------------------
bool SolveFromCoarser(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx, const MeshCoarsening& coarsening,
  const QuasistaticStretchResult& coarse, const LevelOutcome& coarseOutcome,
  QuasistaticStretchResult& result, LevelOutcome& outcome, LevelState& state)
{
  const std::size_t coarseSteps = coarseOutcome.AcceptedLoads.size();
  const std::size_t firstLog = result.Log.size();
  SolvedState s;
  s.Lambda = coarseOutcome.AcceptedLoads.back();
  s.X = SolverFrameDisplacement(
    P, CarryDisplacement(mesh, o, P, coarsening, coarse.Displacement, s.Lambda));
  RemovePinnedTranslation(P, s.X);
  ctx.AdaptiveDamping = std::max(ctx.DampingFloor, coarseOutcome.FinalDamping);
  if (!SolveAtLoad(P, o, ctx, level, s.Lambda, s.X, result))
  {
    return false;
  }
  s.AcceptedLog = result.Log.size() - 1;
  s.Percentile = result.Log.back().StretchPercentile;
  s.Separation = result.Log.back().SeparationRatio;
  if (o.AutomaticStop && !o.Inertial)
  {
    MoveIntoStopWindow(P, o, ctx, level, coarseOutcome, s, result);
  }

  std::size_t kept = 0;
  while (kept + 1 < coarseSteps && coarseOutcome.AcceptedLoads[kept] < s.Lambda - 1e-12)
  {
    ++kept;
  }
  if (o.StoreStepPoints)
  {
    CarryStepPoints(mesh, o, P, coarsening, coarse, kept, s, result);
  }
  RenumberLog(level, firstLog, kept, s, result);
  for (std::size_t k = 0; k < kept; ++k)
  {
    outcome.AcceptedLoads.push_back(coarseOutcome.AcceptedLoads[k]);
    outcome.AcceptedPercentiles.push_back(coarseOutcome.AcceptedPercentiles[k]);
    outcome.AcceptedSeparations.push_back(coarseOutcome.AcceptedSeparations[k]);
  }
  outcome.AcceptedLoads.push_back(s.Lambda);
  outcome.AcceptedPercentiles.push_back(s.Percentile);
  outcome.AcceptedSeparations.push_back(s.Separation);
  state.U = s.X;
  state.Lambda = s.Lambda;
  state.Percentile = s.Percentile;
  state.AcceptedSteps = static_cast<int>(kept) + 1;
  return true;
}

//------------------------------------------------------------------------------
bool SolveNestedFromCoarser(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx,
  const StretchProgressCallback& progress, const MeshCoarsening& coarsening,
  const QuasistaticStretchResult& coarse, const LevelOutcome& coarseOutcome,
  QuasistaticStretchResult& result, std::ostringstream& note, LevelOutcome& outcome,
  LevelState& state)
{
  // The coarser level's accepted steps at uniform loads whose states it kept.
  const double increment = 1.0 / o.NumberOfLoadSteps;
  std::vector<std::size_t> uniform;
  for (std::size_t k = 0;
       k < coarseOutcome.AcceptedLoads.size() && k + 1 < coarse.StepPoints.size(); ++k)
  {
    const double steps = coarseOutcome.AcceptedLoads[k] / increment;
    if (std::abs(steps - std::round(steps)) < 1e-9 * o.NumberOfLoadSteps)
    {
      uniform.push_back(k);
    }
  }
  if (uniform.empty())
  {
    return false;
  }
  const auto carry = [&](std::size_t k)
  {
    Eigen::VectorXd x = SolverFrameDisplacement(P,
      ProlongDisplacement(
        coarsening, mesh.Points, coarse.StepPoints[k + 1] - coarsening.Coarse.Points));
    RemovePinnedTranslation(P, x);
    return x;
  };
  // The coarse crossing: its first uniform step at or above the stop threshold once the growth
  // (if any) is complete, where the stop rule can act.
  std::size_t crossing = uniform.size() - 1;
  for (std::size_t i = 0; o.AutomaticStop && i < uniform.size(); ++i)
  {
    const double load = coarseOutcome.AcceptedLoads[uniform[i]];
    if (coarseOutcome.AcceptedPercentiles[uniform[i]] >= o.StopStretch &&
      !(P.GrowthShare > 0.0 && GrowthFraction(P, load) < 1.0))
    {
      crossing = i;
      break;
    }
  }
  // The start: the uniform step before the crossing, solved on this mesh; one uniform step
  // back while this mesh's own statistic there has reached the threshold already (the load
  // path on this mesh would have stopped there or before).
  Continuation c = StartContinuation(o, level, P.NumberOfPoints);
  const std::size_t firstLog = result.Log.size();
  ctx.AdaptiveDamping = std::max(ctx.DampingFloor, coarseOutcome.FinalDamping);
  std::size_t kept = 0; // the coarse steps carried over as time steps before the start
  int failedStarts = 0;
  for (std::ptrdiff_t i = static_cast<std::ptrdiff_t>(crossing) - 1; i >= 0; --i)
  {
    const std::size_t k = uniform[i];
    const double load = coarseOutcome.AcceptedLoads[k];
    Eigen::VectorXd x = carry(k);
    const int maximumIterations = ctx.MaximumIterations;
    if (o.CarriedStartMaximumIterations > 0)
    {
      ctx.MaximumIterations = std::min(maximumIterations, o.CarriedStartMaximumIterations);
    }
    const bool solved = SolveAtLoad(P, o, ctx, level, load, x, result);
    ctx.MaximumIterations = maximumIterations;
    result.Log.back().Step = static_cast<int>(k) + 1;
    if (ctx.Aborted)
    {
      return true;
    }
    if (!solved)
    {
      // Not converged from the carried state: start one uniform step earlier (the load path
      // then reaches this load from a converged state of this mesh, with its step refinement),
      // or, after MaximumCarriedStartRetries such starts, from rest.
      note << "the state carried over from the coarse simulation mesh at load fraction " << load
           << " did not converge on this mesh, so "
           << (failedStarts < MaximumCarriedStartRetries && i > 0
                  ? "it started one load step earlier; "
                  : "it started from rest, the coarse states as predictors; ");
      ctx.AdaptiveDamping = std::max(ctx.DampingFloor, coarseOutcome.FinalDamping);
      if (++failedStarts > MaximumCarriedStartRetries)
      {
        break;
      }
      continue;
    }
    const StretchStepLog& log = result.Log.back();
    const bool growing = P.GrowthShare > 0.0 && GrowthFraction(P, load) < 1.0;
    if (!o.AutomaticStop || growing || log.StretchPercentile < c.StopAt)
    {
      result.Log.back().Accepted = true;
      kept = k;
      c.UConverged = x;
      c.U = std::move(x);
      c.LambdaConverged = load;
      c.SeparationConverged = log.SeparationRatio;
      c.PercentileConverged = log.StretchPercentile;
      c.AcceptedSteps = static_cast<int>(k) + 1;
      c.HasPrevious = true;
      if (k > 0)
      {
        c.UPrevious = carry(k - 1);
        c.LambdaPrevious = coarseOutcome.AcceptedLoads[k - 1];
        c.SeparationPrevious = SeparationRatio(P, c.UPrevious);
      }
      break;
    }
  }
  // The coarser level's steps after the kept ones are superseded by this level's.
  for (std::size_t r = 0; r < firstLog; ++r)
  {
    if (result.Log[r].Level == level.Depth + 1 && result.Log[r].Step > static_cast<int>(kept))
    {
      result.Log[r].Accepted = false;
    }
  }
  if (o.StoreStepPoints)
  {
    result.StepPoints.assign(1, mesh.Points);
    result.StepLoadFractions.assign(1, 0.0);
  }
  for (std::size_t k = 0; k < kept; ++k)
  {
    if (o.StoreStepPoints)
    {
      const PointMatrix coarseDisplacement = coarse.StepPoints[k + 1] - coarsening.Coarse.Points;
      result.StepPoints.push_back(
        mesh.Points + ProlongDisplacement(coarsening, mesh.Points, coarseDisplacement));
      result.StepLoadFractions.push_back(coarseOutcome.AcceptedLoads[k]);
    }
    outcome.AcceptedLoads.push_back(coarseOutcome.AcceptedLoads[k]);
    outcome.AcceptedPercentiles.push_back(coarseOutcome.AcceptedPercentiles[k]);
    outcome.AcceptedSeparations.push_back(coarseOutcome.AcceptedSeparations[k]);
  }
  if (c.AcceptedSteps > 0)
  {
    if (o.StoreStepPoints)
    {
      result.StepPoints.push_back(InputFramePositions(P, c.UConverged));
      result.StepLoadFractions.push_back(c.LambdaConverged);
    }
    outcome.AcceptedLoads.push_back(c.LambdaConverged);
    outcome.AcceptedPercentiles.push_back(c.PercentileConverged);
    outcome.AcceptedSeparations.push_back(c.SeparationConverged);
  }
  else
  {
    ctx.AdaptiveDamping = InitialDamping; // from rest, as the load path on this mesh alone
  }
  // On from the start as the load path on this mesh alone, the coarse states as predictors.
  const CarriedState carried = [&](double loadFraction, Eigen::VectorXd& u)
  {
    for (std::size_t k = 0;
         k < coarseOutcome.AcceptedLoads.size() && k + 1 < coarse.StepPoints.size(); ++k)
    {
      if (std::abs(coarseOutcome.AcceptedLoads[k] - loadFraction) < 1e-12)
      {
        u = carry(k);
        return true;
      }
    }
    return false;
  };
  ContinueLoadPath(o, level, P, ctx, progress, carried, c, result, note, outcome, state);
  return true;
}

//------------------------------------------------------------------------------
void MembraneFieldOutputs(const std::vector<MembraneElement>& membranes,
  const MembraneMaterial& material, const TriangleMatrix& triangles, Eigen::Index numberOfPoints,
  const std::function<Eigen::Matrix3d(Eigen::Index)>& triangleDisplacements,
  StretchFieldOutputs& fields)
{
  const Eigen::Index nt = triangles.rows();
  fields.TriangleStretches.resize(nt, 2);
  fields.TriangleEnergyDensity.resize(nt);
  fields.PointStretches.setZero(numberOfPoints, 2);
  fields.PointEnergyDensity.setZero(numberOfPoints);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(numberOfPoints);
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    const Eigen::Matrix3d ue = triangleDisplacements(t);
    const Eigen::Vector2d s = MembranePrincipalStretches(membranes[t], ue);
    const double density = MembraneEnergy(membranes[t], material, ue) /
      (material.Thickness * membranes[t].RestArea) / PascalToNewtonPerSquareMillimetre;
    fields.TriangleStretches.row(t) = s.transpose();
    fields.TriangleEnergyDensity[t] = density;
    for (int a = 0; a < 3; ++a)
    {
      const int v = triangles(t, a);
      const double w = membranes[t].RestArea;
      fields.PointStretches.row(v) += w * s.transpose();
      fields.PointEnergyDensity[v] += w * density;
      weight[v] += w;
    }
  }
  for (Eigen::Index i = 0; i < numberOfPoints; ++i)
  {
    if (weight[i] > 0.0)
    {
      fields.PointStretches.row(i) /= weight[i];
      fields.PointEnergyDensity[i] /= weight[i];
    }
    else
    {
      fields.PointStretches.row(i).setOnes();
    }
  }
}

//------------------------------------------------------------------------------
void FillFieldOutputs(const Problem& P, const Eigen::VectorXd& u, QuasistaticStretchResult& result)
{
  StretchFieldOutputs fields;
  MembraneFieldOutputs(
    P.Membranes, P.Material, P.Triangles, P.NumberOfPoints,
    [&](Eigen::Index t) { return TriangleDisplacements(P, u, t); }, fields);
  result.TriangleStretches = std::move(fields.TriangleStretches);
  result.TriangleEnergyDensity = std::move(fields.TriangleEnergyDensity);
  result.PointStretches = std::move(fields.PointStretches);
  result.PointEnergyDensity = std::move(fields.PointEnergyDensity);
}

} // namespace stretch

//------------------------------------------------------------------------------
StretchFieldOutputs ComputeStretchFields(const TriangleMesh& mesh,
  const QuasistaticStretchOptions& options, const PointMatrix& positions, double loadFraction)
{
  const TriangleMatrix& triangles = mesh.Triangles;
  const bool grown = options.GrowthDisplacement.rows() == mesh.NumberOfPoints();
  const double growth = grown ? std::min(1.0, loadFraction / options.GrowthShare) : 0.0;
  std::vector<MembraneElement> membranes(triangles.rows());
  for (Eigen::Index t = 0; t < triangles.rows(); ++t)
  {
    Eigen::Vector3d X[3], T[3];
    for (int a = 0; a < 3; ++a)
    {
      X[a] = mesh.Points.row(triangles(t, a)).transpose();
      T[a] = grown
        ? (X[a] + growth * options.GrowthDisplacement.row(triangles(t, a)).transpose()).eval()
        : X[a];
    }
    membranes[t] = grown ? MakeGrownMembraneElement(X[0], X[1], X[2], T[0], T[1], T[2])
                         : MakeMembraneElement(X[0], X[1], X[2]);
  }
  const MembraneMaterial material = MembraneMaterial::FromYoungPoisson(
    options.YoungModulus * stretch::PascalToNewtonPerSquareMillimetre, options.PoissonRatio,
    options.Thickness);
  StretchFieldOutputs fields;
  stretch::MembraneFieldOutputs(
    membranes, material, triangles, mesh.NumberOfPoints(),
    [&](Eigen::Index t)
    {
      Eigen::Matrix3d u;
      for (int a = 0; a < 3; ++a)
      {
        const int v = triangles(t, a);
        u.col(a) = (positions.row(v) - mesh.Points.row(v)).transpose();
      }
      return u;
    },
    fields);
  return fields;
}

} // namespace foldremoval
