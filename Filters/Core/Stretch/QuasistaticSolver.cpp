#include "QuasistaticSolver.h"

#include "BendingEnergy.h"
#include "BlockSymmetricMatrix.h"
#include "MembraneEnergy.h"
#include "MeshCoarsening.h"
#include "ParallelFor.h"
#include "SparseCholesky.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <thread>

namespace foldremoval
{

namespace
{
constexpr double Infinity = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;
using SparseMatrixType = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Largest stretch the input checks accept (a flat sheet ten times its length).
constexpr double MaximumNominalStretch = 10.0;
/// Pa -> N/mm^2 and kg/m^3 -> t/mm^3 (consistent with N, mm, s).
constexpr double PascalToNewtonPerSquareMillimetre = 1e-6;
constexpr double DensityToTonnePerCubicMillimetre = 1e-12;
/// Limits of the adaptive damping.
constexpr double InitialDamping = 1e-3;
constexpr double MaximumDamping = 1e8;
/// Conjugate-gradient iterations allowed with a reused factorization before refactorizing.
constexpr int MaximumKrylovIterations = 30;
/// After the exact stiffness failed at residual r, projected stiffnesses are used until the
/// residual is below this fraction of r. The projected Newton iteration converges linearly, so
/// waiting long costs iterations: on the 1M-point fold sheet the state carried to the input
/// mesh (residual 130) took projected steps to 2.3, 0.09 and 0.03 with 1e-2, then an exact step
/// that did not lower the residual; with 0.1 the exact matrix is tried again at 2.3 (fails),
/// then at 0.09 (succeeds): 6 Newton and 170 CG iterations instead of 7 and 220, the whole run
/// 201 s against 277 s in the same session (300k points: 6 and 121 against 7 and 147). The
/// 100k sheet takes the same path either way; the CT phantoms' sheets give the same fold and
/// polyp numbers in about the same time (benchmark phantom stretch 105 s against 112 s). (Those
/// runs applied the rule to the previous state's residual; it now reads the current state's.)
constexpr double ExactRetryResidualDrop = 0.1;
// The share of the hinges whose bending terms the assembly's second thread sums (the calling
// thread sums the membranes and the other hinges). Measured on a 300k-point fold sheet, 600k
// triangles and 900k hinges, one thread each: exact membranes 0.37 s, exact hinges 0.49 s;
// projected membranes 0.31 s, projected hinges 4.1 s (a 9x9 eigen-decomposition per hinge).
// With these shares the two threads took 0.41 / 0.47 s and 2.7 / 2.6 s.
constexpr double ExactWorkerHingeShare = 0.85;
constexpr double ProjectedWorkerHingeShare = 0.53;
/// Conjugate-gradient iterations allowed with the multilevel preconditioner.
constexpr int MaximumMultilevelIterations = 300;
// Largest relative linear residual asked of multilevel-preconditioned conjugate gradients (the
// inexact Newton forcing term, while the force residual r is above it). Far from equilibrium a
// Newton step's error is the model's, not the solve's, and conjugate gradients stopped early
// keep clear of the negative curvature that made the exact stiffness fail. Measured on the
// 1M-point fold sheet (the input mesh, from the carried state): 0.1 gave 6 Newton and 108 CG
// iterations, none projected, against 5 and 135 with two projected for 1e-2; 126 s in all
// against 154 s. 300k: 34 s against 40 s. With a reused factorization as the preconditioner the
// cap stays MaximumReuseForcing: there a Newton iteration costs an assembly and often a
// factorization, and on the benchmark phantom's CT sheet (81k points, Cholesky) 0.1 took 65
// Newton iterations against 61.
constexpr double MaximumForcing = 0.1;
constexpr double MaximumReuseForcing = 1e-2;
/// Energy rises below this fraction of the summed terms are round-off (up to 10^4 terms; the
/// round-off of a sum grows like the square root of its number of terms, so larger meshes allow
/// sqrt(terms / 10^4) times as much: on 100k points, 500k terms, energies at the same state
/// computed along the line search scattered by 2-6 times the unscaled allowance).
constexpr double EnergyRoundOff = 4e-15;
/// Convergence to round-off: a residual within RoundOffResidualFactor x Tolerance counts as
/// converged when the last Newton step's predicted energy decrease was below
/// NegligibleSlopeFactor round-offs of the energy (see SolveStep).
constexpr double RoundOffResidualFactor = 100.0;
constexpr double NegligibleSlopeFactor = 1e-3;
constexpr double EnergyRoundOffTerms = 1e4;

/// Everything the Newton iterations need, in the solver frame (axis = +x).
struct Problem
{
  int NumberOfPoints = 0;
  PointMatrix Rest;
  TriangleMatrix Triangles;
  Eigen::Matrix3d Rotation; ///< solver frame = Rotation * input frame
  MembraneMaterial Material;
  double Rigidity = 0.0;
  StretchLoadMode Mode = StretchLoadMode::EndForces;

  std::vector<MembraneElement> Membranes;
  std::vector<Hinge> Hinges;
  std::vector<BendingElement> Bendings;
  Eigen::VectorXd LumpedArea;
  double MeanEdgeLength = 0.0;
  std::vector<int> MinusBand, PlusBand;
  double RestSeparation = 0.0; ///< rest distance of the band centroids along the axis
  double AxialExtent = 0.0;
  double CrossSectionWidth = 0.0;  ///< rest area / axial extent, mm
  double TotalArea = 0.0;          ///< rest area, mm^2
  double TotalEndForceValue = 0.0; ///< N per end at load fraction 1 (EndForces)
  double BandShift = 0.0; ///< mm each band moves outwards at load fraction 1 (PrescribedStretch)
  std::vector<int>
    PinOf; ///< per vertex: the vertex whose axial coordinate is pinned in its piece, or -1

  LowerSymmetricProduct Product; ///< y = Matrix x (conjugate gradients)
  std::vector<int> FreeIndex;    ///< per dof: index among the free dofs, or -1
  int NumberOfFree = 0;
  Eigen::VectorXd PrescribedAtFullLoad; ///< constrained dofs' displacement at load fraction 1
  Eigen::VectorXd ForceAtFullLoad;      ///< external force at load fraction 1
  std::vector<char> IsReactionDof;      ///< constrained band dofs along the axis
  Eigen::VectorXd Mass;                 ///< per vertex (inertial mode)
  Eigen::VectorXd DampingDiagonal;      ///< per free dof, multiplied by eps
  double LoadScaleFloor = 0.0;

  SparseMatrixType Matrix;
  std::vector<std::array<int, 9>> BlockSlots;
  std::vector<std::array<int, 6>> TriangleBlocks;
  std::vector<std::array<int, 10>> HingeBlocks;
  std::vector<int> DiagonalSlot;
};

/// The inertial term of one time step (implicit Euler).
struct Inertia
{
  double TimeStep = 0.0;
  Eigen::VectorXd Target; ///< u^n + dt v^n
};

struct EnergyValue
{
  double Total = Infinity;
  double Magnitude = 0.0; ///< sum of the absolute values of the terms (round-off scale)
};

/// Value slots of the 3x3 blocks of all vertex pairs, and the CSC pattern (lower triangle) of
/// the free dofs. Several dofs may share one free index (a clamp); an off-diagonal element
/// entry that lands on a diagonal matrix entry then counts twice (it stands for (p,q) and (q,p)),
/// which the slot encodes as -(slot + 2).
void BuildPattern(Problem& P)
{
  const int n = P.NumberOfPoints;
  std::vector<std::vector<int>> lower(n);
  for (int i = 0; i < n; ++i)
  {
    lower[i].push_back(i);
  }
  auto addPair = [&lower](int a, int b) { lower[std::min(a, b)].push_back(std::max(a, b)); };
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    addPair(P.Triangles(t, 0), P.Triangles(t, 1));
    addPair(P.Triangles(t, 0), P.Triangles(t, 2));
    addPair(P.Triangles(t, 1), P.Triangles(t, 2));
  }
  for (const Hinge& h : P.Hinges)
  {
    addPair(h.Vertices[2], h.Vertices[3]);
  }
  std::vector<int> blockStart(n + 1, 0);
  for (int i = 0; i < n; ++i)
  {
    std::sort(lower[i].begin(), lower[i].end());
    lower[i].erase(std::unique(lower[i].begin(), lower[i].end()), lower[i].end());
    blockStart[i + 1] = blockStart[i] + static_cast<int>(lower[i].size());
  }

  // Matrix entry (row >= col) of entry (r, q) of block (I >= J), or (-1, -1) if constrained.
  auto entryOf = [&P](int I, int J, int r, int q)
  {
    int row = P.FreeIndex[3 * I + r], col = P.FreeIndex[3 * J + q];
    if (row < 0 || col < 0 || (I == J && r < q))
    {
      return std::pair<int, int>(-1, -1);
    }
    return row >= col ? std::pair<int, int>(row, col) : std::pair<int, int>(col, row);
  };
  const int N = P.NumberOfFree;
  std::vector<std::vector<int>> columnRows(N);
  for (int J = 0; J < n; ++J)
  {
    for (int I : lower[J])
    {
      for (int k = 0; k < 9; ++k)
      {
        const auto e = entryOf(I, J, k / 3, k % 3);
        if (e.first >= 0)
        {
          columnRows[e.second].push_back(e.first);
        }
      }
    }
  }
  std::vector<int> outer(N + 1, 0);
  for (int c = 0; c < N; ++c)
  {
    std::sort(columnRows[c].begin(), columnRows[c].end());
    columnRows[c].erase(
      std::unique(columnRows[c].begin(), columnRows[c].end()), columnRows[c].end());
    outer[c + 1] = outer[c] + static_cast<int>(columnRows[c].size());
  }
  std::vector<int> inner(outer[N]);
  for (int c = 0; c < N; ++c)
  {
    std::copy(columnRows[c].begin(), columnRows[c].end(), inner.begin() + outer[c]);
    std::vector<int>().swap(columnRows[c]);
  }

  std::array<int, 9> unused;
  unused.fill(-1);
  P.BlockSlots.assign(blockStart[n], unused);
  for (int J = 0; J < n; ++J)
  {
    for (std::size_t b = 0; b < lower[J].size(); ++b)
    {
      const int I = lower[J][b];
      std::array<int, 9>& slots = P.BlockSlots[blockStart[J] + b];
      for (int k = 0; k < 9; ++k)
      {
        const auto e = entryOf(I, J, k / 3, k % 3);
        if (e.first < 0)
        {
          continue;
        }
        const int* begin = inner.data() + outer[e.second];
        const int* end = inner.data() + outer[e.second + 1];
        const int slot = static_cast<int>(std::lower_bound(begin, end, e.first) - inner.data());
        const bool doubled = e.first == e.second && (I != J || k / 3 != k % 3);
        slots[k] = doubled ? -(slot + 2) : slot;
      }
    }
  }

  P.DiagonalSlot.resize(N);
  for (int c = 0; c < N; ++c)
  {
    P.DiagonalSlot[c] = outer[c]; // rows are sorted and start at the diagonal
  }
  std::vector<double> zeros(inner.size(), 0.0);
  P.Matrix = Eigen::Map<const SparseMatrixType>(
    N, N, static_cast<int>(inner.size()), outer.data(), inner.data(), zeros.data());

  auto blockOf = [&](int a, int b)
  {
    const int lo = std::min(a, b), hi = std::max(a, b);
    const auto it = std::lower_bound(lower[lo].begin(), lower[lo].end(), hi);
    return blockStart[lo] + static_cast<int>(it - lower[lo].begin());
  };
  P.TriangleBlocks.resize(P.Triangles.rows());
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    const int v0 = P.Triangles(t, 0), v1 = P.Triangles(t, 1), v2 = P.Triangles(t, 2);
    P.TriangleBlocks[t] = { blockStart[v0], blockStart[v1], blockStart[v2], blockOf(v0, v1),
      blockOf(v0, v2), blockOf(v1, v2) };
  }
  P.HingeBlocks.resize(P.Hinges.size());
  for (std::size_t h = 0; h < P.Hinges.size(); ++h)
  {
    const auto& v = P.Hinges[h].Vertices;
    P.HingeBlocks[h] = { blockStart[v[0]], blockStart[v[1]], blockStart[v[2]], blockStart[v[3]],
      blockOf(v[0], v[1]), blockOf(v[0], v[2]), blockOf(v[0], v[3]), blockOf(v[1], v[2]),
      blockOf(v[1], v[3]), blockOf(v[2], v[3]) };
  }
}

/// Adds value to the matrix entry of an encoded slot (see BuildPattern).
inline void AddToSlot(double* values, int slot, double value)
{
  if (slot >= 0)
  {
    values[slot] += value;
  }
  else if (slot <= -2)
  {
    values[-slot - 2] += 2.0 * value;
  }
}

