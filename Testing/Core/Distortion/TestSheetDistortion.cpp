#include "Flatten.h"
#include "RotationMinimizingFrame.h"
#include "SheetDistortion.h"
#include "TestHelpers.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace foldremoval;

namespace
{

/// A grid of triangles over [0, nx] x [0, ny] in the plane z = 0 (unit spacing).
TriangleMesh Grid(int nx, int ny)
{
  TriangleMesh mesh;
  mesh.Points.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
  {
    for (int i = 0; i <= nx; ++i)
    {
      mesh.Points.row(j * (nx + 1) + i) << i, j, 0.0;
    }
  }
  mesh.Triangles.resize(2 * nx * ny, 3);
  int t = 0;
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      mesh.Triangles.row(t++) << a, b, c;
      mesh.Triangles.row(t++) << a, c, d;
    }
  }
  return mesh;
}

/// A torus section: centerline an arc of radius bend in the x-y plane over `sweep` rad,
/// the tube of radius r around it with `around` vertices per ring and one ring per `step` mm
/// of the centerline. theta of each vertex is measured from the outward direction (away from
/// the bend's centre) towards +z.
struct TorusSection
{
  TriangleMesh Mesh;
  FlattenCenterline Centerline;
  std::vector<double> Theta; ///< per vertex
};

TorusSection MakeTorusSection(double bend, double r, double sweep, int around, double step)
{
  TorusSection torus;
  const int rings = static_cast<int>(std::lround(bend * sweep / step)) + 1;
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < rings; ++i)
  {
    const double a = sweep * i / (rings - 1);
    line.emplace_back(bend * std::cos(a), bend * std::sin(a), 0.0);
  }
  torus.Centerline.Points = line;
  torus.Centerline.Frames = RotationMinimizingFrames(line, Eigen::Vector3d(1.0, 0.0, 0.0));
  torus.Centerline.ArcLength = CumulativeArcLength(line);
  torus.Mesh.Points.resize(rings * around, 3);
  for (int i = 0; i < rings; ++i)
  {
    const double a = sweep * i / (rings - 1);
    const Eigen::Vector3d out(std::cos(a), std::sin(a), 0.0), up(0.0, 0.0, 1.0);
    for (int j = 0; j < around; ++j)
    {
      const double theta = 2.0 * M_PI * j / around;
      torus.Mesh.Points.row(i * around + j) =
        (line[i] + r * (std::cos(theta) * out + std::sin(theta) * up)).transpose();
      torus.Theta.push_back(theta);
    }
  }
  torus.Mesh.Triangles.resize(2 * (rings - 1) * around, 3);
  int t = 0;
  for (int i = 0; i + 1 < rings; ++i)
  {
    for (int j = 0; j < around; ++j)
    {
      const int a = i * around + j, b = (i + 1) * around + j,
                c = (i + 1) * around + (j + 1) % around, d = i * around + (j + 1) % around;
      torus.Mesh.Triangles.row(t++) << a, b, c;
      torus.Mesh.Triangles.row(t++) << a, c, d;
    }
  }
  return torus;
}

} // namespace

TEST(SheetDistortion, SingularValuesOfKnownMaps)
{
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  double s1 = 0.0, s2 = 0.0;
  // Identity, in another plane (rotated about x by 90 degrees).
  ASSERT_TRUE(TriangleMapSingularValues(a, b, c, a, b, Eigen::Vector3d(0, 0, 1), s1, s2));
  EXPECT_NEAR(s1, 1.0, 1e-14);
  EXPECT_NEAR(s2, 1.0, 1e-14);
  // Stretch by 3 along x and 0.5 along y.
  ASSERT_TRUE(TriangleMapSingularValues(
    a, b, c, a, Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(0, 0.5, 0), s1, s2));
  EXPECT_NEAR(s1, 3.0, 1e-14);
  EXPECT_NEAR(s2, 0.5, 1e-14);
  // A shear x += y: singular values (sqrt(5) +- 1) / 2 (the golden ratio and its inverse).
  ASSERT_TRUE(TriangleMapSingularValues(a, b, c, a, b, Eigen::Vector3d(1, 1, 0), s1, s2));
  EXPECT_NEAR(s1, 0.5 * (std::sqrt(5.0) + 1.0), 1e-14);
  EXPECT_NEAR(s2, 0.5 * (std::sqrt(5.0) - 1.0), 1e-14);
  // A degenerate 3-D triangle has no map.
  EXPECT_FALSE(TriangleMapSingularValues(a, b, 2.0 * b, a, b, c, s1, s2));
}

