#include "FoldPhantom.h"
#include "SanitizerBuild.h"
#include "TestHelpers.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{
constexpr double Pi = 3.14159265358979323846;

Eigen::Vector3d Point(const FoldPhantom& p, Eigen::Index v)
{
  return p.Mesh.Points.row(v).transpose();
}

Eigen::Vector3d PolypCenter(const FoldPhantomSpec& spec, const PolypSpec& polyp)
{
  return { polyp.CenterX, polyp.CenterY, FoldPhantomHeight(spec, polyp.CenterX, polyp.CenterY) };
}

/// A custom phantom with a partial fold and a polyp on its tapered part, besides the presets.
FoldPhantomSpec MixedFoldsSpec()
{
  FoldPhantomSpec spec{ 60.0, 60.0, 0.5, {}, {} };
  spec.Folds.push_back(FoldSpec{ 10.0, 16.0, 4.0, 1.0 / 3.0, 30.0 });
  spec.Folds.push_back(FoldSpec{ 35.0, 14.0, 3.0, 1.0, -1.0 });
  spec.Polyps.push_back(PolypSpec{ 18.0, 22.0, 3.0 }); // on the first fold's taper
  spec.Polyps.push_back(PolypSpec{ 42.0, 40.0, 3.5 }); // on the second fold's crest
  spec.Polyps.push_back(PolypSpec{ 10.0, 48.0, 4.0 }); // on the flat wall
  return spec;
}

std::vector<FoldPhantomSpec> AllSpecs()
{
  return { PaperFig2aSpec(), PaperFig2dSpec(), PartialFoldSpec(), MixedFoldsSpec() };
}

struct Quality
{
  double MinAngleDegrees = 180.0;
  double MaxAspectRatio =
    0.0; ///< longest edge / shortest altitude-based measure: l_max^2 / (2 A) * sqrt(3)/2
  double MinArea = std::numeric_limits<double>::max();
};

Quality MeasureQuality(const TriangleMesh& mesh)
{
  Quality q;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    std::array<Eigen::Vector3d, 3> p;
    for (int c = 0; c < 3; ++c)
    {
      p[c] = mesh.Points.row(mesh.Triangles(t, c)).transpose();
    }
    double longest = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      const Eigen::Vector3d a = p[(c + 1) % 3] - p[c], b = p[(c + 2) % 3] - p[c];
      const double angle = std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / Pi;
      q.MinAngleDegrees = std::min(q.MinAngleDegrees, angle);
      longest = std::max(longest, a.norm());
    }
    const double area = TriangleArea(mesh, t);
    q.MinArea = std::min(q.MinArea, area);
    // 1 for an equilateral triangle.
    q.MaxAspectRatio = std::max(q.MaxAspectRatio, longest * longest * std::sqrt(3.0) / 4.0 / area);
  }
  return q;
}

using Edge = std::pair<int, int>;

std::map<Edge, int> EdgeUse(const TriangleMesh& mesh)
{
  std::map<Edge, int> use;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int a = mesh.Triangles(t, c), b = mesh.Triangles(t, (c + 1) % 3);
      ++use[{ std::min(a, b), std::max(a, b) }];
    }
  }
  return use;
}

/// Fewest edges between a and b on paths that stay on vertices with the given FeatureId.
int EdgeDistanceWithin(const FoldPhantom& p, int from, int to, int featureId)
{
  std::vector<std::vector<int>> neighbours(p.Mesh.NumberOfPoints());
  for (Eigen::Index t = 0; t < p.Mesh.NumberOfTriangles(); ++t)
  {
    for (int c = 0; c < 3; ++c)
    {
      neighbours[p.Mesh.Triangles(t, c)].push_back(p.Mesh.Triangles(t, (c + 1) % 3));
      neighbours[p.Mesh.Triangles(t, (c + 1) % 3)].push_back(p.Mesh.Triangles(t, c));
    }
  }
  std::vector<int> distance(p.Mesh.NumberOfPoints(), -1);
  std::queue<int> queue;
  distance[from] = 0;
  queue.push(from);
  while (!queue.empty())
  {
    const int v = queue.front();
    queue.pop();
    for (int w : neighbours[v])
    {
      if (distance[w] < 0 && p.FeatureId[w] == featureId)
      {
        distance[w] = distance[v] + 1;
        queue.push(w);
      }
    }
  }
  return distance[to];
}
} // namespace

