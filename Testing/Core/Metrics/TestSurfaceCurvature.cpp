#include "SanitizerBuild.h"
#include "SurfaceCurvature.h"

#include "CurvatureTestMeshes.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>

using namespace foldremoval;
using namespace foldremoval::testmeshes;
using namespace foldremoval::testhelpers;

namespace
{

SurfaceCurvatureResult Curvature(const TriangleMesh& mesh, double radius, int degree = 3)
{
  SurfaceCurvatureOptions options;
  options.Radius = radius;
  options.FitDegree = degree;
  return ComputeSurfaceCurvature(mesh, options);
}

/// Largest |value / expected - 1| over the selected points.
template <typename Select>
double WorstRelativeError(const Eigen::VectorXd& values, double expected, Select select)
{
  double worst = 0.0;
  for (Eigen::Index i = 0; i < values.size(); ++i)
  {
    if (select(i))
    {
      worst = std::max(worst, std::abs(values[i] / expected - 1.0));
    }
  }
  return worst;
}

/// The message ComputeSurfaceCurvature throws for mesh and options, or "".
std::string CurvatureError(const TriangleMesh& mesh, const SurfaceCurvatureOptions& options)
{
  return ThrownMessage([&] { ComputeSurfaceCurvature(mesh, options); });
}

} // namespace

TEST(SurfaceCurvature, SphereMeanAndPrincipalCurvaturesAreOneOverRadius)
{
  const double r = 10.0;
  const TriangleMesh sphere = Icosphere(r, 5); // 10242 points, edges about 0.33 mm
  const SurfaceCurvatureResult c = Curvature(sphere, 2.0);
  auto all = [](Eigen::Index) { return true; };
  const double meanError = WorstRelativeError(c.MeanCurvature, 1.0 / r, all);
  const double maxError = WorstRelativeError(c.MaxPrincipalCurvature, 1.0 / r, all);
  const double minError = WorstRelativeError(c.MinPrincipalCurvature, 1.0 / r, all);
  const double gaussError = WorstRelativeError(c.GaussianCurvature, 1.0 / (r * r), all);
  Report("sphere r=10 R=2 deg3 worst rel. error mean", meanError);
  Report("sphere r=10 R=2 deg3 worst rel. error k1", maxError);
  Report("sphere r=10 R=2 deg3 worst rel. error k2", minError);
  Report("sphere r=10 R=2 deg3 worst rel. error Gaussian", gaussError);
  EXPECT_LT(meanError, 0.02);
  EXPECT_LT(maxError, 0.02);
  EXPECT_LT(minError, 0.02);
  EXPECT_LT(gaussError, 0.04);
  EXPECT_EQ(c.NumberOfFailedFits, 0);
  EXPECT_EQ(c.NumberOfReducedFits, 0);
  for (Eigen::Index i = 0; i < sphere.NumberOfPoints(); ++i)
  {
    ASSERT_GT(c.ShapeIndex[i], 0.99) << "a sphere with outward normals is a cap (+1)";
    ASSERT_NEAR(c.Curvedness[i], 1.0 / r, 0.02 / r);
    ASSERT_GT(c.Normals.row(i).dot(sphere.Points.row(i).normalized()), 0.9999)
      << "normals follow the triangles: outward";
  }

  // Degree 4 absorbs the sphere's quartic term, the bias of degrees 2 and 3.
  const SurfaceCurvatureResult quartic = Curvature(sphere, 2.0, 4);
  const double quarticError = WorstRelativeError(quartic.MeanCurvature, 1.0 / r, all);
  Report("sphere r=10 R=2 deg4 worst rel. error mean", quarticError);
  EXPECT_LT(quarticError, 0.001);
}

