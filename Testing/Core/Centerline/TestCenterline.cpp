#include "Centerline.h"
#include "FoldedTubeWall.h"
#include "Statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

using namespace foldremoval;
using foldremoval_testing::Fold;

namespace
{

/// A planar path of line segments and circular arcs, drawn in a plane (u, v) that is placed
/// in 3-D by Origin + u E1 + v E2 (E3 = E1 x E2 is the plane's normal). Gives, for any point,
/// the nearest path point, its arc length and the angle around the path.
class PlanarPath
{
public:
  PlanarPath(const Eigen::Vector3d& origin, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2)
    : Origin(origin)
    , E1(e1.normalized())
    , E2(e2.normalized())
    , E3(E1.cross(E2))
  {
  }
  void AddLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b)
  {
    Piece p;
    p.Arc = false;
    p.A = a;
    p.B = b;
    p.S0 = this->Length;
    p.Length = (b - a).norm();
    this->Pieces.push_back(p);
    this->Length += p.Length;
  }
  /// Arc of the circle (centre, radius) from angle a0 by sweep (signed, rad).
  void AddArc(const Eigen::Vector2d& centre, double radius, double a0, double sweep)
  {
    Piece p;
    p.Arc = true;
    p.Centre = centre;
    p.Radius = radius;
    p.Angle0 = a0;
    p.Sweep = sweep;
    p.S0 = this->Length;
    p.Length = radius * std::abs(sweep);
    this->Pieces.push_back(p);
    this->Length += p.Length;
  }
  double TotalLength() const { return this->Length; }

  Eigen::Vector3d ToWorld(const Eigen::Vector2d& q) const
  {
    return this->Origin + q.x() * this->E1 + q.y() * this->E2;
  }
  Eigen::Vector3d Point(double s) const
  {
    const Piece& p = this->PieceAt(s);
    return this->ToWorld(this->PlanePoint(p, s - p.S0));
  }
  Eigen::Vector3d Tangent(double s) const
  {
    const Piece& p = this->PieceAt(s);
    Eigen::Vector2d t;
    if (p.Arc)
    {
      const double a = p.Angle0 + p.Sweep * (s - p.S0) / p.Length;
      const double sign = p.Sweep > 0 ? 1.0 : -1.0;
      t = sign * Eigen::Vector2d(-std::sin(a), std::cos(a));
    }
    else
    {
      t = (p.B - p.A).normalized();
    }
    return t.x() * this->E1 + t.y() * this->E2;
  }

