// The stretch assembly's work space and the multilevel preconditioner's Galerkin matrices and
// coarsest solve.
#include "StretchAssembly.h"
#include "StretchMultilevel.h"
#include "StretchProblem.h"

#include "StructuredSheet.h"
#include "TestMatrices.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace foldremoval;
using namespace foldremoval::stretch;

namespace
{
/// A wavy sheet of 22.4k triangles (the assembly's threaded path) and a state with some
/// displacement everywhere.
void WavySheetProblem(Problem& P, Eigen::VectorXd& u)
{
  const TriangleMesh mesh = testmesh::StructuredSheet(
    160.0, 70.0, 1.0, [](double x, double y) { return 2.0 * std::sin(0.3 * x) + 0.1 * y; });
  QuasistaticStretchOptions o;
  o.EndBandWidth = 0.5;
  ASSERT_EQ(BuildProblem(mesh, o, std::numeric_limits<double>::quiet_NaN(), P), "");
  u.resize(3 * P.NumberOfPoints);
  for (Eigen::Index i = 0; i < u.size(); ++i)
  {
    u[i] = 0.01 * std::sin(0.7 * static_cast<double>(i));
  }
}
} // namespace

TEST(StretchAssembly, ValuesScratchGivesTheSameMatrixAsTheWorkersOwnArray)
{
  Problem P;
  Eigen::VectorXd u;
  WavySheetProblem(P, u);
  ASSERT_GE(P.Triangles.rows(), 20000);
  const std::size_t n = static_cast<std::size_t>(P.Matrix.nonZeros());
  for (HessianMode mode : { HessianMode::Exact, HessianMode::Projected })
  {
    BendingAssembly own;
    std::vector<double> ownValues(n);
    Eigen::VectorXd ownGradient;
    const EnergyValue e0 = Assemble(P, u, 0.5, nullptr, mode, ownGradient, &ownValues, own);
    ASSERT_EQ(own.Values.size(), n);

    BendingAssembly lent;
    std::vector<double> scratch(n, 123.0), lentValues(n);
    lent.ValuesScratch = scratch.data();
    Eigen::VectorXd lentGradient;
    const EnergyValue e1 = Assemble(P, u, 0.5, nullptr, mode, lentGradient, &lentValues, lent);
    EXPECT_TRUE(lent.Values.empty()); // no array of its own
    EXPECT_EQ(e0.Total, e1.Total);
    EXPECT_EQ(ownGradient, lentGradient);
    EXPECT_EQ(ownValues, lentValues); // the same sums in the same order: bit for bit
    // The scratch held the worker's hinges' share, which is not zero.
    double share = 0.0;
    for (double v : scratch)
    {
      share += std::abs(v);
    }
    EXPECT_GT(share, 0.0);
  }
}

TEST(StretchMultilevel, CoarseMatrixIsTheGalerkinProductOfTheWholeMatrix)
{
  // A random symmetric matrix given by its lower triangle (with a few zero diagonal entries)
  // and a random prolongation.
  const int n = 60, m = 17;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::uniform_int_distribution<int> column(0, m - 1);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j)
  {
    dense(j, j) = j % 7 == 3 ? 0.0 : 4.0 + value(rng);
    for (int k = 0; k < 4; ++k)
    {
      const int i = j + 1 + static_cast<int>(rng() % 9);
      if (i < n)
      {
        dense(i, j) = dense(j, i) = value(rng);
      }
    }
  }
  const Eigen::MatrixXd denseLower = dense.triangularView<Eigen::Lower>();
  const SparseMatrixType lower = denseLower.sparseView();
  Eigen::MatrixXd prolongation = Eigen::MatrixXd::Zero(n, m);
  for (int i = 0; i < n; ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      prolongation(i, column(rng)) += 0.5 + 0.5 * value(rng);
    }
  }
  SmoothingLevel level;
  level.A = &lower;
  level.Transfer.Prolongation = prolongation.sparseView();
  level.Restriction = level.Transfer.Prolongation.transpose();
  const SparseMatrixType coarse = level.CoarseMatrix();

  const Eigen::MatrixXd expected = prolongation.transpose() * dense * prolongation;
  const Eigen::MatrixXd coarseLower = Eigen::MatrixXd(coarse);
  const Eigen::MatrixXd expectedLower = expected.triangularView<Eigen::Lower>();
  EXPECT_LT((coarseLower - expectedLower).cwiseAbs().maxCoeff(), 1e-12 * expected.norm());
  // Only the lower triangle is returned.
  const Eigen::MatrixXd upper = coarseLower.triangularView<Eigen::StrictlyUpper>();
  EXPECT_EQ(upper.norm(), 0.0);
}