TEST(FoldPhantom, EveryVertexLiesOnTheAnalyticSurface)
{
  for (const FoldPhantomSpec& spec : AllSpecs())
  {
    const FoldPhantom p = GenerateFoldPhantom(spec);
    const int nf = static_cast<int>(spec.Folds.size());
    double worstWall = 0.0, worstSphere = 0.0, worstRim = 0.0;
    const auto use = EdgeUse(p.Mesh);
    std::vector<bool> touchesWall(p.Mesh.NumberOfPoints(), false);
    for (const auto& [edge, count] : use)
    {
      if (p.FeatureType[edge.first] != FeaturePolyp)
        touchesWall[edge.second] = true;
      if (p.FeatureType[edge.second] != FeaturePolyp)
        touchesWall[edge.first] = true;
    }
    for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
    {
      const Eigen::Vector3d x = Point(p, v);
      const double wallError = std::abs(x.z() - FoldPhantomHeight(spec, x.x(), x.y()));
      if (p.FeatureType[v] == FeaturePolyp)
      {
        const PolypSpec& polyp = spec.Polyps[p.FeatureId[v] - nf - 1];
        worstSphere =
          std::max(worstSphere, std::abs((x - PolypCenter(spec, polyp)).norm() - polyp.Radius));
        if (touchesWall[v]) // the rim is on the wall too
          worstRim = std::max(worstRim, wallError);
      }
      else
      {
        worstWall = std::max(worstWall, wallError);
      }
    }
    EXPECT_LE(worstWall, 1e-12);
    EXPECT_LE(worstSphere, 1e-9);
    EXPECT_LE(worstRim, 1e-9);
  }
}

TEST(FoldPhantom, FoldCrestHeightAndPolypApexMatchTheSpec)
{
  for (const FoldPhantomSpec& spec : { PaperFig2aSpec(), PaperFig2dSpec() })
  {
    const FoldPhantom p = GenerateFoldPhantom(spec);
    double crest = 0.0;
    std::vector<double> apex(spec.Polyps.size(), -1e9), lowest(spec.Polyps.size(), 1e9);
    for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
    {
      if (p.FeatureType[v] == FeatureFold)
        crest = std::max(crest, p.Mesh.Points(v, 2));
      if (p.FeatureType[v] == FeaturePolyp)
      {
        const int k = p.FeatureId[v] - 2;
        apex[k] = std::max(apex[k], p.Mesh.Points(v, 2));
        lowest[k] = std::min(lowest[k], p.Mesh.Points(v, 2));
      }
    }
    EXPECT_NEAR(crest, spec.Folds[0].Height, 1e-12);
    for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
    {
      const Eigen::Vector3d c = PolypCenter(spec, spec.Polyps[k]);
      EXPECT_NEAR(apex[k] - c.z(), spec.Polyps[k].Radius, 1e-12);
    }
    // The flat polyp is an exact hemisphere: its rim is at the wall's height 0.
    EXPECT_NEAR(lowest[0], 0.0, 1e-12);
  }
  // On the crest the sphere reaches past its equator; on the side its rim is tilted.
  const FoldPhantomSpec a = PaperFig2aSpec(), d = PaperFig2dSpec();
  const FoldPhantom pa = GenerateFoldPhantom(a), pd = GenerateFoldPhantom(d);
  double crestLowest = 1e9, sideLowest = 1e9, sideHighestRim = -1e9;
  const auto useD = EdgeUse(pd.Mesh);
  for (Eigen::Index v = 0; v < pa.Mesh.NumberOfPoints(); ++v)
    if (pa.FeatureId[v] == 3)
      crestLowest = std::min(crestLowest, pa.Mesh.Points(v, 2));
  for (const auto& [edge, count] : useD)
  {
    for (int v : { edge.first, edge.second })
    {
      const int other = v == edge.first ? edge.second : edge.first;
      if (pd.FeatureId[v] == 3 && pd.FeatureType[other] != FeaturePolyp) // rim vertex
      {
        sideLowest = std::min(sideLowest, pd.Mesh.Points(v, 2));
        sideHighestRim = std::max(sideHighestRim, pd.Mesh.Points(v, 2));
      }
    }
  }
  EXPECT_LT(crestLowest, PolypCenter(a, a.Polyps[1]).z() - 0.5);
  EXPECT_GT(sideHighestRim - sideLowest, 3.0); // tilted rim: about 2 r sin(slope angle)
}

