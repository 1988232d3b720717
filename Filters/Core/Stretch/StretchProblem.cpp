#include "StretchProblem.h"

#include "ParallelFor.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

namespace foldremoval
{
namespace stretch
{
namespace
{
/// Largest stretch the input checks accept (a flat sheet ten times its length).
constexpr double MaximumNominalStretch = 10.0;
/// kg/m^3 -> t/mm^3 (consistent with N, mm, s).
constexpr double DensityToTonnePerCubicMillimetre = 1e-12;
/// From this many free dofs the matrix pattern's columns are sorted on two threads.
constexpr int PatternThreadedColumns = 100000;
/// From this many elements their rest shapes are computed on two threads (each element on its
/// own: the same result either way).
constexpr Eigen::Index ElementThreadedCount = 20000;

int ElementThreads(Eigen::Index elements)
{
  return elements >= ElementThreadedCount ? std::min(2, ThreadCount()) : 1;
}

//------------------------------------------------------------------------------
// The matrix pattern.

/// The vertex pairs that share an element block: per vertex J the sorted vertices I >= J it
/// shares a triangle or a hinge with (itself first), and where its pairs' blocks start.
struct VertexPairs
{
  std::vector<std::vector<int>> Lower;
  std::vector<int> BlockStart;

  /// The block of the pair (a, b), in either order.
  int BlockOf(int a, int b) const
  {
    const int lo = std::min(a, b), hi = std::max(a, b);
    const auto it = std::lower_bound(this->Lower[lo].begin(), this->Lower[lo].end(), hi);
    return this->BlockStart[lo] + static_cast<int>(it - this->Lower[lo].begin());
  }
};

/// Collects the vertex pairs of the triangles' edges and the hinges' opposite vertices.
VertexPairs FindVertexPairs(const Problem& P)
{
  const int n = P.NumberOfPoints;
  VertexPairs pairs;
  std::vector<std::vector<int>>& lower = pairs.Lower;
  lower.resize(n);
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
  pairs.BlockStart.assign(n + 1, 0);
  ParallelFor(0, n, ElementThreads(n),
    [&](int first, int last)
    {
      for (int i = first; i < last; ++i)
      {
        std::sort(lower[i].begin(), lower[i].end());
        lower[i].erase(std::unique(lower[i].begin(), lower[i].end()), lower[i].end());
        pairs.BlockStart[i + 1] = static_cast<int>(lower[i].size());
      }
    });
  std::partial_sum(pairs.BlockStart.begin(), pairs.BlockStart.end(), pairs.BlockStart.begin());
  return pairs;
} // FindVertexPairs

/// Matrix entry (row >= col) of entry (r, q) of block (I >= J), or (-1, -1) if constrained.
std::pair<int, int> MatrixEntryOf(const Problem& P, int I, int J, int r, int q)
{
  int row = P.FreeIndex[3 * I + r], col = P.FreeIndex[3 * J + q];
  if (row < 0 || col < 0 || (I == J && r < q))
  {
    return std::pair<int, int>(-1, -1);
  }
  return row >= col ? std::pair<int, int>(row, col) : std::pair<int, int>(col, row);
}

/// The CSC pattern (lower triangle, rows sorted, each column starting at its diagonal).
struct ScalarPattern
{
  std::vector<int> Outer, Inner;
};

/// Calls entry(row, column) for every matrix entry of the vertex pairs' blocks (with repeats).
template <typename Entry>
void ForEachBlockEntry(const Problem& P, const VertexPairs& pairs, const Entry& entry)
{
  for (int J = 0; J < P.NumberOfPoints; ++J)
  {
    for (int I : pairs.Lower[J])
    {
      for (int k = 0; k < 9; ++k)
      {
        const auto e = MatrixEntryOf(P, I, J, k / 3, k % 3);
        if (e.first >= 0)
        {
          entry(e.first, e.second);
        }
      }
    }
  }
}

/// The pattern of the free dofs' matrix that the vertex pairs' blocks fill: the entries
/// counted per column, written in place, then each column sorted and its repeats dropped (on
/// two threads for large meshes; the columns are independent, so the result is the same).
ScalarPattern MakeScalarPattern(const Problem& P, const VertexPairs& pairs)
{
  const int N = P.NumberOfFree;
  std::vector<int> start(static_cast<std::size_t>(N) + 1, 0);
  ForEachBlockEntry(P, pairs, [&start](int, int column) { ++start[column + 1]; });
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> rows(start[N]);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    ForEachBlockEntry(
      P, pairs, [&rows, &fill](int row, int column) { rows[fill[column]++] = row; });
  }
  ScalarPattern pattern;
  std::vector<int>& outer = pattern.Outer;
  outer.assign(static_cast<std::size_t>(N) + 1, 0);
  ParallelFor(0, N, N >= PatternThreadedColumns ? std::min(2, ThreadCount()) : 1,
    [&](int lo, int hi)
    {
      for (int c = lo; c < hi; ++c)
      {
        int* begin = rows.data() + start[c];
        int* end = rows.data() + start[c + 1];
        std::sort(begin, end);
        outer[c + 1] = static_cast<int>(std::unique(begin, end) - begin);
      }
    });
  std::partial_sum(outer.begin(), outer.end(), outer.begin());
  std::vector<int>& inner = pattern.Inner;
  inner.resize(outer[N]);
  for (int c = 0; c < N; ++c)
  {
    std::copy(rows.begin() + start[c], rows.begin() + start[c] + (outer[c + 1] - outer[c]),
      inner.begin() + outer[c]);
  }
  return pattern;
} // MakeScalarPattern

/// The value slots of every block entry. Several dofs may share one free index (a clamp); an
/// off-diagonal element entry that lands on a diagonal matrix entry then counts twice (it
/// stands for (p,q) and (q,p)), which the slot encodes as -(slot + 2); -1 marks a constrained
/// entry.
void AssignBlockSlots(Problem& P, const VertexPairs& pairs, const ScalarPattern& pattern)
{
  const int n = P.NumberOfPoints;
  std::array<int, 9> unused;
  unused.fill(-1);
  P.BlockSlots.assign(pairs.BlockStart[n], unused);
  ParallelFor(0, n, ElementThreads(n),
    [&](int first, int last)
    {
      for (int J = first; J < last; ++J)
      {
        const std::vector<int>& lower = pairs.Lower[J];
        for (std::size_t b = 0; b < lower.size(); ++b)
        {
          const int I = lower[b];
          std::array<int, 9>& slots = P.BlockSlots[pairs.BlockStart[J] + b];
          for (int k = 0; k < 9; ++k)
          {
            const auto e = MatrixEntryOf(P, I, J, k / 3, k % 3);
            if (e.first < 0)
            {
              continue;
            }
            const int* begin = pattern.Inner.data() + pattern.Outer[e.second];
            const int* end = pattern.Inner.data() + pattern.Outer[e.second + 1];
            const int slot =
              static_cast<int>(std::lower_bound(begin, end, e.first) - pattern.Inner.data());
            const bool doubled = e.first == e.second && (I != J || k / 3 != k % 3);
            slots[k] = doubled ? -(slot + 2) : slot;
          }
        }
      }
    });
} // AssignBlockSlots

/// The matrix (zero values) on the pattern, and its diagonal slots.
void SetMatrixPattern(Problem& P, const ScalarPattern& pattern)
{
  const int N = P.NumberOfFree;
  P.DiagonalSlot.assign(
    pattern.Outer.begin(), pattern.Outer.end() - 1); // rows start at the diagonal
  P.Matrix = SparseMatrixType(N, N);
  P.Matrix.resizeNonZeros(static_cast<Eigen::Index>(pattern.Inner.size()));
  std::copy(pattern.Outer.begin(), pattern.Outer.end(), P.Matrix.outerIndexPtr());
  std::copy(pattern.Inner.begin(), pattern.Inner.end(), P.Matrix.innerIndexPtr());
  std::fill_n(P.Matrix.valuePtr(), pattern.Inner.size(), 0.0);
} // SetMatrixPattern

/// Per triangle and hinge, the blocks of its vertices (diagonal blocks first, then the pairs
/// (0,1), (0,2), ...), which the assembly scatters its element stiffness into.
void FindElementBlocks(Problem& P, const VertexPairs& pairs)
{
  const std::vector<int>& blockStart = pairs.BlockStart;
  const int triangles = static_cast<int>(P.Triangles.rows());
  P.TriangleBlocks.resize(triangles);
  ParallelFor(0, triangles, ElementThreads(triangles),
    [&](int first, int last)
    {
      for (int t = first; t < last; ++t)
      {
        const int v0 = P.Triangles(t, 0), v1 = P.Triangles(t, 1), v2 = P.Triangles(t, 2);
        P.TriangleBlocks[t] = { blockStart[v0], blockStart[v1], blockStart[v2],
          pairs.BlockOf(v0, v1), pairs.BlockOf(v0, v2), pairs.BlockOf(v1, v2) };
      }
    });
  const int hinges = static_cast<int>(P.Hinges.size());
  P.HingeBlocks.resize(hinges);
  ParallelFor(0, hinges, ElementThreads(hinges),
    [&](int first, int last)
    {
      for (int h = first; h < last; ++h)
      {
        const auto& v = P.Hinges[h].Vertices;
        P.HingeBlocks[h] = { blockStart[v[0]], blockStart[v[1]], blockStart[v[2]], blockStart[v[3]],
          pairs.BlockOf(v[0], v[1]), pairs.BlockOf(v[0], v[2]), pairs.BlockOf(v[0], v[3]),
          pairs.BlockOf(v[1], v[2]), pairs.BlockOf(v[1], v[3]), pairs.BlockOf(v[2], v[3]) };
      }
    });
} // FindElementBlocks

/// The CSC pattern (lower triangle) of the free dofs, built once from the vertex adjacency of
/// triangles and hinges, and the value slots of every element block, so that the assembly
/// writes straight into the matrix.
void BuildPattern(Problem& P)
{
  const VertexPairs pairs = FindVertexPairs(P);
  const ScalarPattern pattern = MakeScalarPattern(P, pairs);
  AssignBlockSlots(P, pairs, pattern);
  SetMatrixPattern(P, pattern);
  FindElementBlocks(P, pairs);
} // BuildPattern

//------------------------------------------------------------------------------
// The set-up steps of BuildProblem.

/// Connected pieces of the mesh (union-find with path halving).
struct Pieces
{
  std::vector<int> Parent;

