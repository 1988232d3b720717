// Unit tests of the cap-edge flip (CapFlip.h).
#include "CapFlip.h"
#include "StructuredSheet.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{
double Area(const TriangleMesh& m)
{
  double area = 0.0;
  for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
  {
    area += TriangleArea(m, t);
  }
  return area;
}

/// Each undirected edge (a < b) and its number of triangles.
std::map<std::pair<int, int>, int> Edges(const TriangleMesh& m)
{
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int a = m.Triangles(t, k), b = m.Triangles(t, (k + 1) % 3);
      ++edges[{ std::min(a, b), std::max(a, b) }];
    }
  }
  return edges;
}

std::set<std::pair<int, int>> BoundaryEdges(const TriangleMesh& m)
{
  std::set<std::pair<int, int>> boundary;
  for (const auto& edge : Edges(m))
  {
    if (edge.second == 1)
    {
      boundary.insert(edge.first);
    }
  }
  return boundary;
}

/// Every directed edge once: a consistently oriented manifold.
bool ConsistentlyOriented(const TriangleMesh& m)
{
  std::set<std::pair<int, int>> directed;
  for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      if (!directed.insert({ m.Triangles(t, k), m.Triangles(t, (k + 1) % 3) }).second)
      {
        return false;
      }
    }
  }
  return true;
}

double LargestAngle(const TriangleMesh& m)
{
  double largest = 0.0;
  for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
  {
    largest = std::max(largest, LargestTriangleAngle(m, t));
  }
  return largest;
}

/// An 11 x 11 sheet (spacing 1) on z = height with a cap at each of four interior points: the
/// point (of eight neighbours) moved to 0.003 above the middle of the edge below it, which
/// makes two slivers (largest angles about 179.3 and 179.7 degrees).
TriangleMesh SheetWithCaps(const std::function<double(double, double)>& height)
{
  TriangleMesh sheet = testmesh::StructuredSheet(10.0, 10.0, 1.0, height);
  for (const auto& ij :
    { std::make_pair(2, 2), std::make_pair(6, 2), std::make_pair(2, 6), std::make_pair(7, 7) })
  {
    const double x = ij.first + 0.5, y = ij.second - 1 + 0.003;
    sheet.Points.row(ij.second * 11 + ij.first) << x, y, height(x, y);
  }
  return sheet;
}

void ExpectSameTopology(const TriangleMesh& before, const TriangleMesh& after)
{
  EXPECT_TRUE(after.Points == before.Points) << "no point moves";
  EXPECT_EQ(after.NumberOfTriangles(), before.NumberOfTriangles());
  const MeshCheck check = ValidateTriangleMesh(after, 0.0, true);
  EXPECT_TRUE(check.Ok) << check.Problem;
  EXPECT_TRUE(ConsistentlyOriented(after));
  // The same number of edges and points: the same Euler characteristic (genus, with the same
  // boundary loops).
  EXPECT_EQ(Edges(after).size(), Edges(before).size());
  EXPECT_EQ(BoundaryEdges(after), BoundaryEdges(before));
}
} // namespace

TEST(CapFlip, FlipsTheCapsOfAFlatSheetAndKeepsItsTopologyAndArea)
{
  const TriangleMesh sheet = SheetWithCaps([](double, double) { return 0.0; });
  ASSERT_GT(LargestAngle(sheet), 179.0);
  for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
  {
    ASSERT_GT(TriangleNormalTimesTwiceArea(sheet, t).z(), 0.0)
      << "the set-up itself flipped triangle " << t;
  }
  const CapFlipResult r = FlipCapEdges(sheet, 150.0);
  EXPECT_GE(r.CapsFound, 8); // the two slivers at each point and obtuse triangles beside them
  EXPECT_GE(r.FlippedEdges, 8);
  EXPECT_EQ(r.CapsLeft, 0);
  EXPECT_GT(r.LargestAngleBefore, 179.0);
  EXPECT_LE(r.LargestAngleAfter, 150.0);
  EXPECT_NEAR(r.LargestAngleAfter, LargestAngle(r.Mesh), 1e-12);
  ExpectSameTopology(sheet, r.Mesh);
  EXPECT_NEAR(Area(r.Mesh), 100.0, 1e-9);
  for (Eigen::Index t = 0; t < r.Mesh.NumberOfTriangles(); ++t)
  {
    EXPECT_GT(TriangleNormalTimesTwiceArea(r.Mesh, t).z(), 0.0)
      << "triangle " << t << " turned over";
  }

  const CapFlipResult off = FlipCapEdges(sheet, 0.0);
  EXPECT_EQ(off.CapsFound, 0);
  EXPECT_EQ(off.FlippedEdges, 0);
  EXPECT_TRUE(off.Mesh.Triangles == sheet.Triangles);
  EXPECT_NEAR(off.LargestAngleBefore, off.LargestAngleAfter, 0.0);
}

