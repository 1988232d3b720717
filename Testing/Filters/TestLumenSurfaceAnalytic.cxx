/**
 * Colon Lumen Surface against the ANALYTIC wall of the Colon CT Phantom (the accuracy the
 * stage promises, which the pvbatch test can only approximate with a finer isosurface): the
 * Test preset without noise through vtkColonCTPhantomSource, vtkColonLumenSurface with its
 * defaults (smoothing and decimation off), and for every surface vertex its exact distance
 * to the lumen's boundary (foldremoval::ColonPhantom::ExactSignedDistance: the wall outside
 * the polyps, the polyps' spheres inside the lumen and the creases between them).
 *
 * Asserted for both fold profiles (half-sine, the default, and raised cosine): mean distance
 * <= 0.1 voxel and max <= 0.35 voxel, the voxel being the smallest spacing (0.8 mm); every
 * polyp's diameter from a sphere fit to its labelled vertices (FeatureType 2, per FeatureId)
 * within 3 % of the truth, its centre within 0.15 mm. With smoothing on (half-sine folds):
 * mean <= 0.1 voxel and polyp diameters within 2 % (its max is printed only). The measured
 * values are printed; Documentation/Design/LumenSurface.md quotes them.
 */
#include "ColonPhantom.h"
#include "vtkColonCTPhantomSource.h"
#include "vtkColonLumenSurface.h"

#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkTable.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <vector>

namespace
{

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since)
{
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct SphereFit
{
  Eigen::Vector3d Center = Eigen::Vector3d::Zero();
  double Radius = 0.0;
  int Used = 0;
};

/// Least-squares (algebraic) sphere through the points.
SphereFit LeastSquaresSphere(const std::vector<Eigen::Vector3d>& points)
{
  SphereFit fit;
  const int n = static_cast<int>(points.size());
  if (n < 4)
  {
    return fit;
  }
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i)
  {
    a.row(i) << 2.0 * points[i].transpose(), 1.0;
    b(i) = points[i].squaredNorm();
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  fit.Center = x.head<3>();
  fit.Radius = std::sqrt(std::max(x(3) + fit.Center.squaredNorm(), 0.0));
  fit.Used = n;
  return fit;
}

/**
 * The sphere through a polyp's labelled vertices. The label also covers a rim of wall around
 * the polyp (within its radius plus one voxel), which on a fold's steep flank lies close to
 * spheres a little larger than the polyp: a least-squares fit refitted on the points near it
 * can settle on such a sphere. So the consensus comes first: of 2000 spheres through 4
 * random vertices (fixed seed), the one with the most vertices within 0.15 mm, then
 * least-squares refits on the vertices within 0.15 mm.
 */
SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points)
{
  constexpr double tolerance = 0.15; // mm
  const auto inliers = [&](const SphereFit& s)
  {
    std::vector<Eigen::Vector3d> near;
    for (const Eigen::Vector3d& p : points)
    {
      if (std::abs((p - s.Center).norm() - s.Radius) < tolerance)
      {
        near.push_back(p);
      }
    }
    return near;
  };
  if (points.size() < 4)
  {
    return SphereFit();
  }
  std::mt19937 generator(1);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  SphereFit best;
  std::size_t bestCount = 0;
  for (int trial = 0; trial < 2000; ++trial)
  {
    std::vector<Eigen::Vector3d> sample;
    for (int k = 0; k < 4; ++k)
    {
      sample.push_back(points[pick(generator)]);
    }
    Eigen::Matrix4d a;
    Eigen::Vector4d b;
    for (int k = 0; k < 4; ++k)
    {
      a.row(k) << 2.0 * sample[k].transpose(), 1.0;
      b(k) = sample[k].squaredNorm();
    }
    const Eigen::FullPivLU<Eigen::Matrix4d> lu(a);
    if (!lu.isInvertible())
    {
      continue;
    }
    const Eigen::Vector4d x = lu.solve(b);
    SphereFit candidate;
    candidate.Center = x.head<3>();
    const double r2 = x(3) + candidate.Center.squaredNorm();
    if (!(r2 > 0.0) || r2 > 400.0)
    {
      continue;
    }
    candidate.Radius = std::sqrt(r2);
    const std::size_t count = inliers(candidate).size();
    if (count > bestCount)
    {
      best = candidate;
      bestCount = count;
    }
  }
  for (int iteration = 0; iteration < 5 && bestCount >= 4; ++iteration)
  {
    best = LeastSquaresSphere(inliers(best));
  }
  best.Used = static_cast<int>(inliers(best).size());
  return best;
}