  int Find(int i)
  {
    while (this->Parent[i] != i)
    {
      this->Parent[i] = this->Parent[this->Parent[i]];
      i = this->Parent[i];
    }
    return i;
  }
};

/// What the set-up steps pass on to each other besides the problem.
struct SetUp
{
  double TotalArea = 0.0;               ///< of the input triangles, mm^2
  std::vector<char> Referenced;         ///< per point: used by a triangle
  std::vector<signed char> Band;        ///< per point: -1 / +1 in the minus / plus band, else 0
  double Lo = Infinity, Hi = -Infinity; ///< axial range of the referenced points
  Pieces Components;
};

/// The solver frame (the axis rotated onto x), the rest positions in it and the material.
void SetFrameAndMaterial(const TriangleMesh& mesh, const QuasistaticStretchOptions& o, Problem& P)
{
  P.NumberOfPoints = static_cast<int>(mesh.NumberOfPoints());
  P.Triangles = mesh.Triangles;
  P.Mode = o.LoadMode;
  const Eigen::Vector3d axis = o.Axis.normalized();
  P.Rotation =
    Eigen::Quaterniond::FromTwoVectors(axis, Eigen::Vector3d::UnitX()).toRotationMatrix();
  P.Rest = mesh.Points * P.Rotation.transpose();
  P.Material = MembraneMaterial::FromYoungPoisson(
    o.YoungModulus * PascalToNewtonPerSquareMillimetre, o.PoissonRatio, o.Thickness);
  P.Rigidity = BendingRigidityFromLength(P.Material.Mu, o.Thickness, o.BendingLength);
} // SetFrameAndMaterial

/// The membrane elements; refuses a triangle of zero area (relative to the mean).
std::string MakeMembranes(const TriangleMesh& mesh, Problem& P, SetUp& s)
{
  const Eigen::Index nt = mesh.NumberOfTriangles();
  P.Membranes.resize(nt);
  double totalArea = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    totalArea += TriangleArea(mesh, t);
  }
  s.TotalArea = totalArea;
  const double minArea = 1e-10 * totalArea / nt;
  ParallelFor(0, static_cast<int>(nt), ElementThreads(nt),
    [&P](int first, int last)
    {
      for (int t = first; t < last; ++t)
      {
        P.Membranes[t] = MakeMembraneElement(P.Rest.row(P.Triangles(t, 0)).transpose(),
          P.Rest.row(P.Triangles(t, 1)).transpose(), P.Rest.row(P.Triangles(t, 2)).transpose());
      }
    });
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    if (!(P.Membranes[t].RestArea > minArea))
    {
      std::ostringstream msg;
      msg << "triangle " << t << " has zero area (" << P.Membranes[t].RestArea
          << " mm^2): remove degenerate triangles first (e.g. Clean with a small tolerance)";
      return msg.str();
    }
  }
  return std::string();
} // MakeMembranes