TEST(SurfaceCurvature, CylinderHasOneOverRadiusAcrossAndZeroAlong)
{
  const double r = 5.0, length = 20.0, radius = 1.5;
  const TriangleMesh cylinder = Cylinder(r, length, 0.25);
  const SurfaceCurvatureResult c = Curvature(cylinder, radius);
  auto interior = [&](Eigen::Index i)
  { return cylinder.Points(i, 2) > radius && cylinder.Points(i, 2) < length - radius; };
  auto nearEnds = [&](Eigen::Index i) { return !interior(i); };
  const double k1Interior = WorstRelativeError(c.MaxPrincipalCurvature, 1.0 / r, interior);
  const double k1Ends = WorstRelativeError(c.MaxPrincipalCurvature, 1.0 / r, nearEnds);
  double k2Interior = 0.0, k2Ends = 0.0;
  for (Eigen::Index i = 0; i < cylinder.NumberOfPoints(); ++i)
  {
    double& worst = interior(i) ? k2Interior : k2Ends;
    worst = std::max(worst, std::abs(c.MinPrincipalCurvature[i]));
    if (interior(i))
    {
      ASSERT_NEAR(c.ShapeIndex[i], 0.5, 0.01) << "a convex cylinder is a ridge";
      ASSERT_LT(std::abs(c.MaxPrincipalDirection(i, 2)), 0.01) << "k1 turns around the axis";
      ASSERT_GT(std::abs(c.MinPrincipalDirection(i, 2)), 0.9999) << "k2 runs along the axis";
    }
  }
  Report("cylinder r=5 R=1.5 worst rel. error k1 (interior)", k1Interior);
  Report("cylinder r=5 R=1.5 worst rel. error k1 (within R of the open ends)", k1Ends);
  Report("cylinder r=5 R=1.5 worst |k2| (interior), 1/mm", k2Interior);
  Report("cylinder r=5 R=1.5 worst |k2| (within R of the open ends), 1/mm", k2Ends);
  EXPECT_LT(k1Interior, 0.02);
  EXPECT_LT(k1Ends, 0.03) << "one-sided neighbourhoods at the boundary still fit";
  EXPECT_LT(k2Interior, 0.001 / r);
  EXPECT_LT(k2Ends, 0.005 / r);
  EXPECT_EQ(c.NumberOfFailedFits, 0);
}

TEST(SurfaceCurvature, HalfSineFoldCrestCurvature)
{
  const double h = 4.0, w = 16.0, radius = 1.5;
  const TriangleMesh sheet = FoldSheet();
  const SurfaceCurvatureResult c = Curvature(sheet, radius);
  const double crest = h * Pi * Pi / (w * w);
  auto onCrest = [&](Eigen::Index i) { return std::abs(sheet.Points(i, 0)) < 1e-9; };
  const double crestError = WorstRelativeError(c.MaxPrincipalCurvature, crest, onCrest);
  // Along the whole fold, away from its kinks, k1 follows the analytic curvature of the sine.
  double profileError = 0.0;
  for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
  {
    const double x = sheet.Points(i, 0);
    if (x > -8.0 + radius && x < 8.0 - radius)
    {
      const double slope = h * Pi / w * std::cos(Pi * (x + 8.0) / w);
      const double bend = h * Pi * Pi / (w * w) * std::sin(Pi * (x + 8.0) / w);
      const double exact = bend / std::pow(1.0 + slope * slope, 1.5);
      profileError = std::max(profileError, std::abs(c.MaxPrincipalCurvature[i] - exact) / crest);
      ASSERT_LT(std::abs(c.MinPrincipalCurvature[i]), 0.01 * crest);
    }
    if (onCrest(i))
    {
      ASSERT_NEAR(c.ShapeIndex[i], 0.5, 0.01) << "a fold crest is a ridge";
    }
  }
  // Where the fold's kinked foot meets the sheet's border the fit is one-sided across a
  // crease; the quadric used on the boundary keeps it from overshooting (a cubic gave 9x).
  SurfaceCurvatureOptions small;
  small.Radius = 1.0;
  const SurfaceCurvatureResult c1 = ComputeSurfaceCurvature(sheet, small);
  Report("half-sine fold R=1: largest k1 anywhere / crest curvature",
    c1.MaxPrincipalCurvature.maxCoeff() / crest);
  EXPECT_LT(c1.MaxPrincipalCurvature.maxCoeff(), 1.03 * crest);
  small.BoundaryFitDegree = 3;
  EXPECT_GT(ComputeSurfaceCurvature(sheet, small).MaxPrincipalCurvature.maxCoeff(), 2.0 * crest)
    << "the spike the boundary degree avoids";
  Report("half-sine fold h=4 w=16 R=1.5 worst rel. error of crest curvature", crestError);
  Report("half-sine fold worst |k1 - exact| / crest curvature over the fold", profileError);
  EXPECT_LT(crestError, 0.03);
  EXPECT_LT(profileError, 0.03);
}