struct PolypResult
{
  int Id;
  double TrueRadius;
  SphereFit Fit;
  double ErrorPercent; ///< of the diameter (= of the radius)
  double CenterOffset; ///< mm
};

struct Measurement
{
  vtkIdType Vertices = 0;
  double Voxel = 0.0; ///< smallest spacing, mm
  double MeanMm = 0.0, MaxMm = 0.0;
  double LumenSideMaxMm = 0.0, TissueSideMaxMm = 0.0;
  Eigen::Vector3d Worst = Eigen::Vector3d::Zero();
  std::vector<PolypResult> Polyps;
  double SurfaceSeconds = 0.0, DistanceSeconds = 0.0;
};

foldremoval::ColonPhantomSpec TestSpec(int profile)
{
  foldremoval::ColonPhantomSpec spec =
    foldremoval::ColonPhantomPresetSpec(foldremoval::ColonPhantomPreset::Test);
  spec.NoiseSigma = 0.0;
  spec.FoldProfile = static_cast<foldremoval::ColonFoldProfile>(profile);
  return spec;
}

/// The noise-free Test phantom with the given profile, its lumen surface, and the distances.
Measurement Measure(int profile, bool smoothing)
{
  Measurement m;
  vtkNew<vtkColonCTPhantomSource> source;
  source->SetPreset(vtkColonCTPhantomSource::TEST);
  source->SetNoiseSigma(0.0);
  source->SetFoldProfile(profile);
  vtkNew<vtkColonLumenSurface> lumen;
  lumen->SetInputConnection(source->GetOutputPort(0));
  if (smoothing)
  {
    lumen->SmoothingOn();
  }
  const Clock::time_point start = Clock::now();
  lumen->Update();
  m.SurfaceSeconds = Seconds(start);
  vtkImageData* image = vtkImageData::SafeDownCast(source->GetOutputDataObject(0));
  vtkPolyData* surface = lumen->GetOutput();
  if (!image || !surface || surface->GetNumberOfPoints() == 0)
  {
    ADD_FAILURE() << "no image or an empty surface";
    return m;
  }
  const double* spacing = image->GetSpacing();
  m.Voxel = std::min({ spacing[0], spacing[1], spacing[2] });

  // The same phantom in Core: the source must have made exactly this volume and table.
  const foldremoval::ColonPhantom phantom(TestSpec(profile));
  std::vector<float> hu(phantom.NumberOfVoxels());
  EXPECT_TRUE(phantom.GenerateVolume(hu.data(), nullptr, nullptr));
  vtkFloatArray* sourceHU = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("HU"));
  EXPECT_TRUE(sourceHU && sourceHU->GetNumberOfTuples() == static_cast<vtkIdType>(hu.size()) &&
    std::memcmp(sourceHU->GetPointer(0), hu.data(), hu.size() * sizeof(float)) == 0)
    << "the source's volume differs from the Core phantom's";
  const std::vector<foldremoval::ColonFeature> features = phantom.Features();
  vtkTable* table = vtkTable::SafeDownCast(source->GetOutputDataObject(2));
  EXPECT_TRUE(table && table->GetNumberOfRows() == static_cast<vtkIdType>(features.size()));

  // Distances of every vertex to the analytic boundary.
  const Clock::time_point distanceStart = Clock::now();
  const vtkIdType n = surface->GetNumberOfPoints();
  m.Vertices = n;
  double sum = 0.0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    double p[3];
    surface->GetPoint(i, p);
    const Eigen::Vector3d x(p[0], p[1], p[2]);
    const double d = phantom.ExactSignedDistance(x);
    sum += std::abs(d);
    if (std::abs(d) > m.MaxMm)
    {
      m.MaxMm = std::abs(d);
      m.Worst = x;
    }
    double& side = d > 0.0 ? m.TissueSideMaxMm : m.LumenSideMaxMm;
    side = std::max(side, std::abs(d));
  }
  m.MeanMm = sum / n;
  m.DistanceSeconds = Seconds(distanceStart);

  // Polyp diameters: a sphere per polyp FeatureId through its labelled vertices.
  vtkDataArray* ids = surface->GetPointData()->GetArray("FeatureId");
  vtkDataArray* types = surface->GetPointData()->GetArray("FeatureType");
  if (!ids || !types)
  {
    ADD_FAILURE() << "the surface lacks FeatureId or FeatureType";
    return m;
  }
  std::map<int, std::vector<Eigen::Vector3d>> polypVertices;
  for (vtkIdType i = 0; i < n; ++i)
  {
    if (static_cast<int>(types->GetComponent(i, 0)) == 2)
    {
      double p[3];
      surface->GetPoint(i, p);
      polypVertices[static_cast<int>(ids->GetComponent(i, 0))].emplace_back(p[0], p[1], p[2]);
    }
  }
  for (const foldremoval::ColonFeature& f : features)
  {
    if (f.Type != 2)
    {
      continue;
    }
    PolypResult r{ f.Id, f.Radius, FitSphere(polypVertices[f.Id]), 0.0, 0.0 };
    r.ErrorPercent = 100.0 * (r.Fit.Radius - f.Radius) / f.Radius;
    r.CenterOffset = (r.Fit.Center - f.Center).norm();
    m.Polyps.push_back(r);
  }
  return m;
}