  struct Nearest
  {
    double S;
    double Distance;
    double Angle; ///< around the path, from E3 towards T x E3
  };
  Nearest Query(const Eigen::Vector3d& x) const
  {
    const Eigen::Vector3d d = x - this->Origin;
    const Eigen::Vector2d q(d.dot(this->E1), d.dot(this->E2));
    const double w = d.dot(this->E3);
    Nearest best{ 0, std::numeric_limits<double>::infinity(), 0 };
    for (const Piece& p : this->Pieces)
    {
      double local;
      if (p.Arc)
      {
        const Eigen::Vector2d r = q - p.Centre;
        double a = std::atan2(r.y(), r.x());
        // Parameter along the sweep, clamped to the arc.
        double da = a - p.Angle0;
        if (p.Sweep > 0)
        {
          while (da < -M_PI)
            da += 2 * M_PI;
          while (da > M_PI + p.Sweep)
            da -= 2 * M_PI;
        }
        else
        {
          while (da > M_PI)
            da -= 2 * M_PI;
          while (da < -M_PI + p.Sweep)
            da += 2 * M_PI;
        }
        const double f = std::min(1.0, std::max(0.0, da / p.Sweep));
        local = f * p.Length;
      }
      else
      {
        const Eigen::Vector2d ab = p.B - p.A;
        local = std::min(p.Length, std::max(0.0, (q - p.A).dot(ab) / ab.squaredNorm() * p.Length));
      }
      const Eigen::Vector2d c = this->PlanePoint(p, local);
      const double dist = std::sqrt((q - c).squaredNorm() + w * w);
      if (dist < best.Distance)
      {
        best.Distance = dist;
        best.S = p.S0 + local;
      }
    }
    const Eigen::Vector3d offset = x - this->Point(best.S);
    const Eigen::Vector3d t = this->Tangent(best.S);
    const Eigen::Vector3d b = t.cross(this->E3);
    best.Angle = std::atan2(offset.dot(b), offset.dot(this->E3));
    return best;
  }
  const Eigen::Vector3d& PlaneNormal() const { return this->E3; }

private:
  struct Piece
  {
    bool Arc = false;
    Eigen::Vector2d A = Eigen::Vector2d::Zero(), B = Eigen::Vector2d::Zero(),
                    Centre = Eigen::Vector2d::Zero();
    double Radius = 0, Angle0 = 0, Sweep = 0, S0 = 0, Length = 0;
  };
  const Piece& PieceAt(double s) const
  {
    for (const Piece& p : this->Pieces)
    {
      if (s <= p.S0 + p.Length)
      {
        return p;
      }
    }
    return this->Pieces.back();
  }
  Eigen::Vector2d PlanePoint(const Piece& p, double local) const
  {
    if (p.Arc)
    {
      const double a = p.Angle0 + p.Sweep * local / p.Length;
      return p.Centre + p.Radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    return p.A + (p.B - p.A) * (local / p.Length);
  }

  Eigen::Vector3d Origin, E1, E2, E3;
  std::vector<Piece> Pieces;
  double Length = 0.0;
};

struct TubeVolumeSpec
{
  std::array<int, 3> Dimensions{ { 64, 64, 64 } };
  std::array<double, 3> Spacing{ { 0.9, 0.9, 1.2 } };
  double Radius = 7.0;
  std::vector<Fold> Folds;
  double Blur = 0.6;
  double Noise = 0.0;
  bool Body = true; ///< an elliptic body of tissue, air outside it at the corners
  int BodyAxis = 2;
  unsigned Seed = 7;
};

double WallRadius(const TubeVolumeSpec& spec, double s, double angle)
{
  return foldremoval_testing::FoldedWallRadius(spec.Radius, spec.Folds, s, angle);
}

std::vector<float> MakeTubeVolume(
  const TubeVolumeSpec& spec, const PlanarPath& path, VolumeGrid& grid)
{
  grid.Dimensions = spec.Dimensions;
  grid.Spacing = spec.Spacing;
  grid.Origin = { { 0, 0, 0 } };
  const int nx = spec.Dimensions[0], ny = spec.Dimensions[1], nz = spec.Dimensions[2];
  std::vector<float> hu(static_cast<std::size_t>(nx) * ny * nz);
  std::mt19937 rng(spec.Seed);
  std::normal_distribution<double> noise(0.0, spec.Noise > 0 ? spec.Noise : 1.0);
  const double tissue = 40.0, air = -1000.0;
  double half[3], centre[3];
  for (int a = 0; a < 3; ++a)
  {
    half[a] = 0.5 * (spec.Dimensions[a] - 1) * spec.Spacing[a];
    centre[a] = half[a];
  }
  const int b0 = (spec.BodyAxis + 1) % 3, b1 = (spec.BodyAxis + 2) % 3;
  for (int z = 0; z < nz; ++z)
  {
    for (int y = 0; y < ny; ++y)
    {
      for (int x = 0; x < nx; ++x)
      {
        const Eigen::Vector3d p(x * spec.Spacing[0], y * spec.Spacing[1], z * spec.Spacing[2]);
        const auto q = path.Query(p);
        const double d = q.Distance - WallRadius(spec, q.S, q.Angle);
        double value = tissue +
          (air - tissue) * (spec.Blur > 0 ? NormalCdf(-d / spec.Blur) : (d < 0 ? 1.0 : 0.0));
        if (spec.Body)
        {
          // Elliptic cylinder reaching 1.3 times the half extents: the box's corners are outside.
          const double a0 = 1.3 * half[b0], a1 = 1.3 * half[b1];
          const double u0 = (p[b0] - centre[b0]) / a0, u1 = (p[b1] - centre[b1]) / a1;
          const double inside = (1.0 - std::sqrt(u0 * u0 + u1 * u1)) * std::min(a0, a1);
          value += (air - tissue) * NormalCdf(-inside / std::max(spec.Blur, 0.3));
        }
        if (spec.Noise > 0)
        {
          value += noise(rng);
        }
        hu[x + static_cast<std::size_t>(nx) * (y + static_cast<std::size_t>(ny) * z)] =
          static_cast<float>(value);
      }
    }
  }
  return hu;
}

bool InsideBox(const VolumeGrid& grid, const Eigen::Vector3d& p)
{
  for (int a = 0; a < 3; ++a)
  {
    if (p[a] < grid.Origin[a] || p[a] > grid.Origin[a] + (grid.Dimensions[a] - 1) * grid.Spacing[a])
    {
      return false;
    }
  }
  return true;
}

double DistanceToPolyline(const std::vector<Eigen::Vector3d>& line, const Eigen::Vector3d& p)
{
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
  {
    const Eigen::Vector3d ab = line[i + 1] - line[i];
    const double t = std::min(1.0, std::max(0.0, (p - line[i]).dot(ab) / ab.squaredNorm()));
    best = std::min(best, (line[i] + t * ab - p).norm());
  }
  return best;
}

struct Accuracy
{
  double MeanError = 0, MaxError = 0;  ///< computed points to the true path, mm
  double MaxMissed = 0;                ///< true path (inside the box) to the computed line, mm
  double StartError = 0, EndError = 0; ///< computed ends to the true path's ends in the box, mm
  double TrueLength = 0, Length = 0;
};

Accuracy Measure(const CenterlineResult& result, const PlanarPath& path, const VolumeGrid& grid,
  double pathStart = -1, double pathEnd = -1)
{
  Accuracy acc;
  for (const auto& p : result.Points)
  {
    const double e = path.Query(p).Distance;
    acc.MeanError += e;
    acc.MaxError = std::max(acc.MaxError, e);
  }
  acc.MeanError /= result.Points.size();
  std::vector<Eigen::Vector3d> truth;
  const double s0 = pathStart >= 0 ? pathStart : 0.0;
  const double s1 = pathEnd >= 0 ? pathEnd : path.TotalLength();
  for (double s = s0; s <= s1; s += 0.25)
  {
    const Eigen::Vector3d p = path.Point(s);
    if (InsideBox(grid, p))
    {
      truth.push_back(p);
    }
  }
  for (const auto& p : truth)
  {
    acc.MaxMissed = std::max(acc.MaxMissed, DistanceToPolyline(result.Points, p));
  }
  const Eigen::Vector3d a = result.Points.front(), b = result.Points.back();
  const double direct = (a - truth.front()).norm() + (b - truth.back()).norm();
  const double swapped = (a - truth.back()).norm() + (b - truth.front()).norm();
  acc.StartError = direct <= swapped ? (a - truth.front()).norm() : (a - truth.back()).norm();
  acc.EndError = direct <= swapped ? (b - truth.back()).norm() : (b - truth.front()).norm();
  acc.TrueLength = 0.25 * (truth.size() - 1);
  acc.Length = result.ArcLength.back();
  return acc;
}

void ExpectOrthonormalFrames(const CenterlineResult& r)
{
  ASSERT_EQ(r.Frames.size(), r.Points.size());
  for (std::size_t i = 0; i < r.Frames.size(); ++i)
  {
    const Frame& f = r.Frames[i];
    EXPECT_NEAR(f.Tangent.norm(), 1.0, 1e-9);
    EXPECT_NEAR(f.Normal.norm(), 1.0, 1e-9);
    EXPECT_NEAR(f.Binormal.norm(), 1.0, 1e-9);
    EXPECT_NEAR(f.Tangent.dot(f.Normal), 0.0, 1e-9);
    EXPECT_NEAR(f.Tangent.dot(f.Binormal), 0.0, 1e-9);
    EXPECT_NEAR(f.Normal.dot(f.Binormal), 0.0, 1e-9);
    EXPECT_NEAR((f.Tangent.cross(f.Normal) - f.Binormal).norm(), 0.0, 1e-9);
    if (i > 0 && i + 1 < r.Points.size())
    {
      EXPECT_GT(f.Tangent.dot(r.Points[i + 1] - r.Points[i - 1]), 0.0);
    }
  }
}

/// Largest change (deg) of the angle between the frame's Normal and a fixed direction that is
/// perpendicular to a planar path: a rotation-minimizing frame keeps that angle.
double MaxTwistDegrees(const CenterlineResult& r, const Eigen::Vector3d& planeNormal)
{
  auto angle = [&](const Frame& f)
  { return std::atan2(f.Binormal.dot(planeNormal), f.Normal.dot(planeNormal)); };
  const double a0 = angle(r.Frames.front());
  double worst = 0.0;
  for (const auto& f : r.Frames)
  {
    worst = std::max(worst, std::abs(std::remainder(angle(f) - a0, 2 * M_PI)));
  }
  return worst * 180.0 / M_PI;
}

/// The S-shaped test tube: a circular arc (radius 50 mm) in a tilted plane, entering through
/// the z = 0 face and leaving through the top face, with two full ring folds and one partial
/// fold (a third of the circumference) in between.
struct CurvedTube
{
  TubeVolumeSpec Spec;
  PlanarPath Path{ Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY() };
};

CurvedTube MakeCurvedTube(double noise)
{
  CurvedTube tube;
  TubeVolumeSpec& spec = tube.Spec;
  spec.Noise = noise;
  const Eigen::Vector3d centre(0.5 * 63 * 0.9, 0.5 * 63 * 0.9, 0.5 * 63 * 1.2);
  const Eigen::Vector3d e1(std::cos(M_PI / 6), std::sin(M_PI / 6), 0.0);
  const Eigen::Vector3d e2(0.0, 0.0, 1.0);
  tube.Path = PlanarPath(centre - 40.0 * e1, e1, e2);
  const double a0 = -70.0 * M_PI / 180.0;
  tube.Path.AddArc(Eigen::Vector2d::Zero(), 50.0, a0, 140.0 * M_PI / 180.0);
  // The box is crossed at about s = 18 and s = 104 mm.
  // The last fold is steep (flank slope pi h / w = 1.9), where a tilted cross-section plane
  // biases the centre most.
  spec.Folds = { { 40.0, 6.0, 2.5 }, { 60.0, 6.0, 3.0, 1.0 / 3.0, 0.5 }, { 80.0, 5.0, 3.0 } };
  return tube;
}

double MinSpacing(const VolumeGrid& g)
{
  return std::min({ g.Spacing[0], g.Spacing[1], g.Spacing[2] });
}

void PrintAccuracy(const char* name, const Accuracy& a, const CenterlineResult& r, double voxel)
{
  std::printf("[ %s ] mean %.3f max %.3f voxel; missed %.3f voxel; ends %.2f %.2f mm; length %.1f "
              "(true %.1f) "
              "mm; method %s; recentred %d/%zu\n",
    name, a.MeanError / voxel, a.MaxError / voxel, a.MaxMissed / voxel, a.StartError, a.EndError,
    a.Length, a.TrueLength, r.EndPointMethod.c_str(), r.RecenteredSamples, r.Points.size());
}

} // namespace