TEST(SheetDistortion, RigidMotionAndScaling)
{
  const TriangleMesh grid = Grid(6, 4);
  // Rotated, translated and scaled by 1.5: area ratio 2.25, no angle distortion.
  const Eigen::Matrix3d rotation =
    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  PointMatrix sheet(grid.Points.rows(), 3);
  for (Eigen::Index v = 0; v < sheet.rows(); ++v)
  {
    sheet.row(v) =
      (1.5 * rotation * grid.Points.row(v).transpose() + Eigen::Vector3d(5, -2, 1)).transpose();
  }
  const SheetDistortionResult r = ComputeSheetDistortion(grid.Points, sheet, grid.Triangles);
  for (Eigen::Index t = 0; t < grid.Triangles.rows(); ++t)
  {
    EXPECT_NEAR(r.AreaRatio[t], 2.25, 1e-12);
    EXPECT_NEAR(r.AngleDistortion[t], 1.0, 1e-12);
    EXPECT_NEAR(r.ConformalEnergy[t], 1.0, 1e-12);
  }
  EXPECT_NEAR(r.AreaRatioSummary.Median, 2.25, 1e-12);
  EXPECT_NEAR(r.PointAreaRatio[7], 2.25, 1e-12);
  EXPECT_DOUBLE_EQ(r.AreaOutsideFraction, 1.0);
  EXPECT_DOUBLE_EQ(r.AngleAboveFraction, 0.0);
  EXPECT_NEAR(r.SurfaceArea, 24.0, 1e-12);
  EXPECT_NEAR(r.SheetArea, 54.0, 1e-10);
}

TEST(SheetDistortion, HalfStretchedSheet)
{
  // The right half (x > 3) stretched twice along x: area ratio and angle distortion 2 there,
  // 1 on the left; conformal energy (2 + 1/2) / 2.
  const TriangleMesh grid = Grid(6, 4);
  PointMatrix sheet = grid.Points;
  for (Eigen::Index v = 0; v < sheet.rows(); ++v)
  {
    if (sheet(v, 0) > 3.0)
    {
      sheet(v, 0) = 3.0 + 2.0 * (sheet(v, 0) - 3.0);
    }
  }
  const SheetDistortionResult r = ComputeSheetDistortion(grid.Points, sheet, grid.Triangles);
  for (Eigen::Index t = 0; t < grid.Triangles.rows(); ++t)
  {
    const double x = (grid.Points(grid.Triangles(t, 0), 0) + grid.Points(grid.Triangles(t, 1), 0) +
                       grid.Points(grid.Triangles(t, 2), 0)) /
      3.0;
    const double expected = x > 3.0 ? 2.0 : 1.0;
    EXPECT_NEAR(r.AreaRatio[t], expected, 1e-12);
    EXPECT_NEAR(r.AngleDistortion[t], expected, 1e-12);
    EXPECT_NEAR(r.ConformalEnergy[t], x > 3.0 ? 1.25 : 1.0, 1e-12);
  }
  // Half the 3-D area at 1, half at 2: weighted median 1, 95th percentile 2, mean 1.5.
  EXPECT_DOUBLE_EQ(r.AreaRatioSummary.Median, 1.0);
  EXPECT_NEAR(r.AreaRatioSummary.Percentile95, 2.0, 1e-12);
  EXPECT_NEAR(r.AreaRatioSummary.Maximum, 2.0, 1e-12);
  EXPECT_NEAR(r.AreaRatioSummary.Mean, 1.5, 1e-12);
  EXPECT_NEAR(r.AreaOutsideFraction, 0.5, 1e-12);
  EXPECT_NEAR(r.AngleAboveFraction, 0.5, 1e-12);
  // Point (3, 2) on the seam x = 3 averages the triangles of both sides by area.
  const int seam = 2 * 7 + 3;
  EXPECT_GT(r.PointAreaRatio[seam], 1.0);
  EXPECT_LT(r.PointAreaRatio[seam], 2.0);
  EXPECT_NEAR(r.PointAreaRatio[0], 1.0, 1e-12);
  EXPECT_NEAR(r.PointAreaRatio[6], 2.0, 1e-12);
}

