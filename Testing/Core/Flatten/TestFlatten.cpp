#include "Flatten.h"
#include "FlattenTrim.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

using namespace foldremoval;

namespace
{

/// A sampled centerline with rotation-minimizing frames.
struct SampledCurve
{
  std::vector<Eigen::Vector3d> Points;
  std::vector<Frame> Frames;
  std::vector<double> S; ///< cumulative chord length
};

SampledCurve Sample(std::vector<Eigen::Vector3d> points, const Eigen::Vector3d& initialNormal)
{
  SampledCurve c;
  c.Points = std::move(points);
  c.Frames = RotationMinimizingFrames(c.Points, initialNormal);
  c.S = CumulativeArcLength(c.Points);
  return c;
}

SampledCurve StraightCurve(double length, double step)
{
  std::vector<Eigen::Vector3d> pts;
  const int n = static_cast<int>(std::lround(length / step));
  for (int i = 0; i <= n; ++i)
  {
    pts.emplace_back(0.0, 0.0, length * i / n);
  }
  return Sample(pts, Eigen::Vector3d::UnitX());
}

/// Straight lead-in along z, a half circle of radius bend in the x-z plane, straight lead-out.
SampledCurve UBendCurve(double lead, double bend, double step)
{
  std::vector<Eigen::Vector3d> pts;
  const double arc = M_PI * bend, total = 2 * lead + arc;
  const int n = static_cast<int>(std::lround(total / step));
  for (int i = 0; i <= n; ++i)
  {
    const double s = total * i / n;
    if (s <= lead)
    {
      pts.emplace_back(0.0, 0.0, s);
    }
    else if (s <= lead + arc)
    {
      const double a = (s - lead) / bend;
      pts.emplace_back(bend - bend * std::cos(a), 0.0, lead + bend * std::sin(a));
    }
    else
    {
      pts.emplace_back(2 * bend, 0.0, lead - (s - lead - arc));
    }
  }
  return Sample(pts, Eigen::Vector3d::UnitY());
}

SampledCurve HelixCurve(double radius, double pitch, double turns, double step)
{
  std::vector<Eigen::Vector3d> pts;
  const double c = pitch / (2 * M_PI);
  const double speed = std::sqrt(radius * radius + c * c);
  const double total = 2 * M_PI * turns * speed;
  const int n = static_cast<int>(std::lround(total / step));
  for (int i = 0; i <= n; ++i)
  {
    const double t = 2 * M_PI * turns * i / n;
    pts.emplace_back(radius * std::cos(t), radius * std::sin(t), c * t);
  }
  return Sample(pts, Eigen::Vector3d::UnitZ());
}

/// A tube around the sampled curve: ring i lies in the normal plane of sample i, vertex j at
/// angle theta[j] (from Normal towards Binormal) and distance rho(i, theta) from the axis.
/// Triangles are counter-clockwise seen from the lumen (normals point inwards).
template <typename RadiusFunction>
TriangleMesh TubeMesh(const SampledCurve& c, const std::vector<double>& theta,
  const RadiusFunction& rho, std::vector<int>* ringOf = nullptr)
{
  const int ns = static_cast<int>(c.Points.size()), nt = static_cast<int>(theta.size());
  TriangleMesh mesh;
  mesh.Points.resize(ns * nt, 3);
  if (ringOf)
  {
    ringOf->assign(ns * nt, 0);
  }
  for (int i = 0; i < ns; ++i)
  {
    for (int j = 0; j < nt; ++j)
    {
      const Eigen::Vector3d u =
        std::cos(theta[j]) * c.Frames[i].Normal + std::sin(theta[j]) * c.Frames[i].Binormal;
      mesh.Points.row(i * nt + j) = (c.Points[i] + rho(i, theta[j]) * u).transpose();
      if (ringOf)
      {
        (*ringOf)[i * nt + j] = i;
      }
    }
  }
  mesh.Triangles.resize(2 * (ns - 1) * nt, 3);
  int t = 0;
  for (int i = 0; i + 1 < ns; ++i)
  {
    for (int j = 0; j < nt; ++j)
    {
      const int a = i * nt + j, b = (i + 1) * nt + j, cc = (i + 1) * nt + (j + 1) % nt,
                d = i * nt + (j + 1) % nt;
      mesh.Triangles.row(t++) << a, b, cc;
      mesh.Triangles.row(t++) << a, cc, d;
    }
  }
  return mesh;
}

std::vector<double> UniformAngles(int n, double offset = 0.0)
{
  std::vector<double> theta(n);
  for (int j = 0; j < n; ++j)
  {
    theta[j] = offset + 2 * M_PI * j / n;
  }
  return theta;
}

FlattenCenterline ToCenterline(const SampledCurve& c, int stride = 1)
{
  FlattenCenterline line;
  for (std::size_t i = 0; i < c.Points.size(); i += stride)
  {
    line.Points.push_back(c.Points[i]);
    line.Frames.push_back(c.Frames[i]);
    line.ArcLength.push_back(c.S[i]);
  }
  if ((c.Points.size() - 1) % stride != 0)
  {
    line.Points.push_back(c.Points.back());
    line.Frames.push_back(c.Frames.back());
    line.ArcLength.push_back(c.S.back());
  }
  return line;
}

/// Every input vertex appears as a copy exactly `expected(v)` times; cut vertices lie on their
/// source edge at their weight.
void ExpectSourcesConsistent(
  const TriangleMesh& input, const FlattenResult& r, int* duplicated = nullptr)
{
  std::vector<int> copies(input.NumberOfPoints(), 0);
  int dup = 0;
  for (std::size_t i = 0; i < r.Sources.size(); ++i)
  {
    const FlattenSource& src = r.Sources[i];
    const Eigen::Vector3d orig = r.OriginalCoordinates.row(i).transpose();
    if (src.A == src.B)
    {
      ++copies[src.A];
      EXPECT_EQ(src.Weight, 0.0);
      EXPECT_NEAR((orig - input.Points.row(src.A).transpose()).norm(), 0.0, 1e-12);
    }
    else
    {
      EXPECT_GT(src.Weight, 0.0);
      EXPECT_LT(src.Weight, 1.0);
      const Eigen::Vector3d expected = (1 - src.Weight) * input.Points.row(src.A).transpose() +
        src.Weight * input.Points.row(src.B).transpose();
      EXPECT_NEAR((orig - expected).norm(), 0.0, 1e-9);
    }
  }
  for (Eigen::Index v = 0; v < input.NumberOfPoints(); ++v)
  {
    EXPECT_GE(copies[v], 1) << "vertex " << v << " not mapped";
    EXPECT_LE(copies[v], 2) << "vertex " << v;
    dup += copies[v] == 2;
  }
  if (duplicated)
  {
    *duplicated = dup;
  }
  else
  {
    EXPECT_EQ(dup, 0) << "vertices mapped twice although none lies on the cut";
  }
  EXPECT_EQ(dup, r.DuplicatedVertices);
}

/// No triangle spans the sheet's width, all y in [0, W], the two long edges are made of
/// boundary edges at y = 0 and y = W covering the whole length.
void ExpectCleanCut(const FlattenResult& r, double length)
{
  const double w = r.Width;
  std::map<std::pair<int, int>, int> edgeUse;
  for (Eigen::Index t = 0; t < r.Sheet.NumberOfTriangles(); ++t)
  {
    double lo = 1e30, hi = -1e30;
    for (int c = 0; c < 3; ++c)
    {
      const int v = r.Sheet.Triangles(t, c);
      lo = std::min(lo, r.Sheet.Points(v, 1));
      hi = std::max(hi, r.Sheet.Points(v, 1));
      const int u = r.Sheet.Triangles(t, (c + 1) % 3);
      ++edgeUse[{ std::min(u, v), std::max(u, v) }];
    }
    ASSERT_LT(hi - lo, 0.25 * w) << "triangle " << t << " spans the sheet";
  }
  for (Eigen::Index v = 0; v < r.Sheet.NumberOfPoints(); ++v)
  {
    EXPECT_GE(r.Sheet.Points(v, 1), -1e-12);
    EXPECT_LE(r.Sheet.Points(v, 1), w + 1e-9);
  }
  double lowEdge = 0.0, highEdge = 0.0;
  for (const auto& [edge, count] : edgeUse)
  {
    EXPECT_LE(count, 2);
    if (count != 1)
    {
      continue;
    }
    const double ya = r.Sheet.Points(edge.first, 1), yb = r.Sheet.Points(edge.second, 1);
    const double dx = std::abs(r.Sheet.Points(edge.first, 0) - r.Sheet.Points(edge.second, 0));
    if (ya == 0.0 && yb == 0.0)
    {
      lowEdge += dx;
    }
    else if (ya == w && yb == w)
    {
      highEdge += dx;
    }
  }
  EXPECT_NEAR(lowEdge, length, 1e-6 * length);
  EXPECT_NEAR(highEdge, length, 1e-6 * length);
}

void PrintDistortion(const char* name, const FlattenResult& r)
{
  std::printf("[ %s ] %lld vertices, %lld triangles, cut triangles %d, folded %d, overhanging %d, "
              "degenerate %d, "
              "planes tilted %d (max %.2f deg, sweep ratio %.2f -> %.2f); area ratio "
              "median %.3f p5 %.3f p95 %.3f min %.3f max %.3f; edge ratio median %.3f p5 %.3f p95 "
              "%.3f min %.3f "
              "max %.3f\n",
    name, static_cast<long long>(r.Sheet.NumberOfPoints()),
    static_cast<long long>(r.Sheet.NumberOfTriangles()), r.CutTriangles, r.FoldedTriangles,
    r.OverhangingTriangles, r.DegenerateTriangles, r.RegularisedSamples, r.MaximumPlaneTilt,
    r.SweepRatioBefore, r.SweepRatioAfter, r.AreaRatio.Median, r.AreaRatio.Percentile5,
    r.AreaRatio.Percentile95, r.AreaRatio.Minimum, r.AreaRatio.Maximum, r.EdgeLengthRatio.Median,
    r.EdgeLengthRatio.Percentile5, r.EdgeLengthRatio.Percentile95, r.EdgeLengthRatio.Minimum,
    r.EdgeLengthRatio.Maximum);
}

template <typename Call>
void ExpectErrorMentioning(const Call& call, const char* words)
{
  try
  {
    call();
    ADD_FAILURE() << "no error; expected one mentioning '" << words << "'";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

/// The straight test tube: radius 10, length 80, a full ring fold over s in [20, 30]
/// (3 mm high) and a hemispherical bump of radius 4 centred at s = 55, theta = 2.
struct FoldAndBumpTube
{
  static constexpr double Radius = 10.0, Length = 80.0;
  static constexpr double FoldStart = 20.0, FoldWidth = 10.0, FoldHeight = 3.0;
  static constexpr double BumpS = 55.0, BumpTheta = 2.0, BumpRadius = 4.0;
  SampledCurve Curve;
  std::vector<double> Theta;
  TriangleMesh Mesh;
  std::vector<int> Label; ///< 0 wall, 1 fold, 2 bump

  FoldAndBumpTube()
  {
    Curve = StraightCurve(Length, 0.25); // s = 55 +- 4 are samples
    // 252 angles with nodes exactly at the bump's centre and its rim (theta_c +- alpha).
    const int n = 252;
    Theta = UniformAngles(n, BumpTheta);
    const double alpha = 2.0 * std::asin(BumpRadius / (2.0 * Radius));
    const int k = static_cast<int>(std::lround(alpha / (2 * M_PI / n)));
    Theta[k] = BumpTheta + alpha;
    Theta[n - k] = BumpTheta + 2 * M_PI - alpha;
    const Eigen::Vector3d bumpCentre = Eigen::Vector3d(0, 0, BumpS) +
      Radius *
        (std::cos(BumpTheta) * Curve.Frames[0].Normal +
          std::sin(BumpTheta) * Curve.Frames[0].Binormal);
    auto rho = [&](int i, double theta)
    {
      const double s = Curve.S[i];
      double r = Radius;
      if (s > FoldStart && s < FoldStart + FoldWidth)
      {
        r -= FoldHeight * std::sin(M_PI * (s - FoldStart) / FoldWidth);
      }
      const Eigen::Vector3d u =
        std::cos(theta) * Curve.Frames[i].Normal + std::sin(theta) * Curve.Frames[i].Binormal;
      const Eigen::Vector3d q = bumpCentre - Curve.Points[i];
      const double along = u.dot(q),
                   disc = along * along - q.squaredNorm() + BumpRadius * BumpRadius;
      if ((Curve.Points[i] + Radius * u - bumpCentre).norm() <= BumpRadius + 1e-9 && disc >= 0.0)
      {
        r = std::min(r, along - std::sqrt(disc)); // the sphere's near side, towards the axis
      }
      return r;
    };
    Mesh = TubeMesh(Curve, Theta, rho);
    Label.assign(Mesh.NumberOfPoints(), 0);
    for (Eigen::Index v = 0; v < Mesh.NumberOfPoints(); ++v)
    {
      const Eigen::Vector3d p = Mesh.Points.row(v).transpose();
      const double s = p.z();
      const Eigen::Vector3d wall =
        Eigen::Vector3d(p.x(), p.y(), 0).normalized() * Radius + Eigen::Vector3d(0, 0, s);
      if ((wall - bumpCentre).norm() <= BumpRadius + 1e-9)
      {
        Label[v] = 2;
      }
      else if (s > FoldStart && s < FoldStart + FoldWidth)
      {
        Label[v] = 1;
      }
    }
  }
};

} // namespace

/// A straight tube (radius 10 mm) with a full-ring fold 5 mm high and a ball of radius 3 mm
/// centred on the fold's crest (its top 8 mm above the wall, 2 mm from the axis): a polyp
/// standing high on a fold. Label 2: the vertices on the ball.
struct CrestBumpTube
{
  static constexpr double Radius = 10.0, Length = 80.0;
  static constexpr double FoldS = 40.0, FoldWidth = 16.0, FoldHeight = 5.0;
  static constexpr double BumpTheta = 2.0, BumpRadius = 3.0;
  SampledCurve Curve;
  TriangleMesh Mesh;
  std::vector<int> Label;
  Eigen::Vector3d BumpCentre;

  CrestBumpTube()
  {
    Curve = StraightCurve(Length, 0.25);
    const std::vector<double> theta = UniformAngles(360, BumpTheta);
    const Frame& f = Curve.Frames[0];
    BumpCentre = Eigen::Vector3d(0, 0, FoldS) +
      (Radius - FoldHeight) * (std::cos(BumpTheta) * f.Normal + std::sin(BumpTheta) * f.Binormal);
    auto rho = [&](int i, double t)
    {
      const double s = Curve.S[i];
      double r = Radius;
      if (std::abs(s - FoldS) < 0.5 * FoldWidth)
      {
        r -= FoldHeight * std::pow(std::cos(M_PI * (s - FoldS) / FoldWidth), 2);
      }
      const Eigen::Vector3d u =
        std::cos(t) * Curve.Frames[i].Normal + std::sin(t) * Curve.Frames[i].Binormal;
      const Eigen::Vector3d q = BumpCentre - Curve.Points[i];
      const double along = u.dot(q),
                   disc = along * along - q.squaredNorm() + BumpRadius * BumpRadius;
      if (disc >= 0.0 && along > 0.0 && along - std::sqrt(disc) < r)
      {
        r = along - std::sqrt(disc); // the ball's side towards the axis
      }
      return r;
    };
    Mesh = TubeMesh(Curve, theta, rho);
    Label.assign(Mesh.NumberOfPoints(), 0);
    for (Eigen::Index v = 0; v < Mesh.NumberOfPoints(); ++v)
    {
      if ((Mesh.Points.row(v).transpose() - BumpCentre).norm() <= BumpRadius + 1e-6)
      {
        Label[v] = 2;
      }
    }
  }
};

/// The bump's sheet area over its 3-D area (triangles with three bump corners), its extent
/// across the sheet (y) and its overhanging triangles.
struct BumpImage
{
  double AreaRatio = 0.0, Width = 0.0;
  int Overhangs = 0, Triangles = 0;
};

BumpImage MeasureBump(const CrestBumpTube& tube, const FlattenResult& r)
{
  BumpImage b;
  double sheetArea = 0.0, area3 = 0.0, yLo = 1e30, yHi = -1e30;
  for (Eigen::Index t = 0; t < r.Sheet.NumberOfTriangles(); ++t)
  {
    int c[3];
    bool bump = true;
    for (int k = 0; k < 3; ++k)
    {
      c[k] = r.Sheet.Triangles(t, k);
      bump = bump && r.Sources[c[k]].A == r.Sources[c[k]].B && tube.Label[r.Sources[c[k]].A] == 2;
    }
    if (!bump)
    {
      continue;
    }
    const auto at = [&](const PointMatrix& m, int v) -> Eigen::Vector3d
    { return m.row(v).transpose(); };
    sheetArea += 0.5 *
      (at(r.Sheet.Points, c[1]) - at(r.Sheet.Points, c[0]))
        .cross(at(r.Sheet.Points, c[2]) - at(r.Sheet.Points, c[0]))
        .norm();
    area3 += 0.5 *
      (at(r.OriginalCoordinates, c[1]) - at(r.OriginalCoordinates, c[0]))
        .cross(at(r.OriginalCoordinates, c[2]) - at(r.OriginalCoordinates, c[0]))
        .norm();
    for (int k = 0; k < 3; ++k)
    {
      yLo = std::min(yLo, r.Sheet.Points(c[k], 1));
      yHi = std::max(yHi, r.Sheet.Points(c[k], 1));
    }
    ++b.Triangles;
    b.Overhangs += (r.TriangleFlags[t] & SheetTriangleOverhang) ? 1 : 0;
  }
  b.AreaRatio = sheetArea / area3;
  b.Width = yHi - yLo;
  return b;
}

TEST(Flatten, LocalFrameKeepsABumpOnAFoldCrestAtItsWidth)
{
  // The Radial map widens the bump's top (rho 2 mm) five times across the axis; the Local
  // Frame map lays it out at its 3-D width. The fold around it and the plain wall stay as the
  // Radial map lays them out, heights everywhere.
  const CrestBumpTube tube;
  FlattenOptions radialOptions, localOptions;
  radialOptions.Map = FlattenMap::Radial;
  localOptions.Map = FlattenMap::LocalFrame;
  radialOptions.CutAngle = localOptions.CutAngle = 0.3;
  const FlattenResult radial = FlattenTube(tube.Mesh, ToCenterline(tube.Curve), radialOptions);
  const FlattenResult local = FlattenTube(tube.Mesh, ToCenterline(tube.Curve), localOptions);
  const BumpImage before = MeasureBump(tube, radial), after = MeasureBump(tube, local);
  // The 3-D width of the bump's vertices across the axis (along the circumference at its apex).
  const Frame& f = tube.Curve.Frames[0];
  const Eigen::Vector3d across = -std::sin(CrestBumpTube::BumpTheta) * f.Normal +
    std::cos(CrestBumpTube::BumpTheta) * f.Binormal;
  double lo = 1e30, hi = -1e30;
  for (Eigen::Index v = 0; v < tube.Mesh.NumberOfPoints(); ++v)
  {
    if (tube.Label[v] == 2)
    {
      lo = std::min(lo, across.dot(tube.Mesh.Points.row(v).transpose()));
      hi = std::max(hi, across.dot(tube.Mesh.Points.row(v).transpose()));
    }
  }
  const double trueWidth = hi - lo;
  std::printf("[ bump on a crest ] %d triangles; Radial: area ratio %.3f, width %.2f (3-D %.2f), "
              "%d overhanging; Local Frame: %.3f, %.2f, %d overhanging; caps %d\n",
    after.Triangles, before.AreaRatio, before.Width, trueWidth, before.Overhangs, after.AreaRatio,
    after.Width, after.Overhangs, local.Caps);
  ASSERT_GT(after.Triangles, 100);
  EXPECT_GT(before.AreaRatio, 1.5);
  EXPECT_GT(before.Width, 1.5 * trueWidth);
  EXPECT_EQ(local.Caps, 1);
  EXPECT_NEAR(after.AreaRatio, 1.0, 0.15);
  EXPECT_NEAR(after.Width, trueWidth, 0.1 * trueWidth);
  EXPECT_LE(after.Overhangs, before.Overhangs);
  EXPECT_EQ(local.FoldedTriangles, 0);
  EXPECT_NEAR(local.Width, radial.Width, 1e-12);
  EXPECT_GE(local.Sheet.Points.col(1).minCoeff(), 0.0);
  EXPECT_LE(local.Sheet.Points.col(1).maxCoeff(), local.Width);
  // Heights are the Radial map's; away from the bump (more than 2 FrameRadius) so is y.
  ASSERT_EQ(local.Sheet.NumberOfPoints(), radial.Sheet.NumberOfPoints());
  for (Eigen::Index v = 0; v < local.Sheet.NumberOfPoints(); ++v)
  {
    EXPECT_EQ(local.Sheet.Points(v, 0), radial.Sheet.Points(v, 0));
    EXPECT_EQ(local.Sheet.Points(v, 2), radial.Sheet.Points(v, 2));
    if ((local.OriginalCoordinates.row(v).transpose() - tube.BumpCentre).norm() >
      2.0 * localOptions.FrameRadius + CrestBumpTube::BumpRadius)
    {
      EXPECT_EQ(local.Sheet.Points(v, 1), radial.Sheet.Points(v, 1));
    }
  }
}

TEST(Flatten, LocalFrameOptionsAreChecked)
{
  const CrestBumpTube tube;
  FlattenOptions options;
  EXPECT_EQ(options.Map, FlattenMap::Radial); // the default
  options.Map = FlattenMap::LocalFrame;
  options.FrameRadius = 0.0;
  EXPECT_THROW(FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options), std::invalid_argument);
  options.FrameRadius = 6.0;
  options.Map = static_cast<FlattenMap>(7);
  EXPECT_THROW(FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options), std::invalid_argument);
  options.Map = FlattenMap::Radial;
  options.FrameRadius = 0.0; // not used by the Radial map
  EXPECT_NO_THROW(FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options));
}

