#include "LinearSolverComparison.h"

#include "BlockSymmetricMatrix.h"
#include "ConjugateGradient.h"
// The benchmark rebuilds the solver's own preconditioner from the exported hierarchy: the
// internal header of the stretch is read here on purpose, nowhere else outside Stretch/.
#include "StretchMultilevel.h"

#ifdef FOLDREMOVAL_HAVE_HYPRE
#include <HYPRE.h>
#include <HYPRE_parcsr_ls.h>
#endif
#ifdef FOLDREMOVAL_HAVE_PETSC
#include <petscksp.h>
#endif
#if defined(FOLDREMOVAL_HAVE_HYPRE) || defined(FOLDREMOVAL_HAVE_PETSC)
#include <mpi.h>
#endif

#include <malloc.h>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>

namespace foldremoval
{
namespace benchmark
{
namespace
{
using SparseMatrixType = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

double Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The process's CPU time (all threads), s: the figure to read on a shared machine.
double CpuSeconds()
{
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// A field of /proc/self/status in MB (VmRSS, VmHWM).
double StatusMegabytes(const char* field)
{
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.rfind(field, 0) == 0)
    {
      std::istringstream values(line.substr(line.find(':') + 1));
      double kilobytes = 0.0;
      values >> kilobytes;
      return kilobytes / 1024.0;
    }
  }
  return 0.0;
}

/// Gives the heap's free pages back to the system (what earlier runs freed would otherwise
/// serve the next allocations without showing in the resident memory), then resets the peak
/// resident memory (VmHWM) to the current one; returns the current one (MB).
double ResetPeakMemory()
{
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
  return StatusMegabytes("VmRSS:");
}

/// The system in the libraries' form: 3 rows per point block (VertexDofBlocks of the free
/// dofs), rows of a block that no free dof fills get an identity row and a zero right-hand
/// side, so that nodal coarsening and block aggregation see whole points. Full symmetric
/// storage, compressed rows with sorted columns.
struct PaddedSystem
{
  int Size = 0;
  std::vector<int> RowStart, Columns;
  std::vector<double> Values;
  Eigen::VectorXd RightHandSide;
  Eigen::VectorXd Coordinates;    ///< per padded row: its point's coordinate of the row's slot
  Eigen::MatrixXd RigidBodyModes; ///< translations x y z, rotations about x y z; zero in padding
  std::vector<int> PaddedIndex;   ///< per free dof
  std::vector<char> Filled;       ///< per padded row
};

PaddedSystem MakePaddedSystem(const QuasistaticStretchResult& r)
{
  const SparseMatrixType& lower = r.LastMatrix;
  const int n = static_cast<int>(lower.rows());
  const DofBlocks blocks = VertexDofBlocks(r.LastMatrixFreeIndex, n);
  PaddedSystem s;
  s.Size = 3 * blocks.NumberOfBlocks;
  s.PaddedIndex.resize(n);
  s.Filled.assign(s.Size, 0);
  for (int f = 0; f < n; ++f)
  {
    s.PaddedIndex[f] = 3 * blocks.Block[f] + blocks.Slot[f];
    s.Filled[s.PaddedIndex[f]] = 1;
  }
  // Coordinates of each block's point (a clamp block: the mean of its points) and the rigid
  // body modes of each free dof (a clamp dof: the mean over its points).
  Eigen::MatrixXd blockSum = Eigen::MatrixXd::Zero(blocks.NumberOfBlocks, 3);
  Eigen::VectorXd blockCount = Eigen::VectorXd::Zero(blocks.NumberOfBlocks);
  const Eigen::RowVector3d centroid = r.Points.colwise().mean();
  Eigen::MatrixXd modes = Eigen::MatrixXd::Zero(n, 6);
  Eigen::VectorXd dofCount = Eigen::VectorXd::Zero(n);
  for (std::size_t d = 0; d < r.LastMatrixFreeIndex.size(); ++d)
  {
    const int f = r.LastMatrixFreeIndex[d];
    if (f < 0)
    {
      continue;
    }
    const Eigen::Index point = static_cast<Eigen::Index>(d / 3);
    const int c = static_cast<int>(d % 3);
    const Eigen::Vector3d x = (r.Points.row(point) - centroid).transpose();
    blockSum.row(blocks.Block[f]) += r.Points.row(point);
    blockCount[blocks.Block[f]] += 1.0;
    modes(f, c) += 1.0;
    for (int axis = 0; axis < 3; ++axis)
    {
      modes(f, 3 + axis) += Eigen::Vector3d::Unit(axis).cross(x)[c];
    }
    dofCount[f] += 1.0;
  }
  s.Coordinates = Eigen::VectorXd::Zero(s.Size);
  for (int b = 0; b < blocks.NumberOfBlocks; ++b)
  {
    for (int c = 0; c < 3; ++c)
    {
      s.Coordinates[3 * b + c] = blockSum(b, c) / std::max(1.0, blockCount[b]);
    }
  }
  s.RigidBodyModes = Eigen::MatrixXd::Zero(s.Size, 6);
  s.RightHandSide = Eigen::VectorXd::Zero(s.Size);
  for (int f = 0; f < n; ++f)
  {
    s.RigidBodyModes.row(s.PaddedIndex[f]) = modes.row(f) / dofCount[f];
    s.RightHandSide[s.PaddedIndex[f]] = r.LastRightHandSide[f];
  }
  // Rows: count, then fill, then sort each row's columns.
  std::vector<int> count(s.Size, 0);
  for (int j = 0; j < n; ++j)
  {
    for (SparseMatrixType::InnerIterator it(lower, j); it; ++it)
    {
      ++count[s.PaddedIndex[it.row()]];
      if (it.row() != j)
      {
        ++count[s.PaddedIndex[j]];
      }
    }
  }
  for (int p = 0; p < s.Size; ++p)
  {
    count[p] += s.Filled[p] ? 0 : 1;
  }
  s.RowStart.assign(s.Size + 1, 0);
  for (int p = 0; p < s.Size; ++p)
  {
    s.RowStart[p + 1] = s.RowStart[p] + count[p];
  }
  s.Columns.resize(s.RowStart.back());
  s.Values.resize(s.RowStart.back());
  std::vector<int> next(s.RowStart.begin(), s.RowStart.end() - 1);
  auto add = [&](int row, int column, double value)
  {
    s.Columns[next[row]] = column;
    s.Values[next[row]++] = value;
  };
  for (int j = 0; j < n; ++j)
  {
    for (SparseMatrixType::InnerIterator it(lower, j); it; ++it)
    {
      const int pi = s.PaddedIndex[it.row()], pj = s.PaddedIndex[j];
      add(pi, pj, it.value());
      if (it.row() != j)
      {
        add(pj, pi, it.value());
      }
    }
  }
  for (int p = 0; p < s.Size; ++p)
  {
    if (!s.Filled[p])
    {
      add(p, p, 1.0);
    }
  }
  std::vector<std::pair<int, double>> row;
  for (int p = 0; p < s.Size; ++p)
  {
    row.clear();
    for (int k = s.RowStart[p]; k < s.RowStart[p + 1]; ++k)
    {
      row.emplace_back(s.Columns[k], s.Values[k]);
    }
    std::sort(row.begin(), row.end());
    for (int k = s.RowStart[p]; k < s.RowStart[p + 1]; ++k)
    {
      s.Columns[k] = row[k - s.RowStart[p]].first;
      s.Values[k] = row[k - s.RowStart[p]].second;
    }
  }
  return s;
}

/// One method's figures.
struct MethodRun
{
  std::string Name;
  std::string Error; ///< empty when it ran
  double SetupSeconds = 0.0, SetupCpuSeconds = 0.0;
  double PeakMegabytes = 0.0; ///< peak resident memory above the start, setup and solves
  std::vector<int> Iterations;
  std::vector<double> SolveSeconds, SolveCpuSeconds, Residual;
  std::vector<char> Converged;
};

/// |b - A x| / |b| on the free dofs, with the stretch's own matrix.
double TrueRelativeResidual(const QuasistaticStretchResult& r, const Eigen::VectorXd& x)
{
  const Eigen::VectorXd ax = r.LastMatrix.selfadjointView<Eigen::Lower>() * x;
  return (r.LastRightHandSide - ax).norm() / r.LastRightHandSide.norm();
}

#if defined(FOLDREMOVAL_HAVE_HYPRE) || defined(FOLDREMOVAL_HAVE_PETSC)
Eigen::VectorXd Unpad(const PaddedSystem& s, const double* padded)
{
  Eigen::VectorXd x(static_cast<Eigen::Index>(s.PaddedIndex.size()));
  for (std::size_t f = 0; f < s.PaddedIndex.size(); ++f)
  {
    x[static_cast<Eigen::Index>(f)] = padded[s.PaddedIndex[f]];
  }
  return x;
}
#endif

/// The stretch's own preconditioner: the V-cycle over the exported hierarchy, set up from
/// scratch on the matrix (block copies, eigenvalue estimates, Galerkin matrices, the coarsest
/// factorization with its symbolic analysis), inside the solver's conjugate gradients.
MethodRun RunOwnMultilevel(
  const QuasistaticStretchResult& r, const std::vector<double>& tolerances, int maximumIterations)
{
  MethodRun run;
  run.Name = "own V-cycle (" + std::to_string(r.LastProlongations.size() + 1) + " levels)";
  const double base = ResetPeakMemory();
  auto t0 = std::chrono::steady_clock::now();
  double c0 = CpuSeconds();
  stretch::MultilevelPreconditioner multilevel;
  multilevel.Levels.resize(r.LastProlongations.size());
  for (std::size_t k = 0; k < r.LastProlongations.size(); ++k)
  {
    stretch::SmoothingLevel& level = multilevel.Levels[k];
    level.Transfer.Prolongation = r.LastProlongations[k];
    level.Transfer.Blocks = r.LastDofBlocks[k];
    level.Restriction = level.Transfer.Prolongation.transpose();
  }
  LowerSymmetricProduct product;
  product.SetPattern(r.LastMatrix);
  const bool ok = multilevel.SetMatrix(r.LastMatrix);
  run.SetupSeconds = Seconds(t0);
  run.SetupCpuSeconds = CpuSeconds() - c0;
  if (!ok)
  {
    run.Error = "the coarsest Galerkin matrix is not positive definite";
    return run;
  }
  auto multiply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& y)
  { product.Multiply(r.LastMatrix, x, y); };
  for (double tolerance : tolerances)
  {
    Eigen::VectorXd x;
    int iterations = 0;
    t0 = std::chrono::steady_clock::now();
    c0 = CpuSeconds();
    const bool converged = PreconditionedConjugateGradient(
      multiply, multilevel, r.LastRightHandSide, tolerance, maximumIterations, x, iterations);
    run.SolveSeconds.push_back(Seconds(t0));
    run.SolveCpuSeconds.push_back(CpuSeconds() - c0);
    run.Iterations.push_back(iterations);
    run.Converged.push_back(converged);
    run.Residual.push_back(TrueRelativeResidual(r, x));
  }
  run.PeakMegabytes = StatusMegabytes("VmHWM:") - base;
  return run;
}

#ifdef FOLDREMOVAL_HAVE_HYPRE
enum class HypreVariant
{
  Unknown,       ///< systems AMG, unknown-based coarsening (3 functions)
  Nodal,         ///< nodal coarsening (row-sum norm of the 3x3 blocks)
  NodalRotations ///< nodal coarsening with the three rotations as interpolation vectors (GM 2)
};

HYPRE_ParVector MakeHypreVector(const double* values, int size)
{
  HYPRE_IJVector ij;
  HYPRE_IJVectorCreate(MPI_COMM_WORLD, 0, size - 1, &ij);
  HYPRE_IJVectorSetObjectType(ij, HYPRE_PARCSR);
  HYPRE_IJVectorInitialize(ij);
  std::vector<HYPRE_BigInt> rows(size);
  for (int i = 0; i < size; ++i)
  {
    rows[i] = i;
  }
  HYPRE_IJVectorSetValues(ij, size, rows.data(), values);
  HYPRE_IJVectorAssemble(ij);
  void* object = nullptr;
  HYPRE_IJVectorGetObject(ij, &object);
  return static_cast<HYPRE_ParVector>(object);
}

/// PCG (hypre's, Euclidean norm of the residual) with BoomerAMG, one V(1,1)-cycle of
/// l1-symmetric Gauss-Seidel, HMIS coarsening, extended+i interpolation (at most 4 per row),
/// strength threshold 0.5.
MethodRun RunHypre(const QuasistaticStretchResult& r, const PaddedSystem& s,
  const std::vector<double>& tolerances, int maximumIterations, HypreVariant variant)
{
  MethodRun run;
  run.Name = variant == HypreVariant::Unknown ? "hypre BoomerAMG, unknown-based (3 functions)"
    : variant == HypreVariant::Nodal          ? "hypre BoomerAMG, nodal coarsening"
                                              : "hypre BoomerAMG, nodal + 3 rotations (GM)";
  const double base = ResetPeakMemory();
  auto t0 = std::chrono::steady_clock::now();
  double c0 = CpuSeconds();
  const int n = s.Size;
  HYPRE_IJMatrix ij;
  HYPRE_IJMatrixCreate(MPI_COMM_WORLD, 0, n - 1, 0, n - 1, &ij);
  HYPRE_IJMatrixSetObjectType(ij, HYPRE_PARCSR);
  std::vector<HYPRE_Int> rowSizes(n);
  std::vector<HYPRE_BigInt> rows(n);
  for (int p = 0; p < n; ++p)
  {
    rowSizes[p] = s.RowStart[p + 1] - s.RowStart[p];
    rows[p] = p;
  }
  HYPRE_IJMatrixSetRowSizes(ij, rowSizes.data());
  HYPRE_IJMatrixInitialize(ij);
  HYPRE_IJMatrixSetValues(ij, n, rowSizes.data(), rows.data(), s.Columns.data(), s.Values.data());
  HYPRE_IJMatrixAssemble(ij);
  void* object = nullptr;
  HYPRE_IJMatrixGetObject(ij, &object);
  HYPRE_ParCSRMatrix A = static_cast<HYPRE_ParCSRMatrix>(object);
  HYPRE_ParVector b = MakeHypreVector(s.RightHandSide.data(), n);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  HYPRE_ParVector x = MakeHypreVector(zero.data(), n);

  HYPRE_Solver amg, pcg;
  HYPRE_BoomerAMGCreate(&amg);
  HYPRE_BoomerAMGSetPrintLevel(amg, 0);
  HYPRE_BoomerAMGSetCoarsenType(amg, 10);
  HYPRE_BoomerAMGSetInterpType(amg, 6);
  HYPRE_BoomerAMGSetPMaxElmts(amg, 4);
  HYPRE_BoomerAMGSetStrongThreshold(amg, 0.5);
  HYPRE_BoomerAMGSetRelaxType(amg, 8);
  HYPRE_BoomerAMGSetNumSweeps(amg, 1);
  HYPRE_BoomerAMGSetMaxIter(amg, 1);
  HYPRE_BoomerAMGSetTol(amg, 0.0);
  HYPRE_BoomerAMGSetNumFunctions(amg, 3);
  if (variant != HypreVariant::Unknown)
  {
    HYPRE_BoomerAMGSetNodal(amg, 4);
  }
  if (variant == HypreVariant::NodalRotations)
  {
    std::vector<HYPRE_ParVector> rotations;
    for (int k = 3; k < 6; ++k)
    {
      const Eigen::VectorXd mode = s.RigidBodyModes.col(k);
      rotations.push_back(MakeHypreVector(mode.data(), n));
    }
    // BoomerAMG keeps (and destroys) the vectors.
    HYPRE_ParVector* vectors = new HYPRE_ParVector[3];
    std::copy(rotations.begin(), rotations.end(), vectors);
    HYPRE_BoomerAMGSetInterpVectors(amg, 3, vectors);
    HYPRE_BoomerAMGSetInterpVecVariant(amg, 2);
    HYPRE_BoomerAMGSetInterpVecQMax(amg, 4);
  }
  HYPRE_ParCSRPCGCreate(MPI_COMM_WORLD, &pcg);
  HYPRE_ParCSRPCGSetMaxIter(pcg, maximumIterations);
  HYPRE_ParCSRPCGSetTwoNorm(pcg, 1);
  HYPRE_ParCSRPCGSetTol(pcg, tolerances.front());
  HYPRE_ParCSRPCGSetPrecond(pcg, HYPRE_BoomerAMGSolve, HYPRE_BoomerAMGSetup, amg);
  HYPRE_ParCSRPCGSetup(pcg, A, b, x);
  run.SetupSeconds = Seconds(t0);
  run.SetupCpuSeconds = CpuSeconds() - c0;
  std::vector<HYPRE_BigInt> indices(rows.begin(), rows.end());
  Eigen::VectorXd solution(n);
  for (double tolerance : tolerances)
  {
    HYPRE_ParVectorSetConstantValues(x, 0.0);
    HYPRE_ParCSRPCGSetTol(pcg, tolerance);
    t0 = std::chrono::steady_clock::now();
    c0 = CpuSeconds();
    HYPRE_ClearAllErrors();
    HYPRE_ParCSRPCGSolve(pcg, A, b, x);
    run.SolveSeconds.push_back(Seconds(t0));
    run.SolveCpuSeconds.push_back(CpuSeconds() - c0);
    HYPRE_Int iterations = 0;
    HYPRE_ParCSRPCGGetNumIterations(pcg, &iterations);
    run.Iterations.push_back(static_cast<int>(iterations));
    HYPRE_Real relative = 0.0;
    HYPRE_ParCSRPCGGetFinalRelativeResidualNorm(pcg, &relative);
    run.Converged.push_back(relative <= tolerance);
    // The solution, read back through the vector's local data.
    HYPRE_ParVectorGetValues(x, n, indices.data(), solution.data());
    run.Residual.push_back(TrueRelativeResidual(r, Unpad(s, solution.data())));
  }
  run.PeakMegabytes = StatusMegabytes("VmHWM:") - base;
  HYPRE_ParCSRPCGDestroy(pcg);
  HYPRE_BoomerAMGDestroy(amg);
  HYPRE_ParVectorDestroy(x);
  HYPRE_ParVectorDestroy(b);
  HYPRE_IJMatrixDestroy(ij);
  return run;
}
#endif

#ifdef FOLDREMOVAL_HAVE_PETSC
enum class PetscNullSpace
{
  Coordinates, ///< MatNullSpaceCreateRigidBody from the padded rows' point coordinates
  FreeDofs     ///< the rigid-body modes of the free dofs only (zero in the padding), orthonormal
};

/// KSPCG (unpreconditioned residual norm) with PCGAMG on the padded matrix of block size 3,
/// the rigid-body modes as near-nullspace; the rest PETSc's defaults (PETSC_OPTIONS may change
/// them: KSPSetFromOptions).
MethodRun RunPetscGamg(const QuasistaticStretchResult& r, const PaddedSystem& s,
  const std::vector<double>& tolerances, int maximumIterations, PetscNullSpace nullSpace)
{
  MethodRun run;
  run.Name = nullSpace == PetscNullSpace::Coordinates ? "PETSc GAMG, MatNullSpaceCreateRigidBody"
                                                      : "PETSc GAMG, rigid modes of free dofs";
  const double base = ResetPeakMemory();
  auto t0 = std::chrono::steady_clock::now();
  double c0 = CpuSeconds();
  const int n = s.Size;
  Mat A;
  MatCreate(PETSC_COMM_SELF, &A);
  MatSetSizes(A, n, n, n, n);
  MatSetType(A, MATSEQAIJ);
  MatSetBlockSize(A, 3);
  MatSeqAIJSetPreallocationCSR(A, s.RowStart.data(), s.Columns.data(), s.Values.data());
  MatSetOption(A, MAT_SPD, PETSC_TRUE);
  MatNullSpace space;
  std::vector<Vec> vectors;
  Vec coordinates = nullptr;
  if (nullSpace == PetscNullSpace::Coordinates)
  {
    VecCreateSeq(PETSC_COMM_SELF, n, &coordinates);
    VecSetBlockSize(coordinates, 3);
    PetscScalar* values = nullptr;
    VecGetArray(coordinates, &values);
    std::copy(s.Coordinates.data(), s.Coordinates.data() + n, values);
    VecRestoreArray(coordinates, &values);
    MatNullSpaceCreateRigidBody(coordinates, &space);
  }
  else
  {
    const Eigen::MatrixXd q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(s.RigidBodyModes).householderQ() *
      Eigen::MatrixXd::Identity(n, 6);
    for (int k = 0; k < 6; ++k)
    {
      Vec v;
      VecCreateSeq(PETSC_COMM_SELF, n, &v);
      PetscScalar* values = nullptr;
      VecGetArray(v, &values);
      std::copy(q.col(k).data(), q.col(k).data() + n, values);
      VecRestoreArray(v, &values);
      vectors.push_back(v);
    }
    MatNullSpaceCreate(PETSC_COMM_SELF, PETSC_FALSE, 6, vectors.data(), &space);
  }
  MatSetNearNullSpace(A, space);
  KSP ksp;
  KSPCreate(PETSC_COMM_SELF, &ksp);
  KSPSetOperators(ksp, A, A);
  KSPSetType(ksp, KSPCG);
  KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED);
  PC pc;
  KSPGetPC(ksp, &pc);
  PCSetType(pc, PCGAMG);
  KSPSetTolerances(ksp, tolerances.front(), 0.0, PETSC_DEFAULT, maximumIterations);
  KSPSetFromOptions(ksp);
  Vec b, x;
  VecCreateSeq(PETSC_COMM_SELF, n, &b);
  VecDuplicate(b, &x);
  PetscScalar* values = nullptr;
  VecGetArray(b, &values);
  std::copy(s.RightHandSide.data(), s.RightHandSide.data() + n, values);
  VecRestoreArray(b, &values);
  const PetscErrorCode setup = KSPSetUp(ksp);
  run.SetupSeconds = Seconds(t0);
  run.SetupCpuSeconds = CpuSeconds() - c0;
  if (setup != 0)
  {
    run.Error = "KSPSetUp failed (PETSc error " + std::to_string(setup) + ")";
  }
  for (double tolerance : tolerances)
  {
    if (!run.Error.empty())
    {
      break;
    }
    KSPSetTolerances(ksp, tolerance, 0.0, PETSC_DEFAULT, maximumIterations);
    VecSet(x, 0.0);
    t0 = std::chrono::steady_clock::now();
    c0 = CpuSeconds();
    KSPSolve(ksp, b, x);
    run.SolveSeconds.push_back(Seconds(t0));
    run.SolveCpuSeconds.push_back(CpuSeconds() - c0);
    PetscInt iterations = 0;
    KSPGetIterationNumber(ksp, &iterations);
    KSPConvergedReason reason;
    KSPGetConvergedReason(ksp, &reason);
    run.Iterations.push_back(static_cast<int>(iterations));
    run.Converged.push_back(reason > 0);
    const PetscScalar* solution = nullptr;
    VecGetArrayRead(x, &solution);
    run.Residual.push_back(TrueRelativeResidual(r, Unpad(s, solution)));
    VecRestoreArrayRead(x, &solution);
  }
  run.PeakMegabytes = StatusMegabytes("VmHWM:") - base;
  KSPDestroy(&ksp);
  VecDestroy(&x);
  VecDestroy(&b);
  MatNullSpaceDestroy(&space);
  for (Vec& v : vectors)
  {
    VecDestroy(&v);
  }
  if (coordinates)
  {
    VecDestroy(&coordinates);
  }
  MatDestroy(&A);
  return run;
}
#endif

