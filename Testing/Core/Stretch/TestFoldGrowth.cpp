#include "FoldGrowth.h"

#include "FeatureMetrics.h"
#include "FoldPhantom.h"
#include "QuasistaticSolver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

using namespace foldremoval;

namespace
{
/// A fold phantom spec on an 80 x 40 mm sheet: one paper-sized fold (x0 = 40, w = 20, h = 5)
/// spanning extent of the width, and polyps (r = 4 mm) at the given (x, y).
FoldPhantomSpec Sheet(double extent, std::vector<std::array<double, 2>> polyps, double spacing,
  double width = 40.0)
{
  FoldPhantomSpec spec;
  spec.LengthX = 2.0 * width;
  spec.WidthY = width;
  spec.Spacing = spacing;
  FoldSpec fold{ spec.LengthX / 2.0, 20.0, 5.0 };
  fold.Extent = extent;
  spec.Folds = { fold };
  for (const auto& p : polyps)
  {
    spec.Polyps.push_back({ p[0], p[1], 4.0 });
  }
  return spec;
}

Eigen::VectorXi ToVector(const std::vector<int>& v)
{
  return Eigen::Map<const Eigen::VectorXi>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// The default stretch (fold growth, then the end pull to the automatic stop) and the phantom's
/// features measured before and after.
FeatureMetricsResult StretchAndMeasure(const FoldPhantom& phantom, bool growth)
{
  QuasistaticStretchOptions o;
  if (growth)
  {
    o.GrowthDisplacement = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions()).GrowthDisplacement;
  }
  const QuasistaticStretchResult r = RunQuasistaticStretch(phantom.Mesh, o);
  if (growth)
  {
    double targetMax = 0, resultMax = 0, regionMax = 0;
    const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
    for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
    {
      if (phantom.FeatureType[i] == FeatureFold)
      {
        const double t = phantom.Mesh.Points(i, 2) + o.GrowthDisplacement(i, 2);
        if (std::abs(phantom.Mesh.Points(i, 0) - 49.6) < 0.1 && phantom.Mesh.Points(i, 1) < 4)
          std::cout << " col " << phantom.Mesh.Points.row(i) << " f " << g.FoldHeight[i] << " cap "
                    << g.CapHeight[i] << "\n";
        if (!g.PolypRegion[i] && t > targetMax)
          std::cout << "  at " << phantom.Mesh.Points.row(i) << " f " << g.FoldHeight[i] << "\n";
        (g.PolypRegion[i] ? regionMax : targetMax) =
          std::max(g.PolypRegion[i] ? regionMax : targetMax, t);
        resultMax = std::max(resultMax, r.Points(i, 2));
      }
    }
    std::cout << "fold target max z " << targetMax << " (in polyp regions " << regionMax
              << "), result max z " << resultMax << ", regions " << g.NumberOfPolypRegions << "\n";
  }
  EXPECT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  TriangleMesh after = phantom.Mesh;
  after.Points = r.Points;
  std::cout << "stretch " << r.TotalSeconds << " s, " << r.Log.size()
            << " step attempts: " << r.Message << "\n";
  return ComputeFeatureMetrics(after, &phantom.Mesh, ToVector(phantom.FeatureId),
    ToVector(phantom.FeatureType), FeatureMetricsOptions());
}

void Print(const char* name, const FeatureMetricsResult& m)
{
  for (const FeatureMeasurement& f : m.Features)
  {
    std::cout << name << " feature " << f.Id << " type " << f.Type << ": height " << f.Before.Height
              << " -> " << f.After.Height << " (" << f.ChangePercent.Height << " %), width along "
              << f.ChangePercent.WidthAlongAxis << " %, across " << f.ChangePercent.WidthAcrossAxis
              << " %, curvature " << f.ChangePercent.MaximumCurvature << " %";
    if (f.Type == 2)
    {
      std::cout << " | rim width " << f.ChangePercent.RimPlaneWidth << " %, rim height "
                << f.ChangePercent.RimPlaneHeight << " %, geodesic " << f.ChangePercent.GeodesicDiameter
                << " %, area " << f.ChangePercent.SurfaceArea << " %";
    }
    std::cout << "\n";
  }
}
} // namespace

TEST(FoldGrowth, FindsThePartialFoldAndProtectsBothPolyps)
{
  const FoldPhantom phantom =
    GenerateFoldPhantom(Sheet(1.0 / 3.0, { { 20, 20 }, { 45, 20 } }, 0.8));
  const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  EXPECT_EQ(g.NumberOfPolypRegions, 2);
  EXPECT_NEAR(g.LargestFoldHeight, 5.0, 0.3);
  for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
  {
    const double x = phantom.Mesh.Points(i, 0), y = phantom.Mesh.Points(i, 1);
    const double wall = FoldPhantomHeight(Sheet(1.0 / 3.0, {}, 0.8), x, y);
    if (phantom.FeatureType[i] == FeaturePolyp)
    {
      ASSERT_GT(g.PolypRegion[i], 0) << "polyp point " << i << " outside every polyp region";
    }
    else if (g.PolypRegion[i] == 0 && (wall < 0.1 || wall > FoldGrowthOptions().MinimumFoldHeight))
    {
      ASSERT_NEAR(g.FoldHeight[i], wall, 0.35) << "at (" << x << ", " << y << ")";
    }
  }
}

TEST(FoldGrowth, StudyPartialFold)
{
  if (!std::getenv("FOLDREMOVAL_STUDY"))
  {
    GTEST_SKIP() << "set FOLDREMOVAL_STUDY=1";
  }
  const double spacing = std::atof(std::getenv("FOLDREMOVAL_STUDY"));
  const FoldPhantom phantom =
    GenerateFoldPhantom(Sheet(1.0 / 3.0, { { 20, 20 }, { 45, 20 } }, spacing > 0 ? spacing : 0.8));
  Print("growth", StretchAndMeasure(phantom, true));
  Print("pull", StretchAndMeasure(phantom, false));
  const FoldPhantom crest =
    GenerateFoldPhantom(Sheet(1.0 / 3.0, { { 20, 20 }, { 50, 20 } }, spacing > 0 ? spacing : 0.8));
  Print("growth-crest", StretchAndMeasure(crest, true));
  const FoldPhantom full =
    GenerateFoldPhantom(Sheet(1.0, { { 20, 20 }, { 45, 20 } }, spacing > 0 ? spacing : 0.8));
  Print("growth-full2d", StretchAndMeasure(full, true));
  const FoldPhantom wide = GenerateFoldPhantom(Sheet(1.0 / 3.0, { { 20, 30 }, { 65, 30 } }, 1.0, 60.0));
  Print("wide-side", StretchAndMeasure(wide, true));
  Print("wide-side-pull", StretchAndMeasure(wide, false));
  const FoldPhantom wideCrest = GenerateFoldPhantom(Sheet(1.0 / 3.0, { { 20, 30 }, { 70, 30 } }, 1.0, 60.0));
  Print("wide-crest", StretchAndMeasure(wideCrest, true));
}