/// Adds an element stiffness (NV vertices) to the matrix values through its block slots:
/// NV diagonal blocks, then the pairs (0,1), (0,2), ..., (NV-2, NV-1).
template <int NV>
void ScatterStiffness(const Eigen::Matrix<double, 3 * NV, 3 * NV>& H, const int* vertices,
  const int* blocks, const std::vector<std::array<int, 9>>& slots, double* values)
{
  for (int a = 0; a < NV; ++a)
  {
    const std::array<int, 9>& s = slots[blocks[a]];
    for (int r = 0; r < 3; ++r)
    {
      for (int q = 0; q <= r; ++q)
      {
        AddToSlot(values, s[3 * r + q], H(3 * a + r, 3 * a + q));
      }
    }
  }
  int pair = NV;
  for (int a = 0; a < NV; ++a)
  {
    for (int b = a + 1; b < NV; ++b, ++pair)
    {
      const std::array<int, 9>& s = slots[blocks[pair]];
      const int rowLocal = vertices[a] > vertices[b] ? a : b;
      const int colLocal = rowLocal == a ? b : a;
      for (int k = 0; k < 9; ++k)
      {
        AddToSlot(values, s[k], H(3 * rowLocal + k / 3, 3 * colLocal + k % 3));
      }
    }
  }
}

Eigen::Matrix3d TriangleDisplacements(const Problem& P, const Eigen::VectorXd& u, Eigen::Index t)
{
  Eigen::Matrix3d ue;
  for (int a = 0; a < 3; ++a)
  {
    ue.col(a) = u.segment<3>(3 * P.Triangles(t, a));
  }
  return ue;
}

Matrix34d HingePositions(const Problem& P, const Eigen::VectorXd& u, const Hinge& h)
{
  Matrix34d x;
  for (int k = 0; k < 4; ++k)
  {
    x.col(k) = P.Rest.row(h.Vertices[k]).transpose() + u.segment<3>(3 * h.Vertices[k]);
  }
  return x;
}

Eigen::Vector3d TriangleNormal(const Problem& P, const Eigen::VectorXd& u, Eigen::Index t)
{
  const Eigen::Matrix3d ue = TriangleDisplacements(P, u, t);
  const Eigen::Vector3d d1 = P.Membranes[t].RestEdges.col(0) + ue.col(1) - ue.col(0);
  const Eigen::Vector3d d2 = P.Membranes[t].RestEdges.col(1) + ue.col(2) - ue.col(0);
  return d1.cross(d2);
}

/// Total potential at u; +infinity for a collapsed triangle or (with reference normals) a
/// triangle whose normal turned by more than 90 degrees.
EnergyValue EvaluatePotential(const Problem& P, const Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, const std::vector<Eigen::Vector3d>* referenceNormals)
{
  EnergyValue value;
  double internal = 0.0;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    if (referenceNormals && TriangleNormal(P, u, t).dot((*referenceNormals)[t]) <= 0.0)
    {
      return value;
    }
    const double e = MembraneEnergy(P.Membranes[t], P.Material, TriangleDisplacements(P, u, t));
    if (!std::isfinite(e))
    {
      return value;
    }
    internal += e;
  }
  if (P.Rigidity > 0.0)
  {
    for (std::size_t h = 0; h < P.Hinges.size(); ++h)
    {
      const double e = BendingEnergy(P.Bendings[h], P.Rigidity, HingePositions(P, u, P.Hinges[h]));
      if (!std::isfinite(e))
      {
        return value;
      }
      internal += e;
    }
  }
  const double work = loadFraction * P.ForceAtFullLoad.dot(u);
  double kinetic = 0.0;
  if (inertia)
  {
    for (int i = 0; i < P.NumberOfPoints; ++i)
    {
      kinetic += 0.5 * P.Mass[i] / (inertia->TimeStep * inertia->TimeStep) *
        (u.segment<3>(3 * i) - inertia->Target.segment<3>(3 * i)).squaredNorm();
    }
  }
  value.Total = internal - work + kinetic;
  value.Magnitude = internal + std::abs(work) + kinetic;
  return value;
}

/// The share of an assembly that a second thread sums apart: the bending terms of the first
/// hinges (the membranes and the other hinges are summed on the calling thread). Reused from
/// one assembly to the next.
struct BendingAssembly
{
  Eigen::VectorXd Gradient;
  std::vector<double> Values;
  double Energy = 0.0;
};

/// Membrane terms: their energy (NaN if a triangle collapsed); gradient and values are added to
/// (v == nullptr: the gradient only).
double AssembleMembranes(const Problem& P, const Eigen::VectorXd& u, HessianMode mode,
  Eigen::VectorXd& gradient, double* v)
{
  double internal = 0.0;
  Vector9d ge;
  Matrix9d He;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    const double e = MembraneEnergyDerivatives(
      P.Membranes[t], P.Material, TriangleDisplacements(P, u, t), &ge, v ? &He : nullptr, mode);
    if (!std::isfinite(e))
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    internal += e;
    const int vertices[3] = { P.Triangles(t, 0), P.Triangles(t, 1), P.Triangles(t, 2) };
    for (int a = 0; a < 3; ++a)
    {
      gradient.segment<3>(3 * vertices[a]) += ge.segment<3>(3 * a);
    }
    if (v)
    {
      ScatterStiffness<3>(He, vertices, P.TriangleBlocks[t].data(), P.BlockSlots, v);
    }
  }
  return internal;
}

/// Bending terms of hinges [first, last): their energy (NaN if one is not finite); gradient and
/// values are added to (v == nullptr: the gradient only).
double AssembleBending(const Problem& P, const Eigen::VectorXd& u, HessianMode mode,
  std::size_t first, std::size_t last, Eigen::VectorXd& gradient, double* v)
{
  double energy = 0.0;
  Vector12d gb;
  Matrix12d Hb;
  for (std::size_t h = first; h < last; ++h)
  {
    const Hinge& hinge = P.Hinges[h];
    const double e = BendingEnergyDerivatives(
      P.Bendings[h], P.Rigidity, HingePositions(P, u, hinge), &gb, v ? &Hb : nullptr, mode);
    if (!std::isfinite(e))
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    energy += e;
    for (int k = 0; k < 4; ++k)
    {
      gradient.segment<3>(3 * hinge.Vertices[k]) += gb.segment<3>(3 * k);
    }
    if (v)
    {
      ScatterStiffness<4>(Hb, hinge.Vertices.data(), P.HingeBlocks[h].data(), P.BlockSlots, v);
    }
  }
  return energy;
}

/// The hinges [0, WorkerHinges) whose terms the second thread sums: the share that balances the
/// two threads' times, measured per element and mode (ExactWorkerHingeShare and
/// ProjectedWorkerHingeShare). It depends only on the mesh and the mode, so that the sums and
/// their order, hence the result, are the same on one thread or two.
std::size_t WorkerHinges(const Problem& P, HessianMode mode)
{
  const double share =
    mode == HessianMode::Exact ? ExactWorkerHingeShare : ProjectedWorkerHingeShare;
  return static_cast<std::size_t>(share * static_cast<double>(P.Hinges.size()));
}

/// Gradient (all dofs) and the undamped stiffness values of the free dofs at u. The first
/// hinges' bending terms (WorkerHinges) and the other terms are summed apart and then added, on
/// two threads for large meshes (the same sums in the same order either way, so the result does
/// not depend on the threads). values == nullptr: the gradient only.
EnergyValue Assemble(const Problem& P, const Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, HessianMode mode, Eigen::VectorXd& gradient, std::vector<double>* values,
  BendingAssembly& bending)
{
  EnergyValue value;
  gradient.setZero(3 * P.NumberOfPoints);
  double* v = nullptr;
  if (values)
  {
    std::fill(values->begin(), values->end(), 0.0);
    v = values->data();
  }
  const bool withBending = P.Rigidity > 0.0 && !P.Hinges.empty();
  double internal = 0.0;
  if (withBending)
  {
    // Sized here, so that the worker thread allocates nothing (and cannot throw).
    bending.Values.resize(values ? values->size() : 0);
    bending.Gradient.resize(3 * P.NumberOfPoints);
    const std::size_t split = WorkerHinges(P, values ? mode : HessianMode::Exact);
    auto workerShare = [&]
    {
      bending.Gradient.setZero();
      std::fill(bending.Values.begin(), bending.Values.end(), 0.0);
      bending.Energy = AssembleBending(
        P, u, mode, 0, split, bending.Gradient, v ? bending.Values.data() : nullptr);
    };
    auto ownShare = [&]
    {
      internal = AssembleMembranes(P, u, mode, gradient, v);
      if (std::isfinite(internal))
      {
        internal += AssembleBending(P, u, mode, split, P.Hinges.size(), gradient, v);
      }
    };
    constexpr Eigen::Index ThreadedMinimumTriangles = 20000;
    if (P.Triangles.rows() >= ThreadedMinimumTriangles && std::thread::hardware_concurrency() > 1)
    {
      std::thread worker(workerShare);
      ownShare();
      worker.join();
    }
    else
    {
      ownShare();
      workerShare();
    }
    if (!std::isfinite(internal) || !std::isfinite(bending.Energy))
    {
      return value;
    }
    internal += bending.Energy;
    gradient += bending.Gradient;
    for (std::size_t k = 0; v && k < values->size(); ++k)
    {
      v[k] += bending.Values[k];
    }
  }
  else
  {
    internal = AssembleMembranes(P, u, mode, gradient, v);
    if (!std::isfinite(internal))
    {
      return value;
    }
  }
  const double work = loadFraction * P.ForceAtFullLoad.dot(u);
  gradient -= loadFraction * P.ForceAtFullLoad;
  double kinetic = 0.0;
  if (inertia)
  {
    const double invDt2 = 1.0 / (inertia->TimeStep * inertia->TimeStep);
    for (int i = 0; i < P.NumberOfPoints; ++i)
    {
      const Eigen::Vector3d d = u.segment<3>(3 * i) - inertia->Target.segment<3>(3 * i);
      kinetic += 0.5 * P.Mass[i] * invDt2 * d.squaredNorm();
      gradient.segment<3>(3 * i) += P.Mass[i] * invDt2 * d;
      for (int c = 0; c < 3; ++c)
      {
        const int f = P.FreeIndex[3 * i + c];
        if (f >= 0 && v)
        {
          v[P.DiagonalSlot[f]] += P.Mass[i] * invDt2;
        }
      }
    }
  }
  value.Total = internal - work + kinetic;
  value.Magnitude = internal + std::abs(work) + kinetic;
  return value;
}

Eigen::VectorXd FreePart(const Problem& P, const Eigen::VectorXd& full)
{
  Eigen::VectorXd free = Eigen::VectorXd::Zero(P.NumberOfFree);
  for (std::size_t d = 0; d < P.FreeIndex.size(); ++d)
  {
    if (P.FreeIndex[d] >= 0)
    {
      free[P.FreeIndex[d]] += full[d]; // a clamp's dofs add up
    }
  }
  return free;
}

/// Puts u on the constraints: Dirichlet dofs at their values, each clamp's dofs at their mean.
void SetConstrained(const Problem& P, Eigen::VectorXd& u, double loadFraction)
{
  for (std::size_t d = 0; d < P.FreeIndex.size(); ++d)
  {
    if (P.FreeIndex[d] < 0)
    {
      u[d] = loadFraction * P.PrescribedAtFullLoad[d];
    }
  }
  for (const std::vector<int>* band : { &P.MinusBand, &P.PlusBand })
  {
    if (P.Mode == StretchLoadMode::EndForces)
    {
      double mean = 0.0;
      for (int i : *band)
      {
        mean += u[3 * i];
      }
      mean /= band->size();
      for (int i : *band)
      {
        u[3 * i] = mean;
      }
    }
  }
}

/// Axial force carried through the + end: applied (EndForces) or reaction (Prescribed).
double EndForce(const Problem& P, const Eigen::VectorXd& gradient, double loadFraction)
{
  if (P.Mode == StretchLoadMode::EndForces)
  {
    double f = 0.0;
    for (int i : P.PlusBand)
    {
      f += P.ForceAtFullLoad[3 * i];
    }
    return loadFraction * f;
  }
  double f = 0.0;
  for (int i : P.PlusBand)
  {
    f += gradient[3 * i];
  }
  return f;
}

double LoadScale(const Problem& P, const Eigen::VectorXd& gradient, double loadFraction)
{
  double scale2 = 0.0;
  if (P.Mode == StretchLoadMode::EndForces)
  {
    scale2 = loadFraction * loadFraction * P.ForceAtFullLoad.squaredNorm();
  }
  else
  {
    for (std::size_t d = 0; d < P.IsReactionDof.size(); ++d)
    {
      if (P.IsReactionDof[d])
      {
        scale2 += gradient[d] * gradient[d];
      }
    }
  }
  return std::max(std::sqrt(scale2), P.LoadScaleFloor);
}

/// Triangles of quality 4 sqrt(3) area / (sum of squared edges) below this are needles: on the
/// benchmark phantom's sheet, before its short edges were collapsed, a few hundred of them
/// (edges of 1e-3 voxel) stalled or diverged the Newton iterations.
constexpr double NeedleQuality = 0.01;

struct NeedleCount
{
  int Count = 0;
  double SmallestArea = Infinity; ///< mm^2, of all triangles
};

