#include "FeatureMetrics.h"
#include "SheetCut.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

using namespace foldremoval;

namespace
{

constexpr double Pi = 3.14159265358979323846;
constexpr int PolypType = static_cast<int>(FeatureKind::Polyp);

/// A sheet cut open as Colon Flatten cuts a tube: a grid of spacing h, x in [0, L], y in [0, W],
/// whose last row (y = W) holds the second copies of the first row's points (y = 0), with the
/// same original coordinates (x, and the angle 2 pi y / W). A hemispherical polyp of radius r
/// sits with its centre at (xc, yc), its height taken across the cut (the sheet is periodic in
/// y); its label is the points within r + h / 2 of the centre.
struct CutSheet
{
  TriangleMesh Mesh;
  PointMatrix Original;
  Eigen::VectorXi Ids, Types;
  int Nx = 0, Ny = 0;
};

CutSheet MakeCutSheet(
  double r, double xc, double yc, double h = 0.2, double length = 20.0, double width = 20.0)
{
  CutSheet s;
  s.Nx = static_cast<int>(std::lround(length / h)) + 1;
  s.Ny = static_cast<int>(std::lround(width / h)) + 1;
  const Eigen::Index n = static_cast<Eigen::Index>(s.Nx) * s.Ny;
  s.Mesh.Points.resize(n, 3);
  s.Original.resize(n, 3);
  s.Ids.setZero(n);
  for (int i = 0; i < s.Nx; ++i)
  {
    for (int j = 0; j < s.Ny; ++j)
    {
      const Eigen::Index p = static_cast<Eigen::Index>(i) * s.Ny + j;
      const double x = i * h, y = j * h;
      double dy = std::fmod(std::abs(y - yc), width);
      dy = std::min(dy, width - dy);
      const double d2 = (x - xc) * (x - xc) + dy * dy;
      const double z = d2 < r * r ? std::sqrt(r * r - d2) : 0.0;
      s.Mesh.Points.row(p) << x, y, z;
      const double angle = j == s.Ny - 1 ? 0.0 : 2.0 * Pi * y / width;
      s.Original.row(p) << x, std::cos(angle), std::sin(angle);
      s.Ids[p] = std::sqrt(d2) <= r + 0.5 * h ? 1 : 0;
    }
  }
  s.Types = s.Ids * PolypType;
  s.Mesh.Triangles.resize(2 * static_cast<Eigen::Index>(s.Nx - 1) * (s.Ny - 1), 3);
  Eigen::Index t = 0;
  for (int i = 0; i + 1 < s.Nx; ++i)
  {
    for (int j = 0; j + 1 < s.Ny; ++j)
    {
      const int a = i * s.Ny + j, b = (i + 1) * s.Ny + j, c = b + 1, d = a + 1;
      s.Mesh.Triangles.row(t++) << a, b, c;
      s.Mesh.Triangles.row(t++) << a, c, d;
    }
  }
  return s;
}

std::vector<int> FeaturePoints(const Eigen::VectorXi& ids, int id)
{
  std::vector<int> points;
  for (Eigen::Index p = 0; p < ids.size(); ++p)
  {
    if (ids[p] == id)
    {
      points.push_back(static_cast<int>(p));
    }
  }
  return points;
}

FeatureMetricsOptions JoinedOptions(const CutSheet& s)
{
  FeatureMetricsOptions options;
  options.Curvature.Radius = 1.0;
  options.Cut = FindCutPairs(s.Mesh, s.Original);
  return options;
}

} // namespace

TEST(SheetCut, FindCutPairsPairsTheCopiesOnTheTwoEdges)
{
  CutSheet s = MakeCutSheet(4.0, 10.0, 0.0, 1.0, 10.0, 10.0);
  // An interior point that shares its original coordinates with a boundary point is no copy,
  // and coordinates that three boundary points share are skipped.
  s.Original.row(5 * s.Ny + 5) = s.Original.row(5 * s.Ny);
  s.Original.row(s.Ny - 2) = s.Original.row(0);
  const CutPairs pairs = FindCutPairs(s.Mesh, s.Original);
  ASSERT_EQ(pairs.size(), static_cast<size_t>(s.Nx - 1));
  for (const std::array<int, 2>& pair : pairs)
  {
    EXPECT_EQ(pair[0] % s.Ny, 0);
    EXPECT_EQ(pair[1], pair[0] + s.Ny - 1) << "the same column on the other edge";
    EXPECT_NE(pair[0], 0) << "the corner whose coordinates three points share is skipped";
  }
  EXPECT_THROW(FindCutPairs(s.Mesh, PointMatrix::Zero(3, 3)), std::invalid_argument);
}

