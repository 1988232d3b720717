#include "ColonPhantom.h"
#include "TestHelpers.h"
#include "VoxelComponents.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{

constexpr double Pi = 3.14159265358979323846;

double Phi(double z)
{
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

ColonPhantomSpec NoiseFree(ColonPhantomSpec spec)
{
  spec.NoiseSigma = 0.0;
  return spec;
}

/// The lumen point at (s, phi) a distance `in` inside the wall (towards the centerline).
Eigen::Vector3d Inside(const ColonPhantom& p, double s, double phi, double in)
{
  const Eigen::Vector3d c = p.CenterlinePoint(s);
  const Eigen::Vector3d w = p.WallPoint(s, phi);
  return w + in * (c - w).normalized();
}

/// The angle phi at s whose wall direction is nearest to `direction`.
double AngleTowards(const ColonPhantom& p, double s, const Eigen::Vector3d& direction)
{
  const Frame f = p.FrameAt(s);
  return std::atan2(direction.dot(f.Binormal), direction.dot(f.Normal));
}

} // namespace

TEST(ColonPhantomRealistic, PresetHasFluidCollapseSmallBowelAndCatheter)
{
  const ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::Realistic);
  EXPECT_EQ(spec.Dimensions, (std::array<int, 3>{ { 80, 80, 120 } }));
  EXPECT_EQ(spec.Folds.size(), 4u);
  EXPECT_EQ(spec.Polyps.size(), 3u);
  ASSERT_TRUE(spec.Fluid.Enabled && spec.Collapse.Enabled && spec.SmallBowel.Enabled &&
    spec.Catheter.Enabled);
  EXPECT_EQ(spec.Fluid.HU, 700.0);
  EXPECT_EQ(spec.Fluid.Gravity, (std::array<double, 3>{ { 0.0, 1.0, 0.0 } }));
  const ColonPhantom phantom(spec);
  // The collapse lies between folds 3 and 4 and closes the lumen over a few mm.
  EXPECT_GT(spec.Collapse.ArcLength - 0.5 * spec.Collapse.Width,
    spec.Folds[2].ArcLength + 0.5 * spec.Folds[2].Width);
  EXPECT_LT(spec.Collapse.ArcLength + 0.5 * spec.Collapse.Width,
    spec.Folds[3].ArcLength - 0.5 * spec.Folds[3].Width);
  const std::array<double, 2> closed = phantom.CollapsedInterval();
  std::printf("Realistic: centerline %.1f mm, fluid level y = %.2f mm, collapse s = %.1f (width "
              "%.1f, closed %.2f to %.2f), catheter tip s = %.1f, small bowel radius %.1f\n",
    phantom.CenterlineLength(), spec.Fluid.Level, spec.Collapse.ArcLength, spec.Collapse.Width,
    closed[0], closed[1], spec.Catheter.TipArcLength, spec.SmallBowel.Radius);
  EXPECT_GT(closed[1] - closed[0], 3.0);
  for (double s = closed[0] + 0.01; s < closed[1]; s += 0.1)
  {
    for (int m = 0; m < 16; ++m)
    {
      EXPECT_LT(phantom.WallRadius(s, 2.0 * Pi * m / 16), 0.0);
    }
  }
  EXPECT_GT(phantom.WallRadius(closed[0] - 0.2, 0.0), 0.0);
  // The fluid: half a lumen radius deep at the lumen's lowest point, none at the ends.
  double deepest = 0.0;
  for (double s = 0.0; s <= phantom.CenterlineLength(); s += 0.5)
  {
    const double phi = AngleTowards(phantom, s, Eigen::Vector3d(0, 1, 0));
    deepest = std::max(deepest, phantom.WallPoint(s, phi).y() - spec.Fluid.Level);
  }
  EXPECT_NEAR(deepest, 0.5 * spec.LumenRadius, 0.05);
  EXPECT_FALSE(
    phantom.BelowFluidLevel(phantom.WallPoint(1.0, AngleTowards(phantom, 1.0, { 0, 1, 0 }))));
  // The benchmark-size variant validates too.
  const ColonPhantomSpec big = ColonPhantomPresetSpec(ColonPhantomPreset::RealisticBenchmark);
  EXPECT_EQ(big.Dimensions, (std::array<int, 3>{ { 512, 512, 400 } }));
  EXPECT_EQ(big.Folds.size(), 16u);
  EXPECT_TRUE(
    big.Fluid.Enabled && big.Collapse.Enabled && big.SmallBowel.Enabled && big.Catheter.Enabled);
  EXPECT_NO_THROW(ColonPhantom{ big });
}

