#include "BendingEnergy.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <utility>
#include <vector>

using namespace foldremoval;

namespace
{
// Hinge along x: x0 = origin, x1 = (1.3, 0, 0), wings at fold angles alpha (x2) and beta (x3)
// measured from the xy-plane, so the hinge is flat for alpha = beta = 0.
Matrix34d HingeAt(double alpha, double beta)
{
  Matrix34d x;
  x.col(0) = Eigen::Vector3d(0, 0, 0);
  x.col(1) = Eigen::Vector3d(1.3, 0, 0);
  x.col(2) = Eigen::Vector3d(0.4, std::cos(alpha), std::sin(alpha));
  x.col(3) = Eigen::Vector3d(0.7, -1.1 * std::cos(beta), 1.1 * std::sin(beta));
  return x;
}

Matrix34d Perturbed(const Matrix34d& x, std::mt19937& rng, double amplitude)
{
  std::uniform_real_distribution<double> dist(-amplitude, amplitude);
  Matrix34d y = x;
  for (int i = 0; i < 12; ++i)
  {
    y.data()[i] += dist(rng);
  }
  return y;
}

Vector12d Gradient(const BendingElement& e, double B, const Matrix34d& x)
{
  Vector12d g;
  BendingEnergyDerivatives(e, B, x, &g, nullptr);
  return g;
}

TriangleMesh Grid(int nx, int ny)
{
  TriangleMesh m;
  m.Points.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      m.Points.row(j * nx + i) << i, j, 0.0;
    }
  }
  m.Triangles.resize(2 * (nx - 1) * (ny - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int v = j * nx + i;
      m.Triangles.row(t++) << v, v + 1, v + nx + 1;
      m.Triangles.row(t++) << v, v + nx + 1, v + nx;
    }
  }
  return m;
}
}

TEST(BendingEnergy, DihedralAngleOfKnownHinges)
{
  EXPECT_NEAR(DihedralAngle(HingeAt(0.0, 0.0)), 0.0, 1e-15);
  // Both wings lifted by 0.4 rad: the normals differ by 0.8 rad.
  EXPECT_NEAR(std::abs(DihedralAngle(HingeAt(0.4, 0.4))), 0.8, 1e-14);
  // Lifting and lowering give opposite signs.
  EXPECT_NEAR(DihedralAngle(HingeAt(0.3, 0.3)), -DihedralAngle(HingeAt(-0.3, -0.3)), 1e-14);
  // A right-angle fold.
  EXPECT_NEAR(std::abs(DihedralAngle(HingeAt(M_PI / 4, M_PI / 4))), M_PI / 2, 1e-14);
  EXPECT_NEAR(WrappedAngleDifference(3.0, -3.0), 6.0 - 2 * M_PI, 1e-15);
}

TEST(BendingEnergy, ZeroAtRestAndInvariantUnderRigidMotion)
{
  const double B = 0.02;
  for (double alpha : { 0.0, 0.5, -1.2 })
  {
    const Matrix34d X = HingeAt(alpha, 0.3);
    const BendingElement e = MakeBendingElement(X);
    ASSERT_GT(e.Weight, 0.0);
    Vector12d g;
    EXPECT_EQ(BendingEnergyDerivatives(e, B, X, &g, nullptr), 0.0);
    EXPECT_EQ(g.norm(), 0.0);
    // Rigid motion of the rest shape: still zero.
    const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 2).normalized()).toRotationMatrix();
    const Matrix34d Y = (R * X).colwise() + Eigen::Vector3d(5, -2, 1);
    EXPECT_LT(BendingEnergyDerivatives(e, B, Y, &g, nullptr), 1e-28);
    EXPECT_LT(g.norm(), 1e-14);
    // A bent state keeps its energy under a rigid motion.
    const Matrix34d Z = HingeAt(alpha + 0.4, 0.1);
    EXPECT_NEAR(BendingEnergy(e, B, (R * Z).colwise() + Eigen::Vector3d(1, 2, 3)),
      BendingEnergy(e, B, Z), 1e-15);
  }
}