TEST(SheetCut, RollingJoinsAPolypTheCutDivides)
{
  const CutSheet s = MakeCutSheet(4.0, 10.0, 0.0);
  const CutPairs pairs = OrientCutPairs(s.Mesh, FindCutPairs(s.Mesh, s.Original));
  const std::vector<char> sides = CutSides(s.Mesh, pairs);
  const TriangleMesh rolled = RollAcrossCut(s.Mesh, pairs, sides);
  const std::vector<int> polyp = FeaturePoints(s.Ids, 1);
  EXPECT_EQ(CountPieces(s.Mesh, polyp), 2) << "the cut divides the polyp";
  EXPECT_EQ(CountPieces(rolled, polyp), 1) << "rolled across the cut it is whole";
  EXPECT_TRUE(ValidateTriangleMesh(rolled, 0.0, true).Ok);
  for (const std::array<int, 2>& pair : pairs)
  {
    EXPECT_EQ((rolled.Points.row(pair[0]) - rolled.Points.row(pair[1])).norm(), 0.0);
    for (Eigen::Index t = 0; t < rolled.NumberOfTriangles(); ++t)
    {
      ASSERT_NE(rolled.Triangles(t, 0), pair[0]);
      ASSERT_NE(rolled.Triangles(t, 1), pair[0]);
      ASSERT_NE(rolled.Triangles(t, 2), pair[0]);
    }
  }
  // The side of the first copies moved by the period: the polyp's two pieces meet.
  double spread = 0.0;
  for (const int p : polyp)
  {
    spread = std::max(spread, std::abs(rolled.Points(p, 1) - rolled.Points(polyp[0], 1)));
  }
  EXPECT_LE(spread, 2.0 * 4.0 + 0.4);
}

TEST(SheetCut, APolypTheCutDividesIsMeasuredWhole)
{
  const double r = 4.0;
  const CutSheet s = MakeCutSheet(r, 10.0, 0.0);
  const CutSheet whole = MakeCutSheet(r, 10.0, 10.0); // the same polyp in the sheet's middle
  FeatureMetricsOptions apart = JoinedOptions(s);
  apart.Cut.clear();
  const FeatureShape divided =
    ComputeFeatureMetrics(s.Mesh, nullptr, s.Ids, s.Types, apart).Features.at(0).After;
  const FeatureMeasurement joined =
    ComputeFeatureMetrics(s.Mesh, nullptr, s.Ids, s.Types, JoinedOptions(s)).Features.at(0);
  const FeatureShape middle =
    ComputeFeatureMetrics(whole.Mesh, nullptr, whole.Ids, whole.Types, JoinedOptions(whole))
      .Features.at(0)
      .After;
  std::cout << "polyp across the cut, on the sheet: rim diameter " << divided.RimDiameter
            << " mm, geodesic " << divided.GeodesicDiameter << " mm, across "
            << divided.WidthAcrossAxis << " mm; joined: " << joined.After.RimDiameter << ", "
            << joined.After.GeodesicDiameter << ", " << joined.After.WidthAcrossAxis << " mm, area "
            << joined.After.SurfaceArea << " mm^2, maximum curvature "
            << joined.After.MaximumCurvature << " /mm; in the middle " << middle.RimDiameter << ", "
            << middle.GeodesicDiameter << ", " << middle.WidthAcrossAxis << " mm, "
            << middle.SurfaceArea << " mm^2, " << middle.MaximumCurvature << " /mm\n";
  EXPECT_GT(divided.RimDiameter, 12.0) << "two rims far apart";
  EXPECT_TRUE(joined.MeasuredAcrossCut);
  // Joined, it measures as the same polyp in the sheet's middle does.
  EXPECT_NEAR(joined.After.RimDiameter, middle.RimDiameter, 1e-9);
  EXPECT_NEAR(joined.After.GeodesicDiameter, middle.GeodesicDiameter, 1e-9);
  EXPECT_NEAR(joined.After.SurfaceArea, middle.SurfaceArea, 1e-9 * middle.SurfaceArea);
  EXPECT_NEAR(joined.After.WidthAcrossAxis, middle.WidthAcrossAxis, 1e-9);
  EXPECT_NEAR(joined.After.RimPlaneHeight, middle.RimPlaneHeight, 1e-9);
  EXPECT_NEAR(joined.After.RimDiameter, 2.0 * r, 0.02 * 2.0 * r);
  // (the grid's triangles cut the hemisphere's steep rim: its area is 9 % short and its geodesic
  // diameter 6 %, in the middle too; those measures' accuracy is FeatureMetrics' tests')
  EXPECT_NEAR(joined.After.SurfaceArea, 2.0 * Pi * r * r, 0.1 * 2.0 * Pi * r * r);
  // Its cap's curvature, away from the cut, is the sphere's.
  EXPECT_NEAR(joined.After.MaximumCurvature, 1.0 / r, 0.05 / r);
  EXPECT_TRUE(joined.After.CurvatureFromInterior);
  // A polyp that is not across the cut is measured on the sheet.
  EXPECT_FALSE(
    ComputeFeatureMetrics(whole.Mesh, nullptr, whole.Ids, whole.Types, JoinedOptions(whole))
      .Features.at(0)
      .MeasuredAcrossCut);
}