NeedleCount CountNeedleTriangles(const Problem& P)
{
  NeedleCount needles;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    const Eigen::Vector3d a = P.Rest.row(P.Triangles(t, 0)), b = P.Rest.row(P.Triangles(t, 1)),
                          c = P.Rest.row(P.Triangles(t, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double squares = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
    needles.SmallestArea = std::min(needles.SmallestArea, area);
    needles.Count += 4.0 * std::sqrt(3.0) * area < NeedleQuality * squares ? 1 : 0;
  }
  return needles;
}

double SeparationRatio(const Problem& P, const Eigen::VectorXd& u)
{
  double plus = 0.0, minus = 0.0;
  for (int i : P.PlusBand)
  {
    plus += P.Rest(i, 0) + u[3 * i];
  }
  for (int i : P.MinusBand)
  {
    minus += P.Rest(i, 0) + u[3 * i];
  }
  return (plus / P.PlusBand.size() - minus / P.MinusBand.size()) / P.RestSeparation;
}

/// Per-triangle principal stretches and the area-weighted percentile of the largest.
double StretchPercentile(const Problem& P, const Eigen::VectorXd& u, double percentile)
{
  std::vector<std::pair<double, double>> stretchArea(P.Triangles.rows());
  double totalArea = 0.0;
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    stretchArea[t] = { MembranePrincipalStretches(
                         P.Membranes[t], TriangleDisplacements(P, u, t))[0],
      P.Membranes[t].RestArea };
    totalArea += P.Membranes[t].RestArea;
  }
  std::sort(stretchArea.begin(), stretchArea.end());
  const double target = percentile / 100.0 * totalArea;
  double accumulated = 0.0;
  for (const auto& sa : stretchArea)
  {
    accumulated += sa.second;
    if (accumulated >= target)
    {
      return sa.first;
    }
  }
  return stretchArea.back().first;
}