TEST(SurfaceCurvature, HemisphericalPolypCapCurvature)
{
  const double r = 4.0, radius = 1.0, spacing = 0.2;
  std::vector<int> onPolyp;
  const TriangleMesh mesh = HemisphereOnDisc(r, 10.0, spacing, &onPolyp);
  const SurfaceCurvatureResult c = Curvature(mesh, radius);
  // Points whose neighbourhood lies on the sphere only (higher than the radius above the disc).
  auto cap = [&](Eigen::Index i)
  { return onPolyp[i] == 1 && mesh.Points(i, 2) > radius + spacing; };
  const double k1Error = WorstRelativeError(c.MaxPrincipalCurvature, 1.0 / r, cap);
  const double k2Error = WorstRelativeError(c.MinPrincipalCurvature, 1.0 / r, cap);
  Report("hemisphere r=4 R=1 worst rel. error k1 on the cap", k1Error);
  Report("hemisphere r=4 R=1 worst rel. error k2 on the cap", k2Error);
  EXPECT_LT(k1Error, 0.03);
  EXPECT_LT(k2Error, 0.03);
  EXPECT_GT(c.ShapeIndex[0], 0.99) << "the apex is a cap";
  // The disc far from the polyp is flat.
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    if (mesh.Points.row(i).head<2>().norm() > r + radius + spacing &&
      mesh.Points.row(i).head<2>().norm() < 10.0 - radius)
    {
      ASSERT_LT(c.Curvedness[i], 1e-6);
    }
  }
}

TEST(SurfaceCurvature, ShapeIndexOfCapRidgeSaddleAndTheirFlips)
{
  const double a = 10.0;
  // z = (x^2 - y^2) / (2a): with normals +z it bends away from the normal along x and towards it
  // along y.
  const TriangleMesh saddle = HeightField(
    -5, 5, -5, 5, 51, 51, [a](double x, double y) { return (x * x - y * y) / (2.0 * a); });
  const Eigen::Index centre = 25 * 51 + 25;
  ASSERT_NEAR(saddle.Points.row(centre).norm(), 0.0, 1e-12);
  const SurfaceCurvatureResult s = Curvature(saddle, 1.5);
  Report("saddle shape index at the centre", s.ShapeIndex[centre]);
  Report("saddle rel. error of k1 = 1/a at the centre",
    std::abs(s.MaxPrincipalCurvature[centre] * a - 1.0));
  EXPECT_NEAR(s.ShapeIndex[centre], 0.0, 0.01);
  EXPECT_NEAR(s.MaxPrincipalCurvature[centre], 1.0 / a, 0.02 / a);
  EXPECT_NEAR(s.MinPrincipalCurvature[centre], -1.0 / a, 0.02 / a);
  EXPECT_NEAR(s.MeanCurvature[centre], 0.0, 0.01 / a);
  EXPECT_GT(std::abs(s.MaxPrincipalDirection(centre, 1)), 0.999) << "convex along y";
  EXPECT_GT(std::abs(s.MinPrincipalDirection(centre, 0)), 0.999) << "concave along x";

  const TriangleMesh sphere = Icosphere(10.0, 4);
  const TriangleMesh cylinder = Cylinder(5.0, 20.0, 0.4);
  const SurfaceCurvatureResult cap = Curvature(sphere, 2.5);
  const SurfaceCurvatureResult ridge = Curvature(cylinder, 2.0);
  const SurfaceCurvatureResult cup = Curvature(FlipTriangles(sphere), 2.5);
  const SurfaceCurvatureResult rut = Curvature(FlipTriangles(cylinder), 2.0);
  const Eigen::Index middle = cylinder.NumberOfPoints() / 2;
  EXPECT_GT(cap.ShapeIndex[0], 0.99);
  EXPECT_NEAR(ridge.ShapeIndex[middle], 0.5, 0.01);
  EXPECT_LT(cup.ShapeIndex[0], -0.99);
  EXPECT_NEAR(rut.ShapeIndex[middle], -0.5, 0.01);
  // Flipping the orientation negates and swaps the principal curvatures.
  EXPECT_NEAR(rut.MaxPrincipalCurvature[middle], -ridge.MinPrincipalCurvature[middle], 1e-9);
  EXPECT_NEAR(rut.MinPrincipalCurvature[middle], -ridge.MaxPrincipalCurvature[middle], 1e-9);
  EXPECT_NEAR(cup.MeanCurvature[0], -cap.MeanCurvature[0], 1e-9);
}