TEST(FoldPhantom, DefaultSpacingResolvesEveryPolyp)
{
  for (const FoldPhantomSpec& spec : { PaperFig2aSpec(), PaperFig2dSpec() })
  {
    const FoldPhantom p = GenerateFoldPhantom(spec);
    for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
    {
      const int id = static_cast<int>(spec.Folds.size() + 1 + k);
      int west = -1, east = -1;
      for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
      {
        if (p.FeatureId[v] != id)
          continue;
        if (west < 0 || p.Mesh.Points(v, 0) < p.Mesh.Points(west, 0))
          west = static_cast<int>(v);
        if (east < 0 || p.Mesh.Points(v, 0) > p.Mesh.Points(east, 0))
          east = static_cast<int>(v);
      }
      ASSERT_GE(west, 0);
      const int edges = EdgeDistanceWithin(p, west, east, id);
      std::cout << "polyp " << id << ": " << edges << " edges across its diameter\n";
      EXPECT_GE(edges, 20);
    }
  }
}

TEST(FoldPhantom, MeshIsAWellShapedManifoldWithoutDuplicates)
{
  for (const FoldPhantomSpec& spec : AllSpecs())
  {
    const FoldPhantom p = GenerateFoldPhantom(spec);
    const TriangleMesh& m = p.Mesh;
    const MeshCheck check = ValidateTriangleMesh(m, 1e-3 * spec.Spacing * spec.Spacing, true);
    EXPECT_TRUE(check.Ok) << check.Problem;

    const Quality q = MeasureQuality(m);
    std::cout << m.NumberOfPoints() << " vertices, " << m.NumberOfTriangles()
              << " triangles, min angle " << q.MinAngleDegrees << " deg, max aspect ratio "
              << q.MaxAspectRatio << ", min area " << q.MinArea << " mm^2\n";
    EXPECT_GT(q.MinAngleDegrees, 15.0);
    EXPECT_LT(q.MaxAspectRatio, 4.0);

    // A disc: interior edges in exactly two triangles, boundary edges only on the sheet's
    // border, and Euler characteristic 1 (no holes left around the polyps).
    const auto use = EdgeUse(m);
    const double tol = 1e-9;
    for (const auto& [edge, count] : use)
    {
      ASSERT_LE(count, 2);
      if (count == 1)
      {
        const Eigen::Vector3d a = Point(p, edge.first), b = Point(p, edge.second);
        const bool onBorder = (std::abs(a.x()) < tol && std::abs(b.x()) < tol) ||
          (std::abs(a.x() - spec.LengthX) < tol && std::abs(b.x() - spec.LengthX) < tol) ||
          (std::abs(a.y()) < tol && std::abs(b.y()) < tol) ||
          (std::abs(a.y() - spec.WidthY) < tol && std::abs(b.y() - spec.WidthY) < tol);
        EXPECT_TRUE(onBorder) << "open edge inside the sheet at " << a.transpose();
      }
    }
    EXPECT_EQ(
      m.NumberOfPoints() - static_cast<Eigen::Index>(use.size()) + m.NumberOfTriangles(), 1);

    // Every vertex is used, and no two vertices coincide.
    std::vector<bool> used(m.NumberOfPoints(), false);
    for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
      for (int c = 0; c < 3; ++c)
        used[m.Triangles(t, c)] = true;
    EXPECT_EQ(std::count(used.begin(), used.end(), false), 0);
    std::vector<std::array<double, 3>> sorted;
    for (Eigen::Index v = 0; v < m.NumberOfPoints(); ++v)
      sorted.push_back({ m.Points(v, 0), m.Points(v, 1), m.Points(v, 2) });
    std::sort(sorted.begin(), sorted.end());
    double shortestEdge = 1e9;
    for (const auto& [edge, count] : use)
      shortestEdge = std::min(shortestEdge, (Point(p, edge.first) - Point(p, edge.second)).norm());
    EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
    EXPECT_GT(shortestEdge, 0.2 * spec.Spacing);
  }
}