TEST(BendingEnergy, GradientAndExactHessianMatchFiniteDifferences)
{
  std::mt19937 rng(3);
  double worstGradient = 0.0, worstHessian = 0.0;
  int indefinite = 0;
  const double B = 0.0125;
  for (int trial = 0; trial < 40; ++trial)
  {
    const Matrix34d X = Perturbed(HingeAt(0.2 * (trial % 5) - 0.3, 0.5), rng, 0.2);
    const BendingElement e = MakeBendingElement(X);
    const Matrix34d x = Perturbed(X, rng, 0.3);
    Vector12d g;
    Matrix12d H;
    BendingEnergyDerivatives(e, B, x, &g, &H, HessianMode::Exact);
    indefinite +=
      Eigen::SelfAdjointEigenSolver<Matrix12d>(H).eigenvalues().minCoeff() < -1e-10 * H.norm() ? 1
                                                                                               : 0;
    const double h = 1e-6;
    Vector12d fdGradient;
    Matrix12d fdHessian;
    for (int j = 0; j < 12; ++j)
    {
      Matrix34d xp = x, xm = x;
      xp.data()[j] += h;
      xm.data()[j] -= h;
      fdGradient[j] = (BendingEnergy(e, B, xp) - BendingEnergy(e, B, xm)) / (2 * h);
      fdHessian.col(j) = (Gradient(e, B, xp) - Gradient(e, B, xm)) / (2 * h);
    }
    worstGradient = std::max(worstGradient, (fdGradient - g).norm() / g.norm());
    worstHessian = std::max(worstHessian, (fdHessian - H).norm() / H.norm());
    EXPECT_LT((H - H.transpose()).norm(), 1e-13 * H.norm());
    // Translation invariance: rows sum to zero per coordinate.
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_LT(std::abs(g[c] + g[3 + c] + g[6 + c] + g[9 + c]), 1e-14 * g.norm());
    }
  }
  std::cout << "bending: worst relative FD error gradient " << worstGradient << ", Hessian "
            << worstHessian << " (" << indefinite << " of 40 states indefinite)\n";
  EXPECT_LT(worstGradient, 1e-6);
  EXPECT_LT(worstHessian, 1e-6);
  EXPECT_GT(indefinite, 0);
}

TEST(BendingEnergy, ProjectedHessianIsPositiveSemiDefinite)
{
  std::mt19937 rng(9);
  for (int trial = 0; trial < 30; ++trial)
  {
    const Matrix34d X = Perturbed(HingeAt(0.4, -0.2), rng, 0.2);
    const BendingElement e = MakeBendingElement(X);
    const Matrix34d x = Perturbed(X, rng, 0.4);
    Matrix12d exact, projected;
    BendingEnergyDerivatives(e, 1.0, x, nullptr, &exact, HessianMode::Exact);
    BendingEnergyDerivatives(e, 1.0, x, nullptr, &projected, HessianMode::Projected);
    const Eigen::VectorXd values =
      Eigen::SelfAdjointEigenSolver<Matrix12d>(projected).eigenvalues();
    EXPECT_GT(values.minCoeff(), -1e-12 * projected.norm());
    // Projection removes only the negative part: exact - projected is negative semi-definite.
    EXPECT_LT(Eigen::SelfAdjointEigenSolver<Matrix12d>(exact - projected).eigenvalues().maxCoeff(),
      1e-12 * exact.norm());
  }
  // At the rest angle the exact stiffness is rank one and kept as is.
  const Matrix34d X = HingeAt(0.3, 0.2);
  const BendingElement e = MakeBendingElement(X);
  Matrix12d exact, projected;
  BendingEnergyDerivatives(e, 1.0, X, nullptr, &exact, HessianMode::Exact);
  BendingEnergyDerivatives(e, 1.0, X, nullptr, &projected, HessianMode::Projected);
  EXPECT_LT((exact - projected).norm(), 1e-14 * exact.norm());
}

