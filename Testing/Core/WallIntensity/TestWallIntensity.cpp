#include "TestHelpers.h"
#include "WallIntensity.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace foldremoval;

namespace
{

/// A volume filled from f(x, y, z) at the voxel centres.
template <typename F>
std::vector<float> Fill(const int dims[3], const double origin[3], const double spacing[3], F f)
{
  std::vector<float> values(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
  std::size_t i = 0;
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int n = 0; n < dims[0]; ++n)
      {
        values[i++] = static_cast<float>(
          f(origin[0] + n * spacing[0], origin[1] + j * spacing[1], origin[2] + k * spacing[2]));
      }
    }
  }
  return values;
}

template <typename T>
VoxelGrid<T> Grid(
  const std::vector<T>& values, const int dims[3], const double origin[3], const double spacing[3])
{
  VoxelGrid<T> grid;
  grid.Values = values.data();
  for (int d = 0; d < 3; ++d)
  {
    grid.Dimensions[d] = dims[d];
    grid.Origin[d] = origin[d];
    grid.Spacing[d] = spacing[d];
  }
  return grid;
}

/// A cylinder of radius r around the z axis, `around` x `rings` vertices, z in [z0, z1];
/// triangles counter-clockwise seen from outside (normals point outwards).
struct Cylinder
{
  PointMatrix Points;
  TriangleMatrix Triangles;
};

Cylinder MakeCylinder(double r, int around, int rings, double z0, double z1)
{
  Cylinder c;
  c.Points.resize(around * rings, 3);
  for (int i = 0; i < rings; ++i)
  {
    for (int j = 0; j < around; ++j)
    {
      const double a = 2.0 * M_PI * j / around;
      c.Points.row(i * around + j) << r * std::cos(a), r * std::sin(a),
        z0 + (z1 - z0) * i / (rings - 1);
    }
  }
  c.Triangles.resize(2 * around * (rings - 1), 3);
  int t = 0;
  for (int i = 0; i + 1 < rings; ++i)
  {
    for (int j = 0; j < around; ++j)
    {
      const int a = i * around + j, b = i * around + (j + 1) % around,
                cc = (i + 1) * around + (j + 1) % around, d = (i + 1) * around + j;
      c.Triangles.row(t++) << a, b, cc;
      c.Triangles.row(t++) << a, cc, d;
    }
  }
  return c;
}

} // namespace

TEST(WallIntensity, TrilinearIsExactOnLinearFunctions)
{
  const int dims[3] = { 5, 6, 7 };
  const double origin[3] = { -1.0, 2.0, 0.5 }, spacing[3] = { 0.5, 0.7, 1.1 };
  auto f = [](double x, double y, double z) { return 1.0 + 2.0 * x + 3.0 * y - z; };
  const std::vector<float> values = Fill(dims, origin, spacing, f);
  const VoxelGrid<float> grid = Grid(values, dims, origin, spacing);
  for (const Eigen::Vector3d& p : { Eigen::Vector3d(-0.9, 2.3, 1.0), Eigen::Vector3d(0.3, 4.1, 5.2),
         Eigen::Vector3d(1.0, 5.5, 7.1) /* the last corner */ })
  {
    double value = 0.0;
    ASSERT_TRUE(grid.Sample(p, value)) << p.transpose();
    EXPECT_NEAR(value, f(p.x(), p.y(), p.z()), 1e-4) << p.transpose();
  }
  double value = 0.0;
  EXPECT_FALSE(grid.Sample(Eigen::Vector3d(-1.1, 3.0, 1.0), value));
  EXPECT_FALSE(grid.Sample(Eigen::Vector3d(0.0, 3.0, 7.2), value));
}

TEST(WallIntensity, VertexNormalsOfACylinderAreRadial)
{
  const Cylinder c = MakeCylinder(10.0, 48, 5, 0.0, 8.0);
  const PointMatrix normals = VertexNormals(c.Points, c.Triangles);
  for (Eigen::Index v = 0; v < c.Points.rows(); ++v)
  {
    Eigen::Vector3d radial(c.Points(v, 0), c.Points(v, 1), 0.0);
    radial.normalize();
    // Interior rings exactly radial; the end rings tilt by the triangles' diagonal only.
    EXPECT_GT(normals.row(v).dot(radial.transpose()), 0.99) << v;
    EXPECT_NEAR(normals.row(v).norm(), 1.0, 1e-12);
  }
}

