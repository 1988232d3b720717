#include "FlattenClosedEnds.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace foldremoval;

namespace
{

constexpr double Pi = 3.14159265358979323846;

/// A tube along z, open at z = 0 (a rim), of radius 10 mm up to z = 40 mm, narrowing (a
/// cosine ramp) into a collapse that closes it at z = 50 mm (one apex point); half the
/// radius at z = 45 mm. Rings every 0.5 mm of 48 points; cells as VTK-style offsets.
struct NarrowingTube
{
  PointMatrix Points;
  std::vector<std::int64_t> Offsets{ 0 }, Connectivity;

  static double Radius(double z)
  {
    return z <= 40.0 ? 10.0 : 5.0 * (1.0 + std::cos(Pi * (z - 40.0) / 10.0));
  }

  explicit NarrowingTube(bool closed)
  {
    const int around = 48, rings = closed ? 100 : 81; // z = 0 .. 49.5 (closed) or 0 .. 40
    std::vector<Eigen::Vector3d> points;
    for (int r = 0; r < rings; ++r)
    {
      const double z = 0.5 * r;
      for (int a = 0; a < around; ++a)
      {
        const double angle = 2.0 * Pi * a / around;
        points.emplace_back(Radius(z) * std::cos(angle), Radius(z) * std::sin(angle), z);
      }
    }
    const auto add = [this](std::initializer_list<std::int64_t> ids)
    {
      this->Connectivity.insert(this->Connectivity.end(), ids);
      this->Offsets.push_back(static_cast<std::int64_t>(this->Connectivity.size()));
    };
    for (int r = 0; r + 1 < rings; ++r)
    {
      for (int a = 0; a < around; ++a)
      {
        const std::int64_t p = r * around + a, q = r * around + (a + 1) % around;
        add({ p, q, q + around });
        add({ p, q + around, p + around });
      }
    }
    if (closed)
    {
      points.emplace_back(0.0, 0.0, 50.0);
      const std::int64_t apex = static_cast<std::int64_t>(points.size()) - 1;
      const std::int64_t last = (rings - 1) * around;
      for (int a = 0; a < around; ++a)
      {
        add({ last + a, last + (a + 1) % around, apex });
      }
    }
    this->Points.resize(static_cast<Eigen::Index>(points.size()), 3);
    for (std::size_t i = 0; i < points.size(); ++i)
    {
      this->Points.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
    }
  }
};

std::vector<Eigen::Vector3d> AxisLine(double from, double to)
{
  std::vector<Eigen::Vector3d> line;
  for (double z = from; z <= to + 1e-9; z += 1.0)
  {
    line.emplace_back(0.0, 0.0, z);
  }
  return line;
}

} // namespace

TEST(FlattenClosedEnds, RadiusAcrossIsTheLumensNotTheCapsDistance)
{
  const NarrowingTube tube(true);
  EXPECT_NEAR(
    LumenRadiusAcross(tube.Points, Eigen::Vector3d(0, 0, 20), Eigen::Vector3d::UnitZ(), 0.3), 10.0,
    1e-9);
  EXPECT_NEAR(
    LumenRadiusAcross(tube.Points, Eigen::Vector3d(0, 0, 45), Eigen::Vector3d::UnitZ(), 0.3), 5.0,
    0.1);
  EXPECT_EQ(
    LumenRadiusAcross(tube.Points, Eigen::Vector3d(0, 0, 80), Eigen::Vector3d::UnitZ(), 0.3), 0.0);
}