TEST(Flatten, FoldRidgeAndBumpOnStraightTube)
{
  // The Radial map's accuracy (the Local Frame map lays the bump out differently; see
  // LocalFrameKeepsABumpOnAFoldCrestAtItsWidth).
  const FoldAndBumpTube tube;
  FlattenOptions options;
  options.Map = FlattenMap::Radial;
  options.CutAngle = 0.3 + 0.5 * (2 * M_PI / 252); // between two columns of vertices
  const FlattenResult r = FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options);
  ASSERT_FALSE(r.Aborted);
  PrintDistortion("straight tube, fold + bump", r);
  EXPECT_NEAR(r.ReferenceRadius, FoldAndBumpTube::Radius, 1e-9); // median rho: the plain wall
  EXPECT_NEAR(r.Width, 2 * M_PI * FoldAndBumpTube::Radius, 1e-9);
  EXPECT_EQ(r.FoldedTriangles, 0);
  EXPECT_EQ(r.OverhangingTriangles, 0);
  EXPECT_EQ(r.DegenerateTriangles, 0);
  EXPECT_EQ(r.BoundaryLoops, 2);
  EXPECT_EQ(r.WindingLoops, 2);
  EXPECT_GT(r.CutTriangles, 0);
  // A cut between two columns crosses one ring edge per ring and the diagonal of each quad
  // between them, and splits both triangles of those quads.
  const int rings = static_cast<int>(tube.Curve.Points.size());
  EXPECT_EQ(r.CutVertices, 2 * rings - 1);
  EXPECT_EQ(r.CutTriangles, 2 * (rings - 1));
  ExpectSourcesConsistent(tube.Mesh, r);
  ExpectCleanCut(r, FoldAndBumpTube::Length);
  EXPECT_TRUE(ValidateTriangleMesh(r.Sheet, 1e-10, true).Ok)
    << ValidateTriangleMesh(r.Sheet, 1e-10, true).Problem;

  // Straight tube at R_ref = r: the plain wall maps isometrically.
  EXPECT_NEAR(r.AreaRatio.Median, 1.0, 0.01);
  EXPECT_NEAR(r.EdgeLengthRatio.Median, 1.0, 0.01);

  // Labels travel by nearest source.
  std::vector<int> label(r.Sources.size());
  for (std::size_t i = 0; i < r.Sources.size(); ++i)
  {
    label[i] = tube.Label[r.Sources[i].Nearest()];
  }

  // The full-ring fold: a ridge across the whole width, crest at x = 25 with height 3.
  const int bins = 36;
  std::vector<double> crestZ(bins, -1e30), crestX(bins, 0.0);
  for (Eigen::Index v = 0; v < r.Sheet.NumberOfPoints(); ++v)
  {
    const double x = r.Sheet.Points(v, 0), y = r.Sheet.Points(v, 1), z = r.Sheet.Points(v, 2);
    if (x < 15.0 || x > 35.0)
    {
      continue;
    }
    const int b = std::min(bins - 1, static_cast<int>(y / r.Width * bins));
    if (z > crestZ[b])
    {
      crestZ[b] = z;
      crestX[b] = x;
    }
  }
  for (int b = 0; b < bins; ++b)
  {
    EXPECT_NEAR(crestZ[b], FoldAndBumpTube::FoldHeight, 1e-3) << "bin " << b;
    EXPECT_NEAR(
      crestX[b], FoldAndBumpTube::FoldStart + 0.5 * FoldAndBumpTube::FoldWidth, 0.25 + 1e-9)
      << "bin " << b;
  }
  // Away from the features the sheet is flat at z = 0.
  for (Eigen::Index v = 0; v < r.Sheet.NumberOfPoints(); ++v)
  {
    if (label[v] == 0 && (r.Sheet.Points(v, 0) < 19.9 || r.Sheet.Points(v, 0) > 30.1))
    {
      // Cut vertices lie on a chord between two wall vertices, r (1 - cos(dtheta / 2)) inside.
      const bool onChord = r.Sources[v].A != r.Sources[v].B;
      ASSERT_NEAR(r.Sheet.Points(v, 2), 0.0, onChord ? 1e-3 : 1e-9);
    }
  }

  // The bump: at (55, (theta_c - cut) R_ref), diameter 2 b within 5 %, height b.
  double xLo = 1e30, xHi = -1e30, yLo = 1e30, yHi = -1e30, zMax = -1e30, yAtTop = 0.0, xAtTop = 0.0;
  for (Eigen::Index v = 0; v < r.Sheet.NumberOfPoints(); ++v)
  {
    if (label[v] != 2)
    {
      continue;
    }
    const double x = r.Sheet.Points(v, 0), y = r.Sheet.Points(v, 1), z = r.Sheet.Points(v, 2);
    xLo = std::min(xLo, x);
    xHi = std::max(xHi, x);
    yLo = std::min(yLo, y);
    yHi = std::max(yHi, y);
    if (z > zMax)
    {
      zMax = z;
      xAtTop = x;
      yAtTop = y;
    }
  }
  const double diameter = 2 * FoldAndBumpTube::BumpRadius;
  std::printf("[ bump ] centre (%.3f, %.3f), expected (%.3f, %.3f); diameter x %.3f y %.3f (true "
              "%.3f); height %.3f\n",
    xAtTop, yAtTop, FoldAndBumpTube::BumpS,
    (FoldAndBumpTube::BumpTheta - options.CutAngle) * r.ReferenceRadius, xHi - xLo, yHi - yLo,
    diameter, zMax);
  EXPECT_NEAR(xAtTop, FoldAndBumpTube::BumpS, 1e-6);
  EXPECT_NEAR(yAtTop, (FoldAndBumpTube::BumpTheta - options.CutAngle) * r.ReferenceRadius, 1e-6);
  EXPECT_NEAR(xHi - xLo, diameter, 0.05 * diameter);
  EXPECT_NEAR(yHi - yLo, diameter, 0.05 * diameter);
  EXPECT_NEAR(zMax, FoldAndBumpTube::BumpRadius, 1e-6);

  // Arrays: ArcLength = x, Angle = y / R_ref, Radius = R_ref - z.
  for (Eigen::Index v = 0; v < r.Sheet.NumberOfPoints(); ++v)
  {
    EXPECT_NEAR(r.ArcLength[v], r.Sheet.Points(v, 0), 1e-12);
    EXPECT_NEAR(r.Angle[v] * r.ReferenceRadius, r.Sheet.Points(v, 1), 1e-9);
    EXPECT_NEAR(r.ReferenceRadius - r.Radius[v], r.Sheet.Points(v, 2), 1e-9);
  }
}