TEST(Centerline, DistanceTransformIsExact)
{
  const std::array<int, 3> dims{ { 13, 9, 11 } };
  const std::array<double, 3> spacing{ { 0.7, 1.3, 1.0 } };
  std::vector<std::uint8_t> inside(13 * 9 * 11);
  std::mt19937 rng(3);
  for (auto& v : inside)
  {
    v = (rng() % 10) < 8 ? 1 : 0;
  }
  const auto d2 = SquaredDistanceTransform(dims, spacing, inside);
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        double best = std::numeric_limits<double>::infinity();
        for (int k = 0; k < dims[2]; ++k)
          for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i)
            {
              if (inside[i + 13 * (j + 9 * k)] == 0)
              {
                const double dx = (i - x) * spacing[0], dy = (j - y) * spacing[1],
                             dz = (k - z) * spacing[2];
                best = std::min(best, dx * dx + dy * dy + dz * dz);
              }
            }
        ASSERT_NEAR(d2[x + 13 * (y + 9 * z)], best, 1e-4 * (1 + best));
      }
}

TEST(Centerline, CurvedTubeWithFoldsNoNoise)
{
  const CurvedTube tube = MakeCurvedTube(0.0);
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, grid);
  CenterlineOptions options;
  const CenterlineResult r = ComputeCenterline(grid, hu.data(), options);
  ASSERT_FALSE(r.Aborted);
  ASSERT_GE(r.Points.size(), 50u);
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, tube.Path, grid);
  PrintAccuracy("curved, no noise", a, r, voxel);
  EXPECT_EQ(r.EndPointMethod, "faces");
  EXPECT_LE(a.MeanError, 1.0 * voxel); // the bounds
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  EXPECT_LE(a.MaxMissed, 2.0 * voxel);
  EXPECT_LE(a.StartError, 2.0 * voxel);
  EXPECT_LE(a.EndError, 2.0 * voxel);
  EXPECT_LE(a.MeanError, 0.2 * voxel); // what the method achieves here (regression guard)
  EXPECT_LE(a.MaxError, 0.5 * voxel);
  EXPECT_NEAR(a.Length, a.TrueLength, 0.02 * a.TrueLength);

  // Uniform spacing and arc length.
  for (std::size_t i = 1; i < r.Points.size(); ++i)
  {
    const double step = (r.Points[i] - r.Points[i - 1]).norm();
    EXPECT_LE(step, options.SampleSpacing + 1e-9);
    EXPECT_GE(step, 0.9 * options.SampleSpacing);
    EXPECT_NEAR(r.ArcLength[i] - r.ArcLength[i - 1], step, 1e-9);
  }
  EXPECT_DOUBLE_EQ(r.ArcLength.front(), 0.0);

  // Radius: the lumen radius between the folds, the fold's inner radius at a full ring's crest.
  double worstWall = 0.0, worstCrest = 0.0;
  int wallSamples = 0;
  std::vector<double> trueS(r.Points.size()), axisOffset(r.Points.size());
  for (std::size_t i = 0; i < r.Points.size(); ++i)
  {
    const auto q = tube.Path.Query(r.Points[i]);
    trueS[i] = q.S;
    axisOffset[i] = q.Distance;
    bool nearFold = false;
    for (const Fold& f : tube.Spec.Folds)
    {
      nearFold = nearFold || std::abs(q.S - f.S) < 0.5 * f.Width + tube.Spec.Radius;
    }
    const bool nearEnd =
      r.ArcLength[i] < tube.Spec.Radius || r.ArcLength.back() - r.ArcLength[i] < tube.Spec.Radius;
    if (!nearFold && !nearEnd)
    {
      worstWall = std::max(worstWall, std::abs(r.Radius[i] - (tube.Spec.Radius - q.Distance)));
      ++wallSamples;
    }
  }
  for (const Fold& f : tube.Spec.Folds)
  {
    if (f.Extent < 1.0)
    {
      continue;
    }
    std::size_t best = 0;
    for (std::size_t i = 0; i < r.Points.size(); ++i)
    {
      best = std::abs(trueS[i] - f.S) < std::abs(trueS[best] - f.S) ? i : best;
    }
    // Near the crest the nearest wall point is on the crest's ring (the half-sine is flat there).
    const double expected = WallRadius(tube.Spec, trueS[best], 0.0) - axisOffset[best];
    worstCrest = std::max(worstCrest, std::abs(r.Radius[best] - expected));
  }
  std::printf("[ radius ] wall max error %.3f mm (%d samples), full-ring crest max error %.3f mm\n",
    worstWall, wallSamples, worstCrest);
  EXPECT_GE(wallSamples, 8);
  EXPECT_LE(worstWall, 0.3);
  EXPECT_LE(worstCrest, 0.3);

  ExpectOrthonormalFrames(r);
  const double twist = MaxTwistDegrees(r, tube.Path.PlaneNormal());
  std::printf("[ frames ] max twist against the path's plane %.3f deg\n", twist);
  EXPECT_LE(twist, 1.0);
}

