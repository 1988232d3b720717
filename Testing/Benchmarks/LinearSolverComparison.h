// BenchmarkStretch --compare-amg: the stretch's own multilevel preconditioner, and in the
// BenchmarkStretchAmg build against the algebraic multigrid of hypre (BoomerAMG) and PETSc (GAMG),
// each inside conjugate gradients, on the same linear system: the last Newton system the stretch
// solved on the input mesh (QuasistaticStretchResult::LastMatrix and LastRightHandSide,
// ExportLastMatrix). Serial: one MPI rank, the libraries' own threading as Debian builds them
// (none).
#ifndef FoldRemoval_LinearSolverComparison_h
#define FoldRemoval_LinearSolverComparison_h

#include "QuasistaticSolver.h"

#include <string>
#include <vector>

namespace foldremoval
{
namespace benchmark
{

/// Prints a table: per method its setup time, the extra peak resident memory of its setup and
/// solves, and per relative tolerance (|b - A x| <= tol |b|) its CG iterations, solve time and
/// the true relative residual reached. The libraries appear when the benchmark was built with
/// them (FOLDREMOVAL_HAVE_HYPRE, FOLDREMOVAL_HAVE_PETSC). methods: a comma-separated
/// selection of own, hypre, hypre-nodal, hypre-gm, gamg, gamg-free; empty: all.
void CompareLinearSolvers(const QuasistaticStretchResult& r, const std::vector<double>& tolerances,
  const std::string& methods);

} // namespace benchmark
} // namespace foldremoval

#endif
