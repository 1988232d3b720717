// libFuzzer target: ComputeSurfaceCurvature (and the adjacency, boundary, normal and area
// helpers it uses). Bad input must throw std::invalid_argument; accepted input must give
// arrays of the mesh's size with finite values in their documented ranges.
#include "FuzzMesh.h"
#include "SurfaceCurvature.h"

#include <stdexcept>

using namespace foldremoval;
using namespace foldremoval::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  SurfaceCurvatureOptions options;
  int abortAfter = -1;
  DecodeTweaks(in,
    [&](std::uint8_t which, ByteReader& r)
    {
      switch (which % 6)
      {
        case 0:
          options.Radius = r.Value();
          break;
        case 1:
          options.FitDegree = DecodeCount(r, 1, 5);
          break;
        case 2:
          options.BoundaryFitDegree = DecodeCount(r, 1, 5);
          break;
        case 3:
          options.MinimumNormalCosine = r.Value();
          break;
        case 4:
          options.RefineNormal = !options.RefineNormal;
          break;
        default:
          abortAfter = r.U8() % 4;
          break;
      }
    });
  int calls = 0;
  options.Progress = AbortingProgress(abortAfter, calls);
  const MeshLimits limits{ 500, 1000, 12 };
  TriangleMesh mesh = DecodeMesh(in, limits);
  Mutate(in, mesh, limits);

  SurfaceCurvatureResult result;
  try
  {
    result = ComputeSurfaceCurvature(mesh, options);
  }
  catch (const std::invalid_argument& error)
  {
    Report(mesh, std::string("rejected: ") + error.what());
    FOLDREMOVAL_FUZZ_CHECK(error.what()[0] != '\0', "a rejection says why");
    return 0;
  }
  Report(mesh,
    result.Aborted ? "aborted"
                   : "accepted, " + std::to_string(result.NumberOfFailedFits) + " failed fits");
  const Eigen::Index n = mesh.NumberOfPoints();
  FOLDREMOVAL_FUZZ_CHECK(result.MeanCurvature.size() == n && result.GaussianCurvature.size() == n &&
      result.MaxPrincipalCurvature.size() == n && result.MinPrincipalCurvature.size() == n &&
      result.ShapeIndex.size() == n && result.Curvedness.size() == n &&
      result.Normals.rows() == n && result.MaxPrincipalDirection.rows() == n &&
      result.MinPrincipalDirection.rows() == n &&
      static_cast<Eigen::Index>(result.FitStatus.size()) == n && result.NeighbourCount.size() == n,
    "one value per point");
  if (result.Aborted)
  {
    return 0;
  }
  Eigen::Index reduced = 0, failed = 0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    reduced += result.FitStatus[i] == CurvatureFitStatus::ReducedDegree;
    failed += result.FitStatus[i] == CurvatureFitStatus::Failed;
  }
  FOLDREMOVAL_FUZZ_CHECK(
    reduced == result.NumberOfReducedFits && failed == result.NumberOfFailedFits,
    "fit counts match the per-point status");
  FOLDREMOVAL_FUZZ_CHECK(result.MeanCurvature.allFinite() && result.GaussianCurvature.allFinite() &&
      result.MaxPrincipalCurvature.allFinite() && result.MinPrincipalCurvature.allFinite() &&
      result.ShapeIndex.allFinite() && result.Curvedness.allFinite() && result.Normals.allFinite(),
    "finite curvatures on an accepted mesh");
  FOLDREMOVAL_FUZZ_CHECK(
    (result.MaxPrincipalCurvature.array() >= result.MinPrincipalCurvature.array()).all(),
    "k1 >= k2");
  FOLDREMOVAL_FUZZ_CHECK((result.ShapeIndex.array().abs() <= 1.0).all(), "shape index in [-1, 1]");
  return 0;
}
