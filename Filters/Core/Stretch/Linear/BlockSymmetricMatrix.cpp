#include "BlockSymmetricMatrix.h"

#include "ParallelFor.h"

#include <Eigen/LU>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <thread>

namespace foldremoval
{
namespace
{
/// From this many blocks the pattern's columns are sorted, and the entries' slots found, on two
/// threads.
constexpr int PatternThreadedBlocks = 20000;

/// Runs columns(first, last) on [split, n) and on [0, split): on two threads when `threaded`,
/// else one after the other (the same arithmetic either way: each half writes its own rows).
template <class Columns>
void RunHalves(int split, int n, bool threaded, const Columns& columns)
{
  if (threaded)
  {
    std::thread second([&] { columns(split, n); });
    columns(0, split);
    second.join();
  }
  else
  {
    columns(split, n);
    columns(0, split);
  }
}

/// Walks a ColumnSplit's deferred entries column by column, for columns visited in order.
struct DeferredCursor
{
  const ColumnSplit& Split;
  std::size_t Next = 0;

  /// Where column j's own entries end: at its first deferred entry (rows are sorted, so the
  /// deferred ones come last), else at columnEnd.
  int OwnEnd(int j, int columnEnd)
  {
    const std::size_t count = this->Split.Deferred.size();
    const int end = this->Next < count && this->Split.DeferredColumns[this->Next] == j
      ? this->Split.Deferred[this->Next]
      : columnEnd;
    while (this->Next < count && this->Split.DeferredColumns[this->Next] == j)
    {
      ++this->Next;
    }
    return end;
  }
};

} // namespace

ColumnSplit SplitColumns(const int* start, const int* rows, int columns, bool diagonalInColumns)
{
  ColumnSplit split;
  const long long work =
    static_cast<long long>(start[columns] - start[0]) + (diagonalInColumns ? 0 : columns);
  split.Split = columns;
  for (int j = 0; j < columns; ++j)
  {
    if (2LL * (start[j] - start[0] + (diagonalInColumns ? 0 : j)) >= work)
    {
      split.Split = j;
      break;
    }
  }
  for (int j = 0; j < split.Split; ++j)
  {
    for (int k = start[j]; k < start[j + 1]; ++k)
    {
      if (rows[k] >= split.Split)
      {
        split.Deferred.push_back(k);
        split.DeferredColumns.push_back(j);
      }
    }
  }
  // Below this many columns a product takes well under a millisecond, and starting a thread
  // costs tens of microseconds.
  constexpr int ThreadedMinimumColumns = 20000;
  split.Threaded = columns >= ThreadedMinimumColumns && std::thread::hardware_concurrency() > 1;
  return split;
}

void LowerSymmetricProduct::SetPattern(const Matrix& lower)
{
  if (lower.rows() != lower.cols() || !lower.isCompressed())
  {
    throw std::invalid_argument("LowerSymmetricProduct: the matrix must be square and compressed");
  }
  const int* start = lower.outerIndexPtr();
  const int* rows = lower.innerIndexPtr();
  for (Eigen::Index j = 0; j < lower.cols(); ++j)
  {
    for (int k = start[j]; k < start[j + 1]; ++k)
    {
      if (rows[k] < j || (k > start[j] && rows[k] <= rows[k - 1]))
      {
        throw std::invalid_argument(
          "LowerSymmetricProduct: the matrix must be lower triangular with sorted rows");
      }
    }
  }
  this->Columns = SplitColumns(
    lower.outerIndexPtr(), lower.innerIndexPtr(), static_cast<int>(lower.cols()), true);
  this->NonZeros = lower.nonZeros();
}

void LowerSymmetricProduct::Multiply(
  const Matrix& lower, const Eigen::VectorXd& x, Eigen::VectorXd& y) const
{
  if (lower.nonZeros() != this->NonZeros || !lower.isCompressed())
  {
    throw std::invalid_argument(
      "LowerSymmetricProduct: the matrix does not have the pattern given to SetPattern");
  }
  const int n = static_cast<int>(lower.cols());
  y.resize(n);
  const int* start = lower.outerIndexPtr();
  const int* rows = lower.innerIndexPtr();
  const double* values = lower.valuePtr();
  const double* xp = x.data();
  double* yp = y.data();
  const ColumnSplit& split = this->Columns;
  // Columns [first, last), whose rows this part owns (and zeroes first). The rows are sorted, so
  // a column's diagonal comes first and its deferred entries (the first part's rows >= Split)
  // last; those add only their mirror here.
  auto columns = [=, &split](int first, int last)
  {
    std::fill(yp + first, yp + last, 0.0);
    DeferredCursor cursor{ split };
    for (int j = first; j < last; ++j)
    {
      const double xj = xp[j];
      int k = start[j];
      const int columnEnd = start[j + 1];
      double sum = 0.0;
      if (k < columnEnd && rows[k] == j)
      {
        sum = values[k] * xj;
        ++k;
      }
      const int ownEnd = cursor.OwnEnd(j, columnEnd);
      for (; k < ownEnd; ++k)
      {
        const int i = rows[k];
        const double a = values[k];
        yp[i] += a * xj;
        sum += a * xp[i];
      }
      for (; k < columnEnd; ++k)
      {
        sum += values[k] * xp[rows[k]];
      }
      yp[j] += sum;
    }
  };
  RunHalves(split.Split, n, this->IsThreaded(), columns);
  for (std::size_t q = 0; q < split.Deferred.size(); ++q)
  {
    const int k = split.Deferred[q];
    yp[rows[k]] += values[k] * xp[split.DeferredColumns[q]];
  }
}

DofBlocks VertexDofBlocks(const std::vector<int>& freeIndex, int numberOfFree)
{
  for (int f : freeIndex)
  {
    if (f < -1 || f >= numberOfFree)
    {
      throw std::invalid_argument("VertexDofBlocks: a free index lies outside [-1, numberOfFree)");
    }
  }
  DofBlocks blocks;
  blocks.Block.assign(numberOfFree, -1);
  blocks.Slot.assign(numberOfFree, 0);
  for (std::size_t i = 0; 3 * i + 2 < freeIndex.size(); ++i)
  {
    const int f = freeIndex[3 * i];
    if (f >= 0 && freeIndex[3 * i + 1] == f + 1 && freeIndex[3 * i + 2] == f + 2 &&
      blocks.Block[f] < 0)
    {
      for (int q = 0; q < 3; ++q)
      {
        blocks.Block[f + q] = blocks.NumberOfBlocks;
        blocks.Slot[f + q] = q;
      }
      ++blocks.NumberOfBlocks;
    }
  }
  for (int f = 0; f < numberOfFree; ++f)
  {
    if (blocks.Block[f] < 0)
    {
      blocks.Block[f] = blocks.NumberOfBlocks++;
    }
  }
  return blocks;
}

void BlockSymmetricMatrix::SetPattern(const Matrix& lower, const DofBlocks& blocks)
{
  const int n = static_cast<int>(lower.outerSize());
  const int numberOfBlocks = blocks.NumberOfBlocks;
  if (lower.rows() != n || static_cast<int>(blocks.Block.size()) != n ||
    static_cast<int>(blocks.Slot.size()) != n)
  {
    throw std::invalid_argument(
      "BlockSymmetricMatrix: the matrix must be square with one block per dof");
  }
  this->DofPadded.resize(n);
  this->FilledSlots.assign(numberOfBlocks, 0);
  for (int f = 0; f < n; ++f)
  {
    const int b = blocks.Block[f], s = blocks.Slot[f];
    if (b < 0 || b >= numberOfBlocks || s < 0 || s > 2 || (this->FilledSlots[b] & (1 << s)))
    {
      throw std::invalid_argument(
        "BlockSymmetricMatrix: a dof's block or slot is out of range or taken");
    }
    this->FilledSlots[b] |= static_cast<unsigned char>(1 << s);
    this->DofPadded[f] = 3 * b + s;
  }
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  // Rows of each block column: counted, written in place, then each column sorted and made
  // unique (the columns on two threads for large matrices: the same result either way).
  const bool threaded = numberOfBlocks >= PatternThreadedBlocks && ThreadCount() > 1;
  const int threads = threaded ? 2 : 1;
  std::vector<int> start(static_cast<std::size_t>(numberOfBlocks) + 1, 0);
  for (int j = 0; j < n; ++j)
  {
    for (int k = outer[j]; k < outer[j + 1]; ++k)
    {
      const int bi = blocks.Block[inner[k]], bj = blocks.Block[j];
      if (bi != bj)
      {
        ++start[std::min(bi, bj) + 1];
      }
    }
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> candidates(start[numberOfBlocks]);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int j = 0; j < n; ++j)
    {
      for (int k = outer[j]; k < outer[j + 1]; ++k)
      {
        const int bi = blocks.Block[inner[k]], bj = blocks.Block[j];
        if (bi != bj)
        {
          candidates[fill[std::min(bi, bj)]++] = std::max(bi, bj);
        }
      }
    }
  }
  this->ColumnStart.assign(numberOfBlocks + 1, 0);
  ParallelFor(0, numberOfBlocks, threads,
    [&](int lo, int hi)
    {
      for (int b = lo; b < hi; ++b)
      {
        int* first = candidates.data() + start[b];
        int* last = candidates.data() + start[b + 1];
        std::sort(first, last);
        this->ColumnStart[b + 1] = static_cast<int>(std::unique(first, last) - first);
      }
    });
  std::partial_sum(this->ColumnStart.begin(), this->ColumnStart.end(), this->ColumnStart.begin());
  this->Rows.resize(this->ColumnStart[numberOfBlocks]);
  for (int b = 0; b < numberOfBlocks; ++b)
  {
    std::copy(candidates.begin() + start[b],
      candidates.begin() + start[b] + (this->ColumnStart[b + 1] - this->ColumnStart[b]),
      this->Rows.begin() + this->ColumnStart[b]);
  }
  std::vector<int>().swap(candidates);
  this->EntrySlot.resize(lower.nonZeros());
  ParallelFor(0, n, threads,
    [&](int first, int last)
    {
      for (int j = first; j < last; ++j)
      {
        for (int k = outer[j]; k < outer[j + 1]; ++k)
        {
          const int i = inner[k];
          const int bi = blocks.Block[i], bj = blocks.Block[j];
          const int si = blocks.Slot[i], sj = blocks.Slot[j];
          if (bi == bj)
          {
            this->EntrySlot[k] = -1 - (9 * bi + 3 * si + sj);
            continue;
          }
          const int hi = std::max(bi, bj), lo = std::min(bi, bj);
          const auto begin = this->Rows.begin() + this->ColumnStart[lo],
                     end = this->Rows.begin() + this->ColumnStart[lo + 1];
          const int block = static_cast<int>(std::lower_bound(begin, end, hi) - this->Rows.begin());
          // The stored block's rows lie in block hi: entry (i, j) or its mirror (j, i).
          const int row = bi == hi ? si : sj, column = bi == hi ? sj : si;
          this->EntrySlot[k] = 9 * block + 3 * row + column;
        }
      }
    });
  this->Off.assign(9 * this->Rows.size(), 0.0f);
  this->Diagonal.assign(9 * static_cast<std::size_t>(numberOfBlocks), 0.0);