/// Refuses two triangles on the same three points.
std::string FindDuplicateTriangles(const Problem& P)
{
  const Eigen::Index nt = P.Triangles.rows();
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
      std::ostringstream msg;
      msg << "triangles " << std::min(sorted[t - 1].second, sorted[t].second) << " and "
          << std::max(sorted[t - 1].second, sorted[t].second)
          << " use the same three points (duplicate triangles): remove duplicates first (e.g. "
             "Clean)";
      return msg.str();
    }
  }
  return std::string();
} // FindDuplicateTriangles

/// The hinges (interior edges) and their bending elements; refuses a non-manifold mesh.
std::string MakeHinges(const TriangleMesh& mesh, Problem& P)
{
  EdgeAdjacency adjacency = BuildEdgeAdjacency(mesh);
  if (!adjacency.NonManifoldEdges.empty())
  {
    std::ostringstream msg;
    msg << "the mesh is non-manifold: edge (" << adjacency.NonManifoldEdges[0][0] << ", "
        << adjacency.NonManifoldEdges[0][1] << ") and " << adjacency.NonManifoldEdges.size() - 1
        << " other edges are shared by more than two triangles; repair the surface (e.g. extract a "
           "clean "
           "isosurface, or remove the extra triangles) before stretching";
    return msg.str();
  }
  P.Hinges = std::move(adjacency.Hinges);
  P.Bendings.resize(P.Hinges.size());
  const int hinges = static_cast<int>(P.Hinges.size());
  ParallelFor(0, hinges, ElementThreads(hinges),
    [&P](int first, int last)
    {
      for (int h = first; h < last; ++h)
      {
        Matrix34d X;
        for (int k = 0; k < 4; ++k)
        {
          X.col(k) = P.Rest.row(P.Hinges[h].Vertices[k]).transpose();
        }
        P.Bendings[h] = MakeBendingElement(X);
      }
    });
  return std::string();
} // MakeHinges

