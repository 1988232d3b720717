// Unit tests of the volume geometry Map To Colon uses: structured indices from origin,
// spacing, direction and an extent that need not start at 0; nearest voxels; trilinear
// values; the slice index; the checks of a bad grid.
#include "VolumeSampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace
{
using foldremoval::VolumeGeometry;

/// A 5 x 4 x 3 grid with extent starting at (2, -1, 10), spacing (0.5, 0.75, 2), origin
/// (-10, 3, 100) and a rotation of 90 degrees about z.
VolumeGeometry RotatedGrid()
{
  VolumeGeometry grid;
  grid.Extent = { { 2, 6, -1, 2, 10, 12 } };
  grid.Origin = Eigen::Vector3d(-10.0, 3.0, 100.0);
  grid.Spacing = Eigen::Vector3d(0.5, 0.75, 2.0);
  grid.Direction << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  return grid;
}

/// A linear function of the structured index: trilinear interpolation reproduces it.
double Linear(const Eigen::Vector3d& ijk)
{
  return 3.0 * ijk[0] - 2.0 * ijk[1] + 0.5 * ijk[2] + 7.0;
}

/// The value of the linear function at a linear point id of the grid.
double ValueAt(const VolumeGeometry& grid, long long id)
{
  const long long nx = grid.Dimension(0);
  const long long ny = grid.Dimension(1);
  const Eigen::Vector3d ijk(static_cast<double>(id % nx + grid.Extent[0]),
    static_cast<double>((id / nx) % ny + grid.Extent[2]),
    static_cast<double>(id / (nx * ny) + grid.Extent[4]));
  return Linear(ijk);
}
} // namespace

TEST(VolumeSampling, IndexAndPositionAreInverse)
{
  const VolumeGeometry grid = RotatedGrid();
  const Eigen::Vector3d ijk(3.25, 0.5, 11.0);
  const Eigen::Vector3d x = grid.PhysicalPoint(ijk);
  // x = origin + R (0.5 * 3.25, 0.75 * 0.5, 2 * 11): R maps (a, b, c) to (-b, a, c).
  EXPECT_NEAR(x[0], -10.0 - 0.375, 1e-12);
  EXPECT_NEAR(x[1], 3.0 + 1.625, 1e-12);
  EXPECT_NEAR(x[2], 122.0, 1e-12);
  EXPECT_LT((grid.ContinuousIndex(x) - ijk).norm(), 1e-12);
}

TEST(VolumeSampling, PointIdCountsFromTheExtentStart)
{
  const VolumeGeometry grid = RotatedGrid();
  EXPECT_EQ(grid.PointId({ { 2, -1, 10 } }), 0);
  EXPECT_EQ(grid.PointId({ { 3, -1, 10 } }), 1);
  EXPECT_EQ(grid.PointId({ { 2, 0, 10 } }), 5);
  EXPECT_EQ(grid.PointId({ { 6, 2, 12 } }), 5 * 4 * 3 - 1);
}

TEST(VolumeSampling, NearestVoxelRoundsAndKnowsTheOutside)
{
  const VolumeGeometry grid = RotatedGrid();
  std::array<int, 3> ijk;
  EXPECT_TRUE(foldremoval::NearestVoxel(grid, grid.PhysicalPoint({ 4.4, 1.6, 10.51 }), ijk));
  EXPECT_EQ(ijk, (std::array<int, 3>{ { 4, 2, 11 } }));
  // Less than half a voxel beyond the last point: still that voxel.
  EXPECT_TRUE(foldremoval::NearestVoxel(grid, grid.PhysicalPoint({ 6.4, 2.0, 12.0 }), ijk));
  EXPECT_EQ(ijk, (std::array<int, 3>{ { 6, 2, 12 } }));
  // Beyond half a voxel: outside, along any axis.
  EXPECT_FALSE(foldremoval::NearestVoxel(grid, grid.PhysicalPoint({ 6.6, 2.0, 12.0 }), ijk));
  EXPECT_FALSE(foldremoval::NearestVoxel(grid, grid.PhysicalPoint({ 4.0, -1.6, 11.0 }), ijk));
  EXPECT_FALSE(foldremoval::NearestVoxel(grid, grid.PhysicalPoint({ 4.0, 0.0, 9.4 }), ijk));
}

