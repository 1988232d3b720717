// Unit tests of the short-edge collapse (EdgeCollapse.h).
#include "EdgeCollapse.h"
#include "StructuredSheet.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{
double ShortestEdge(const TriangleMesh& m)
{
  double shortest = INFINITY;
  for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      shortest = std::min(shortest,
        (m.Points.row(m.Triangles(t, k)) - m.Points.row(m.Triangles(t, (k + 1) % 3))).norm());
    }
  }
  return shortest;
}
} // namespace

TEST(EdgeCollapse, RemovesANeedleAndKeepsTheSheetManifold)
{
  TriangleMesh sheet = testmesh::StructuredSheet(4.0, 4.0, 1.0); // 5 x 5 points
  // Point 12 (the middle) moved to within 1e-3 of point 13: two needle triangles.
  sheet.Points.row(12) << 2.999, 2.0, 0.0;
  const EdgeCollapseResult r = CollapseShortEdges(sheet, 0.05);
  EXPECT_EQ(r.CollapsedEdges, 1);
  EXPECT_EQ(r.Mesh.NumberOfPoints(), 24);
  EXPECT_EQ(r.Mesh.NumberOfTriangles(), sheet.NumberOfTriangles() - 2);
  EXPECT_EQ(r.PointMap[12], r.PointMap[13]);
  const MeshCheck check = ValidateTriangleMesh(r.Mesh, 0.0, true);
  EXPECT_TRUE(check.Ok) << check.Problem;
  EXPECT_GT(ShortestEdge(r.Mesh), 0.9);
  // Point 13 is on no boundary, so the pair went to its midpoint.
  EXPECT_NEAR(
    (r.Mesh.Points.row(r.PointMap[13]) - Eigen::RowVector3d(2.9995, 2.0, 0.0)).norm(), 0.0, 1e-12);
}

TEST(EdgeCollapse, KeepsBoundaryPointsOnTheBoundary)
{
  TriangleMesh sheet = testmesh::StructuredSheet(4.0, 4.0, 1.0);
  // Interior point 6 (x = 1, y = 1) moved to 1e-3 from the boundary point 1 (x = 1, y = 0).
  sheet.Points.row(6) << 1.0, 0.001, 0.0;
  const EdgeCollapseResult r = CollapseShortEdges(sheet, 0.05);
  ASSERT_EQ(r.CollapsedEdges, 1);
  EXPECT_EQ(r.PointMap[6], r.PointMap[1]);
  EXPECT_EQ(r.Mesh.Points(r.PointMap[1], 1), 0.0);
  EXPECT_EQ(r.Mesh.Points(r.PointMap[1], 0), 1.0);
  EXPECT_TRUE(ValidateTriangleMesh(r.Mesh, 0.0, true).Ok);
}

TEST(EdgeCollapse, RefusesCollapsesThatChangeTheTopology)
{
  // A closed tetrahedron with one short edge: collapsing it would leave two triangles on the
  // same three points.
  TriangleMesh tetrahedron;
  tetrahedron.Points.resize(4, 3);
  tetrahedron.Points << 0, 0, 0, 0.01, 0, 0, 0, 1, 0, 0, 0, 1;
  tetrahedron.Triangles.resize(4, 3);
  tetrahedron.Triangles << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const EdgeCollapseResult t = CollapseShortEdges(tetrahedron, 0.05);
  EXPECT_EQ(t.CollapsedEdges, 0);
  EXPECT_EQ(t.SkippedEdges, 1);
  EXPECT_EQ(t.Mesh.NumberOfTriangles(), 4);

  // A strip one cell wide: the short rung joins two boundary points across an interior edge;
  // collapsing it would pinch the strip to one point.
  TriangleMesh strip = testmesh::StructuredSheet(4.0, 1.0, 1.0); // 5 x 2 points
  strip.Points.row(7) << 2.0, 0.001, 0.0;                        // above point 2
  const EdgeCollapseResult s = CollapseShortEdges(strip, 0.05);
  EXPECT_EQ(s.CollapsedEdges, 0);
  EXPECT_EQ(s.Mesh.NumberOfTriangles(), strip.NumberOfTriangles());
}

