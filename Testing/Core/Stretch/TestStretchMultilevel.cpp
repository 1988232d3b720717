// The preconditioning-only hierarchies of the stretch's multilevel solver (StretchMultilevel.h)
// on the stiffness of a noisy sheet, whose coarser meshes fail the simulation-level checks.
#include "MeshCoarsening.h"
#include "QuasistaticSolver.h"
#include "StretchConjugateGradient.h"
#include "StretchMultilevel.h"

#include "StructuredSheet.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <iostream>

using namespace foldremoval;
using namespace foldremoval::stretch;

namespace
{
/// A 40 x 20 mm sheet (0.5 mm spacing) with a fold across it and deterministic noise of
/// 0.1 mm, like an isosurface's.
TriangleMesh NoisySheet()
{
  return testmesh::StructuredSheet(40.0, 20.0, 0.5,
    [](double x, double y)
    {
      const double noise = std::sin(12.9898 * x + 78.233 * y) * 43758.5453;
      return 2.0 * std::exp(-std::pow((x - 20.0) / 3.0, 2)) +
        0.2 * (noise - std::floor(noise) - 0.5);
    });
}

/// The stiffness of the sheet after two load steps (the last matrix of a single-level solve).
QuasistaticStretchResult StretchedStiffness(const TriangleMesh& mesh)
{
  QuasistaticStretchOptions o;
  o.Multilevel = false;
  o.AutomaticStop = false;
  o.NumberOfLoadSteps = 2;
  o.EndForce = 0.05;
  o.ExportLastMatrix = true;
  return RunQuasistaticStretch(mesh, o);
}

using HierarchyMaker = std::function<void(
  const QuasistaticStretchResult&, const TriangleMesh&, MultilevelPreconditioner&)>;

void ExpectAValidPreconditioner(const HierarchyMaker& make, const char* name)
{
  const TriangleMesh mesh = NoisySheet();
  const QuasistaticStretchResult r = StretchedStiffness(mesh);
  ASSERT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  const SparseMatrixType& A = r.LastMatrix;
  ASSERT_GT(A.rows(), 0);
  MultilevelPreconditioner M;
  make(r, mesh, M);
  ASSERT_GE(M.Levels.size(), 1u);
  ASSERT_TRUE(M.SetMatrix(A)) << "the coarsest Galerkin matrix is not positive definite";

  // Symmetric and positive definite: x' M y = y' M x and x' M x > 0 for random vectors.
  const Eigen::Index n = A.rows();
  for (int trial = 0; trial < 3; ++trial)
  {
    const Eigen::VectorXd x = Eigen::VectorXd::Random(n), y = Eigen::VectorXd::Random(n);
    Eigen::VectorXd mx, my;
    M(x, mx);
    M(y, my);
    EXPECT_NEAR(x.dot(my), y.dot(mx), 1e-9 * std::abs(x.dot(my)) + 1e-300);
    EXPECT_GT(x.dot(mx), 0.0);
  }

  // Conjugate gradients on A x = b: far fewer iterations with the V-cycle than without.
  auto multiply = [&A](const Eigen::VectorXd& x, Eigen::VectorXd& y)
  { y = A.selfadjointView<Eigen::Lower>() * x; };
  auto identity = [](const Eigen::VectorXd& in, Eigen::VectorXd& out) { out = in; };
  const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
  Eigen::VectorXd plain, preconditioned;
  int plainIterations = 0, preconditionedIterations = 0;
  EXPECT_EQ(PreconditionedConjugateGradient(
              multiply, M, b, 1e-8, 2000, preconditioned, preconditionedIterations),
    KrylovOutcome::Converged);
  const KrylovOutcome plainOutcome =
    PreconditionedConjugateGradient(multiply, identity, b, 1e-8, 5000, plain, plainIterations);
  std::cout << name << ": " << M.Levels.size() << " smoothing levels, " << n << " dofs; CG "
            << preconditionedIterations << " iterations preconditioned, " << plainIterations
            << (plainOutcome == KrylovOutcome::Converged ? "" : "+") << " without\n";
  EXPECT_LT(5 * preconditionedIterations, plainIterations);
  const Eigen::VectorXd residual = A.selfadjointView<Eigen::Lower>() * preconditioned - b;
  EXPECT_LT(residual.norm(), 1e-7 * b.norm());
}
} // namespace

