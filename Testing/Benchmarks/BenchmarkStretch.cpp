// Benchmark of the quasistatic stretch (issue "Quasistatic Stretch", section Speed).
//
// For flat fold sheets of about 10k and 100k vertices (1M with --million): the default stretch
// (end forces, automatic force and stop), time per Newton iteration split into assembly,
// factorization, solve and line search; one standalone CHOLMOD numeric factorization (and
// solve) of the last matrix of the run, measured in the same process, and the ratio of the
// per-iteration time to it; the total time; the peak resident memory.
//
// Usage: BenchmarkStretch [--million] [--sizes N1,N2,...] [--steps load-steps (default: the
// solver's)]
//   [--standalone | --no-standalone] (the CHOLMOD comparison: default below 500k points)
//   [--baseline]
//   [--iterative] [--verbose] (the per-step log with residuals and step lengths)
//   [--fold-growth] (the Fold Growth mechanism: the folds found and grown flat, then the pull)
//   [--compare-amg [--amg-tolerances T1,T2,...] [--amg-methods M1,M2,...]] (on the last Newton
//   system of the input mesh: the solver's conjugate gradients with its own V-cycle against
//   hypre's BoomerAMG and PETSc's GAMG in the BenchmarkStretchAmg build; LinearSolverComparison.h)
#include "BenchmarkSheets.h"
#include "BlockSymmetricMatrix.h"
#include "FoldGrowth.h"
#include "LinearSolverComparison.h"
#include "QuasistaticSolver.h"
#include "SparseCholesky.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
using SparseMatrixType = BlockSymmetricMatrix::Matrix;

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

struct LevelTimes
{
  int Attempts = 0, Iterations = 0, Factorizations = 0, CoarseFactorizations = 0,
      KrylovIterations = 0;
  double Assembly = 0.0, Factorization = 0.0, Solve = 0.0, LineSearch = 0.0, Total = 0.0;
};

LevelTimes SumLevel(const QuasistaticStretchResult& r, int level)
{
  LevelTimes t;
  for (const StretchStepLog& log : r.Log)
  {
    if (log.Level == level)
    {
      ++t.Attempts;
      t.Iterations += log.Iterations;
      t.Factorizations += log.Factorizations;
      t.CoarseFactorizations += log.CoarseFactorizations;
      t.KrylovIterations += log.KrylovIterations;
      t.Assembly += log.AssemblySeconds;
      t.Factorization += log.FactorizationSeconds;
      t.Solve += log.SolveSeconds;
      t.LineSearch += log.LineSearchSeconds;
      t.Total += log.TotalSeconds;
    }
  }
  return t;
}

void PrintLog(const QuasistaticStretchResult& r)
{
  std::printf("    level step load    conv/acc iters fact(fail) reused cg proj backtracks damp+ | "
              "asm fact solve ls total [s]\n");
  for (const StretchStepLog& log : r.Log)
  {
    std::printf(
      "    %d %3d %.4f  %d/%d  %3d  %3d(%d)  %3d  %4d  %3d  %4d  %3d | %.2f %.2f %.2f %.2f %.2f\n",
      log.Level, log.Step, log.LoadFraction, log.Converged, log.Accepted, log.Iterations,
      log.Factorizations, log.FactorizationFailures, log.ReusedFactorizations, log.KrylovIterations,
      log.ProjectedIterations, log.LineSearchBacktracks, log.DampingIncreases, log.AssemblySeconds,
      log.FactorizationSeconds, log.SolveSeconds, log.LineSearchSeconds, log.TotalSeconds);
    std::printf("      residuals");
    for (double residual : log.ResidualHistory)
    {
      std::printf(" %.1e", residual);
    }
    std::printf("; step lengths");
    for (double length : log.StepLengthHistory)
    {
      std::printf(" %.2g", length);
    }
    std::printf("\n      per iteration: cg (p: projected stiffnesses) / seconds");
    for (std::size_t k = 0; k < log.KrylovHistory.size(); ++k)
    {
      std::printf(" %d%s/%.2f", log.KrylovHistory[k], log.ProjectedHistory[k] ? "p" : "",
        log.IterationSecondsHistory[k]);
    }
    std::printf("\n");
  }
}