TEST(Centerline, CurvedTubeWithFoldsAndNoise)
{
  const CurvedTube tube = MakeCurvedTube(80.0);
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, grid);
  const CenterlineResult r = ComputeCenterline(grid, hu.data(), CenterlineOptions());
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, tube.Path, grid);
  PrintAccuracy("curved, noise 80 HU", a, r, voxel);
  EXPECT_LE(a.MeanError, 1.0 * voxel);
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  EXPECT_LE(a.MeanError, 0.25 * voxel);
  EXPECT_LE(a.MaxError, 0.6 * voxel);
  EXPECT_NEAR(a.Length, a.TrueLength, 0.02 * a.TrueLength);
  EXPECT_LE(a.MaxMissed, 2.0 * voxel);
  EXPECT_LE(a.StartError, 2.0 * voxel);
  EXPECT_LE(a.EndError, 2.0 * voxel);
  ExpectOrthonormalFrames(r);
  EXPECT_LE(MaxTwistDegrees(r, tube.Path.PlaneNormal()), 1.0);
}

TEST(Centerline, SharpBendTwiceTheRadius)
{
  // In along +z, a quarter circle of radius 2 r in the x-z plane, out along +x.
  TubeVolumeSpec spec;
  spec.Dimensions = { { 64, 48, 64 } };
  spec.Spacing = { { 0.8, 0.8, 0.8 } };
  spec.Radius = 6.0;
  spec.Noise = 40.0;
  spec.BodyAxis = 1;
  const double bend = 2.0 * spec.Radius;
  const double yMid = 0.5 * 47 * 0.8;
  PlanarPath path(Eigen::Vector3d(0, yMid, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const double x0 = 19.0, zb = 13.2; // enters the z = 0 face near its middle, leaves at mid-height
  path.AddLine({ x0, -20.0 }, { x0, zb });
  path.AddArc({ x0 + bend, zb }, bend, M_PI, -M_PI / 2);
  path.AddLine({ x0 + bend, zb + bend }, { x0 + bend + 60.0, zb + bend });
  spec.Folds = { { 27.0, 5.0, 2.0 }, { 33.2 + 0.5 * M_PI * bend + 8.0, 5.0, 2.0 } };
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(spec, path, grid);
  const CenterlineResult r = ComputeCenterline(grid, hu.data(), CenterlineOptions());
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, path, grid);
  PrintAccuracy("sharp bend 2r, noise 40 HU", a, r, voxel);
  EXPECT_EQ(r.EndPointMethod, "faces");
  EXPECT_LE(a.MeanError, 1.0 * voxel);
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  EXPECT_LE(a.MeanError, 0.25 * voxel);
  EXPECT_LE(a.MaxError, 0.6 * voxel);
  EXPECT_LE(a.MaxMissed, 2.0 * voxel);
  EXPECT_LE(a.StartError, 2.0 * voxel);
  EXPECT_LE(a.EndError, 2.0 * voxel);
  ExpectOrthonormalFrames(r);
  EXPECT_LE(MaxTwistDegrees(r, path.PlaneNormal()), 1.0);
}

TEST(Centerline, WideLumenWithSteepFolds)
{
  // The Colon CT Phantom's proportions: lumen radius 11 mm, folds 4 mm high and 8 mm wide
  // (full rings and a partial one), noise 25 HU. On such steep flanks a cross-section plane
  // tilted by e moves the fitted centre by about R R' e (R' up to 1.6), which can feed back
  // into the next pass's tangents.
  TubeVolumeSpec spec;
  spec.Dimensions = { { 72, 72, 100 } };
  spec.Spacing = { { 0.8, 0.8, 1.0 } };
  spec.Radius = 11.0;
  spec.Noise = 25.0;
  const Eigen::Vector3d centre(0.5 * 71 * 0.8, 0.5 * 71 * 0.8, 0.0);
  const Eigen::Vector3d e1(std::cos(0.4), std::sin(0.4), 0.0);
  PlanarPath path(centre - 6.0 * e1, e1, Eigen::Vector3d::UnitZ());
  path.AddLine({ 0.0, -10.0 }, { 0.0, 20.0 });
  path.AddArc({ 60.0, 20.0 }, 60.0, M_PI, -0.2);
  path.AddArc({ 60.0 - 120.0 * std::cos(0.2), 20.0 + 120.0 * std::sin(0.2) }, 60.0, -0.2, 0.2);
  const Eigen::Vector2d end2(
    120.0 - 120.0 * std::cos(0.2), 20.0 + 120.0 * std::sin(0.2)); // heading +v again
  path.AddLine(end2, { end2.x(), 140.0 });
  spec.Folds = { { 25.0, 8.0, 4.0 }, { 45.0, 8.0, 4.0, 1.0 / 3.0, 2.0 }, { 65.0, 8.0, 4.0 },
    { 85.0, 8.0, 4.0 } };
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(spec, path, grid);
  const CenterlineResult r = ComputeCenterline(grid, hu.data(), CenterlineOptions());
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, path, grid);
  PrintAccuracy("wide lumen, steep folds, noise 25 HU", a, r, voxel);
  EXPECT_LE(a.MeanError, 1.0 * voxel);
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  EXPECT_LE(a.MeanError, 0.2 * voxel);
  EXPECT_LE(a.MaxError, 0.5 * voxel);
  EXPECT_LE(a.StartError, 2.0 * voxel);
  EXPECT_LE(a.EndError, 2.0 * voxel);
}