/// Conjugate gradients on A x = b (multiply(x, y) sets y = A x) with a symmetric positive
/// definite preconditioner (precondition(r, z) sets z). Returns false on breakdown (A not
/// positive definite along a search direction) or when the relative residual tolerance is not
/// met in time.
template <class Operator, class Preconditioner>
bool PreconditionedConjugateGradient(const Operator& multiply, const Preconditioner& precondition,
  const Eigen::VectorXd& b, double tolerance, int maximumIterations, Eigen::VectorXd& x,
  int& iterations)
{
  iterations = 0;
  const double target = tolerance * b.norm();
  precondition(b, x);
  Eigen::VectorXd Ap(b.size());
  multiply(x, Ap);
  Eigen::VectorXd r = b - Ap;
  if (r.norm() <= target)
  {
    return true;
  }
  // The work vectors live through the whole solve: a fresh vector per iteration would cost a
  // page fault per 4 KB (on 1M points, a fifth of the solve went to the kernel).
  Eigen::VectorXd z(b.size());
  precondition(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  for (iterations = 1; iterations <= maximumIterations; ++iterations)
  {
    multiply(p, Ap);
    const double pAp = p.dot(Ap);
    if (!(pAp > 0.0))
    {
      return false;
    }
    const double step = rz / pAp;
    x += step * p;
    r -= step * Ap;
    if (r.norm() <= target)
    {
      // The updated residual drifts from b - A x on ill-conditioned systems: check the true one
      // and go on from it when it is not small enough yet.
      multiply(x, Ap);
      r = b - Ap;
      if (r.norm() <= target)
      {
        return true;
      }
    }
    precondition(r, z);
    const double rzNext = r.dot(z);
    p = z + (rzNext / rz) * p;
    rz = rzNext;
  }
  return false;
}

/// The prolongation of one level of the multilevel preconditioner from the next coarser level,
/// and the level's smoother blocks; a level passes its list on to the next finer one.
struct ProlongationLevel
{
  SparseMatrixType Prolongation; ///< this level's free dofs x the next coarser level's
  DofBlocks Blocks;              ///< of this level's free dofs, for the smoother
};

/// One smoothing level of the multilevel preconditioner: its matrix (the stiffness on the
/// finest level, a Galerkin product below), Chebyshev smoothing with 3x3 block Jacobi, and the
/// prolongation from the next coarser level. The products use the matrix in 3x3 blocks rounded
/// to single precision (BlockSymmetricMatrix), on padded vectors (three entries per block).
/// Single precision alone (scalar entries): on 100k points 0.90x the solve time per Newton
/// iteration (1.31 vs 1.46 s, 5 runs each), the same CG iteration counts. The block inverses
/// are single precision too, and each Chebyshev update is one pass over the blocks (on two
/// threads where the products are), as the whole smoother is bound by memory traffic.
struct SmoothingLevel
{
  ProlongationLevel Transfer;
  SparseMatrixType Restriction;        ///< the prolongation's transpose
  SparseMatrixType Galerkin;           ///< lower triangle, below the finest level
  const SparseMatrixType* A = nullptr; ///< the level's matrix (lower triangle)
  BlockSymmetricMatrix Blocks;         ///< A in blocks, single precision
  std::vector<float> BlockInverse;     ///< of A's diagonal blocks, 9 per block; zero where padded
  double LargestEigenvalue = 0.0;
  Eigen::VectorXd TopEigenvector;
  // Work vectors, kept so that no cycle allocates them again.
  mutable Eigen::VectorXd Direction, SmootherResidual, CycleResidual, PaddedResidual,
    PaddedSolution, Free;
  mutable Eigen::VectorXd CoarseResidual, CoarseCorrection, Correction;

  static constexpr int ChebyshevDegree = 3;
  static constexpr double ChebyshevRange = 30.0;

  void SetMatrix(const SparseMatrixType& matrix)
  {
    this->A = &matrix;
    if (this->Blocks.NumberOfDofs() != matrix.rows())
    {
      this->Blocks.SetPattern(matrix, this->Transfer.Blocks);
    }
    this->Blocks.SetValues(matrix);
    this->BlockInverse.resize(9 * static_cast<std::size_t>(this->Blocks.NumberOfBlocks()));
    for (int b = 0; b < this->Blocks.NumberOfBlocks(); ++b)
    {
      const Eigen::Matrix3d inverse = this->Blocks.DiagonalBlockInverse(b);
      for (int q = 0; q < 9; ++q)
      {
        this->BlockInverse[9 * static_cast<std::size_t>(b) + q] =
          static_cast<float>(inverse(q / 3, q % 3));
      }
    }
    this->EstimateLargestEigenvalue();
  }

  /// The next coarser level's Galerkin matrix P^T A P (lower triangle). With A = H + H^T, H the
  /// strict lower triangle plus half the diagonal, it is M + M^T with M = P^T H P: the products
  /// run on half of A's entries, and the whole A is never formed. Measured on 300k points (the
  /// 860k-dof level): 1.4 s against 2.2 s for P^T A P from the whole A, 350 MB less peak memory.
  SparseMatrixType CoarseMatrix() const
  {
    SparseMatrixType half = *this->A;
    for (Eigen::Index j = 0; j < half.outerSize(); ++j)
    {
      for (SparseMatrixType::InnerIterator it(half, j); it; ++it)
      {
        if (it.row() == j)
        {
          it.valueRef() *= 0.5;
        }
      }
    }
    const SparseMatrixType m = this->Restriction * (half * this->Transfer.Prolongation);
    const SparseMatrixType sum = m + SparseMatrixType(m.transpose());
    return sum.triangularView<Eigen::Lower>();
  }

  /// d = keep d + scale D^-1 r, then z += d when z is given (padded vectors; keep == 0 sets d
  /// without reading it).
  void JacobiUpdate(const Eigen::VectorXd& r, double keep, double scale, Eigen::VectorXd& d,
    Eigen::VectorXd* z) const
  {
    const float* inverse = this->BlockInverse.data();
    const double* rp = r.data();
    double* dp = d.data();
    double* zp = z ? z->data() : nullptr;
    auto blocks = [=](int first, int last)
    {
      for (int b = first; b < last; ++b)
      {
        const float* m = inverse + 9 * static_cast<std::size_t>(b);
        const double* rb = rp + 3 * static_cast<std::size_t>(b);
        double* db = dp + 3 * static_cast<std::size_t>(b);
        const double j[3] = { m[0] * rb[0] + m[1] * rb[1] + m[2] * rb[2],
          m[3] * rb[0] + m[4] * rb[1] + m[5] * rb[2], m[6] * rb[0] + m[7] * rb[1] + m[8] * rb[2] };
        for (int q = 0; q < 3; ++q)
        {
          db[q] = (keep == 0.0 ? 0.0 : keep * db[q]) + scale * j[q];
        }
        if (zp)
        {
          double* zb = zp + 3 * static_cast<std::size_t>(b);
          zb[0] += db[0];
          zb[1] += db[1];
          zb[2] += db[2];
        }
      }
    };
    ParallelFor(0, this->Blocks.NumberOfBlocks(), this->Blocks.IsThreaded() ? 2 : 1, blocks);
  }

  /// Power iteration for the largest eigenvalue of D^-1 A: 30 iterations from a rough start,
  /// then (the next Newton iterations' matrices differ little) 10 from the last eigenvector.
  void EstimateLargestEigenvalue()
  {
    Eigen::VectorXd& x = this->TopEigenvector;
    int iterations = 10;
    if (x.size() != 3 * static_cast<Eigen::Index>(this->Blocks.NumberOfBlocks()))
    {
      Eigen::VectorXd start(this->A->rows());
      for (Eigen::Index i = 0; i < start.size(); ++i)
      {
        // Deterministic and rough (all frequencies present), so the iteration finds the top.
        start[i] =
          static_cast<double>((static_cast<unsigned long long>(i) * 2654435761ULL) % 1000ULL) /
            1000.0 -
          0.5;
      }
      this->Blocks.Pad(start, x);
      iterations = 30;
    }
    double lambda = 0.0;
    Eigen::VectorXd y(x.size()), z(x.size());
    for (int k = 0; k < iterations; ++k)
    {
      y.setZero();
      this->Blocks.SubtractProduct(-x, y);
      this->JacobiUpdate(y, 0.0, 1.0, z, nullptr);
      lambda = z.norm() / x.norm();
      x = z / z.norm();
    }
    this->LargestEigenvalue = lambda;
  }

  /// z += Chebyshev smoothing of the residual r (padded vectors).
  void Smooth(const Eigen::VectorXd& r, Eigen::VectorXd& z) const
  {
    const double upper = 1.2 * this->LargestEigenvalue, lower = upper / ChebyshevRange;
    const double theta = 0.5 * (upper + lower), delta = 0.5 * (upper - lower),
                 sigma = theta / delta;
    double rhoOld = 1.0 / sigma;
    Eigen::VectorXd& d = this->Direction;
    d.resize(r.size());
    this->JacobiUpdate(r, 0.0, 1.0 / theta, d, &z);
    Eigen::VectorXd& residual = this->SmootherResidual;
    residual = r;
    for (int k = 1; k < ChebyshevDegree; ++k)
    {
      this->Blocks.SubtractProduct(d, residual);
      const double rho = 1.0 / (2.0 * sigma - rhoOld);
      this->JacobiUpdate(residual, rho * rhoOld, 2.0 * rho / delta, d, &z);
      rhoOld = rho;
    }
  }
};

/// Multilevel preconditioner of a fine level's stiffness A for conjugate gradients, used where a
/// sparse Cholesky factor of A would not fit in memory or take too long (see the design note):
/// a symmetric V-cycle over the coarser simulation levels. On each level: Chebyshev smoothing
/// (degree 3 in D^-1 A over [lambda_max / 30, 1.2 lambda_max], D the 3x3 point blocks of A), a
/// coarse correction with the Galerkin matrix P^T A P (P: linear interpolation from the coarser
/// level's free dofs), the same smoothing again; the coarsest Galerkin matrix is solved with
/// CHOLMOD. Measured on a fold sheet (30k points over 3.8k, two levels): damped block Jacobi
/// needed 24-96 CG iterations per Newton iteration (and diverged above a relaxation of 0.3),
/// Chebyshev of degree 3 took 7-31; the coarser level's own stiffness instead of the Galerkin
/// matrix about 2.5 times as many. The Galerkin matrices are recomputed and the coarsest one
/// refactorized only after a solve that needed many iterations.
struct MultilevelPreconditioner
{
  std::vector<SmoothingLevel> Levels; ///< [0]: the fine level
  SparseMatrixType CoarsestMatrix;
  SparseCholesky Coarse;
  bool RefreshCoarse = true;
  int Factorizations = 0;
  double FactorizationSeconds = 0.0;

  /// CG iterations after which the next solve recomputes the coarse matrices.
  static constexpr int RefreshAfterIterations = 50;

  /// Prepares the smoothers for the matrix (and the coarse levels when due); false when the
  /// coarsest Galerkin matrix is not positive definite.
  bool SetMatrix(const SparseMatrixType& matrix)
  {
    this->Levels[0].SetMatrix(matrix);
    if (this->RefreshCoarse)
    {
      const Clock::time_point t0 = Clock::now();
      for (std::size_t k = 1; k < this->Levels.size(); ++k)
      {
        this->Levels[k].Galerkin = this->Levels[k - 1].CoarseMatrix();
        this->Levels[k].SetMatrix(this->Levels[k].Galerkin);
      }
      this->CoarsestMatrix = this->Levels.back().CoarseMatrix();
      if (!this->Coarse.isAnalyzed())
      {
        this->Coarse.analyzePattern(this->CoarsestMatrix);
      }
      const bool ok = this->Coarse.factorize(this->CoarsestMatrix);
      ++this->Factorizations;
      this->FactorizationSeconds += SecondsSince(t0);
      this->RefreshCoarse = false;
      return ok;
    }
    return this->Coarse.isFactorized();
  }

  /// z = one V-cycle from level k on the residual r (free dofs of level k).
  void Cycle(std::size_t k, const Eigen::VectorXd& r, Eigen::VectorXd& z) const
  {
    if (k == this->Levels.size())
    {
      z = this->Coarse.solve(r);
      return;
    }
    const SmoothingLevel& level = this->Levels[k];
    Eigen::VectorXd& rp = level.PaddedResidual;
    Eigen::VectorXd& zp = level.PaddedSolution;
    Eigen::VectorXd& t = level.CycleResidual;
    level.Blocks.Pad(r, rp);
    zp.setZero(rp.size());
    level.Smooth(rp, zp);
    t = rp;
    level.Blocks.SubtractProduct(zp, t);
    level.Blocks.Unpad(t, level.Free);
    level.CoarseResidual.noalias() = level.Restriction * level.Free;
    this->Cycle(k + 1, level.CoarseResidual, level.CoarseCorrection);
    level.Correction.noalias() = level.Transfer.Prolongation * level.CoarseCorrection;
    for (Eigen::Index f = 0; f < level.Correction.size(); ++f)
    {
      zp[level.Blocks.PaddedIndex(static_cast<int>(f))] += level.Correction[f];
    }
    t = rp;
    level.Blocks.SubtractProduct(zp, t);
    level.Smooth(t, zp);
    level.Blocks.Unpad(zp, z);
  }

  void operator()(const Eigen::VectorXd& r, Eigen::VectorXd& z) const { this->Cycle(0, r, z); }
};

struct NewtonContext
{
  SparseCholesky* Cholesky = nullptr;
  MultilevelPreconditioner* Multilevel = nullptr; ///< when set, used instead of factorizations
  double Tolerance = 1e-8;
  int MaximumIterations = 50;
  double DampingFloor = 1e-12;
  double AdaptiveDamping = InitialDamping;
  bool ReuseFactorization = true;
  bool RefactorizeNext = false;
  const StretchProgressCallback* Progress = nullptr;
  double ProgressFraction = 0.0;
  std::vector<double> BaseValues;
  BendingAssembly Bending;  ///< work space of the assembly's bending terms
  Eigen::VectorXd Gradient; ///< at the returned state
  bool Aborted = false;
  bool BarrierBlocked = false; ///< the last failure was a line search stopped by the barrier
};

/// Newton-Raphson for one load step from u (constrained dofs already at their values).
bool SolveStep(Problem& P, NewtonContext& ctx, Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, StretchStepLog& log)
{
  const Clock::time_point stepStart = Clock::now();
  ctx.BaseValues.resize(P.Matrix.nonZeros());
  ctx.BarrierBlocked = false;
  std::vector<Eigen::Vector3d> referenceNormals(P.Triangles.rows());
  bool converged = false;
  // Exact element stiffnesses first (see the design note); projected ones when the exact
  // matrix is not positive definite. After such a failure the step stays projected until the
  // residual has dropped 10-fold (ExactRetryResidualDrop), then tries the exact matrix again
  // (quadratic end-game).
  double exactFailedAt = Infinity;
  bool projected = false; ///< since the exact matrix failed at exactFailedAt
  double residual = Infinity;
  bool lastStepNegligible = false;
  for (int iteration = 0;; ++iteration)
  {
    HessianMode mode = HessianMode::Exact;
    const Clock::time_point iterationStart = Clock::now();
    Clock::time_point t0 = iterationStart;
    if (projected)
    {
      // The retry rule must see this state's residual, not the last state's: the gradient first
      // (a fifth of the exact assembly's time). Measured on a 1M-point fold sheet: the rule had
      // kept the second Newton iteration projected at a residual 57 times below the failure's.
      Assemble(P, u, loadFraction, inertia, HessianMode::Exact, ctx.Gradient, nullptr, ctx.Bending);
      projected = FreePart(P, ctx.Gradient).norm() / LoadScale(P, ctx.Gradient, loadFraction) >=
        ExactRetryResidualDrop * exactFailedAt;
      mode = projected ? HessianMode::Projected : HessianMode::Exact;
    }
    const EnergyValue energy =
      Assemble(P, u, loadFraction, inertia, mode, ctx.Gradient, &ctx.BaseValues, ctx.Bending);
    log.AssemblySeconds += SecondsSince(t0);
    const Eigen::VectorXd g = FreePart(P, ctx.Gradient);
    residual = g.norm() / LoadScale(P, ctx.Gradient, loadFraction);
    log.ResidualHistory.push_back(residual);
    log.EnergyHistory.push_back(energy.Total);
    log.Iterations = iteration;
    log.Residual = residual;
    log.Energy = energy.Total;
    if (!std::isfinite(energy.Total))
    {
      break; // cannot happen from an accepted state; treated as failure
    }
    if (ctx.Progress && *ctx.Progress && !(*ctx.Progress)(ctx.ProgressFraction))
    {
      ctx.Aborted = true;
      break;
    }
    if (residual <= ctx.Tolerance)
    {
      converged = true;
      break;
    }
    // The force residual is a sum of element forces that cancel at equilibrium, so it cannot be
    // computed more finely than their round-off; on large noisy sheets that floor lies above
    // 1e-8 of the load (an 11k-point CT sheet: quadratic convergence to 9e-8, then 2-4e-8 for
    // 300 iterations while the steps' energy changes were 1e-21 of the energy). A residual near
    // the tolerance after a step that could not change the energy is that floor: converged.
    if (lastStepNegligible && residual <= RoundOffResidualFactor * ctx.Tolerance)
    {
      converged = true;
      log.RoundOffLimited = true;
      break;
    }
    if (iteration >= ctx.MaximumIterations)
    {
      break;
    }
    t0 = Clock::now();
    for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
    {
      referenceNormals[t] = TriangleNormal(P, u, t);
    }
    log.LineSearchSeconds += SecondsSince(t0);

    bool stepped = false;
    int dampingIncreases = 0;
    log.StepLengthHistory.push_back(0.0);
    log.DampingHistory.push_back(0.0);
    log.KrylovHistory.push_back(0);
    log.ProjectedHistory.push_back(0);
    log.IterationSecondsHistory.push_back(0.0);
    while (!stepped && ctx.AdaptiveDamping <= MaximumDamping)
    {
      // Near the solution the damping falls with the squared residual; once this iteration had
      // to raise it, the raised value applies.
      const double eps = dampingIncreases == 0
        ? std::max(ctx.DampingFloor, std::min(ctx.AdaptiveDamping, residual * residual))
        : std::max(ctx.DampingFloor, ctx.AdaptiveDamping);
      log.DampingHistory.back() = eps;
      double* values = P.Matrix.valuePtr();
      std::copy(ctx.BaseValues.begin(), ctx.BaseValues.end(), values);
      for (int c = 0; c < P.NumberOfFree; ++c)
      {
        values[P.DiagonalSlot[c]] += eps * P.DampingDiagonal[c];
      }
      // A factorization of an earlier matrix as preconditioner of conjugate gradients first
      // (cheap when the stiffness changed little), a fresh factorization otherwise.
      Eigen::VectorXd dx;
      bool haveDirection = false;
      // Inexact Newton: the linear residual relative to the force residual, min(MaximumForcing,
      // r), keeps the convergence quadratic; near the end the step need only bring the force
      // residual below the tolerance, so no linear solve is asked for more than a tenth of it.
      const double krylovTolerance =
        std::max(std::min(ctx.Multilevel ? MaximumForcing : MaximumReuseForcing, residual),
          0.1 * ctx.Tolerance / residual);
      bool solveFailed = false;
      auto multiply = [&P](const Eigen::VectorXd& x, Eigen::VectorXd& y)
      { P.Product.Multiply(P.Matrix, x, y); };
      if (ctx.Multilevel)
      {
        t0 = Clock::now();
        int krylov = 0;
        const int factorizationsBefore = ctx.Multilevel->Factorizations;
        const double factorizationSecondsBefore = ctx.Multilevel->FactorizationSeconds;
        if (ctx.Multilevel->SetMatrix(P.Matrix))
        {
          haveDirection = PreconditionedConjugateGradient(multiply, *ctx.Multilevel, -g,
            krylovTolerance, MaximumMultilevelIterations, dx, krylov);
          haveDirection = haveDirection && g.dot(dx) < 0.0;
        }
        const double coarseSeconds =
          ctx.Multilevel->FactorizationSeconds - factorizationSecondsBefore;
        log.FactorizationSeconds += coarseSeconds;
        log.SolveSeconds += SecondsSince(t0) - coarseSeconds;
        log.KrylovIterations += krylov;
        log.KrylovHistory.back() += krylov;
        log.CoarseFactorizations += ctx.Multilevel->Factorizations - factorizationsBefore;
        log.PreconditionerLevels = static_cast<int>(ctx.Multilevel->Levels.size());
        ctx.Multilevel->RefreshCoarse = krylov > MultilevelPreconditioner::RefreshAfterIterations;
        // A breakdown means the matrix is not positive definite, as a failed factorization.
        solveFailed = !haveDirection;
      }
      else
      {
        if (ctx.ReuseFactorization && ctx.Cholesky->isFactorized() && !ctx.RefactorizeNext)
        {
          t0 = Clock::now();
          int krylov = 0;
          haveDirection = PreconditionedConjugateGradient(
            multiply,
            [&ctx](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = ctx.Cholesky->solve(r); },
            -g, krylovTolerance, MaximumKrylovIterations, dx, krylov);
          haveDirection = haveDirection && g.dot(dx) < 0.0;
          log.SolveSeconds += SecondsSince(t0);
          log.KrylovIterations += krylov;
          log.KrylovHistory.back() += krylov;
          log.ReusedFactorizations += haveDirection ? 1 : 0;
          ctx.RefactorizeNext = !haveDirection || krylov > MaximumKrylovIterations / 2;
        }
        if (!haveDirection)
        {
          t0 = Clock::now();
          const bool factorized = ctx.Cholesky->factorize(P.Matrix);
          log.FactorizationSeconds += SecondsSince(t0);
          ++log.Factorizations;
          ctx.RefactorizeNext = false;
          solveFailed = !factorized;
          if (factorized)
          {
            t0 = Clock::now();
            dx = ctx.Cholesky->solve(-g);
            log.SolveSeconds += SecondsSince(t0);
          }
        }
      }
      if (solveFailed)
      {
        ++log.FactorizationFailures;
        if (mode == HessianMode::Exact)
        {
          mode = HessianMode::Projected;
          exactFailedAt = residual;
          projected = true;
          t0 = Clock::now();
          Eigen::VectorXd unusedGradient;
          Assemble(P, u, loadFraction, inertia, mode, unusedGradient, &ctx.BaseValues, ctx.Bending);
          log.AssemblySeconds += SecondsSince(t0);
          continue;
        }
        ctx.AdaptiveDamping = std::max(10.0 * ctx.AdaptiveDamping, 1e-6);
        ++dampingIncreases;
        ++log.DampingIncreases;
        continue;
      }

      t0 = Clock::now();
      const double slope = g.dot(dx);
      const double terms =
        static_cast<double>(P.Triangles.rows() + (P.Rigidity > 0.0 ? P.Hinges.size() : 0));
      const double roundOff =
        EnergyRoundOff * std::sqrt(std::max(1.0, terms / EnergyRoundOffTerms));
      lastStepNegligible = -slope <= NegligibleSlopeFactor * roundOff * energy.Magnitude;
      Eigen::VectorXd trial = u;
      double alpha = 1.0;
      bool accepted = false;
      bool barrier = false;
      for (int ls = 0; ls < 40 && slope < 0.0; ++ls, alpha *= 0.5)
      {
        for (std::size_t d = 0; d < P.FreeIndex.size(); ++d)
        {
          if (P.FreeIndex[d] >= 0)
          {
            trial[d] = u[d] + alpha * dx[P.FreeIndex[d]];
          }
        }
        const EnergyValue e = EvaluatePotential(P, trial, loadFraction, inertia, &referenceNormals);
        if (!std::isfinite(e.Total))
        {
          barrier = true;
          ++log.LineSearchBacktracks;
          continue;
        }
        if (e.Total <=
          energy.Total + 1e-4 * alpha * slope + roundOff * std::max(energy.Magnitude, e.Magnitude))
        {
          accepted = true;
          break;
        }
        ++log.LineSearchBacktracks;
      }
      log.LineSearchSeconds += SecondsSince(t0);
      if (!accepted)
      {
        ctx.BarrierBlocked = barrier;
        ctx.AdaptiveDamping = std::max(10.0 * ctx.AdaptiveDamping, 1e-6);
        ++dampingIncreases;
        ++log.DampingIncreases;
        continue;
      }
      u.swap(trial);
      log.StepLengthHistory.back() = alpha;
      log.ProjectedIterations += mode == HessianMode::Projected ? 1 : 0;
      log.ProjectedHistory.back() = mode == HessianMode::Projected ? 1 : 0;
      if (alpha == 1.0)
      {
        ctx.AdaptiveDamping = std::max(ctx.DampingFloor, 0.1 * ctx.AdaptiveDamping);
      }
      else if (alpha < 0.125)
      {
        ctx.AdaptiveDamping *= 4.0;
      }
      stepped = true;
    }
    log.IterationSecondsHistory.back() = SecondsSince(iterationStart);
    if (!stepped)
    {
      break;
    }
  }
  log.Converged = converged;
  log.TotalSeconds = SecondsSince(stepStart);
  return converged;
}

/// Builds the problem; returns an empty string or the user-facing reason it cannot be built.
std::string BuildProblem(
  const TriangleMesh& mesh, const QuasistaticStretchOptions& o, double bandShift, Problem& P)
{
  std::ostringstream msg;
  P.NumberOfPoints = static_cast<int>(mesh.NumberOfPoints());
  const int n = P.NumberOfPoints;
  P.Triangles = mesh.Triangles;
  P.Mode = o.LoadMode;
  const Eigen::Vector3d axis = o.Axis.normalized();
  P.Rotation =
    Eigen::Quaterniond::FromTwoVectors(axis, Eigen::Vector3d::UnitX()).toRotationMatrix();
  P.Rest = mesh.Points * P.Rotation.transpose();
  P.Material = MembraneMaterial::FromYoungPoisson(
    o.YoungModulus * PascalToNewtonPerSquareMillimetre, o.PoissonRatio, o.Thickness);
  P.Rigidity = BendingRigidityFromLength(P.Material.Mu, o.Thickness, o.BendingLength);

  // Triangles: zero area and duplicates.
  const Eigen::Index nt = mesh.NumberOfTriangles();
  P.Membranes.resize(nt);
  double totalArea = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    totalArea += TriangleArea(mesh, t);
  }
  const double minArea = 1e-10 * totalArea / nt;
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    P.Membranes[t] = MakeMembraneElement(P.Rest.row(P.Triangles(t, 0)).transpose(),
      P.Rest.row(P.Triangles(t, 1)).transpose(), P.Rest.row(P.Triangles(t, 2)).transpose());
    if (!(P.Membranes[t].RestArea > minArea))
    {
      msg << "triangle " << t << " has zero area (" << P.Membranes[t].RestArea
          << " mm^2): remove degenerate triangles first (e.g. Clean with a small tolerance)";
      return msg.str();
    }
  }
  {
    std::vector<std::pair<std::array<int, 3>, int>> sorted(nt);
    for (Eigen::Index t = 0; t < nt; ++t)
    {
      std::array<int, 3> v = { P.Triangles(t, 0), P.Triangles(t, 1), P.Triangles(t, 2) };
      std::sort(v.begin(), v.end());
      sorted[t] = { v, static_cast<int>(t) };
    }
    std::sort(sorted.begin(), sorted.end());
    for (Eigen::Index t = 1; t < nt; ++t)
    {
      if (sorted[t].first == sorted[t - 1].first)
      {
        msg << "triangles " << std::min(sorted[t - 1].second, sorted[t].second) << " and "
            << std::max(sorted[t - 1].second, sorted[t].second)
            << " use the same three points (duplicate triangles): remove duplicates first (e.g. "
               "Clean)";
        return msg.str();
      }
    }
  }
  EdgeAdjacency adjacency = BuildEdgeAdjacency(mesh);
  if (!adjacency.NonManifoldEdges.empty())
  {
    msg << "the mesh is non-manifold: edge (" << adjacency.NonManifoldEdges[0][0] << ", "
        << adjacency.NonManifoldEdges[0][1] << ") and " << adjacency.NonManifoldEdges.size() - 1
        << " other edges are shared by more than two triangles; repair the surface (e.g. extract a "
           "clean "
           "isosurface, or remove the extra triangles) before stretching";
    return msg.str();
  }
  P.Hinges = std::move(adjacency.Hinges);
  P.Bendings.resize(P.Hinges.size());
  for (std::size_t h = 0; h < P.Hinges.size(); ++h)
  {
    Matrix34d X;
    for (int k = 0; k < 4; ++k)
    {
      X.col(k) = P.Rest.row(P.Hinges[h].Vertices[k]).transpose();
    }
    P.Bendings[h] = MakeBendingElement(X);
  }

  // Lumped areas, referenced vertices, edge length.
  P.LumpedArea.setZero(n);
  std::vector<char> referenced(n, 0);
  double edgeSum = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    for (int a = 0; a < 3; ++a)
    {
      P.LumpedArea[P.Triangles(t, a)] += P.Membranes[t].RestArea / 3.0;
      referenced[P.Triangles(t, a)] = 1;
      edgeSum += (P.Rest.row(P.Triangles(t, a)) - P.Rest.row(P.Triangles(t, (a + 1) % 3))).norm();
    }
  }
  P.MeanEdgeLength = edgeSum / (3.0 * nt);

  // End bands.
  double lo = Infinity, hi = -Infinity;
  for (int i = 0; i < n; ++i)
  {
    if (referenced[i])
    {
      lo = std::min(lo, P.Rest(i, 0));
      hi = std::max(hi, P.Rest(i, 0));
    }
  }
  P.AxialExtent = hi - lo;
  // Relative to the edges: a flat sheet with the axis along its normal has an extent of
  // round-off (about 1e-15 mm), not zero.
  if (!(P.AxialExtent > 1e-6 * P.MeanEdgeLength))
  {
    msg << "the mesh has no extent along the stretch axis (" << P.AxialExtent
        << " mm; the axis is perpendicular to the surface): choose a Stretch Axis along the sheet";
    return msg.str();
  }
  if (!(2.0 * o.EndBandWidth < P.AxialExtent))
  {
    msg << "the end bands overlap: End Band Width " << o.EndBandWidth
        << " mm is at least half the mesh's extent (" << P.AxialExtent
        << " mm) along the axis; use a smaller End Band Width";
    return msg.str();
  }
  std::vector<signed char> band(n, 0);
  for (int i = 0; i < n; ++i)
  {
    if (!referenced[i])
    {
      continue;
    }
    if (P.Rest(i, 0) <= lo + o.EndBandWidth)
    {
      P.MinusBand.push_back(i);
      band[i] = -1;
    }
    else if (P.Rest(i, 0) >= hi - o.EndBandWidth)
    {
      P.PlusBand.push_back(i);
      band[i] = 1;
    }
  }
  for (int side = 0; side < 2; ++side)
  {
    const std::vector<int>& b = side ? P.PlusBand : P.MinusBand;
    if (b.size() < 3)
    {
      msg << "the end band at the " << (side ? "+" : "-") << "axis end holds " << b.size()
          << " point(s), at least 3 are needed to hold or pull it: increase End Band Width (now "
          << o.EndBandWidth << " mm; mean edge length " << P.MeanEdgeLength << " mm)";
      return msg.str();
    }
  }
  double plus = 0.0, minus = 0.0;
  for (int i : P.PlusBand)
  {
    plus += P.Rest(i, 0);
  }
  for (int i : P.MinusBand)
  {
    minus += P.Rest(i, 0);
  }
  P.RestSeparation = plus / P.PlusBand.size() - minus / P.MinusBand.size();
  P.CrossSectionWidth = totalArea / P.AxialExtent;
  P.TotalArea = totalArea;

  // Connected pieces must each reach both ends (otherwise a piece floats or runs away).
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](int i)
  {
    while (parent[i] != i)
    {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    for (int a = 1; a < 3; ++a)
    {
      parent[find(P.Triangles(t, a))] = find(P.Triangles(t, 0));
    }
  }
  std::vector<char> reachesMinus(n, 0), reachesPlus(n, 0);
  for (int i : P.MinusBand)
  {
    reachesMinus[find(i)] = 1;
  }
  for (int i : P.PlusBand)
  {
    reachesPlus[find(i)] = 1;
  }
  int pieces = 0;
  for (int i = 0; i < n; ++i)
  {
    pieces += referenced[i] && find(i) == i;
  }
  for (int i = 0; i < n; ++i)
  {
    const int root = find(i);
    if (referenced[i] && (!reachesMinus[root] || !reachesPlus[root]))
    {
      msg << "the mesh has " << pieces << " separate pieces and the piece containing point " << i
          << " does not reach "
          << (!reachesMinus[root] && !reachesPlus[root] ? "either end band" : "both end bands")
          << ", so nothing holds it: keep only the piece that spans the stretch axis (e.g. "
             "Connectivity, "
             "largest region) or widen the end bands";
      return msg.str();
    }
  }

  // Boundary conditions and loads.
  P.FreeIndex.assign(3 * n, 0);
  P.PrescribedAtFullLoad.setZero(3 * n);
  P.ForceAtFullLoad.setZero(3 * n);
  P.IsReactionDof.assign(3 * n, 0);
  auto constrain = [&P](int dof) { P.FreeIndex[dof] = -1; };
  for (int i = 0; i < n; ++i)
  {
    if (!referenced[i])
    {
      constrain(3 * i);
      constrain(3 * i + 1);
      constrain(3 * i + 2);
    }
  }
  if (o.LoadMode == StretchLoadMode::PrescribedStretch)
  {
    const double shift =
      std::isnan(bandShift) ? 0.5 * (o.StretchRatio - 1.0) * P.RestSeparation : bandShift;
    P.BandShift = shift;
    for (int i = 0; i < n; ++i)
    {
      if (band[i] != 0)
      {
        for (int c = 0; c < 3; ++c)
        {
          constrain(3 * i + c);
        }
        P.PrescribedAtFullLoad[3 * i] = band[i] * shift;
        P.IsReactionDof[3 * i] = 1;
      }
    }
  }
  else
  {
    double force = o.EndForce;
    if (force <= 0.0)
    {
      const double s = 1.0 + 2.0 * (o.StopStretch - 1.0);
      force = P.Material.Mu * o.Thickness * P.CrossSectionWidth * (s - 1.0 / s);
    }
    // Uniaxial estimate of the stretch this force gives a flat sheet of the same cross-section.
    const double q = force / (P.Material.Mu * o.Thickness * P.CrossSectionWidth);
    const double estimate = 0.5 * (q + std::sqrt(q * q + 4.0));
    if (!(estimate <= MaximumNominalStretch))
    {
      const double s = 3.0;
      msg << "the end force of " << force << " N would stretch a flat sheet of this cross-section ("
          << P.CrossSectionWidth << " mm wide, E = " << o.YoungModulus << " Pa, thickness "
          << o.Thickness << " mm) about " << estimate
          << " times, so its elements would degenerate: use an End Force below "
          << P.Material.Mu * o.Thickness * P.CrossSectionWidth * (s - 1.0 / s)
          << " N (a stretch of 3), or 0 for the automatic force";
      return msg.str();
    }
    P.TotalEndForceValue = force;
    for (int side = 0; side < 2; ++side)
    {
      const std::vector<int>& b = side ? P.PlusBand : P.MinusBand;
      double bandArea = 0.0;
      for (int i : b)
      {
        bandArea += P.LumpedArea[i];
      }
      for (int i : b)
      {
        // The clamp carries the sum; the share per vertex only matters for reporting.
        P.ForceAtFullLoad[3 * i] = (side ? 1.0 : -1.0) * force * P.LumpedArea[i] / bandArea;
        constrain(3 * i + 1);
        constrain(3 * i + 2);
      }
    }
    if (!o.Inertial)
    {
      // Pin the axial coordinate of the non-band vertex nearest the middle, one per piece.
      const double middle = 0.5 * (lo + hi);
      std::vector<int> pinned(n, -1);
      for (int i = 0; i < n; ++i)
      {
        if (!referenced[i] || band[i] != 0)
        {
          continue;
        }
        int& best = pinned[find(i)];
        if (best < 0 || std::abs(P.Rest(i, 0) - middle) < std::abs(P.Rest(best, 0) - middle))
        {
          best = i;
        }
      }
      for (int i = 0; i < n; ++i)
      {
        if (referenced[i] && find(i) == i)
        {
          if (pinned[i] < 0)
          {
            msg << "no point lies between the end bands of the piece containing point " << i
                << ": use a smaller End Band Width";
            return msg.str();
          }
          constrain(3 * pinned[i]);
        }
      }
      P.PinOf.assign(n, -1);
      for (int i = 0; i < n; ++i)
      {
        if (referenced[i])
        {
          P.PinOf[i] = pinned[find(i)];
        }
      }
    }
  }
  // Free numbering; in EndForces mode each band's axial dofs share one index (a rigid clamp
  // that slides along the axis), so the force needs no distribution over the band.
  P.NumberOfFree = 0;
  int clampIndex[2] = { -1, -1 };
  for (int i = 0; i < n; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      int& f = P.FreeIndex[3 * i + c];
      if (f < 0)
      {
        continue;
      }
      if (c == 0 && band[i] != 0 && o.LoadMode == StretchLoadMode::EndForces)
      {
        int& clamp = clampIndex[band[i] > 0 ? 1 : 0];
        if (clamp < 0)
        {
          clamp = P.NumberOfFree++;
        }
        f = clamp;
      }
      else
      {
        f = P.NumberOfFree++;
      }
    }
  }

  P.Mass = DensityToTonnePerCubicMillimetre * o.Density * o.Thickness * P.LumpedArea;
  P.DampingDiagonal.setZero(P.NumberOfFree);
  const double dampingScale = P.Material.Mu * o.Thickness / (P.MeanEdgeLength * P.MeanEdgeLength);
  for (int i = 0; i < n; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      const int f = P.FreeIndex[3 * i + c];
      if (f >= 0)
      {
        P.DampingDiagonal[f] += dampingScale * P.LumpedArea[i];
      }
    }
  }
  P.LoadScaleFloor =
    1e-3 * P.Material.Mu * o.Thickness * P.MeanEdgeLength * std::sqrt(static_cast<double>(n));
  BuildPattern(P);
  P.Product.SetPattern(P.Matrix);
  return std::string();
}