/// The symmetric product of the last matrix: Eigen's (double, scalar entries, one thread)
/// against the two the solver uses: LowerSymmetricProduct (double, scalar entries; conjugate
/// gradients) and BlockSymmetricMatrix (3x3 blocks of the points' dofs, single precision; the
/// multilevel preconditioner), both on two threads where the machine has them; best of 20
/// each, alternating.
void PrintProductTimes(const QuasistaticStretchResult& r)
{
  const SparseMatrixType& lower = r.LastMatrix;
  const int n = static_cast<int>(lower.rows());
  BlockSymmetricMatrix blockMatrix;
  blockMatrix.SetPattern(lower, VertexDofBlocks(r.LastMatrixFreeIndex, n));
  blockMatrix.SetValues(lower);
  LowerSymmetricProduct scalar;
  scalar.SetPattern(lower);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  Eigen::VectorXd y(n), ys(n), xp, yp, z;
  blockMatrix.Pad(x, xp);
  double eigenBest = 1e300, scalarBest = 1e300, blockBest = 1e300;
  for (int k = 0; k < 20; ++k)
  {
    auto t0 = std::chrono::steady_clock::now();
    y.noalias() = lower.selfadjointView<Eigen::Lower>() * x;
    eigenBest = std::min(eigenBest, Seconds(t0));
    t0 = std::chrono::steady_clock::now();
    scalar.Multiply(lower, x, ys);
    scalarBest = std::min(scalarBest, Seconds(t0));
    yp.setZero(xp.size());
    t0 = std::chrono::steady_clock::now();
    blockMatrix.SubtractProduct(xp, yp);
    blockBest = std::min(blockBest, Seconds(t0));
  }
  blockMatrix.Unpad(yp, z);
  const double scale = y.cwiseAbs().maxCoeff();
  std::printf("  symmetric product y = A x (%s): Eigen (double, 1 thread) %.2f ms; the solver's: "
              "double %.2f ms "
              "(ratio %.2f), 3x3 point blocks (float) %.2f ms (ratio %.2f); largest relative "
              "differences %.1e, %.1e\n",
    blockMatrix.IsThreaded() ? "2 threads" : "1 thread", 1e3 * eigenBest, 1e3 * scalarBest,
    scalarBest / eigenBest, 1e3 * blockBest, blockBest / eigenBest,
    (y - ys).cwiseAbs().maxCoeff() / scale, (y + z).cwiseAbs().maxCoeff() / scale);
}

/// Per mesh level: attempts, Newton and CG iterations, factorizations and the time per
/// Newton iteration split into its parts.
void PrintLevels(const QuasistaticStretchResult& r)
{
  for (std::size_t level = 0; level < r.LevelPoints.size(); ++level)
  {
    const LevelTimes t = SumLevel(r, static_cast<int>(level));
    const int iterations = std::max(1, t.Iterations);
    std::printf("  level %zu (%lld points): %d attempts, %d Newton iterations, %d factorizations "
                "(+%d of the multilevel "
                "coarsest matrix), %d CG iterations, %.2f s; per iteration %.3f s = assembly %.3f "
                "+ factorization %.3f + "
                "solve %.3f + line search %.3f\n",
      level, r.LevelPoints[level], t.Attempts, t.Iterations, t.Factorizations,
      t.CoarseFactorizations, t.KrylovIterations, t.Total,
      (t.Assembly + t.Factorization + t.Solve + t.LineSearch) / iterations, t.Assembly / iterations,
      t.Factorization / iterations, t.Solve / iterations, t.LineSearch / iterations);
  }
}

