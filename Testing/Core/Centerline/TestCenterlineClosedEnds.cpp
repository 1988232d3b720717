#include "CenterlineClosedEnds.h"
#include "CenterlineSampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace foldremoval;

namespace
{

constexpr double Pi = 3.14159265358979323846;

/// A bent tube closed by a dome: its axis runs 20 mm along +x from the origin, then turns by
/// 90 degrees on a circle of BendRadius about (20, BendRadius, 0) and ends at (20 +
/// BendRadius, BendRadius, 0) heading +y; the lumen is everything within LumenRadius of the
/// axis (a hemisphere past its end). Voxelized CT-like: -1000 HU inside, +40 HU outside, a
/// 0.7 mm soft edge, Gaussian noise.
struct BentClosedTube
{
  static constexpr double BendRadius = 25.0;
  static constexpr double LumenRadius = 10.0;
  VolumeGrid Grid;
  std::vector<float> Values;

  /// Points of the axis every `step` mm, then the end tangent's straight line on to the
  /// dome's apex (where the lumen's cross-sections are centred beyond the axis).
  static std::vector<Eigen::Vector3d> Axis(double step)
  {
    std::vector<Eigen::Vector3d> axis;
    for (double s = 0.0; s <= 20.0 + 0.5 * Pi * BendRadius + LumenRadius; s += step)
    {
      axis.push_back(AxisPoint(s));
    }
    return axis;
  }
  static Eigen::Vector3d AxisPoint(double s)
  {
    if (s <= 20.0)
    {
      return Eigen::Vector3d(s, 0.0, 0.0);
    }
    const double arc = 0.5 * Pi * BendRadius;
    const double a = std::min(s - 20.0, arc) / BendRadius;
    const Eigen::Vector3d p(20.0 + BendRadius * std::sin(a), BendRadius * (1.0 - std::cos(a)), 0.0);
    return p + std::max(0.0, s - 20.0 - arc) * Eigen::Vector3d::UnitY();
  }
  /// Distance from p to the (finite) axis.
  static double ToAxis(const Eigen::Vector3d& p)
  {
    const double t = std::clamp(p.x(), 0.0, 20.0);
    double d = (p - Eigen::Vector3d(t, 0.0, 0.0)).norm();
    const Eigen::Vector2d c(20.0, BendRadius);
    const Eigen::Vector2d q(p.x(), p.y());
    const double angle = std::atan2(q.y() - c.y(), q.x() - c.x()); // -pi/2 .. 0 on the arc
    if (angle >= -0.5 * Pi && angle <= 0.0)
    {
      d = std::min(d, std::hypot((q - c).norm() - BendRadius, p.z()));
    }
    d = std::min(d, (p - Eigen::Vector3d(20.0 + BendRadius, BendRadius, 0.0)).norm());
    return d;
  }

  BentClosedTube(double spacing, double noise, unsigned seed)
  {
    // The box starts at x = 0.3 mm: the tube's start crosses that face (an open end).
    this->Grid.Spacing = { { spacing, spacing, spacing } };
    this->Grid.Origin = { { 0.3, -14.0, -14.0 } };
    for (int a = 0; a < 3; ++a)
    {
      const double extent = a == 0 ? 20.0 + BendRadius + 14.0 - 0.3
        : a == 1                   ? 14.0 + BendRadius + LumenRadius + 4.0 + 14.0
                                   : 28.0;
      this->Grid.Dimensions[a] = static_cast<int>(extent / spacing) + 1;
    }
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise);
    const auto& d = this->Grid.Dimensions;
    this->Values.resize(static_cast<std::size_t>(d[0]) * d[1] * d[2]);
    std::size_t i = 0;
    for (int k = 0; k < d[2]; ++k)
    {
      for (int j = 0; j < d[1]; ++j)
      {
        for (int x = 0; x < d[0]; ++x, ++i)
        {
          const Eigen::Vector3d p(this->Grid.Origin[0] + x * spacing,
            this->Grid.Origin[1] + j * spacing, this->Grid.Origin[2] + k * spacing);
          const double edge = std::tanh((ToAxis(p) - LumenRadius) / 0.7);
          this->Values[i] = static_cast<float>(-480.0 + 520.0 * edge + gauss(rng));
        }
      }
    }
  }

  /// Trilinear value at a world point, +inf outside the box of voxel centres.
  double operator()(const Eigen::Vector3d& p) const
  {
    double value;
    return centerline::ScalarSampler<float>(this->Grid, this->Values.data()).Sample(p, value)
      ? value
      : std::numeric_limits<double>::infinity();
  }
};

