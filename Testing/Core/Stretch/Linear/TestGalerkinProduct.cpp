#include "GalerkinProduct.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

namespace
{
using foldremoval::GalerkinLowerProduct;
using foldremoval::GalerkinMatrix;
using foldremoval::TransposedProduct;

/// A random symmetric matrix's lower triangle: each row couples to a few random rows within a
/// band (some entries explicitly zero, as a stiffness pattern has them), the diagonal dominant.
GalerkinMatrix RandomLower(int n, unsigned seed)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::uniform_int_distribution<int> offset(1, 40);
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < n; ++j)
  {
    t.emplace_back(j, j, 20.0 + value(random));
    for (int k = 0; k < 6; ++k)
    {
      const int i = j + offset(random);
      if (i < n)
      {
        t.emplace_back(i, j, k == 5 ? 0.0 : value(random));
      }
    }
  }
  GalerkinMatrix lower(n, n);
  lower.setFromTriplets(t.begin(), t.end());
  return lower;
}

/// A random interpolation from `coarse` dofs: every fine row one to three entries, near the
/// row's place scaled to the coarse numbering (as a prolongation between meshes).
GalerkinMatrix RandomProlongation(int fine, int coarse, unsigned seed)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> weight(0.1, 1.0);
  std::uniform_int_distribution<int> count(1, 3), spread(-3, 3);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < fine; ++i)
  {
    const int centre = static_cast<int>(static_cast<long long>(i) * coarse / fine);
    for (int k = count(random); k > 0; --k)
    {
      const int j = std::min(coarse - 1, std::max(0, centre + spread(random)));
      t.emplace_back(i, j, weight(random));
    }
  }
  GalerkinMatrix p(fine, coarse);
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

/// The Galerkin lower triangle as the solver formed it before (Eigen's products, one thread).
GalerkinMatrix Reference(const GalerkinMatrix& lower, const GalerkinMatrix& p)
{
  const GalerkinMatrix r = p.transpose();
  const GalerkinMatrix m = r * (lower * p);
  const Eigen::VectorXd diagonal = lower.diagonal();
  const GalerkinMatrix scaled = diagonal.asDiagonal() * p;
  const GalerkinMatrix diagonalPart = r * scaled;
  const GalerkinMatrix sum = m + GalerkinMatrix(m.transpose()) - diagonalPart;
  return sum.triangularView<Eigen::Lower>();
}

/// Same pattern (the same rows in the same order) and the same values, bit for bit.
void ExpectIdentical(const GalerkinMatrix& a, const GalerkinMatrix& b)
{
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  ASSERT_EQ(a.nonZeros(), b.nonZeros());
  for (Eigen::Index j = 0; j <= a.cols(); ++j)
  {
    ASSERT_EQ(a.outerIndexPtr()[j], b.outerIndexPtr()[j]) << "column " << j;
  }
  for (Eigen::Index k = 0; k < a.nonZeros(); ++k)
  {
    ASSERT_EQ(a.innerIndexPtr()[k], b.innerIndexPtr()[k]) << "entry " << k;
    ASSERT_EQ(a.valuePtr()[k], b.valuePtr()[k]) << "entry " << k;
  }
}

// Every chunking on one or two threads gives Eigen's serial products bit for bit, on a matrix
// large enough for the threaded default, and the result is P^T A P's lower triangle.
TEST(GalerkinProduct, EqualsTheSerialProductsBitForBit)
{
  const int fine = 40000, coarse = 7000;
  const GalerkinMatrix lower = RandomLower(fine, 7);
  const GalerkinMatrix p = RandomProlongation(fine, coarse, 11);
  const GalerkinMatrix r = p.transpose();
  const GalerkinMatrix reference = Reference(lower, p);
  ExpectIdentical(GalerkinLowerProduct(lower, p, r), reference);
  for (int threads : { 1, 2 })
  {
    for (int chunks : { 1, 3, 8, 61 })
    {
      SCOPED_TRACE(testing::Message() << threads << " threads, " << chunks << " chunks");
      ExpectIdentical(GalerkinLowerProduct(lower, p, r, threads, chunks), reference);
    }
  }
  // P^T A P itself, A the whole symmetric matrix.
  const GalerkinMatrix full = lower.selfadjointView<Eigen::Lower>();
  const GalerkinMatrix product = r * full * p;
  const GalerkinMatrix expected = product.triangularView<Eigen::Lower>();
  EXPECT_LT((GalerkinLowerProduct(lower, p, r, 2, 5) - expected).norm(), 1e-12 * expected.norm());
}

// A coarse level with fewer columns than chunks, and a single coarse column.
TEST(GalerkinProduct, MoreChunksThanColumns)
{
  const GalerkinMatrix lower = RandomLower(50, 3);
  for (int coarse : { 1, 4 })
  {
    const GalerkinMatrix p = RandomProlongation(50, coarse, 5);
    const GalerkinMatrix r = p.transpose();
    ExpectIdentical(GalerkinLowerProduct(lower, p, r, 2, 16), Reference(lower, p));
  }
}

TEST(GalerkinProduct, RejectsMismatchedSizes)
{
  const GalerkinMatrix lower = RandomLower(40, 1);
  const GalerkinMatrix p = RandomProlongation(40, 8, 2);
  const GalerkinMatrix wrong = RandomProlongation(39, 8, 2);
  EXPECT_THROW(
    GalerkinLowerProduct(lower, wrong, GalerkinMatrix(wrong.transpose())), std::invalid_argument);
  EXPECT_THROW(GalerkinLowerProduct(lower, p, p), std::invalid_argument);
}
} // namespace

// The transfers of the multilevel cycle: B^T x on one thread or two, against Eigen's product.
TEST(GalerkinProduct, TransposedProductIsTheSameOnOneThreadOrTwo)
{
  const GalerkinMatrix p = RandomProlongation(60000, 9000, 13);
  const GalerkinMatrix r = p.transpose();
  std::mt19937 random(17);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Eigen::VectorXd fine(p.rows()), coarse(p.cols());
  for (Eigen::Index i = 0; i < fine.size(); ++i)
  {
    fine[i] = value(random);
  }
  for (Eigen::Index i = 0; i < coarse.size(); ++i)
  {
    coarse[i] = value(random);
  }
  Eigen::VectorXd one, two;
  // The restriction P^T r from P (9000 columns: one thread by default), and the prolongation
  // P e from P^T (60000 columns: two threads by default).
  TransposedProduct(p, fine, one, 1);
  TransposedProduct(p, fine, two, 2);
  EXPECT_EQ(one, two);
  const Eigen::VectorXd restricted = r * fine;
  EXPECT_LT((one - restricted).cwiseAbs().maxCoeff(), 1e-13 * restricted.cwiseAbs().maxCoeff());
  TransposedProduct(r, coarse, one, 1);
  TransposedProduct(r, coarse, two);
  EXPECT_EQ(one, two);
  const Eigen::VectorXd prolonged = p * coarse;
  EXPECT_LT((one - prolonged).cwiseAbs().maxCoeff(), 1e-13 * prolonged.cwiseAbs().maxCoeff());
  EXPECT_THROW(TransposedProduct(p, coarse, one), std::invalid_argument);
}
