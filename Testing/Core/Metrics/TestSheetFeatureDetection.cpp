#include "SheetFeatureDetection.h"

#include "CurvatureTestMeshes.h"
#include "StructuredSheet.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <vector>

using namespace foldremoval;
using foldremoval::testhelpers::Contains;
using foldremoval::testhelpers::Report;
using foldremoval::testmesh::StructuredSheet;

namespace
{
constexpr double Pi = 3.14159265358979323846;
constexpr double Length = 120.0, Width = 60.0, Spacing = 0.5;

/// A half-sine ridge across x: height h over [x0 - w/2, x0 + w/2].
double Ridge(double x, double x0, double w, double h)
{
  const double t = (x - x0) / w + 0.5;
  return t > 0.0 && t < 1.0 ? h * std::sin(Pi * t) : 0.0;
}

/// A raised-cosine window over [y0, y1] with ends of taper mm: 1 inside, 0 outside.
double Window(double y, double y0, double y1, double taper)
{
  if (y <= y0 - taper || y >= y1 + taper)
  {
    return 0.0;
  }
  if (y >= y0 && y <= y1)
  {
    return 1.0;
  }
  const double d = y < y0 ? y0 - y : y - y1;
  return 0.5 * (1.0 + std::cos(Pi * d / taper));
}

/// A ball of radius r centred at height c above (x0, y0): the part above z.
double Ball(double x, double y, double x0, double y0, double r, double z, double c)
{
  const double d2 = (x - x0) * (x - x0) + (y - y0) * (y - y0);
  return d2 < r * r ? std::max(z, c + std::sqrt(r * r - d2)) : z;
}

SheetFeatures Detect(const TriangleMesh& mesh, SheetDetectionOptions o = SheetDetectionOptions())
{
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(mesh, SurfaceCurvatureOptions());
  return DetectSheetFeatures(mesh, curvature, o);
}

/// The detected feature at the point nearest to (x, y).
int FeatureAt(const TriangleMesh& mesh, const SheetFeatures& f, double x, double y)
{
  Eigen::Index best = 0;
  double d = 1e300;
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const double e = std::hypot(mesh.Points(i, 0) - x, mesh.Points(i, 1) - y);
    if (e < d)
    {
      d = e;
      best = i;
    }
  }
  return f.Labels.FeatureId[best];
}
} // namespace

TEST(SheetFeatureDetection, FullRingFoldIsOneFullFold)
{
  const TriangleMesh sheet = StructuredSheet(
    Length, Width, Spacing, [](double x, double) { return Ridge(x, 60.0, 12.0, 4.0); });
  const SheetFeatures f = Detect(sheet);
  ASSERT_TRUE(f.IsSheet) << f.NotASheet;
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  EXPECT_EQ(f.Labels.NumberOfPolyps, 0);
  EXPECT_GT(f.CircumferentialFraction[0], 0.99);
  EXPECT_EQ(f.FullRing[0], 1);
  EXPECT_NEAR(f.DetectedHeight[0], 4.0, 0.1);
  EXPECT_NEAR(f.AxialPosition[0], 60.0, 0.5);
  // The footprint reaches the fold's foot (dilated onto the wall), and not much further.
  EXPECT_EQ(FeatureAt(sheet, f, 55.0, 30.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 65.0, 10.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 50.0, 30.0), 0);
}

TEST(SheetFeatureDetection, PartialFoldIsOnePartialFold)
{
  // A third of the circumference with 5 mm raised-cosine ends, and a full ring beside it.
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [](double x, double y)
    { return Ridge(x, 40.0, 14.0, 5.0) * Window(y, 25.0, 35.0, 5.0) + Ridge(x, 85.0, 10.0, 3.0); });
  const SheetFeatures f = Detect(sheet);
  ASSERT_EQ(f.Labels.NumberOfFolds, 2);
  EXPECT_EQ(f.Labels.NumberOfPolyps, 0);
  Report("partial fold's circumferential fraction", f.CircumferentialFraction[0]);
  EXPECT_GT(f.CircumferentialFraction[0], 0.2);
  EXPECT_LT(f.CircumferentialFraction[0], 0.45);
  EXPECT_EQ(f.FullRing[0], 0);
  EXPECT_EQ(f.FullRing[1], 1);
  EXPECT_NEAR(f.AxialPosition[1], 85.0, 0.5);
}