/// The finest matrix through a fresh CHOLMOD factorization, in the same process, and the
/// ratios of the stretch's times to it.
void PrintStandaloneFactorization(const QuasistaticStretchResult& r)
{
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
  const LevelTimes fine = SumLevel(r, 0);
  const double perIteration = (fine.Assembly + fine.Factorization + fine.Solve + fine.LineSearch) /
    std::max(1, fine.Iterations);
  std::printf("  standalone CHOLMOD of the final matrix: analysis %.3f s, numeric factorization "
              "%.3f s, solve %.3f s\n",
    analysis, bestFactorization, standaloneSolve);
  std::printf("  ratio per-iteration (level 0) / (standalone factorization + solve) = %.2f\n",
    perIteration / (bestFactorization + standaloneSolve));
  std::printf("  ratio total / (standalone factorization + solve) = %.2f\n",
    r.TotalSeconds / (bestFactorization + standaloneSolve));
}

/// The same stretch on this mesh alone (no coarse levels), against the default run r.
void PrintBaseline(const TriangleMesh& mesh, const QuasistaticStretchOptions& options,
  const QuasistaticStretchResult& r)
{
  QuasistaticStretchOptions single = options;
  single.Multilevel = false;
  single.ExportLastMatrix = false;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  const LevelTimes t = SumLevel(s, 0);
  std::printf(
    "  baseline (this mesh only, no coarse levels): %s; %d attempts, %d Newton iterations, %d "
    "factorizations, total %.2f s\n",
    s.Message.substr(0, s.Message.find(';')).c_str(), t.Attempts, t.Iterations, t.Factorizations,
    s.TotalSeconds);
  std::printf("  ratio baseline / default total time = %.2f; largest point difference %.2e mm\n",
    s.TotalSeconds / r.TotalSeconds, (s.Points - r.Points).cwiseAbs().maxCoeff());
}

/// One size, in a child process so that its peak memory is its own.
void Run(long target, int loadSteps, bool verbose, bool baseline, bool iterative,
  bool standaloneWanted, bool foldGrowth, const std::vector<double>& amgTolerances,
  const std::string& amgMethods)
{
  std::fflush(stdout);
  const pid_t child = fork();
  if (child != 0)
  {
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    {
      std::printf("  (the run for %ld points ended abnormally, status %d)\n", target, status);
    }
    return;
  }
  const TriangleMesh mesh = FoldSheet(target);
  QuasistaticStretchOptions options;
  options.ExportLastMatrix = true;
  options.StoreStepPoints = false;
  if (loadSteps > 0)
  {
    options.NumberOfLoadSteps = loadSteps;
  }
  if (iterative)
  {
    options.IterativeSolverMinimumPoints = 0;
  }
  if (std::getenv("STRETCH_MULTILEVEL_MINIMUM_POINTS"))
  {
    options.MultilevelMinimumPoints = std::atoi(std::getenv("STRETCH_MULTILEVEL_MINIMUM_POINTS"));
  }
  if (foldGrowth)
  {
    const auto start = std::chrono::steady_clock::now();
    FoldGrowthOptions growthOptions;
    growthOptions.Axis = options.Axis;
    growthOptions.EndBandWidth = options.EndBandWidth; // as Quasistatic Stretch passes it
    const FoldGrowthField growth = ComputeFoldGrowth(mesh, growthOptions);
    options.GrowthDisplacement = growth.GrowthDisplacement;
    std::printf("  fold growth: %.2f s to find the folds (largest fold part %.2f mm, %d polyp "
                "regions)%s%s\n",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
      growth.LargestFoldHeight, growth.NumberOfPolypRegions, growth.Error.empty() ? "" : ": ",
      growth.Error.c_str());
  }
  const double cpuStart = CpuSeconds();
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, options);
  const double stretchCpu = CpuSeconds() - cpuStart;
  const double stretchPeak = PeakResidentMegabytes();
  std::printf("%ld points, %ld triangles, %d free dofs, nnz(K lower) %lld\n",
    static_cast<long>(mesh.NumberOfPoints()), static_cast<long>(mesh.NumberOfTriangles()),
    r.NumberOfFreeDofs, r.MatrixNonZeros);
  if (r.Status != StretchStatus::Ok)
  {
    std::printf("  status %s\n", StretchStatusName(r.Status));
  }
  std::printf("  default stretch: %s\n", r.Message.c_str());
  if (verbose)
  {
    PrintLog(r);
  }
  std::printf("  total %.2f s (CPU %.2f s, all threads; coarsening %.2f s, symbolic analyses %.2f "
              "s); peak resident memory %.0f MB\n",
    r.TotalSeconds, stretchCpu, r.CoarseningSeconds, r.AnalysisSeconds, stretchPeak);
  PrintLevels(r);
  PrintProductTimes(r);
  if (!amgTolerances.empty())
  {
    benchmark::CompareLinearSolvers(r, amgTolerances, amgMethods);
  }
  if (!standaloneWanted)
  {
    std::printf("  (no standalone factorization of the final matrix: --standalone asks for it; at "
                "1M points it "
                "needs more memory than the stretch)\n");
    std::fflush(stdout);
    std::_Exit(0);
  }
  PrintStandaloneFactorization(r);
  if (baseline)
  {
    PrintBaseline(mesh, options, r);
  }
  std::fflush(stdout);
  std::_Exit(0);
}
}

