#include "ConjugateGradient.h"
#include "TestMatrices.h"

#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace
{
using Matrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using foldremoval::testmatrices::Laplacian;

Eigen::VectorXd RightHandSide(int n)
{
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i)
  {
    b[i] = std::sin(0.3 * i) + 0.01 * i;
  }
  return b;
}
}

TEST(ConjugateGradient, ReachesTheToleranceOnTheTrueResidual)
{
  const int n = 200;
  const Matrix A = Laplacian(n, 0.01);
  const Eigen::VectorXd b = RightHandSide(n);
  auto multiply = [&A](const Eigen::VectorXd& x, Eigen::VectorXd& y) { y = A * x; };
  auto jacobi = [](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = r / 2.01; };
  for (double tolerance : { 1e-2, 1e-8 })
  {
    Eigen::VectorXd x;
    int iterations = -1;
    EXPECT_TRUE(foldremoval::PreconditionedConjugateGradient(
      multiply, jacobi, b, tolerance, n, x, iterations));
    EXPECT_LE((b - A * x).norm(), tolerance * b.norm());
    EXPECT_GT(iterations, 0);
    EXPECT_LE(iterations, n);
  }
}

TEST(ConjugateGradient, ExactPreconditionerNeedsNoIteration)
{
  const int n = 50;
  const Matrix A = Laplacian(n, 0.1);
  const Eigen::VectorXd b = RightHandSide(n);
  const Eigen::MatrixXd inverse = Eigen::MatrixXd(A).inverse();
  auto multiply = [&A](const Eigen::VectorXd& x, Eigen::VectorXd& y) { y = A * x; };
  auto exact = [&inverse](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = inverse * r; };
  Eigen::VectorXd x;
  int iterations = -1;
  EXPECT_TRUE(
    foldremoval::PreconditionedConjugateGradient(multiply, exact, b, 1e-10, 10, x, iterations));
  EXPECT_EQ(iterations, 0);
}

TEST(ConjugateGradient, ReportsIndefiniteMatricesAndTheIterationLimit)
{
  const int n = 100;
  const Eigen::VectorXd b = RightHandSide(n);
  auto identity = [](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = r; };
  Eigen::VectorXd x;
  int iterations = -1;
  // Negative definite: breakdown at the first search direction.
  const Matrix negative = -Laplacian(n, 0.1);
  auto multiplyNegative = [&negative](const Eigen::VectorXd& v, Eigen::VectorXd& y)
  { y = negative * v; };
  EXPECT_FALSE(foldremoval::PreconditionedConjugateGradient(
    multiplyNegative, identity, b, 1e-8, n, x, iterations));
  // SPD but too few iterations for the tolerance.
  const Matrix A = Laplacian(n, 0.0);
  auto multiply = [&A](const Eigen::VectorXd& v, Eigen::VectorXd& y) { y = A * v; };
  EXPECT_FALSE(
    foldremoval::PreconditionedConjugateGradient(multiply, identity, b, 1e-10, 5, x, iterations));
  EXPECT_GT((b - A * x).norm(), 1e-10 * b.norm());
}
