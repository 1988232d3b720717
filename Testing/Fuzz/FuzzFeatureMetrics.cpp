// libFuzzer target: ComputeFeatureMetrics (Fold Metrics) with given labels, or with the labels
// of DetectFeatures, with or without a reference surface. Bad input must throw
// std::invalid_argument; accepted input must give one measurement per feature and a height per
// point, finite where the documentation says so.
#include "FeatureMetrics.h"
#include "FuzzMesh.h"

#include <set>
#include <stdexcept>

using namespace foldremoval;
using namespace foldremoval::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  FeatureMetricsOptions options;
  DecodeTweaks(in,
    [&](std::uint8_t which, ByteReader& r)
    {
      switch (which % 6)
      {
        case 0:
          options.StretchAxis = Eigen::Vector3d(r.Value(), r.Value(), r.Value());
          break;
        case 1:
          options.Curvature.Radius = r.Value();
          break;
        case 2:
          options.Curvature.FitDegree = DecodeCount(r, 1, 5);
          break;
        case 3:
          options.BaseRingWidth = r.Value();
          break;
        case 4:
          options.BaseModel = options.BaseModel == BaseSurfaceModel::Quadric
            ? BaseSurfaceModel::Plane
            : BaseSurfaceModel::Quadric;
          break;
        default:
          options.MinimumFeaturePoints = DecodeCount(r, -1, 10);
          break;
      }
    });
  const MeshLimits limits{ 400, 800, 12 };
  const TriangleMesh original = DecodeMesh(in, limits);
  TriangleMesh surface = original;
  Mutate(in, surface, limits);
  const Eigen::Index n = surface.NumberOfPoints();

  // Labels: 0 detected, 1 ids and types, 2 ids only, 3 arrays of the wrong length, 4 any ints.
  const int labelMode = in.U8() % 5;
  Eigen::VectorXi ids, types;
  FeatureDetectionOptions detection;
  if (labelMode == 1 || labelMode == 2)
  {
    ids.resize(n);
    types.resize(labelMode == 1 ? n : 0);
    for (Eigen::Index i = 0; i < n; ++i)
    {
      ids[i] = in.U8() % 6;
      if (labelMode == 1)
      {
        types[i] = in.U8() % 4;
      }
    }
  }
  else if (labelMode == 3)
  {
    ids.setZero(std::max<Eigen::Index>(0, n + static_cast<int>(in.U8() % 3) - 1));
    types.setOnes(std::max<Eigen::Index>(0, n + static_cast<int>(in.U8() % 3) - 1));
  }
  else if (labelMode == 4)
  {
    ids.resize(n);
    types.resize(n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
      ids[i] = static_cast<int>(in.U32());
      types[i] = static_cast<int>(in.U32());
    }
  }
  else
  {
    DecodeTweaks(in,
      [&](std::uint8_t which, ByteReader& r)
      {
        switch (which % 6)
        {
          case 0:
            detection.FoldMinimumShapeIndex = r.Value() * 1e-3;
            break;
          case 1:
            detection.PolypMinimumShapeIndex = r.Value() * 1e-3;
            break;
          case 2:
            detection.FoldMinimumCurvedness = r.Value() * 1e-3;
            break;
          case 3:
            detection.GrowFraction = r.Value() * 1e-3;
            break;
          case 4:
            detection.FoldDilation = r.Value();
            break;
          default:
            detection.MinimumFoldPoints = DecodeCount(r, 0, 20);
            detection.MinimumPolypPoints = DecodeCount(r, 0, 20);
            break;
        }
      });
  }
  // Reference: 0 none, 1 the mesh before the mutations, 2 one point short, 3 the input is the
  // reference stretched along x.
  const int referenceMode = in.U8() % 4;
  TriangleMesh reference;
  if (referenceMode == 1)
  {
    reference = original;
  }
  else if (referenceMode == 2)
  {
    reference = surface;
    if (reference.Points.rows() > 0)
    {
      reference.Points.conservativeResize(reference.Points.rows() - 1, 3);
    }
  }
  else if (referenceMode == 3)
  {
    reference = surface;
    surface.Points.col(0) *= 1.0 + in.U8() / 100.0;
  }

  FeatureMetricsResult result;
  try
  {
    SurfaceCurvatureResult curvature;
    const SurfaceCurvatureResult* precomputed = nullptr;
    if (labelMode == 0)
    {
      curvature = ComputeSurfaceCurvature(surface, options.Curvature);
      const DetectedFeatures detected = DetectFeatures(surface, curvature, detection);
      FOLDREMOVAL_FUZZ_CHECK(detected.FeatureId.size() == n && detected.FeatureType.size() == n,
        "detected labels for every point");
      ids = detected.FeatureId;
      types = detected.FeatureType;
      precomputed = &curvature;
    }
    result = ComputeFeatureMetrics(
      surface, referenceMode ? &reference : nullptr, ids, types, options, precomputed);
  }
  catch (const std::invalid_argument& error)
  {
    Report(surface, std::string("rejected: ") + error.what());
    FOLDREMOVAL_FUZZ_CHECK(error.what()[0] != '\0', "a rejection says why");
    return 0;
  }
  Report(surface, "accepted, " + std::to_string(result.Features.size()) + " features");
  FOLDREMOVAL_FUZZ_CHECK(!result.Aborted, "no progress callback, no abort");
  FOLDREMOVAL_FUZZ_CHECK(
    result.PointHeight.size() == n && result.PointHeight.allFinite(), "a finite height per point");
  std::set<int> distinct;
  for (Eigen::Index i = 0; i < ids.size(); ++i)
  {
    if (ids[i] > 0)
    {
      distinct.insert(ids[i]);
    }
  }
  FOLDREMOVAL_FUZZ_CHECK(
    result.Features.size() == distinct.size(), "one measurement per feature id");
  for (const FeatureMeasurement& m : result.Features)
  {
    FOLDREMOVAL_FUZZ_CHECK(
      distinct.count(m.Id) == 1 && m.HasReference == (referenceMode != 0), "measured ids");
    FOLDREMOVAL_FUZZ_CHECK(std::isfinite(m.After.Height) &&
        std::isfinite(m.After.MaximumCurvature) && std::isfinite(m.After.WidthAlongAxis) &&
        std::isfinite(m.After.WidthAcrossAxis) && std::isfinite(m.After.Diameter),
      "finite measures");
  }
  return 0;
}