TEST(SheetFeatureDetection, AFoldIsNeverSplitNorMergedWithItsNeighbour)
{
  // Fold 1 dips to 0.2 mm over 6 mm of its circumference (as noise or a flattened sheet can
  // make it); fold 2 is 16 mm further along, crest to crest.
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [](double x, double y)
    {
      const double dip = 1.0 - 0.95 * Window(y, 20.0, 23.0, 1.5);
      return Ridge(x, 50.0, 10.0, 4.0) * dip + Ridge(x, 66.0, 10.0, 4.0);
    });
  const SheetFeatures f = Detect(sheet);
  ASSERT_EQ(f.Labels.NumberOfFolds, 2);
  EXPECT_NEAR(f.AxialPosition[0], 50.0, 0.5);
  EXPECT_NEAR(f.AxialPosition[1], 66.0, 0.5);
  EXPECT_EQ(f.FullRing[0], 1);
  EXPECT_EQ(FeatureAt(sheet, f, 50.0, 5.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 50.0, 50.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 66.0, 30.0), 2);
}

TEST(SheetFeatureDetection, PolypOnTheFlatWall)
{
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [](double x, double y) { return Ball(x, y, 40.0, 30.0, 4.0, 0.0, 0.0); });
  const SheetFeatures f = Detect(sheet);
  EXPECT_EQ(f.Labels.NumberOfFolds, 0);
  ASSERT_EQ(f.Labels.NumberOfPolyps, 1);
  EXPECT_EQ(f.FullRing[0], -1);
  EXPECT_NEAR(f.DetectedHeight[0], 4.0, 0.3);
  EXPECT_EQ(FeatureAt(sheet, f, 40.0, 30.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 40.0, 40.0), 0);
}

TEST(SheetFeatureDetection, PolypsOnAFoldsCrestAndSideLeaveOneWholeFold)
{
  // A full fold (w = 20, h = 5 mm) with a polyp (r = 4 mm) on its crest and one on its side.
  const auto fold = [](double x) { return Ridge(x, 60.0, 20.0, 5.0); };
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [&](double x, double y)
    {
      const double z = fold(x);
      return Ball(x, y, 55.0, 45.0, 4.0, Ball(x, y, 60.0, 15.0, 4.0, z, fold(60.0)), fold(55.0));
    });
  const SheetFeatures f = Detect(sheet);
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  ASSERT_EQ(f.Labels.NumberOfPolyps, 2);
  EXPECT_EQ(f.FullRing[0], 1);
  EXPECT_GT(f.CircumferentialFraction[0], 0.99);
  EXPECT_NEAR(f.DetectedHeight[0], 5.0, 0.2);
  const int crest = FeatureAt(sheet, f, 60.0, 15.0), side = FeatureAt(sheet, f, 55.0, 45.0);
  EXPECT_GE(crest, 2);
  EXPECT_GE(side, 2);
  EXPECT_NE(crest, side);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, 30.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, 3.0), 1);
  for (int p : { crest, side })
  {
    Report("polyp cap height above the fold", f.DetectedHeight[p - 1]);
    EXPECT_GT(f.DetectedHeight[p - 1], 3.0);
  }
}

TEST(SheetFeatureDetection, ACrestPolypSpreadAroundTheCircumferenceIsAPolyp)
{
  // A polyp on a fold's crest near the tube's axis is wide around the circumference on the
  // sheet: here a half-ellipsoid 8 mm along the axis, 18 mm around it and 3.5 mm high on a
  // full-ring fold 4 mm high, wider than the domes' 12 mm window.
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [](double x, double y)
    {
      const double u = (x - 60.0) / 4.0, v = (y - 30.0) / 9.0;
      const double cap = u * u + v * v < 1.0 ? 3.5 * std::sqrt(1.0 - u * u - v * v) : 0.0;
      return Ridge(x, 60.0, 12.0, 4.0) + cap;
    });
  const SheetFeatures f = Detect(sheet);
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  EXPECT_EQ(f.FullRing[0], 1);
  ASSERT_EQ(f.Labels.NumberOfPolyps, 1);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, 30.0), 2);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, 36.0), 2);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, 5.0), 1);
  Report("wide crest polyp: cap height above the fold", f.DetectedHeight[1]);
  EXPECT_GT(f.DetectedHeight[1], 2.5);
}