/// The rest shape of the grown elements at growth fraction g (all of them at g = 0).
void RebuildGrownElements(Problem& P, double g)
{
  auto grown = [&](int v) -> Eigen::Vector3d
  { return (P.Rest.row(v) + g * P.GrowthAtFull.row(v)).transpose(); };
  for (int t : P.GrownTriangles)
  {
    const int a = P.Triangles(t, 0), b = P.Triangles(t, 1), c = P.Triangles(t, 2);
    P.Membranes[t] = MakeGrownMembraneElement(P.Rest.row(a).transpose(), P.Rest.row(b).transpose(),
      P.Rest.row(c).transpose(), grown(a), grown(b), grown(c));
  }
  for (int h : P.GrownHinges)
  {
    Matrix34d T;
    for (int k = 0; k < 4; ++k)
    {
      T.col(k) = grown(P.Hinges[h].Vertices[k]);
    }
    P.Bendings[h] = MakeBendingElement(T);
  }
  P.GrowthApplied = g;
}

/// The growth field in the solver frame and the elements it reaches; refuses a growth that
/// collapses a triangle.
std::string SetUpGrowth(const QuasistaticStretchOptions& o, Problem& P)
{
  if (o.GrowthDisplacement.rows() == 0)
  {
    return std::string();
  }
  if (o.GrowthDisplacement.rows() != P.NumberOfPoints)
  {
    std::ostringstream msg;
    msg << "the growth displacement has " << o.GrowthDisplacement.rows() << " rows for a mesh of "
        << P.NumberOfPoints << " points: pass one row per point";
    return msg.str();
  }
  P.GrowthAtFull = o.GrowthDisplacement * P.Rotation.transpose();
  P.GrowthShare = o.GrowthShare;
  std::vector<char> moved(P.NumberOfPoints, 0);
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    moved[i] = P.GrowthAtFull.row(i).squaredNorm() > 0.0 ? 1 : 0;
  }
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    if (moved[P.Triangles(t, 0)] || moved[P.Triangles(t, 1)] || moved[P.Triangles(t, 2)])
    {
      P.GrownTriangles.push_back(static_cast<int>(t));
    }
  }
  for (std::size_t h = 0; h < P.Hinges.size(); ++h)
  {
    const std::array<int, 4>& v = P.Hinges[h].Vertices;
    if (moved[v[0]] || moved[v[1]] || moved[v[2]] || moved[v[3]])
    {
      P.GrownHinges.push_back(static_cast<int>(h));
    }
  }
  RebuildGrownElements(P, 1.0);
  for (int t : P.GrownTriangles)
  {
    if (!(P.Membranes[t].RestArea > 1e-6 * P.Membranes[t].RestEdges.col(0).squaredNorm()))
    {
      std::ostringstream msg;
      msg << "the growth displacement collapses triangle " << t << " (its grown area is "
          << P.Membranes[t].RestArea << " mm^2): pass a smoother growth displacement, or none";
      return msg.str();
    }
  }
  return std::string();
}