TEST(Flatten, CutThroughAColumnOfVertices)
{
  const FoldAndBumpTube tube;
  FlattenOptions options;
  options.CutAngle = tube.Theta[10]; // exactly through the vertices of column 10
  const FlattenResult r = FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options);
  int duplicated = 0;
  ExpectSourcesConsistent(tube.Mesh, r, &duplicated);
  // The vertices on the cut lie on both long edges; no new vertices are needed.
  EXPECT_EQ(duplicated, static_cast<int>(tube.Curve.Points.size()));
  EXPECT_EQ(r.CutVertices, 0);
  EXPECT_EQ(r.FoldedTriangles, 0);
  EXPECT_EQ(r.OverhangingTriangles, 0);
  EXPECT_EQ(r.DegenerateTriangles, 0);
  ExpectCleanCut(r, FoldAndBumpTube::Length);
  for (std::size_t i = 0; i < r.Sources.size(); ++i)
  {
    if (r.Sources[i].A % 252 == 10)
    {
      EXPECT_TRUE(r.Sheet.Points(i, 1) == 0.0 || r.Sheet.Points(i, 1) == r.Width);
    }
  }
}

TEST(Flatten, SharpBendHasNoFoldOver)
{
  // Bend radius twice the tube radius: the inner wall is one tube radius from the bend's centre.
  const double radius = 10.0, bend = 2.0 * radius;
  const SampledCurve curve = UBendCurve(30.0, bend, 0.5);
  std::vector<int> ring;
  const TriangleMesh mesh = TubeMesh(
    curve, UniformAngles(96, 0.01), [&](int, double) { return radius; }, &ring);
  for (const int stride : { 1, 2, 10 }) // centerline every 0.5, 1 and 5 mm
  {
    FlattenOptions options;
    options.CutAngle = M_PI / 2; // the cut runs along the outside of the bend
    const FlattenResult r = FlattenTube(mesh, ToCenterline(curve, stride), options);
    char name[64];
    std::snprintf(name, sizeof name, "U-bend 2r, centerline every %.1f mm", 0.5 * stride);
    PrintDistortion(name, r);
    EXPECT_EQ(r.FoldedTriangles, 0);
    EXPECT_EQ(r.OverhangingTriangles, 0);
    EXPECT_EQ(r.DegenerateTriangles, 0);
    ExpectSourcesConsistent(mesh, r);
    ExpectCleanCut(r, curve.S.back());
    // Each ring lies in a normal plane of the curve: the sheet puts it at x = s.
    double worst = 0.0;
    for (std::size_t i = 0; i < r.Sources.size(); ++i)
    {
      if (r.Sources[i].A == r.Sources[i].B)
      {
        worst = std::max(worst, std::abs(r.Sheet.Points(i, 0) - curve.S[ring[r.Sources[i].A]]));
      }
    }
    std::printf("[ %s ] largest |x - s| of a ring vertex: %.4f mm\n", name, worst);
    // Exact where the rings sit on centerline samples; between samples the piecewise-linear
    // centerline shifts s by an amount of second order in the sample spacing.
    EXPECT_LE(worst, stride == 1 ? 1e-6 : (stride == 2 ? 0.1 : 1.0));
    // Outer wall stretched, inner compressed by about (R_b +- r) / R_b in x.
    EXPECT_GT(r.EdgeLengthRatio.Maximum, 1.3);
    EXPECT_LT(r.EdgeLengthRatio.Minimum, 0.8);
    EXPECT_EQ(r.RegularisedSamples, 0); // sweep ratio r / R_b = 0.5: no plane needs tilting
    EXPECT_NEAR(r.SweepRatioBefore, 0.5, 0.02);
    if (stride == 1)
    {
      // AxialStretch: a wall line parallel to the bend's axis at distance d from the bend's
      // centre is d / R_b times as long as the centerline there, so x stretches it by R_b / d
      // (2 on the inner wall, 2/3 on the outer); 1 on the straight legs.
      const Eigen::Vector3d centre(bend, 0.0, 30.0);
      double worstArc = 0.0, worstStraight = 0.0;
      int arcVertices = 0;
      for (Eigen::Index v = 0; v < mesh.NumberOfPoints(); ++v)
      {
        const double s = curve.S[ring[v]];
        const Eigen::Vector3d p = mesh.Points.row(v).transpose();
        if (s > 30.0 + 1.0 && s < 30.0 + M_PI * bend - 1.0)
        {
          const double d = std::hypot(p.x() - centre.x(), p.z() - centre.z());
          worstArc = std::max(worstArc, std::abs(r.AxialStretch[v] / (bend / d) - 1.0));
          ++arcVertices;
        }
        else if (s < 29.0 || s > 31.0 + M_PI * bend)
        {
          worstStraight = std::max(worstStraight, std::abs(r.AxialStretch[v] - 1.0));
        }
        EXPECT_NEAR(r.CircumferentialStretch[v], r.ReferenceRadius / r.Radius[v], 1e-12);
      }
      std::printf("[ %s ] AxialStretch vs R_b / d: worst relative error %.4f on the arc (%d "
                  "vertices), %.2g on the legs\n",
        name, worstArc, arcVertices, worstStraight);
      EXPECT_GT(arcVertices, 1000);
      EXPECT_LT(worstArc, 0.01);
      EXPECT_LT(worstStraight, 1e-9);
    }
  }
}