TEST(SurfaceCurvature, RigidMotionLeavesEveryValueUnchanged)
{
  const TriangleMesh sheet = FoldSheet();
  const Eigen::Isometry3d motion = SkewRigidMotion();
  const TriangleMesh moved = Moved(sheet, motion);
  const SurfaceCurvatureResult a = Curvature(sheet, 1.5);
  const SurfaceCurvatureResult b = Curvature(moved, 1.5);
  double worst = 0.0;
  for (const auto& pair :
    { std::make_pair(&a.MeanCurvature, &b.MeanCurvature),
      std::make_pair(&a.GaussianCurvature, &b.GaussianCurvature),
      std::make_pair(&a.MaxPrincipalCurvature, &b.MaxPrincipalCurvature),
      std::make_pair(&a.MinPrincipalCurvature, &b.MinPrincipalCurvature),
      std::make_pair(&a.ShapeIndex, &b.ShapeIndex), std::make_pair(&a.Curvedness, &b.Curvedness) })
  {
    const double scale = pair.first->cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    worst = std::max(worst, (*pair.first - *pair.second).cwiseAbs().maxCoeff() / scale);
  }
  Report("rigid motion: worst change of a curvature array / its largest value", worst);
  EXPECT_LT(worst, 1e-9);
  const Eigen::Matrix3d rotation = motion.linear();
  for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
  {
    ASSERT_NEAR(
      (rotation * a.Normals.row(i).transpose() - b.Normals.row(i).transpose()).norm(), 0.0, 1e-9);
    if (a.MaxPrincipalCurvature[i] - a.MinPrincipalCurvature[i] > 1e-3)
    {
      // Principal directions are defined up to sign.
      ASSERT_NEAR(std::abs((rotation * a.MaxPrincipalDirection.row(i).transpose())
                             .dot(b.MaxPrincipalDirection.row(i))),
        1.0, 1e-9);
    }
  }
  EXPECT_EQ(a.NeighbourCount, b.NeighbourCount);
}

TEST(SurfaceCurvature, ThinPancakeSidesDoNotMix)
{
  // An ellipsoid 20 mm across and 0.6 mm thick: within the 1.5 mm radius a spatial search
  // would mix top and bottom; the mesh walk does not reach the other side.
  TriangleMesh pancake = Icosphere(1.0, 5);
  pancake.Points.col(0) *= 10.0;
  pancake.Points.col(1) *= 10.0;
  pancake.Points.col(2) *= 0.3;
  const SurfaceCurvatureResult c = Curvature(pancake, 1.5);
  for (Eigen::Index i = 0; i < pancake.NumberOfPoints(); ++i)
  {
    if (pancake.Points.row(i).head<2>().norm() < 5.0)
    {
      // The exact curvature there is below 0.005 1/mm (0.003 at the poles).
      ASSERT_LT(c.Curvedness[i], 0.01) << "point " << i;
      ASSERT_GT(std::abs(c.Normals(i, 2)), 0.999);
      ASSERT_GT(c.Normals(i, 2) * pancake.Points(i, 2), 0.0) << "normals stay on their own side";
    }
  }
}