TEST(StretchMultilevel, NoisySheetMeshHierarchyPreconditionsConjugateGradients)
{
  ExpectAValidPreconditioner(
    [](const QuasistaticStretchResult& r, const TriangleMesh& mesh, MultilevelPreconditioner& M)
    {
      double seconds = 0.0;
      MakePreconditioningHierarchy(r.LastMatrixFreeIndex, static_cast<int>(r.LastMatrix.rows()),
        mesh.Points, CoarsenTriangleMesh(mesh, mesh.NumberOfPoints() / 6), 400, 6, true, M,
        seconds);
    },
    "mesh hierarchy");
}

TEST(StretchMultilevel, NoisySheetAggregationPreconditionsConjugateGradients)
{
  ExpectAValidPreconditioner(
    [](const QuasistaticStretchResult& r, const TriangleMesh& mesh, MultilevelPreconditioner& M)
    {
      double seconds = 0.0;
      MakeAggregationHierarchy(r.LastMatrixFreeIndex, static_cast<int>(r.LastMatrix.rows()),
        mesh.Points, CoarsenTriangleMesh(mesh, mesh.NumberOfPoints() / 6), 400, 6, M, seconds);
    },
    "smoothed aggregation");
}

TEST(StretchMultilevel, ClampPointsShareTheirCoarseDof)
{
  // Two coarse points on one clamp dof share one coarse dof (else the Galerkin matrix would
  // be singular); a constrained fine dof stays constrained on the coarse mesh.
  const TriangleMesh mesh = testmesh::StructuredSheet(6.0, 6.0, 1.0);
  const MeshCoarsening coarsening = CoarsenTriangleMesh(mesh, 16);
  std::vector<int> freeIndex(3 * mesh.NumberOfPoints());
  int next = 1;
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const bool band = mesh.Points(i, 0) < 0.5;
    freeIndex[3 * i] = band ? 0 : next++;
    freeIndex[3 * i + 1] = band ? -1 : next++;
    freeIndex[3 * i + 2] = band ? -1 : next++;
  }
  int coarseFree = 0;
  const std::vector<int> coarse = PreconditioningFreeIndex(freeIndex, coarsening, coarseFree);
  int bandPoints = 0, bandDof = -1;
  for (std::size_t v = 0; v < coarsening.CoarseToFine.size(); ++v)
  {
    if (mesh.Points(coarsening.CoarseToFine[v], 0) < 0.5)
    {
      ++bandPoints;
      EXPECT_EQ(coarse[3 * v + 1], -1);
      EXPECT_EQ(coarse[3 * v + 2], -1);
      bandDof = bandDof < 0 ? coarse[3 * v] : bandDof;
      EXPECT_EQ(coarse[3 * v], bandDof);
    }
  }
  EXPECT_GE(bandPoints, 2);
  const SparseMatrixType interpolation =
    CoarseInterpolation(freeIndex, next, coarsening, coarse, coarseFree, &mesh.Points);
  // Every column is reached, and a rigid rotation about z is carried exactly.
  Eigen::VectorXd coarseRotation = Eigen::VectorXd::Zero(coarseFree);
  for (std::size_t v = 0; v < coarsening.CoarseToFine.size(); ++v)
  {
    const Eigen::Vector3d x = coarsening.Coarse.Points.row(v).transpose();
    const Eigen::Vector3d u = Eigen::Vector3d::UnitZ().cross(x);
    for (int c = 0; c < 3; ++c)
    {
      if (coarse[3 * v + c] >= 0 && mesh.Points(coarsening.CoarseToFine[v], 0) >= 0.5)
      {
        coarseRotation[coarse[3 * v + c]] = u[c];
      }
    }
  }
  const Eigen::VectorXd fine = interpolation * coarseRotation;
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const Eigen::Vector3d u =
      Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d(mesh.Points.row(i).transpose()));
    bool nearBand = false;
    for (int k = 0; k < 3 && coarsening.HostTriangle[i] >= 0; ++k)
    {
      nearBand = nearBand ||
        mesh.Points(
          coarsening.CoarseToFine[coarsening.Coarse.Triangles(coarsening.HostTriangle[i], k)], 0) <
          0.5;
    }
    for (int c = 1; c < 3 && mesh.Points(i, 0) >= 0.5 && !nearBand; ++c)
    {
      EXPECT_NEAR(fine[freeIndex[3 * i + c]], u[c], 1e-12) << "point " << i;
    }
  }
}