TEST(WallIntensity, SlabMeanAndMaximumOfARamp)
{
  // HU = 100 x: a plane x = 0 with normals -x sampled towards +x (direction -1).
  const int dims[3] = { 21, 5, 5 };
  const double origin[3] = { -5.0, -1.0, -1.0 }, spacing[3] = { 0.5, 0.5, 0.5 };
  const std::vector<float> values =
    Fill(dims, origin, spacing, [](double x, double, double) { return 100.0 * x; });
  const VoxelGrid<float> grid = Grid(values, dims, origin, spacing);
  PointMatrix points(2, 3), normals(2, 3);
  points << 0.0, 0.0, 0.0, 0.0, 0.5, 0.3;
  normals << -1.0, 0.0, 0.0, -1.0, 0.0, 0.0;
  EXPECT_EQ(BrighterSide(grid, points, normals, 1.0), -1);
  WallSlabOptions options;
  WallSlabResult r = SampleWallSlab(grid, points, normals, -1.0, options);
  // Midpoints 0.125 .. 1.875 mm: mean 1 mm, maximum 1.875 mm.
  EXPECT_NEAR(r.Mean[0], 100.0, 1e-3);
  EXPECT_NEAR(r.Max[0], 187.5, 1e-3);
  EXPECT_NEAR(r.Mean[1], 100.0, 1e-3);
  options.SlabStart = 1.0;
  options.SlabDepth = 3.0;
  options.NumberOfSamples = 3;
  r = SampleWallSlab(grid, points, normals, -1.0, options);
  EXPECT_NEAR(r.Mean[0], 250.0, 1e-3);
  EXPECT_NEAR(r.Max[0], 350.0, 1e-3);
  EXPECT_EQ(r.PointsOutside, 0);
}

TEST(WallIntensity, PointsOutsideTheVolumeHaveNoValue)
{
  const int dims[3] = { 4, 4, 4 };
  const double origin[3] = { 0.0, 0.0, 0.0 }, spacing[3] = { 1.0, 1.0, 1.0 };
  const std::vector<short> values(64, 40);
  const VoxelGrid<short> grid = Grid(values, dims, origin, spacing);
  PointMatrix points(2, 3), normals(2, 3);
  points << 1.0, 1.0, 1.0, 10.0, 1.0, 1.0;
  normals << 1.0, 0.0, 0.0, 1.0, 0.0, 0.0;
  const WallSlabResult r = SampleWallSlab(grid, points, normals, 1.0, WallSlabOptions());
  EXPECT_DOUBLE_EQ(r.Mean[0], 40.0);
  EXPECT_DOUBLE_EQ(r.Max[0], 40.0);
  EXPECT_TRUE(std::isnan(r.Mean[1]));
  EXPECT_TRUE(std::isnan(r.Max[1]));
  EXPECT_EQ(r.PointsOutside, 1);
}

TEST(WallIntensity, TubeWallAndABrightSpot)
{
  // Air (-1000 HU) inside radius 10 mm, a 4.5 mm tissue wall (40 HU), air outside; a bright
  // spot (1000 HU, radius 1 mm) in the wall 2 mm behind the surface at angle 0, z = 10.
  const int dims[3] = { 81, 81, 41 };
  const double origin[3] = { -20.0, -20.0, 0.0 }, spacing[3] = { 0.5, 0.5, 0.5 };
  const Eigen::Vector3d spot(12.0, 0.0, 10.0);
  const std::vector<float> values = Fill(dims, origin, spacing,
    [&](double x, double y, double z)
    {
      if ((Eigen::Vector3d(x, y, z) - spot).norm() <= 1.0)
      {
        return 1000.0;
      }
      const double rho = std::hypot(x, y);
      return rho >= 10.0 && rho <= 14.5 ? 40.0 : -1000.0;
    });
  const VoxelGrid<float> grid = Grid(values, dims, origin, spacing);
  const Cylinder c = MakeCylinder(10.0, 96, 41, 0.0, 20.0);
  const PointMatrix normals = VertexNormals(c.Points, c.Triangles);
  // The wall is outside, along the outward normals.
  EXPECT_EQ(BrighterSide(grid, c.Points, normals, 1.0), 1);
  WallSlabOptions options;
  // Samples from 1 mm to 3 mm: every voxel they interpolate (within 0.71 mm across) is wall.
  options.SlabStart = 1.0;
  const WallSlabResult r = SampleWallSlab(grid, c.Points, normals, 1.0, options);
  int brightest = 0;
  for (Eigen::Index v = 0; v < c.Points.rows(); ++v)
  {
    const double distance = (c.Points.row(v).transpose() - Eigen::Vector3d(10.0, 0.0, 10.0)).norm();
    if (distance > 3.0)
    {
      EXPECT_NEAR(r.Mean[v], 40.0, 1e-3) << v;
      EXPECT_NEAR(r.Max[v], 40.0, 1e-3) << v;
    }
    if (r.Max[v] > r.Max[brightest])
    {
      brightest = static_cast<int>(v);
    }
  }
  EXPECT_GT(r.Max[brightest], 900.0);
  EXPECT_LT((c.Points.row(brightest).transpose() - Eigen::Vector3d(10.0, 0.0, 10.0)).norm(), 0.6);
}

TEST(WallIntensity, BadOptions)
{
  WallSlabOptions options;
  options.SlabDepth = 0.0;
  testhelpers::ExpectInvalidArgument([&] { ValidateWallSlabOptions(options); }, "Slab Depth");
  options = WallSlabOptions();
  options.SlabStart = -1.0;
  testhelpers::ExpectInvalidArgument([&] { ValidateWallSlabOptions(options); }, "Slab Start");
  options = WallSlabOptions();
  options.NumberOfSamples = 0;
  testhelpers::ExpectInvalidArgument(
    [&] { ValidateWallSlabOptions(options); }, "Number Of Samples");
}
