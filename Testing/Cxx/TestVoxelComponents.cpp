#include "VoxelComponents.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

using namespace foldremoval;

namespace
{
struct Grid
{
  std::array<int, 3> Dims;
  std::vector<float> Values;
  Grid(int nx, int ny, int nz, float fill)
    : Dims{ { nx, ny, nz } }
    , Values(static_cast<std::size_t>(nx) * ny * nz, fill)
  {
  }
  float& At(int i, int j, int k)
  {
    return this->Values[(static_cast<std::size_t>(k) * this->Dims[1] + j) * this->Dims[0] + i];
  }
};

/// Reference labelling: breadth-first flood fill over face neighbours.
std::vector<int> FloodFillLabels(const Grid& grid, double threshold, int* count)
{
  const int nx = grid.Dims[0], ny = grid.Dims[1], nz = grid.Dims[2];
  std::vector<int> label(grid.Values.size(), -1);
  *count = 0;
  std::vector<std::size_t> queue;
  for (std::size_t seed = 0; seed < grid.Values.size(); ++seed)
  {
    if (!(grid.Values[seed] < threshold) || label[seed] >= 0)
    {
      continue;
    }
    label[seed] = *count;
    queue.assign(1, seed);
    while (!queue.empty())
    {
      const std::size_t v = queue.back();
      queue.pop_back();
      const int i = static_cast<int>(v % nx), j = static_cast<int>((v / nx) % ny),
                k = static_cast<int>(v / (static_cast<std::size_t>(nx) * ny));
      const int neighbours[6][3] = { { i - 1, j, k }, { i + 1, j, k }, { i, j - 1, k },
        { i, j + 1, k }, { i, j, k - 1 }, { i, j, k + 1 } };
      for (const auto& n : neighbours)
      {
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= nx || n[1] >= ny || n[2] >= nz)
        {
          continue;
        }
        const std::size_t w = (static_cast<std::size_t>(n[2]) * ny + n[1]) * nx + n[0];
        if (grid.Values[w] < threshold && label[w] < 0)
        {
          label[w] = *count;
          queue.push_back(w);
        }
      }
    }
    ++*count;
  }
  return label;
}
} // namespace

TEST(VoxelComponents, TwoBlobsRankedBySize)
{
  Grid grid(20, 12, 10, 40.0f);
  for (int k = 1; k < 4; ++k)
    for (int j = 1; j < 4; ++j)
      for (int i = 1; i < 4; ++i)
        grid.At(i, j, k) = -1000.0f; // 27 voxels, met first
  for (int k = 2; k < 8; ++k)
    for (int j = 5; j < 10; ++j)
      for (int i = 8; i < 18; ++i)
        grid.At(i, j, k) = -900.0f; // 300 voxels
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, -500.0));
  ASSERT_EQ(components.NumberOfComponents(), 2);
  EXPECT_EQ(components.Size(0), 300);
  EXPECT_EQ(components.Size(1), 27);
  EXPECT_EQ(components.NumberOfVoxelsBelow(), 327);
  EXPECT_EQ(components.ComponentAt(10, 6, 3), 0);
  EXPECT_EQ(components.ComponentAt(2, 2, 2), 1);
  EXPECT_EQ(components.ComponentAt(0, 0, 0), -1);
  EXPECT_EQ(components.ComponentAt(4, 2, 2), -1);
  EXPECT_EQ(components.ComponentAt(-1, 2, 2), -1);
  EXPECT_EQ(components.ComponentAt(20, 2, 2), -1);
  const std::array<int, 6> expected{ { 8, 17, 5, 9, 2, 7 } };
  EXPECT_EQ(components.Extent(0), expected);
}

