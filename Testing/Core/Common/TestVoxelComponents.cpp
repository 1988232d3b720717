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
  EXPECT_FALSE(components.LabelBelow(
    grid.Values.data(), grid.Dims, 0.0, [&calls](double) { return ++calls < 3; }));
  EXPECT_EQ(components.NumberOfComponents(), 0);
  EXPECT_EQ(components.ComponentAt(0, 0, 0), -1);
  EXPECT_THROW(
    components.LabelBelow(grid.Values.data(), { { 0, 8, 8 } }, 0.0), std::invalid_argument);
  EXPECT_THROW(components.LabelBelow(static_cast<const float*>(nullptr), grid.Dims, 0.0),
    std::invalid_argument);
}

namespace
{
/// A 24 x 20 x 16 box: an elliptic cylinder of tissue (the body) along z, surrounded by air
/// (one ring that fills the box's corners and reaches all 12 edges), with a lumen tube of
/// radius 3 voxels along z through the body that crosses the two z faces and no edge.
Grid BodyWithLumen(bool lumen)
{
  Grid grid(24, 20, 16, 40.0f);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 24; ++i)
      {
        const double u = (i - 11.5) / 10.5, v = (j - 9.5) / 8.5;
        if (u * u + v * v > 1.0)
          grid.At(i, j, k) = -1000.0f; // outside the body
        const double dx = i - 11.5, dy = j - 9.5;
        if (lumen && dx * dx + dy * dy < 9.0)
          grid.At(i, j, k) = -1000.0f;
      }
  return grid;
}
} // namespace

TEST(VoxelComponents, SelectLumenSkipsOutsideAirOnEdgesAndTakesTubeAcrossTwoFaces)
{
  const Grid grid = BodyWithLumen(true);
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, -500.0));
  // The outside air is one component (it rings the body) and larger than the lumen.
  ASSERT_EQ(components.NumberOfComponents(), 2);
  const int outside = components.ComponentAt(0, 0, 0);
  const int tube = components.ComponentAt(11, 9, 0);
  ASSERT_EQ(outside, 0);
  ASSERT_EQ(tube, 1);
  EXPECT_EQ(components.Size(tube), 32 * 16);
  const std::array<int, 6> tubeExtent{ { 9, 14, 7, 12, 0, 15 } };
  EXPECT_EQ(components.Extent(tube), tubeExtent); // crosses both z faces, no other face
  const std::vector<bool> onEdges = components.ComponentsOnVolumeEdges();
  ASSERT_EQ(onEdges.size(), 2u);
  EXPECT_TRUE(onEdges[outside]);
  EXPECT_FALSE(onEdges[tube]);
  std::string whyNot = "untouched";
  EXPECT_EQ(SelectLumenComponent(components, std::nullopt, &whyNot), tube);
  EXPECT_EQ(whyNot, "untouched");

  // A seed picks its own component, the outside air too.
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 12, 10, 8 } } }), tube);
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 1, 1, 3 } } }), outside);
  // A seed on a tissue voxel next to the lumen wall: taken with Reach, refused without it.
  ASSERT_EQ(components.ComponentAt(12, 13, 8), -1);
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 12, 13, 8 } }, 1 }), tube);
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 12, 13, 8 } }, 0 }), -1);
}

TEST(VoxelComponents, SelectLumenExcludesAirOnOneEdgeAwayFromCorners)
{
  // Air in no corner: a big block on the edge (j = 0, k = 0) away from the corners, and a
  // smaller block inside one face only. The corner rule would take the big block.
  Grid grid(20, 20, 20, 40.0f);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 5; i < 15; ++i)
        grid.At(i, j, k) = -1000.0f; // 360 voxels, on the x edge (j = 0, k = 0)
  for (int k = 8; k < 12; ++k)
    for (int j = 8; j < 12; ++j)
      for (int i = 0; i < 5; ++i)
        grid.At(i, j, k) = -1000.0f; // 80 voxels, on the face i = 0 only
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, -500.0));
  ASSERT_EQ(components.NumberOfComponents(), 2);
  ASSERT_EQ(components.Size(0), 360);
  for (int corner = 0; corner < 8; ++corner)
  {
    EXPECT_EQ(
      components.ComponentAt((corner & 1) ? 19 : 0, (corner & 2) ? 19 : 0, (corner & 4) ? 19 : 0),
      -1);
  }
  EXPECT_EQ(components.ComponentsOnVolumeEdges(), std::vector<bool>({ true, false }));
  EXPECT_EQ(SelectLumenComponent(components, std::nullopt), 1);
}