std::string ValidateOptions(const QuasistaticStretchOptions& o)
{
  std::ostringstream msg;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(o.YoungModulus > 0.0) || !finite(o.YoungModulus))
  {
    msg << "Young's modulus must be a positive number of Pa (got " << o.YoungModulus
        << "); the paper uses 50000";
  }
  else if (!(o.PoissonRatio >= 0.0 && o.PoissonRatio < 0.5))
  {
    msg << "Poisson's ratio must lie in [0, 0.5) (got " << o.PoissonRatio
        << "); the paper uses 1e-10";
  }
  else if (!(o.Thickness > 0.0) || !finite(o.Thickness))
  {
    msg << "the thickness must be a positive number of mm (got " << o.Thickness << ")";
  }
  else if (!(o.BendingLength >= 0.0) || !finite(o.BendingLength))
  {
    msg << "the bending length must be >= 0 mm (got " << o.BendingLength
        << "); 0.1 mm is the default";
  }
  else if (!o.Axis.allFinite() || !(o.Axis.norm() > 1e-12))
  {
    msg << "the stretch axis (" << o.Axis.transpose()
        << ") has zero length or is not finite: set Stretch Axis to "
        << "a nonzero direction, e.g. (1, 0, 0)";
  }
  else if (!(o.EndBandWidth > 0.0) || !finite(o.EndBandWidth))
  {
    msg << "the end band width must be a positive number of mm (got " << o.EndBandWidth
        << "), otherwise the end bands hold no points";
  }
  else if (o.LoadMode == StretchLoadMode::EndForces && !(o.EndForce >= 0.0 && finite(o.EndForce)))
  {
    msg << "the end force must be >= 0 N (got " << o.EndForce
        << "): the ends are pulled apart; use 0 for the automatic force";
  }
  else if (o.LoadMode == StretchLoadMode::PrescribedStretch && !(o.StretchRatio > 1.0))
  {
    msg << "the stretch ratio must be > 1 (got " << o.StretchRatio
        << "): a ratio <= 1 would compress the sheet and fold or invert its elements";
  }
  else if (o.LoadMode == StretchLoadMode::PrescribedStretch &&
    !(o.StretchRatio <= MaximumNominalStretch))
  {
    msg << "the stretch ratio " << o.StretchRatio
        << " is too large: elements would degenerate; use at most " << MaximumNominalStretch;
  }
  else if (o.NumberOfLoadSteps < 1 || o.NumberOfLoadSteps > 100000)
  {
    msg << "the number of load steps must lie in 1..100000 (got " << o.NumberOfLoadSteps << ")";
  }
  else if (o.AutomaticStop && !(o.StopStretch > 1.0 && finite(o.StopStretch)))
  {
    msg << "the stop stretch must be > 1 (got " << o.StopStretch << "); 1.01 is the default";
  }
  else if (o.AutomaticStop && !(o.StopPercentile > 0.0 && o.StopPercentile <= 100.0))
  {
    msg << "the stop percentile must lie in (0, 100] (got " << o.StopPercentile << ")";
  }
  else if (!(o.Tolerance > 0.0 && o.Tolerance < 1.0))
  {
    msg << "the tolerance must lie in (0, 1) (got " << o.Tolerance << "); 1e-8 is the default";
  }
  else if (o.MaximumNewtonIterations < 1)
  {
    msg << "the maximum number of Newton iterations must be >= 1 (got " << o.MaximumNewtonIterations
        << ")";
  }
  else if (!(o.DampingFloor >= 0.0 && o.DampingFloor < 1.0))
  {
    msg << "the damping floor must lie in [0, 1) (got " << o.DampingFloor << ")";
  }
  else if (o.MaximumStepRefinements < 0 || o.MaximumStepRefinements > 30)
  {
    msg << "the maximum number of step refinements must lie in 0..30 (got "
        << o.MaximumStepRefinements << ")";
  }
  else if (o.Inertial &&
    (!(o.Density > 0.0) || !finite(o.Density) || !(o.Duration > 0.0) || !finite(o.Duration)))
  {
    msg << "the inertial mode needs a positive density (got " << o.Density
        << " kg/m^3) and duration (got " << o.Duration << " s)";
  }
  return msg.str();
}