  this->Columns = SplitColumns(this->ColumnStart.data(), this->Rows.data(), numberOfBlocks, false);
}

void BlockSymmetricMatrix::SetValues(const Matrix& lower)
{
  if (lower.nonZeros() != static_cast<Eigen::Index>(this->EntrySlot.size()))
  {
    throw std::invalid_argument(
      "BlockSymmetricMatrix: the values do not have the pattern given to SetPattern");
  }
  const double* values = lower.valuePtr();
  for (std::size_t k = 0; k < this->EntrySlot.size(); ++k)
  {
    const int slot = this->EntrySlot[k];
    if (slot >= 0)
    {
      this->Off[slot] = static_cast<float>(values[k]);
    }
    else
    {
      // A diagonal block's lower entry and its mirror.
      const int d = -1 - slot, block = d / 9, row = (d % 9) / 3, column = d % 3;
      this->Diagonal[9 * block + 3 * row + column] = values[k];
      this->Diagonal[9 * block + 3 * column + row] = values[k];
    }
  }
}

void BlockSymmetricMatrix::SubtractProduct(const Eigen::VectorXd& x, Eigen::VectorXd& y) const
{
  const int blocks = this->NumberOfBlocks();
  const double* xp = x.data();
  double* yp = y.data();
  const double* diagonal = this->Diagonal.data();
  const float* off = this->Off.data();
  const int* rows = this->Rows.data();
  const int* columnStart = this->ColumnStart.data();
  const ColumnSplit& split = this->Columns;
  // Block columns [first, last). A column's rows are sorted, so its deferred blocks (the first
  // part's rows >= Split) come last; those add only their mirror here.
  auto columns = [=, &split](int first, int last)
  {
    DeferredCursor cursor{ split };
    for (int lo = first; lo < last; ++lo)
    {
      const double x0 = xp[3 * lo], x1 = xp[3 * lo + 1], x2 = xp[3 * lo + 2];
      const double* d = diagonal + 9 * static_cast<std::size_t>(lo);
      double s0 = d[0] * x0 + d[1] * x1 + d[2] * x2;
      double s1 = d[3] * x0 + d[4] * x1 + d[5] * x2;
      double s2 = d[6] * x0 + d[7] * x1 + d[8] * x2;
      int k = columnStart[lo];
      const int columnEnd = columnStart[lo + 1];
      const int ownEnd = cursor.OwnEnd(lo, columnEnd);
      for (; k < ownEnd; ++k)
      {
        const float* b = off + 9 * static_cast<std::size_t>(k);
        const double* xh = xp + 3 * static_cast<std::size_t>(rows[k]);
        double* yh = yp + 3 * static_cast<std::size_t>(rows[k]);
        yh[0] -= b[0] * x0 + b[1] * x1 + b[2] * x2;
        yh[1] -= b[3] * x0 + b[4] * x1 + b[5] * x2;
        yh[2] -= b[6] * x0 + b[7] * x1 + b[8] * x2;
        s0 += b[0] * xh[0] + b[3] * xh[1] + b[6] * xh[2];
        s1 += b[1] * xh[0] + b[4] * xh[1] + b[7] * xh[2];
        s2 += b[2] * xh[0] + b[5] * xh[1] + b[8] * xh[2];
      }
      for (; k < columnEnd; ++k)
      {
        const float* b = off + 9 * static_cast<std::size_t>(k);
        const double* xh = xp + 3 * static_cast<std::size_t>(rows[k]);
        s0 += b[0] * xh[0] + b[3] * xh[1] + b[6] * xh[2];
        s1 += b[1] * xh[0] + b[4] * xh[1] + b[7] * xh[2];
        s2 += b[2] * xh[0] + b[5] * xh[1] + b[8] * xh[2];
      }
      yp[3 * lo] -= s0;
      yp[3 * lo + 1] -= s1;
      yp[3 * lo + 2] -= s2;
    }
  };
  RunHalves(split.Split, blocks, this->IsThreaded(), columns);
  for (std::size_t q = 0; q < split.Deferred.size(); ++q)
  {
    const std::size_t k = static_cast<std::size_t>(split.Deferred[q]);
    const float* b = off + 9 * k;
    const double* xl = xp + 3 * static_cast<std::size_t>(split.DeferredColumns[q]);
    double* yh = yp + 3 * static_cast<std::size_t>(rows[k]);
    yh[0] -= b[0] * xl[0] + b[1] * xl[1] + b[2] * xl[2];
    yh[1] -= b[3] * xl[0] + b[4] * xl[1] + b[5] * xl[2];
    yh[2] -= b[6] * xl[0] + b[7] * xl[1] + b[8] * xl[2];
  }
}