TEST(ColonPhantomRealistic, HUAtKnownPoints)
{
  const ColonPhantomSpec spec = NoiseFree(ColonPhantomPresetSpec(ColonPhantomPreset::Realistic));
  const ColonPhantom p(spec);
  const double sigma = spec.BlurSigma;
  const double tissue = spec.TissueHU, air = spec.LumenAirHU, fluid = spec.Fluid.HU;
  const double sMid = 0.5 * p.CenterlineLength();
  const double down = AngleTowards(p, sMid, { 0, 1, 0 });
  const double up = AngleTowards(p, sMid, { 0, -1, 0 });
  // Deep in the fluid, in the air above it, and on the air-fluid level.
  const Eigen::Vector3d bottom = p.WallPoint(sMid, down);
  const Eigen::Vector3d inFluid = bottom - Eigen::Vector3d(0, 2.5, 0);
  ASSERT_TRUE(p.BelowFluidLevel(inFluid));
  EXPECT_NEAR(p.CleanHU(inFluid), fluid, 1.0);
  EXPECT_NEAR(p.CleanHU(Inside(p, sMid, up, 4.0)), air, 1.0);
  const Eigen::Vector3d level = p.CenterlinePoint(sMid) +
    (spec.Fluid.Level - p.CenterlinePoint(sMid).y()) * Eigen::Vector3d(0, 1, 0);
  EXPECT_NEAR(p.CleanHU(level), 0.5 * (air + fluid), 1.0);
  EXPECT_NEAR(p.CleanHU(level + Eigen::Vector3d(0, sigma, 0)), air + (fluid - air) * Phi(1.0), 1.0);
  // The wall: tissue/fluid and tissue/air mid values on the analytic wall.
  EXPECT_NEAR(p.CleanHU(bottom), 0.5 * (tissue + fluid), 1.0);
  EXPECT_NEAR(p.CleanHU(p.WallPoint(sMid, up)), 0.5 * (tissue + air), 1.0);
  // The collapse: tissue on the centerline where it is closed.
  const std::array<double, 2> closed = p.CollapsedInterval();
  EXPECT_NEAR(p.CleanHU(p.CenterlinePoint(0.5 * (closed[0] + closed[1]))), tissue, 2.0);
  // The small bowel: air at its axis, the mid value on its surface, tissue between it and
  // the colon.
  const Eigen::Vector3d a(
    spec.SmallBowel.Start[0], spec.SmallBowel.Start[1], spec.SmallBowel.Start[2]);
  const Eigen::Vector3d b(spec.SmallBowel.End[0], spec.SmallBowel.End[1], spec.SmallBowel.End[2]);
  const Eigen::Vector3d axis = 0.5 * (a + b);
  EXPECT_NEAR(p.CleanHU(axis), air, 1.0);
  EXPECT_NEAR(p.SmallBowelSignedDistance(axis), -spec.SmallBowel.Radius, 1e-9);
  const Eigen::Vector3d towardsColon = (p.CenterlinePoint(sMid) - axis).normalized();
  const Eigen::Vector3d bowelWall = axis + spec.SmallBowel.Radius * towardsColon;
  EXPECT_NEAR(p.CleanHU(bowelWall), 0.5 * (tissue + air), 2.0);
  const Eigen::Vector3d between = axis + (spec.SmallBowel.Radius + 2.0) * towardsColon;
  EXPECT_GT(p.Query(between).SignedDistance, 1.5); // in tissue, outside the colon
  EXPECT_NEAR(p.CleanHU(between), tissue, 10.0);
  // The catheter: air inside, plastic in its wall, lumen air around it.
  const ColonCatheter& c = spec.Catheter;
  const double s = 0.5 * c.TipArcLength;
  const Frame f = p.FrameAt(s);
  const Eigen::Vector3d centre = p.CenterlinePoint(s);
  EXPECT_NEAR(p.CleanHU(centre), air, 1.0);
  const double mid = 0.5 * (c.InnerRadius + c.OuterRadius),
               half = 0.5 * (c.OuterRadius - c.InnerRadius);
  EXPECT_NEAR(p.CleanHU(centre + mid * f.Normal), air + (c.HU - air) * Phi(half / sigma), 1.0);
  EXPECT_NEAR(p.CatheterSignedDistance(centre + mid * f.Binormal), -half, 1e-6);
  EXPECT_NEAR(p.CleanHU(centre + (c.OuterRadius + 2.5) * f.Normal), air, 2.0);
  // Beyond its tip the catheter is gone.
  EXPECT_NEAR(p.CleanHU(p.CenterlinePoint(c.TipArcLength + 4.0) + mid * f.Normal), air, 2.0);
}

