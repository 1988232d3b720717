/**
 * @file BenchmarkSheets.h
 * @brief What the benchmark executables share: the fold sheet they time, the process's CPU
 * time and their comma-separated list arguments.
 */
#ifndef FoldRemoval_BenchmarkSheets_h
#define FoldRemoval_BenchmarkSheets_h

#include "StructuredSheet.h"

#include <sys/resource.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace foldremoval
{
namespace benchmark
{

/// An 80 x 40 mm sheet with three full-width half-sine folds (w = 10, h = 4 mm), about
/// `vertices` points on a structured grid with alternating diagonals.
inline TriangleMesh FoldSheet(long vertices)
{
  const double length = 80.0, width = 40.0;
  const double folds[3] = { 15.0, 35.0, 55.0 };
  return testmesh::StructuredSheet(length, width, std::sqrt(length * width / vertices),
    [&](double x, double)
    {
      double z = 0.0;
      for (double x0 : folds)
      {
        if (x >= x0 && x <= x0 + 10.0)
        {
          z += 4.0 * std::sin(M_PI * (x - x0) / 10.0);
        }
      }
      return z;
    });
}

/// User + system CPU time of this process so far (all threads), s.
inline double CpuSeconds()
{
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
    1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

/// The numbers of a comma-separated command-line list ("100000,250000").
inline std::vector<long> ParseList(const char* text)
{
  std::vector<long> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
  {
    values.push_back(std::atol(item.c_str()));
  }
  return values;
}

} // namespace benchmark
} // namespace foldremoval

#endif