/// The voxels of z-slices [z0, z1] of a volume, as a volume of their own (origin moved).
std::vector<float> CropSlices(
  const VolumeGrid& grid, const std::vector<float>& hu, int z0, int z1, VolumeGrid& cropped)
{
  cropped = grid;
  cropped.Dimensions[2] = z1 - z0 + 1;
  cropped.Origin[2] = grid.Origin[2] + z0 * grid.Spacing[2];
  const std::size_t slice = static_cast<std::size_t>(grid.Dimensions[0]) * grid.Dimensions[1];
  return std::vector<float>(hu.begin() + z0 * slice, hu.begin() + (z1 + 1) * slice);
}

TEST(Centerline, CropThroughFoldFlanks)
{
  // The curved tube cut to z 15.6 to 57.6 mm: both faces cross it obliquely (about 26 deg)
  // on the flanks of its folds (the crop starts 2 mm before the crest of the fold at
  // s = 40 and ends 1.6 mm after the crest of the one at s = 80). There the rays of normal
  // planes leave the volume, and a section through a flank is no circle about the axis; the
  // ends take the axis fitted in 3-D.
  const CurvedTube tube = MakeCurvedTube(25.0);
  VolumeGrid full;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, full);
  VolumeGrid grid;
  const std::vector<float> crop = CropSlices(full, hu, 13, 48, grid);
  const CenterlineResult r = ComputeCenterline(grid, crop.data(), CenterlineOptions());
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, tube.Path, grid);
  PrintAccuracy("crop through fold flanks, noise 25 HU", a, r, voxel);
  EXPECT_EQ(r.EndPointMethod, "faces");
  EXPECT_LE(a.MeanError, 1.0 * voxel); // the bounds
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  EXPECT_LE(a.MaxMissed, 2.0 * voxel);
  EXPECT_LE(a.StartError, 2.0 * voxel);
  EXPECT_LE(a.EndError, 2.0 * voxel);
  EXPECT_LE(a.MeanError, 0.25 * voxel); // what the method achieves here (regression guard)
  EXPECT_LE(a.MaxError, 0.75 * voxel);
  EXPECT_NEAR(a.Length, a.TrueLength, 0.02 * a.TrueLength);
  ExpectOrthonormalFrames(r);
}