void PrintRun(const MethodRun& run)
{
  std::printf("  %-46s", run.Name.c_str());
  if (!run.Error.empty() && run.Iterations.empty())
  {
    std::printf(" setup %7.2f s (CPU %.2f s): %s\n", run.SetupSeconds, run.SetupCpuSeconds,
      run.Error.c_str());
    return;
  }
  std::printf(" %7.2f %7.2f %8.0f |", run.SetupSeconds, run.SetupCpuSeconds, run.PeakMegabytes);
  for (std::size_t k = 0; k < run.Iterations.size(); ++k)
  {
    std::printf(" %4d%s %7.2f %7.2f %.1e |", run.Iterations[k], run.Converged[k] ? " " : "!",
      run.SolveSeconds[k], run.SolveCpuSeconds[k], run.Residual[k]);
  }
  std::printf("\n");
  std::fflush(stdout);
}
} // namespace

void CompareLinearSolvers(const QuasistaticStretchResult& r, const std::vector<double>& tolerances,
  const std::string& methods)
{
  auto wanted = [&methods](const std::string& name)
  { return methods.empty() || ("," + methods + ",").find("," + name + ",") != std::string::npos; };
  if (r.LastRightHandSide.size() != r.LastMatrix.rows() || r.LastProlongations.empty())
  {
    std::printf("  (no linear-solver comparison: the input mesh was not solved by multilevel "
                "conjugate gradients)\n");
    return;
  }
  constexpr int MaximumIterations = 1000;
  const auto t0 = std::chrono::steady_clock::now();
  const PaddedSystem s = MakePaddedSystem(r);
  std::printf("  linear solvers on the last Newton system of the input mesh (%lld free dofs, "
              "%d rows padded to 3 per point; built in %.2f s), serial (1 MPI rank; the "
              "libraries on 1 thread, the own V-cycle's products on 2); PCG from x = 0 (own: "
              "x = M^-1 b) to |b - Ax| <= tol |b|; '!' = not reached in %d iterations:\n",
    static_cast<long long>(r.LastMatrix.rows()), s.Size, Seconds(t0), MaximumIterations);
  std::printf("  %-46s %7s %7s %8s |", "method", "setup s", "CPU s", "peak+ MB");
  for (double tolerance : tolerances)
  {
    std::printf(" tol %.0e: its solve s   CPU s true res |", tolerance);
  }
  std::printf("\n");
  if (wanted("own"))
  {
    PrintRun(RunOwnMultilevel(r, tolerances, MaximumIterations));
  }
#if defined(FOLDREMOVAL_HAVE_HYPRE) || defined(FOLDREMOVAL_HAVE_PETSC)
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized)
  {
    MPI_Init(nullptr, nullptr);
  }
