// Benchmark of ComputeSurfaceCurvature (the finding of folds and polyps in Fold Growth is
// mostly this) on the flat fold sheets of BenchmarkStretch: the same 80 x 40 mm sheet with
// three full-width folds at about N vertices, default options (radius 1.5 mm, cubic fit).
//
// Usage: BenchmarkCurvature [--sizes N1,N2,...] [--threads T1,T2,...] [--dump file]
//   --threads: the thread counts to time (0 = the machine's; default 1,0); the arrays of every
//   count are compared bit for bit with those of the first.
//   --dump: writes the arrays of the first run (raw doubles and ints) to file, to compare
//   builds with cmp.
#include "BenchmarkSheets.h"
#include "ParallelFor.h"
#include "SurfaceCurvature.h"

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace foldremoval;
using benchmark::CpuSeconds;
using benchmark::FoldSheet;
using benchmark::ParseList;

namespace
{

/// Every array of the result as raw bytes, in a fixed order.
std::string Bytes(const SurfaceCurvatureResult& c)
{
  std::string out;
  auto add = [&out](const void* data, std::size_t size)
  { out.append(static_cast<const char*>(data), size); };
  for (const Eigen::VectorXd* v : { &c.MeanCurvature, &c.GaussianCurvature,
         &c.MaxPrincipalCurvature, &c.MinPrincipalCurvature, &c.ShapeIndex, &c.Curvedness })
  {
    add(v->data(), sizeof(double) * static_cast<std::size_t>(v->size()));
  }
  for (const PointMatrix* m : { &c.MaxPrincipalDirection, &c.MinPrincipalDirection, &c.Normals })
  {
    add(m->data(), sizeof(double) * static_cast<std::size_t>(m->size()));
  }
  add(c.FitStatus.data(), c.FitStatus.size());
  add(c.NeighbourCount.data(), sizeof(int) * static_cast<std::size_t>(c.NeighbourCount.size()));
  const Eigen::Index counts[2] = { c.NumberOfReducedFits, c.NumberOfFailedFits };
  add(counts, sizeof(counts));
  return out;
}

} // namespace

int main(int argc, char** argv)
{
  std::vector<long> sizes = { 100000 };
  std::vector<long> threads = { 1, 0 };
  const char* dump = nullptr;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--sizes") == 0 && i + 1 < argc)
    {
      sizes = ParseList(argv[++i]);
    }
    else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
    {
      threads = ParseList(argv[++i]);
    }
    else if (std::strcmp(argv[i], "--dump") == 0 && i + 1 < argc)
    {
      dump = argv[++i];
    }
    else
    {
      std::fprintf(
        stderr, "usage: %s [--sizes N1,N2,...] [--threads T1,T2,...] [--dump file]\n", argv[0]);
      return 2;
    }
  }
  for (const long n : sizes)
  {
    const TriangleMesh mesh = FoldSheet(n);
    std::string first;
    for (std::size_t k = 0; k < threads.size(); ++k)
    {
      SurfaceCurvatureOptions options;
      options.Threads = static_cast<int>(threads[k]);
      const auto start = std::chrono::steady_clock::now();
      const double cpuStart = CpuSeconds();
      const SurfaceCurvatureResult c = ComputeSurfaceCurvature(mesh, options);
      const double cpu = CpuSeconds() - cpuStart;
      const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const std::string bytes = Bytes(c);
      const char* same = "";
      if (k == 0)
      {
        first = bytes;
        if (dump)
        {
          if (FILE* f = std::fopen(dump, "wb"))
          {
            std::fwrite(bytes.data(), 1, bytes.size(), f);
            std::fclose(f);
          }
        }
      }
      else
      {
        same = bytes == first ? ", arrays identical to the first run's" : ", ARRAYS DIFFER";
      }
      std::printf(
        "%ld points, %ld threads (%d available): %.2f s wall, %.2f s CPU, mean neighbours "
        "%.0f%s\n",
        static_cast<long>(mesh.NumberOfPoints()), threads[k],
        ThreadCount(static_cast<int>(threads[k])), wall, cpu,
        c.NeighbourCount.cast<double>().mean(), same);
    }
  }
  return 0;
}
