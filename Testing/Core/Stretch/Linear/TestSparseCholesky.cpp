#include "SparseCholesky.h"
#include "TestMatrices.h"

#include <gtest/gtest.h>

#include <vector>

namespace
{
using foldremoval::SparseCholesky;
using foldremoval::testmatrices::Laplacian;
}

TEST(SparseCholesky, SolvesSmallSPDSystem)
{
  const int n = 50;
  const SparseCholesky::Matrix A = Laplacian(n, 0.1);
  Eigen::VectorXd xTrue(n);
  for (int i = 0; i < n; ++i)
  {
    xTrue[i] = std::sin(0.3 * i) + 0.01 * i;
  }
  const Eigen::VectorXd b = A * xTrue;

  SparseCholesky chol;
  chol.analyzePattern(A);
  ASSERT_TRUE(chol.isAnalyzed());
  ASSERT_TRUE(chol.factorize(A));
  const Eigen::VectorXd x = chol.solve(b);
  EXPECT_LT((x - xTrue).norm() / xTrue.norm(), 1e-12);
}

TEST(SparseCholesky, ReusesSymbolicAnalysisForNewValues)
{
  const int n = 30;
  SparseCholesky chol;
  chol.analyzePattern(Laplacian(n, 0.5));
  for (double shift : { 0.5, 1.0, 3.0 })
  {
    const SparseCholesky::Matrix A = Laplacian(n, shift);
    ASSERT_TRUE(chol.factorize(A));
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
    EXPECT_LT((A * chol.solve(b) - b).norm(), 1e-12);
  }
}

TEST(SparseCholesky, ReportsIndefiniteMatrix)
{
  // Shift -3 makes the diagonal -1: negative definite, LLT must fail.
  const SparseCholesky::Matrix A = Laplacian(20, -3.0);
  SparseCholesky chol;
  chol.analyzePattern(A);
  EXPECT_FALSE(chol.factorize(A));
  EXPECT_FALSE(chol.isFactorized());
  EXPECT_THROW(chol.solve(Eigen::VectorXd::Ones(20)), std::logic_error);
}

TEST(SparseCholesky, RunsSmallMatricesOnOneBlasThreadAndRestoresTheCount)
{
  if (foldremoval::BlasThreadCount() == 0)
  {
    GTEST_SKIP() << "the BLAS loaded is not OpenBLAS";
  }
  const int before = foldremoval::BlasThreadCount();
  foldremoval::SetBlasThreadCount(2);
  const SparseCholesky::Matrix A = Laplacian(40, 0.1);
  SparseCholesky chol;
  ASSERT_TRUE(chol.factorize(A));
  EXPECT_EQ(chol.lastCallBlasThreads(), 1);
  EXPECT_EQ(foldremoval::BlasThreadCount(), 2);
  const Eigen::VectorXd x = chol.solve(Eigen::VectorXd::Ones(40));
  EXPECT_EQ(chol.lastCallBlasThreads(), 1);
  EXPECT_EQ(foldremoval::BlasThreadCount(), 2);
  EXPECT_LT((A * x - Eigen::VectorXd::Ones(40)).norm(), 1e-12);
  foldremoval::SetBlasThreadCount(before);
}