TEST(ColonPhantomRealistic, GeneratedVolumeHasTwoColonSegmentsAndTheSmallBowel)
{
  const ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::Realistic);
  const ColonPhantom p(spec);
  std::vector<float> hu(p.NumberOfVoxels());
  ASSERT_TRUE(p.GenerateVolume(hu.data(), nullptr, nullptr));
  // A slab (through the small bowel) is the volume's, bit for bit.
  const std::size_t slice = std::size_t(spec.Dimensions[0]) * spec.Dimensions[1];
  std::vector<float> slab(30 * slice);
  ASSERT_TRUE(p.GenerateSlices(45, 30, slab.data(), nullptr, nullptr));
  EXPECT_TRUE(std::equal(slab.begin(), slab.end(), hu.begin() + 45 * slice));
  VoxelComponents air;
  ASSERT_TRUE(air.LabelBelow(hu.data(), spec.Dimensions, -500.0));
  const std::vector<bool> onEdges = air.ComponentsOnVolumeEdges();
  const auto componentAt = [&](const Eigen::Vector3d& x)
  {
    int ijk[3];
    for (int a = 0; a < 3; ++a)
    {
      ijk[a] = static_cast<int>(std::lround((x[a] - spec.Origin[a]) / spec.Spacing[a]));
    }
    return air.ComponentAt(ijk[0], ijk[1], ijk[2]);
  };
  const std::array<double, 2> closed = p.CollapsedInterval();
  const int proximal = componentAt(p.CenterlinePoint(closed[0] - 8.0));
  const int distal = componentAt(p.CenterlinePoint(closed[1] + 5.0));
  const Eigen::Vector3d a(
    spec.SmallBowel.Start[0], spec.SmallBowel.Start[1], spec.SmallBowel.Start[2]);
  const Eigen::Vector3d b(spec.SmallBowel.End[0], spec.SmallBowel.End[1], spec.SmallBowel.End[2]);
  const int bowel = componentAt(0.5 * (a + b));
  const int catheterInside = componentAt(p.CenterlinePoint(0.5 * spec.Catheter.TipArcLength));
  ASSERT_GE(proximal, 0);
  ASSERT_GE(distal, 0);
  ASSERT_GE(bowel, 0);
  EXPECT_NE(proximal, distal); // the collapse splits the lumen
  EXPECT_NE(bowel, proximal);
  EXPECT_NE(bowel, distal);
  EXPECT_EQ(catheterInside, proximal); // the catheter is open at its tip
  EXPECT_FALSE(onEdges[proximal] || onEdges[distal] || onEdges[bowel]);
  for (int c = 0; c < air.NumberOfComponents(); ++c) // the largest away from the edges
  {
    if (!onEdges[c] && c != proximal)
    {
      EXPECT_LT(air.Size(c), air.Size(proximal));
    }
  }
  // The small bowel's voxels against its analytic volume (capsule).
  const double r = spec.SmallBowel.Radius, length = (b - a).norm();
  const double volume = Pi * r * r * length + 4.0 / 3.0 * Pi * r * r * r;
  const double voxel = spec.Spacing[0] * spec.Spacing[1] * spec.Spacing[2];
  std::printf("Realistic air components: %d; proximal %lld, distal %lld, small bowel %lld voxels "
              "(analytic %.0f)\n",
    air.NumberOfComponents(), static_cast<long long>(air.Size(proximal)),
    static_cast<long long>(air.Size(distal)), static_cast<long long>(air.Size(bowel)),
    volume / voxel);
  EXPECT_NEAR(air.Size(bowel) * voxel / volume, 1.0, 0.03);
  // The fluid: voxels above +200 HU lie below the level (or in its blur).
  std::int64_t fluidVoxels = 0, misplaced = 0;
  for (int k = 0; k < spec.Dimensions[2]; ++k)
  {
    for (int j = 0; j < spec.Dimensions[1]; ++j)
    {
      for (int i = 0; i < spec.Dimensions[0]; ++i)
      {
        const std::size_t v =
          i + std::size_t(spec.Dimensions[0]) * (j + std::size_t(spec.Dimensions[1]) * k);
        if (hu[v] > 200.0f)
        {
          ++fluidVoxels;
          const double y = spec.Origin[1] + j * spec.Spacing[1];
          misplaced += y < spec.Fluid.Level - 3.0 * spec.BlurSigma ? 1 : 0;
        }
      }
    }
  }
  std::printf("Realistic: %lld voxels above 200 HU, %lld above the level\n",
    static_cast<long long>(fluidVoxels), static_cast<long long>(misplaced));
  EXPECT_GT(fluidVoxels, 1000);
  EXPECT_EQ(misplaced, 0);
}

