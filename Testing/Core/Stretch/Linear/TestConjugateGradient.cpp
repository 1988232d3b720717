#include "ConjugateGradient.h"
#include "TestMatrices.h"

#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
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

TEST(ConjugateGradient, TruncatedStopsAtNegativeCurvatureWithADescentDirection)
{
  // An indefinite matrix: the 1-D Laplacian shifted so that its lowest modes have negative
  // eigenvalues, the rest positive (a stiffness with a few buckling modes). Plain CG runs out
  // its iterations on it (or breaks down late); truncated CG stops at the first direction of
  // negative curvature, early, and its iterate descends: b^T x > 0, the quadratic model
  // 1/2 x^T A x - b^T x below its value at 0.
  const int n = 400;
  const Matrix A = Laplacian(n, -0.02);
  // Mostly stiff modes, a little of the lowest (negative) one: the negative curvature shows
  // only once the Krylov space has reached it.
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i)
  {
    b[i] = std::sin(2.0 * i) + 1e-3 * std::sin(M_PI * (i + 1) / (n + 1));
  }
  auto multiply = [&A](const Eigen::VectorXd& x, Eigen::VectorXd& y) { y = A * x; };
  auto jacobi = [](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = r / 1.98; };
  Eigen::VectorXd x;
  int iterations = -1;
  double residual = -1.0;
  const foldremoval::ConjugateGradientStop stop =
    foldremoval::TruncatedConjugateGradient(multiply, jacobi, b, 1e-8, n, x, iterations, residual);
  EXPECT_EQ(stop, foldremoval::ConjugateGradientStop::NegativeCurvature);
  EXPECT_GT(iterations, 1);
  EXPECT_LT(iterations, n / 10);
  EXPECT_GT(b.dot(x), 0.0);
  EXPECT_LT(0.5 * x.dot(A * x) - b.dot(x), 0.0);
  // The residual it reports is that of the iterate returned.
  EXPECT_NEAR(residual, (b - A * x).norm() / b.norm(), 1e-8);
  std::cout << "truncated CG: negative curvature after " << iterations << " iterations\n";
  // The untruncated loop on the same system does not return a direction.
  Eigen::VectorXd y;
  int plainIterations = -1;
  EXPECT_FALSE(
    foldremoval::PreconditionedConjugateGradient(multiply, jacobi, b, 1e-8, n, y, plainIterations));
}

TEST(ConjugateGradient, TruncatedReturnsThePreconditionedSteepestDescentAtTheFirstDirection)
{
  // Negative definite along the first direction: the start M^-1 b is returned unchanged.
  const int n = 100;
  const Matrix negative = -Laplacian(n, 0.1);
  const Eigen::VectorXd b = RightHandSide(n);
  auto multiply = [&negative](const Eigen::VectorXd& v, Eigen::VectorXd& y) { y = negative * v; };
  auto jacobi = [](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = r / 2.1; };
  Eigen::VectorXd x;
  int iterations = -1;
  double residual = -1.0;
  EXPECT_EQ(
    foldremoval::TruncatedConjugateGradient(multiply, jacobi, b, 1e-8, n, x, iterations, residual),
    foldremoval::ConjugateGradientStop::NegativeCurvature);
  EXPECT_EQ(iterations, 1);
  EXPECT_LT((x - b / 2.1).norm(), 1e-14 * b.norm());
  // A preconditioner that is not positive definite along the residual (r^T M^-1 r <= 0) stops
  // it too, before a product with the matrix.
  const Matrix A = Laplacian(n, 0.1);
  auto multiplyA = [&A](const Eigen::VectorXd& v, Eigen::VectorXd& y) { y = A * v; };
  auto indefinite = [](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = -r; };
  EXPECT_EQ(foldremoval::TruncatedConjugateGradient(
              multiplyA, indefinite, b, 1e-8, n, x, iterations, residual),
    foldremoval::ConjugateGradientStop::NegativeCurvature);
  EXPECT_EQ(iterations, 0);
  // On a positive definite system it is the untruncated loop.
  Eigen::VectorXd y;
  int plain = -1;
  EXPECT_EQ(foldremoval::TruncatedConjugateGradient(
              multiplyA, jacobi, b, 1e-10, n, x, iterations, residual),
    foldremoval::ConjugateGradientStop::Converged);
  EXPECT_TRUE(
    foldremoval::PreconditionedConjugateGradient(multiplyA, jacobi, b, 1e-10, n, y, plain));
  EXPECT_EQ(iterations, plain);
  EXPECT_EQ(x, y);
  EXPECT_LE(residual, 1e-10);
}