TEST(Centerline, UserEndPointsOnFoldFlanks)
{
  // End points on the true axis on the flanks of the folds at s = 40 (6 mm wide) and s = 80
  // (5 mm wide), where a circle in a slightly tilted plane is off centre by about r r' e.
  const CurvedTube tube = MakeCurvedTube(25.0);
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, grid);
  for (const auto& ends :
    { std::pair<double, double>{ 38.0, 82.0 }, std::pair<double, double>{ 41.5, 78.5 } })
  {
    CenterlineOptions options;
    options.StartPoint = tube.Path.Point(ends.first);
    options.EndPoint = tube.Path.Point(ends.second);
    const CenterlineResult r = ComputeCenterline(grid, hu.data(), options);
    const double voxel = MinSpacing(grid);
    const Accuracy a = Measure(r, tube.Path, grid, ends.first, ends.second);
    char name[80];
    std::snprintf(name, sizeof name, "user end points on fold flanks, s = %.1f to %.1f", ends.first,
      ends.second);
    PrintAccuracy(name, a, r, voxel);
    EXPECT_EQ(r.EndPointMethod, "user");
    EXPECT_LE(a.MeanError, 1.0 * voxel);
    EXPECT_LE(a.MaxError, 2.0 * voxel);
    EXPECT_LE(a.MaxMissed, 2.0 * voxel);
    EXPECT_LE((r.Points.front() - *options.StartPoint).norm(), 2.0 * voxel);
    EXPECT_LE((r.Points.back() - *options.EndPoint).norm(), 2.0 * voxel);
    EXPECT_LE(a.MeanError, 0.25 * voxel); // regression guard
    EXPECT_LE(a.MaxError, 0.75 * voxel);
  }
}

