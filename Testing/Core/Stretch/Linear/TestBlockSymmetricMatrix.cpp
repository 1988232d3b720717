#include "BlockSymmetricMatrix.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <random>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace
{
using foldremoval::BlockSymmetricMatrix;
using foldremoval::DofBlocks;
using foldremoval::LowerSymmetricProduct;
using foldremoval::VertexDofBlocks;
using Matrix = BlockSymmetricMatrix::Matrix;

/// The free numbering of a strip of vertices as the stretch makes it: vertices 0 and 1 are
/// clamped (their x dofs share one free dof, y and z free), vertex 2 has z constrained, the
/// others are free. Numbered vertex by vertex, so the clamp's dof sits among the others.
std::vector<int> StripFreeIndex(int vertices, int& numberOfFree)
{
  std::vector<int> freeIndex(3 * vertices);
  numberOfFree = 0;
  int clamp = -1;
  for (int i = 0; i < vertices; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      int& f = freeIndex[3 * i + c];
      if (i == 2 && c == 2)
      {
        f = -1;
      }
      else if (i < 2 && c == 0)
      {
        if (clamp < 0)
        {
          clamp = numberOfFree++;
        }
        f = clamp;
      }
      else
      {
        f = numberOfFree++;
      }
    }
  }
  return freeIndex;
}

/// A random symmetric matrix coupling the dofs of vertices up to `reach` apart (lower triangle),
/// and of `farPairs` random pairs of vertices anywhere.
Matrix RandomCoupling(
  const std::vector<int>& freeIndex, int numberOfFree, int reach, unsigned seed, int farPairs = 0)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  const int vertices = static_cast<int>(freeIndex.size() / 3);
  std::uniform_int_distribution<int> vertex(0, vertices - 1);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < vertices; ++i)
  {
    for (int j = i; j < vertices && j <= i + reach; ++j)
    {
      pairs.emplace_back(i, j);
    }
  }
  for (int k = 0; k < farPairs; ++k)
  {
    const int i = vertex(random), j = vertex(random);
    pairs.emplace_back(std::min(i, j), std::max(i, j));
  }
  std::vector<Eigen::Triplet<double>> entries;
  for (const auto& [i, j] : pairs)
  {
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        const int r = freeIndex[3 * i + a], c = freeIndex[3 * j + b];
        if (r >= 0 && c >= 0)
        {
          const double v = value(random) + (r == c ? 10.0 : 0.0);
          entries.emplace_back(std::max(r, c), std::min(r, c), v);
        }
      }
    }
  }
  Matrix lower(numberOfFree, numberOfFree);
  lower.setFromTriplets(entries.begin(), entries.end()); // the clamp's duplicates add up
  return lower;
}
}

TEST(BlockSymmetricMatrix, VertexBlocksGroupAVertexsConsecutiveFreeDofs)
{
  int numberOfFree = 0;
  const std::vector<int> freeIndex = StripFreeIndex(5, numberOfFree);
  ASSERT_EQ(numberOfFree, 13); // the clamp, 2 x (y, z), (x, y) of vertex 2, 2 x (x, y, z)
  const DofBlocks blocks = VertexDofBlocks(freeIndex, numberOfFree);
  // Vertex 0 (the clamp's dof was numbered with it, then its y and z), vertices 3 and 4, then
  // the 4 free dofs that are not a vertex's three consecutive ones: blocks of one.
  EXPECT_EQ(blocks.NumberOfBlocks, 3 + 4);
  for (int v : { 0, 3, 4 })
  {
    const int f = freeIndex[3 * v];
    EXPECT_EQ(blocks.Block[f], blocks.Block[f + 1]);
    EXPECT_EQ(blocks.Block[f], blocks.Block[f + 2]);
    EXPECT_EQ(blocks.Slot[f + 2], 2);
  }
  EXPECT_NE(blocks.Block[freeIndex[4]], blocks.Block[freeIndex[5]]); // vertex 1: y, z alone
  EXPECT_NE(blocks.Block[freeIndex[6]], blocks.Block[freeIndex[7]]); // vertex 2: x, y alone
}