namespace
{
constexpr double TubeRadius = 11.0;

/// A tube of radius TubeRadius with a fold (height fold(x, y) towards the axis, y = phi R) and
/// a ball of radius r centred at (x0, phi0) at radial distance rho0, laid out as Colon
/// Flatten lays a colon out: x along the axis, y = phi R, z = R - rho with rho the radial
/// distance of the surface seen from the axis (the nearer of the wall and the ball). A ball
/// that reaches towards the axis covers more angle, so on the sheet it is wider around the
/// circumference than along the axis, as real polyps on folds are.
TriangleMesh TubeSheet(
  const std::function<double(double, double)>& fold, double x0, double phi0, double rho0, double r)
{
  return StructuredSheet(Length, 2.0 * Pi * TubeRadius, Spacing,
    [=](double x, double y)
    {
      const double phi = y / TubeRadius;
      double rho = TubeRadius - fold(x, y);
      // |(x, t cos phi, t sin phi) - centre|^2 = r^2: the hit nearest the axis.
      const double b = rho0 * std::cos(phi - phi0);
      const double disc = b * b - ((x - x0) * (x - x0) + rho0 * rho0 - r * r);
      if (disc >= 0.0 && b - std::sqrt(disc) > 0.0)
      {
        rho = std::min(rho, b - std::sqrt(disc));
      }
      return TubeRadius - rho;
    });
}
} // namespace

TEST(SheetFeatureDetection, PolypOnAPartialFoldsSideIsFoundWithoutItsCurvatureCap)
{
  // The Colon CT Phantom's partial fold (a third of the circumference, half of it at full
  // height, 4 mm high, 9 mm wide) in a tube of radius 11 mm, with a polyp of radius 4 mm on
  // its upstream flank standing 6.7 mm from the wall: on the sheet it spans 11 mm around the
  // circumference above the fold. The curvature caps are turned off, as noise hid this
  // polyp's cap on the phantom (Partial folds seed 5); the fold's own rule must find it.
  const double width = 2.0 * Pi * TubeRadius, yc = width / 2.0, plateau = width / 12.0;
  const TriangleMesh sheet = TubeSheet([=](double x, double y)
    { return Ridge(x, 60.0, 9.0, 4.0) * Window(y, yc - plateau, yc + plateau, plateau); },
    57.5, yc / TubeRadius, TubeRadius - 2.7, 4.0);
  SheetDetectionOptions o;
  o.Caps.PolypMinimumCurvedness = 1e6;
  const SheetFeatures f = Detect(sheet, o);
  ASSERT_TRUE(f.IsSheet) << f.NotASheet;
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  EXPECT_EQ(f.FullRing[0], 0);
  ASSERT_EQ(f.Labels.NumberOfPolyps, 1);
  EXPECT_EQ(FeatureAt(sheet, f, 57.5, yc), 2);
  EXPECT_EQ(FeatureAt(sheet, f, 57.5, yc + 4.0), 2);
  Report("side polyp on a partial fold: cap height above the fold", f.DetectedHeight[1]);
  EXPECT_GT(f.DetectedHeight[1], 2.0);
  // The fold keeps its crest beyond the polyp on both sides, and its far flank.
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, yc - plateau - 2.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, yc + plateau + 2.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 63.0, yc), 1);
}