TEST(VolumeSampling, TrilinearReproducesALinearFunction)
{
  const VolumeGeometry grid = RotatedGrid();
  const auto value = [&grid](long long id) { return ValueAt(grid, id); };
  for (const Eigen::Vector3d& ijk :
    { Eigen::Vector3d(3.25, 0.5, 11.75), Eigen::Vector3d(2.0, -1.0, 10.0),
      Eigen::Vector3d(6.0, 2.0, 12.0), Eigen::Vector3d(5.9, 1.99, 10.01) })
  {
    EXPECT_NEAR(
      foldremoval::SampleTrilinear(grid, value, grid.PhysicalPoint(ijk)), Linear(ijk), 1e-9)
      << ijk.transpose();
  }
  EXPECT_TRUE(
    std::isnan(foldremoval::SampleTrilinear(grid, value, grid.PhysicalPoint({ 6.01, 0.0, 11.0 }))));
  EXPECT_TRUE(
    std::isnan(foldremoval::SampleTrilinear(grid, value, grid.PhysicalPoint({ 3.0, 0.0, 9.9 }))));
}

TEST(VolumeSampling, TrilinearOnASingleSlice)
{
  VolumeGeometry grid = RotatedGrid();
  grid.Extent[5] = grid.Extent[4]; // one k plane
  const auto value = [&grid](long long id) { return ValueAt(grid, id); };
  const Eigen::Vector3d ijk(4.5, 0.25, 10.0);
  EXPECT_NEAR(
    foldremoval::SampleTrilinear(grid, value, grid.PhysicalPoint(ijk)), Linear(ijk), 1e-9);
}

TEST(VolumeSampling, MappingCountsPointsOutside)
{
  const VolumeGeometry grid = RotatedGrid();
  const auto value = [&grid](long long id) { return ValueAt(grid, id); };
  const std::vector<Eigen::Vector3d> points{ grid.PhysicalPoint({ 3.0, 1.0, 11.0 }),
    grid.PhysicalPoint({ 30.0, 1.0, 11.0 }) };
  const foldremoval::VolumeMapping mapping = foldremoval::MapPointsToVolume(grid, points, value);
  ASSERT_EQ(mapping.Value.size(), 2u);
  EXPECT_EQ(mapping.Outside, 1);
  EXPECT_EQ(mapping.VoxelIndex[0], (std::array<int, 3>{ { 3, 1, 11 } }));
  EXPECT_EQ(mapping.VoxelIndex[1], (std::array<int, 3>{ { -1, -1, -1 } }));
  EXPECT_NEAR(mapping.Value[0], Linear({ 3.0, 1.0, 11.0 }), 1e-12);
  EXPECT_TRUE(std::isnan(mapping.Value[1]));
}

TEST(VolumeSampling, MappingStopsWhenProgressSaysSo)
{
  const VolumeGeometry grid = RotatedGrid();
  const std::vector<Eigen::Vector3d> points(10000, grid.PhysicalPoint({ 3.0, 1.0, 11.0 }));
  const foldremoval::VolumeMapping mapping = foldremoval::MapPointsToVolume(
    grid, points, [](long long) { return 0.0; }, [](double f) { return f < 0.3; });
  EXPECT_LT(mapping.Value.size(), points.size());
}

TEST(VolumeSampling, SliceIndexIsNearestAndClamped)
{
  const VolumeGeometry grid = RotatedGrid();
  EXPECT_EQ(foldremoval::SliceIndex(grid, grid.PhysicalPoint({ 3.0, 1.0, 11.4 }), 2), 11);
  EXPECT_EQ(foldremoval::SliceIndex(grid, grid.PhysicalPoint({ 3.0, 1.0, 40.0 }), 2), 12);
  EXPECT_EQ(foldremoval::SliceIndex(grid, grid.PhysicalPoint({ -9.0, 1.0, 11.0 }), 0), 2);
  EXPECT_EQ(foldremoval::SliceIndex(grid, grid.PhysicalPoint({ 3.0, 1.6, 11.0 }), 1), 2);
  EXPECT_THROW(foldremoval::SliceIndex(grid, grid.Origin, 3), std::invalid_argument);
}

TEST(VolumeSampling, BadGridsAreRefused)
{
  VolumeGeometry grid = RotatedGrid();
  grid.Extent[1] = grid.Extent[0] - 1;
  EXPECT_THROW(foldremoval::CheckVolumeGrid(grid), std::invalid_argument);
  grid = RotatedGrid();
  grid.Spacing[1] = 0.0;
  EXPECT_THROW(foldremoval::CheckVolumeGrid(grid), std::invalid_argument);
  grid = RotatedGrid();
  grid.Direction.col(2) = grid.Direction.col(0);
  EXPECT_THROW(foldremoval::CheckVolumeGrid(grid), std::invalid_argument);
  EXPECT_NO_THROW(foldremoval::CheckVolumeGrid(RotatedGrid()));
}