TEST(SurfaceCurvature, TooFewNeighboursAreReportedNotThrown)
{
  TriangleMesh triangle;
  triangle.Points.resize(3, 3);
  triangle.Points << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  triangle.Triangles.resize(1, 3);
  triangle.Triangles << 0, 1, 2;
  const SurfaceCurvatureResult lonely = Curvature(triangle, 5.0);
  EXPECT_EQ(lonely.NumberOfFailedFits, 3);
  EXPECT_EQ(lonely.FitStatus[0], CurvatureFitStatus::Failed);
  EXPECT_TRUE(lonely.MeanCurvature.allFinite());
  EXPECT_EQ(lonely.MeanCurvature.cwiseAbs().maxCoeff(), 0.0);

  // A radius below the edge length leaves every vertex alone.
  const TriangleMesh sphere = Icosphere(10.0, 3);
  EXPECT_EQ(Curvature(sphere, 0.1).NumberOfFailedFits, sphere.NumberOfPoints());

  // 1.5 spacings on a grid: 9 points, enough for a quadric, not for the cubic asked for.
  const TriangleMesh grid =
    HeightField(0, 10, 0, 10, 11, 11, [](double x, double y) { return 0.01 * (x * x + y * y); });
  const int centre = 5 * 11 + 5;
  const SurfaceCurvatureResult reduced = Curvature(grid, 1.5);
  EXPECT_EQ(reduced.NeighbourCount[centre], 9);
  EXPECT_EQ(reduced.FitStatus[centre], CurvatureFitStatus::ReducedDegree);
  EXPECT_GT(reduced.NumberOfReducedFits, 0);
  EXPECT_NEAR(reduced.MeanCurvature[centre], -0.02, 0.002) << "the quadric still measures the bowl";
  // A cubic counts effective points, (sum w)^2 / sum w^2, since the weights fall to zero at
  // the radius: 2.5 spacings hold 21 points but 10.8 effective ones, fewer than the cubic's 13.
  const SurfaceCurvatureResult wider = Curvature(grid, 2.5);
  EXPECT_EQ(wider.NeighbourCount[centre], 21);
  EXPECT_EQ(wider.FitStatus[centre], CurvatureFitStatus::ReducedDegree);
  EXPECT_NEAR(wider.MeanCurvature[centre], -0.02, 0.002);
  // 3.5 spacings: 37 points, 21.4 effective: the cubic.
  EXPECT_EQ(Curvature(grid, 3.5).FitStatus[centre], CurvatureFitStatus::Full);
}