TEST(SheetFeatureDetection, APolypOnTheCutEndsAtItsSphereAndTheFoldKeepsItsFlank)
{
  // A full-ring fold with a polyp (radius 4 mm) on its upstream flank that the cut goes
  // through (phi = 0). The polyp's region ends 1 mm beyond its sphere (in the tube's
  // coordinates): the fold's downstream flank 1.7 mm beyond the sphere stays the fold's, on
  // both sides of the cut (a rim of 2 mm on the sheet took it, and the fold then measured the
  // wrong points after the stretch: Benchmark fold 16).
  const double width = 2.0 * Pi * TubeRadius;
  const TriangleMesh sheet = TubeSheet(
    [](double x, double) { return Ridge(x, 60.0, 9.0, 4.0); }, 57.5, 0.0, TubeRadius - 2.7, 4.0);
  const SheetFeatures f = Detect(sheet);
  ASSERT_TRUE(f.IsSheet) << f.NotASheet;
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  EXPECT_EQ(f.FullRing[0], 1);
  ASSERT_EQ(f.Labels.NumberOfPolyps, 1);
  EXPECT_EQ(FeatureAt(sheet, f, 57.5, 0.5), 2);
  EXPECT_EQ(FeatureAt(sheet, f, 57.5, width - 0.5), 2);
  // Inside the sphere's band: the polyp's.
  EXPECT_EQ(FeatureAt(sheet, f, 61.5, 0.0), 2);
  // The fold's flank beyond it, at the cut on both edges: the fold's.
  EXPECT_EQ(FeatureAt(sheet, f, 63.2, 0.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 63.2, width), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 60.0, width / 2.0), 1);
}

TEST(SheetFeatureDetection, WallNoiseIsNeitherFoldNorPolyp)
{
  // Smooth random relief of about 0.3 mm (sum of random waves 3 to 15 mm long) plus point
  // noise of 0.05 mm.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> jitter(0.0, 0.05);
  struct Wave
  {
    double kx, ky, phase, amplitude;
  };
  std::vector<Wave> waves;
  for (int k = 0; k < 40; ++k)
  {
    const double wavelength = 3.0 + 12.0 * u(random), angle = 2.0 * Pi * u(random);
    waves.push_back({ 2.0 * Pi / wavelength * std::cos(angle),
      2.0 * Pi / wavelength * std::sin(angle), 2.0 * Pi * u(random), 0.07 });
  }
  TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [&](double x, double y)
    {
      double z = 0.0;
      for (const Wave& w : waves)
      {
        z += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
      }
      return z;
    });
  for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
  {
    sheet.Points(i, 2) += jitter(random);
  }
  const SheetFeatures f = Detect(sheet);
  ASSERT_TRUE(f.IsSheet);
  EXPECT_EQ(f.Labels.NumberOfFolds, 0);
  EXPECT_EQ(f.Labels.NumberOfPolyps, 0);
}

TEST(SheetFeatureDetection, FoldsAndPolypsAcrossTheCutAreWhole)
{
  // A sheet closed around the cut (its edges y = 0 and y = width carry the same heights): a
  // partial fold the cut went through (halves at both edges) is one partial fold, a polyp
  // the cut went through one polyp, and a polyp that only touches the cut a polyp.
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [](double x, double y)
    {
      double z =
        Ridge(x, 30.0, 12.0, 4.0) * (Window(y, -5.0, 5.0, 4.0) + Window(y, 55.0, 65.0, 4.0));
      z = Ball(x, y, 95.0, 0.0, 4.0, z, 0.0);
      z = Ball(x, y, 95.0, 60.0, 4.0, z, 0.0);
      return Ball(x, y, 65.0, 56.0, 4.0, z, 0.0);
    });
  const SheetFeatures f = Detect(sheet);
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  EXPECT_EQ(f.FullRing[0], 0);
  Report("fold across the cut: circumferential fraction", f.CircumferentialFraction[0]);
  EXPECT_GT(f.CircumferentialFraction[0], 0.25);
  EXPECT_LT(f.CircumferentialFraction[0], 0.5);
  EXPECT_EQ(FeatureAt(sheet, f, 30.0, 1.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 30.0, 59.0), 1);
  ASSERT_EQ(f.Labels.NumberOfPolyps, 2);
  EXPECT_EQ(FeatureAt(sheet, f, 65.0, 56.0), 2);
  EXPECT_EQ(FeatureAt(sheet, f, 95.0, 1.0), 3);
  EXPECT_EQ(FeatureAt(sheet, f, 95.0, 59.0), 3);
}