/// The element stiffness factors of options.PointStiffnessFactor (each element the smallest of
/// its points'); left empty when every factor is 1.
std::string SetUpStiffness(const QuasistaticStretchOptions& o, Problem& P)
{
  const std::vector<double>& f = o.PointStiffnessFactor;
  if (f.empty())
  {
    return std::string();
  }
  if (f.size() != static_cast<std::size_t>(P.NumberOfPoints))
  {
    std::ostringstream msg;
    msg << "the point stiffness factor has " << f.size() << " values for a mesh of "
        << P.NumberOfPoints << " points: pass one value per point, or none";
    return msg.str();
  }
  if (std::all_of(f.begin(), f.end(), [](double k) { return k == 1.0; }))
  {
    return std::string();
  }
  P.TriangleStiffness.resize(static_cast<std::size_t>(P.Triangles.rows()));
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    P.TriangleStiffness[static_cast<std::size_t>(t)] =
      std::min({ f[P.Triangles(t, 0)], f[P.Triangles(t, 1)], f[P.Triangles(t, 2)] });
  }
  P.HingeStiffness.resize(P.Hinges.size());
  for (std::size_t h = 0; h < P.Hinges.size(); ++h)
  {
    const std::array<int, 4>& v = P.Hinges[h].Vertices;
    P.HingeStiffness[h] = std::min({ f[v[0]], f[v[1]], f[v[2]], f[v[3]] });
  }
  return std::string();
}

/// The force scale of the growth: the norm of the free dofs' force at the rest positions with
/// the rest shapes fully grown. Leaves the elements ungrown (growth fraction 0).
void SetGrowthForceScale(Problem& P)
{
  if (P.GrowthAtFull.rows() == 0)
  {
    return;
  }
  Eigen::VectorXd force = Eigen::VectorXd::Zero(3 * P.NumberOfPoints);
  Vector9d membraneGradient;
  for (int t : P.GrownTriangles)
  {
    MembraneEnergyDerivatives(
      P.Membranes[t], P.Material, Eigen::Matrix3d::Zero(), &membraneGradient, nullptr);
    const double k = TriangleStiffnessOf(P, t);
    for (int a = 0; a < 3; ++a)
    {
      force.segment<3>(3 * P.Triangles(t, a)) += k * membraneGradient.segment<3>(3 * a);
    }
  }
  Vector12d hingeGradient;
  for (int h : P.GrownHinges)
  {
    Matrix34d X;
    for (int k = 0; k < 4; ++k)
    {
      X.col(k) = P.Rest.row(P.Hinges[h].Vertices[k]).transpose();
    }
    BendingEnergyDerivatives(P.Bendings[h],
      HingeStiffnessOf(P, static_cast<std::size_t>(h)) * P.Rigidity, X, &hingeGradient, nullptr);
    for (int k = 0; k < 4; ++k)
    {
      force.segment<3>(3 * P.Hinges[h].Vertices[k]) += hingeGradient.segment<3>(3 * k);
    }
  }
  P.GrowthForceScale = FreePart(P, force).norm();
  RebuildGrownElements(P, 0.0);
}

/// Lumped (a third of each triangle's) areas, the referenced points and the mean edge length.
void LumpAreas(Problem& P, SetUp& s)
{
  const int n = P.NumberOfPoints;
  const Eigen::Index nt = P.Triangles.rows();
  P.LumpedArea.setZero(n);
  s.Referenced.assign(n, 0);
  double edgeSum = 0.0;
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    for (int a = 0; a < 3; ++a)
    {
      P.LumpedArea[P.Triangles(t, a)] += P.Membranes[t].RestArea / 3.0;
      s.Referenced[P.Triangles(t, a)] = 1;
      edgeSum += (P.Rest.row(P.Triangles(t, a)) - P.Rest.row(P.Triangles(t, (a + 1) % 3))).norm();
    }
  }
  P.MeanEdgeLength = edgeSum / (3.0 * nt);
} // LumpAreas