TEST(Centerline, ClosedCapsuleEndsAtTheCaps)
{
  // A capsule entirely inside the volume (blind ends): end points from the farthest sweeps.
  TubeVolumeSpec spec;
  spec.Dimensions = { { 48, 48, 64 } };
  spec.Spacing = { { 1.0, 1.0, 1.0 } };
  spec.Radius = 6.0;
  spec.Noise = 30.0;
  spec.Body = false;
  PlanarPath path(Eigen::Vector3d(0, 23.5, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  path.AddLine({ 14.0, 10.0 }, { 14.0, 30.0 });
  path.AddArc({ 24.0, 30.0 }, 10.0, M_PI, -M_PI / 2);
  path.AddLine({ 24.0, 40.0 }, { 34.0, 52.0 });
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(spec, path, grid);
  const CenterlineResult r = ComputeCenterline(grid, hu.data(), CenterlineOptions());
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, path, grid);
  PrintAccuracy("closed capsule", a, r, voxel);
  EXPECT_EQ(r.EndPointMethod, "farthest");
  EXPECT_LE(a.MeanError, 1.0 * voxel);
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  // The ends stop near the centres of the hemispherical caps (the path's ends).
  EXPECT_LE(a.StartError, 0.35 * spec.Radius);
  EXPECT_LE(a.EndError, 0.35 * spec.Radius);
}

TEST(Centerline, UserEndPointsSeedAndInt16)
{
  const CurvedTube tube = MakeCurvedTube(30.0);
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, grid);
  std::vector<std::int16_t> hu16(hu.size());
  for (std::size_t i = 0; i < hu.size(); ++i)
  {
    hu16[i] = static_cast<std::int16_t>(std::lround(hu[i]));
  }
  CenterlineOptions options;
  options.Seed = tube.Path.Point(50.0);
  options.StartPoint = tube.Path.Point(30.0) + Eigen::Vector3d(0.4, -0.3, 0.2);
  options.EndPoint = tube.Path.Point(90.0);
  options.SampleSpacing = 0.5;
  const CenterlineResult r = ComputeCenterline(grid, hu16.data(), options);
  EXPECT_EQ(r.EndPointMethod, "user");
  const double voxel = MinSpacing(grid);
  const Accuracy a = Measure(r, tube.Path, grid, 30.0, 90.0);
  PrintAccuracy("user end points, int16", a, r, voxel);
  EXPECT_LE(a.MeanError, 1.0 * voxel);
  EXPECT_LE(a.MaxError, 2.0 * voxel);
  EXPECT_LE((r.Points.front() - tube.Path.Point(30.0)).norm(), 2.0 * voxel);
  EXPECT_LE((r.Points.back() - tube.Path.Point(90.0)).norm(), 2.0 * voxel);
  EXPECT_NEAR(r.ArcLength.back(), 60.0, 2.0);
  for (std::size_t i = 1; i < r.Points.size(); ++i)
  {
    EXPECT_LE((r.Points[i] - r.Points[i - 1]).norm(), 0.5 + 1e-9);
  }
}

