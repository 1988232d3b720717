#include "RotationMinimizingFrame.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace foldremoval;

TEST(RotationMinimizingFrame, StraightLineKeepsInitialNormal)
{
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i)
  {
    pts.emplace_back(0.0, 0.0, 1.5 * i);
  }
  const auto frames = RotationMinimizingFrames(pts, Eigen::Vector3d(1, 0, 0.3));
  for (const auto& f : frames)
  {
    EXPECT_NEAR((f.Tangent - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((f.Normal - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((f.Binormal - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-12);
  }
}

TEST(RotationMinimizingFrame, PlanarCurveHasNoTwist)
{
  // For a planar curve the RMF normal stays in the plane's normal direction (or in-plane):
  // the binormal started along the plane normal stays there, i.e. no twist.
  std::vector<Eigen::Vector3d> pts;
  const int n = 400;
  for (int i = 0; i < n; ++i)
  {
    const double t = 3.0 * M_PI * i / (n - 1);
    pts.emplace_back(20.0 * std::cos(t), 20.0 * std::sin(t), 0.0);
  }
  const auto frames = RotationMinimizingFrames(pts, Eigen::Vector3d(0, 0, 1));
  for (const auto& f : frames)
  {
    EXPECT_NEAR(std::abs(f.Normal.z()), 1.0, 1e-9);
    EXPECT_NEAR(f.Tangent.dot(f.Normal), 0.0, 1e-12);
    EXPECT_NEAR(f.Binormal.norm(), 1.0, 1e-12);
  }
}

TEST(RotationMinimizingFrame, HelixTwistMatchesTorsionIntegral)
{
  // On a helix (radius a, pitch 2 pi b) the RMF rotates against the Frenet frame at the
  // torsion rate tau = b / (a^2 + b^2) per unit arc length: check the angle after one turn.
  const double a = 10.0, b = 4.0;
  const int n = 4000;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i)
  {
    const double t = 2.0 * M_PI * i / (n - 1);
    pts.emplace_back(a * std::cos(t), a * std::sin(t), b * t);
  }
  const Eigen::Vector3d frenetNormal0(-1, 0, 0);
  const auto frames = RotationMinimizingFrames(pts, frenetNormal0);
  const Eigen::Vector3d& t1 = frames.back().Tangent;
  const Eigen::Vector3d frenetNormal1(
    -1, 0, 0); // at t = 2 pi the Frenet normal points inwards again
  const Eigen::Vector3d frenetBinormal1 = t1.cross(frenetNormal1);
  const double angle =
    std::atan2(frames.back().Normal.dot(frenetBinormal1), frames.back().Normal.dot(frenetNormal1));
  const double arc = 2.0 * M_PI * std::sqrt(a * a + b * b);
  const double expected = arc * b / (a * a + b * b);
  EXPECT_NEAR(std::abs(angle), expected, 2e-3);
}

TEST(RotationMinimizingFrame, RejectsDegeneratePolyline)
{
  EXPECT_THROW(RotationMinimizingFrames({ Eigen::Vector3d(0, 0, 0) }, Eigen::Vector3d(1, 0, 0)),
    std::invalid_argument);
  EXPECT_THROW(PolylineTangents({ Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, 1, 1) }),
    std::invalid_argument);
}

TEST(RotationMinimizingFrame, ArcLength)
{
  const auto s = CumulativeArcLength({ { 0, 0, 0 }, { 3, 4, 0 }, { 3, 4, 2 } });
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[1], 5.0);
  EXPECT_DOUBLE_EQ(s[2], 7.0);
}