TEST(Flatten, KinkedCenterlineDoesNotFoldTheSheet)
{
  // The U-bend tube of SharpBendHasNoFoldOver with a centerline that has a kink in the bend:
  // moved by a 0.6 mm Gaussian bump (sigma 1.5 mm) towards the bend's centre, as a computed
  // centerline's tangent can turn sharply at a fold or polyp. Its normal planes then cross
  // inside the tube (the bump's curvature, about 0.6 / 1.5^2 on top of 1 / 20, brings the
  // crossing within the tube's radius): with the given tangents the sheet folds over there;
  // with the planes regularised it does not, and the sheet hardly changes elsewhere.
  const double radius = 10.0, bend = 2.0 * radius;
  const SampledCurve curve = UBendCurve(30.0, bend, 0.5);
  const TriangleMesh mesh =
    TubeMesh(curve, UniformAngles(96, 0.01), [&](int, double) { return radius; });
  std::vector<Eigen::Vector3d> points = curve.Points;
  const double sKink = 30.0 + 0.5 * M_PI * bend;
  const Eigen::Vector3d centre(bend, 0.0, 30.0);
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const double u = (curve.S[i] - sKink) / 1.5;
    const Eigen::Vector3d towardsCentre = (centre - points[i]).normalized();
    points[i] += 0.6 * std::exp(-0.5 * u * u) * towardsCentre;
  }
  FlattenCenterline kinked;
  kinked.Points = points;
  kinked.Frames = RotationMinimizingFrames(points, Eigen::Vector3d::UnitY());

  FlattenOptions asGiven;
  asGiven.CutAngle = M_PI / 2;
  asGiven.SweepLimit = 0.0;
  const FlattenResult folded = FlattenTube(mesh, kinked, asGiven);
  PrintDistortion("U-bend 2r, kinked centerline, planes as given", folded);
  EXPECT_GT(folded.SweepRatioBefore, 1.0);
  EXPECT_EQ(folded.RegularisedSamples, 0);
  EXPECT_GT(folded.FoldedTriangles, 0);

  FlattenOptions regularised;
  regularised.CutAngle = M_PI / 2;
  const FlattenResult r = FlattenTube(mesh, kinked, regularised);
  PrintDistortion("U-bend 2r, kinked centerline, planes regularised", r);
  EXPECT_GT(r.RegularisedSamples, 0);
  EXPECT_LE(r.SweepRatioAfter, regularised.SweepLimit);
  EXPECT_EQ(r.FoldedTriangles, 0);
  EXPECT_EQ(r.OverhangingTriangles, 0);
  EXPECT_EQ(r.DegenerateTriangles, 0);
  ExpectSourcesConsistent(mesh, r);
  // Only the planes near the kink move (the bump spans +-4.5 mm = 9 samples each way).
  EXPECT_LT(r.RegularisedSamples, 60);
  int moved = 0;
  for (Eigen::Index v = 0; v < mesh.NumberOfPoints(); ++v)
  {
    const double s = folded.ArcLength[v];
    if (std::abs(s - sKink) > 20.0)
    {
      moved += std::abs(r.ArcLength[v] - s) > 1e-9 || std::abs(r.Angle[v] - folded.Angle[v]) > 1e-9;
    }
  }
  EXPECT_EQ(moved, 0) << "vertices far from the kink changed";
  // Flags agree with the counts.
  int flaggedFolded = 0, flaggedOverhang = 0;
  for (const std::uint8_t f : folded.TriangleFlags)
  {
    flaggedFolded += (f & SheetTriangleFoldedOver) != 0;
    flaggedOverhang += (f & SheetTriangleOverhang) != 0;
  }
  EXPECT_EQ(flaggedFolded, folded.FoldedTriangles);
  EXPECT_EQ(flaggedOverhang, folded.OverhangingTriangles);
}