/// Principal stretches and energy density per triangle and averaged to the points.
void FillFieldOutputs(const Problem& P, const Eigen::VectorXd& u, QuasistaticStretchResult& result)
{
  const Eigen::Index nt = P.Triangles.rows();
  result.TriangleStretches.resize(nt, 2);
  result.TriangleEnergyDensity.resize(nt);
  result.PointStretches.setZero(P.NumberOfPoints, 2);
  result.PointEnergyDensity.setZero(P.NumberOfPoints);
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(P.NumberOfPoints);
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    const Eigen::Matrix3d ue = TriangleDisplacements(P, u, t);
    const Eigen::Vector2d s = MembranePrincipalStretches(P.Membranes[t], ue);
    const double density = MembraneEnergy(P.Membranes[t], P.Material, ue) /
      (P.Material.Thickness * P.Membranes[t].RestArea) / PascalToNewtonPerSquareMillimetre;
    result.TriangleStretches.row(t) = s.transpose();
    result.TriangleEnergyDensity[t] = density;
    for (int a = 0; a < 3; ++a)
    {
      const int v = P.Triangles(t, a);
      const double w = P.Membranes[t].RestArea;
      result.PointStretches.row(v) += w * s.transpose();
      result.PointEnergyDensity[v] += w * density;
      weight[v] += w;
    }
  }
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    if (weight[i] > 0.0)
    {
      result.PointStretches.row(i) /= weight[i];
      result.PointEnergyDensity[i] /= weight[i];
    }
    else
    {
      result.PointStretches.row(i).setOnes();
    }
  }
}

PointMatrix InputFramePositions(const Problem& P, const Eigen::VectorXd& u)
{
  const Eigen::Map<const PointMatrix> displacement(u.data(), P.NumberOfPoints, 3);
  return (P.Rest + displacement) * P.Rotation; // row vectors: x_input = R^T x_solver
}
} // namespace

const char* StretchStatusName(StretchStatus status)
{
  switch (status)
  {
    case StretchStatus::Ok:
      return "ok";
    case StretchStatus::UnconvergedStep:
      return "unconverged step";
    case StretchStatus::Aborted:
      return "aborted";
    case StretchStatus::Error:
      return "error";
  }
  return "error";
}

namespace
{
/// Coarser meshes have about this many times fewer points.
constexpr int CoarseningFactor = 6;
/// Largest typical (90th percentile) rest hinge angle of a coarse level, radians.
constexpr double MaximumCoarseHingeAngle = 0.17;

/// Settings of one level of the multilevel solve (see the design note).
struct LevelSettings
{
  int Depth = 0; ///< 0 = the caller's mesh
  /// PrescribedStretch: the band shift of the finest level (mm), so that every level pulls alike.
  double BandShift = std::numeric_limits<double>::quiet_NaN();
  /// Stop window above StopStretch, in units of (StopStretch - 1): stop at or above Low, re-solve
  /// when above High, aiming at Aim. A coarse level aims inside the finest level's window, so
  /// that the finer mesh's own statistic, which differs a little, usually lands in it at once.
  double StopLow = 0.0, StopAim = 0.0, StopHigh = 0.25;
  double FinestArea = 0.0; ///< rest area of the finest mesh (coarser levels)
};

/// What a finer level takes from a coarser one besides its result.
struct LevelOutcome
{
  double FinalDamping = InitialDamping;
  std::vector<int> FreeIndex; ///< the level's free dof numbering
  /// The levels of the level's multilevel preconditioner (empty when it was solved directly),
  /// finest first: a finer level's preconditioner continues with them.
  std::vector<ProlongationLevel> Hierarchy;
  std::vector<double> AcceptedLoads, AcceptedPercentiles, AcceptedSeparations;
};

/// The accepted state of a level.
struct LevelState
{
  Eigen::VectorXd U;
  double Lambda = 0.0;
  double Percentile = 1.0;
  int AcceptedSteps = 0;
};

/// The multilevel preconditioner of P's stiffness: this level over the coarser level, then the
/// coarser level's own preconditioner levels.
void MakeMultilevel(const Problem& P, const MeshCoarsening& coarsening, LevelOutcome& coarse,
  MultilevelPreconditioner& preconditioner)
{
  preconditioner.Levels.resize(1 + coarse.Hierarchy.size());
  ProlongationLevel& fine = preconditioner.Levels[0].Transfer;
  // A clamp's free dof stands for several vertices: its row is their mean.
  std::vector<int> rowCount(P.NumberOfFree, 0);
  for (int f : P.FreeIndex)
  {
    if (f >= 0)
    {
      ++rowCount[f];
    }
  }
  const int coarseFree = coarse.FreeIndex.empty()
    ? 0
    : 1 + *std::max_element(coarse.FreeIndex.begin(), coarse.FreeIndex.end());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(9 * static_cast<std::size_t>(P.NumberOfPoints));
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    const int host = coarsening.HostTriangle[i];
    const int self = coarsening.FineToCoarse[i];
    if (self < 0 && host < 0)
    {
      continue;
    }
    for (int c = 0; c < 3; ++c)
    {
      const int f = P.FreeIndex[3 * i + c];
      if (f < 0)
      {
        continue;
      }
      const double share = 1.0 / rowCount[f];
      for (int k = 0; k < (self >= 0 ? 1 : 3); ++k)
      {
        const int vertex = self >= 0 ? self : coarsening.Coarse.Triangles(host, k);
        const double weight = self >= 0 ? 1.0 : coarsening.Weights[i][k];
        const int g = coarse.FreeIndex[3 * vertex + c];
        if (g >= 0 && weight != 0.0)
        {
          entries.emplace_back(f, g, share * weight);
        }
      }
    }
  }
  fine.Prolongation.resize(P.NumberOfFree, coarseFree);
  fine.Prolongation.setFromTriplets(entries.begin(), entries.end());
  fine.Blocks = VertexDofBlocks(P.FreeIndex, P.NumberOfFree);
  for (std::size_t k = 0; k < coarse.Hierarchy.size(); ++k)
  {
    preconditioner.Levels[k + 1].Transfer = std::move(coarse.Hierarchy[k]);
  }
  coarse.Hierarchy.clear();
  for (SmoothingLevel& level : preconditioner.Levels)
  {
    level.Restriction = level.Transfer.Prolongation.transpose();
  }
}

/// The 90th percentile (by edge length) of the rest dihedral angles' magnitudes of a mesh.
double CoarseHingeAngle(const TriangleMesh& mesh)
{
  const EdgeAdjacency adjacency = BuildEdgeAdjacency(mesh);
  std::vector<std::pair<double, double>> angleLength;
  angleLength.reserve(adjacency.Hinges.size());
  double total = 0.0;
  for (const Hinge& h : adjacency.Hinges)
  {
    Matrix34d x;
    for (int k = 0; k < 4; ++k)
    {
      x.col(k) = mesh.Points.row(h.Vertices[k]).transpose();
    }
    const double length = (x.col(1) - x.col(0)).norm();
    angleLength.emplace_back(std::abs(DihedralAngle(x)), length);
    total += length;
  }
  std::sort(angleLength.begin(), angleLength.end());
  double accumulated = 0.0;
  for (const auto& al : angleLength)
  {
    accumulated += al.second;
    if (accumulated >= 0.9 * total)
    {
      return al.first;
    }
  }
  return angleLength.empty() ? 0.0 : angleLength.back().first;
}

/// u scaled along the axis about the midpoint of the two band centroids by ratio.
Eigen::VectorXd ScaledAlongAxis(const Problem& P, const Eigen::VectorXd& u, double ratio)
{
  double minusCentroid = 0.0, plusCentroid = 0.0;
  for (int i : P.MinusBand)
  {
    minusCentroid += P.Rest(i, 0) + u[3 * i];
  }
  for (int i : P.PlusBand)
  {
    plusCentroid += P.Rest(i, 0) + u[3 * i];
  }
  const double c = 0.5 * (minusCentroid / P.MinusBand.size() + plusCentroid / P.PlusBand.size());
  Eigen::VectorXd scaled = u;
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    const double x = P.Rest(i, 0) + u[3 * i];
    scaled[3 * i] = c + ratio * (x - c) - P.Rest(i, 0);
  }
  return scaled;
}

/// Displacement rows in the input frame as the solver's dof vector.
Eigen::VectorXd SolverFrameDisplacement(const Problem& P, const PointMatrix& inputFrame)
{
  const PointMatrix solverFrame = inputFrame * P.Rotation.transpose();
  Eigen::VectorXd u(3 * P.NumberOfPoints);
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    u.segment<3>(3 * i) = solverFrame.row(i).transpose();
  }
  return u;
}