/// The end bands: the points within End Band Width of either axial end. Refuses a mesh
/// without axial extent, overlapping bands and a band of fewer than three points.
std::string FindEndBands(const QuasistaticStretchOptions& o, Problem& P, SetUp& s)
{
  const int n = P.NumberOfPoints;
  double lo = Infinity, hi = -Infinity;
  for (int i = 0; i < n; ++i)
  {
    if (s.Referenced[i])
    {
      lo = std::min(lo, P.Rest(i, 0));
      hi = std::max(hi, P.Rest(i, 0));
    }
  }
  s.Lo = lo;
  s.Hi = hi;
  P.AxialExtent = hi - lo;
  std::ostringstream msg;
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
  s.Band.assign(n, 0);
  for (int i = 0; i < n; ++i)
  {
    if (!s.Referenced[i])
    {
      continue;
    }
    if (P.Rest(i, 0) <= lo + o.EndBandWidth)
    {
      P.MinusBand.push_back(i);
      s.Band[i] = -1;
    }
    else if (P.Rest(i, 0) >= hi - o.EndBandWidth)
    {
      P.PlusBand.push_back(i);
      s.Band[i] = 1;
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
  P.CrossSectionWidth = s.TotalArea / P.AxialExtent;
  P.TotalArea = s.TotalArea;
  return std::string();
} // FindEndBands

/// The connected pieces; refuses a piece that does not reach both end bands (it would float
/// or run away).
std::string CheckPieces(const Problem& P, SetUp& s)
{
  const int n = P.NumberOfPoints;
  Pieces& pieces = s.Components;
  pieces.Parent.resize(n);
  std::iota(pieces.Parent.begin(), pieces.Parent.end(), 0);
  for (Eigen::Index t = 0; t < P.Triangles.rows(); ++t)
  {
    for (int a = 1; a < 3; ++a)
    {
      pieces.Parent[pieces.Find(P.Triangles(t, a))] = pieces.Find(P.Triangles(t, 0));
    }
  }
  std::vector<char> reachesMinus(n, 0), reachesPlus(n, 0);
  for (int i : P.MinusBand)
  {
    reachesMinus[pieces.Find(i)] = 1;
  }
  for (int i : P.PlusBand)
  {
    reachesPlus[pieces.Find(i)] = 1;
  }
  int count = 0;
  for (int i = 0; i < n; ++i)
  {
    count += s.Referenced[i] && pieces.Find(i) == i;
  }
  for (int i = 0; i < n; ++i)
  {
    const int root = pieces.Find(i);
    if (s.Referenced[i] && (!reachesMinus[root] || !reachesPlus[root]))
    {
      std::ostringstream msg;
      msg << "the mesh has " << count << " separate pieces and the piece containing point " << i
          << " does not reach "
          << (!reachesMinus[root] && !reachesPlus[root] ? "either end band" : "both end bands")
          << ", so nothing holds it: keep only the piece that spans the stretch axis (e.g. "
             "Connectivity, "
             "largest region) or widen the end bands";
      return msg.str();
    }
  }
  return std::string();
} // CheckPieces

/// No loads and no constraints but those of the points no triangle uses.
void ResetBoundaryConditions(Problem& P, const SetUp& s)
{
  const int n = P.NumberOfPoints;
  P.FreeIndex.assign(3 * n, 0);
  P.PrescribedAtFullLoad.setZero(3 * n);
  P.ForceAtFullLoad.setZero(3 * n);
  P.IsReactionDof.assign(3 * n, 0);
  for (int i = 0; i < n; ++i)
  {
    if (!s.Referenced[i])
    {
      P.FreeIndex[3 * i] = -1;
      P.FreeIndex[3 * i + 1] = -1;
      P.FreeIndex[3 * i + 2] = -1;
    }
  }
} // ResetBoundaryConditions

/// PrescribedStretch: the band points held in all three coordinates and moved outwards along
/// the axis by the band shift (the finest level's when given, else from StretchRatio).
void PrescribeBandShift(
  const QuasistaticStretchOptions& o, double bandShift, Problem& P, const SetUp& s)
{
  const double shift =
    std::isnan(bandShift) ? 0.5 * (o.StretchRatio - 1.0) * P.RestSeparation : bandShift;
  P.BandShift = shift;
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    if (s.Band[i] != 0)
    {
      for (int c = 0; c < 3; ++c)
      {
        P.FreeIndex[3 * i + c] = -1;
      }
      P.PrescribedAtFullLoad[3 * i] = s.Band[i] * shift;
      P.IsReactionDof[3 * i] = 1;
    }
  }
} // PrescribeBandShift

/// EndForces: the end force (automatic when EndForce is 0) spread over each band by lumped
/// area, the band points held laterally. Refuses a force that would stretch a flat sheet of
/// this cross-section beyond MaximumNominalStretch.
std::string ApplyEndForces(const QuasistaticStretchOptions& o, Problem& P)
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
    std::ostringstream msg;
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
      P.FreeIndex[3 * i + 1] = -1;
      P.FreeIndex[3 * i + 2] = -1;
    }
  }
  return std::string();
} // ApplyEndForces