TEST(Flatten, OverhangIsNotFoldOver)
{
  // A straight tube (radius 10) with a ring-shaped bulge whose profile is more than half a
  // circle: a circle of radius 3 centred 1.5 mm inside the wall, so near its base the wall
  // runs back against the axis (like a polyp's rim, which meets the wall at a right angle,
  // only more so). The surface is embedded and the straight tube's coordinates are a
  // one-to-one map, so nothing folds over; but the sheet is not a height field over (x, y)
  // at the undercut: those triangles overhang.
  const double radius = 10.0, b = 3.0, c = 1.5, s0 = 30.0, length = 60.0;
  const double psiMax = std::acos(-c / b); // where the circle meets the wall, 120 deg
  std::vector<double> ringS, ringRho;
  auto addWall = [&](double from, double to)
  {
    const int steps = static_cast<int>(std::ceil((to - from) / 0.25));
    for (int k = ringS.empty() ? 0 : 1; k <= steps; ++k)
    {
      ringS.push_back(from + (to - from) * k / steps);
      ringRho.push_back(radius);
    }
  };
  addWall(0.0, s0 - b * std::sin(psiMax));
  const int arcSteps = static_cast<int>(std::ceil(2.0 * psiMax * b / 0.25));
  for (int k = 1; k < arcSteps; ++k)
  {
    const double psi = -psiMax + 2.0 * psiMax * k / arcSteps;
    ringS.push_back(s0 + b * std::sin(psi));
    ringRho.push_back(radius - c - b * std::cos(psi));
  }
  ringS.push_back(s0 + b * std::sin(psiMax));
  ringRho.push_back(radius);
  addWall(s0 + b * std::sin(psiMax), length);
  SampledCurve rings;
  for (const double s : ringS)
  {
    rings.Points.emplace_back(0.0, 0.0, s);
    rings.Frames.push_back(
      { Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY() });
  }
  const TriangleMesh mesh =
    TubeMesh(rings, UniformAngles(120, 0.01), [&](int i, double) { return ringRho[i]; });
  const SampledCurve axis = StraightCurve(length, 0.5);
  const FlattenResult r = FlattenTube(mesh, ToCenterline(axis));
  PrintDistortion("tube with an undercut ring", r);
  EXPECT_EQ(r.FoldedTriangles, 0);
  EXPECT_EQ(r.DegenerateTriangles, 0);
  // The undercut: the rings between psi = 90 and 120 deg on both sides, two triangles per
  // quad and 120 quads around (plus the cut's split triangles).
  int undercut = 0;
  for (std::size_t i = 0; i + 1 < ringS.size(); ++i)
  {
    undercut += ringS[i + 1] < ringS[i];
  }
  EXPECT_GE(undercut, 10);
  EXPECT_GE(r.OverhangingTriangles, 2 * 120 * undercut);
  EXPECT_LE(r.OverhangingTriangles, 2 * 120 * undercut + 8 * undercut);
  EXPECT_EQ(r.RegularisedSamples, 0);
}

