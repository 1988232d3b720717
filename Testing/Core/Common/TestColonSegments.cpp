#include "ColonSegments.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace foldremoval;

namespace
{
/// A 1 mm grid of tissue (0 HU) with air (-1000 HU) painted into it.
struct Volume
{
  std::array<int, 3> Dims{ { 120, 80, 80 } };
  std::vector<float> Values;
  Volume()
    : Values(static_cast<std::size_t>(120) * 80 * 80, 0.0f)
  {
  }
  template <typename Inside>
  void Paint(Inside inside)
  {
    for (int k = 0; k < this->Dims[2]; ++k)
    {
      for (int j = 0; j < this->Dims[1]; ++j)
      {
        for (int i = 0; i < this->Dims[0]; ++i)
        {
          if (inside(i, j, k))
          {
            this->Values[(static_cast<std::size_t>(k) * this->Dims[1] + j) * this->Dims[0] + i] =
              -1000.0f;
          }
        }
      }
    }
  }
};

/// Air within `radius` of the segment from (i0, j, k) to (i1, j, k) (a capsule along x).
auto Capsule(double i0, double i1, double j, double k, double radius)
{
  return [=](int i, int jj, int kk)
  {
    const double t = std::clamp(static_cast<double>(i), i0, i1);
    return std::hypot(i - t, jj - j, kk - k) <= radius;
  };
}

/// The synthetic abdomen: two colon tubes along x (one crossing the face i = 0, one the face
/// i = 119, 10 mm apart), a thin long tube (small bowel), a small ball, a tiny blob, and air
/// along an edge of the box.
Volume Abdomen()
{
  Volume v;
  v.Paint([](int i, int j, int k) { return i <= 45 && std::hypot(j - 40, k - 40) <= 10.0; });
  v.Paint([](int i, int j, int k) { return i >= 56 && std::hypot(j - 40, k - 40) <= 10.0; });
  v.Paint(Capsule(20, 80, 12, 62, 4.0));                       // thin: small bowel
  v.Paint(Capsule(90, 90, 62, 18, 8.5));                       // a ball 17 mm across: short
  v.Paint(Capsule(18, 26, 65, 65, 2.0));                       // a blob of 0.17 ml: small
  v.Paint([](int, int j, int k) { return j <= 2 && k <= 2; }); // outside air, along an edge
  return v;
}

VoxelComponents Label(const Volume& v)
{
  VoxelComponents components;
  EXPECT_TRUE(components.LabelBelow(v.Values.data(), v.Dims, -500.0));
  return components;
}

/// The component holding voxel (i, j, k) in the classification.
const AirComponentShape& At(const VoxelComponents& components,
  const ColonSegmentClassification& classification, int i, int j, int k)
{
  const int c = components.ComponentAt(i, j, k);
  EXPECT_GE(c, 0);
  return classification.Components.at(c);
}
} // namespace

TEST(ColonSegments, KeepsTheTwoColonTubesAndNamesWhyEachOtherComponentIsExcluded)
{
  const Volume v = Abdomen();
  const VoxelComponents components = Label(v);
  ASSERT_EQ(components.NumberOfComponents(), 6);
  ColonSegmentRules rules;
  rules.Up = { { 1.0, 0.0, 0.0 } }; // the "rectum" is at i = 0
  const ColonSegmentClassification c =
    ClassifyColonSegments(components, { { 1.0, 1.0, 1.0 } }, { { 0.0, 0.0, 0.0 } }, rules);
  ASSERT_EQ(c.Segments.size(), 2u);

  const AirComponentShape& first = At(components, c, 10, 40, 40);
  const AirComponentShape& second = At(components, c, 100, 40, 40);
  EXPECT_EQ(first.Segment, 0);
  EXPECT_EQ(second.Segment, 1);
  EXPECT_TRUE(first.Exclusion.empty());
  EXPECT_NEAR(first.Length, 45.0, 3.0);
  EXPECT_NEAR(second.Length, 63.0, 3.0);
  EXPECT_NEAR(first.Radius, 10.0, 1.0);
  EXPECT_NEAR(first.Volume, first.Voxels * 1e-3, 1e-12);
  EXPECT_EQ(c.Segments[0].Component, first.Component);
  // Entry at the low end along Up, exit at the collapse; the gap is the 10 voxels of tissue
  // plus the ends' distance from the blocks' centroids.
  EXPECT_LT(c.Segments[0].Entry[0], 3.0);
  EXPECT_NEAR(c.Segments[0].Exit[0], 44.5, 1.5);
  EXPECT_NEAR(c.Segments[1].Entry[0], 56.5, 1.5);
  EXPECT_GT(c.Segments[1].Exit[0], 116.0);
  EXPECT_NEAR(c.Segments[1].GapBefore, 12.0, 3.0);
  EXPECT_EQ(c.Segments[0].GapBefore, 0.0);

  const AirComponentShape& thin = At(components, c, 50, 12, 62);
  EXPECT_NE(thin.Exclusion.find("too thin"), std::string::npos) << thin.Exclusion;
  EXPECT_NEAR(thin.Length, 68.0, 3.0);
  const AirComponentShape& ball = At(components, c, 90, 62, 18);
  EXPECT_NE(ball.Exclusion.find("too short"), std::string::npos) << ball.Exclusion;
  const AirComponentShape& blob = At(components, c, 22, 65, 65);
  EXPECT_NE(blob.Exclusion.find("too small"), std::string::npos) << blob.Exclusion;
  EXPECT_FALSE(blob.Measured);
  const AirComponentShape& outside = At(components, c, 60, 0, 0);
  EXPECT_TRUE(outside.OnVolumeEdge);
  EXPECT_NE(outside.Exclusion.find("edge"), std::string::npos) << outside.Exclusion;
  for (const AirComponentShape& s : c.Components)
  {
    EXPECT_EQ(s.Exclusion.empty(), s.Segment >= 0);
    EXPECT_EQ(c.SegmentOfComponent(s.Component), s.Segment);
  }
}