/// EndForces, quasistatic: pins the axial coordinate of the non-band vertex nearest the axial
/// middle, one per piece (the rigid translation along the axis; its reaction is zero at
/// equilibrium). Refuses a piece with no point between its bands.
std::string PinMiddleVertices(Problem& P, SetUp& s)
{
  const int n = P.NumberOfPoints;
  const double middle = 0.5 * (s.Lo + s.Hi);
  std::vector<int> pinned(n, -1);
  for (int i = 0; i < n; ++i)
  {
    if (!s.Referenced[i] || s.Band[i] != 0)
    {
      continue;
    }
    int& best = pinned[s.Components.Find(i)];
    if (best < 0 || std::abs(P.Rest(i, 0) - middle) < std::abs(P.Rest(best, 0) - middle))
    {
      best = i;
    }
  }
  for (int i = 0; i < n; ++i)
  {
    if (s.Referenced[i] && s.Components.Find(i) == i)
    {
      if (pinned[i] < 0)
      {
        std::ostringstream msg;
        msg << "no point lies between the end bands of the piece containing point " << i
            << ": use a smaller End Band Width";
        return msg.str();
      }
      P.FreeIndex[3 * pinned[i]] = -1;
    }
  }
  P.PinOf.assign(n, -1);
  for (int i = 0; i < n; ++i)
  {
    if (s.Referenced[i])
    {
      P.PinOf[i] = pinned[s.Components.Find(i)];
    }
  }
  return std::string();
} // PinMiddleVertices

/// The constraints and loads of the load mode.
std::string ApplyBoundaryConditions(
  const QuasistaticStretchOptions& o, double bandShift, Problem& P, SetUp& s)
{
  ResetBoundaryConditions(P, s);
  if (o.LoadMode == StretchLoadMode::PrescribedStretch)
  {
    PrescribeBandShift(o, bandShift, P, s);
    return std::string();
  }
  std::string reason = ApplyEndForces(o, P);
  if (reason.empty() && !o.Inertial)
  {
    reason = PinMiddleVertices(P, s);
  }
  return reason;
} // ApplyBoundaryConditions

/// Numbers the free dofs point by point; in EndForces mode each band's axial dofs share one
/// index (a rigid clamp that slides along the axis), so the force needs no distribution over
/// the band.
void NumberFreeDofs(const QuasistaticStretchOptions& o, Problem& P, const SetUp& s)
{
  P.NumberOfFree = 0;
  int clampIndex[2] = { -1, -1 };
  for (int i = 0; i < P.NumberOfPoints; ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      int& f = P.FreeIndex[3 * i + c];
      if (f < 0)
      {
        continue;
      }
      if (c == 0 && s.Band[i] != 0 && o.LoadMode == StretchLoadMode::EndForces)
      {
        int& clamp = clampIndex[s.Band[i] > 0 ? 1 : 0];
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
} // NumberFreeDofs

/// Lumped masses (inertial mode), the damping diagonal mu t / h^2 * lumped area per free dof,
/// and the floor of the load scale (the nodal forces of a 0.1 % strain).
void SetMassAndDamping(const QuasistaticStretchOptions& o, Problem& P)
{
  const int n = P.NumberOfPoints;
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
} // SetMassAndDamping
} // namespace

//------------------------------------------------------------------------------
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
    msg << "the stop stretch must be > 1 (got " << o.StopStretch << "); 1.005 is the default";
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
  else if (!(o.SolverMaximumTriangleAngle == 0.0 ||
             (o.SolverMaximumTriangleAngle > 90.0 && o.SolverMaximumTriangleAngle < 180.0)))
  {
    msg << "the solver's maximum triangle angle must be 0 degrees (solve on the input's "
           "triangles) or above 90 and below 180 degrees (got "
        << o.SolverMaximumTriangleAngle << "); 160 is the default";
  }
  else if (o.GrowthDisplacement.rows() != 0 && !o.GrowthDisplacement.allFinite())
  {
    msg << "the growth displacement has values that are not finite: pass finite displacements "
           "(mm), or none";
  }
  else if (o.GrowthDisplacement.rows() != 0 && !(o.GrowthShare > 0.0 && o.GrowthShare < 1.0))
  {
    msg << "the growth share must lie in (0, 1) (got " << o.GrowthShare
        << "): it is the share of the load steps that grow the folds; 0.3 is the default";
  }
  else if (std::any_of(o.PointStiffnessFactor.begin(), o.PointStiffnessFactor.end(),
             [&finite](double k) { return !(k >= 1.0 && finite(k)); }))
  {
    msg << "the point stiffness factors must be finite and >= 1 (1: the material as given): "
           "pass such factors, or none";
  }
  else if (o.GrowthDisplacement.rows() != 0 && o.Inertial)
  {
    msg << "growth is not available in the inertial mode (the paper's Fig. 3 comparison): turn "
           "one of them off";
  }
  else if (o.Inertial &&
    (!(o.Density > 0.0) || !finite(o.Density) || !(o.Duration > 0.0) || !finite(o.Duration)))
  {
    msg << "the inertial mode needs a positive density (got " << o.Density
        << " kg/m^3) and duration (got " << o.Duration << " s)";
  }
  return msg.str();
}

