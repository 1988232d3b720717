// Benchmark of the quasistatic stretch (issue "Quasistatic Stretch", section Speed).
//
// For flat fold sheets of about 10k and 100k vertices (1M with --million): the default stretch
// (end forces, automatic force and stop), time per Newton iteration split into assembly,
// factorization, solve and line search; one standalone CHOLMOD numeric factorization (and
// solve) of the last matrix of the run, measured in the same process, and the ratio of the
// per-iteration time to it; the total time; the peak resident memory.
//
// Usage: BenchmarkStretch [--million] [--sizes N1,N2,...] [--steps load-steps (default: the solver's)]
#include "QuasistaticSolver.h"
#include "SparseCholesky.h"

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

namespace
{
double Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double PeakResidentMegabytes()
{
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0; // kB on Linux
}

/// An 80 x 40 mm sheet with three full-width half-sine folds (w = 10, h = 4 mm), about
/// `vertices` points on a structured grid with alternating diagonals.
TriangleMesh FoldSheet(long vertices)
{
  const double length = 80.0, width = 40.0;
  const double spacing = std::sqrt(length * width / vertices);
  const int nx = static_cast<int>(std::lround(length / spacing)) + 1;
  const int ny = static_cast<int>(std::lround(width / spacing)) + 1;
  const double folds[3] = { 15.0, 35.0, 55.0 };
  TriangleMesh m;
  m.Points.resize(static_cast<Eigen::Index>(nx) * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const double x = length * i / (nx - 1), y = width * j / (ny - 1);
      double z = 0.0;
      for (double x0 : folds)
      {
        if (x >= x0 && x <= x0 + 10.0)
        {
          z += 4.0 * std::sin(M_PI * (x - x0) / 10.0);
        }
      }
      m.Points.row(static_cast<Eigen::Index>(j) * nx + i) << x, y, z;
    }
  }
  m.Triangles.resize(2 * static_cast<Eigen::Index>(nx - 1) * (ny - 1), 3);
  Eigen::Index t = 0;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int v = j * nx + i;
      if ((i + j) % 2 == 0)
      {
        m.Triangles.row(t++) << v, v + 1, v + nx + 1;
        m.Triangles.row(t++) << v, v + nx + 1, v + nx;
      }
      else
      {
        m.Triangles.row(t++) << v, v + 1, v + nx;
        m.Triangles.row(t++) << v + 1, v + nx + 1, v + nx;
      }
    }
  }
  return m;
}

void Run(long target, int loadSteps)
{
  const TriangleMesh mesh = FoldSheet(target);
  QuasistaticStretchOptions options;
  options.ExportLastMatrix = true;
  options.StoreStepPoints = false;
  if (loadSteps > 0)
  {
    options.NumberOfLoadSteps = loadSteps;
  }
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, options);
  if (r.Status != StretchStatus::Ok)
  {
    std::printf("  status %s: %s\n", StretchStatusName(r.Status), r.Message.c_str());
  }
  int iterations = 0, factorizations = 0;
  double assembly = 0.0, factorization = 0.0, solve = 0.0, lineSearch = 0.0;
  for (const StretchStepLog& log : r.Log)
  {
    iterations += log.Iterations;
    factorizations += log.Factorizations;
    assembly += log.AssemblySeconds;
    factorization += log.FactorizationSeconds;
    solve += log.SolveSeconds;
    lineSearch += log.LineSearchSeconds;
  }
  const double perIteration = (assembly + factorization + solve + lineSearch) / iterations;

  // The same matrix through a fresh CHOLMOD factorization, in the same process.
  SparseCholesky standalone;
  auto t0 = std::chrono::steady_clock::now();
  standalone.analyzePattern(r.LastMatrix);
  const double analysis = Seconds(t0);
  double bestFactorization = 1e300;
  for (int k = 0; k < 2; ++k)
  {
    t0 = std::chrono::steady_clock::now();
    const bool ok = standalone.factorize(r.LastMatrix);
    bestFactorization = std::min(bestFactorization, Seconds(t0));
    if (!ok)
    {
      std::printf("  standalone factorization failed\n");
    }
  }
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(r.LastMatrix.rows());
  t0 = std::chrono::steady_clock::now();
  const Eigen::VectorXd x = standalone.solve(b);
  const double standaloneSolve = Seconds(t0);

  std::printf("%ld points, %ld triangles, %d free dofs, nnz(K lower) %lld\n", static_cast<long>(mesh.NumberOfPoints()),
    static_cast<long>(mesh.NumberOfTriangles()), r.NumberOfFreeDofs, r.MatrixNonZeros);
  std::printf("  default stretch: %s, %zu step attempts, %d Newton iterations, %d factorizations, stopped at load %.3f\n",
    r.Message.substr(0, r.Message.find(';')).c_str(), r.Log.size(), iterations, factorizations,
    r.Log.empty() ? 0.0 : r.Log.back().LoadFraction);
  std::printf("  total %.2f s (symbolic analysis %.2f s)\n", r.TotalSeconds, r.AnalysisSeconds);
  std::printf("  per Newton iteration %.3f s = assembly %.3f + factorization %.3f + solve %.3f + line search %.3f\n",
    perIteration, assembly / iterations, factorization / iterations, solve / iterations, lineSearch / iterations);
  std::printf("  standalone CHOLMOD: analysis %.3f s, numeric factorization %.3f s, solve %.3f s\n", analysis,
    bestFactorization, standaloneSolve);
  std::printf("  ratio per-iteration / (standalone factorization + solve) = %.2f\n",
    perIteration / (bestFactorization + standaloneSolve));
  std::printf("  peak resident memory %.0f MB\n", PeakResidentMegabytes());
  std::fflush(stdout);
}
}

int main(int argc, char** argv)
{
  std::vector<long> sizes = { 10000, 100000 };
  int loadSteps = 0; // 0: the default
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--million") == 0)
    {
      sizes.push_back(1000000);
    }
    else if (std::strcmp(argv[i], "--sizes") == 0 && i + 1 < argc)
    {
      sizes.clear();
      std::stringstream list(argv[++i]);
      std::string item;
      while (std::getline(list, item, ','))
      {
        sizes.push_back(std::atol(item.c_str()));
      }
    }
    else if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc)
    {
      loadSteps = std::atoi(argv[++i]);
    }
    else
    {
      std::fprintf(stderr, "usage: %s [--million] [--sizes N1,N2,...] [--steps load-steps]\n", argv[0]);
      return 2;
    }
  }
  for (long n : sizes)
  {
    Run(n, loadSteps);
  }
  return 0;
}