const char* ProfileName(int profile)
{
  return profile == vtkColonCTPhantomSource::HALF_SINE ? "half-sine" : "raised cosine";
}

void Print(const char* what, int profile, const Measurement& m)
{
  std::printf("%s, %s folds: %lld vertices, distance to the analytic wall mean %.4f voxel "
              "(%.4f mm), max %.4f voxel (%.4f mm; lumen side %.4f, tissue side %.4f mm) at "
              "(%.2f, %.2f, %.2f); voxel %.2f mm; surface %.2f s, distances %.2f s\n",
    what, ProfileName(profile), static_cast<long long>(m.Vertices), m.MeanMm / m.Voxel, m.MeanMm,
    m.MaxMm / m.Voxel, m.MaxMm, m.LumenSideMaxMm, m.TissueSideMaxMm, m.Worst.x(), m.Worst.y(),
    m.Worst.z(), m.Voxel, m.SurfaceSeconds, m.DistanceSeconds);
  for (const PolypResult& r : m.Polyps)
  {
    std::printf("  polyp %d: diameter %.3f mm vs %.3f mm true, error %+.2f %% (%d vertices), "
                "centre %.3f mm off\n",
      r.Id, 2.0 * r.Fit.Radius, 2.0 * r.TrueRadius, r.ErrorPercent, r.Fit.Used, r.CenterOffset);
  }
}

void ExpectPolypsWithin(const Measurement& m, double percent)
{
  ASSERT_EQ(m.Polyps.size(), 3u);
  for (const PolypResult& r : m.Polyps)
  {
    EXPECT_GE(r.Fit.Used, 30) << "polyp " << r.Id;
    EXPECT_LE(std::abs(r.ErrorPercent), percent) << "polyp " << r.Id;
    EXPECT_LE(r.CenterOffset, 0.15) << "polyp " << r.Id;
  }
}

} // namespace