TEST(FlattenClosedEnds, ANarrowingTubeIsOpenedWhereItsRadiusIsAFractionOfTheTypicalOne)
{
  const NarrowingTube tube(true);
  // Half the typical radius: z = 45 mm; the default tenth: z = 47.95 mm. A line that runs
  // into the narrowing past that (to z = 49 mm, radius 0.24 mm), as a line continued into the
  // cap does, and one that stops short of the narrowing (z = 36 mm), as the one-component
  // rule's does.
  struct Case
  {
    double Fraction, Where;
  };
  for (const Case& c : { Case{ 0.5, 45.0 }, Case{ DefaultClosedEndFraction, 47.95 } })
  {
    for (const double lineEnd : { 49.0, 36.0 })
    {
      const std::vector<ClosedEndPlane> planes = FindClosedEndPlanes(
        tube.Points, tube.Offsets, tube.Connectivity, AxisLine(0.0, lineEnd), c.Fraction);
      ASSERT_EQ(planes.size(), 1u) << "only the closed end (z = 50), not the rim at z = 0";
      const ClosedEndPlane& plane = planes[0];
      EXPECT_TRUE(plane.AtLineEnd);
      EXPECT_NEAR(plane.Typical, 10.0, 0.05);
      EXPECT_NEAR(plane.Normal.z(), 1.0, 1e-9);
      // Within a line step (1 mm) before that, where the lumen is still that wide.
      EXPECT_LE(plane.Origin.z(), c.Where) << "line to z = " << lineEnd;
      EXPECT_GT(plane.Origin.z(), c.Where - 1.0 - 1e-9) << "line to z = " << lineEnd;
      EXPECT_GE(plane.Radius, c.Fraction * plane.Typical - 1e-9);
      const std::vector<char> keep =
        CellsBeforePlanes(tube.Points, tube.Offsets, tube.Connectivity, planes);
      ASSERT_EQ(keep.size(), tube.Offsets.size() - 1);
      for (std::size_t cell = 0; cell + 1 < tube.Offsets.size(); ++cell)
      {
        double z = 0.0;
        for (std::int64_t k = tube.Offsets[cell]; k < tube.Offsets[cell + 1]; ++k)
        {
          z += tube.Points(tube.Connectivity[k], 2) / 3.0;
        }
        ASSERT_EQ(static_cast<bool>(keep[cell]), z < plane.Origin.z()) << "cell " << cell;
      }
    }
  }
  // The line reversed: the closed end is then its first point's.
  std::vector<Eigen::Vector3d> reversed = AxisLine(0.0, 48.0);
  std::reverse(reversed.begin(), reversed.end());
  const std::vector<ClosedEndPlane> planes =
    FindClosedEndPlanes(tube.Points, tube.Offsets, tube.Connectivity, reversed, 0.5);
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_FALSE(planes[0].AtLineEnd);
  EXPECT_NEAR(planes[0].Normal.z(), 1.0, 1e-9);
  EXPECT_NEAR(planes[0].Origin.z(), 44.5, 0.6);
}

TEST(FlattenClosedEnds, AnOpenTubeAndShortLinesAreLeftAlone)
{
  const NarrowingTube open(false); // z = 0 .. 40, open at both ends
  EXPECT_TRUE(
    FindClosedEndPlanes(open.Points, open.Offsets, open.Connectivity, AxisLine(0.0, 40.0)).empty());
  const NarrowingTube closed(true);
  EXPECT_TRUE(
    FindClosedEndPlanes(closed.Points, closed.Offsets, closed.Connectivity, AxisLine(0.0, 1.0))
      .empty());
  const std::vector<char> all =
    CellsBeforePlanes(closed.Points, closed.Offsets, closed.Connectivity, {});
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), static_cast<long>(all.size()));
}

TEST(FlattenClosedEnds, APieceCutOffFromTheTubeIsDropped)
{
  NarrowingTube tube(true);
  const std::vector<ClosedEndPlane> planes =
    FindClosedEndPlanes(tube.Points, tube.Offsets, tube.Connectivity, AxisLine(0.0, 49.0));
  ASSERT_EQ(planes.size(), 1u);
  // A strip of two triangles before the plane that shares no point with the tube (as a plane
  // deep in the narrowing can leave of a cap's wall).
  const Eigen::Index first = tube.Points.rows();
  tube.Points.conservativeResize(first + 4, 3);
  tube.Points.row(first) << 0.5, 0.0, 40.0;
  tube.Points.row(first + 1) << 0.0, 0.5, 40.0;
  tube.Points.row(first + 2) << 0.5, 0.0, 41.0;
  tube.Points.row(first + 3) << 0.0, 0.5, 41.0;
  for (const std::int64_t a : { std::int64_t(0), std::int64_t(1) })
  {
    tube.Connectivity.insert(tube.Connectivity.end(), { first + a, first + a + 1, first + a + 2 });
    tube.Offsets.push_back(static_cast<std::int64_t>(tube.Connectivity.size()));
  }
  const std::vector<char> keep =
    CellsBeforePlanes(tube.Points, tube.Offsets, tube.Connectivity, planes);
  const std::size_t cells = tube.Offsets.size() - 1;
  EXPECT_FALSE(keep[cells - 1]);
  EXPECT_FALSE(keep[cells - 2]);
  EXPECT_TRUE(keep[0]);
  // Without a plane (both ends open) every cell is kept.
  const std::vector<char> all = CellsBeforePlanes(tube.Points, tube.Offsets, tube.Connectivity, {});
  EXPECT_TRUE(all[cells - 1] && all[cells - 2]);
}
