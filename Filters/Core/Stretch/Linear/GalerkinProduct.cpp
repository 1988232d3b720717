#include "GalerkinProduct.h"

#include "ParallelFor.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <vector>

namespace foldremoval
{
namespace
{
/// Below this many entries of the fine lower triangle, one thread and one chunk.
constexpr Eigen::Index ThreadedEntries = 200000;
/// From this many columns TransposedProduct runs on two threads.
constexpr Eigen::Index ThreadedTransferColumns = 20000;
/// Column chunks per thread (by default): a few, so that the threads end together.
constexpr int ChunksPerThread = 4;

/// Splits the coarse columns into `chunks` ranges of about equal work (the fine entries that
/// each column's product L P_j reads). Returns the chunks' first columns and the end.
std::vector<int> SplitByWork(const GalerkinMatrix& lower, const GalerkinMatrix& p, int chunks)
{
  const int columns = static_cast<int>(p.cols());
  std::vector<double> work(static_cast<std::size_t>(columns) + 1, 0.0);
  const int* outer = lower.outerIndexPtr();
  for (int j = 0; j < columns; ++j)
  {
    double w = 1.0;
    for (GalerkinMatrix::InnerIterator it(p, j); it; ++it)
    {
      w += outer[it.index() + 1] - outer[it.index()];
    }
    work[j + 1] = work[j] + w;
  }
  std::vector<int> starts(1, 0);
  for (int c = 1; c < chunks; ++c)
  {
    const double target = work[columns] * c / chunks;
    const int j =
      static_cast<int>(std::lower_bound(work.begin(), work.end(), target) - work.begin());
    starts.push_back(std::max(starts.back(), std::min(j, columns)));
  }
  starts.push_back(columns);
  return starts;
}

/// The columns of the chunks, side by side (each compressed, with as many rows).
GalerkinMatrix Concatenate(const std::vector<GalerkinMatrix>& parts, Eigen::Index rows)
{
  Eigen::Index columns = 0, entries = 0;
  for (const GalerkinMatrix& part : parts)
  {
    columns += part.cols();
    entries += part.nonZeros();
  }
  GalerkinMatrix result(rows, columns);
  result.resizeNonZeros(entries);
  int* outer = result.outerIndexPtr();
  Eigen::Index column = 0, offset = 0;
  outer[0] = 0;
  for (const GalerkinMatrix& part : parts)
  {
    const int* partOuter = part.outerIndexPtr();
    for (Eigen::Index j = 0; j < part.cols(); ++j)
    {
      outer[column + j + 1] = static_cast<int>(offset + partOuter[j + 1]);
    }
    std::memcpy(result.innerIndexPtr() + offset, part.innerIndexPtr(),
      sizeof(int) * static_cast<std::size_t>(part.nonZeros()));
    std::memcpy(result.valuePtr() + offset, part.valuePtr(),
      sizeof(double) * static_cast<std::size_t>(part.nonZeros()));
    column += part.cols();
    offset += part.nonZeros();
  }
  return result;
}

/// Runs job(chunk) for every chunk on `threads` threads (each takes the next chunk left); an
/// exception of a job (out of memory) is thrown again on the calling thread.
template <typename Job>
void ForEachChunk(int chunks, int threads, const Job& job)
{
  std::atomic<int> next(0);
  std::vector<std::exception_ptr> failures(threads);
  ParallelFor(0, threads, threads,
    [&](int thread, int)
    {
      try
      {
        for (int c = next++; c < chunks; c = next++)
        {
          job(c);
        }
      }
      catch (...)
      {
        failures[thread] = std::current_exception();
        next = chunks;
      }
    });
  for (const std::exception_ptr& failure : failures)
  {
    if (failure)
    {
      std::rethrow_exception(failure);
    }
  }
}

/// The entries (row <= column) of the square m, transposed: column j of the result holds
/// m(j, i) for i >= j, in increasing i. Each thread fills the result columns of its own range
/// (scanning all of m), so the order does not depend on the threads.
GalerkinMatrix UpperTransposed(const GalerkinMatrix& m, int threads)
{
  const int n = static_cast<int>(m.cols());
  const int* outer = m.outerIndexPtr();
  const int* inner = m.innerIndexPtr();
  const double* values = m.valuePtr();
  std::vector<int> count(static_cast<std::size_t>(n) + 1, 0);
  for (int i = 0; i < n; ++i)
  {
    for (int k = outer[i]; k < outer[i + 1] && inner[k] <= i; ++k)
    {
      ++count[inner[k] + 1];
    }
  }
  for (int j = 0; j < n; ++j)
  {
    count[j + 1] += count[j];
  }
  GalerkinMatrix t(n, n);
  t.resizeNonZeros(count[n]);
  std::copy(count.begin(), count.end(), t.outerIndexPtr());
  int* tInner = t.innerIndexPtr();
  double* tValues = t.valuePtr();
  ParallelFor(0, threads, threads,
    [&](int first, int)
    {
      const int lo = static_cast<int>(static_cast<long long>(n) * first / threads);
      const int hi = static_cast<int>(static_cast<long long>(n) * (first + 1) / threads);
      std::vector<int> fill(count.begin() + lo, count.begin() + hi);
      for (int i = lo; i < n; ++i) // entries with row j <= column i, so i >= lo
      {
        for (int k = outer[i]; k < outer[i + 1] && inner[k] <= i; ++k)
        {
          const int j = inner[k];
          if (j >= lo && j < hi)
          {
            const int slot = fill[j - lo]++;
            tInner[slot] = i;
            tValues[slot] = values[k];
          }
        }
      }
    });
  return t;
}

/// The lower triangle of m + t - d, column by column (m square, t and d with rows >= column in
/// each column, all with sorted rows); an entry missing from an operand counts as zero, so the
/// values are those of Eigen's (m + t - d) restricted to the lower triangle.
GalerkinMatrix LowerSum(
  const GalerkinMatrix& m, const GalerkinMatrix& t, const GalerkinMatrix& d, int threads)
{
  const int n = static_cast<int>(m.cols());
  // A column's merged entries: first counted, then written at the counted offsets.
  auto merge = [&](int j, int* rowsOut, double* valuesOut)
  {
    GalerkinMatrix::InnerIterator a(m, j), b(t, j), c(d, j);
    while (a && a.index() < j)
    {
      ++a;
    }
    while (c && c.index() < j)
    {
      ++c;
    }
    int written = 0;
    while (a || b || c)
    {
      const int row = std::min({ a ? static_cast<int>(a.index()) : n,
        b ? static_cast<int>(b.index()) : n, c ? static_cast<int>(c.index()) : n });
      const bool inA = a && a.index() == row, inB = b && b.index() == row,
                 inC = c && c.index() == row;
      if (rowsOut)
      {
        // Eigen's (m + t) - d, where the sum of an entry in one operand alone is that entry.
        double value = inA ? (inB ? a.value() + b.value() : a.value()) : (inB ? b.value() : 0.0);
        if (inC)
        {
          value = inA || inB ? value - c.value() : -c.value();
        }
        rowsOut[written] = row;
        valuesOut[written] = value;
      }
      ++written;
      if (inA)
      {
        ++a;
      }
      if (inB)
      {
        ++b;
      }
      if (inC)
      {
        ++c;
      }
    }
    return written;
  };
  std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
  ParallelFor(0, n, threads,
    [&](int lo, int hi)
    {
      for (int j = lo; j < hi; ++j)
      {
        outer[j + 1] = merge(j, nullptr, nullptr);
      }
    });
  for (int j = 0; j < n; ++j)
  {
    outer[j + 1] += outer[j];
  }
  GalerkinMatrix result(n, n);
  result.resizeNonZeros(outer[n]);
  std::copy(outer.begin(), outer.end(), result.outerIndexPtr());
  int* rows = result.innerIndexPtr();
  double* values = result.valuePtr();
  ParallelFor(0, n, threads,
    [&](int lo, int hi)
    {
      for (int j = lo; j < hi; ++j)
      {
        merge(j, rows + outer[j], values + outer[j]);
      }
    });
  return result;
}
} // namespace

//------------------------------------------------------------------------------
GalerkinMatrix GalerkinLowerProduct(const GalerkinMatrix& lower, const GalerkinMatrix& prolongation,
  const GalerkinMatrix& restriction, int threads, int chunks)
{
  if (lower.rows() != lower.cols() || prolongation.rows() != lower.rows() ||
    restriction.rows() != prolongation.cols() || restriction.cols() != prolongation.rows() ||
    !lower.isCompressed() || !restriction.isCompressed() || !prolongation.isCompressed())
  {
    throw std::invalid_argument("GalerkinLowerProduct: the matrices' sizes do not match");
  }
  const bool large = lower.nonZeros() >= ThreadedEntries;
  threads = threads > 0 ? threads : (large ? std::min(2, ThreadCount()) : 1);
  chunks = chunks > 0 ? chunks : (large ? ChunksPerThread * threads : 1);
  chunks =
    std::max(1, std::min(chunks, static_cast<int>(std::max<Eigen::Index>(1, prolongation.cols()))));
  const std::vector<int> starts = SplitByWork(lower, prolongation, chunks);
  const Eigen::VectorXd diagonal = lower.diagonal();
  std::vector<GalerkinMatrix> mParts(chunks), dParts(chunks);
  ForEachChunk(chunks, threads,
    [&](int c)
    {
      const GalerkinMatrix pc = prolongation.middleCols(starts[c], starts[c + 1] - starts[c]);
      {
        const GalerkinMatrix lp = lower * pc;
        mParts[c] = restriction * lp;
      }
      const GalerkinMatrix scaled = diagonal.asDiagonal() * pc;
      dParts[c] = restriction * scaled;
    });
  const GalerkinMatrix m = Concatenate(mParts, restriction.rows());
  std::vector<GalerkinMatrix>().swap(mParts);
  const GalerkinMatrix d = Concatenate(dParts, restriction.rows());
  std::vector<GalerkinMatrix>().swap(dParts);
  const GalerkinMatrix t = UpperTransposed(m, threads);
  return LowerSum(m, t, d, threads);
}

//------------------------------------------------------------------------------
void TransposedProduct(
  const GalerkinMatrix& b, const Eigen::VectorXd& x, Eigen::VectorXd& y, int threads)
{
  if (!b.isCompressed() || x.size() != b.rows())
  {
    throw std::invalid_argument("TransposedProduct: the vector does not match the matrix");
  }
  const int columns = static_cast<int>(b.cols());
  threads =
    threads > 0 ? threads : (columns >= ThreadedTransferColumns ? std::min(2, ThreadCount()) : 1);
  y.resize(columns);
  const int* outer = b.outerIndexPtr();
  const int* inner = b.innerIndexPtr();
  const double* values = b.valuePtr();
  const double* xp = x.data();
  double* yp = y.data();
  ParallelFor(0, columns, threads,
    [=](int lo, int hi)
    {
      for (int j = lo; j < hi; ++j)
      {
        double sum = 0.0;
        for (int k = outer[j]; k < outer[j + 1]; ++k)
        {
          sum += values[k] * xp[inner[k]];
        }
        yp[j] = sum;
      }
    });
}

} // namespace foldremoval