TEST(SheetDistortion, WeightedSummary)
{
  Eigen::VectorXd values(4), weights(4);
  values << 4.0, 1.0, 3.0, 2.0;
  weights << 1.0, 1.0, 0.0, 8.0;
  const DistortionSummary s = SummarizeWeighted(values, weights);
  EXPECT_DOUBLE_EQ(s.Minimum, 1.0);
  EXPECT_DOUBLE_EQ(s.Maximum, 4.0); // the zero-weight 3 is left out, not the maximum 4
  EXPECT_DOUBLE_EQ(s.Percentile5, 1.0);
  EXPECT_DOUBLE_EQ(s.Median, 2.0);
  EXPECT_DOUBLE_EQ(s.Percentile95, 4.0);
  EXPECT_DOUBLE_EQ(s.Mean, (4.0 + 1.0 + 16.0) / 10.0);
}

TEST(SheetDistortion, DegenerateAndCollapsedTriangles)
{
  TriangleMesh grid = Grid(4, 2);
  PointMatrix sheet = grid.Points;
  // Triangle 0 (corners 0, 1, 6) made degenerate in 3-D: corner 6 moved onto the line 0-1.
  PointMatrix original = grid.Points;
  original.row(6) << 0.5, 0.0, 0.0;
  // The last triangle (8, 14, 13) collapsed on the sheet: corner 14 moved onto the line
  // x = 3 through corners 8 and 13.
  sheet.row(14) << 3.0, 3.0, 0.0;
  const SheetDistortionResult r = ComputeSheetDistortion(original, sheet, grid.Triangles);
  EXPECT_EQ(r.DegenerateTriangles, 1);
  EXPECT_EQ(r.Degenerate[0], 1);
  for (Eigen::Index t = 0; t < grid.Triangles.rows(); ++t)
  {
    EXPECT_TRUE(std::isfinite(r.AreaRatio[t])) << t;
    EXPECT_TRUE(std::isfinite(r.AngleDistortion[t])) << t;
    EXPECT_GE(r.AngleDistortion[t], 1.0) << t;
  }
  for (Eigen::Index v = 0; v < r.PointAreaRatio.size(); ++v)
  {
    EXPECT_TRUE(std::isfinite(r.PointAreaRatio[v])) << v;
    EXPECT_TRUE(std::isfinite(r.PointAngleDistortion[v])) << v;
  }
  const Eigen::Index last = grid.Triangles.rows() - 1;
  EXPECT_EQ(r.CollapsedTriangles, 1);
  EXPECT_NEAR(r.AreaRatio[last], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.AngleDistortion[last], SheetDistortionOptions().MaximumAngleDistortion);
  // The degenerate triangle takes its corners' averages; it is not in the statistics.
  const double expected = (r.PointAreaRatio[0] + r.PointAreaRatio[1] + r.PointAreaRatio[6]) / 3.0;
  EXPECT_NEAR(r.AreaRatio[0], expected, 1e-12);
}

TEST(SheetDistortion, BadInput)
{
  const TriangleMesh grid = Grid(2, 2);
  testhelpers::ExpectInvalidArgument([&]
    { ComputeSheetDistortion(grid.Points.topRows(5), grid.Points, grid.Triangles); },
    "original coordinates");
  TriangleMatrix bad = grid.Triangles;
  bad(3, 1) = 99;
  testhelpers::ExpectInvalidArgument(
    [&] { ComputeSheetDistortion(grid.Points, grid.Points, bad); }, "out of range");
  testhelpers::ExpectInvalidArgument([&]
    { ComputeSheetDistortion(grid.Points, grid.Points, TriangleMatrix(0, 3)); },
    "no triangles");
  PointMatrix nan = grid.Points;
  nan(4, 2) = std::numeric_limits<double>::quiet_NaN();
  testhelpers::ExpectInvalidArgument(
    [&] { ComputeSheetDistortion(nan, grid.Points, grid.Triangles); }, "non-finite original");
  const PointMatrix flat = PointMatrix::Zero(grid.Points.rows(), 3);
  testhelpers::ExpectInvalidArgument(
    [&] { ComputeSheetDistortion(flat, grid.Points, grid.Triangles); }, "zero area");
}