TEST(FoldPhantom, TrianglesFaceTheLumen)
{
  for (const FoldPhantomSpec& spec : AllSpecs())
  {
    const FoldPhantom p = GenerateFoldPhantom(spec);
    int flat = 0, wrong = 0;
    double leastAgreement = 1.0;
    for (Eigen::Index t = 0; t < p.Mesh.NumberOfTriangles(); ++t)
    {
      const int a = p.Mesh.Triangles(t, 0), b = p.Mesh.Triangles(t, 1), c = p.Mesh.Triangles(t, 2);
      const Eigen::Vector3d n =
        (Point(p, b) - Point(p, a)).cross(Point(p, c) - Point(p, a)).normalized();
      const Eigen::Vector3d vertexNormals =
        (p.Normals.row(a) + p.Normals.row(b) + p.Normals.row(c)).transpose();
      wrong += n.dot(vertexNormals) <= 0.0;
      leastAgreement = std::min(leastAgreement, n.dot(vertexNormals.normalized()));
      if (p.Mesh.Points(a, 2) == 0.0 && p.Mesh.Points(b, 2) == 0.0 && p.Mesh.Points(c, 2) == 0.0)
      {
        ++flat;
        EXPECT_NEAR(n.z(), 1.0, 1e-12);
      }
    }
    EXPECT_EQ(wrong, 0);
    // Each triangle is close to the surface's tangent plane (except along the polyps' rims,
    // where the surface has a crease and the vertex normals are averaged).
    std::cout << "least agreement of triangle and vertex normals: " << leastAgreement << "\n";
    EXPECT_GT(leastAgreement, 0.7);
    EXPECT_GT(flat, p.Mesh.NumberOfTriangles() / 4);
    for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
      ASSERT_NEAR(p.Normals.row(v).norm(), 1.0, 1e-12);
  }
}

TEST(FoldPhantom, LabelsAndFeatureRecords)
{
  for (const FoldPhantomSpec& spec : AllSpecs())
  {
    const FoldPhantom p = GenerateFoldPhantom(spec);
    const int nf = static_cast<int>(spec.Folds.size());
    const int np = static_cast<int>(spec.Polyps.size());
    ASSERT_EQ(p.FeatureId.size(), static_cast<std::size_t>(p.Mesh.NumberOfPoints()));
    ASSERT_EQ(p.FeatureType.size(), p.FeatureId.size());
    ASSERT_EQ(p.Features.size(), static_cast<std::size_t>(1 + nf + np));
    std::vector<int> count(1 + nf + np, 0);
    for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
    {
      const int id = p.FeatureId[v];
      ASSERT_GE(id, 0);
      ASSERT_LE(id, nf + np);
      ++count[id];
      const int type = id == 0 ? FeatureWall : (id <= nf ? FeatureFold : FeaturePolyp);
      ASSERT_EQ(p.FeatureType[v], type);
      const Eigen::Vector3d x = Point(p, v);
      if (type == FeaturePolyp)
        continue;
      // Outside polyps: a fold label exactly where that fold raises the wall.
      const double z = FoldPhantomHeight(spec, x.x(), x.y());
      if (type == FeatureFold)
      {
        const FoldSpec& f = spec.Folds[id - 1];
        EXPECT_GT(x.x(), f.Position);
        EXPECT_LT(x.x(), f.Position + f.Width);
        EXPECT_GT(z, 0.0);
      }
      else
      {
        EXPECT_EQ(z, 0.0) << "wall vertex on a fold at " << x.transpose();
      }
    }
    for (int id = 0; id <= nf + np; ++id)
    {
      EXPECT_GT(count[id], 100) << "feature " << id;
      EXPECT_EQ(p.Features[id].Id, id);
    }
    for (int k = 0; k < nf; ++k)
    {
      const FeatureRecord& r = p.Features[1 + k];
      const FoldSpec& f = spec.Folds[k];
      EXPECT_EQ(r.Type, FeatureFold);
      EXPECT_DOUBLE_EQ(r.X, f.Position + 0.5 * f.Width);
      EXPECT_DOUBLE_EQ(r.Width, f.Width);
      EXPECT_DOUBLE_EQ(r.Height, f.Height);
      EXPECT_DOUBLE_EQ(r.Extent, f.Extent);
      EXPECT_NEAR(r.CrestCurvature, f.Height * Pi * Pi / (f.Width * f.Width), 1e-15);
    }
    for (int k = 0; k < np; ++k)
    {
      const FeatureRecord& r = p.Features[1 + nf + k];
      EXPECT_EQ(r.Type, FeaturePolyp);
      EXPECT_DOUBLE_EQ(r.X, spec.Polyps[k].CenterX);
      EXPECT_DOUBLE_EQ(r.Y, spec.Polyps[k].CenterY);
      EXPECT_DOUBLE_EQ(r.Radius, spec.Polyps[k].Radius);
      EXPECT_DOUBLE_EQ(r.Width, 2.0 * spec.Polyps[k].Radius);
    }
  }
}