TEST(Flatten, CloseHelixTurnsStayLocal)
{
  // Two turns of a helix whose turns are 18 mm apart around a tube of radius 8: each vertex
  // must take its own turn's arc length.
  const SampledCurve curve = HelixCurve(25.0, 18.0, 2.0, 0.5);
  std::vector<int> ring;
  const TriangleMesh mesh = TubeMesh(
    curve, UniformAngles(64, 0.05), [](int, double) { return 8.0; }, &ring);
  const FlattenResult r = FlattenTube(mesh, ToCenterline(curve));
  PrintDistortion("helix", r);
  EXPECT_EQ(r.FoldedTriangles, 0);
  EXPECT_EQ(r.OverhangingTriangles, 0);
  double worst = 0.0;
  for (std::size_t i = 0; i < r.Sources.size(); ++i)
  {
    if (r.Sources[i].A == r.Sources[i].B)
    {
      worst = std::max(worst, std::abs(r.Sheet.Points(i, 0) - curve.S[ring[r.Sources[i].A]]));
    }
  }
  EXPECT_LE(worst, 1e-6);
  ExpectCleanCut(r, curve.S.back());
}

TEST(Flatten, CenterlineWithoutFramesOrArcLength)
{
  const FoldAndBumpTube tube;
  FlattenCenterline line;
  line.Points = ToCenterline(tube.Curve, 8).Points;
  const FlattenResult r = FlattenTube(tube.Mesh, line);
  EXPECT_EQ(r.FoldedTriangles, 0);
  EXPECT_EQ(r.OverhangingTriangles, 0);
  ExpectCleanCut(r, FoldAndBumpTube::Length);
  EXPECT_NEAR(r.ReferenceRadius, FoldAndBumpTube::Radius, 1e-9);
}

TEST(Flatten, BadInputsGiveClearErrors)
{
  const FoldAndBumpTube tube;
  const FlattenCenterline line = ToCenterline(tube.Curve, 4);

  // Centerline with fewer than two points; repeated points; mismatched arrays.
  FlattenCenterline one;
  one.Points = { Eigen::Vector3d::Zero() };
  ExpectErrorMentioning([&] { FlattenTube(tube.Mesh, one); }, "at least two");
  FlattenCenterline repeated = line;
  repeated.Points[3] = repeated.Points[2];
  ExpectErrorMentioning([&] { FlattenTube(tube.Mesh, repeated); }, "coincide");
  FlattenCenterline badFrames = line;
  badFrames.Frames.pop_back();
  ExpectErrorMentioning([&] { FlattenTube(tube.Mesh, badFrames); }, "frame");
  // Found by the fuzzer: arc lengths near 1e170 gave sheet points beyond 1e15 mm.
  FlattenCenterline hugeArcLength = line;
  hugeArcLength.ArcLength.clear();
  for (std::size_t j = 0; j < hugeArcLength.Points.size(); ++j)
  {
    hugeArcLength.ArcLength.push_back(1e170 * static_cast<double>(j + 1));
  }
  ExpectErrorMentioning([&] { FlattenTube(tube.Mesh, hugeArcLength); }, "within 1e15 mm");
  FlattenCenterline farAway = line;
  farAway.Points[1].x() = 1e20;
  ExpectErrorMentioning([&] { FlattenTube(tube.Mesh, farAway); }, "beyond 1e15 mm");

  // Empty and invalid surfaces.
  ExpectErrorMentioning([&] { FlattenTube(TriangleMesh(), line); }, "empty");
  TriangleMesh broken = tube.Mesh;
  broken.Triangles(5, 1) = static_cast<int>(broken.NumberOfPoints()) + 3;
  ExpectErrorMentioning([&] { FlattenTube(broken, line); }, "invalid");

  // A closed sphere around the centerline.
  TriangleMesh sphere;
  {
    const int rings = 20, segments = 32;
    sphere.Points.resize((rings - 1) * segments + 2, 3);
    for (int i = 1; i < rings; ++i)
      for (int j = 0; j < segments; ++j)
      {
        const double a = M_PI * i / rings, b = 2 * M_PI * j / segments;
        sphere.Points.row((i - 1) * segments + j) << 10 * std::sin(a) * std::cos(b),
          10 * std::sin(a) * std::sin(b), 40 + 10 * std::cos(a);
      }
    const int north = (rings - 1) * segments, south = north + 1;
    sphere.Points.row(north) << 0, 0, 50;
    sphere.Points.row(south) << 0, 0, 30;
    std::vector<std::array<int, 3>> tris;
    for (int j = 0; j < segments; ++j)
    {
      const int j1 = (j + 1) % segments;
      tris.push_back({ { north, j1, j } });
      tris.push_back({ { south, (rings - 2) * segments + j, (rings - 2) * segments + j1 } });
      for (int i = 0; i + 2 < rings; ++i)
      {
        tris.push_back({ { i * segments + j, i * segments + j1, (i + 1) * segments + j1 } });
        tris.push_back({ { i * segments + j, (i + 1) * segments + j1, (i + 1) * segments + j } });
      }
    }
    sphere.Triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (std::size_t t = 0; t < tris.size(); ++t)
    {
      sphere.Triangles.row(static_cast<Eigen::Index>(t)) << tris[t][0], tris[t][1], tris[t][2];
    }
  }
  ExpectErrorMentioning([&] { FlattenTube(sphere, line); }, "closed");

  // A flat sheet beside the centerline.
  TriangleMesh sheet;
  {
    const int nx = 41, ny = 21;
    sheet.Points.resize(nx * ny, 3);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        sheet.Points.row(j * nx + i) << -20 + 40.0 * j / (ny - 1), -15.0, 80.0 * i / (nx - 1);
    sheet.Triangles.resize(2 * (nx - 1) * (ny - 1), 3);
    int t = 0;
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i)
      {
        const int a = j * nx + i;
        sheet.Triangles.row(t++) << a, a + 1, a + nx + 1;
        sheet.Triangles.row(t++) << a, a + nx + 1, a + nx;
      }
  }
  ExpectErrorMentioning([&] { FlattenTube(sheet, line); }, "not a tube");

  // The centerline far from (outside) the tube.
  FlattenCenterline far = line;
  for (auto& p : far.Points)
  {
    p += Eigen::Vector3d(100.0, 0.0, 0.0);
  }
  ExpectErrorMentioning([&] { FlattenTube(tube.Mesh, far); }, "far from it");

  // One end capped by a fan from a ring vertex: a cap triangle surrounds the centerline. (The
  // apex is the rim node theta_c + alpha, which has no vertex exactly opposite it; otherwise
  // the axis would pass through a fan edge.)
  TriangleMesh capped = tube.Mesh;
  {
    const int nt = 252, apex = 16;
    const Eigen::Index old = capped.NumberOfTriangles();
    capped.Triangles.conservativeResize(old + nt - 2, 3);
    for (int j = 1; j + 1 < nt; ++j)
    {
      capped.Triangles.row(old + j - 1) << apex, (apex + j + 1) % nt, (apex + j) % nt;
    }
  }
  ExpectErrorMentioning([&] { FlattenTube(capped, line); }, "surrounds the centerline");
}

