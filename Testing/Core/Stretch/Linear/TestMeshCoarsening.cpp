#include "MeshCoarsening.h"

#include "BendingEnergy.h"
#include "FoldPhantom.h"

#include "StructuredSheet.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <iostream>
#include <set>

using namespace foldremoval;

namespace
{
using testmesh::StructuredSheet;

double Quality(const TriangleMesh& m, Eigen::Index t)
{
  const Eigen::Vector3d a = m.Points.row(m.Triangles(t, 0)).transpose();
  const Eigen::Vector3d b = m.Points.row(m.Triangles(t, 1)).transpose();
  const Eigen::Vector3d c = m.Points.row(m.Triangles(t, 2)).transpose();
  const double edges = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return 4.0 * std::sqrt(3.0) * 0.5 * (b - a).cross(c - a).norm() / edges;
}

double Area(const TriangleMesh& m)
{
  double area = 0.0;
  for (Eigen::Index t = 0; t < m.NumberOfTriangles(); ++t)
  {
    area += TriangleArea(m, t);
  }
  return area;
}
}

TEST(MeshCoarsening, FlatSheetKeepsItsOutlineWithGoodTriangles)
{
  const TriangleMesh fine = StructuredSheet(40.0, 20.0, 0.5);
  const MeshCoarsening c = CoarsenTriangleMesh(fine, fine.NumberOfPoints() / 6);
  const Eigen::Index nc = c.Coarse.NumberOfPoints();
  std::cout << fine.NumberOfPoints() << " points -> " << nc << " points, "
            << c.Coarse.NumberOfTriangles() << " triangles\n";
  EXPECT_NEAR(
    static_cast<double>(nc), fine.NumberOfPoints() / 6.0, 0.05 * fine.NumberOfPoints() / 6.0);
  const MeshCheck check = ValidateTriangleMesh(c.Coarse, 1e-9, true);
  EXPECT_TRUE(check.Ok) << check.Problem;
  // The coarse points are fine points, mapped both ways.
  ASSERT_EQ(c.CoarseToFine.size(), static_cast<std::size_t>(nc));
  for (Eigen::Index k = 0; k < nc; ++k)
  {
    EXPECT_EQ(c.FineToCoarse[c.CoarseToFine[k]], k);
    EXPECT_EQ((c.Coarse.Points.row(k) - fine.Points.row(c.CoarseToFine[k])).norm(), 0.0);
  }
  // The outline: the same area (a flat rectangle), all four corners kept, and every boundary
  // point of the coarse mesh on the rectangle's sides.
  EXPECT_NEAR(Area(c.Coarse), 800.0, 1e-9);
  for (int corner : { 0, 80, 41 * 81 - 81, 41 * 81 - 1 })
  {
    EXPECT_GE(c.FineToCoarse[corner], 0) << "corner " << corner;
  }
  const EdgeAdjacency adjacency = BuildEdgeAdjacency(c.Coarse);
  for (const auto& edge : adjacency.BoundaryEdges)
  {
    for (int v : edge)
    {
      const double x = c.Coarse.Points(v, 0), y = c.Coarse.Points(v, 1);
      EXPECT_TRUE(x == 0.0 || x == 40.0 || y == 0.0 || y == 20.0)
        << "boundary point (" << x << ", " << y << ")";
    }
  }
  double worst = 1.0, mean = 0.0;
  for (Eigen::Index t = 0; t < c.Coarse.NumberOfTriangles(); ++t)
  {
    worst = std::min(worst, Quality(c.Coarse, t));
    mean += Quality(c.Coarse, t) / c.Coarse.NumberOfTriangles();
  }
  std::cout << "triangle quality: worst " << worst << ", mean " << mean << "\n";
  EXPECT_GE(worst, 0.2);
  EXPECT_GE(mean, 0.65);
  // Every removed point has a host triangle; its weights are barycentric.
  for (Eigen::Index f = 0; f < fine.NumberOfPoints(); ++f)
  {
    if (c.FineToCoarse[f] < 0)
    {
      ASSERT_GE(c.HostTriangle[f], 0);
      EXPECT_NEAR(c.Weights[f].sum(), 1.0, 1e-12);
      EXPECT_GE(c.Weights[f].minCoeff(), -1e-12);
    }
  }
}