TEST(BlockSymmetricMatrix, ProductEqualsTheScalarSymmetricProduct)
{
  int numberOfFree = 0;
  const std::vector<int> freeIndex = StripFreeIndex(40, numberOfFree);
  const Matrix lower = RandomCoupling(freeIndex, numberOfFree, 3, 7);
  BlockSymmetricMatrix blocks;
  blocks.SetPattern(lower, VertexDofBlocks(freeIndex, numberOfFree));
  blocks.SetValues(lower);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Eigen::VectorXd x(numberOfFree);
  for (Eigen::Index f = 0; f < x.size(); ++f)
  {
    x[f] = value(random);
  }
  const Eigen::VectorXd expected = lower.selfadjointView<Eigen::Lower>() * x;
  Eigen::VectorXd xp, yp;
  blocks.Pad(x, xp);
  ASSERT_EQ(xp.size(), 3 * blocks.NumberOfBlocks());
  const Eigen::VectorXd half = Eigen::VectorXd::Constant(numberOfFree, 0.5);
  blocks.Pad(half, yp);
  blocks.SubtractProduct(xp, yp); // y = 0.5 - A x
  Eigen::VectorXd y;
  blocks.Unpad(yp, y);
  // Single-precision off-diagonal values: relative error about 1e-7.
  EXPECT_LT((half - y - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff());
  // The padding (slots of the blocks of one dof) stays exactly zero.
  Eigen::VectorXd padding = yp;
  for (int f = 0; f < numberOfFree; ++f)
  {
    padding[blocks.PaddedIndex(f)] = 0.0;
  }
  EXPECT_GT(yp.size(), numberOfFree);
  EXPECT_EQ(padding.cwiseAbs().maxCoeff(), 0.0);

  // New values with the same pattern: the product follows them.
  Matrix doubled = 2.0 * lower;
  blocks.SetValues(doubled);
  yp.setZero(xp.size());
  blocks.SubtractProduct(xp, yp);
  blocks.Unpad(yp, y);
  EXPECT_LT((y + 2.0 * expected).cwiseAbs().maxCoeff(), 2e-6 * expected.cwiseAbs().maxCoeff());
}

Eigen::VectorXd RandomVector(Eigen::Index size, unsigned seed)
{
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Eigen::VectorXd x(size);
  for (Eigen::Index f = 0; f < x.size(); ++f)
  {
    x[f] = value(random);
  }
  return x;
}

// Large enough for the second thread (20,000 columns), with couplings far apart so that the
// first half has entries in the second half's rows (the deferred ones).
TEST(BlockSymmetricMatrix, LargeProductIsTheSameOnOneThreadOrTwo)
{
  int numberOfFree = 0;
  const std::vector<int> freeIndex = StripFreeIndex(30000, numberOfFree);
  const Matrix lower = RandomCoupling(freeIndex, numberOfFree, 3, 17, 500);
  BlockSymmetricMatrix blocks;
  blocks.SetPattern(lower, VertexDofBlocks(freeIndex, numberOfFree));
  blocks.SetValues(lower);
  EXPECT_GT(blocks.NumberOfDeferredBlocks(), 100);
  EXPECT_EQ(blocks.IsThreaded(), std::thread::hardware_concurrency() > 1);
  const Eigen::VectorXd x = RandomVector(numberOfFree, 19);
  const Eigen::VectorXd expected = lower.selfadjointView<Eigen::Lower>() * x;
  Eigen::VectorXd xp, twoThreads, oneThread, y;
  blocks.Pad(x, xp);
  twoThreads.setZero(xp.size());
  blocks.SubtractProduct(xp, twoThreads);
  blocks.SetSingleThreaded(true);
  EXPECT_FALSE(blocks.IsThreaded());
  oneThread.setZero(xp.size());
  blocks.SubtractProduct(xp, oneThread);
  EXPECT_EQ((twoThreads - oneThread).cwiseAbs().maxCoeff(), 0.0);
  blocks.Unpad(twoThreads, y);
  EXPECT_LT((y + expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff());
}

TEST(LowerSymmetricProduct, EqualsTheSymmetricProductOnOneThreadOrTwo)
{
  for (int vertices : { 50, 30000 })
  {
    int numberOfFree = 0;
    const std::vector<int> freeIndex = StripFreeIndex(vertices, numberOfFree);
    const Matrix lower = RandomCoupling(freeIndex, numberOfFree, 3, 23, vertices / 50);
    LowerSymmetricProduct product;
    product.SetPattern(lower);
    EXPECT_EQ(product.IsThreaded(), vertices > 10000 && std::thread::hardware_concurrency() > 1);
    EXPECT_GT(product.NumberOfDeferredEntries(), 0) << vertices << " vertices";
    const Eigen::VectorXd x = RandomVector(numberOfFree, 29);
    const Eigen::VectorXd expected = lower.selfadjointView<Eigen::Lower>() * x;
    Eigen::VectorXd y = Eigen::VectorXd::Constant(numberOfFree, 7.0), single;
    product.Multiply(lower, x, y); // overwrites y
    EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-13 * expected.cwiseAbs().maxCoeff())
      << vertices << " vertices";
    product.SetSingleThreaded(true);
    product.Multiply(lower, x, single);
    EXPECT_EQ((y - single).cwiseAbs().maxCoeff(), 0.0) << vertices << " vertices";
    // Another matrix of this size but another pattern is refused.
    const Matrix other = RandomCoupling(freeIndex, numberOfFree, 2, 23);
    EXPECT_THROW(product.Multiply(other, x, y), std::invalid_argument);
  }
}

TEST(BlockSymmetricMatrix, DiagonalBlockInverseInvertsTheFilledSlotsOnly)
{
  int numberOfFree = 0;
  const std::vector<int> freeIndex = StripFreeIndex(6, numberOfFree);
  const Matrix lower = RandomCoupling(freeIndex, numberOfFree, 1, 3);
  const Eigen::MatrixXd full = Eigen::MatrixXd(Matrix(lower.selfadjointView<Eigen::Lower>()));
  const DofBlocks dofBlocks = VertexDofBlocks(freeIndex, numberOfFree);
  BlockSymmetricMatrix blocks;
  blocks.SetPattern(lower, dofBlocks);
  blocks.SetValues(lower);
  for (int b = 0; b < blocks.NumberOfBlocks(); ++b)
  {
    std::vector<int> dofs;
    for (int f = 0; f < numberOfFree; ++f)
    {
      if (dofBlocks.Block[f] == b)
      {
        dofs.push_back(f);
      }
    }
    const Eigen::Matrix3d inverse = blocks.DiagonalBlockInverse(b);
    const int n = static_cast<int>(dofs.size());
    Eigen::MatrixXd block(n, n), inverseBlock(n, n);
    for (int r = 0; r < n; ++r)
    {
      for (int c = 0; c < n; ++c)
      {
        block(r, c) = full(dofs[r], dofs[c]);
        inverseBlock(r, c) = inverse(dofBlocks.Slot[dofs[r]], dofBlocks.Slot[dofs[c]]);
      }
    }
    EXPECT_LT((inverseBlock * block - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-12)
      << "block " << b;
    // Slots no dof fills: zero rows and columns.
    EXPECT_NEAR(inverse.cwiseAbs().sum(), inverseBlock.cwiseAbs().sum(), 1e-12) << "block " << b;
  }
}

TEST(BlockSymmetricMatrix, RefusesInconsistentBlocksAndPatterns)
{
  int numberOfFree = 0;
  const std::vector<int> freeIndex = StripFreeIndex(6, numberOfFree);
  const Matrix lower = RandomCoupling(freeIndex, numberOfFree, 1, 5);
  DofBlocks twice = VertexDofBlocks(freeIndex, numberOfFree);
  twice.Block[1] = twice.Block[0];
  twice.Slot[1] = twice.Slot[0]; // two dofs in one slot
  BlockSymmetricMatrix blocks;
  EXPECT_THROW(blocks.SetPattern(lower, twice), std::invalid_argument);
  EXPECT_THROW(
    VertexDofBlocks(freeIndex, numberOfFree - 1), std::invalid_argument); // an index too large
  DofBlocks tooFew = VertexDofBlocks(freeIndex, numberOfFree);
  tooFew.Block.pop_back();
  tooFew.Slot.pop_back();
  EXPECT_THROW(blocks.SetPattern(lower, tooFew), std::invalid_argument);
  blocks.SetPattern(lower, VertexDofBlocks(freeIndex, numberOfFree));
  const Matrix other = RandomCoupling(freeIndex, numberOfFree, 2, 5);
  EXPECT_THROW(blocks.SetValues(other), std::invalid_argument);
}
