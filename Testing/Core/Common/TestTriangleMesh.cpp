#include "TriangleMesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using namespace foldremoval;

namespace
{
TriangleMesh TwoTriangles()
{
  TriangleMesh m;
  m.Points.resize(4, 3);
  m.Points << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  m.Triangles.resize(2, 3);
  m.Triangles << 0, 1, 2, 0, 2, 3;
  return m;
}
}

TEST(TriangleMesh, AcceptsValidMeshAndComputesArea)
{
  const TriangleMesh m = TwoTriangles();
  EXPECT_TRUE(ValidateTriangleMesh(m, 1e-12, true).Ok);
  EXPECT_DOUBLE_EQ(TriangleArea(m, 0), 0.5);
}

TEST(TriangleMesh, RejectsEachKindOfBadMesh)
{
  TriangleMesh empty;
  EXPECT_NE(ValidateTriangleMesh(empty).Problem.find("no triangles"), std::string::npos);

  TriangleMesh nan = TwoTriangles();
  nan.Points(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ValidateTriangleMesh(nan).Problem.find("NaN"), std::string::npos);

  // Finite coordinates near 1e177 would overflow the curvature fits to infinity. Magnitudes
  // beyond MaximumCoordinateMagnitude are refused; the bound itself passes.
  TriangleMesh huge = TwoTriangles();
  huge.Points *= 1e176;
  EXPECT_NE(ValidateTriangleMesh(huge).Problem.find("scale it down"), std::string::npos);
  TriangleMesh large = TwoTriangles();
  large.Points *= MaximumCoordinateMagnitude;
  EXPECT_TRUE(ValidateTriangleMesh(large).Ok) << ValidateTriangleMesh(large).Problem;

  TriangleMesh outOfRange = TwoTriangles();
  outOfRange.Triangles(1, 2) = 7;
  EXPECT_NE(ValidateTriangleMesh(outOfRange).Problem.find("outside"), std::string::npos);

  TriangleMesh repeated = TwoTriangles();
  repeated.Triangles(0, 1) = 0;
  EXPECT_NE(ValidateTriangleMesh(repeated).Problem.find("same point"), std::string::npos);

  TriangleMesh flat = TwoTriangles();
  flat.Points.row(2) << 0.5, 0.0, 0.0; // collinear with 0 and 1
  EXPECT_NE(ValidateTriangleMesh(flat, 1e-12).Problem.find("zero area"), std::string::npos);

  TriangleMesh fin = TwoTriangles();
  fin.Points.conservativeResize(5, 3);
  fin.Points.row(4) << 0.5, 0.5, 1.0;
  fin.Triangles.conservativeResize(3, 3);
  fin.Triangles.row(2) << 0, 2, 4; // third triangle on edge (0, 2)
  EXPECT_TRUE(ValidateTriangleMesh(fin).Ok);
  EXPECT_NE(ValidateTriangleMesh(fin, 0.0, true).Problem.find("non-manifold"), std::string::npos);
}

TEST(TriangleMesh, LargestConnectedPieceKeepsTheBiggestCandidates)
{
  // Cells 0-2 share points (a piece of three), cells 3-4 another piece of two, cell 5 is
  // not a candidate although it would join the two pieces, cell 6 has no points.
  const std::vector<std::int64_t> connectivity = { 0, 1, 2, 1, 2, 3, 2, 3, 4, 6, 7, 8, 7, 8, 9, 4,
    6, 5 };
  const std::vector<std::int64_t> offsets = { 0, 3, 6, 9, 12, 15, 18, 18 };
  const std::vector<char> candidate = { 1, 1, 1, 1, 1, 0, 1 };
  EXPECT_EQ(LargestConnectedPiece(10, offsets, connectivity, candidate),
    (std::vector<char>{ 1, 1, 1, 0, 0, 0, 0 }));
  // Two pieces of two cells each: the one with the smaller point ids is kept.
  const std::vector<char> tie = { 0, 1, 1, 1, 1, 0, 0 };
  EXPECT_EQ(LargestConnectedPiece(10, offsets, connectivity, tie),
    (std::vector<char>{ 0, 1, 1, 0, 0, 0, 0 }));
  EXPECT_EQ(LargestConnectedPiece(10, offsets, connectivity, std::vector<char>(7, 0)),
    std::vector<char>(7, 0));
}

TEST(TriangleMesh, MeanEdgeLengthAndPointsUsedByTriangles)
{
  TriangleMesh m = TwoTriangles();
  // Six edges: four sides of 1 mm and the diagonal twice.
  EXPECT_DOUBLE_EQ(MeanEdgeLength(m), (4.0 + 2.0 * std::sqrt(2.0)) / 6.0);
  m.Points.conservativeResize(5, 3);
  m.Points.row(4) << 5, 5, 5; // used by no triangle
  EXPECT_EQ(PointsUsedByTriangles(m), (std::vector<char>{ 1, 1, 1, 1, 0 }));
  EXPECT_EQ(MeanEdgeLength(TriangleMesh()), 0.0);
}