TEST(Flatten, ProgressCanAbort)
{
  const FoldAndBumpTube tube;
  FlattenOptions options;
  int calls = 0;
  options.Progress = [&](double)
  {
    ++calls;
    return true;
  };
  const FlattenResult full = FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options);
  EXPECT_FALSE(full.Aborted);
  EXPECT_GE(calls, 60) << "about 64 reports over the walk, even on a small tube";
  options.Progress = [](double f) { return f < 0.5; };
  const FlattenResult aborted = FlattenTube(tube.Mesh, ToCenterline(tube.Curve), options);
  EXPECT_TRUE(aborted.Aborted);
  EXPECT_EQ(aborted.Sheet.NumberOfPoints(), 0);
}

namespace
{

/// A straight tube of radius 10 mm, rings 0.5 mm apart from z = 0 to 60 mm, 96 vertices
/// around, with ragged ends: the column at angle theta starts at ring round(4 + 4 sin theta)
/// and ends round(3 - 3 cos theta) rings before the last, so the full circumference is
/// present from z = 4 mm (theta = pi / 2) to z = 57 mm (theta = pi).
struct RaggedTube
{
  static constexpr double Radius = 10.0, Length = 60.0, Step = 0.5;
  static constexpr double FullFrom = 4.0, FullTo = 57.0;
  static constexpr int Around = 96;
  SampledCurve Curve;
  TriangleMesh Mesh;

  RaggedTube()
  {
    Curve = StraightCurve(Length, Step);
    const int rings = static_cast<int>(Curve.Points.size());
    const TriangleMesh full =
      TubeMesh(Curve, UniformAngles(Around), [](int, double) { return Radius; });
    const auto first = [](int j)
    { return static_cast<int>(std::lround(4.0 + 4.0 * std::sin(2 * M_PI * j / Around))); };
    const auto last = [&](int j) {
      return rings - 1 - static_cast<int>(std::lround(3.0 - 3.0 * std::cos(2 * M_PI * j / Around)));
    };
    // TubeMesh makes the two triangles of quad (ring i, column j) at rows 2 (i Around + j).
    std::vector<std::array<int, 3>> kept;
    std::vector<int> newIndex(full.NumberOfPoints(), -1);
    for (int i = 0; i + 1 < rings; ++i)
    {
      for (int j = 0; j < Around; ++j)
      {
        const int j1 = (j + 1) % Around;
        if (i < std::max(first(j), first(j1)) || i + 1 > std::min(last(j), last(j1)))
        {
          continue;
        }
        for (int k = 0; k < 2; ++k)
        {
          const Eigen::Index t = 2 * (i * Around + j) + k;
          kept.push_back({ { full.Triangles(t, 0), full.Triangles(t, 1), full.Triangles(t, 2) } });
          for (int c = 0; c < 3; ++c)
          {
            newIndex[full.Triangles(t, c)] = 0;
          }
        }
      }
    }
    int n = 0;
    for (int& index : newIndex)
    {
      index = index == 0 ? n++ : -1;
    }
    Mesh.Points.resize(n, 3);
    for (Eigen::Index v = 0; v < full.NumberOfPoints(); ++v)
    {
      if (newIndex[v] >= 0)
      {
        Mesh.Points.row(newIndex[v]) = full.Points.row(v);
      }
    }
    Mesh.Triangles.resize(static_cast<Eigen::Index>(kept.size()), 3);
    for (std::size_t t = 0; t < kept.size(); ++t)
    {
      Mesh.Triangles.row(static_cast<Eigen::Index>(t)) << newIndex[kept[t][0]],
        newIndex[kept[t][1]], newIndex[kept[t][2]];
    }
  }
};

/// A flat sheet in (x, y): nx columns 1 mm apart, ny rows across a width of 20 mm.
TriangleMesh FlatSheet(int nx, int ny)
{
  TriangleMesh sheet;
  sheet.Points.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      sheet.Points.row(j * nx + i) << i, 20.0 * j / (ny - 1), 0.0;
    }
  }
  sheet.Triangles.resize(2 * (nx - 1) * (ny - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int a = j * nx + i;
      sheet.Triangles.row(t++) << a, a + 1, a + nx + 1;
      sheet.Triangles.row(t++) << a, a + nx + 1, a + nx;
    }
  }
  return sheet;
}

} // namespace