//------------------------------------------------------------------------------
std::string BuildProblem(
  const TriangleMesh& mesh, const QuasistaticStretchOptions& o, double bandShift, Problem& P)
{
  SetFrameAndMaterial(mesh, o, P);
  SetUp setUp;
  std::string reason = MakeMembranes(mesh, P, setUp);
  if (reason.empty())
  {
    reason = FindDuplicateTriangles(P);
  }
  if (reason.empty())
  {
    reason = MakeHinges(mesh, P);
  }
  if (reason.empty())
  {
    reason = SetUpGrowth(o, P);
  }
  if (reason.empty())
  {
    reason = SetUpStiffness(o, P);
  }
  if (reason.empty())
  {
    LumpAreas(P, setUp);
    reason = FindEndBands(o, P, setUp);
  }
  if (reason.empty())
  {
    reason = CheckPieces(P, setUp);
  }
  if (reason.empty())
  {
    reason = ApplyBoundaryConditions(o, bandShift, P, setUp);
  }
  if (!reason.empty())
  {
    return reason;
  }
  NumberFreeDofs(o, P, setUp);
  SetMassAndDamping(o, P);
  BuildPattern(P);
  P.Product.SetPattern(P.Matrix);
  SetGrowthForceScale(P);
  return std::string();
}

//------------------------------------------------------------------------------
double PullFraction(const Problem& P, double t)
{
  return P.GrowthShare > 0.0 ? std::max(0.0, (t - P.GrowthShare) / (1.0 - P.GrowthShare)) : t;
}

//------------------------------------------------------------------------------
double GrowthFraction(const Problem& P, double t)
{
  return P.GrowthShare > 0.0 ? std::min(1.0, t / P.GrowthShare) : 0.0;
}

//------------------------------------------------------------------------------
double ApplyLoad(Problem& P, double t)
{
  const double g = GrowthFraction(P, t);
  if (P.GrowthAtFull.rows() != 0 && g != P.GrowthApplied)
  {
    RebuildGrownElements(P, g);
  }
  return PullFraction(P, t);
}

//------------------------------------------------------------------------------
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

//------------------------------------------------------------------------------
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

//------------------------------------------------------------------------------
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

//------------------------------------------------------------------------------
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
  const double growth = P.GrowthApplied * P.GrowthForceScale;
  return std::max(std::sqrt(scale2 + growth * growth), P.LoadScaleFloor);
}

//------------------------------------------------------------------------------
PointMatrix InputFramePositions(const Problem& P, const Eigen::VectorXd& u)
{
  const Eigen::Map<const PointMatrix> displacement(u.data(), P.NumberOfPoints, 3);
  return (P.Rest + displacement) * P.Rotation; // row vectors: x_input = R^T x_solver
}

//------------------------------------------------------------------------------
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

//------------------------------------------------------------------------------
double WeightedPercentile(std::vector<std::pair<double, double>>& valueWeight, double target)
{
  std::sort(valueWeight.begin(), valueWeight.end());
  double accumulated = 0.0;
  for (const auto& vw : valueWeight)
  {
    accumulated += vw.second;
    if (accumulated >= target)
    {
      return vw.first;
    }
  }
  return valueWeight.empty() ? 0.0 : valueWeight.back().first;
}

//------------------------------------------------------------------------------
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

} // namespace stretch
} // namespace foldremoval