TEST(CapFlip, KeepsTheShapeOfACurvedSheet)
{
  auto height = [](double x, double y) { return 1.5 * std::sin(0.4 * x) * std::cos(0.3 * y); };
  const TriangleMesh sheet = SheetWithCaps(height);
  const CapFlipResult r = FlipCapEdges(sheet, 160.0);
  EXPECT_GT(r.CapsFound, 0);
  EXPECT_EQ(r.CapsLeft, 0);
  EXPECT_LE(r.LargestAngleAfter, 160.0);
  ExpectSameTopology(sheet, r.Mesh);
  // Flips across the curved quads change the area by their bend only.
  EXPECT_NEAR(Area(r.Mesh), Area(sheet), 1e-3 * Area(sheet));
  for (Eigen::Index t = 0; t < r.Mesh.NumberOfTriangles(); ++t)
  {
    EXPECT_GT(TriangleNormalTimesTwiceArea(r.Mesh, t).normalized().z(), 0.5) << "triangle " << t;
  }
}

TEST(CapFlip, RefusesAFlipThatWouldFoldTheSurface)
{
  // A 129-degree triangle (0, 1, 2) whose neighbour across its long edge reaches beyond it: the
  // quad is not convex, so the flipped diagonal would turn a triangle over. The neighbour's own
  // long edge (0-3) lies on the boundary.
  TriangleMesh quad;
  quad.Points.resize(4, 3);
  quad.Points << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.9, 0.1, 0.0, 1.5, -0.1, 0.0;
  quad.Triangles.resize(2, 3);
  quad.Triangles << 0, 1, 2, 1, 0, 3;
  ASSERT_GT(LargestTriangleAngle(quad, 0), 120.0);
  const CapFlipResult r = FlipCapEdges(quad, 120.0);
  EXPECT_EQ(r.CapsFound, 2);
  EXPECT_EQ(r.FlippedEdges, 0);
  EXPECT_EQ(r.CapsLeft, 2);
  EXPECT_TRUE(r.Mesh.Triangles == quad.Triangles);

  // The same cap with a convex neighbour is flipped.
  quad.Points.row(3) << 0.6, -0.8, 0.0;
  const CapFlipResult convex = FlipCapEdges(quad, 120.0);
  EXPECT_EQ(convex.FlippedEdges, 1);
  EXPECT_EQ(convex.CapsLeft, 0);
  ExpectSameTopology(quad, convex.Mesh);
}

TEST(CapFlip, NeverFlipsABoundaryEdgeOrMakesAnExistingEdge)
{
  // A lone cap: its long edge is on the boundary.
  TriangleMesh lone;
  lone.Points.resize(3, 3);
  lone.Points << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.002, 0.0;
  lone.Triangles.resize(1, 3);
  lone.Triangles << 0, 1, 2;
  const CapFlipResult r = FlipCapEdges(lone, 150.0);
  EXPECT_EQ(r.CapsFound, 1);
  EXPECT_EQ(r.FlippedEdges, 0);
  EXPECT_EQ(r.CapsLeft, 1);

  // A closed tetrahedron with a cap face: the flipped edge exists already.
  TriangleMesh tetrahedron;
  tetrahedron.Points.resize(4, 3);
  tetrahedron.Points << 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.002, 0.0, 0.5, 0.3, 0.6;
  tetrahedron.Triangles.resize(4, 3);
  tetrahedron.Triangles << 0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3;
  ASSERT_TRUE(ConsistentlyOriented(tetrahedron));
  const CapFlipResult closed = FlipCapEdges(tetrahedron, 150.0);
  EXPECT_GE(closed.CapsFound, 1);
  EXPECT_EQ(closed.FlippedEdges, 0);
  EXPECT_TRUE(closed.Mesh.Triangles == tetrahedron.Triangles);
}

TEST(CapFlip, RejectsABadAngleOrMeshWithAMessage)
{
  const TriangleMesh sheet = testmesh::StructuredSheet(4.0, 4.0, 1.0);
  for (double angle :
    { -1.0, 45.0, 90.0, 180.0, 200.0, std::nan(""), std::numeric_limits<double>::infinity() })
  {
    ExpectInvalidArgument([&] { FlipCapEdges(sheet, angle); }, "maximum triangle angle");
  }
  TriangleMesh outOfRange = sheet;
  outOfRange.Triangles(3, 1) = 1000;
  TriangleMesh notFinite = sheet;
  notFinite.Points(7, 2) = std::nan("");
  for (const TriangleMesh* bad : { &outOfRange, &notFinite })
  {
    ExpectInvalidArgument([&] { FlipCapEdges(*bad, 150.0); }, "not a valid triangle mesh");
  }
}