TEST(LumenSurfaceAnalytic, DefaultsOnTheNoiseFreePhantom)
{
  const Clock::time_point start = Clock::now();
  {
    vtkNew<vtkColonCTPhantomSource> source;
    vtkNew<vtkColonLumenSurface> lumen;
    ASSERT_EQ(source->GetFoldProfile(), vtkColonCTPhantomSource::HALF_SINE);
    ASSERT_FALSE(lumen->GetSmoothing());
    ASSERT_FALSE(lumen->GetDecimation());
  }

  // The default: half-sine folds, the filter's defaults. Asserted.
  const Measurement m = Measure(vtkColonCTPhantomSource::HALF_SINE, false);
  Print("defaults", vtkColonCTPhantomSource::HALF_SINE, m);
  EXPECT_DOUBLE_EQ(m.Voxel, 0.8);
  EXPECT_GT(m.Vertices, 10000);
  EXPECT_LE(m.MeanMm / m.Voxel, 0.1);
  EXPECT_LE(m.MaxMm / m.Voxel, 0.35);
  ExpectPolypsWithin(m, 3.0);

  // Smoothing on keeps the mean and the polyps' size.
  const Measurement smoothed = Measure(vtkColonCTPhantomSource::HALF_SINE, true);
  Print("smoothing on", vtkColonCTPhantomSource::HALF_SINE, smoothed);
  EXPECT_LE(smoothed.MeanMm / smoothed.Voxel, 0.1);
  ExpectPolypsWithin(smoothed, 2.0);

  // The smooth-based (raised-cosine) folds meet the same limits.
  const Measurement raised = Measure(vtkColonCTPhantomSource::RAISED_COSINE, false);
  Print("defaults", vtkColonCTPhantomSource::RAISED_COSINE, raised);
  EXPECT_LE(raised.MeanMm / raised.Voxel, 0.1);
  EXPECT_LE(raised.MaxMm / raised.Voxel, 0.35);
  ExpectPolypsWithin(raised, 3.0);

  // What the brute-force ColonPhantom::DistanceToWall would have cost (lumen-side vertices
  // only, which is all it handles), from a sample.
  const foldremoval::ColonPhantom phantom(TestSpec(vtkColonCTPhantomSource::RAISED_COSINE));
  const Clock::time_point bruteStart = Clock::now();
  int sampled = 0;
  for (double s = 5.0; sampled < 100; s += 0.9, ++sampled)
  {
    const foldremoval::Frame f = phantom.FrameAt(s);
    const double phi = 0.7 * sampled;
    const Eigen::Vector3d e = std::cos(phi) * f.Normal + std::sin(phi) * f.Binormal;
    phantom.DistanceToWall(phantom.CenterlinePoint(s) + (phantom.WallRadius(s, phi) - 0.05) * e);
  }
  const double perCall = Seconds(bruteStart) / sampled;
  std::printf("DistanceToWall: %.2f ms a call, %.1f s for %lld vertices; ExactSignedDistance: "
              "%.3f ms a call\n",
    1e3 * perCall, perCall * m.Vertices, static_cast<long long>(m.Vertices),
    1e3 * m.DistanceSeconds / m.Vertices);
  std::printf("test time %.2f s\n", Seconds(start));
}