/// A line on the axis from x = 0.4 mm (a voxel from the box's face) into the bend, stopping
/// 20 degrees into it (where the Core would stop a closed end, 2.5 radii before the cap).
CenterlineResult LineIntoTheBend()
{
  CenterlineResult line;
  const double stop = 20.0 + 20.0 * Pi / 180.0 * BentClosedTube::BendRadius;
  for (double s = 0.4; s <= stop; s += 1.0)
  {
    line.Points.push_back(BentClosedTube::AxisPoint(s));
    line.Radius.push_back(BentClosedTube::LumenRadius);
  }
  line.ArcLength = CumulativeArcLength(line.Points);
  line.Frames = RotationMinimizingFrames(line.Points, Eigen::Vector3d::UnitZ());
  return line;
}

double DistanceToPolyline(const std::vector<Eigen::Vector3d>& line, const Eigen::Vector3d& p)
{
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
  {
    const Eigen::Vector3d ab = line[i + 1] - line[i];
    const double t = std::clamp((p - line[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (line[i] + t * ab - p).norm());
  }
  return best;
}

} // namespace

TEST(CenterlineClosedEnds, ContinuationFollowsABentTubeToItsCap)
{
  const BentClosedTube tube(0.8, 25.0, 7u);
  CenterlineResult line = LineIntoTheBend();
  const std::size_t before = line.Points.size();
  const double lengthBefore = line.ArcLength.back();
  ClosedEndOptions options;
  const int added = ExtendClosedEnds(line, tube.Grid, tube, options, Eigen::Vector3d::UnitZ());
  ASSERT_EQ(line.Points.size(), before + added);
  ASSERT_EQ(line.Radius.size(), line.Points.size());
  ASSERT_EQ(line.ArcLength.size(), line.Points.size());
  ASSERT_EQ(line.Frames.size(), line.Points.size());
  // The start lies a voxel from the box's face (an open end): nothing added there.
  EXPECT_NEAR(line.Points.front().x(), 0.4, 1e-12);
  // The far end: the 70 degrees of bend left (30.5 mm) and into the dome (10 mm), a step
  // short of the wall.
  const double remaining = (90.0 - 20.0) * Pi / 180.0 * BentClosedTube::BendRadius;
  EXPECT_GT(line.ArcLength.back() - lengthBefore, remaining + 0.5 * BentClosedTube::LumenRadius);
  const std::vector<Eigen::Vector3d> axis = BentClosedTube::Axis(0.05);
  double worstInBend = 0.0, worst = 0.0;
  for (std::size_t i = before; i < line.Points.size(); ++i)
  {
    const double off = DistanceToPolyline(axis, line.Points[i]);
    worst = std::max(worst, off);
    if (line.Points[i].y() < BentClosedTube::BendRadius)
    {
      // Through the bend, before the dome: on the axis, and the Radius is the lumen's.
      worstInBend = std::max(worstInBend, off);
      EXPECT_NEAR(line.Radius[i], BentClosedTube::LumenRadius, 0.6) << "point " << i;
    }
  }
  EXPECT_LT(worstInBend, 0.3);
  // Into the dome, where the axis' curvature stops at once, a little more.
  EXPECT_LT(worst, 0.8);
  // The straight continuation (the rule before) leaves the axis by far more and stops at the
  // bend's outer wall.
  CenterlineResult straight = LineIntoTheBend();
  options.FollowLumen = false;
  ExtendClosedEnds(straight, tube.Grid, tube, options, Eigen::Vector3d::UnitZ());
  double straightWorst = 0.0;
  for (std::size_t i = before; i < straight.Points.size(); ++i)
  {
    straightWorst = std::max(straightWorst, DistanceToPolyline(axis, straight.Points[i]));
  }
  EXPECT_GT(straightWorst, 3.0);
  EXPECT_LT(straight.ArcLength.back(), line.ArcLength.back() - 10.0);
}

TEST(CenterlineClosedEnds, OpenEndsAndShortLinesAreLeftAlone)
{
  const BentClosedTube tube(1.0, 0.0, 1u);
  // A line that ends on the box's faces at both ends: x = 0.4 and the far box face.
  CenterlineResult line;
  for (double x = 0.4; x <= 1.5; x += 0.5)
  {
    line.Points.emplace_back(x, 0.0, 0.0);
    line.Radius.push_back(10.0);
  }
  line.ArcLength = CumulativeArcLength(line.Points);
  const ClosedEndOptions options;
  // Its end at x = 1.4 lies 1.1 voxels in: it is closed and is continued.
  CenterlineResult closed = line;
  EXPECT_GT(ExtendClosedEnds(closed, tube.Grid, tube, options, Eigen::Vector3d::Zero()), 0);
  EXPECT_NEAR(closed.Points.front().x(), 0.4, 1e-12);
  // Two points: nothing to take a tangent from.
  CenterlineResult two;
  two.Points = { Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(6, 0, 0) };
  two.Radius = { 10.0, 10.0 };
  EXPECT_EQ(ExtendClosedEnds(two, tube.Grid, tube, options, Eigen::Vector3d::Zero()), 0);
  EXPECT_EQ(two.Points.size(), 2u);
}