// The analytic cylinder unrolled: x = s, y = r theta. The 3-D triangles are chords of the
// circle, the sheet's edges arcs, so each triangle's area ratio is (arc / chord) =
// (d/2) / sin(d/2) for the angular step d; angles are kept to the same order.
TEST(SheetDistortion, UnrolledCylinder)
{
  const double r = 10.0;
  const int around = 64, rings = 41;
  TriangleMesh cylinder = Grid(around, rings - 1);
  PointMatrix sheet = cylinder.Points;
  for (Eigen::Index v = 0; v < sheet.rows(); ++v)
  {
    const double theta = 2.0 * M_PI * cylinder.Points(v, 0) / around;
    const double s = cylinder.Points(v, 1);
    sheet.row(v) << s, r * theta, 0.0;
    cylinder.Points.row(v) << r * std::cos(theta), r * std::sin(theta), s;
  }
  const SheetDistortionResult result =
    ComputeSheetDistortion(cylinder.Points, sheet, cylinder.Triangles);
  const double d = 2.0 * M_PI / around, expected = (0.5 * d) / std::sin(0.5 * d);
  EXPECT_NEAR(result.AreaRatioSummary.Minimum, expected, 1e-12);
  EXPECT_NEAR(result.AreaRatioSummary.Maximum, expected, 1e-12);
  EXPECT_NEAR(result.AngleDistortionSummary.Maximum, expected, 1e-12);
  EXPECT_DOUBLE_EQ(result.AreaOutsideFraction, 0.0);
}

// Colon Flatten of a torus section (bend radius Rb, tube radius r): along the centerline the
// wall at angle theta from the outward direction is (Rb + r cos theta) / Rb times as long as
// the centerline, around it the sheet keeps r d theta (R_ref = r, z = 0). So the sheet's area
// ratio is Rb / (Rb + r cos theta) and the angle distortion max(ratio, 1 / ratio).
TEST(SheetDistortion, FlattenedTorusSectionMatchesAnalyticValues)
{
  const double bend = 20.0, r = 5.0, sweep = 0.5 * M_PI, step = 0.25;
  const TorusSection torus = MakeTorusSection(bend, r, sweep, 96, step);
  FlattenOptions options;
  const FlattenResult flat = FlattenTube(torus.Mesh, torus.Centerline, options);
  ASSERT_FALSE(flat.Aborted);
  EXPECT_EQ(flat.RegularisedSamples, 0);
  EXPECT_NEAR(flat.ReferenceRadius, r, 1e-6);
  const SheetDistortionResult result =
    ComputeSheetDistortion(flat.OriginalCoordinates, flat.Sheet.Points, flat.Sheet.Triangles);
  double worstArea = 0.0, worstAngle = 0.0;
  for (Eigen::Index t = 0; t < flat.Sheet.Triangles.rows(); ++t)
  {
    // theta of the triangle's centroid, from its original position.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
    {
      centroid += flat.OriginalCoordinates.row(flat.Sheet.Triangles(t, k)).transpose() / 3.0;
    }
    const double planar = std::hypot(centroid.x(), centroid.y());
    const double theta = std::atan2(centroid.z(), planar - bend);
    const double ratio = bend / (bend + r * std::cos(theta));
    // The first and last segments: the end samples' tangents are one-sided chords, so the
    // planes there turn by half a step less than the arc's; left out.
    const double along = bend * std::atan2(centroid.y(), centroid.x());
    if (along < step || along > bend * sweep - step)
    {
      continue;
    }
    worstArea = std::max(worstArea, std::abs(result.AreaRatio[t] - ratio));
    worstAngle =
      std::max(worstAngle, std::abs(result.AngleDistortion[t] - std::max(ratio, 1.0 / ratio)));
  }
  testhelpers::Report("torus section: largest |area ratio - analytic|", worstArea);
  testhelpers::Report("torus section: largest |angle distortion - analytic|", worstAngle);
  // Discretisation: the chords around (relative 1.8e-4 for 96 per ring) and the ratio's change
  // across a triangle, 2 pi / 96 rad times d ratio / d theta <= ratio^2 r / Rb = 0.44, i.e.
  // 0.03 from corner to corner, of which the centroid's value is off by a fraction (0.0064
  // measured).
  EXPECT_LT(worstArea, 0.01);
  EXPECT_LT(worstAngle, 0.01);
  EXPECT_NEAR(result.AreaRatioSummary.Minimum, bend / (bend + r), 0.01);
  EXPECT_NEAR(result.AreaRatioSummary.Maximum, bend / (bend - r), 0.01);
  // Integrated, the sheet has the centerline's length times 2 pi r, the surface as much:
  // the area-weighted mean of the ratio is sheet area / surface area = 1.
  EXPECT_NEAR(result.SheetArea / result.SurfaceArea, 1.0, 1e-3);
}