TEST(BendingEnergy, CollapsedWingHasInfiniteEnergy)
{
  const BendingElement e = MakeBendingElement(HingeAt(0.0, 0.0));
  Matrix34d x = HingeAt(0.0, 0.0);
  x.col(2) = Eigen::Vector3d(0.6, 0.0, 0.0); // on the edge
  EXPECT_TRUE(std::isinf(BendingEnergy(e, 1.0, x)));
  Vector12d g = Vector12d::Constant(3.0);
  EXPECT_TRUE(std::isinf(BendingEnergyDerivatives(e, 1.0, x, &g, nullptr)));
  EXPECT_EQ(g[0], 3.0);
}

TEST(BendingEnergy, CylindricalBendingApproximatesPlateEnergy)
{
  // An equilateral mesh rolled onto a cylinder of radius R: the hinge sum approximates the
  // plate energy (B/2) k^2 per unit area (the scaling documented in BendingEnergy.h), for
  // curvature across x and across y alike.
  const int nx = 41, ny = 24;
  const double h = 0.5, rowHeight = h * std::sqrt(3.0) / 2.0;
  TriangleMesh flat;
  flat.Points.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      flat.Points.row(j * nx + i) << h * (i + 0.5 * (j % 2)), rowHeight * j, 0.0;
    }
  }
  std::vector<Eigen::Vector3i> triangles;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int v = j * nx + i, up = v + nx;
      if (j % 2 == 0)
      {
        triangles.emplace_back(v, v + 1, up);
        triangles.emplace_back(v + 1, up + 1, up);
      }
      else
      {
        triangles.emplace_back(v, v + 1, up + 1);
        triangles.emplace_back(v, up + 1, up);
      }
    }
  }
  flat.Triangles.resize(triangles.size(), 3);
  double area = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t)
  {
    flat.Triangles.row(t) = triangles[t].transpose();
  }
  for (Eigen::Index t = 0; t < flat.NumberOfTriangles(); ++t)
  {
    area += TriangleArea(flat, t);
  }
  const EdgeAdjacency adjacency = BuildEdgeAdjacency(flat);
  const double R = 6.0, B = 1.0;
  for (int direction = 0; direction < 2; ++direction)
  {
    double energy = 0.0;
    for (const Hinge& hinge : adjacency.Hinges)
    {
      Matrix34d X, x;
      for (int k = 0; k < 4; ++k)
      {
        X.col(k) = flat.Points.row(hinge.Vertices[k]).transpose();
        const double s = X(direction, k);
        x.col(k) = X.col(k);
        x(direction, k) = R * std::sin(s / R);
        x(2, k) = R * (1 - std::cos(s / R));
      }
      energy += BendingEnergy(MakeBendingElement(X), B, x);
    }
    const double plate = 0.5 * B / (R * R) * area;
    std::cout << "cylinder (curvature across " << (direction ? "y" : "x")
              << "): hinge energy / plate energy = " << energy / plate << "\n";
    // Interior density 1.125 (B/2) k^2; boundary edges carry no hinge (a few percent less).
    EXPECT_GT(energy / plate, 0.95);
    EXPECT_LT(energy / plate, 1.125);
  }
}

TEST(BendingEnergy, EdgeAdjacencyOfAGridAndOfANonManifoldFan)
{
  const TriangleMesh grid = Grid(4, 3); // 12 points, 12 triangles
  const EdgeAdjacency adjacency = BuildEdgeAdjacency(grid);
  // Edges: 3*3 horizontal + 4*2 vertical + 6 diagonals = 23; boundary 2*3 + 2*2 = 10.
  EXPECT_EQ(adjacency.BoundaryEdges.size(), 10u);
  EXPECT_EQ(adjacency.Hinges.size(), 13u);
  EXPECT_TRUE(adjacency.NonManifoldEdges.empty());
  for (const Hinge& h : adjacency.Hinges)
  {
    // x0 x1 is an edge of both triangles, x2 and x3 their opposite vertices.
    for (int side = 0; side < 2; ++side)
    {
      const auto tri = grid.Triangles.row(h.Triangles[side]);
      const int opposite = h.Vertices[2 + side];
      int found = 0;
      for (int k = 0; k < 3; ++k)
      {
        found += tri[k] == h.Vertices[0] || tri[k] == h.Vertices[1] || tri[k] == opposite;
      }
      EXPECT_EQ(found, 3);
    }
    // A flat grid: every rest angle is zero.
    Matrix34d X;
    for (int k = 0; k < 4; ++k)
    {
      X.col(k) = grid.Points.row(h.Vertices[k]).transpose();
    }
    EXPECT_NEAR(MakeBendingElement(X).RestAngle, 0.0, 1e-15);
  }

  TriangleMesh fan;
  fan.Points.resize(5, 3);
  fan.Points << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  fan.Triangles.resize(3, 3);
  fan.Triangles << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const EdgeAdjacency bad = BuildEdgeAdjacency(fan);
  ASSERT_EQ(bad.NonManifoldEdges.size(), 1u);
  EXPECT_EQ(bad.NonManifoldEdges[0][0], 0);
  EXPECT_EQ(bad.NonManifoldEdges[0][1], 1);
}