int main(int argc, char** argv)
{
  std::vector<long> sizes = { 10000, 100000 };
  int loadSteps = 0; // 0: the default
  bool verbose = false;
  bool baseline = false;
  bool iterative = false;
  bool standalone = false;
  bool noStandalone = false; // e.g. for profiling the stretch alone
  bool foldGrowth = false;
  bool compareAmg = false;
  std::vector<double> amgTolerances = { 1e-1, 1e-6 };
  std::string amgMethods;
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
    else if (std::strcmp(argv[i], "--standalone") == 0)
    {
      standalone = true;
    }
    else if (std::strcmp(argv[i], "--no-standalone") == 0)
    {
      noStandalone = true;
    }
    else if (std::strcmp(argv[i], "--iterative") == 0)
    {
      iterative = true;
    }
    else if (std::strcmp(argv[i], "--baseline") == 0)
    {
      baseline = true;
    }
    else if (std::strcmp(argv[i], "--fold-growth") == 0)
    {
      foldGrowth = true;
    }
    else if (std::strcmp(argv[i], "--compare-amg") == 0)
    {
      compareAmg = true;
    }
    else if (std::strcmp(argv[i], "--amg-tolerances") == 0 && i + 1 < argc)
    {
      amgTolerances.clear();
      std::stringstream list(argv[++i]);
      std::string item;
      while (std::getline(list, item, ','))
      {
        amgTolerances.push_back(std::atof(item.c_str()));
      }
    }
    else if (std::strcmp(argv[i], "--amg-methods") == 0 && i + 1 < argc)
    {
      amgMethods = argv[++i];
    }
    else if (std::strcmp(argv[i], "--verbose") == 0)
    {
      verbose = true;
    }
    else if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc)
    {
      loadSteps = std::atoi(argv[++i]);
    }
    else
    {
      std::fprintf(stderr,
        "usage: %s [--million] [--sizes N1,N2,...] [--steps load-steps] [--baseline] [--iterative] "
        "[--standalone | --no-standalone] [--verbose] [--fold-growth] [--compare-amg "
        "[--amg-tolerances T1,T2,...] [--amg-methods "
        "own,hypre,hypre-nodal,hypre-gm,gamg,gamg-free]]\n",
        argv[0]);
      return 2;
    }
  }
  for (long n : sizes)
  {
    Run(n, loadSteps, verbose, baseline, iterative, !noStandalone && (standalone || n < 500000),
      foldGrowth, compareAmg ? amgTolerances : std::vector<double>(), amgMethods);
  }
  return 0;
}