TEST(MeshCoarsening, CarriesRigidMotionsAndPlanarAffineMapsExactly)
{
  // A fold (curved, so removed points lie off the coarse facets) and a flat sheet.
  const TriangleMesh fold = StructuredSheet(30.0, 10.0, 0.4,
    [](double x, double)
    { return x > 10.0 && x < 20.0 ? 3.0 * std::sin(M_PI * (x - 10.0) / 10.0) : 0.0; });
  const MeshCoarsening c = CoarsenTriangleMesh(fold, fold.NumberOfPoints() / 6);
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(0.9, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  const Eigen::RowVector3d shift(1.5, -2.0, 0.25);
  auto rigid = [&](const PointMatrix& p)
  {
    PointMatrix moved = p * R.transpose();
    moved.rowwise() += shift;
    return PointMatrix(moved - p);
  };
  const PointMatrix carried = ProlongDisplacement(c, fold.Points, rigid(c.Coarse.Points));
  const double rigidError = (carried - rigid(fold.Points)).cwiseAbs().maxCoeff();
  std::cout << "rigid motion carried to " << fold.NumberOfPoints() << " points: largest error "
            << rigidError << " mm\n";
  EXPECT_LT(rigidError, 1e-12);

  // A flat sheet stretched in its plane: the carried displacement is the affine map itself.
  const TriangleMesh flat = StructuredSheet(30.0, 10.0, 0.4);
  const MeshCoarsening f = CoarsenTriangleMesh(flat, flat.NumberOfPoints() / 6);
  Eigen::Matrix3d A;
  A << 1.2, 0.1, 0.0, -0.05, 0.9, 0.0, 0.0, 0.0, 1.0;
  auto affine = [&](const PointMatrix& p) { return PointMatrix(p * A.transpose() - p); };
  const double affineError =
    (ProlongDisplacement(f, flat.Points, affine(f.Coarse.Points)) - affine(flat.Points))
      .cwiseAbs()
      .maxCoeff();
  EXPECT_LT(affineError, 1e-12);
}

TEST(MeshCoarsening, KeepsFoldsAndPolypsAndIsDeterministic)
{
  FoldPhantomSpec spec = PaperFig2aSpec();
  spec.Spacing = 0.8;
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  const MeshCoarsening a = CoarsenTriangleMesh(phantom.Mesh, phantom.Mesh.NumberOfPoints() / 6);
  const MeshCoarsening b = CoarsenTriangleMesh(phantom.Mesh, phantom.Mesh.NumberOfPoints() / 6);
  EXPECT_EQ(a.CoarseToFine, b.CoarseToFine);
  EXPECT_TRUE(a.Coarse.Triangles == b.Coarse.Triangles);
  // The highest point (a polyp's top) survives within 0.2 mm (the coarse spacing is about 2 mm),
  // and the surface loses little area (the folds' slack).
  double crestFine = 0.0, crestCoarse = 0.0;
  for (Eigen::Index i = 0; i < phantom.Mesh.NumberOfPoints(); ++i)
  {
    crestFine = std::max(crestFine, phantom.Mesh.Points(i, 2));
  }
  for (Eigen::Index i = 0; i < a.Coarse.NumberOfPoints(); ++i)
  {
    crestCoarse = std::max(crestCoarse, a.Coarse.Points(i, 2));
  }
  const double deficit = 1.0 - Area(a.Coarse) / Area(phantom.Mesh);
  std::cout << "Fig. 2a at 0.8 mm: " << phantom.Mesh.NumberOfPoints() << " -> "
            << a.Coarse.NumberOfPoints() << " points; highest point " << crestFine << " -> "
            << crestCoarse << " mm; area deficit " << deficit << "\n";
  EXPECT_GT(crestCoarse, crestFine - 0.2);
  EXPECT_GE(deficit, 0.0);
  EXPECT_LT(deficit, 3e-3);
  EXPECT_TRUE(ValidateTriangleMesh(a.Coarse, 1e-9, true).Ok);
}
