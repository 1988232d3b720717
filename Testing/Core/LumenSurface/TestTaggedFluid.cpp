#include "TaggedFluid.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{

/// A 40^3 block of tissue (40 HU) with a lumen box [5, 35)^3: air above y = 20, a one-voxel
/// layer of tissue-like values at y = 20 (the blurred level), fluid (700 HU) below; and a
/// bright blob (bone) in the tissue, 5 voxels away from the lumen.
struct Block
{
  std::array<int, 3> Dims{ { 40, 40, 40 } };
  std::vector<float> Values;
  std::vector<std::uint8_t> Mask;

  Block()
    : Values(40 * 40 * 40, 40.0f)
    , Mask(Values.size(), OtherVoxel)
  {
    for (int k = 0; k < 40; ++k)
    {
      for (int j = 0; j < 40; ++j)
      {
        for (int i = 0; i < 40; ++i)
        {
          const std::size_t v = Index(i, j, k);
          const bool lumen = i >= 5 && i < 35 && j >= 5 && j < 35 && k >= 5 && k < 35;
          if (lumen)
          {
            Values[v] = j < 20 ? -1000.0f : (j == 20 ? 60.0f : 700.0f);
            Mask[v] = j < 20 ? LumenAirVoxel : OtherVoxel;
          }
          else if (i < 2 && j < 2 && k < 2)
          {
            Values[v] = 900.0f;
          }
        }
      }
    }
  }

  static std::size_t Index(int i, int j, int k) { return i + 40 * (j + std::size_t(40) * k); }
};

} // namespace

TEST(TaggedFluid, RemapPutsTheTissueFluidMidValueOnTheIsovalue)
{
  EXPECT_DOUBLE_EQ(RemapFluidValue(40.0, 40.0, 700.0, -500.0), 40.0);
  EXPECT_DOUBLE_EQ(RemapFluidValue(370.0, 40.0, 700.0, -500.0), -500.0);
  EXPECT_DOUBLE_EQ(RemapFluidValue(700.0, 40.0, 700.0, -500.0), -1040.0);
  EXPECT_DOUBLE_EQ(RemapFluidValue(-300.0, 40.0, 700.0, -500.0), -300.0); // tissue/air unchanged
  EXPECT_GT(RemapFluidValue(200.0, 40.0, 700.0, -500.0), -500.0);         // below the mid: tissue
}

TEST(TaggedFluid, MarksTheConnectedFluidAndTheLevelBand)
{
  Block b;
  const TaggedFluidSummary s = MarkTaggedFluid(b.Values.data(), b.Dims, -500.0, 200.0, b.Mask);
  EXPECT_EQ(s.FluidVoxels, 30 * 14 * 30); // y = 21 .. 34
  EXPECT_EQ(s.BandVoxels, 30 * 30);       // the layer y = 20
  EXPECT_NEAR(s.TissueHU, 40.0, 1.0);
  EXPECT_NEAR(s.FluidHU, 700.0, 1.0);
  EXPECT_EQ(b.Mask[Block::Index(20, 25, 20)], LumenFluidVoxel);
  EXPECT_EQ(b.Mask[Block::Index(20, 20, 20)], LevelBandVoxel);
  EXPECT_EQ(b.Mask[Block::Index(0, 0, 0)], OtherVoxel);   // the bone is not connected
  EXPECT_EQ(b.Mask[Block::Index(2, 25, 20)], OtherVoxel); // the wall beside the fluid
  EXPECT_EQ((s.Extent), (std::array<int, 6>{ { 5, 34, 20, 34, 5, 34 } }));
}

TEST(TaggedFluid, ThickTissueBetweenAirAndFluidIsNoBand)
{
  Block b;
  // Five voxels of tissue between the air and the fluid: a wall, not a level.
  for (int k = 5; k < 35; ++k)
  {
    for (int j = 20; j < 25; ++j)
    {
      for (int i = 5; i < 35; ++i)
      {
        b.Values[Block::Index(i, j, k)] = 40.0f;
      }
    }
  }
  const TaggedFluidSummary s = MarkTaggedFluid(b.Values.data(), b.Dims, -500.0, 200.0, b.Mask);
  EXPECT_EQ(s.FluidVoxels, 0); // beyond the 3-voxel reach of the air
  EXPECT_EQ(s.BandVoxels, 0);
}

TEST(TaggedFluid, FillsTheIslandsButNotTheBody)
{
  const std::array<int, 3> dims{ { 20, 20, 20 } };
  std::vector<float> field(8000, 40.0f);
  for (int k = 3; k < 17; ++k)
  {
    for (int j = 3; j < 17; ++j)
    {
      for (int i = 3; i < 17; ++i)
      {
        const bool island = i >= 8 && i < 11 && j >= 8 && j < 11 && k >= 8 && k < 10;
        field[i + 20 * (j + 20 * k)] = island ? 60.0f : -1000.0f;
      }
    }
  }
  EXPECT_EQ(FillLumenIslands(field.data(), dims, -500.0, -1000.0f), 18);
  EXPECT_EQ(field[9 + 20 * (9 + 20 * 9)], -1000.0f);
  EXPECT_EQ(field[0], 40.0f);
  EXPECT_EQ(FillLumenIslands(field.data(), dims, -500.0, -1000.0f), 0);
}

TEST(TaggedFluid, BadThresholdThrows)
{
  Block b;
  ExpectInvalidArgument([&] { MarkTaggedFluid(b.Values.data(), b.Dims, -500.0, -600.0, b.Mask); },
    "above the isovalue");
  std::vector<std::uint8_t> small(10);
  ExpectInvalidArgument(
    [&] { MarkTaggedFluid(b.Values.data(), b.Dims, -500.0, 200.0, small); }, "one entry per voxel");
}

TEST(TaggedFluid, FluidAsAirGivesOneLumenBelowTheIsovalue)
{
  // The connected fluid and the level's band become air; the wall and the unconnected bone stay.
  Block b;
  const TaggedFluidSummary s = TaggedFluidAsAir(b.Values, b.Dims, -500.0, 200.0, -1000.0f, true);
  EXPECT_EQ(s.FluidVoxels, 30 * 14 * 30);
  for (int j = 5; j < 35; ++j)
  {
    EXPECT_EQ(b.Values[Block::Index(20, j, 20)], -1000.0f) << "lumen voxel at y = " << j;
  }
  EXPECT_EQ(b.Values[Block::Index(2, 25, 20)], 40.0f); // the wall beside the fluid
  EXPECT_EQ(b.Values[Block::Index(0, 0, 0)], 900.0f);  // bone, not connected to air
  EXPECT_THROW(
    TaggedFluidAsAir(b.Values, b.Dims, -500.0, -600.0, -1000.0f, true), std::invalid_argument);
}