TEST(FoldPhantom, PartialFoldTapersSmoothlyToZero)
{
  const FoldPhantomSpec spec = MixedFoldsSpec();
  const FoldSpec& f = spec.Folds[0];
  const double span = f.Extent * spec.WidthY;
  const double low = f.CenterY - 0.5 * span, high = f.CenterY + 0.5 * span;
  const double taper = std::min(f.Width, 0.5 * span);
  const double xc = f.Position + 0.5 * f.Width;
  EXPECT_NEAR(FoldPhantomHeight(spec, xc, f.CenterY), f.Height, 1e-12); // the span's middle
  EXPECT_EQ(FoldPhantomHeight(spec, xc, low), 0.0);
  EXPECT_EQ(FoldPhantomHeight(spec, xc, high), 0.0);
  EXPECT_EQ(FoldPhantomHeight(spec, xc, low - 1.0), 0.0);
  EXPECT_EQ(FoldPhantomHeight(spec, xc, high + 1.0), 0.0);
  // Raised cosine: half height half-way along the ramp, and zero slope at both its ends (C1).
  EXPECT_NEAR(FoldPhantomHeight(spec, xc, low + 0.5 * taper), 0.5 * f.Height, 1e-12);
  const double e = 1e-4;
  EXPECT_LT(FoldPhantomHeight(spec, xc, low + e) / e, 1e-3);
  EXPECT_LT(std::abs(FoldPhantomHeight(spec, xc, low + taper) -
              FoldPhantomHeight(spec, xc, low + taper - e)) /
      e,
    1e-3);
  // The mesh follows it: nothing raised outside the span, and fold labels only inside it.
  const FoldPhantom p = GenerateFoldPhantom(spec);
  for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
  {
    const double x = p.Mesh.Points(v, 0), y = p.Mesh.Points(v, 1);
    if (p.FeatureType[v] != FeaturePolyp && x > f.Position && x < f.Position + f.Width &&
      (y <= low || y >= high))
    {
      EXPECT_EQ(p.Mesh.Points(v, 2), 0.0);
      EXPECT_NE(p.FeatureId[v], 1);
    }
    if (p.FeatureId[v] == 1)
    {
      EXPECT_GT(y, low);
      EXPECT_LT(y, high);
    }
  }
}