/// Removes the axial rigid translation of each piece that its pinned vertex would not allow
/// (EndForces), so that constraining the pin does not move that one vertex alone.
void RemovePinnedTranslation(const Problem& P, Eigen::VectorXd& u)
{
  if (P.PinOf.empty())
  {
    return;
  }
  std::vector<double> shift(P.NumberOfPoints, 0.0);
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    shift[i] = P.PinOf[i] >= 0 ? u[3 * P.PinOf[i]] : 0.0;
  }
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    u[3 * i] -= shift[i];
  }
}

/// The load path on this mesh alone: uniform increments from rest with predictors, step
/// refinement and the stop rule (see the design note). Appends to result's log and time steps.
void RunContinuation(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx,
  const StretchProgressCallback& progress, QuasistaticStretchResult& result,
  std::ostringstream& note, LevelOutcome& outcome, LevelState& state)
{
  const int n = P.NumberOfPoints;
  Eigen::VectorXd uConverged = Eigen::VectorXd::Zero(3 * n), uPrevious = uConverged;
  Eigen::VectorXd velocity = Eigen::VectorXd::Zero(3 * n);
  double lambdaConverged = 0.0, lambdaPrevious = 0.0;
  double separationConverged = 1.0, separationPrevious = 1.0;
  double percentileConverged = 1.0;
  bool hasPrevious = false;
  const double increment = 1.0 / o.NumberOfLoadSteps;
  double currentIncrement = increment;
  int halvings = 0;
  int stopRefinements = 0;
  double overshootLambda = -1.0, overshootPercentile = 0.0;
  int acceptedSteps = 0;
  const double stopUnit = o.StopStretch - 1.0;
  const double stopAt = o.StopStretch + level.StopLow * stopUnit;
  const double stopAim = o.StopStretch + level.StopAim * stopUnit;
  if (o.StoreStepPoints)
  {
    result.StepPoints.push_back(mesh.Points);
    result.StepLoadFractions.push_back(0.0);
  }
  Eigen::VectorXd u;

  while (lambdaConverged < 1.0 - 1e-12)
  {
    double target = std::min(1.0, lambdaConverged + currentIncrement);
    if (overshootLambda > 0.0)
    {
      // Regula falsi between the last state below the stop threshold and the overshoot.
      const double f =
        (stopAim - percentileConverged) / (overshootPercentile - percentileConverged);
      target = stopRefinements < 4
        ? lambdaConverged + std::clamp(f, 0.05, 0.95) * (overshootLambda - lambdaConverged)
        : overshootLambda;
    }
    const double stepFraction = target - lambdaConverged;
    Inertia inertia;
    const Inertia* inertiaPtr = nullptr;
    if (o.Inertial)
    {
      inertia.TimeStep = o.Duration * stepFraction;
      inertia.Target = uConverged + inertia.TimeStep * velocity;
      inertiaPtr = &inertia;
    }

    // Predictors: previous state, secant, axial scaling (and the inertial target).
    std::vector<Eigen::VectorXd> candidates;
    candidates.push_back(uConverged);
    if (acceptedSteps == 0 && o.InitialDisplacement.rows() == n)
    {
      candidates.push_back(SolverFrameDisplacement(P, o.InitialDisplacement));
    }
    if (hasPrevious)
    {
      candidates.push_back(uConverged +
        (uConverged - uPrevious) * (stepFraction / (lambdaConverged - lambdaPrevious)));
    }
    {
      double ratio;
      if (o.LoadMode == StretchLoadMode::PrescribedStretch)
      {
        const double full = (o.StretchRatio - 1.0);
        ratio = (1.0 + target * full) / (1.0 + lambdaConverged * full);
      }
      else if (hasPrevious)
      {
        ratio = 1.0 +
          (separationConverged / separationPrevious - 1.0) * stepFraction /
            (lambdaConverged - lambdaPrevious);
      }
      else
      {
        const double q =
          target * P.TotalEndForceValue / (P.Material.Mu * o.Thickness * P.CrossSectionWidth);
        ratio = 0.5 * (q + std::sqrt(q * q + 4.0));
      }
      candidates.push_back(ScaledAlongAxis(P, uConverged, ratio));
    }
    if (o.Inertial)
    {
      candidates.push_back(inertia.Target);
    }
    double bestEnergy = Infinity;
    for (Eigen::VectorXd& candidate : candidates)
    {
      SetConstrained(P, candidate, target);
      const double e = EvaluatePotential(P, candidate, target, inertiaPtr, nullptr).Total;
      if (e < bestEnergy || u.size() == 0)
      {
        bestEnergy = e;
        u = candidate;
      }
    }
    if (!std::isfinite(bestEnergy))
    {
      u = candidates.front();
    }

    StretchStepLog log;
    log.Step = acceptedSteps + 1;
    log.Level = level.Depth;
    log.LoadFraction = target;
    ctx.ProgressFraction = lambdaConverged;
    bool converged = std::isfinite(bestEnergy) && SolveStep(P, ctx, u, target, inertiaPtr, log);
    log.SeparationRatio = SeparationRatio(P, u);
    log.EndForce = EndForce(P, ctx.Gradient, target);
    if (ctx.Aborted)
    {
      result.Log.push_back(log);
      result.Status = StretchStatus::Aborted;
      note << "aborted at load fraction " << lambdaConverged
           << "; the output is the last converged step";
      break;
    }
    if (!converged)
    {
      result.Log.push_back(log);
      if (halvings < o.MaximumStepRefinements)
      {
        // The failed attempt may have raised the damping to its limit, where the next one
        // could not take a single step.
        ctx.AdaptiveDamping = InitialDamping;
        ++halvings;
        currentIncrement = 0.5 * stepFraction;
        overshootLambda = -1.0;
        continue;
      }
      result.Status = StretchStatus::UnconvergedStep;
      note << "load step " << log.Step << " (load fraction " << target
           << ") did not converge after " << o.MaximumStepRefinements
           << " step refinements (relative residual " << log.Residual << "); ";
      if (ctx.BarrierBlocked || !std::isfinite(bestEnergy))
      {
        note << "triangles collapse or flip at this load, which is too large for this mesh; ";
      }
      if (P.Rigidity == 0.0)
      {
        note << "a pure membrane (bending length 0) has no stiffness against unfolding a fold, so "
                "use a "
                "bending length > 0 (e.g. 0.1 mm); ";
      }
      const NeedleCount needles = CountNeedleTriangles(P);
      if (needles.Count > 0)
      {
        note
          << "the mesh has " << needles.Count << " needle triangle(s) (quality below "
          << NeedleQuality << ", the smallest " << needles.SmallestArea
          << " mm^2), on which Newton's iterations stall: collapse "
             "their short edges (Colon Lumen Surface's Minimum Edge Length does for CT surfaces); ";
      }
      note << "the output is the last converged step (load fraction " << lambdaConverged
           << "). Try more load steps, a lower load, a larger bending length or a cleaner mesh";
      break;
    }
    log.StretchPercentile = StretchPercentile(P, u, o.AutomaticStop ? o.StopPercentile : 50.0);
    bool stop = false;
    if (o.AutomaticStop && log.StretchPercentile >= stopAt)
    {
      const bool overshoot = log.StretchPercentile - o.StopStretch > level.StopHigh * stopUnit;
      if (!o.Inertial && overshoot && stopRefinements < 4 && stepFraction > 1e-9)
      {
        // Too far past the threshold: retry closer to it from the last state below it.
        result.Log.push_back(log);
        overshootLambda = target;
        overshootPercentile = log.StretchPercentile;
        ++stopRefinements;
        continue;
      }
      stop = true;
    }
    log.Accepted = true;
    result.Log.push_back(log);
    ++acceptedSteps;
    outcome.AcceptedLoads.push_back(target);
    outcome.AcceptedPercentiles.push_back(log.StretchPercentile);
    outcome.AcceptedSeparations.push_back(log.SeparationRatio);
    if (o.Inertial)
    {
      velocity = (u - uConverged) / inertia.TimeStep;
    }
    uPrevious = uConverged;
    lambdaPrevious = lambdaConverged;
    separationPrevious = separationConverged;
    uConverged = u;
    lambdaConverged = target;
    separationConverged = log.SeparationRatio;
    percentileConverged = log.StretchPercentile;
    hasPrevious = true;
    if (overshootLambda > 0.0 && lambdaConverged >= overshootLambda - 1e-15)
    {
      overshootLambda = -1.0;
    }
    if (halvings > 0 && overshootLambda < 0.0)
    {
      --halvings;
      currentIncrement = std::min(increment, 2.0 * stepFraction);
    }
    else if (overshootLambda < 0.0)
    {
      currentIncrement = increment;
    }
    if (o.StoreStepPoints)
    {
      result.StepPoints.push_back(InputFramePositions(P, uConverged));
      result.StepLoadFractions.push_back(lambdaConverged);
    }
    if (progress && !progress(lambdaConverged))
    {
      result.Status = StretchStatus::Aborted;
      note << "aborted at load fraction " << lambdaConverged;
      break;
    }
    if (stop)
    {
      result.StoppedAutomatically = true;
      break;
    }
  }
  state.U = uConverged;
  state.Lambda = lambdaConverged;
  state.Percentile = percentileConverged;
  state.AcceptedSteps = acceptedSteps;
}

/// This level's final state, solved from the coarser level's carried over, then the load moved
/// (secant steps) until this mesh's own stop statistic lies in the stop window. Returns false
/// when the first solve fails (the caller then runs the continuation on this mesh).
bool SolveFromCoarser(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, Problem& P, NewtonContext& ctx, const MeshCoarsening& coarsening,
  const QuasistaticStretchResult& coarse, const LevelOutcome& coarseOutcome,
  QuasistaticStretchResult& result, LevelOutcome& outcome, LevelState& state)
{
  const std::size_t coarseSteps = coarseOutcome.AcceptedLoads.size();
  double lambda = coarseOutcome.AcceptedLoads.back();
  const double statisticPercentile = o.AutomaticStop ? o.StopPercentile : 50.0;
  const std::size_t firstLog = result.Log.size();

  auto solveAt = [&](double target, Eigen::VectorXd& x)
  {
    StretchStepLog log;
    log.Level = level.Depth;
    log.LoadFraction = target;
    ctx.ProgressFraction = target;
    SetConstrained(P, x, target);
    const bool ok = std::isfinite(EvaluatePotential(P, x, target, nullptr, nullptr).Total) &&
      SolveStep(P, ctx, x, target, nullptr, log);
    log.SeparationRatio = SeparationRatio(P, x);
    log.EndForce = EndForce(P, ctx.Gradient, target);
    if (ok)
    {
      log.StretchPercentile = StretchPercentile(P, x, statisticPercentile);
    }
    result.Log.push_back(log);
    return ok;
  };

  Eigen::VectorXd x =
    SolverFrameDisplacement(P, ProlongDisplacement(coarsening, mesh.Points, coarse.Displacement));
  RemovePinnedTranslation(P, x);
  ctx.AdaptiveDamping = std::max(ctx.DampingFloor, coarseOutcome.FinalDamping);
  if (!solveAt(lambda, x))
  {
    return false;
  }
  std::size_t acceptedLog = result.Log.size() - 1;
  double percentile = result.Log.back().StretchPercentile;
  double separation = result.Log.back().SeparationRatio;

  if (o.AutomaticStop && !o.Inertial)
  {
    const double unit = o.StopStretch - 1.0;
    const double low = o.StopStretch + level.StopLow * unit,
                 high = o.StopStretch + level.StopHigh * unit;
    const double aim = o.StopStretch + 0.5 * (level.StopLow + level.StopHigh) * unit;
    // Slopes per load fraction of the statistic and of the separation: the coarser level's last
    // two accepted steps at first, then this level's own secant.
    double slope = lambda > 0.0 ? (percentile - 1.0) / lambda : 0.0;
    double separationSlope = lambda > 0.0 ? (separation - 1.0) / lambda : 0.0;
    if (coarseSteps >= 2)
    {
      const double dl =
        coarseOutcome.AcceptedLoads[coarseSteps - 1] - coarseOutcome.AcceptedLoads[coarseSteps - 2];
      slope = (coarseOutcome.AcceptedPercentiles[coarseSteps - 1] -
                coarseOutcome.AcceptedPercentiles[coarseSteps - 2]) /
        dl;
      separationSlope = (coarseOutcome.AcceptedSeparations[coarseSteps - 1] -
                          coarseOutcome.AcceptedSeparations[coarseSteps - 2]) /
        dl;
    }
    for (int attempt = 0; attempt < 4; ++attempt)
    {
      const bool below = percentile<low, above = percentile> high;
      if ((!below && !above) || (below && lambda >= 1.0 - 1e-12) || !(slope > 0.0))
      {
        break;
      }
      const double next = std::clamp(lambda + (aim - percentile) / slope, 0.5 * lambda, 1.0);
      // Predictors: the current state and the current state scaled to the expected separation.
      Eigen::VectorXd candidates[2] = { x,
        ScaledAlongAxis(P, x, 1.0 + separationSlope * (next - lambda) / separation) };
      double bestEnergy = Infinity;
      Eigen::VectorXd y;
      for (Eigen::VectorXd& candidate : candidates)
      {
        SetConstrained(P, candidate, next);
        const double e = EvaluatePotential(P, candidate, next, nullptr, nullptr).Total;
        if (e < bestEnergy || y.size() == 0)
        {
          bestEnergy = e;
          y = candidate;
        }
      }
      if (!solveAt(next, y))
      {
        break; // keep the last converged state
      }
      const double newPercentile = result.Log.back().StretchPercentile;
      const double newSeparation = result.Log.back().SeparationRatio;
      if (next != lambda && (newPercentile - percentile) / (next - lambda) > 0.0)
      {
        slope = (newPercentile - percentile) / (next - lambda);
        separationSlope = (newSeparation - separation) / (next - lambda);
      }
      x.swap(y);
      lambda = next;
      percentile = newPercentile;
      separation = newSeparation;
      acceptedLog = result.Log.size() - 1;
    }
    result.StoppedAutomatically = percentile >= low;
  }

  // Time steps: the coarser level's accepted states below the final load, carried over, then
  // this level's final state.
  std::size_t kept = 0;
  while (kept + 1 < coarseSteps && coarseOutcome.AcceptedLoads[kept] < lambda - 1e-12)
  {
    ++kept;
  }
  if (o.StoreStepPoints)
  {
    result.StepPoints.assign(1, mesh.Points);
    result.StepLoadFractions.assign(1, 0.0);
    for (std::size_t k = 1; k <= kept && k < coarse.StepPoints.size(); ++k)
    {
      const PointMatrix coarseDisplacement = coarse.StepPoints[k] - coarsening.Coarse.Points;
      result.StepPoints.push_back(
        mesh.Points + ProlongDisplacement(coarsening, mesh.Points, coarseDisplacement));
      result.StepLoadFractions.push_back(coarse.StepLoadFractions[k]);
    }
    result.StepPoints.push_back(InputFramePositions(P, x));
    result.StepLoadFractions.push_back(lambda);
  }
  for (std::size_t r = 0; r < firstLog; ++r)
  {
    if (result.Log[r].Level == level.Depth + 1 && result.Log[r].Step > static_cast<int>(kept))
    {
      result.Log[r].Accepted = false; // superseded by this level's solve
    }
  }
  for (std::size_t r = firstLog; r < result.Log.size(); ++r)
  {
    result.Log[r].Step = static_cast<int>(kept) + 1;
  }
  result.Log[acceptedLog].Accepted = true;

  for (std::size_t k = 0; k < kept; ++k)
  {
    outcome.AcceptedLoads.push_back(coarseOutcome.AcceptedLoads[k]);
    outcome.AcceptedPercentiles.push_back(coarseOutcome.AcceptedPercentiles[k]);
    outcome.AcceptedSeparations.push_back(coarseOutcome.AcceptedSeparations[k]);
  }
  outcome.AcceptedLoads.push_back(lambda);
  outcome.AcceptedPercentiles.push_back(percentile);
  outcome.AcceptedSeparations.push_back(separation);
  state.U = x;
  state.Lambda = lambda;
  state.Percentile = percentile;
  state.AcceptedSteps = static_cast<int>(kept) + 1;
  return true;
}