TEST(SurfaceCurvature, BadInputThrowsWithProblemAndFix)
{
  SurfaceCurvatureOptions options;
  EXPECT_NE(CurvatureError(TriangleMesh(), options).find("no triangles"), std::string::npos);

  TriangleMesh nan = Icosphere(1.0, 1);
  nan.Points(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(CurvatureError(nan, options).find("NaN"), std::string::npos);

  TriangleMesh outOfRange = Icosphere(1.0, 1);
  outOfRange.Triangles(0, 0) = 1000;
  EXPECT_NE(CurvatureError(outOfRange, options).find("outside"), std::string::npos);

  const TriangleMesh sphere = Icosphere(1.0, 1);
  for (const double bad : { 0.0, -1.0, std::numeric_limits<double>::quiet_NaN() })
  {
    options.Radius = bad;
    EXPECT_NE(CurvatureError(sphere, options).find("positive radius"), std::string::npos);
  }
  options.Radius = 1.0;
  for (const int bad : { 1, 5 })
  {
    options.FitDegree = bad;
    EXPECT_NE(CurvatureError(sphere, options).find("use 2, 3 or 4"), std::string::npos);
  }
  options.FitDegree = 3;
  options.BoundaryFitDegree = 0;
  EXPECT_NE(CurvatureError(sphere, options).find("use 2, 3 or 4"), std::string::npos);
}

TEST(SurfaceCurvature, ProgressIsReportedAndAbortStops)
{
  const TriangleMesh sphere = Icosphere(10.0, 5);
  SurfaceCurvatureOptions options;
  options.Threads = 1; // so that where it stops is deterministic
  int calls = 0;
  options.Progress = [&calls](double fraction)
  {
    ++calls;
    return fraction < 0.5;
  };
  const SurfaceCurvatureResult c = ComputeSurfaceCurvature(sphere, options);
  EXPECT_TRUE(c.Aborted);
  EXPECT_GE(calls, 2);
  // About 64 reports over a whole run, also on a mesh of only 10k points.
  calls = 0;
  options.Progress = [&calls](double)
  {
    ++calls;
    return true;
  };
  EXPECT_FALSE(ComputeSurfaceCurvature(sphere, options).Aborted);
  EXPECT_GE(calls, 60);
  EXPECT_EQ(c.MeanCurvature[sphere.NumberOfPoints() - 1], 0.0) << "stopped before the end";

  // On two threads the calling thread reports (its half) and an abort stops both.
  options.Threads = 2;
  calls = 0;
  options.Progress = [&calls](double fraction)
  {
    ++calls;
    return fraction < 0.5;
  };
  EXPECT_TRUE(ComputeSurfaceCurvature(sphere, options).Aborted);
  EXPECT_GE(calls, 2);
}

/// Every array and count of two results exactly equal (0 differing values).
void ExpectIdentical(const SurfaceCurvatureResult& a, const SurfaceCurvatureResult& b)
{
  auto differing = [](const auto& x, const auto& y) { return (x.array() != y.array()).count(); };
  EXPECT_EQ(differing(a.MeanCurvature, b.MeanCurvature), 0);
  EXPECT_EQ(differing(a.GaussianCurvature, b.GaussianCurvature), 0);
  EXPECT_EQ(differing(a.MaxPrincipalCurvature, b.MaxPrincipalCurvature), 0);
  EXPECT_EQ(differing(a.MinPrincipalCurvature, b.MinPrincipalCurvature), 0);
  EXPECT_EQ(differing(a.ShapeIndex, b.ShapeIndex), 0);
  EXPECT_EQ(differing(a.Curvedness, b.Curvedness), 0);
  EXPECT_EQ(differing(a.MaxPrincipalDirection, b.MaxPrincipalDirection), 0);
  EXPECT_EQ(differing(a.MinPrincipalDirection, b.MinPrincipalDirection), 0);
  EXPECT_EQ(differing(a.Normals, b.Normals), 0);
  EXPECT_EQ(differing(a.NeighbourCount, b.NeighbourCount), 0);
  EXPECT_TRUE(a.FitStatus == b.FitStatus);
  EXPECT_EQ(a.NumberOfReducedFits, b.NumberOfReducedFits);
  EXPECT_EQ(a.NumberOfFailedFits, b.NumberOfFailedFits);
}

TEST(SurfaceCurvature, ThreadedResultEqualsSerialBitForBit)
{
  // 22500 points (split into chunks of at least 4096 vertices), a wave with boundary vertices
  // (quadric fits), inner cubic or quartic fits, and reduced fits where the radius is small.
  const int n = 150;
  const double spacing = 0.3, side = spacing * (n - 1);
  const TriangleMesh mesh = HeightField(0, side, 0, side, n, n,
    [](double x, double y) { return 2.0 * std::sin(x / 3.0) * std::cos(y / 2.0); });
  for (const int degree : { 3, 4 })
  {
    for (const double radius : { 1.2, 0.5 })
    {
      SurfaceCurvatureOptions options;
      options.FitDegree = degree;
      options.Radius = radius;
      options.Threads = 1;
      const SurfaceCurvatureResult serial = ComputeSurfaceCurvature(mesh, options);
      ASSERT_GT(serial.Curvedness.maxCoeff(), 0.1);
      for (const int threads : { 2, 3, 5 })
      {
        SCOPED_TRACE("degree " + std::to_string(degree) + ", radius " + std::to_string(radius) +
          ", threads " + std::to_string(threads));
        options.Threads = threads;
        ExpectIdentical(ComputeSurfaceCurvature(mesh, options), serial);
      }
      if (radius < 1.0)
      {
        EXPECT_GT(serial.NumberOfReducedFits, 0) << "the small radius covers the reduced fits";
      }
    }
  }
}

TEST(SurfaceCurvature, HundredThousandVerticesTiming)
{
  const int n = 317; // 100489 points, spacing 0.4 mm
  const double spacing = 0.4, side = spacing * (n - 1);
  const TriangleMesh mesh = HeightField(0, side, 0, side, n, n,
    [](double x, double y) { return 2.0 * std::sin(x / 7.0) * std::cos(y / 5.0); });
  SurfaceCurvatureOptions options;
  options.Radius = 1.5; // about 44 neighbours
  const auto start = std::chrono::steady_clock::now();
  const SurfaceCurvatureResult c = ComputeSurfaceCurvature(mesh, options);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Report("100489 vertices, R = 1.5 mm (3.75 spacings), degree 3: seconds", seconds);
  Report("mean neighbourhood size", c.NeighbourCount.cast<double>().mean());
  EXPECT_EQ(c.NumberOfFailedFits, 0);
#ifndef FOLDREMOVAL_SANITIZED // SanitizerBuild.h: sanitizer builds run several times slower
  EXPECT_LT(seconds, 20.0) << "should take well under a second per 100k vertices";
#endif
  // The analytic curvature of the wave at a point away from the border.
  const Eigen::Index probe = 150 * n + 170;
  const double x = mesh.Points(probe, 0), y = mesh.Points(probe, 1);
  const double zx = 2.0 / 7.0 * std::cos(x / 7.0) * std::cos(y / 5.0),
               zy = -0.4 * std::sin(x / 7.0) * std::sin(y / 5.0);
  const double zxx = -2.0 / 49.0 * std::sin(x / 7.0) * std::cos(y / 5.0);
  const double zyy = -2.0 / 25.0 * std::sin(x / 7.0) * std::cos(y / 5.0);
  const double zxy = -2.0 / 35.0 * std::cos(x / 7.0) * std::sin(y / 5.0);
  const double g = 1.0 + zx * zx + zy * zy;
  // Mean curvature of a graph, negated for the "bulging towards the normal" convention.
  const double mean =
    -((1 + zy * zy) * zxx - 2 * zx * zy * zxy + (1 + zx * zx) * zyy) / (2.0 * std::pow(g, 1.5));
  const double gauss = (zxx * zyy - zxy * zxy) / (g * g);
  Report(
    "wave: |mean - exact| / |exact|", std::abs(c.MeanCurvature[probe] - mean) / std::abs(mean));
  EXPECT_NEAR(c.MeanCurvature[probe], mean, 0.02 * std::abs(mean));
  EXPECT_NEAR(c.GaussianCurvature[probe], gauss, 0.04 * std::abs(gauss));
}

TEST(SurfaceCurvature, CoarseCopyMatchesTheFitOnTheMesh)
{
  // A wave 6 x 6 mm at 0.025 mm spacing (58081 points), radius 0.5 mm (about 1250 neighbours
  // per fit), against the fits on a coarse copy with edges of an eighth of the radius, as Fold
  // Growth asks (about 200): curvatures, normals and directions away from the border, and the
  // analytic principal curvatures.
  const int n = 241;
  const double spacing = 0.025, side = spacing * (n - 1);
  auto wave = [](double x, double y) { return 0.3 * std::sin(x / 1.5) * std::cos(y / 1.2); };
  const TriangleMesh mesh = HeightField(0, side, 0, side, n, n, wave);
  SurfaceCurvatureOptions options;
  options.Radius = 0.5;
  options.CoarseCopyEdgeLength = 0.0625;
  ASSERT_TRUE(UsesCoarseCopy(mesh, options));
  const SurfaceCurvatureResult copy = ComputeSurfaceCurvature(mesh, options);
  options.CoarseCopyEdgeLength = 0.0;
  const SurfaceCurvatureResult fine = ComputeSurfaceCurvature(mesh, options);
  EXPECT_EQ(fine.CoarseCopyPoints, 0);
  EXPECT_GT(copy.CoarseCopyPoints, mesh.NumberOfPoints() / 20);
  EXPECT_LT(copy.CoarseCopyPoints, mesh.NumberOfPoints() / 4);
  EXPECT_EQ(copy.NumberOfFailedFits, 0);
  double worstK = 0.0, worstExact = 0.0, worstNormal = 0.0, worstDirection = 0.0;
  double worstFineExact = 0.0, sumK = 0.0;
  int counted = 0;
  const double largest = fine.Curvedness.maxCoeff();
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const double x = mesh.Points(i, 0), y = mesh.Points(i, 1);
    if (std::min({ x, y, side - x, side - y }) < 2.0 * options.Radius)
    {
      continue;
    }
    worstK =
      std::max({ worstK, std::abs(copy.MaxPrincipalCurvature[i] - fine.MaxPrincipalCurvature[i]),
        std::abs(copy.MinPrincipalCurvature[i] - fine.MinPrincipalCurvature[i]) });
    worstNormal = std::max(worstNormal, 1.0 - copy.Normals.row(i).dot(fine.Normals.row(i)));
    if (fine.MaxPrincipalCurvature[i] - fine.MinPrincipalCurvature[i] > 0.2 * largest)
    {
      worstDirection = std::max(worstDirection,
        1.0 - std::abs(copy.MaxPrincipalDirection.row(i).dot(fine.MaxPrincipalDirection.row(i))));
    }
    // Mean curvature of the graph, negated for the "bulging towards the normal" convention.
    const double zx = 0.2 * std::cos(x / 1.5) * std::cos(y / 1.2),
                 zy = -0.25 * std::sin(x / 1.5) * std::sin(y / 1.2);
    const double zxx = -0.3 / 2.25 * std::sin(x / 1.5) * std::cos(y / 1.2),
                 zyy = -0.3 / 1.44 * std::sin(x / 1.5) * std::cos(y / 1.2),
                 zxy = -0.3 / 1.8 * std::cos(x / 1.5) * std::sin(y / 1.2);
    const double mean = -((1 + zy * zy) * zxx - 2 * zx * zy * zxy + (1 + zx * zx) * zyy) /
      (2.0 * std::pow(1.0 + zx * zx + zy * zy, 1.5));
    const double gauss = (zxx * zyy - zxy * zxy) / std::pow(1.0 + zx * zx + zy * zy, 2.0);
    const double root = std::sqrt(std::max(0.0, mean * mean - gauss));
    worstExact = std::max({ worstExact, std::abs(copy.MaxPrincipalCurvature[i] - mean - root),
      std::abs(copy.MinPrincipalCurvature[i] - mean + root) });
    worstFineExact =
      std::max({ worstFineExact, std::abs(fine.MaxPrincipalCurvature[i] - mean - root),
        std::abs(fine.MinPrincipalCurvature[i] - mean + root) });
    sumK += std::abs(copy.MaxPrincipalCurvature[i] - fine.MaxPrincipalCurvature[i]);
    ++counted;
  }
  Report("copy against fine: mean |k1 difference|", sumK / counted);
  Report("fine against the exact principal curvatures: largest difference", worstFineExact);
  Report("largest curvedness", largest);
  Report("copy against fine: largest |k difference|", worstK);
  Report("copy against the exact principal curvatures: largest difference", worstExact);
  // The fits on the mesh itself lie within 1.4 % of the largest curvedness from the exact
  // values; the copy's within 2.3 % at worst (a point of the copy's irregular sampling), and
  // 0.03 % on average.
  EXPECT_LT(worstK, 0.03 * largest);
  EXPECT_LT(worstExact, 0.03 * largest);
  EXPECT_LT(sumK / counted, 1e-3 * largest);
  EXPECT_LT(worstNormal, 1e-4);
  EXPECT_LT(worstDirection, 1e-3);
}