TEST(SheetFeatureDetection, BumpsOnAnOpenSheetsEdgeAreNotPolyps)
{
  // A sheet that is not closed around the cut (tilted across the axis, so its edges differ):
  // a piece of a fold on the edge y = 0 and a half bump there are not polyps.
  const TriangleMesh sheet = StructuredSheet(Length, Width, Spacing,
    [](double x, double y)
    {
      const double z = 0.03 * y + Ridge(x, 30.0, 12.0, 4.0) * Window(y, -5.0, 5.0, 4.0);
      return Ball(x, y, 70.0, 0.0, 4.0, z, -1.0);
    });
  const SheetFeatures f = Detect(sheet);
  EXPECT_EQ(f.Labels.NumberOfPolyps, 0);
  ASSERT_EQ(f.Labels.NumberOfFolds, 1);
  EXPECT_EQ(f.FullRing[0], 0);
  EXPECT_EQ(FeatureAt(sheet, f, 30.0, 1.0), 1);
  EXPECT_EQ(FeatureAt(sheet, f, 70.0, 1.0), 0);
}

TEST(SheetFeatureDetection, SurfacesThatAreNotSheetsAreLeftToTheShapeIndexDetector)
{
  const TriangleMesh sphere = testmeshes::Icosphere(10.0, 4);
  const SheetFeatures f = Detect(sphere);
  EXPECT_FALSE(f.IsSheet);
  EXPECT_TRUE(Contains(f.NotASheet, "cancel out")) << f.NotASheet;
  EXPECT_EQ(f.Labels.NumberOfFolds + f.Labels.NumberOfPolyps, 0);
  const TriangleMesh tube = testmeshes::Cylinder(5.0, 40.0, 0.5);
  std::string reason;
  EXPECT_FALSE(IsDetectableSheet(tube, Eigen::Vector3d::UnitZ(), &reason)) << reason;
  const TriangleMesh flat = StructuredSheet(40.0, 20.0, 1.0);
  EXPECT_TRUE(IsDetectableSheet(flat, Eigen::Vector3d::UnitX(), &reason));
  EXPECT_FALSE(IsDetectableSheet(flat, Eigen::Vector3d::UnitZ(), &reason));
}

TEST(SheetFeatureDetection, BadOptionsAndInputsGiveClearErrors)
{
  const TriangleMesh sheet = StructuredSheet(20.0, 10.0, 1.0);
  const SurfaceCurvatureResult curvature =
    ComputeSurfaceCurvature(sheet, SurfaceCurvatureOptions());
  const auto expect =
    [&](const std::function<void(SheetDetectionOptions&)>& change, const std::string& fragment)
  {
    SheetDetectionOptions o;
    change(o);
    EXPECT_FALSE(ValidateSheetDetectionOptions(o).empty()) << fragment;
    testhelpers::ExpectInvalidArgument([&] { DetectSheetFeatures(sheet, curvature, o); }, fragment);
  };
  expect([](SheetDetectionOptions& o) { o.Axis.setZero(); }, "stretch axis");
  expect([](SheetDetectionOptions& o) { o.MaximumFoldWidth = 0.0; }, "maximum fold width");
  expect([](SheetDetectionOptions& o) { o.MaximumPolypDiameter = -1.0; }, "maximum polyp diameter");
  expect([](SheetDetectionOptions& o) { o.MinimumFoldHeight = 0.0; }, "minimum fold height");
  expect([](SheetDetectionOptions& o) { o.FoldFootHeight = 2.0; }, "fold foot height");
  expect([](SheetDetectionOptions& o) { o.MaximumFoldGap = -1.0; }, "maximum fold gap");
  expect([](SheetDetectionOptions& o) { o.FullRingFraction = 1.5; }, "full ring fraction");
  expect([](SheetDetectionOptions& o) { o.MinimumPolypHeight = NAN; }, "minimum polyp height");
  expect([](SheetDetectionOptions& o) { o.FoldDilation = -1.0; }, "fold dilation");
  expect([](SheetDetectionOptions& o) { o.PolypSphereBand = -0.5; }, "polyp sphere band");
  expect([](SheetDetectionOptions& o) { o.GridSpacing = -1.0; }, "grid spacing");
  SurfaceCurvatureResult wrong = curvature;
  wrong.ShapeIndex.resize(3);
  EXPECT_THROW(DetectSheetFeatures(sheet, wrong, SheetDetectionOptions()), std::invalid_argument);
}