// The matrix pattern of a sheet with enough free dofs for the pattern's threaded columns: each
// column's rows sorted, once each, starting at the diagonal, exactly the free dof pairs of the
// triangles' and hinges' vertices, and every element block's slots on its own entries.
TEST(StretchProblem, MatrixPatternHoldsEveryElementCouplingOnce)
{
  const TriangleMesh mesh = testmesh::StructuredSheet(
    200.0, 180.0, 1.0, [](double x, double y) { return 2.0 * std::sin(0.3 * x) + 0.1 * y; });
  QuasistaticStretchOptions o;
  o.EndBandWidth = 0.5;
  Problem P;
  ASSERT_EQ(BuildProblem(mesh, o, std::numeric_limits<double>::quiet_NaN(), P), "");
  ASSERT_GE(P.NumberOfFree, 100000);
  std::vector<Eigen::Triplet<double>> couplings;
  auto couple = [&](int a, int b)
  {
    for (int r = 0; r < 3; ++r)
    {
      for (int q = 0; q < 3; ++q)
      {
        const int i = P.FreeIndex[3 * a + r], j = P.FreeIndex[3 * b + q];
        if (i >= 0 && j >= 0)
        {
          couplings.emplace_back(std::max(i, j), std::min(i, j), 1.0);
        }
      }
    }
  };
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        couple(P.Triangles(t, a), P.Triangles(t, b));
      }
    }
  }
  ASSERT_FALSE(P.Hinges.empty());
  for (const Hinge& h : P.Hinges)
  {
    couple(h.Vertices[2], h.Vertices[3]);
  }
  SparseMatrixType expected(P.NumberOfFree, P.NumberOfFree);
  expected.setFromTriplets(couplings.begin(), couplings.end());
  ASSERT_EQ(P.Matrix.nonZeros(), expected.nonZeros());
  for (int c = 0; c <= P.NumberOfFree; ++c)
  {
    ASSERT_EQ(P.Matrix.outerIndexPtr()[c], expected.outerIndexPtr()[c]) << "column " << c;
  }
  for (Eigen::Index k = 0; k < P.Matrix.nonZeros(); ++k)
  {
    ASSERT_EQ(P.Matrix.innerIndexPtr()[k], expected.innerIndexPtr()[k]) << "entry " << k;
  }
  for (int c = 0; c < P.NumberOfFree; ++c)
  {
    ASSERT_EQ(P.Matrix.innerIndexPtr()[P.DiagonalSlot[c]], c);
  }
  // A triangle's diagonal block (vertex 0 with itself) holds its free dofs' entries.
  const int v = P.Triangles(0, 0);
  const std::array<int, 9>& slots = P.BlockSlots[P.TriangleBlocks[0][0]];
  for (int k = 0; k < 9; ++k)
  {
    const int row = P.FreeIndex[3 * v + k / 3], column = P.FreeIndex[3 * v + k % 3];
    if (row >= 0 && column >= 0 && row >= column && slots[k] >= 0)
    {
      EXPECT_EQ(P.Matrix.innerIndexPtr()[slots[k]], row);
      EXPECT_GE(slots[k], P.Matrix.outerIndexPtr()[column]);
      EXPECT_LT(slots[k], P.Matrix.outerIndexPtr()[column + 1]);
    }
  }
}

TEST(StretchMultilevel, SolvesTheCoarsestLevelOnOneBlasThreadWhateverItsSize)
{
  if (BlasThreadCount() == 0)
  {
    GTEST_SKIP() << "the BLAS loaded is not OpenBLAS";
  }
  const int before = BlasThreadCount();
  SetBlasThreadCount(2);
  // No smoothing levels: the V-cycle is the coarsest solve. 120k rows: a size at which
  // SparseCholesky alone keeps OpenBLAS's two threads (a sheet solved alone).
  const int n = 120000;
  const SparseCholesky::Matrix A = testmatrices::Laplacian(n, 0.1);
  MultilevelPreconditioner preconditioner;
  ASSERT_TRUE(preconditioner.Coarse.factorize(A));
  EXPECT_EQ(preconditioner.Coarse.lastCallBlasThreads(), 2);
  const Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  Eigen::VectorXd z;
  preconditioner(r, z);
  EXPECT_EQ(preconditioner.Coarse.lastCallBlasThreads(), 1);
  EXPECT_EQ(BlasThreadCount(), 2);
  EXPECT_LT((A * z - r).norm() / r.norm(), 1e-12);
  SetBlasThreadCount(before);
}