Eigen::Matrix3d BlockSymmetricMatrix::DiagonalBlockInverse(int b) const
{
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> block(
    this->Diagonal.data() + 9 * b);
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();
  int slots[3], count = 0;
  for (int s = 0; s < 3; ++s)
  {
    if (this->FilledSlots[b] & (1 << s))
    {
      slots[count++] = s;
    }
  }
  Eigen::Matrix3d sub = Eigen::Matrix3d::Identity();
  for (int r = 0; r < count; ++r)
  {
    for (int c = 0; c < count; ++c)
    {
      sub(r, c) = block(slots[r], slots[c]);
    }
  }
  const Eigen::Matrix3d subInverse = sub.inverse();
  for (int r = 0; r < count; ++r)
  {
    for (int c = 0; c < count; ++c)
    {
      inverse(slots[r], slots[c]) = subInverse(r, c);
    }
  }
  return inverse;
}

void BlockSymmetricMatrix::Pad(const Eigen::VectorXd& free, Eigen::VectorXd& padded) const
{
  padded.setZero(3 * static_cast<Eigen::Index>(this->NumberOfBlocks()));
  for (std::size_t f = 0; f < this->DofPadded.size(); ++f)
  {
    padded[this->DofPadded[f]] = free[f];
  }
}

void BlockSymmetricMatrix::Unpad(const Eigen::VectorXd& padded, Eigen::VectorXd& free) const
{
  free.resize(static_cast<Eigen::Index>(this->DofPadded.size()));
  for (std::size_t f = 0; f < this->DofPadded.size(); ++f)
  {
    free[f] = padded[this->DofPadded[f]];
  }
}

} // namespace foldremoval