TEST(ColonSegments, OrderFollowsUpAndTheChainOfNearestEnds)
{
  const Volume v = Abdomen();
  const VoxelComponents components = Label(v);
  ColonSegmentRules rules;
  rules.Up = { { -1.0, 0.0, 0.0 } }; // now the lowest end is at i = 119
  const ColonSegmentClassification c =
    ClassifyColonSegments(components, { { 1.0, 1.0, 1.0 } }, { { 5.0, 0.0, 0.0 } }, rules);
  ASSERT_EQ(c.Segments.size(), 2u);
  EXPECT_EQ(At(components, c, 100, 40, 40).Segment, 0);
  EXPECT_EQ(At(components, c, 10, 40, 40).Segment, 1);
  // The origin shifts the ends; the entry of the second is at its collapse end.
  EXPECT_GT(c.Segments[0].Entry[0], 121.0);
  EXPECT_NEAR(c.Segments[1].Entry[0], 5.0 + 44.5, 1.5);
}

TEST(ColonSegments, RulesAreThresholdsTheCallerCanMove)
{
  const Volume v = Abdomen();
  const VoxelComponents components = Label(v);
  ColonSegmentRules rules;
  rules.MinimumRadius = 3.0; // the thin tube becomes a segment
  ColonSegmentClassification c =
    ClassifyColonSegments(components, { { 1.0, 1.0, 1.0 } }, { { 0.0, 0.0, 0.0 } }, rules);
  EXPECT_EQ(c.Segments.size(), 3u);
  rules = ColonSegmentRules();
  rules.MaximumRadius = 9.0; // the colon tubes (radius 10) become too wide
  c = ClassifyColonSegments(components, { { 1.0, 1.0, 1.0 } }, { { 0.0, 0.0, 0.0 } }, rules);
  EXPECT_TRUE(c.Segments.empty());
  EXPECT_NE(At(components, c, 10, 40, 40).Exclusion.find("too wide"), std::string::npos);
  rules = ColonSegmentRules();
  rules.MinimumLength = 50.0; // the shorter tube (45 mm) goes
  c = ClassifyColonSegments(components, { { 1.0, 1.0, 1.0 } }, { { 0.0, 0.0, 0.0 } }, rules);
  ASSERT_EQ(c.Segments.size(), 1u);
  EXPECT_EQ(c.Segments[0].Component, components.ComponentAt(100, 40, 40));
  // Spacing scales the volume: 0.5 mm voxels make every component 8 times smaller.
  rules = ColonSegmentRules();
  c = ClassifyColonSegments(components, { { 0.5, 0.5, 0.5 } }, { { 0.0, 0.0, 0.0 } }, rules);
  EXPECT_NEAR(At(components, c, 10, 40, 40).Volume,
    components.Size(components.ComponentAt(10, 40, 40)) * 0.125e-3, 1e-12);
  EXPECT_TRUE(c.Segments.empty()); // radius 5 mm: too thin
}

TEST(ColonSegments, NoSegmentMessageListsEveryComponentWithItsRuleAndTheFixes)
{
  const Volume v = Abdomen();
  const VoxelComponents components = Label(v);
  ColonSegmentRules rules;
  rules.MinimumVolume = 100.0;
  const ColonSegmentClassification c =
    ClassifyColonSegments(components, { { 1.0, 1.0, 1.0 } }, { { 0.0, 0.0, 0.0 } }, rules);
  ASSERT_TRUE(c.Segments.empty());
  const std::string message = NoColonSegmentMessage(c, rules);
  for (int k = 0; k < 6; ++k)
  {
    EXPECT_NE(message.find("#" + std::to_string(k) + ":"), std::string::npos) << message;
  }
  EXPECT_NE(message.find("too small"), std::string::npos) << message;
  EXPECT_NE(message.find("edge of the volume's box"), std::string::npos) << message;
  EXPECT_NE(message.find("seed point"), std::string::npos) << message;
  EXPECT_NE(message.find(" ml, voxels i 0..45 j 30..50 k 30..50"), std::string::npos) << message;
  // A long list is cut, the rest summed up.
  const std::string two = DescribeAirComponents(c, 2);
  EXPECT_NE(two.find("and 4 smaller component(s)"), std::string::npos) << two;
}

TEST(ColonSegments, RejectsBadRules)
{
  const Volume v = Abdomen();
  const VoxelComponents components = Label(v);
  const std::array<double, 3> one{ { 1.0, 1.0, 1.0 } }, zero{ { 0.0, 0.0, 0.0 } };
  ColonSegmentRules rules;
  rules.MinimumVolume = -1.0;
  EXPECT_THROW(ClassifyColonSegments(components, one, zero, rules), std::invalid_argument);
  rules = ColonSegmentRules();
  rules.MaximumRadius = 1.0;
  EXPECT_THROW(ClassifyColonSegments(components, one, zero, rules), std::invalid_argument);
  rules = ColonSegmentRules();
  rules.Up = { { 0.0, 0.0, 0.0 } };
  EXPECT_THROW(ClassifyColonSegments(components, one, zero, rules), std::invalid_argument);
}