TEST(EdgeCollapse, NoFlipsOnASheetWithManyNeedles)
{
  // Every fourth point of every third row moved 94 % of the way to its +x neighbour (still
  // inside its ring of neighbours, so nothing is flipped yet): 0.03 mm edges.
  TriangleMesh sheet = testmesh::StructuredSheet(20.0, 10.0, 0.5); // 41 x 21 points
  for (int j = 1; j < 20; j += 3)
  {
    for (int i = 1; i < 40; i += 4)
    {
      sheet.Points(j * 41 + i, 0) += 0.94 * 0.5;
    }
  }
  ASSERT_LT(ShortestEdge(sheet), 0.031);
  for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
  {
    ASSERT_GT(TriangleNormalTimesTwiceArea(sheet, t).z(), 0.0)
      << "the set-up itself flipped triangle " << t;
  }
  const EdgeCollapseResult r = CollapseShortEdges(sheet, 0.15);
  EXPECT_EQ(r.CollapsedEdges, 7 * 10);
  EXPECT_TRUE(ValidateTriangleMesh(r.Mesh, 0.0, true).Ok);
  for (Eigen::Index t = 0; t < r.Mesh.NumberOfTriangles(); ++t)
  {
    EXPECT_GT(TriangleNormalTimesTwiceArea(r.Mesh, t).z(), 0.0) << "triangle " << t << " flipped";
  }
  if (r.SkippedEdges == 0)
  {
    EXPECT_GE(ShortestEdge(r.Mesh), 0.15);
  }
  // The total area is kept (the sheet is flat and its boundary did not move).
  double area = 0.0;
  for (Eigen::Index t = 0; t < r.Mesh.NumberOfTriangles(); ++t)
  {
    area += TriangleArea(r.Mesh, t);
  }
  EXPECT_NEAR(area, 200.0, 1e-9);

  const EdgeCollapseResult none = CollapseShortEdges(sheet, 0.0);
  EXPECT_EQ(none.CollapsedEdges, 0);
  EXPECT_EQ(none.Mesh.NumberOfTriangles(), sheet.NumberOfTriangles());
  EXPECT_TRUE(none.Mesh.Points.isApprox(sheet.Points));
}

TEST(EdgeCollapse, RejectsABadLengthOrMeshWithAMessage)
{
  const TriangleMesh sheet = testmesh::StructuredSheet(4.0, 4.0, 1.0);
  for (double length : { -1.0, std::nan(""), std::numeric_limits<double>::infinity() })
  {
    EXPECT_THROW(CollapseShortEdges(sheet, length), std::invalid_argument) << length;
  }
  TriangleMesh outOfRange = sheet;
  outOfRange.Triangles(3, 1) = 1000;
  TriangleMesh notFinite = sheet;
  notFinite.Points(7, 2) = std::nan("");
  for (const TriangleMesh* bad : { &outOfRange, &notFinite })
  {
    ExpectInvalidArgument([&] { CollapseShortEdges(*bad, 0.1); }, "not a valid triangle mesh");
  }
}

TEST(EdgeCollapse, NeverRemovesAWholeComponent)
{
  // A square of two triangles with every edge short: collapsing two of its edges would leave
  // no triangle at all. The last triangle, alone, is kept.
  TriangleMesh square;
  square.Points.resize(4, 3);
  square.Points << 0.0, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0, 0.15, 0.0, 0.15, 0.15, 0.0;
  square.Triangles.resize(2, 3);
  square.Triangles << 0, 1, 3, 0, 3, 2;
  const EdgeCollapseResult r = CollapseShortEdges(square, 1.0);
  EXPECT_GE(r.Mesh.NumberOfTriangles(), 1);
  EXPECT_TRUE(ValidateTriangleMesh(r.Mesh).Ok);
  EXPECT_EQ(r.Mesh.NumberOfPoints(), 4 - r.CollapsedEdges);
}

TEST(EdgeCollapse, LeavesNonManifoldNeighbourhoodsAlone)
{
  // The needle of RemovesANeedleAndKeepsTheSheetManifold, with a fin (a third triangle on the
  // edge 12-13's neighbour edge 13-18) or a duplicated triangle at point 13: no collapse there.
  TriangleMesh sheet = testmesh::StructuredSheet(4.0, 4.0, 1.0);
  sheet.Points.row(12) << 2.999, 2.0, 0.0;
  for (int defect = 0; defect < 2; ++defect)
  {
    TriangleMesh bad = sheet;
    bad.Points.conservativeResize(26, 3);
    bad.Points.row(25) << 3.0, 2.5, 1.0; // the fin's apex
    bad.Triangles.conservativeResize(sheet.NumberOfTriangles() + 1, 3);
    int withPoint13 = 0;
    for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
    {
      if ((sheet.Triangles.row(t).array() == 13).any())
      {
        withPoint13 = static_cast<int>(t);
        break;
      }
    }
    if (defect == 0)
    {
      bad.Triangles.row(sheet.NumberOfTriangles()) << 13, 18, 25;
    }
    else
    {
      bad.Triangles.row(sheet.NumberOfTriangles()) = sheet.Triangles.row(withPoint13);
    }
    const EdgeCollapseResult r = CollapseShortEdges(bad, 0.05);
    EXPECT_EQ(r.CollapsedEdges, 0) << "defect " << defect;
    EXPECT_EQ(r.Mesh.NumberOfTriangles(), bad.NumberOfTriangles()) << "defect " << defect;
  }
}