/// One level: the coarser levels first (recursively) when the mesh is large enough, then this
/// mesh's final state from theirs, or the whole load path on this mesh.
QuasistaticStretchResult RunLevel(const TriangleMesh& mesh, const QuasistaticStretchOptions& o,
  const LevelSettings& level, const StretchProgressCallback& progress, LevelOutcome& outcome)
{
  const Clock::time_point runStart = Clock::now();
  QuasistaticStretchResult result;
  result.Status = StretchStatus::Error;
  const MeshCheck check = ValidateTriangleMesh(mesh, 0.0, false);
  if (!check.Ok)
  {
    result.Message = "cannot stretch this mesh: " + check.Problem;
    return result;
  }
  std::string problemText = ValidateOptions(o);
  Problem P;
  if (problemText.empty())
  {
    problemText = BuildProblem(mesh, o, level.BandShift, P);
  }
  if (!problemText.empty())
  {
    result.Message = "cannot stretch this mesh: " + problemText;
    return result;
  }
  result.BendingRigidity = P.Rigidity;
  result.TotalEndForce = o.LoadMode == StretchLoadMode::EndForces ? P.TotalEndForceValue : 0.0;
  result.NumberOfFreeDofs = P.NumberOfFree;
  result.MatrixNonZeros = P.Matrix.nonZeros();
  result.LevelPoints.assign(1, mesh.NumberOfPoints());
  std::ostringstream note;

  // The coarser levels.
  const long long referencedPoints = static_cast<long long>(std::count_if(P.LumpedArea.data(),
    P.LumpedArea.data() + P.NumberOfPoints, [](double area) { return area > 0.0; }));
  MeshCoarsening coarsening;
  QuasistaticStretchResult coarse;
  LevelOutcome coarseOutcome;
  bool fromCoarser = false;
  if (o.Multilevel && !o.Inertial && referencedPoints >= o.MultilevelMinimumPoints)
  {
    // The coarse mesh must keep the folds' slack and resolve their bends: a coarse facet is a
    // chord of the fine arc, and the area it loses is slack the coarse sheet lacks. Accept a level
    // whose area falls short of the finest mesh's by at most a fifth of the stop strain and whose
    // hinges turn by at most 0.17 rad (90th percentile by length); otherwise try a milder
    // coarsening, then none. Measured on a fold sheet (folds 10 mm wide, 4 mm high): a level
    // 0.14 % short with hinges turning 0.20 rad (1.6 mm spacing) needed 17 Newton iterations and
    // projected stiffnesses on the next finer mesh, one 0.086 % short turning 0.135 rad
    // (1.2 mm) 6; a level 0.076 % short turning 0.196 rad needed 16.
    const double finestArea = level.Depth == 0 ? P.TotalArea : level.FinestArea;
    const double allowedDeficit = 0.2 * (o.AutomaticStop ? o.StopStretch - 1.0 : 0.005);
    bool accepted = false;
    for (int factor : { CoarseningFactor, CoarseningFactor / 2 })
    {
      Clock::time_point t0 = Clock::now();
      coarsening = CoarsenTriangleMesh(mesh, referencedPoints / factor);
      result.CoarseningSeconds += SecondsSince(t0);
      double coarseArea = 0.0;
      for (Eigen::Index t = 0; t < coarsening.Coarse.NumberOfTriangles(); ++t)
      {
        coarseArea += TriangleArea(coarsening.Coarse, t);
      }
      if (1.0 - coarseArea / finestArea <= allowedDeficit &&
        CoarseHingeAngle(coarsening.Coarse) <= MaximumCoarseHingeAngle &&
        coarsening.Coarse.NumberOfPoints() < mesh.NumberOfPoints() / 2)
      {
        accepted = true;
        break;
      }
    }
    if (accepted)
    {
      QuasistaticStretchOptions coarseOptions = o;
      coarseOptions.EndForce = P.TotalEndForceValue;
      coarseOptions.InitialDisplacement.resize(0, 3);
      coarseOptions.ExportLastMatrix = false;
      LevelSettings coarseLevel;
      coarseLevel.Depth = level.Depth + 1;
      coarseLevel.FinestArea = finestArea;
      coarseLevel.BandShift = P.BandShift;
      coarseLevel.StopLow = 0.05;
      coarseLevel.StopAim = 0.125;
      coarseLevel.StopHigh = 0.2;
      coarse = RunLevel(coarsening.Coarse, coarseOptions, coarseLevel, progress, coarseOutcome);
      result.CoarseningSeconds += coarse.CoarseningSeconds;
      result.AnalysisSeconds += coarse.AnalysisSeconds;
      result.LevelPoints.insert(
        result.LevelPoints.end(), coarse.LevelPoints.begin(), coarse.LevelPoints.end());
      result.Log = coarse.Log;
      if (coarse.Status == StretchStatus::Aborted)
      {
        result.Status = StretchStatus::Aborted;
        note << "aborted on the coarse simulation mesh; the output is the rest state";
      }
      fromCoarser = coarse.Status == StretchStatus::Ok && !coarseOutcome.AcceptedLoads.empty();
      if (!fromCoarser && result.Status != StretchStatus::Aborted)
      {
        note << "the coarse simulation mesh (" << coarsening.Coarse.NumberOfPoints()
             << " points) could not follow the load (" << coarse.Message
             << "), so this mesh was stretched from rest; ";
      }
    }
  }

  LevelState state;
  state.U = Eigen::VectorXd::Zero(3 * P.NumberOfPoints);
  if (result.Status != StretchStatus::Aborted)
  {
    SparseCholesky cholesky;
    // Above IterativeSolverMinimumPoints a Cholesky factor of this level would not fit in memory:
    // conjugate gradients with the multilevel preconditioner over the coarser levels.
    MultilevelPreconditioner multilevel;
    const bool useMultilevel = fromCoarser && referencedPoints >= o.IterativeSolverMinimumPoints;
    if (useMultilevel)
    {
      MakeMultilevel(P, coarsening, coarseOutcome, multilevel);
    }
    else
    {
      Clock::time_point t0 = Clock::now();
      cholesky.analyzePattern(P.Matrix);
      result.AnalysisSeconds += SecondsSince(t0);
      if (!cholesky.isAnalyzed())
      {
        result.Message = "the sparse Cholesky analysis failed (out of memory?): use a coarser mesh";
        return result;
      }
    }
    NewtonContext ctx;
    ctx.Cholesky = &cholesky;
    ctx.Multilevel = useMultilevel ? &multilevel : nullptr;
    ctx.Tolerance = o.Tolerance;
    ctx.MaximumIterations = o.MaximumNewtonIterations;
    ctx.DampingFloor = o.DampingFloor;
    ctx.ReuseFactorization = o.ReuseFactorization;
    ctx.Progress = &progress;

    bool solved = false;
    if (fromCoarser)
    {
      solved = SolveFromCoarser(
        mesh, o, level, P, ctx, coarsening, coarse, coarseOutcome, result, outcome, state);
      if (ctx.Aborted)
      {
        result.Status = StretchStatus::Aborted;
        note << "aborted; the output is the rest state";
        result.StepPoints.clear();
        state = LevelState();
        state.U = Eigen::VectorXd::Zero(3 * P.NumberOfPoints);
      }
      else if (!solved)
      {
        note << "the state carried over from the coarse simulation mesh did not converge on this "
                "mesh, so it was "
                "stretched from rest; ";
        for (StretchStepLog& log : result.Log)
        {
          log.Accepted = false;
        }
        result.StepPoints.clear();
        result.StepLoadFractions.clear();
        ctx.AdaptiveDamping = InitialDamping;
      }
    }
    if (!solved && result.Status != StretchStatus::Aborted)
    {
      result.StoppedAutomatically = false;
      RunContinuation(mesh, o, level, P, ctx, progress, result, note, outcome, state);
    }
    outcome.FinalDamping = ctx.AdaptiveDamping;
    outcome.FreeIndex = P.FreeIndex;
    for (SmoothingLevel& level : multilevel.Levels)
    {
      outcome.Hierarchy.push_back(std::move(level.Transfer));
    }
  }
  if (result.StepPoints.empty() && o.StoreStepPoints)
  {
    result.StepPoints.push_back(mesh.Points);
    result.StepLoadFractions.push_back(0.0);
  }

  if (result.Status == StretchStatus::Error)
  {
    result.Status = StretchStatus::Ok;
    note << state.AcceptedSteps << " load steps converged";
    if (result.LevelPoints.size() > 1)
    {
      note << " (the load path on coarser simulation meshes of";
      for (std::size_t k = 1; k < result.LevelPoints.size(); ++k)
      {
        note << (k > 1 ? "," : "") << " " << result.LevelPoints[k];
      }
      note << " points, the final state on this mesh)";
    }
    int roundOffLimited = 0;
    for (const StretchStepLog& log : result.Log)
    {
      roundOffLimited += log.Accepted && log.RoundOffLimited ? 1 : 0;
    }
    if (roundOffLimited > 0)
    {
      note << " (" << roundOffLimited << " of them to the round-off of the forces, within "
           << RoundOffResidualFactor << " x Tolerance)";
    }
    if (result.StoppedAutomatically)
    {
      note << "; stopped automatically at load fraction " << state.Lambda << ", where the "
           << o.StopPercentile << "th percentile of the largest principal stretch reached "
           << state.Percentile << " (threshold " << o.StopStretch << ")";
    }
  }
  result.Message = note.str();
  result.Points = InputFramePositions(P, state.U);
  result.Displacement = result.Points - mesh.Points;
  FillFieldOutputs(P, state.U, result);
  for (auto it = result.Log.rbegin(); it != result.Log.rend(); ++it)
  {
    if (it->Accepted && it->Level == level.Depth)
    {
      result.AppliedEndForce = it->EndForce;
      break;
    }
  }
  if (o.ExportLastMatrix)
  {
    result.LastMatrix = P.Matrix;
    result.LastMatrixFreeIndex = P.FreeIndex;
  }
  result.TotalSeconds = SecondsSince(runStart);
  return result;
}
} // namespace

QuasistaticStretchResult RunQuasistaticStretch(const TriangleMesh& mesh,
  const QuasistaticStretchOptions& o, const StretchProgressCallback& progress)
{
  LevelOutcome outcome;
  return RunLevel(mesh, o, LevelSettings(), progress, outcome);
}

} // namespace foldremoval