TEST(VoxelComponents, SelectLumenEdgesOfASingleSlice)
{
  // One slice (nz = 1): every voxel is on the faces k = 0 and k = nz - 1, so a voxel is on an
  // edge when it also lies on another face: only air off the rim of the slice qualifies.
  Grid grid(8, 8, 1, 40.0f);
  grid.At(0, 3, 0) = -1000.0f; // on the rim
  grid.At(3, 3, 0) = -1000.0f; // inside
  grid.At(4, 3, 0) = -1000.0f;
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, -500.0));
  ASSERT_EQ(components.NumberOfComponents(), 2);
  EXPECT_EQ(components.ComponentsOnVolumeEdges(), std::vector<bool>({ false, true }));
  EXPECT_EQ(SelectLumenComponent(components, std::nullopt), components.ComponentAt(3, 3, 0));
}

TEST(VoxelComponents, SelectLumenErrorsNameTheProblem)
{
  // Only the outside air: no candidate.
  const Grid body = BodyWithLumen(false);
  VoxelComponents components;
  ASSERT_TRUE(components.LabelBelow(body.Values.data(), body.Dims, -500.0));
  ASSERT_EQ(components.NumberOfComponents(), 1);
  std::string whyNot;
  EXPECT_EQ(SelectLumenComponent(components, std::nullopt, &whyNot), -1);
  EXPECT_NE(whyNot.find("no lumen component"), std::string::npos) << whyNot;
  EXPECT_NE(whyNot.find("edge or corner"), std::string::npos) << whyNot;
  EXPECT_NE(whyNot.find("seed"), std::string::npos) << whyNot;   // the fix
  EXPECT_EQ(SelectLumenComponent(components, std::nullopt), -1); // whyNot may be null

  // The seed in tissue (between the lumen and the body's side), with and without a reach.
  const Grid grid = BodyWithLumen(true);
  ASSERT_TRUE(components.LabelBelow(grid.Values.data(), grid.Dims, -500.0));
  whyNot.clear();
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 18, 10, 8 } } }, &whyNot), -1);
  EXPECT_NE(whyNot.find("lies in tissue"), std::string::npos) << whyNot;
  EXPECT_NE(whyNot.find("(18, 10, 8)"), std::string::npos) << whyNot;
  whyNot.clear();
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 18, 10, 8 } }, 2 }, &whyNot), -1);
  EXPECT_NE(whyNot.find("lies in tissue"), std::string::npos) << whyNot;
  EXPECT_NE(whyNot.find("within 2 voxel"), std::string::npos) << whyNot;
  // The seed outside the volume.
  whyNot.clear();
  EXPECT_EQ(SelectLumenComponent(components, LumenSeed{ { { 24, 10, 8 } } }, &whyNot), -1);
  EXPECT_NE(whyNot.find("outside the volume"), std::string::npos) << whyNot;

  // No air at all.
  Grid tissue(6, 6, 6, 40.0f);
  ASSERT_TRUE(components.LabelBelow(tissue.Values.data(), tissue.Dims, -500.0));
  whyNot.clear();
  EXPECT_EQ(SelectLumenComponent(components, std::nullopt, &whyNot), -1);
  EXPECT_NE(whyNot.find("no air"), std::string::npos) << whyNot;
}

TEST(VoxelComponents, ThreadedScanGivesTheSameRuns)
{
  std::mt19937 random(11);
  Grid grid(31, 17, 13, 0.0f);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  for (auto& v : grid.Values)
    v = uniform(random);
  VoxelComponents one;
  ASSERT_TRUE(one.LabelBelow(grid.Values.data(), grid.Dims, 0.55));
  for (const int threads : { 2, 3, 7, 0, 1000 })
  {
    VoxelComponents many;
    many.SetNumberOfThreads(threads);
    ASSERT_TRUE(many.LabelBelow(grid.Values.data(), grid.Dims, 0.55));
    ASSERT_EQ(many.NumberOfRuns(), one.NumberOfRuns()) << threads << " threads";
    ASSERT_EQ(many.NumberOfComponents(), one.NumberOfComponents());
    for (int k = 0; k < 13; ++k)
      for (int j = 0; j < 17; ++j)
      {
        ASSERT_EQ(many.RowBegin(j, k), one.RowBegin(j, k));
        ASSERT_EQ(many.RowEnd(j, k), one.RowEnd(j, k));
      }
    for (std::int64_t r = 0; r < one.NumberOfRuns(); ++r)
    {
      ASSERT_EQ(many.Run(r).Begin, one.Run(r).Begin);
      ASSERT_EQ(many.Run(r).End, one.Run(r).End);
      ASSERT_EQ(many.ComponentOfRun(r), one.ComponentOfRun(r));
    }
  }
  // Abort from the progress callback with several threads: empty result.
  VoxelComponents aborted;
  aborted.SetNumberOfThreads(3);
  EXPECT_FALSE(
    aborted.LabelBelow(grid.Values.data(), grid.Dims, 0.55, [](double f) { return f < 0.2; }));
  EXPECT_EQ(aborted.NumberOfComponents(), 0);
  EXPECT_EQ(aborted.NumberOfRuns(), 0);
  EXPECT_EQ(aborted.RunAt(0, 0, 0), -1);
}
