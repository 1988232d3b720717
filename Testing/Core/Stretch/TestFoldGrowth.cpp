#include "FoldGrowth.h"

#include "FeatureMetrics.h"
#include "FoldPhantom.h"
#include "PolypStressSheets.h"
#include "QuasistaticSolver.h"
#include "StructuredSheet.h"
#include "SurfaceCurvature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace foldremoval;
using foldremoval::testmesh::StructuredSheet;

namespace
{
/// A fold phantom: a sheet twice as long as wide with one paper-sized fold (w = 20, h = 5 mm)
/// in the middle of its length over extent of its width, and polyps (r = 4 mm) at (x, y).
FoldPhantomSpec Sheet(
  double width, double extent, std::vector<std::array<double, 2>> polyps, double spacing)
{
  FoldPhantomSpec spec;
  spec.LengthX = 2.0 * width;
  spec.WidthY = width;
  spec.Spacing = spacing;
  FoldSpec fold{ width - 10.0, 20.0, 5.0 };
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

/// The stretch (Fold Growth + End Pull, or the paper's end pull) to the automatic stop and the
/// phantom's features measured before and after.
FeatureMetricsResult StretchAndMeasure(const FoldPhantom& phantom, bool growth)
{
  QuasistaticStretchOptions o;
  if (growth)
  {
    const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
    EXPECT_TRUE(g.Error.empty()) << g.Error;
    o.GrowthDisplacement = g.GrowthDisplacement;
  }
  const QuasistaticStretchResult r = RunQuasistaticStretch(phantom.Mesh, o);
  EXPECT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  std::cout << (growth ? "Fold Growth: " : "End Pull: ") << r.Message << "\n";
  TriangleMesh after = phantom.Mesh;
  after.Points = r.Points;
  FeatureMetricsOptions m;
  m.Curvature.Radius = 2.5; // a few mesh spacings of the 1 mm sheets
  return ComputeFeatureMetrics(
    after, &phantom.Mesh, ToVector(phantom.FeatureId), ToVector(phantom.FeatureType), m);
}

void Print(const std::string& name, const FeatureMetricsResult& m)
{
  for (const FeatureMeasurement& f : m.Features)
  {
    std::cout << name << ", feature " << f.Id << (f.Type == 1 ? " (fold)" : " (polyp)")
              << ": height " << f.ChangePercent.Height << " %, curvature "
              << f.ChangePercent.MaximumCurvature << " %";
    if (f.Type == 2)
    {
      std::cout << ", rim-plane width " << f.ChangePercent.RimPlaneWidth << " %, geodesic "
                << f.ChangePercent.GeodesicDiameter << " %, area " << f.ChangePercent.SurfaceArea
                << " %";
    }
    std::cout << "\n";
  }
}

/// The change of feature id's measures.
const FeatureShape& Change(const FeatureMetricsResult& m, int id)
{
  for (const FeatureMeasurement& f : m.Features)
  {
    if (f.Id == id)
    {
      return f.ChangePercent;
    }
  }
  throw std::runtime_error("no feature " + std::to_string(id));
}

/// Expects the polyps (features 2 and 3) to keep their own shape.
void ExpectPolypsKeepTheirShape(const FeatureMetricsResult& m, const std::string& name)
{
  for (int id : { 2, 3 })
  {
    const FeatureShape& c = Change(m, id);
    EXPECT_LT(std::abs(c.RimPlaneWidth), 2.0) << name << ", polyp " << id;
    EXPECT_LT(std::abs(c.GeodesicDiameter), 2.0) << name << ", polyp " << id;
    EXPECT_LT(std::abs(c.SurfaceArea), 2.0) << name << ", polyp " << id;
    EXPECT_LT(std::abs(c.MaximumCurvature), 10.0) << name << ", polyp " << id;
  }
}

/// The growth that takes every point of the sheet down to z = 0 (its flat footprint).
PointMatrix GrowthToTheFlatFootprint(const TriangleMesh& sheet)
{
  PointMatrix growth = PointMatrix::Zero(sheet.NumberOfPoints(), 3);
  growth.col(2) = -sheet.Points.col(2);
  return growth;
}
} // namespace

TEST(FoldGrowth, FindsThePartialFoldAndProtectsBothPolyps)
{
  const FoldPhantomSpec spec = Sheet(40.0, 1.0 / 3.0, { { 20, 20 }, { 45, 20 } }, 0.8);
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  EXPECT_EQ(g.NumberOfPolypRegions, 2);
  EXPECT_NEAR(g.LargestFoldHeight, 5.0, 0.3);
  FoldPhantomSpec wall = spec;
  wall.Polyps.clear();
  for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
  {
    const double x = phantom.Mesh.Points(i, 0), y = phantom.Mesh.Points(i, 1);
    const double fold = FoldPhantomHeight(wall, x, y);
    if (phantom.FeatureType[i] == FeaturePolyp)
    {
      ASSERT_GT(g.PolypRegion[i], 0) << "polyp point " << i << " outside every polyp region";
    }
    else if (g.PolypRegion[i] == 0 && (fold < 0.1 || fold > FoldGrowthOptions().MinimumFoldHeight))
    {
      ASSERT_NEAR(g.FoldHeight[i], fold, 0.35) << "at (" << x << ", " << y << ")";
    }
  }
}

TEST(FoldGrowth, FlatSheetGrowsNothing)
{
  const TriangleMesh sheet = StructuredSheet(60.0, 30.0, 0.5, [](double, double) { return 0.0; });
  const FoldGrowthField g = ComputeFoldGrowth(sheet, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  EXPECT_EQ(g.NumberOfPolypRegions, 0);
  EXPECT_LT(g.GrowthDisplacement.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FoldGrowth, PolypDomesMoveRigidly)
{
  // The polyp on the fold's side: the growth moves its dome (above its foot) as a rigid body.
  const FoldPhantom phantom = GenerateFoldPhantom(Sheet(60.0, 1.0 / 3.0, { { 55, 30 } }, 1.0));
  const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  std::vector<Eigen::Index> dome;
  double highest = 0.0;
  for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
  {
    highest = std::max(highest, g.PolypRegion[i] > 0 ? g.CapHeight[i] : 0.0);
  }
  for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
  {
    if (g.PolypRegion[i] > 0 && g.CapHeight[i] >= 0.5 * highest)
    {
      dome.push_back(i);
    }
  }
  ASSERT_GT(dome.size(), 20u);
  const PointMatrix grown = phantom.Mesh.Points + g.GrowthDisplacement;
  double worst = 0.0, moved = 0.0;
  for (std::size_t a = 0; a < dome.size(); a += 3)
  {
    moved = std::max(moved, g.GrowthDisplacement.row(dome[a]).norm());
    for (std::size_t b = a + 1; b < dome.size(); b += 3)
    {
      const double before =
        (phantom.Mesh.Points.row(dome[a]) - phantom.Mesh.Points.row(dome[b])).norm();
      const double after = (grown.row(dome[a]) - grown.row(dome[b])).norm();
      worst = std::max(worst, std::abs(after - before));
    }
  }
  EXPECT_GT(moved, 1.0); // it does move with the fold under it
  EXPECT_LT(worst, 1e-9);
}

TEST(FoldGrowth, PiecesOfOnePolypAreJoined)
{
  // Two hemispheres (r = 3 mm) on a flat sheet: 2 mm apart they are taken for the pieces of one
  // polyp (Colon Flatten can split a polyp's image so) and move as one; 12 mm apart they are two.
  for (const auto& [gap, regions] : { std::pair(2.0, 1), std::pair(12.0, 2) })
  {
    const double c1 = 12.0, c2 = 12.0 + 6.0 + gap;
    const TriangleMesh sheet = StructuredSheet(60.0, 40.0, 0.5,
      [c1, c2](double x, double y)
      {
        const double d1 = (x - 30.0) * (x - 30.0) + (y - c1) * (y - c1);
        const double d2 = (x - 30.0) * (x - 30.0) + (y - c2) * (y - c2);
        return std::sqrt(std::max(0.0, 9.0 - std::min(d1, d2)));
      });
    const FoldGrowthField g = ComputeFoldGrowth(sheet, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    EXPECT_EQ(g.NumberOfPolypRegions, regions) << "gap " << gap << " mm";
    EXPECT_LT(g.LargestFoldHeight, 0.05) << "gap " << gap << " mm: nothing to grow";
  }
}

TEST(FoldGrowth, NoPolypPointSinksBelowTheWall)
{
  // A polyp on a partial fold's crest sinks with the fold under it; its rigid base cannot
  // follow the crest's unrolling, and the wall (z = 0 here) stops the edges of its foot.
  const FoldPhantom phantom = GenerateFoldPhantom(Sheet(60.0, 1.0 / 3.0, { { 60, 30 } }, 1.0));
  const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  ASSERT_EQ(g.NumberOfPolypRegions, 1);
  double lowest = 0.0, sunk = 0.0;
  for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
  {
    if (g.PolypRegion[i] > 0)
    {
      lowest = std::min(lowest, phantom.Mesh.Points(i, 2) + g.GrowthDisplacement(i, 2));
      sunk = std::min(sunk, g.GrowthDisplacement(i, 2));
    }
  }
  EXPECT_LT(sunk, -2.0); // the polyp does come down with the fold
  EXPECT_GT(lowest, -1e-6);
}

TEST(FoldGrowth, BadOptionsAndSheetsGiveClearErrors)
{
  const TriangleMesh sheet = StructuredSheet(20.0, 10.0, 1.0, [](double, double) { return 0.0; });
  const std::vector<std::pair<std::function<void(FoldGrowthOptions&)>, std::string>> cases = {
    { [](FoldGrowthOptions& o) { o.Axis.setZero(); }, "zero length" },
    { [](FoldGrowthOptions& o) { o.MaximumFoldWidth = 0.0; }, "maximum fold width" },
    { [](FoldGrowthOptions& o) { o.MaximumPolypDiameter = -1.0; }, "maximum polyp diameter" },
    { [](FoldGrowthOptions& o) { o.MinimumFoldHeight = -1.0; }, "minimum fold height" },
    { [](FoldGrowthOptions& o) { o.MinimumPolypHeight = 0.0; }, "minimum polyp height" },
    { [](FoldGrowthOptions& o) { o.PolypMargin = NAN; }, "polyp margin" },
    { [](FoldGrowthOptions& o) { o.PolypFootFraction = 1.0; }, "polyp foot fraction" },
    { [](FoldGrowthOptions& o) { o.DetectedPolypTopFraction = 1.0; }, "detected polyp top" },
    { [](FoldGrowthOptions& o) { o.DetectedPolypTopFraction = -0.1; }, "detected polyp top" },
    { [](FoldGrowthOptions& o) { o.DetectedPolypTopFraction = NAN; }, "detected polyp top" },
    { [](FoldGrowthOptions& o) { o.GridSpacing = -1.0; }, "grid spacing" },
    { [](FoldGrowthOptions& o) { o.GridSpacing = 1e-4; }, "coarser Fold Grid Spacing" },
    { [](FoldGrowthOptions& o) { o.CurvatureCopyEdgeLength = -1.0; }, "curvature copy" },
    { [](FoldGrowthOptions& o) { o.CurvatureCopyEdgeLength = NAN; }, "curvature copy" },
    { [](FoldGrowthOptions& o) { o.EndBandWidth = -1.0; }, "end band width" },
    { [](FoldGrowthOptions& o) { o.EndBandWidth = NAN; }, "end band width" },
  };
  for (const auto& c : cases)
  {
    FoldGrowthOptions o;
    c.first(o);
    const FoldGrowthField g = ComputeFoldGrowth(sheet, o);
    EXPECT_NE(g.Error.find(c.second), std::string::npos)
      << "expected '" << c.second << "', got '" << g.Error << "'";
  }
  // A closed tube has no side up.
  TriangleMesh tube;
  const int around = 24, along = 10;
  tube.Points.resize(around * along, 3);
  tube.Triangles.resize(2 * around * (along - 1), 3);
  for (int k = 0; k < along; ++k)
  {
    for (int a = 0; a < around; ++a)
    {
      const double phi = 2.0 * M_PI * a / around;
      tube.Points.row(k * around + a) << k, 5.0 * std::cos(phi), 5.0 * std::sin(phi);
      if (k + 1 < along)
      {
        const int p = k * around + a, q = k * around + (a + 1) % around;
        tube.Triangles.row(2 * p) << p, p + around, q;
        tube.Triangles.row(2 * p + 1) << q, p + around, q + around;
      }
    }
  }
  EXPECT_NE(
    ComputeFoldGrowth(tube, FoldGrowthOptions()).Error.find("no common side"), std::string::npos);
  EXPECT_NE(ComputeFoldGrowth(TriangleMesh(), FoldGrowthOptions()).Error.find("no triangles"),
    std::string::npos);
  // Bad indices and coordinates are refused, not passed on to the curvature (which throws).
  TriangleMesh outside = sheet;
  outside.Triangles(3, 2) = outside.NumberOfPoints() + 4;
  EXPECT_NE(
    ComputeFoldGrowth(outside, FoldGrowthOptions()).Error.find("outside"), std::string::npos);
  TriangleMesh notFinite = sheet;
  notFinite.Points(7, 1) = NAN;
  EXPECT_NE(ComputeFoldGrowth(notFinite, FoldGrowthOptions()).Error.find("NaN"), std::string::npos)
    << ComputeFoldGrowth(notFinite, FoldGrowthOptions()).Error;
}

TEST(FoldGrowth, PartialFoldsComeDownWhilePolypsKeepTheirShape)
{
  // The study sheet: 120 x 60 mm at 1 mm, a fold over the middle third of the width,
  // a polyp on the flat wall and one on the fold's side or crest.
  // The target for a partial fold: at least 75 % down, with the polyp on it intact;
  // measured: -95 % (side) and -89 % (crest).
  for (const auto& [polypX, foldDrop] : { std::pair(55.0, -90.0), std::pair(60.0, -85.0) })
  {
    const std::string name = polypX == 55.0 ? "side polyp" : "crest polyp";
    const FoldPhantom phantom =
      GenerateFoldPhantom(Sheet(60.0, 1.0 / 3.0, { { 20, 30 }, { polypX, 30 } }, 1.0));
    const FeatureMetricsResult growth = StretchAndMeasure(phantom, true);
    const FeatureMetricsResult pull = StretchAndMeasure(phantom, false);
    Print("Fold Growth, partial fold, " + name, growth);
    Print("End Pull, partial fold, " + name, pull);
    EXPECT_LT(Change(growth, 1).Height, foldDrop) << name;
    EXPECT_GT(Change(pull, 1).Height, -15.0) << name;
    ExpectPolypsKeepTheirShape(growth, "Fold Growth, " + name);
  }
}

/// The sheet with the growth displacement added (the folds' grown rest shape, the polyps moved)
/// measured against the sheet.
FeatureMetricsResult MeasureGrownShape(const FoldPhantom& phantom, double curvatureRadius)
{
  const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  EXPECT_TRUE(g.Error.empty()) << g.Error;
  TriangleMesh grown = phantom.Mesh;
  grown.Points += g.GrowthDisplacement;
  FeatureMetricsOptions m;
  m.Curvature.Radius = curvatureRadius;
  return ComputeFeatureMetrics(
    grown, &phantom.Mesh, ToVector(phantom.FeatureId), ToVector(phantom.FeatureType), m);
}

TEST(FoldGrowth, PartialFoldsOfOtherSizesGrowFlat)
{
  // Folds over a third of the width, 20 mm along the axis, on sheets of other widths, mesh
  // spacings and fold heights, each with a polyp on the flat wall and one on the fold's side
  // or crest; and the Fold Phantom's Partial Fold preset (40 mm wide at 0.4 mm, a third of its
  // width is 13 mm, all of it taper, and the side polyp covers most of it). The grown shape is
  // what the stretch lays the folds down to (within a few percent of the fold height). Before
  // the rigid motion of a polyp followed the ring of wall around it, and before the fold under
  // a polyp continued the fold's taper, the Partial Fold preset grew to -50 %.
  struct Case
  {
    std::string Name;
    FoldPhantomSpec Spec;
    double FoldDrop;
  };
  std::vector<Case> cases = { { "Partial Fold preset", PartialFoldSpec(), -80.0 },
    { "40 mm at 0.8 mm, side", Sheet(40.0, 1.0 / 3.0, { { 20, 20 }, { 45, 20 } }, 0.8), -85.0 },
    { "60 mm at 0.5 mm, side", Sheet(60.0, 1.0 / 3.0, { { 20, 30 }, { 55, 30 } }, 0.5), -77.0 },
    { "60 mm at 1 mm, crest", Sheet(60.0, 1.0 / 3.0, { { 20, 30 }, { 60, 30 } }, 1.0), -85.0 },
    { "90 mm at 1 mm, side", Sheet(90.0, 1.0 / 3.0, { { 20, 45 }, { 85, 45 } }, 1.0), -90.0 } };
  Case low{ "60 mm at 1 mm, a 3 mm fold, side",
    Sheet(60.0, 1.0 / 3.0, { { 20, 30 }, { 55, 30 } }, 1.0), -88.0 };
  low.Spec.Folds[0].Height = 3.0;
  cases.push_back(low);
  for (const Case& c : cases)
  {
    const FoldPhantom phantom = GenerateFoldPhantom(c.Spec);
    const FeatureMetricsResult m = MeasureGrownShape(phantom, c.Spec.Spacing >= 1.0 ? 2.5 : 1.5);
    Print("grown, " + c.Name, m);
    EXPECT_LT(Change(m, 1).Height, c.FoldDrop) << c.Name;
    const FeatureShape& flat = Change(m, 2); // the limits for a polyp on the wall
    EXPECT_LT(std::abs(flat.RimPlaneWidth), 2.0) << c.Name;
    EXPECT_LT(std::abs(flat.GeodesicDiameter), 2.0) << c.Name;
    EXPECT_LT(std::abs(flat.MaximumCurvature), 5.0) << c.Name;
    const FeatureShape& onFold = Change(m, 3); // and for one on a fold
    EXPECT_LT(std::abs(onFold.RimPlaneWidth), 10.0) << c.Name;
    EXPECT_LT(std::abs(onFold.GeodesicDiameter), 10.0) << c.Name;
    EXPECT_LT(std::abs(onFold.MaximumCurvature), 15.0) << c.Name;
  }
}

TEST(FoldGrowth, PartialFoldPresetComesDownFromTheCoarseMesh)
{
  // The Fold Phantom's Partial Fold preset (21k points): the load path is traced on a coarser
  // simulation mesh, and its state, with the growth's detail between the coarse points added,
  // converges on the input mesh (the stretch does not start again from rest there).
  const FoldPhantom phantom = GenerateFoldPhantom(PartialFoldSpec());
  QuasistaticStretchOptions o;
  const FoldGrowthField g = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  o.GrowthDisplacement = g.GrowthDisplacement;
  const QuasistaticStretchResult r = RunQuasistaticStretch(phantom.Mesh, o);
  ASSERT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  std::cout << "Partial Fold preset, Fold Growth: " << r.Message << "\n";
  EXPECT_TRUE(r.StoppedAutomatically);
  EXPECT_GT(r.LevelPoints.size(), 1u);
  EXPECT_NE(r.Message.find("the final state on this mesh"), std::string::npos) << r.Message;
  EXPECT_EQ(r.Message.find("from rest"), std::string::npos) << r.Message;
  TriangleMesh after = phantom.Mesh;
  after.Points = r.Points;
  FeatureMetricsOptions m;
  m.Curvature.Radius = 1.5;
  const FeatureMetricsResult measured = ComputeFeatureMetrics(
    after, &phantom.Mesh, ToVector(phantom.FeatureId), ToVector(phantom.FeatureType), m);
  Print("Fold Growth, Partial Fold preset", measured);
  EXPECT_LT(Change(measured, 1).Height, -80.0); // measured -89 %; the target: -75 %
  const FeatureShape& side = Change(measured, 3);
  EXPECT_LT(std::abs(side.RimPlaneWidth), 10.0);
  EXPECT_LT(std::abs(side.GeodesicDiameter), 10.0);
  EXPECT_LT(std::abs(side.MaximumCurvature), 15.0);
}

TEST(FoldGrowth, FullFoldComesDownFurtherThanByThePull)
{
  FoldPhantomSpec spec = PaperFig2dSpec();
  spec.Spacing = 0.8;
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  const FeatureMetricsResult growth = StretchAndMeasure(phantom, true);
  Print("Fold Growth, Paper Fig. 2d", growth);
  EXPECT_LT(Change(growth, 1).Height, -90.0);
  const FeatureShape& flat = Change(growth, 2);
  EXPECT_LT(std::abs(flat.RimPlaneWidth), 2.0);
  EXPECT_LT(std::abs(flat.MaximumCurvature), 5.0);
  const FeatureShape& side = Change(growth, 3); // the limits for a polyp on a fold
  EXPECT_LT(std::abs(side.RimPlaneWidth), 10.0);
  EXPECT_LT(std::abs(side.GeodesicDiameter), 10.0);
  EXPECT_LT(std::abs(side.MaximumCurvature), 15.0);
}

TEST(QuasistaticSolver, GrowthOptionsAreChecked)
{
  const TriangleMesh sheet = StructuredSheet(20.0, 10.0, 1.0, [](double, double) { return 0.0; });
  const Eigen::Index n = sheet.NumberOfPoints();
  const std::vector<std::pair<std::function<void(QuasistaticStretchOptions&)>, std::string>>
    cases = {
      { [n](QuasistaticStretchOptions& o) { o.GrowthDisplacement = PointMatrix::Zero(n - 1, 3); },
        "one row per point" },
      { [n](QuasistaticStretchOptions& o)
        {
          o.GrowthDisplacement = PointMatrix::Zero(n, 3);
          o.GrowthDisplacement(3, 2) = NAN;
        },
        "not finite" },
      { [n](QuasistaticStretchOptions& o)
        {
          o.GrowthDisplacement = PointMatrix::Zero(n, 3);
          o.GrowthShare = 1.0;
        },
        "growth share must lie in (0, 1)" },
      { [n](QuasistaticStretchOptions& o)
        {
          o.GrowthDisplacement = PointMatrix::Zero(n, 3);
          o.Inertial = true;
        },
        "inertial mode" },
      { [&sheet](QuasistaticStretchOptions& o)
        {
          o.GrowthDisplacement = PointMatrix::Zero(sheet.NumberOfPoints(), 3);
          o.GrowthDisplacement.col(0) = -sheet.Points.col(0); // every point onto x = 0
        },
        "collapses triangle" },
    };
  for (const auto& c : cases)
  {
    QuasistaticStretchOptions o;
    c.first(o);
    const QuasistaticStretchResult r = RunQuasistaticStretch(sheet, o);
    EXPECT_EQ(r.Status, StretchStatus::Error);
    EXPECT_NE(r.Message.find(c.second), std::string::npos)
      << "expected '" << c.second << "', got '" << r.Message << "'";
  }
}

TEST(QuasistaticSolver, CarriedGrowthStatesKeepTheGrowthBetweenTheCoarsePoints)
{
  // A fold narrower than a few coarse spacings (3 mm across, 2 mm high) on a 20k-point sheet,
  // whose load path is traced on a coarser mesh. Its growth (flat into its footprint) is
  // compatible, so at the end of the growth both levels lie flat. The coarse level grows its
  // own points only; the time steps carried to the input mesh add the growth between them, and
  // the carried grown state is flat on the input mesh too (the coarse displacement alone would
  // leave the fold's shape as its interpolation error between the coarse points).
  const auto fold = [](double x, double)
  { return x > 38.5 && x < 41.5 ? 2.0 * std::sin(M_PI * (x - 38.5) / 3.0) : 0.0; };
  const TriangleMesh sheet = StructuredSheet(80.0, 40.0, 0.4, fold);
  QuasistaticStretchOptions o;
  o.GrowthDisplacement = GrowthToTheFlatFootprint(sheet);
  const QuasistaticStretchResult r = RunQuasistaticStretch(sheet, o);
  ASSERT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  ASSERT_GT(r.LevelPoints.size(), 1u) << r.Message;
  EXPECT_NE(r.Message.find("the final state on this mesh"), std::string::npos) << r.Message;
  int grownSteps = 0;
  for (std::size_t k = 1; k + 1 < r.StepPoints.size(); ++k)
  {
    if (std::abs(r.StepLoadFractions[k] - o.GrowthShare) < 1e-12)
    {
      const double height = r.StepPoints[k].col(2).cwiseAbs().maxCoeff();
      std::cout << "carried step at load " << r.StepLoadFractions[k] << ": largest height "
                << height << " mm\n";
      EXPECT_LT(height, 0.02 * 2.0);
      ++grownSteps;
    }
  }
  EXPECT_EQ(grownSteps, 1);
}

TEST(QuasistaticSolver, TheFoldsGrowFlatBeforeTheEndsArePulled)
{
  // A full-width fold grown into its footprint over the first 30 % of the load path (no end
  // force meanwhile), then pulled to the automatic stop: the fold is gone, the log in order.
  const auto fold = [](double x, double)
  { return x > 15.0 && x < 25.0 ? 3.0 * std::sin(M_PI * (x - 15.0) / 10.0) : 0.0; };
  const TriangleMesh sheet = StructuredSheet(40.0, 16.0, 0.5, fold);
  QuasistaticStretchOptions o;
  o.GrowthDisplacement = GrowthToTheFlatFootprint(sheet);
  const QuasistaticStretchResult r = RunQuasistaticStretch(sheet, o);
  ASSERT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  EXPECT_TRUE(r.StoppedAutomatically);
  EXPECT_LT(r.Points.col(2).cwiseAbs().maxCoeff(), 0.05 * 3.0);
  double lastGrowth = 0.0;
  for (const StretchStepLog& log : r.Log)
  {
    if (!log.Accepted)
    {
      continue;
    }
    EXPECT_GE(log.GrowthFraction, lastGrowth);
    lastGrowth = log.GrowthFraction;
    if (log.LoadFraction <= o.GrowthShare)
    {
      EXPECT_NEAR(log.GrowthFraction, log.LoadFraction / o.GrowthShare, 1e-12);
      EXPECT_EQ(log.EndForce, 0.0);
    }
    else
    {
      EXPECT_EQ(log.GrowthFraction, 1.0);
      EXPECT_GT(log.EndForce, 0.0);
    }
  }
  EXPECT_EQ(lastGrowth, 1.0);
  // The fields of a stored step are measured from that step's grown rest shapes.
  const StretchFieldOutputs final =
    ComputeStretchFields(sheet, o, r.StepPoints.back(), r.StepLoadFractions.back());
  EXPECT_LT((final.PointStretches - r.PointStretches).cwiseAbs().maxCoeff(), 1e-12);
  const StretchFieldOutputs ungrown = ComputeStretchFields(sheet, o, sheet.Points, 0.0);
  EXPECT_LT((ungrown.PointStretches.array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(FoldGrowth, APolypAcrossTheCutThatTheCapsMissIsKept)
{
  // A polyp on the flat wall (radius 5 mm, 4 mm high) whose centre lies 1.5 mm inside the
  // sheet's edge y = 0: the cut went through it, and its other piece lies at the edge y = W.
  // The caps, domes and the bumps off the edge find the larger piece only, and the smaller one
  // was grown flat with the wall (3.8 mm high, 0.1 mm after). The sheet detection joins both
  // pieces across the cut; trimmed, it keeps them both; and so do the compact bumps read on the
  // grid continued across the cut, without it.
  const double W = 60.0, radius = 5.0, height = 4.0, centerY = 1.5;
  auto polyp = [=](double x, double y)
  {
    const double dy = std::min(std::abs(y - centerY), W - y + centerY);
    const double r2 = (x - 30.0) * (x - 30.0) + dy * dy;
    return r2 < radius * radius ? std::max(0.0, std::sqrt(radius * radius - r2) - (radius - height))
                                : 0.0;
  };
  const TriangleMesh sheet = StructuredSheet(60.0, W, 1.0, polyp);
  for (bool detection : { false, true })
  {
    FoldGrowthOptions o;
    o.SheetDetectionPolyps = detection;
    const FoldGrowthField g = ComputeFoldGrowth(sheet, o);
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    std::array<double, 2> before{ 0.0, 0.0 }, after{ 0.0, 0.0 }; // per piece: y < W/2, y > W/2
    int points = 0, inRegion = 0;
    for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
    {
      const int piece = sheet.Points(i, 1) > 0.5 * W ? 1 : 0;
      before[piece] = std::max(before[piece], sheet.Points(i, 2));
      after[piece] = std::max(after[piece], sheet.Points(i, 2) + g.GrowthDisplacement(i, 2));
      if (sheet.Points(i, 2) > 0.1)
      {
        ++points;
        inRegion += g.PolypRegion[i] > 0 ? 1 : 0;
      }
    }
    std::cout << (detection ? "with" : "without") << " the sheet detection: pieces " << before[0]
              << " -> " << after[0] << " mm and " << before[1] << " -> " << after[1] << " mm high, "
              << inRegion << " of " << points << " polyp points in a region\n";
    EXPECT_NEAR(after[0], before[0], 0.02 * before[0]);
    EXPECT_NEAR(after[1], before[1], 0.02 * before[1]);
    EXPECT_EQ(inRegion, points);
  }
}

TEST(FoldGrowth, TheCurvatureCopyIsNotMadeOnTheUsualSheets)
{
  // The presets' 0.4 mm spacing (and coarser CT sheets): the default curvature copy is not
  // taken, and the growth field is the one computed without it, bit for bit.
  const FoldPhantom phantom = GenerateFoldPhantom(PartialFoldSpec());
  SurfaceCurvatureOptions curvature;
  curvature.CoarseCopyEdgeLength = FoldGrowthOptions().CurvatureCopyEdgeLength;
  EXPECT_FALSE(UsesCoarseCopy(phantom.Mesh, curvature));
  FoldGrowthOptions exact;
  exact.CurvatureCopyEdgeLength = 0.0;
  const FoldGrowthField a = ComputeFoldGrowth(phantom.Mesh, FoldGrowthOptions());
  const FoldGrowthField b = ComputeFoldGrowth(phantom.Mesh, exact);
  ASSERT_TRUE(a.Error.empty() && b.Error.empty()) << a.Error << b.Error;
  EXPECT_EQ(a.NumberOfPolypRegions, 2);
  EXPECT_EQ((a.GrowthDisplacement.array() != b.GrowthDisplacement.array()).count(), 0);
  EXPECT_TRUE(a.PolypRegion == b.PolypRegion);
}

TEST(FoldGrowth, TheCurvatureCopyGivesTheSameGrownShape)
{
  // A sheet finer than the copy's edge needs (0.25 mm spacing against a copy at 0.6 mm, the
  // fits then about 20 points instead of 110: coarser than the default's ratio, so a stricter
  // check): the partial fold with a polyp on the flat wall and one on its side.
  const FoldPhantom phantom =
    GenerateFoldPhantom(Sheet(30.0, 1.0 / 3.0, { { 10, 15 }, { 25, 15 } }, 0.25));
  FoldGrowthOptions copy, exact;
  copy.CurvatureCopyEdgeLength = 0.6;
  exact.CurvatureCopyEdgeLength = 0.0;
  SurfaceCurvatureOptions curvature;
  curvature.CoarseCopyEdgeLength = copy.CurvatureCopyEdgeLength;
  ASSERT_TRUE(UsesCoarseCopy(phantom.Mesh, curvature));
  const FoldGrowthField a = ComputeFoldGrowth(phantom.Mesh, copy);
  const FoldGrowthField b = ComputeFoldGrowth(phantom.Mesh, exact);
  ASSERT_TRUE(a.Error.empty() && b.Error.empty()) << a.Error << b.Error;
  EXPECT_EQ(b.NumberOfPolypRegions, 2);
  EXPECT_EQ(a.NumberOfPolypRegions, b.NumberOfPolypRegions);
  const Eigen::VectorXd difference = (a.GrowthDisplacement - b.GrowthDisplacement).rowwise().norm();
  std::cout << "[ info ] growth displacement, copy - exact: largest " << difference.maxCoeff()
            << " mm, mean " << difference.mean() << " mm\n";
  EXPECT_LT(difference.mean(), 0.005);
  // The grown fold's height and the polyps' apexes within 0.5 % of their heights.
  for (int feature = 1; feature <= 3; ++feature)
  {
    double topA = -1e300, topB = -1e300;
    for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
    {
      if (phantom.FeatureId[i] == feature)
      {
        topA = std::max(topA, phantom.Mesh.Points(i, 2) + a.GrowthDisplacement(i, 2));
        topB = std::max(topB, phantom.Mesh.Points(i, 2) + b.GrowthDisplacement(i, 2));
      }
    }
    EXPECT_NEAR(topA, topB, 0.005 * phantom.Features[feature].Height) << "feature " << feature;
  }
}

namespace
{
/// A sheet that ends in a collapse's narrowing, as a segment's closed end flattens: the wall
/// rises to 5 mm over the first 2.5 mm (a raised cosine, 0.5 mm high at the 2 mm band's
/// edge), then 2.5 mm of flat wall, then a full-width fold 4 mm high and 8 mm wide (x = 5 ..
/// 13), flat wall to x = 30.
double NarrowingThenFold(double x, double)
{
  const double ramp = x < 2.5 ? 2.5 * (1.0 + std::cos(M_PI * x / 2.5)) : 0.0;
  const double fold =
    x > 5.0 && x < 13.0 ? 2.0 * (1.0 - std::cos(2.0 * M_PI * (x - 5.0) / 8.0)) : 0.0;
  return ramp + fold;
}
} // namespace

TEST(FoldGrowth, TheClampedEndBandsDoNotGrow)
{
  // The narrowing at the sheet's end reads as fold (it is narrower than the base's window
  // along the axis), and the stretch's 2 mm end band lies on it. The clamp holds the band
  // where it is, so growth there is a grown place it cannot reach: it moved the wall between
  // the band and the fold off its place (lifted 0.8 mm on the Realistic preset's segment 1,
  // with the fold's near foot). Held at nothing in the bands and brought in over the next band
  // width, the growth leaves that wall in place and the fold flatter.
  const TriangleMesh sheet = StructuredSheet(30.0, 16.0, 0.25, NarrowingThenFold);
  FoldGrowthOptions free, held;
  held.EndBandWidth = 2.0;
  const FoldGrowthField a = ComputeFoldGrowth(sheet, free);
  const FoldGrowthField b = ComputeFoldGrowth(sheet, held);
  ASSERT_TRUE(a.Error.empty()) << a.Error;
  ASSERT_TRUE(b.Error.empty()) << b.Error;
  double bandGrowthBefore = 0.0;
  for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
  {
    const double x = sheet.Points(i, 0);
    const double d = std::min(x, 30.0 - x);
    if (d <= 2.0)
    {
      bandGrowthBefore = std::max(bandGrowthBefore, a.GrowthDisplacement.row(i).norm());
      EXPECT_EQ(b.GrowthDisplacement.row(i).norm(), 0.0) << "x = " << x;
      EXPECT_EQ(b.FoldHeight[i], 0.0);
    }
    else if (d >= 4.0)
    {
      EXPECT_EQ((b.GrowthDisplacement.row(i) - a.GrowthDisplacement.row(i)).norm(), 0.0)
        << "x = " << x;
    }
    else
    {
      EXPECT_LE(b.GrowthDisplacement.row(i).norm(), a.GrowthDisplacement.row(i).norm() + 1e-12);
    }
  }
  EXPECT_GT(bandGrowthBefore, 1.0) << "the narrowing in the band reads as fold";
  EXPECT_GT(b.LargestFoldHeight, 3.5) << "the fold itself still grows";

  // Stretched (Fold Growth + End Pull, the automatic stop): how far the wall between the band
  // and the fold moves across the sheet, and the relief left on the fold (highest minus lowest
  // point), against the grown field without the hold (0.37 -> 0.15 mm, 0.40 -> 0.34 mm).
  const auto stretch = [&sheet](const FoldGrowthField& g)
  {
    QuasistaticStretchOptions o;
    o.GrowthDisplacement = g.GrowthDisplacement;
    const QuasistaticStretchResult r = RunQuasistaticStretch(sheet, o);
    EXPECT_EQ(r.Status, StretchStatus::Ok) << r.Message;
    double wall = 0.0, fold = 0.0, low = 0.0;
    for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
    {
      const double x = sheet.Points(i, 0);
      if (x > 2.5 && x < 5.0)
      {
        wall = std::max(wall, std::abs(r.Points(i, 2) - sheet.Points(i, 2)));
      }
      else if (x > 5.0 && x < 13.0)
      {
        fold = std::max(fold, r.Points(i, 2));
        low = std::min(low, r.Points(i, 2));
      }
    }
    return std::array<double, 2>{ wall, fold - low };
  };
  const std::array<double, 2> before = stretch(a), after = stretch(b);
  std::cout << "wall moved beside the band " << before[0] << " -> " << after[0]
            << " mm, fold relief " << before[1] << " -> " << after[1] << " mm" << std::endl;
  EXPECT_LT(after[0], 0.5 * before[0]);
  EXPECT_LT(after[1], before[1]);
}

namespace
{
/// Segment 1's closed end on the Realistic preset, with its polyp 7: the narrowing of
/// NarrowingThenFold, then a full-width fold 4 mm high and 9 mm wide (x = 5 .. 14), and on its
/// near flank a polyp 6.5 mm high whose top Colon Flatten widened across the axis (an
/// ellipsoid's cap, 4 mm along the axis and 6.5 mm across it, centred at x = 9, y = 30).
double ClosedEndFold(double x)
{
  return x > 5.0 && x < 14.0 ? 2.0 * (1.0 - std::cos(2.0 * M_PI * (x - 5.0) / 9.0)) : 0.0;
}
double ClosedEndPolyp(double x, double y)
{
  const double r2 = (x - 9.0) * (x - 9.0) / 16.0 + (y - 30.0) * (y - 30.0) / (6.5 * 6.5);
  return r2 < 1.0 ? 6.5 * std::sqrt(1.0 - r2) : 0.0;
}
double ClosedEndWithPolyp(double x, double y)
{
  const double ramp = x < 2.5 ? 2.5 * (1.0 + std::cos(M_PI * x / 2.5)) : 0.0;
  return ramp + std::max(ClosedEndFold(x), ClosedEndPolyp(x, y));
}
} // namespace

TEST(FoldGrowth, APolypHeldOnlyInPartIsNotGrownFlat)
{
  // The caps, domes and bumps find only the top of a polyp standing on a fold's flank whose
  // top is widened across the axis, and the sheet detection's trim (its top above 0.6 of its
  // height over the fold) keeps little more, since the polyp stands highest over the wall
  // beside the fold. The fill under those marks then ends on the polyp's own flanks and reads
  // them as fold: a fifth of the polyp was grown with the fold (geodesic diameter +16 %, area
  // +15 %, maximum curvature +247 %). A polyp held in part has its marks extended down its
  // flanks to its rim, and keeps its shape.
  const TriangleMesh sheet = StructuredSheet(30.0, 60.0, 0.5, ClosedEndWithPolyp);
  FoldGrowthOptions o;
  o.EndBandWidth = 2.0; // the stretch's, as Quasistatic Stretch passes it
  const FoldGrowthField g = ComputeFoldGrowth(sheet, o);
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  const Eigen::Index n = sheet.NumberOfPoints();
  Eigen::VectorXi ids(n), types(n);
  int polypPoints = 0, inRegion = 0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const double x = sheet.Points(i, 0), y = sheet.Points(i, 1);
    const bool polyp = ClosedEndPolyp(x, y) > ClosedEndFold(x);
    const bool fold = !polyp && ClosedEndFold(x) > 0.0;
    ids[i] = types[i] = polyp ? FeaturePolyp : fold ? FeatureFold : FeatureWall;
    if (polyp && ClosedEndPolyp(x, y) - ClosedEndFold(x) > 0.5)
    {
      ++polypPoints;
      inRegion += g.PolypRegion[i] > 0 ? 1 : 0;
    }
  }
  TriangleMesh grown = sheet;
  grown.Points += g.GrowthDisplacement;
  FeatureMetricsOptions mo;
  mo.Curvature.Radius = 1.5;
  const FeatureMetricsResult m = ComputeFeatureMetrics(grown, &sheet, ids, types, mo);
  Print("grown, a polyp held in part", m);
  EXPECT_EQ(inRegion, polypPoints) << "the polyp's points more than 0.5 mm above the fold";
  const FeatureShape& polyp = Change(m, FeaturePolyp);
  EXPECT_LT(std::abs(polyp.RimPlaneHeight), 5.0);
  EXPECT_LT(std::abs(polyp.GeodesicDiameter), 5.0);
  EXPECT_LT(std::abs(polyp.SurfaceArea), 5.0);
  EXPECT_LT(std::abs(polyp.MaximumCurvature), 15.0);
  EXPECT_LT(Change(m, FeatureFold).Height, -90.0);
}

TEST(FoldGrowth, AWidenedPolypWhoseMiddleTheCutPassesNearIsKept)
{
  // A polyp on the flat wall as Colon Flatten renders one, wider across the axis than along it
  // (half-ellipsoids 8-9 x 10-11 mm, 4.9 mm high), its middle 4 mm inside the sheet's edge
  // y = W (an 86 mm circumference at 1.1 mm, the 1.25 x Test preset's): the caps find it
  // near the cut, where their curvature is one-sided, and their sphere does not reach its
  // flanks at the edge. The sheet detection holds it whole across the cut, but its trim kept
  // only the top of a piece the caps found too, and the flanks the caps missed were grown flat
  // with the wall (the larger piece 4.8 -> 2.6 to 2.9 mm high). A piece on the cut is trimmed
  // as one the others missed: its nodes off a fold are kept.
  const double W = 86.0, height = 4.9, centerY = W - 4.0;
  for (const std::array<double, 2>& semiAxes : { std::array<double, 2>{ 4.0, 5.5 },
         std::array<double, 2>{ 4.5, 5.5 }, std::array<double, 2>{ 4.0, 5.0 } })
  {
    auto polyp = [=](double x, double y)
    {
      const double dy = std::min(std::abs(y - centerY), y + W - centerY);
      const double r2 = (x - 30.0) * (x - 30.0) / (semiAxes[0] * semiAxes[0]) +
        dy * dy / (semiAxes[1] * semiAxes[1]);
      return r2 < 1.0 ? height * std::sqrt(1.0 - r2) : 0.0;
    };
    const TriangleMesh sheet = StructuredSheet(60.0, W, 1.1, polyp);
    const FoldGrowthField g = ComputeFoldGrowth(sheet, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    std::array<double, 2> before{ 0.0, 0.0 }, after{ 0.0, 0.0 }; // per piece: y < W/2, y > W/2
    double sink = 0.0;
    int points = 0, inRegion = 0;
    for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
    {
      const int piece = sheet.Points(i, 1) > 0.5 * W ? 1 : 0;
      before[piece] = std::max(before[piece], sheet.Points(i, 2));
      after[piece] = std::max(after[piece], sheet.Points(i, 2) + g.GrowthDisplacement(i, 2));
      sink = std::max(sink, -g.GrowthDisplacement(i, 2));
      if (sheet.Points(i, 2) > 0.1)
      {
        ++points;
        inRegion += g.PolypRegion[i] > 0 ? 1 : 0;
      }
    }
    std::cout << semiAxes[0] << " x " << semiAxes[1] << " mm: pieces " << before[0] << " -> "
              << after[0] << " and " << before[1] << " -> " << after[1] << " mm high, largest sink "
              << sink << " mm, " << inRegion << " of " << points << " polyp points in a region\n";
    EXPECT_NEAR(after[0], before[0], 0.02 * before[0]);
    EXPECT_NEAR(after[1], before[1], 0.02 * before[1]);
    EXPECT_LT(sink, 0.2);
    EXPECT_EQ(inRegion, points);
  }
}

TEST(FoldGrowth, AWallPolypBesideAFoldsFootKeepsItsHeight)
{
  // A polyp on the flat wall whose base touches the foot of a steep full-width fold (5 mm high,
  // 10-14 mm wide along the axis, x = 30 - w .. 30): its marks (the sphere fitted to its flat
  // top's caps) reach beyond its base onto the fold's foot, so the ring of wall around that
  // footprint, which its rigid motion was fitted to, lay on the fold's flank, grown 2-3 mm
  // down. The polyp tilted and sank with the fold (4.9 -> 4.0 mm high, 3.5 -> 2.1 mm) although
  // no fold stands under it: the Colon CT Phantom's polyp 5 on the Test preset turned by 90
  // degrees (height -22 %). A wall polyp's motion is fitted to the points that grow no more
  // than its core, the wall, which does not move. Also when its base overlaps the fold's foot by
  // 1-2 mm, so that a few of its core's points stand on the fold (4.9 -> 4.05 mm, 3.5 -> 2.7 mm).
  struct Case
  {
    double FoldWidth, PolypHeight, SemiAxisAlong, Overlap;
  };
  for (const Case& c :
    { Case{ 10.0, 4.9, 5.5, 0.0 }, Case{ 10.0, 3.5, 6.0, 0.0 }, Case{ 14.0, 4.9, 5.5, 0.0 },
      Case{ 10.0, 3.5, 5.5, 2.0 }, Case{ 14.0, 3.5, 5.5, 1.0 }, Case{ 14.0, 4.9, 5.5, 2.0 } })
  {
    auto fold = [=](double x)
    {
      const double u = (x - 30.0 + c.FoldWidth) / c.FoldWidth;
      return u > 0.0 && u < 1.0 ? 2.5 * (1.0 - std::cos(2.0 * M_PI * u)) : 0.0;
    };
    // Its base touches the fold's foot at x = 30, or reaches Overlap beyond it onto the fold.
    const double cx = 30.0 + c.SemiAxisAlong - c.Overlap;
    auto polyp = [=](double x, double y)
    {
      const double r2 =
        (x - cx) * (x - cx) / (c.SemiAxisAlong * c.SemiAxisAlong) + (y - 30.0) * (y - 30.0) / 36.0;
      return r2 < 1.0 ? c.PolypHeight * std::sqrt(1.0 - r2) : 0.0;
    };
    const TriangleMesh sheet = StructuredSheet(
      80.0, 60.0, 1.0, [&](double x, double y) { return std::max(fold(x), polyp(x, y)); });
    FoldGrowthOptions o;
    o.EndBandWidth = 2.0; // the stretch's, as Quasistatic Stretch passes it
    const FoldGrowthField g = ComputeFoldGrowth(sheet, o);
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    double before = 0.0, after = 0.0, sink = 0.0, foldAfter = 0.0;
    int points = 0, inRegion = 0;
    for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
    {
      const double x = sheet.Points(i, 0), y = sheet.Points(i, 1), z = sheet.Points(i, 2);
      const double grown = z + g.GrowthDisplacement(i, 2);
      if (polyp(x, y) > fold(x))
      {
        before = std::max(before, z);
        after = std::max(after, grown);
        sink = std::max(sink, -g.GrowthDisplacement(i, 2));
        ++points;
        inRegion += g.PolypRegion[i] > 0 ? 1 : 0;
      }
      else if (std::abs(y - 30.0) > 10.0)
      {
        foldAfter = std::max(foldAfter, grown); // the fold away from the polyp
      }
    }
    std::cout << "fold " << c.FoldWidth << " mm wide, polyp " << c.PolypHeight << " mm high, "
              << c.Overlap << " mm over the fold's foot: " << before << " -> " << after
              << " mm, largest sink " << sink << " mm, " << inRegion << " of " << points
              << " polyp points in a region; the fold 5 -> " << foldAfter << " mm\n";
    EXPECT_NEAR(after, before, 0.03 * before);
    EXPECT_LT(sink, 0.1);
    EXPECT_EQ(inRegion, points);
    EXPECT_LT(foldAfter, 0.5); // the fold still comes down (90 %)
  }
}

namespace
{
/// A half-ellipsoid polyp on the flat wall of a closed 60 mm long sheet of circumference W at
/// 1.1 mm (the 1.25 x Test preset's spacing), semiAlong x semiAcross mm, 4.9 mm high, centred at
/// x = 30 mm and y = centerY (periodic in y: the cut is y = 0 = W). Returns the polyp's points
/// (more than 0.1 mm high), how many of them lie in a polyp region, its highest point before and
/// after the growth, and the growth's largest sink.
struct WallPolypOutcome
{
  int Points = 0, InRegion = 0;
  double Before = 0.0, After = 0.0, Sink = 0.0;
};
WallPolypOutcome GrowWallPolyp(double W, double semiAlong, double semiAcross, double centerY)
{
  auto polyp = [=](double x, double y)
  {
    const double d = std::fmod(std::abs(y - centerY), W), dy = std::min(d, W - d);
    const double r2 =
      (x - 30.0) * (x - 30.0) / (semiAlong * semiAlong) + dy * dy / (semiAcross * semiAcross);
    return r2 < 1.0 ? 4.9 * std::sqrt(1.0 - r2) : 0.0;
  };
  const TriangleMesh sheet = StructuredSheet(60.0, W, 1.1, polyp);
  const FoldGrowthField g = ComputeFoldGrowth(sheet, FoldGrowthOptions());
  EXPECT_TRUE(g.Error.empty()) << g.Error;
  WallPolypOutcome out;
  for (Eigen::Index i = 0; i < sheet.NumberOfPoints() && g.Error.empty(); ++i)
  {
    out.Before = std::max(out.Before, sheet.Points(i, 2));
    out.After = std::max(out.After, sheet.Points(i, 2) + g.GrowthDisplacement(i, 2));
    out.Sink = std::max(out.Sink, -g.GrowthDisplacement(i, 2));
    if (sheet.Points(i, 2) > 0.1)
    {
      ++out.Points;
      out.InRegion += g.PolypRegion[i] > 0 ? 1 : 0;
    }
  }
  return out;
}
} // namespace

TEST(FoldGrowth, AWallPolypWiderThanTheMaximumDiameterIsKept)
{
  // Colon Flatten widens a polyp that reaches towards the centerline across the axis: 10 mm
  // along it and 14 mm across on the sheet (W = 86 mm), more than Maximum Polyp Diameter (12
  // mm). The domes and the sheet detection take polyps at most that diameter across and the
  // caps missed it: it was grown flat whole (0 of its 94 points in a region, 4.87 -> 0.26 mm).
  // A compact bump up to 4/3 of that diameter, full across the axis, is a polyp.
  for (const double semiAcross : { 7.0, 7.5 })
  {
    const WallPolypOutcome p = GrowWallPolyp(86.0, 5.0, semiAcross, 43.0);
    std::cout << "10 x " << 2.0 * semiAcross << " mm: " << p.Before << " -> " << p.After
              << " mm high, " << p.InRegion << " of " << p.Points << " points in a region\n";
    EXPECT_EQ(p.InRegion, p.Points);
    EXPECT_NEAR(p.After, p.Before, 0.02 * p.Before);
    EXPECT_LT(p.Sink, 0.2);
  }
}

TEST(FoldGrowth, AWallPolypNearTheCutIsKeptWhereverTheCutPasses)
{
  // Half-ellipsoids 9 x 11 and 9 x 10 mm (4.9 mm high) whose middle lies 3.5, 4.5 or 5 mm
  // inside the sheet's cut, on either side: with the sheet read only as cut open, no finder
  // held most of them (0 of 66 to 72 points in a region, 4.9 -> 0.2 to 0.3 mm): the bumps off
  // the edge leave a bump on the edge, and the sheet detection's fold at the cut took the caps'
  // piece away. The compact bumps are found on the grid continued across the cut. (The largest
  // sink, 0.23 mm, is a point of the polyp's foot 0.6 mm high, between the grid's marked nodes.)
  const double W = 86.0;
  for (const std::array<double, 3>& c :
    { std::array<double, 3>{ 4.5, 5.5, 3.5 }, std::array<double, 3>{ 4.5, 5.5, 4.5 },
      std::array<double, 3>{ 4.5, 5.5, 5.0 }, std::array<double, 3>{ 4.5, 5.0, 3.5 } })
  {
    for (const double centerY : { c[2], W - c[2] })
    {
      const WallPolypOutcome p = GrowWallPolyp(W, c[0], c[1], centerY);
      std::cout << 2.0 * c[0] << " x " << 2.0 * c[1] << " mm at y = " << centerY << ": " << p.Before
                << " -> " << p.After << " mm high, " << p.InRegion << " of " << p.Points
                << " points in a region\n";
      EXPECT_EQ(p.InRegion, p.Points) << "at y = " << centerY;
      EXPECT_NEAR(p.After, p.Before, 0.02 * p.Before) << "at y = " << centerY;
      EXPECT_LT(p.Sink, 0.3) << "at y = " << centerY;
    }
  }
}

TEST(FoldGrowth, WallPolypsOfRandomSheetsKeepTheirHeight)
{
  // Random sheets of the polyp safety benchmark (BenchmarkFoldGrowth --polyps; nobody tuned on
  // these seeds' shapes): wall polyps 5-15 mm of aspect 0.7-1.5, anywhere on the wall, across
  // and near the cut; full and partial folds, polyps on the folds. Main's finders lost 10 to
  // 97 % of the height of one or more of their wall polyps (seed 1010: a 5 x 5.5 mm polyp 3 mm
  // high on the cut, whose steep flanks kept the sheet's cut rows from reading as one line at
  // nine tenths of their nodes). Every wall polyp keeps at least 95 % of its height and every
  // fold still comes down to its target.
  for (const int seed : { 5, 9, 10, 25, 26, 32, 33, 1010 })
  {
    const stress::StressSheet s = stress::RandomStressSheet(static_cast<std::uint64_t>(seed));
    const TriangleMesh mesh = s.Mesh();
    const FoldGrowthField g = ComputeFoldGrowth(mesh, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    const PointMatrix grown = mesh.Points + g.GrowthDisplacement;
    for (const stress::PolypOutcome& p : stress::MeasurePolyps(s, mesh, grown, g.PolypRegion))
    {
      const stress::StressPolyp& polyp = s.Polyps[p.Index];
      if (polyp.Place == stress::OnWall || polyp.Place == stress::NearCut)
      {
        EXPECT_LT(p.HeightLoss, 5.0)
          << "seed " << seed << ", polyp " << p.Index << " (" << stress::PlaceName(polyp.Place)
          << ", " << 2.0 * polyp.SemiAlong << " x " << 2.0 * polyp.SemiAcross << " mm at "
          << polyp.X << ", " << polyp.Y << "): " << p.InRegion << " of " << p.Points
          << " points in a region";
      }
    }
    for (const stress::FoldOutcome& f : stress::MeasureFolds(s, mesh, grown))
    {
      EXPECT_LT(f.ChangePercent, s.Folds[f.Index].Span > 0.0 ? -75.0 : -90.0)
        << "seed " << seed << ", fold " << f.Index;
    }
  }
}

TEST(FoldGrowth, SmallPolypsOnFoldsOfRandomSheetsAreNotGrownFlat)
{
  // Random sheets of the polyp safety benchmark (tuning seeds) on which main's finders held
  // no more than 2 points of a polyp 2.0-4.7 mm high on a fold's crest or side, which the growth
  // then took for fold (height -81 to -97 %): a dome's or the sheet detection's marks ended on
  // its flanks, so the fill under it started there and its cap stayed under Minimum Polyp
  // Height, or no finder saw it (it stands less than 1.5 mm above the fold's flank uphill of
  // it). The bumps on the folds measured above the fold's own profile across the axis hold
  // them. None is grown flat any more, those that move with the fold no more than their motion
  // on a fold gives (up to +32 % / -29 %: the polyps' rigid motion, not the finding), and two
  // keep their height within 5 % (seed 145 polyp 0, which touches the cut, did too until the
  // ninth round read the bumps on folds across the cut: it is now held whole and moves with its
  // ring, +18.6 %); every fold still comes down.
  struct Kept
  {
    int Seed, Polyp;
  };
  const Kept withinFive[] = { { 257, 1 }, { 374, 0 } };
  for (const int seed : { 15, 16, 35, 42, 88, 134, 137, 145, 257, 264, 374 })
  {
    const stress::StressSheet s = stress::RandomStressSheet(static_cast<std::uint64_t>(seed));
    const TriangleMesh mesh = s.Mesh();
    const FoldGrowthField g = ComputeFoldGrowth(mesh, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    const PointMatrix grown = mesh.Points + g.GrowthDisplacement;
    for (const stress::PolypOutcome& p : stress::MeasurePolyps(s, mesh, grown, g.PolypRegion))
    {
      const stress::StressPolyp& polyp = s.Polyps[p.Index];
      const std::string what = "seed " + std::to_string(seed) + ", polyp " +
        std::to_string(p.Index) + " (" + stress::PlaceName(polyp.Place) +
        "): " + std::to_string(p.InRegion) + " of " + std::to_string(p.Points) +
        " points in a region";
      if (polyp.Place == stress::OnCrest || polyp.Place == stress::OnFoldSide)
      {
        EXPECT_LT(p.HeightLoss, 50.0) << what;
        EXPECT_GE(p.InRegion, 0.75 * p.Points) << what;
      }
      for (const Kept& k : withinFive)
      {
        if (k.Seed == seed && k.Polyp == p.Index)
        {
          EXPECT_LT(std::abs(p.HeightLoss), 5.0) << what;
        }
      }
    }
    for (const stress::FoldOutcome& f : stress::MeasureFolds(s, mesh, grown))
    {
      EXPECT_LT(f.ChangePercent, -85.0) << "seed " << seed << ", fold " << f.Index;
    }
  }
}

TEST(FoldGrowth, SmallPolypsOnAPartialFoldsTaperAndAcrossTheCutAreNotGrownFlat)
{
  // Random sheets of the polyp safety benchmark (tuning seeds) with a crest polyp 2.0-2.4 mm
  // high that no finder held after the eighth round (height -89 to -93 %). Seeds 3, 226 and
  // 397: the polyp sits on a partial fold's taper below the fold's top; the opening across the
  // axis bridges from the polyp's top to the fold's top uphill, so the bump above the fold's
  // profile stands less than Minimum Polyp Height (1.2-1.3 mm), whereas above the chord of its
  // rims across the axis it stands 2.1-2.4 mm (MarkBumpOnTaper). Seed 124: the polyp's middle
  // lies 0.2 mm from the cut, and its bump touched the sheet's edge; read on the grid continued
  // across the cut it is whole. Each is held (three quarters of its points in a region) and
  // keeps more than half its height, no polyp on a fold of these sheets is grown flat, and every
  // fold still comes down at least 85 %.
  struct Rescued
  {
    int Seed, Polyp;
  };
  const Rescued rescued[] = { { 3, 0 }, { 124, 4 }, { 226, 2 }, { 397, 3 } };
  for (const Rescued& r : rescued)
  {
    const stress::StressSheet s = stress::RandomStressSheet(static_cast<std::uint64_t>(r.Seed));
    const TriangleMesh mesh = s.Mesh();
    const FoldGrowthField g = ComputeFoldGrowth(mesh, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    const PointMatrix grown = mesh.Points + g.GrowthDisplacement;
    for (const stress::PolypOutcome& p : stress::MeasurePolyps(s, mesh, grown, g.PolypRegion))
    {
      const stress::StressPolyp& polyp = s.Polyps[p.Index];
      const std::string what = "seed " + std::to_string(r.Seed) + ", polyp " +
        std::to_string(p.Index) + " (" + stress::PlaceName(polyp.Place) +
        "): " + std::to_string(p.InRegion) + " of " + std::to_string(p.Points) +
        " points in a region";
      if (polyp.Place == stress::OnCrest || polyp.Place == stress::OnFoldSide)
      {
        EXPECT_LT(p.HeightLoss, 50.0) << what;
      }
      if (p.Index == r.Polyp)
      {
        EXPECT_GE(p.InRegion, 0.75 * p.Points) << what;
      }
    }
    for (const stress::FoldOutcome& f : stress::MeasureFolds(s, mesh, grown))
    {
      EXPECT_LT(f.ChangePercent, -85.0) << "seed " << r.Seed << ", fold " << f.Index;
    }
  }
}

namespace
{
struct WallPolyp
{
  int Seed, Polyp;
};

/// Grows each random sheet (polyp safety benchmark, tuning seed) and expects its near-foot wall
/// polyp to keep its height within 5 % with all its points in a region, the sheet's other
/// polyps to lose less than half theirs, and every fold to come down at least 90 %.
void ExpectWallPolypsStayOnTheWall(const std::vector<WallPolyp>& wallPolyps)
{
  for (const WallPolyp& w : wallPolyps)
  {
    const stress::StressSheet s = stress::RandomStressSheet(static_cast<std::uint64_t>(w.Seed));
    const TriangleMesh mesh = s.Mesh();
    const FoldGrowthField g = ComputeFoldGrowth(mesh, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    ASSERT_EQ(s.Polyps[w.Polyp].Place, stress::NearFoot) << "seed " << w.Seed;
    const PointMatrix grown = mesh.Points + g.GrowthDisplacement;
    for (const stress::PolypOutcome& p : stress::MeasurePolyps(s, mesh, grown, g.PolypRegion))
    {
      const stress::StressPolyp& polyp = s.Polyps[p.Index];
      const std::string what = "seed " + std::to_string(w.Seed) + ", polyp " +
        std::to_string(p.Index) + " (" + stress::PlaceName(polyp.Place) + ")";
      if (p.Index == w.Polyp)
      {
        EXPECT_LT(p.HeightLoss, 5.0) << what;
        EXPECT_EQ(p.InRegion, p.Points) << what;
      }
      else
      {
        EXPECT_LT(p.HeightLoss, 50.0) << what;
      }
    }
    for (const stress::FoldOutcome& f : stress::MeasureFolds(s, mesh, grown))
    {
      EXPECT_LT(f.ChangePercent, -90.0) << "seed " << w.Seed << ", fold " << f.Index;
    }
  }
}
} // namespace

TEST(FoldGrowth, AWallPolypSharingARegionWithAPolypOnAFoldStaysOnTheWall)
{
  // Random sheets of the polyp safety benchmark (tuning seeds) with a wall polyp near a fold's
  // foot whose marks joined a crest polyp's over the fold's flank: one region, moved as one with
  // the crest polyp, and the wall polyp sank with the fold (seed 321 polyp 1 -62.4 %, 380/0
  // -38.0 %, 235/7 -38.7 %, 181/3 -36.9 %). Its core is a piece of its own standing on the
  // wall and is split off (SplitOffWallPolyps): it keeps its height within 5 %, while the polyps
  // on the folds of these sheets move as before (none loses half its height) and every fold
  // still comes down at least 90 %.
  ExpectWallPolypsStayOnTheWall({ { 181, 3 }, { 235, 7 }, { 321, 1 }, { 380, 0 } });
}

TEST(FoldGrowth, AWallPolypNearAFoldsFootWhoseMarksStopOnItsFlankStaysOnTheWall)
{
  // Random sheets of the polyp safety benchmark (tuning seeds) with a polyp beside a fold's
  // foot alone in its region that sank with the fold (seed 20 polyp 2 -57.3 %, 20/1 -35.7 %,
  // 183/3 -34.8 %, 123/1 -20.8 %): its marks stop short of its own foot across the axis, the
  // fill under its core starts on its flank and reads its height as fold, so more than a fifth
  // of its core stood on a fold. Read with the lowest of the field just beyond each end of the
  // runs it stands on the wall (HoldWallPolypsOverTheirFoot): it keeps its height within 5 %,
  // the other polyps of these sheets lose less than half theirs, every fold comes down 90 %.
  ExpectWallPolypsStayOnTheWall({ { 20, 1 }, { 20, 2 }, { 123, 1 }, { 183, 3 } });
}

namespace
{
/// A full-width fold across the axis (a raised cosine 10 mm wide along it, foldHeight high, at
/// x = 30 mm) and on its crest a half-ellipsoid polyp 6 mm high, 9 mm along the axis and 14 mm
/// across it (Colon Flatten widens a polyp across the axis), centred at (30, 30).
struct CrestPolyp
{
  double FoldHeight = 3.0;
  double Fold(double x) const
  {
    return std::abs(x - 30.0) < 5.0 ? 0.5 * FoldHeight * (1.0 + std::cos(M_PI * (x - 30.0) / 5.0))
                                    : 0.0;
  }
  static double Polyp(double x, double y)
  {
    const double r2 = (x - 30.0) * (x - 30.0) / (4.5 * 4.5) + (y - 30.0) * (y - 30.0) / 49.0;
    return r2 < 1.0 ? 6.0 * std::sqrt(1.0 - r2) : 0.0;
  }
};
} // namespace

TEST(FoldGrowth, APolypWiderThanItsFoldKeepsItsCurvature)
{
  // The polyp covers most of its fold's width along the axis, so near its ends along the axis
  // it stands over the fold's flanks, and there its flank across the axis falls steeply onto
  // the fold. The marks stopped short of that flank, the fill under the polyp started on it,
  // and the flank was grown down with the fold while the top beside it moved rigidly: the
  // maximum curvature rose by 99.8 % (a 3 mm fold) and 19.9 % (4 mm), as on the Benchmark
  // preset's polyp 18 (+70 %). Such a cliff down to the fold is the polyp's own flank, and the
  // polyp keeps its shape.
  for (const double foldHeight : { 3.0, 4.0 })
  {
    CrestPolyp c;
    c.FoldHeight = foldHeight;
    const TriangleMesh sheet = StructuredSheet(
      60.0, 60.0, 0.5, [&](double x, double y) { return c.Fold(x) + CrestPolyp::Polyp(x, y); });
    const FoldGrowthField g = ComputeFoldGrowth(sheet, FoldGrowthOptions());
    ASSERT_TRUE(g.Error.empty()) << g.Error;
    const Eigen::Index n = sheet.NumberOfPoints();
    Eigen::VectorXi ids(n), types(n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
      const double x = sheet.Points(i, 0), y = sheet.Points(i, 1);
      const bool polyp = CrestPolyp::Polyp(x, y) > 0.05;
      const bool fold = !polyp && c.Fold(x) > 0.05;
      ids[i] = types[i] = polyp ? FeaturePolyp : fold ? FeatureFold : FeatureWall;
    }
    TriangleMesh grown = sheet;
    grown.Points += g.GrowthDisplacement;
    FeatureMetricsOptions mo;
    mo.Curvature.Radius = 1.5; // the main job's
    const FeatureMetricsResult m = ComputeFeatureMetrics(grown, &sheet, ids, types, mo);
    const std::string name =
      "grown, a crest polyp on a " + std::to_string(static_cast<int>(foldHeight)) + " mm fold";
    Print(name, m);
    const FeatureShape& polyp = Change(m, FeaturePolyp);
    EXPECT_LT(std::abs(polyp.MaximumCurvature), 15.0) << name;
    EXPECT_LT(std::abs(polyp.RimPlaneWidth), 10.0) << name;
    EXPECT_LT(std::abs(polyp.GeodesicDiameter), 10.0) << name;
    EXPECT_LT(Change(m, FeatureFold).Height, -90.0) << name;
  }
}

TEST(FoldGrowth, TheFootOfAPolypSunkBelowTheWallIsSqueezedNotCrushed)
{
  // A polyp with a vertical foot, as an isosurface's voxel steps give (a dome of radius 3 mm on
  // a 1 mm high wall: the points between 3 and 3.5 mm from its axis are pulled in onto the
  // cylinder of 3 mm), on the side of a full fold. It sinks with the fold, below the wall,
  // and the wall is the floor of its foot. Cut flat at the wall, the foot's smallest triangle
  // kept 4.4 % of its area in the grown rest shape (the Benchmark preset's CT sheet: 0.1 %,
  // where the stretch's Newton steps turned them over); squeezed onto the wall at a tenth of
  // its own height, 10.3 %.
  const double cx = 35.0, cy = 15.0;
  const auto height = [&](double x, double y)
  {
    const double fold =
      std::abs(x - 30.0) < 10.0 ? 2.5 * (1.0 + std::cos(M_PI * (x - 30.0) / 10.0)) : 0.0;
    const double r = std::hypot(x - cx, y - cy);
    const double polyp =
      r < 3.0 ? 1.0 + std::sqrt(9.0 - r * r) / 1.5 : (r < 3.5 ? 2.0 * (3.5 - r) : 0.0);
    return fold + polyp;
  };
  TriangleMesh mesh = StructuredSheet(60.0, 30.0, 0.25, height);
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const double dx = mesh.Points(i, 0) - cx, dy = mesh.Points(i, 1) - cy;
    const double r = std::hypot(dx, dy);
    if (r > 3.0 && r < 3.5)
    {
      mesh.Points(i, 0) = cx + 3.0 * dx / r;
      mesh.Points(i, 1) = cy + 3.0 * dy / r;
    }
  }
  const FoldGrowthField g = ComputeFoldGrowth(mesh, FoldGrowthOptions());
  ASSERT_TRUE(g.Error.empty()) << g.Error;
  TriangleMesh grown = mesh;
  grown.Points += g.GrowthDisplacement;
  double smallest = 1.0, sink = 0.0;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const auto v = mesh.Triangles.row(t);
    bool onThePolyp = true;
    for (int k = 0; k < 3; ++k)
    {
      onThePolyp = onThePolyp && g.PolypRegion[v[k]] > 0 && g.CapHeight[v[k]] > 0.05;
      sink = std::max(sink, g.CapHeight[v[k]] - grown.Points(v[k], 2));
    }
    if (onThePolyp)
    {
      smallest = std::min(smallest,
        TriangleNormalTimesTwiceArea(grown, t).norm() /
          TriangleNormalTimesTwiceArea(mesh, t).norm());
    }
  }
  std::cout << g.NumberOfPolypRegions << " polyp regions; the polyp sinks " << sink
            << " mm; its smallest grown triangle keeps " << smallest << " of its area\n";
  EXPECT_GT(sink, 0.5) << "the polyp sinks below the wall";
  EXPECT_GT(smallest, 0.08);
}