TEST(VoxelComponents, FaceNeighboursOnlyAndJoinsAcrossRowsAndSlices)
{
  Grid grid(6, 6, 6, 1.0f);
  // A U: two columns along z joined at the bottom slice through a row along x.
  for (int k = 0; k < 6; ++k)
  {
    grid.At(1, 1, k) = 0.0f;
    grid.At(4, 1, k) = 0.0f;
  }
  for (int i = 1; i <= 4; ++i)
    grid.At(i, 1, 0) = 0.0f;
  // Two voxels touching only along an edge, and two only at a corner: separate components.
  grid.At(1, 4, 2) = 0.0f;
  grid.At(2, 5, 2) = 0.0f;
  grid.At(4, 4, 4) = 0.0f;
  grid.At(5, 5, 5) = 0.0f;
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, 0.5));
  ASSERT_EQ(components.NumberOfComponents(), 5);
  EXPECT_EQ(components.Size(0), 14);
  EXPECT_EQ(components.ComponentAt(1, 1, 5), components.ComponentAt(4, 1, 5));
  EXPECT_NE(components.ComponentAt(1, 4, 2), components.ComponentAt(2, 5, 2));
  EXPECT_NE(components.ComponentAt(4, 4, 4), components.ComponentAt(5, 5, 5));
}

TEST(VoxelComponents, MatchesFloodFillOnRandomVolumes)
{
  std::mt19937 random(7);
  for (const double density : { 0.2, 0.45, 0.6, 0.85 })
  {
    Grid grid(17, 13, 11, 0.0f);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (auto& v : grid.Values)
      v = uniform(random);
    int expectedCount = 0;
    const auto expected = FloodFillLabels(grid, density, &expectedCount);
    VoxelComponents components;
    ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, density));
    ASSERT_EQ(components.NumberOfComponents(), expectedCount) << "density " << density;
    // Same partition: a one-to-one map between the two labellings, and sizes that agree.
    std::map<int, int> toOurs, toTheirs;
    std::vector<std::int64_t> sizes(expectedCount, 0);
    for (int k = 0; k < 11; ++k)
      for (int j = 0; j < 13; ++j)
        for (int i = 0; i < 17; ++i)
        {
          const int theirs = expected[(static_cast<std::size_t>(k) * 13 + j) * 17 + i];
          const int ours = components.ComponentAt(i, j, k);
          ASSERT_EQ(theirs < 0, ours < 0);
          if (ours < 0)
            continue;
          ++sizes[ours];
          const auto a = toOurs.emplace(theirs, ours).first;
          const auto b = toTheirs.emplace(ours, theirs).first;
          ASSERT_EQ(a->second, ours);
          ASSERT_EQ(b->second, theirs);
        }
    for (int c = 0; c < expectedCount; ++c)
    {
      EXPECT_EQ(components.Size(c), sizes[c]);
      if (c > 0)
      {
        EXPECT_GE(components.Size(c - 1), components.Size(c));
      }
    }
  }
}

TEST(VoxelComponents, IntegerValuesAndNaN)
{
  std::vector<short> values{ -1000, -1000, -500, -499, 40, -1000 };
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(values.data(), { { 6, 1, 1 } }, -500.0));
  // -500 is not below -500: the runs are [0, 2) and [5, 6).
  ASSERT_EQ(components.NumberOfComponents(), 2);
  EXPECT_EQ(components.Size(0), 2);
  EXPECT_EQ(components.ComponentAt(2, 0, 0), -1);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> withNaN{ -1000.0f, nan, -1000.0f };
  ASSERT_TRUE(components.LabelBelow(withNaN.data(), { { 3, 1, 1 } }, -500.0));
  EXPECT_EQ(components.NumberOfComponents(), 2);
  EXPECT_EQ(components.ComponentAt(1, 0, 0), -1);
}

TEST(VoxelComponents, AbortAndBadInput)
{
  Grid grid(8, 8, 8, -1000.0f);
  VoxelComponents components;
  int calls = 0;
  EXPECT_FALSE(components.LabelBelow(grid.Values.data(), grid.Dims, 0.0, [&calls](double) {
    return ++calls < 3;
  }));
  EXPECT_EQ(components.NumberOfComponents(), 0);
  EXPECT_EQ(components.ComponentAt(0, 0, 0), -1);
  EXPECT_THROW(components.LabelBelow(grid.Values.data(), { { 0, 8, 8 } }, 0.0), std::invalid_argument);
  EXPECT_THROW(components.LabelBelow(static_cast<const float*>(nullptr), grid.Dims, 0.0),
    std::invalid_argument);
}
