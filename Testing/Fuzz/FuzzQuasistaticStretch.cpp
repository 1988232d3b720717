// libFuzzer target: RunQuasistaticStretch. It never throws: bad meshes or options must give
// Status Error with a message; any other outcome must give finite positions for every point
// and per-triangle / per-point outputs of the right sizes. The load steps, Newton iterations
// and step refinements are capped (small valid values) so one run stays well under a second.
#include "FuzzMesh.h"
#include "QuasistaticSolver.h"

using namespace foldremoval;
using namespace foldremoval::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  QuasistaticStretchOptions o;
  o.NumberOfLoadSteps = 3;
  o.MaximumNewtonIterations = 12;
  o.MaximumStepRefinements = 1;
  o.EndBandWidth = 1.0;
  int abortAfter = -1;
  DecodeTweaks(in,
    [&](std::uint8_t which, ByteReader& r)
    {
      switch (which % 20)
      {
        case 0:
          o.YoungModulus = r.Value();
          break;
        case 1:
          o.PoissonRatio = r.Value() * 1e-3;
          break;
        case 2:
          o.Thickness = r.Value();
          break;
        case 3:
          o.BendingLength = r.Value();
          break;
        case 4:
          o.Axis = Eigen::Vector3d(r.Value(), r.Value(), r.Value());
          break;
        case 5:
          o.EndBandWidth = r.Value();
          break;
        case 6:
          o.LoadMode = o.LoadMode == StretchLoadMode::EndForces ? StretchLoadMode::PrescribedStretch
                                                                : StretchLoadMode::EndForces;
          break;
        case 7:
          o.StretchRatio = 1.0 + r.Value() * 1e-3;
          break;
        case 8:
          o.EndForce = r.Value() * 1e-3;
          break;
        case 9:
          o.AutomaticStop = !o.AutomaticStop;
          break;
        case 10:
          o.StopStretch = 1.0 + r.Value() * 1e-4;
          break;
        case 11:
          o.StopPercentile = r.Value();
          break;
        case 12:
          o.Tolerance = r.Value() * 1e-6;
          break;
        case 13:
          o.DampingFloor = r.Value() * 1e-6;
          break;
        case 14:
          o.Inertial = !o.Inertial;
          o.Density = r.Value() * 10.0;
          o.Duration = r.Value() * 1e-4;
          break;
        case 15:
          o.ReuseFactorization = !o.ReuseFactorization;
          break;
        case 16:
          o.NumberOfLoadSteps = DecodeCount(r, 0, 4);
          break;
        case 17:
          o.MaximumNewtonIterations = DecodeCount(r, 0, 15);
          break;
        case 18:
          o.MaximumStepRefinements = DecodeCount(r, -1, 2);
          break;
        default:
          abortAfter = r.U8() % 3;
          break;
      }
    });
  // Counts outside the solver's valid ranges are kept (rejected at once); valid ones capped.
  if (o.NumberOfLoadSteps >= 1 && o.NumberOfLoadSteps <= 100000)
  {
    o.NumberOfLoadSteps = std::min(o.NumberOfLoadSteps, 4);
  }
  if (o.MaximumNewtonIterations >= 1)
  {
    o.MaximumNewtonIterations = std::min(o.MaximumNewtonIterations, 15);
  }
  if (o.MaximumStepRefinements >= 0 && o.MaximumStepRefinements <= 30)
  {
    o.MaximumStepRefinements = std::min(o.MaximumStepRefinements, 2);
  }
  int calls = 0;
  const StretchProgressCallback progress = AbortingProgress(abortAfter, calls, 1e-12);
  const MeshLimits limits{ 300, 600, 10 };
  TriangleMesh mesh = DecodeMesh(in, limits);
  Mutate(in, mesh, limits);

  const QuasistaticStretchResult result = RunQuasistaticStretch(mesh, o, progress);
  int newtonIterations = 0;
  for (const StretchStepLog& log : result.Log)
  {
    newtonIterations += log.Iterations;
  }
  Report(mesh,
    std::string(StretchStatusName(result.Status)) + " after " + std::to_string(result.Log.size()) +
      " attempts, " + std::to_string(newtonIterations) + " Newton iterations: " + result.Message);
  if (result.Status == StretchStatus::Error)
  {
    FOLDREMOVAL_FUZZ_CHECK(!result.Message.empty(), "an error says why");
    return 0;
  }
  const Eigen::Index n = mesh.NumberOfPoints(), nt = mesh.NumberOfTriangles();
  FOLDREMOVAL_FUZZ_CHECK(
    result.Points.rows() == n && result.Displacement.rows() == n, "one position per point");
  FOLDREMOVAL_FUZZ_CHECK(
    result.Points.allFinite() && result.Displacement.allFinite(), "finite positions");
  FOLDREMOVAL_FUZZ_CHECK(result.TriangleStretches.rows() == nt &&
      result.TriangleEnergyDensity.size() == nt && result.PointStretches.rows() == n &&
      result.PointEnergyDensity.size() == n,
    "one stretch per triangle and per point");
  FOLDREMOVAL_FUZZ_CHECK(
    result.TriangleStretches.allFinite() && result.PointStretches.allFinite(), "finite stretches");
  FOLDREMOVAL_FUZZ_CHECK(
    result.StepPoints.size() == result.StepLoadFractions.size(), "one load fraction per step");
  for (const PointMatrix& step : result.StepPoints)
  {
    FOLDREMOVAL_FUZZ_CHECK(step.rows() == n && step.allFinite(), "finite positions at every step");
  }
  return 0;
}