TEST(SurfaceCurvature, CoarseCopyIsNotMadeOnACoarseMesh)
{
  // Mean edge 0.34 mm: a copy at 0.5 mm edges is not made and the arrays are the plain ones bit
  // for bit; at 1 mm it is made.
  const int n = 100;
  const double spacing = 0.3, side = spacing * (n - 1);
  const TriangleMesh mesh = HeightField(0, side, 0, side, n, n,
    [](double x, double y) { return 2.0 * std::sin(x / 3.0) * std::cos(y / 2.0); });
  SurfaceCurvatureOptions options;
  const SurfaceCurvatureResult plain = ComputeSurfaceCurvature(mesh, options);
  options.CoarseCopyEdgeLength = 0.5;
  EXPECT_FALSE(UsesCoarseCopy(mesh, options));
  const SurfaceCurvatureResult notMade = ComputeSurfaceCurvature(mesh, options);
  EXPECT_EQ(notMade.CoarseCopyPoints, 0);
  ExpectIdentical(notMade, plain);
  options.CoarseCopyEdgeLength = 1.0;
  EXPECT_TRUE(UsesCoarseCopy(mesh, options));
  const SurfaceCurvatureResult made = ComputeSurfaceCurvature(mesh, options);
  EXPECT_GT(made.CoarseCopyPoints, 0);
  EXPECT_LT(made.CoarseCopyPoints, mesh.NumberOfPoints() / 3);
  EXPECT_FALSE(made.Aborted);
  // The copy's fits report progress and stop when asked to.
  int calls = 0;
  options.Progress = [&calls](double)
  {
    ++calls;
    return false;
  };
  EXPECT_TRUE(ComputeSurfaceCurvature(mesh, options).Aborted);
  EXPECT_GE(calls, 1);
}

TEST(SurfaceCurvature, BadCoarseCopyEdgeLengthThrows)
{
  const TriangleMesh mesh = Icosphere(10.0, 2);
  for (const double length :
    { -0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity() })
  {
    SurfaceCurvatureOptions options;
    options.CoarseCopyEdgeLength = length;
    const std::string message = CurvatureError(mesh, options);
    EXPECT_NE(message.find("coarse copy's edge length"), std::string::npos) << message;
    EXPECT_NE(message.find("set 0"), std::string::npos) << message;
  }
}