// A mesh with enough half-edges for the two-thread sort: the hinges and boundary edges in the
// order of a map keyed by (lower vertex, upper vertex), then triangle, as one sort gives them.
TEST(BendingEnergy, EdgeAdjacencyOfALargeMeshIsInEdgeOrder)
{
  TriangleMesh mesh;
  const int nx = 181, ny = 121;
  mesh.Points.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      mesh.Points.row(j * nx + i) << i, j, 0.0;
    }
  }
  // Vertices shuffled so that edge keys are not in the triangles' order.
  std::vector<int> shuffled(nx * ny);
  for (int k = 0; k < nx * ny; ++k)
  {
    shuffled[k] = static_cast<int>((static_cast<long long>(k) * 7919) % (nx * ny));
  }
  mesh.Triangles.resize(2 * (nx - 1) * (ny - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int a = shuffled[j * nx + i], b = shuffled[j * nx + i + 1],
                c = shuffled[(j + 1) * nx + i], d = shuffled[(j + 1) * nx + i + 1];
      mesh.Triangles.row(t++) << a, b, d;
      mesh.Triangles.row(t++) << a, d, c;
    }
  }
  ASSERT_GE(3 * mesh.Triangles.rows(), 100000);
  std::map<std::pair<int, int>, std::vector<std::array<int, 4>>> edges; // from, to, opp, t
  for (int s = 0; s < mesh.Triangles.rows(); ++s)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int from = mesh.Triangles(s, k), to = mesh.Triangles(s, (k + 1) % 3);
      edges[{ std::min(from, to), std::max(from, to) }].push_back(
        { from, to, mesh.Triangles(s, (k + 2) % 3), s });
    }
  }
  const EdgeAdjacency adjacency = BuildEdgeAdjacency(mesh);
  std::size_t hinge = 0, boundary = 0;
  for (const auto& edge : edges)
  {
    const std::vector<std::array<int, 4>>& half = edge.second;
    if (half.size() == 1)
    {
      ASSERT_LT(boundary, adjacency.BoundaryEdges.size());
      EXPECT_EQ(adjacency.BoundaryEdges[boundary][0], half[0][0]);
      EXPECT_EQ(adjacency.BoundaryEdges[boundary][1], half[0][1]);
      ++boundary;
      continue;
    }
    ASSERT_EQ(half.size(), 2u);
    ASSERT_LT(hinge, adjacency.Hinges.size());
    const Hinge& h = adjacency.Hinges[hinge++];
    EXPECT_EQ(h.Vertices[0], half[0][0]);
    EXPECT_EQ(h.Vertices[1], half[0][1]);
    EXPECT_EQ(h.Vertices[2], half[0][2]);
    EXPECT_EQ(h.Vertices[3], half[1][2]);
    EXPECT_EQ(h.Triangles[0], half[0][3]);
    EXPECT_EQ(h.Triangles[1], half[1][3]);
  }
  EXPECT_EQ(hinge, adjacency.Hinges.size());
  EXPECT_EQ(boundary, adjacency.BoundaryEdges.size());
  EXPECT_TRUE(adjacency.NonManifoldEdges.empty());
}
