/**
 * @file ParallelFor.h
 * @brief Splits a loop over [begin, end) into contiguous chunks run on threads, VTK-free.
 *
 * Plain std::thread, started per call: the loops it serves (distance-transform passes, the
 * stretch solver's products on large meshes) run far longer than starting a thread takes.
 * A body must only write what its own chunk owns.
 */
#ifndef FoldRemoval_ParallelFor_h
#define FoldRemoval_ParallelFor_h

#include <algorithm>
#include <thread>
#include <vector>

namespace foldremoval
{

/// `requested` when positive, else the machine's hardware threads (at least 1).
inline int ThreadCount(int requested = 0)
{
  if (requested > 0)
  {
    return requested;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Runs body(lo, hi) on [begin, end) split into `chunks` contiguous chunks of near-equal
/// length, chunk 0 on the calling thread and each other chunk on a thread of its own.
template <typename Body>
void ParallelFor(int begin, int end, int chunks, const Body& body)
{
  const int n = end - begin;
  if (n <= 0)
  {
    return;
  }
  chunks = std::max(1, std::min(chunks, n));
  if (chunks == 1)
  {
    body(begin, end);
    return;
  }
  std::vector<std::thread> workers;
  workers.reserve(chunks - 1);
  for (int t = 1; t < chunks; ++t)
  {
    const int lo = begin + static_cast<int>(static_cast<long long>(n) * t / chunks);
    const int hi = begin + static_cast<int>(static_cast<long long>(n) * (t + 1) / chunks);
    workers.emplace_back([&body, lo, hi]() { body(lo, hi); });
  }
  body(begin, begin + static_cast<int>(static_cast<long long>(n) / chunks));
  for (auto& w : workers)
  {
    w.join();
  }
}

} // namespace foldremoval

#endif