TEST(ColonPhantomRealistic, InvalidRealismThrows)
{
  const ColonPhantomSpec good = ColonPhantomPresetSpec(ColonPhantomPreset::Realistic);
  ColonPhantomSpec spec = good;
  spec.Catheter.InnerRadius = spec.Catheter.OuterRadius;
  ExpectInvalidArgument([&] { ColonPhantom p(spec); }, "InnerRadius < OuterRadius");
  spec = good;
  spec.Catheter.OuterRadius = 8.0;
  ExpectInvalidArgument([&] { ColonPhantom p(spec); }, "within 2 mm of the wall");
  spec = good;
  spec.Collapse.ArcLength = spec.Folds[0].ArcLength;
  ExpectInvalidArgument([&] { ColonPhantom p(spec); }, "overlaps fold 1");
  spec = good;
  spec.Collapse.Width = 0.0;
  ExpectInvalidArgument([&] { ColonPhantom p(spec); }, "positive Width and Depth");
  spec = good;
  spec.SmallBowel.Radius = 12.0;
  ExpectInvalidArgument([&] { ColonPhantom p(spec); }, "small bowel");
  spec = good;
  spec.Fluid.Gravity = { { 0.0, 0.0, 0.0 } };
  ExpectInvalidArgument([&] { ColonPhantom p(spec); }, "nonzero Gravity");
  ColonPhantomSpec few;
  LayOutColonFeatures(few,
    []
    {
      ColonFeatureLayout l;
      l.NumberOfFolds = 1;
      return l;
    }());
  ExpectInvalidArgument([&] { AddRealisticFeatures(few); }, "at least 2 folds");
}