namespace
{
/// The 95th percentile of values (|distances| in voxels); 0 for none.
double Percentile95(std::vector<double> values)
{
  if (values.empty())
  {
    return 0.0;
  }
  const std::size_t k = static_cast<std::size_t>(0.95 * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

struct RealisticMeasurement
{
  std::vector<double> UnderAir, UnderFluid, NearLevel; // |distance| / voxel
  double MaxMm = 0.0;                                  // away from the collapse
  double TaggedUnderFluid = 0.0, UntaggedUnderAir = 0.0;
  double NearestCatheterMm = 1e9, NearestSmallBowelMm = 1e9;
  vtkIdType Vertices = 0;
};

RealisticMeasurement MeasureRealistic(bool taggedFluid, double noise)
{
  RealisticMeasurement m;
  vtkNew<vtkColonCTPhantomSource> source;
  source->SetPreset(vtkColonCTPhantomSource::REALISTIC);
  source->SetNoiseSigma(noise);
  vtkNew<vtkColonLumenSurface> lumen;
  lumen->SetInputConnection(source->GetOutputPort(0));
  lumen->SetTaggedFluid(taggedFluid);
  lumen->Update();
  vtkPolyData* surface = lumen->GetOutput();
  if (!surface || surface->GetNumberOfPoints() == 0)
  {
    ADD_FAILURE() << "an empty surface";
    return m;
  }
  foldremoval::ColonPhantomSpec spec =
    foldremoval::ColonPhantomPresetSpec(foldremoval::ColonPhantomPreset::Realistic);
  spec.NoiseSigma = noise;
  const foldremoval::ColonPhantom phantom(spec);
  const double voxel = 0.8, level = spec.Fluid.Level;
  vtkDataArray* tagged = surface->GetPointData()->GetArray("Tagged");
  EXPECT_EQ(tagged != nullptr, taggedFluid);
  std::int64_t fluidTagged = 0, airUntagged = 0;
  m.Vertices = surface->GetNumberOfPoints();
  for (vtkIdType i = 0; i < m.Vertices; ++i)
  {
    double p[3];
    surface->GetPoint(i, p);
    const Eigen::Vector3d x(p[0], p[1], p[2]);
    m.NearestCatheterMm = std::min(m.NearestCatheterMm, phantom.CatheterSignedDistance(x));
    m.NearestSmallBowelMm = std::min(m.NearestSmallBowelMm, phantom.SmallBowelSignedDistance(x));
    const double s = phantom.Query(x).ArcLength;
    if (std::abs(s - spec.Collapse.ArcLength) < 0.5 * spec.Collapse.Width + 1.0)
    {
      continue; // the collapse's dome: R changes too fast for the exact distance's search
    }
    const double d = std::abs(phantom.ExactSignedDistance(x));
    m.MaxMm = std::max(m.MaxMm, d);
    const bool isTagged = tagged && tagged->GetComponent(i, 0) > 0.5;
    if (x.y() > level + 1.0)
    {
      m.UnderFluid.push_back(d / voxel);
      fluidTagged += isTagged ? 1 : 0;
    }
    else if (x.y() < level - 1.0)
    {
      m.UnderAir.push_back(d / voxel);
      airUntagged += isTagged ? 0 : 1;
    }
    else
    {
      m.NearLevel.push_back(d / voxel);
    }
  }
  m.TaggedUnderFluid = m.UnderFluid.empty() ? 0.0 : double(fluidTagged) / m.UnderFluid.size();
  m.UntaggedUnderAir = m.UnderAir.empty() ? 0.0 : double(airUntagged) / m.UnderAir.size();
  std::printf("Realistic, tagged fluid %s, noise %.0f HU: %lld vertices; under air %zu (P95 %.3f "
              "voxel), under fluid %zu (P95 %.3f voxel), within 1 mm of the level %zu (P95 %.3f "
              "voxel); max %.3f mm; tagged under fluid %.4f, untagged under air %.4f; nearest "
              "catheter %.2f mm, small bowel %.2f mm\n",
    taggedFluid ? "on" : "off", noise, static_cast<long long>(m.Vertices), m.UnderAir.size(),
    Percentile95(m.UnderAir), m.UnderFluid.size(), Percentile95(m.UnderFluid), m.NearLevel.size(),
    Percentile95(m.NearLevel), m.MaxMm, m.TaggedUnderFluid, m.UntaggedUnderAir, m.NearestCatheterMm,
    m.NearestSmallBowelMm);
  return m;
}
} // namespace

TEST(LumenSurfaceAnalytic, RealisticPresetWithTaggedFluid)
{
  // On: the wall under the fluid as under the air, no membrane at the level, Tagged right, no
  // catheter or small bowel.
  for (double noise : { 0.0, 25.0 })
  {
    const RealisticMeasurement m = MeasureRealistic(true, noise);
    EXPECT_GT(m.UnderFluid.size(), 1000u);
    EXPECT_GT(m.UnderAir.size(), 5000u);
    EXPECT_LE(Percentile95(m.UnderAir), 0.35);
    EXPECT_LE(Percentile95(m.UnderFluid), 0.35);
    // Where the level meets the wall the cleared band leaves a lip of up to about a voxel
    // (Documentation/Design/LumenSurface.md, Limits); a membrane would lie up to R0 away.
    EXPECT_LE(Percentile95(m.NearLevel), 0.8);
    EXPECT_LT(m.MaxMm, 1.2);
    EXPECT_GE(m.TaggedUnderFluid, 0.99);
    EXPECT_GE(m.UntaggedUnderAir, 0.99);
    EXPECT_GT(m.NearestCatheterMm, 3.0);
    EXPECT_GT(m.NearestSmallBowelMm, 2.0);
  }
  // Off: the surface stops at the air-fluid level (none of it under the fluid), and the
  // catheter is still left out (Fill Lumen Islands).
  const RealisticMeasurement off = MeasureRealistic(false, 0.0);
  EXPECT_LT(off.UnderFluid.size(), 50u);
  EXPECT_GT(off.MaxMm, 2.0);
  EXPECT_GT(off.NearestCatheterMm, 3.0);
}