#endif
#ifdef FOLDREMOVAL_HAVE_HYPRE
  HYPRE_Init();
#endif
#ifdef FOLDREMOVAL_HAVE_HYPRE
  const std::pair<HypreVariant, const char*> hypreVariants[] = { { HypreVariant::Unknown, "hypre" },
    { HypreVariant::Nodal, "hypre-nodal" }, { HypreVariant::NodalRotations, "hypre-gm" } };
  for (const auto& variant : hypreVariants)
  {
    if (wanted(variant.second))
    {
      PrintRun(RunHypre(r, s, tolerances, MaximumIterations, variant.first));
    }
  }
#else
  std::printf("  (hypre: not built; BenchmarkStretchAmg runs it when libhypre-dev is installed)\n");
#endif
#ifdef FOLDREMOVAL_HAVE_PETSC
  PetscInitializeNoArguments();
  const std::pair<PetscNullSpace, const char*> petscVariants[] = {
    { PetscNullSpace::Coordinates, "gamg" }, { PetscNullSpace::FreeDofs, "gamg-free" }
  };
  for (const auto& variant : petscVariants)
  {
    if (wanted(variant.second))
    {
      PrintRun(RunPetscGamg(r, s, tolerances, MaximumIterations, variant.first));
    }
  }
#else
  std::printf(
    "  (PETSc: not built; BenchmarkStretchAmg runs it when libpetsc-real-dev is installed)\n");
#endif
}

} // namespace benchmark
} // namespace foldremoval