TEST(Centerline, BadInputsGiveClearErrors)
{
  const CurvedTube tube = MakeCurvedTube(0.0);
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, grid);
  auto expectError =
    [&](const VolumeGrid& g, const float* data, const CenterlineOptions& o, const char* words)
  {
    try
    {
      ComputeCenterline(g, data, o);
      ADD_FAILURE() << "no error; expected one mentioning '" << words << "'";
    }
    catch (const std::invalid_argument& e)
    {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  const CenterlineOptions defaults;

  // No air: all tissue.
  std::vector<float> tissue = hu; // (copy and fill: GCC 12 warns falsely on vector(n, value) here)
  std::fill(tissue.begin(), tissue.end(), 40.0f);
  expectError(grid, tissue.data(), defaults, "no air");
  // All air.
  std::vector<float> air = hu;
  std::fill(air.begin(), air.end(), -1000.0f);
  expectError(grid, air.data(), defaults, "no wall");
  // Only air outside the body (no lumen).
  TubeVolumeSpec bodyOnly = tube.Spec;
  bodyOnly.Radius = 0.0;
  bodyOnly.Folds.clear();
  VolumeGrid g2;
  const std::vector<float> body = MakeTubeVolume(bodyOnly, tube.Path, g2);
  expectError(g2, body.data(), defaults, "no lumen component");
  // Volume too small.
  VolumeGrid flat = grid;
  flat.Dimensions[2] = 2;
  expectError(flat, hu.data(), defaults, "too small");
  // Seed outside the volume, seed in tissue.
  CenterlineOptions o = defaults;
  o.Seed = Eigen::Vector3d(-50, 10, 10);
  expectError(grid, hu.data(), o, "outside the volume");
  o.Seed = tube.Path.Point(50.0) + 12.0 * tube.Path.PlaneNormal(); // in the tissue beside the tube
  expectError(grid, hu.data(), o, "lies in tissue");
  // End points: only one given; one outside; one in tissue.
  o = defaults;
  o.StartPoint = tube.Path.Point(30.0);
  expectError(grid, hu.data(), o, "both end points");
  o.EndPoint = Eigen::Vector3d(1000, 0, 0);
  expectError(grid, hu.data(), o, "outside the volume");
  o.EndPoint = tube.Path.Point(70.0) + 12.0 * tube.Path.PlaneNormal();
  expectError(grid, hu.data(), o, "tissue");
  // End points in two separate air components: no path.
  std::vector<float> cut = hu;
  for (int z = 30; z <= 33; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        cut[x + 64 * (y + 64 * z)] = 40.0f; // a tissue slab across the tube
  o = defaults;
  o.StartPoint = tube.Path.Point(30.0);
  o.EndPoint = tube.Path.Point(90.0);
  expectError(grid, cut.data(), o, "not connected");
  // Bad options.
  o = defaults;
  o.SampleSpacing = 0.0;
  expectError(grid, hu.data(), o, "sample spacing");
  expectError(grid, nullptr, defaults, "no scalar");
}

TEST(Centerline, ProgressCanAbort)
{
  const CurvedTube tube = MakeCurvedTube(0.0);
  VolumeGrid grid;
  const std::vector<float> hu = MakeTubeVolume(tube.Spec, tube.Path, grid);
  CenterlineOptions o;
  double last = -1.0;
  int calls = 0;
  bool monotone = true;
  o.Progress = [&](double f)
  {
    monotone = monotone && f >= last - 1e-12;
    last = f;
    ++calls;
    return true;
  };
  const CenterlineResult full = ComputeCenterline(grid, hu.data(), o);
  EXPECT_FALSE(full.Aborted);
  EXPECT_GT(calls, 3);
  EXPECT_TRUE(monotone);
  EXPECT_DOUBLE_EQ(last, 1.0);
  o.Progress = [](double f) { return f < 0.3; };
  const CenterlineResult aborted = ComputeCenterline(grid, hu.data(), o);
  EXPECT_TRUE(aborted.Aborted);
  EXPECT_TRUE(aborted.Points.empty());
}