TEST(FoldPhantom, PartialFoldPresetIsFig2dWithAThirdOfTheFold)
{
  const FoldPhantomSpec spec = PartialFoldSpec(), d = PaperFig2dSpec();
  ASSERT_EQ(spec.Folds.size(), 1u);
  ASSERT_EQ(spec.Polyps.size(), 2u);
  const FoldSpec& f = spec.Folds[0];
  EXPECT_DOUBLE_EQ(f.Extent, 1.0 / 3.0);
  EXPECT_EQ(f.Position, d.Folds[0].Position);
  EXPECT_EQ(f.Width, d.Folds[0].Width);
  EXPECT_EQ(f.Height, d.Folds[0].Height);
  // Span y = 13.3 .. 26.7 mm; the ramps (6.7 mm) meet on the centre line, the only line at
  // full height: h / 2 half-way along a ramp, nothing at the span's ends.
  EXPECT_NEAR(FoldPhantomHeight(spec, 50.0, 20.0), 5.0, 1e-12);
  EXPECT_NEAR(FoldPhantomHeight(spec, 50.0, 20.0 + 10.0 / 3.0), 2.5, 1e-12);
  EXPECT_EQ(FoldPhantomHeight(spec, 50.0, 40.0 / 3.0), 0.0);
  EXPECT_EQ(FoldPhantomHeight(spec, 50.0, 80.0 / 3.0), 0.0);
  // The side polyp sits on the rising side's centre line: its centre h sin(pi / 4) up.
  EXPECT_EQ(spec.Polyps[1].CenterX, 45.0);
  EXPECT_EQ(spec.Polyps[1].CenterY, 20.0);
  EXPECT_NEAR(PolypCenter(spec, spec.Polyps[1]).z(), 5.0 * std::sqrt(0.5), 1e-12);

  const FoldPhantom p = GenerateFoldPhantom(spec), pd = GenerateFoldPhantom(d);
  EXPECT_DOUBLE_EQ(p.Features[1].Extent, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(p.Features[1].Y, 20.0);
  // FeatureId counts: the fold keeps about a third of Fig. 2d's fold vertices (the polyps'
  // patches take their share of both); the side polyp's cap is larger than in Fig. 2d, as the
  // fold falls away under it in y too.
  std::array<int, 3> count{}, countD{};
  for (int id : p.FeatureId)
    ++count[std::min(id, 2)];
  for (int id : pd.FeatureId)
    ++countD[std::min(id, 2)];
  std::cout << "partial fold: " << count[1] << " fold vertices (Fig. 2d: " << countD[1] << "), "
            << count[2] << " polyp vertices (Fig. 2d: " << countD[2] << ")\n";
  EXPECT_GT(count[1], 0.25 * countD[1]);
  EXPECT_LT(count[1], 0.4 * countD[1]);
  EXPECT_GT(count[2], countD[2]);
  EXPECT_LT(count[2], 1.3 * countD[2]);
  // The wall rings around the side polyp lie on the fold: fold labels within 1 mm of its rim.
  int ringsOnFold = 0;
  for (Eigen::Index v = 0; v < p.Mesh.NumberOfPoints(); ++v)
  {
    const double r = std::hypot(p.Mesh.Points(v, 0) - 45.0, p.Mesh.Points(v, 1) - 20.0);
    ringsOnFold += p.FeatureId[v] == 1 && r < 5.0;
  }
  EXPECT_GT(ringsOnFold, 50);
}

TEST(FoldPhantom, DefaultPresetIsFast)
{
  const auto start = std::chrono::steady_clock::now();
  const FoldPhantom p = GenerateFoldPhantom(PaperFig2aSpec());
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "Fig. 2a: " << p.Mesh.NumberOfPoints() << " vertices in " << seconds << " s\n";
#ifndef FOLDREMOVAL_SANITIZED // SanitizerBuild.h: sanitizer builds run several times slower
  EXPECT_LT(seconds, 1.0);
#endif
}

TEST(FoldPhantom, ProgressRisesRowByRowAndCanAbort)
{
  std::vector<double> reported;
  const FoldPhantom full = GenerateFoldPhantom(PaperFig2aSpec(),
    [&reported](double fraction)
    {
      reported.push_back(fraction);
      return true;
    });
  ASSERT_GT(full.Mesh.NumberOfPoints(), 0);
  ASSERT_GE(reported.size(), 100u) << "about one report per grid row";
  EXPECT_EQ(reported.front(), 0.0);
  EXPECT_EQ(reported.back(), 1.0);
  double largestStep = 0.0;
  for (std::size_t k = 1; k < reported.size(); ++k)
  {
    EXPECT_GE(reported[k], reported[k - 1]) << "report " << k;
    largestStep = std::max(largestStep, reported[k] - reported[k - 1]);
  }
  EXPECT_LE(largestStep, 0.1);

  const FoldPhantom aborted =
    GenerateFoldPhantom(PaperFig2aSpec(), [](double fraction) { return fraction < 0.5; });
  EXPECT_EQ(aborted.Mesh.NumberOfPoints(), 0);
  EXPECT_TRUE(aborted.Features.empty());
}

namespace
{
/// Expects that spec is rejected with a message containing fragment.
void ExpectRejected(const FoldPhantomSpec& spec, const std::string& fragment)
{
  ExpectInvalidArgument([&] { GenerateFoldPhantom(spec); }, fragment);
}
}

TEST(FoldPhantom, RejectsEachKindOfBadSpec)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const FoldPhantomSpec good = PaperFig2aSpec();
  FoldPhantomSpec s;

  s = good;
  s.LengthX = -80.0;
  ExpectRejected(s, "sheet length (x) must be a positive");
  s = good;
  s.WidthY = 0.0;
  ExpectRejected(s, "sheet width (y) must be a positive");
  s = good;
  s.LengthX = inf;
  ExpectRejected(s, "sheet length");
  s = good;
  s.Spacing = 0.0;
  ExpectRejected(s, "mesh spacing must be a positive");
  s = good;
  s.Spacing = nan;
  ExpectRejected(s, "mesh spacing must be a positive");
  s = good;
  s.Spacing = 0.003;
  ExpectRejected(s, "million vertices");
  s = good;
  s.Spacing = 2.5;
  ExpectRejected(s, "too coarse for Polyp 1");
  s = good;
  s.Polyps.clear();
  s.Spacing = 6.0;
  ExpectRejected(s, "too coarse for Fold 1");
  s = good;
  s.Polyps.clear();
  s.Spacing = 25.0;
  ExpectRejected(s, "larger than a quarter of the sheet");

  s = good;
  s.Folds[0].Width = 0.0;
  ExpectRejected(s, "Fold 1's width must be a positive");
  s = good;
  s.Folds[0].Height = -5.0;
  ExpectRejected(s, "Fold 1's height must be a positive");
  s = good;
  s.Folds[0].Position = nan;
  ExpectRejected(s, "Fold 1 has a non-finite position");
  s = good;
  s.Folds[0].Width = 100.0;
  ExpectRejected(s, "Fold 1 is wider");
  s = good;
  s.Folds[0].Position = 70.0;
  ExpectRejected(s, "outside the sheet");
  s = good;
  s.Folds[0].Extent = 0.0;
  ExpectRejected(s, "extent must be a fraction");
  s = good;
  s.Folds[0].Extent = 1.5;
  ExpectRejected(s, "extent must be a fraction");
  s = good;
  s.Folds[0].Extent = 0.5;
  s.Folds[0].CenterY = 5.0;
  ExpectRejected(s, "spans y");
  s = good;
  s.Folds.push_back(FoldSpec{ 50.0, 10.0, 3.0, 1.0, -1.0 });
  ExpectRejected(s, "Folds 1 and 2 overlap");

  s = good;
  s.Polyps[0].Radius = -4.0;
  ExpectRejected(s, "Polyp 1's radius must be a positive");
  s = good;
  s.Polyps[1].CenterX = nan;
  ExpectRejected(s, "Polyp 2 has a non-finite centre");
  s = good;
  s.Polyps[0].CenterX = 2.0;
  ExpectRejected(s, "reaches outside the sheet");
  s = good;
  s.Polyps[0].CenterY = 39.0;
  ExpectRejected(s, "reaches outside the sheet");
  s = good;
  s.Polyps[0].CenterX = 90.0;
  ExpectRejected(s, "reaches outside the sheet");
  s = good;
  s.Polyps.push_back(PolypSpec{ 26.0, 22.0, 3.0 });
  ExpectRejected(s, "Polyps 1 and 3 are too close");
  // A narrow fold passing through a polyp: the sphere dips under the fold and re-emerges.
  s = good;
  s.Folds[0] = FoldSpec{ 39.0, 4.0, 5.0, 1.0, -1.0 };
  s.Polyps[1] = PolypSpec{ 38.0, 20.0, 5.0 };
  ExpectRejected(s, "does not rest on the wall as one cap");
}