TEST(SheetCut, APolypAcrossTheCutSharpenedByTenPercentIsReportedSo)
{
  const CutSheet before = MakeCutSheet(4.0, 10.0, 0.0);
  const CutSheet after = MakeCutSheet(4.0 / 1.1, 10.0, 0.0);
  // The same labels on both (the reference's), as Fold Metrics measures a stretched sheet.
  FeatureMetricsOptions options = JoinedOptions(before);
  const FeatureMeasurement m =
    ComputeFeatureMetrics(after.Mesh, &before.Mesh, before.Ids, before.Types, options)
      .Features.at(0);
  std::cout << "sharpened by 10 %: maximum curvature " << m.Before.MaximumCurvature << " -> "
            << m.After.MaximumCurvature << " /mm (" << m.ChangePercent.MaximumCurvature
            << " %), rim-plane height " << m.ChangePercent.RimPlaneHeight << " %\n";
  EXPECT_TRUE(m.MeasuredAcrossCut);
  EXPECT_NEAR(m.ChangePercent.MaximumCurvature, 10.0, 1.5);
}

TEST(SheetCut, AStretchedSheetWhoseCopiesDriftApartIsStillJoined)
{
  // The two copies of a cut vertex drift apart on a stretched sheet (up to 0.11 mm on the Colon
  // CT Phantom): the rolled sheet follows each pair's own offset.
  const CutSheet s = MakeCutSheet(4.0, 10.0, 0.0);
  CutSheet drifted = s;
  for (int i = 0; i < s.Nx; ++i)
  {
    const Eigen::Index top = static_cast<Eigen::Index>(i) * s.Ny + s.Ny - 1;
    drifted.Mesh.Points(top, 1) += 0.05 * std::sin(0.3 * i * 0.2);
    drifted.Mesh.Points(top, 2) += 0.05 * std::cos(0.2 * i * 0.2);
  }
  const FeatureMeasurement m =
    ComputeFeatureMetrics(drifted.Mesh, &s.Mesh, s.Ids, s.Types, JoinedOptions(s)).Features.at(0);
  std::cout << "copies drifted by up to 0.05 mm: rim diameter " << m.ChangePercent.RimDiameter
            << " %, geodesic " << m.ChangePercent.GeodesicDiameter << " %, area "
            << m.ChangePercent.SurfaceArea << " %, maximum curvature "
            << m.ChangePercent.MaximumCurvature << " %\n";
  EXPECT_TRUE(m.MeasuredAcrossCut);
  EXPECT_LE(std::abs(m.ChangePercent.RimDiameter), 1.0);
  EXPECT_LE(std::abs(m.ChangePercent.GeodesicDiameter), 1.0);
  EXPECT_LE(std::abs(m.ChangePercent.SurfaceArea), 1.0);
  EXPECT_LE(std::abs(m.ChangePercent.MaximumCurvature), 1.0)
    << "the cut's points are border for the maximum curvature";
}

TEST(SheetCut, BadCutPairsGiveClearErrors)
{
  const CutSheet s = MakeCutSheet(4.0, 10.0, 0.0, 1.0, 10.0, 10.0);
  const Eigen::Index n = s.Mesh.NumberOfPoints();
  auto expectError = [&](const CutPairs& pairs, const std::string& fragment)
  {
    FeatureMetricsOptions options;
    options.Cut = pairs;
    try
    {
      ComputeFeatureMetrics(s.Mesh, nullptr, s.Ids, s.Types, options);
      ADD_FAILURE() << "no error for " << fragment;
    }
    catch (const std::invalid_argument& error)
    {
      EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
    }
  };
  expectError({ { 0, static_cast<int>(n) } }, "is not a point of the surface");
  expectError({ { -1, 3 } }, "is not a point of the surface");
  expectError({ { 4, 4 } }, "twice");
  expectError({ { 0, 10 }, { 10, 20 } }, "in two cut pairs");
  EXPECT_TRUE(ValidateCutPairs({ { 0, 10 } }, n).empty());
}