TEST(FlattenTrim, RaggedTubeKeepsTheFullCircumference)
{
  const RaggedTube tube;
  const FlattenResult whole = FlattenTube(tube.Mesh, ToCenterline(tube.Curve));
  ASSERT_FALSE(whole.Aborted);
  SheetTrimOptions options;
  options.Margin = 1.25; // the range's ends fall between rings
  const SheetTrimRange range = FullCircumferenceRange(whole.Sheet, options);
  EXPECT_NEAR(range.Start, RaggedTube::FullFrom + 1.25, 1e-9);
  EXPECT_NEAR(range.End, RaggedTube::FullTo - 1.25, 1e-9);

  // Which triangles: those with every corner in the range; the points they use, in order.
  const SheetSubset subset = TrianglesWithin(whole.Sheet, range);
  const auto inside = [&](int v)
  { return whole.Sheet.Points(v, 0) >= range.Start && whole.Sheet.Points(v, 0) <= range.End; };
  std::size_t next = 0;
  for (Eigen::Index t = 0; t < whole.Sheet.NumberOfTriangles(); ++t)
  {
    const bool kept = next < subset.Triangles.size() && subset.Triangles[next] == t;
    next += kept ? 1 : 0;
    const int a = whole.Sheet.Triangles(t, 0), b = whole.Sheet.Triangles(t, 1),
              c = whole.Sheet.Triangles(t, 2);
    EXPECT_EQ(kept, inside(a) && inside(b) && inside(c)) << "triangle " << t;
  }
  EXPECT_EQ(next, subset.Triangles.size());
  EXPECT_TRUE(std::is_sorted(subset.Points.begin(), subset.Points.end()));

  // Rings 11 to 111 (z = 5.5 to 55.5 mm) stay: 100 bands of 2 x 96 triangles, 101 rings of
  // 96 points plus each ring's copy on the cut.
  FlattenResult trimmed = whole;
  const SheetTrimRange kept = TrimSheetEnds(trimmed, options);
  EXPECT_EQ(kept.Start, range.Start);
  EXPECT_EQ(kept.End, range.End);
  EXPECT_EQ(trimmed.Sheet.NumberOfTriangles(), 100 * 2 * RaggedTube::Around);
  EXPECT_EQ(trimmed.Sheet.NumberOfPoints(), 101 * (RaggedTube::Around + 1));
  EXPECT_LT(trimmed.Sheet.NumberOfTriangles(), whole.Sheet.NumberOfTriangles());

  // Re-indexed: every point keeps its own values, every triangle its corners and flags.
  const Eigen::Index np = trimmed.Sheet.NumberOfPoints();
  ASSERT_EQ(trimmed.ArcLength.size(), static_cast<std::size_t>(np));
  ASSERT_EQ(trimmed.Sources.size(), static_cast<std::size_t>(np));
  ASSERT_EQ(trimmed.OriginalCoordinates.rows(), np);
  ASSERT_EQ(
    trimmed.TriangleFlags.size(), static_cast<std::size_t>(trimmed.Sheet.NumberOfTriangles()));
  for (Eigen::Index v = 0; v < np; ++v)
  {
    const int old = subset.Points[v];
    EXPECT_EQ(trimmed.Sheet.Points.row(v), whole.Sheet.Points.row(old));
    EXPECT_EQ(trimmed.ArcLength[v], whole.ArcLength[old]);
    EXPECT_EQ(trimmed.Angle[v], whole.Angle[old]);
    EXPECT_EQ(trimmed.Radius[v], whole.Radius[old]);
    EXPECT_EQ(trimmed.AxialStretch[v], whole.AxialStretch[old]);
    EXPECT_EQ(trimmed.CircumferentialStretch[v], whole.CircumferentialStretch[old]);
    EXPECT_EQ(trimmed.OriginalCoordinates.row(v), whole.OriginalCoordinates.row(old));
    EXPECT_EQ(trimmed.Sources[v].A, whole.Sources[old].A);
    EXPECT_NEAR(trimmed.Sheet.Points(v, 0), trimmed.OriginalCoordinates(v, 2), 1e-9) << "x = z";
  }
  for (Eigen::Index t = 0; t < trimmed.Sheet.NumberOfTriangles(); ++t)
  {
    const Eigen::Index old = subset.Triangles[t];
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_EQ(subset.Points[trimmed.Sheet.Triangles(t, c)], whole.Sheet.Triangles(old, c));
    }
    EXPECT_EQ(trimmed.TriangleFlags[t], whole.TriangleFlags[old]);
  }
  EXPECT_TRUE(ValidateTriangleMesh(trimmed.Sheet).Ok);

  // The ends are straight now: trimming again without a margin keeps the outer rings.
  SheetTrimOptions none;
  none.Margin = 0.0;
  const SheetTrimRange again = FullCircumferenceRange(trimmed.Sheet, none);
  EXPECT_NEAR(again.Start, 5.5, 1e-9);
  EXPECT_NEAR(again.End, 55.5, 1e-9);
}

TEST(FlattenTrim, BadSheetsGiveClearErrors)
{
  const RaggedTube tube;
  const FlattenResult whole = FlattenTube(tube.Mesh, ToCenterline(tube.Curve));
  SheetTrimOptions options;
  options.Margin = 25.0; // 4 + 25 to 57 - 25 mm: 3 mm
  ExpectErrorMentioning(
    [&] { FullCircumferenceRange(whole.Sheet, options); }, "less than 10 mm of the colon");
  ExpectErrorMentioning(
    [&] { FullCircumferenceRange(whole.Sheet, options); }, "turn Trim Ends off");
  options.Margin = -1.0;
  ExpectErrorMentioning([&] { FullCircumferenceRange(whole.Sheet, options); }, "Trim Margin");

  // One row of triangles across the width: every boundary point is on a long edge.
  ExpectErrorMentioning([] { FullCircumferenceRange(FlatSheet(31, 2)); }, "no open ends");
  // The end at x = 30 mm closed off by a fan to the corner (40, 0): only x = 0 is open.
  TriangleMesh oneEnd = FlatSheet(31, 5);
  {
    const int corner = static_cast<int>(oneEnd.NumberOfPoints());
    const Eigen::Index nt = oneEnd.NumberOfTriangles();
    oneEnd.Points.conservativeResize(corner + 1, 3);
    oneEnd.Points.row(corner) << 40.0, 0.0, 0.0;
    oneEnd.Triangles.conservativeResize(nt + 4, 3);
    for (int j = 0; j < 4; ++j)
    {
      oneEnd.Triangles.row(nt + j) << j * 31 + 30, corner, (j + 1) * 31 + 30;
    }
  }
  ExpectErrorMentioning([&] { FullCircumferenceRange(oneEnd); }, "only one open end");

  // A tube of two rings 60 mm apart: the range is long enough but holds no whole triangle.
  const SampledCurve coarse = StraightCurve(60.0, 60.0);
  FlattenResult twoRings = FlattenTube(
    TubeMesh(coarse, UniformAngles(96), [](int, double) { return 10.0; }), ToCenterline(coarse));
  ExpectErrorMentioning([&] { TrimSheetEnds(twoRings); }, "no triangle of the sheet");
}

TEST(FlattenTrim, APieceCutOffAtACornerIsDropped)
{
  // A flat sheet 0 .. 30 mm and, in the range, two triangles that share no point with it (as a
  // ragged end leaves at a corner): TrianglesWithin keeps the sheet's piece alone.
  TriangleMesh sheet = FlatSheet(31, 11);
  const Eigen::Index points = sheet.Points.rows(), triangles = sheet.Triangles.rows();
  sheet.Points.conservativeResize(points + 4, 3);
  sheet.Points.row(points) << 10.0, 25.0, 0.0;
  sheet.Points.row(points + 1) << 11.0, 25.0, 0.0;
  sheet.Points.row(points + 2) << 10.0, 26.0, 0.0;
  sheet.Points.row(points + 3) << 11.0, 26.0, 0.0;
  sheet.Triangles.conservativeResize(triangles + 2, 3);
  sheet.Triangles.row(triangles) << points, points + 1, points + 3;
  sheet.Triangles.row(triangles + 1) << points, points + 3, points + 2;
  const SheetSubset subset = TrianglesWithin(sheet, SheetTrimRange{ 5.0, 25.0 });
  EXPECT_EQ(subset.Triangles.size(), static_cast<std::size_t>(20 * 10 * 2));
  for (const int t : subset.Triangles)
  {
    EXPECT_LT(t, triangles);
  }
  EXPECT_EQ(subset.Points.size(), static_cast<std::size_t>(21 * 11));
}
