#include "MeshCoarsening.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace foldremoval
{

namespace
{
using Vector3 = Eigen::Vector3d;

/// Weight of the squared plane distance against the squared edge length in the collapse cost.
constexpr double PlaneDistanceWeight = 50.0;
/// Boundary planes (through a boundary edge, perpendicular to its triangle) count this many
/// times the squared edge length, so the boundary keeps its shape.
constexpr double BoundaryPlaneWeight = 10.0;
/// A triangle may not turn by more than this (cosine of 60 degrees) in one collapse.
constexpr double MinimumNormalCosine = 0.5;
/// Quality below which a collapse may not push a triangle (unless it was worse before).
constexpr double MinimumQuality = 0.2;
/// Boundary corners turning by more than 45 degrees are kept.
constexpr double CornerCosine = 0.70710678118654752;

/// Sum of weighted squared distances from planes: E(x) = x^T A x + 2 b.x + c.
struct Quadric
{
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Vector3 B = Vector3::Zero();
  double C = 0.0;
  double Area = 0.0; ///< area weight of the absorbed triangle planes (not the boundary planes)

  void AddPlane(const Vector3& normal, double offset, double weight)
  {
    this->A += weight * normal * normal.transpose();
    this->B += weight * offset * normal;
    this->C += weight * offset * offset;
  }
  double Evaluate(const Vector3& x) const
  {
    return std::max(0.0, x.dot(this->A * x) + 2.0 * this->B.dot(x) + this->C);
  }
  Quadric& operator+=(const Quadric& q)
  {
    this->A += q.A;
    this->B += q.B;
    this->C += q.C;
    this->Area += q.Area;
    return *this;
  }
};

double Quality(const Vector3& a, const Vector3& b, const Vector3& c)
{
  const double area = 0.5 * (b - a).cross(c - a).norm();
  const double edges = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return edges > 0.0 ? 4.0 * std::sqrt(3.0) * area / edges : 0.0;
}

/// Closest point of p on triangle (a, b, c) as barycentric weights (Ericson, Real-Time
/// Collision Detection, 5.1.5).
Vector3 ClosestPointWeights(const Vector3& p, const Vector3& a, const Vector3& b, const Vector3& c)
{
  const Vector3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0)
  {
    return Vector3(1.0, 0.0, 0.0);
  }
  const Vector3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3)
  {
    return Vector3(0.0, 1.0, 0.0);
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
  {
    const double v = d1 / (d1 - d3);
    return Vector3(1.0 - v, v, 0.0);
  }
  const Vector3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6)
  {
    return Vector3(0.0, 0.0, 1.0);
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
  {
    const double w = d2 / (d2 - d6);
    return Vector3(1.0 - w, 0.0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
  {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return Vector3(0.0, 1.0 - w, w);
  }
  const double denominator = 1.0 / (va + vb + vc);
  const double v = vb * denominator, w = vc * denominator;
  return Vector3(1.0 - v - w, v, w);
}

/// Unit point normals (area-weighted sums of the triangle normals) of a triangle mesh at the
/// given positions; zero where they cancel.
std::vector<Vector3> PointNormals(const TriangleMatrix& triangles, const PointMatrix& positions)
{
  std::vector<Vector3> normals(positions.rows(), Vector3::Zero());
  for (Eigen::Index t = 0; t < triangles.rows(); ++t)
  {
    const Vector3 a = positions.row(triangles(t, 0)).transpose();
    const Vector3 cross = (positions.row(triangles(t, 1)).transpose() - a)
                            .cross(positions.row(triangles(t, 2)).transpose() - a);
    for (int k = 0; k < 3; ++k)
    {
      normals[triangles(t, k)] += cross;
    }
  }
  for (Vector3& n : normals)
  {
    const double length = n.norm();
    n = length > 0.0 ? Vector3(n / length) : Vector3::Zero();
  }
  return normals;
}

/// The unit normal interpolated with barycentric weights from the triangle's point normals, or
/// the triangle's own normal where they cancel.
Vector3 InterpolatedNormal(const std::vector<Vector3>& normals, const int* vertices,
  const Vector3& weights, const Vector3& e1, const Vector3& e2)
{
  Vector3 n = weights[0] * normals[vertices[0]] + weights[1] * normals[vertices[1]] +
    weights[2] * normals[vertices[2]];
  const Vector3 face = e1.cross(e2);
  if (!(n.dot(face) > 0.1 * n.norm() * face.norm()))
  {
    n = face;
  }
  const double length = n.norm();
  return length > 0.0 ? Vector3(n / length) : Vector3::Zero();
}

struct Candidate
{
  double Cost;
  int Removed, Kept;
  unsigned StampRemoved, StampKept;
};

/// Candidates by cost, cheapest first, in buckets 1/16 of an octave wide (costs within 4.4 % are
/// taken in the order they came): O(1) per push and pop, and few cache misses, where a binary
/// heap of all edges would spend most of the coarsening time in them.
class CandidateQueue
{
public:
  void Clear()
  {
    this->Buckets.assign(BucketCount, {});
    this->Heads.assign(BucketCount, 0);
    this->Lowest = BucketCount;
    this->Size = 0;
  }
  void Push(const Candidate& c)
  {
    const int b = BucketOf(c.Cost);
    this->Buckets[b].push_back(c);
    this->Lowest = std::min(this->Lowest, b);
    ++this->Size;
  }
  bool Empty() const { return this->Size == 0; }
  Candidate Pop()
  {
    while (this->Heads[this->Lowest] == this->Buckets[this->Lowest].size())
    {
      this->Buckets[this->Lowest].clear();
      this->Heads[this->Lowest] = 0;
      ++this->Lowest;
    }
    --this->Size;
    return this->Buckets[this->Lowest][this->Heads[this->Lowest]++];
  }

private:
  static constexpr int BucketsPerOctave = 16;
  static constexpr int LowestOctave = -40; ///< costs are squared lengths in mm^2 and more
  static constexpr int BucketCount = 80 * BucketsPerOctave;
  static int BucketOf(double cost)
  {
    if (!(cost > 0.0))
    {
      return 0;
    }
    const int b = static_cast<int>(std::floor((std::log2(cost) - LowestOctave) * BucketsPerOctave));
    return std::clamp(b, 0, BucketCount - 1);
  }
  std::vector<std::vector<Candidate>> Buckets;
  std::vector<std::size_t> Heads;
  int Lowest = 0;
  std::size_t Size = 0;
};

/// Half-edge collapses on a copy of the mesh's connectivity (see MeshCoarsening.h), and the
/// coarse mesh with the carry-over data of the removed points.
class Decimator
{
public:
  explicit Decimator(const TriangleMesh& mesh)
    : Mesh(mesh)
  {
    this->CopyConnectivity();
    this->ClassifyEdges();
    this->AddTrianglePlanes();
    this->CountReferenced();
  }

  void Run(Eigen::Index target)
  {
    // Candidates lost because a collapse was refused are found again by a fresh sweep over all
    // edges; stop when a sweep makes no progress.
    for (int sweep = 0; sweep < 4 && this->ReferencedPoints > target; ++sweep)
    {
      const Eigen::Index before = this->ReferencedPoints;
      this->Queue.Clear();
      for (int i = 0; i < static_cast<int>(this->Alive.size()); ++i)
      {
        if (this->Alive[i])
        {
          this->PushEdgesOf(i, false);
        }
      }
      while (!this->Queue.Empty() && this->ReferencedPoints > target)
      {
        const Candidate c = this->Queue.Pop();
        if (!this->Alive[c.Removed] || !this->Alive[c.Kept] ||
          this->Stamp[c.Removed] != c.StampRemoved || this->Stamp[c.Kept] != c.StampKept ||
          !this->CanCollapse(c.Removed, c.Kept))
        {
          continue;
        }
        this->Collapse(c.Removed, c.Kept);
      }
      if (this->ReferencedPoints >= before)
      {
        break;
      }
    }
  }

  MeshCoarsening Result()
  {
    MeshCoarsening result;
    const std::vector<int> triangleIndex = this->MakeCoarseMesh(result);
    this->FindHostTriangles(triangleIndex, result);
    this->SetOffsets(result);
    return result;
  }

private:
  /// The triangles and the per-point state, every point alive and its own representative.
  void CopyConnectivity()
  {
    const int n = static_cast<int>(this->Mesh.NumberOfPoints());
    const int nt = static_cast<int>(this->Mesh.NumberOfTriangles());
    this->Triangles.resize(nt);
    this->TriangleAlive.assign(nt, 1);
    this->PointTriangles.resize(n);
    for (int t = 0; t < nt; ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        this->Triangles[t][k] = this->Mesh.Triangles(t, k);
        this->PointTriangles[this->Mesh.Triangles(t, k)].push_back(t);
      }
    }
    this->Alive.assign(n, 1);
    this->Parent.resize(n);
    for (int i = 0; i < n; ++i)
    {
      this->Parent[i] = i;
    }
    this->Stamp.assign(n, 0);
    this->Boundary.assign(n, 0);
    this->Locked.assign(n, 0);
    this->Quadrics.resize(n);
  } // CopyConnectivity

  /// Edge use counts: boundary edges (one triangle) mark their points and add a boundary plane
  /// (through the edge, perpendicular to its triangle) to both; non-manifold edges (more than
  /// two) lock their points. Then the boundary corners are locked.
  void ClassifyEdges()
  {
    const int n = static_cast<int>(this->Mesh.NumberOfPoints());
    const int nt = static_cast<int>(this->Triangles.size());
    std::vector<std::array<int, 3>> edges; // (low, high, triangle)
    edges.reserve(3 * static_cast<std::size_t>(nt));
    for (int t = 0; t < nt; ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        const int a = this->Triangles[t][k], b = this->Triangles[t][(k + 1) % 3];
        edges.push_back({ std::min(a, b), std::max(a, b), t });
      }
    }
    std::sort(edges.begin(), edges.end());
    std::vector<std::vector<int>> boundaryNeighbours(n);
    for (std::size_t i = 0; i < edges.size();)
    {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1])
      {
        ++j;
      }
      const int a = edges[i][0], b = edges[i][1];
      if (j - i == 1)
      {
        this->Boundary[a] = this->Boundary[b] = 1;
        boundaryNeighbours[a].push_back(b);
        boundaryNeighbours[b].push_back(a);
        const Vector3 normal = this->TriangleNormal(edges[i][2]);
        const Vector3 along = this->Position(b) - this->Position(a);
        Vector3 plane = along.cross(normal);
        if (plane.norm() > 0.0)
        {
          plane.normalize();
          Quadric q;
          q.AddPlane(
            plane, -plane.dot(this->Position(a)), BoundaryPlaneWeight * along.squaredNorm());
          this->Quadrics[a] += q;
          this->Quadrics[b] += q;
        }
      }
      else if (j - i > 2)
      {
        this->Locked[a] = this->Locked[b] = 1;
      }
      i = j;
    }
    this->LockBoundaryCorners(boundaryNeighbours);
  } // ClassifyEdges

  /// Locks the points where two boundary loops meet and the boundary corners turning by more
  /// than 45 degrees.
  void LockBoundaryCorners(const std::vector<std::vector<int>>& boundaryNeighbours)
  {
    for (std::size_t i = 0; i < boundaryNeighbours.size(); ++i)
    {
      if (boundaryNeighbours[i].size() > 2)
      {
        this->Locked[i] = 1; // two boundary loops meet here
      }
      else if (boundaryNeighbours[i].size() == 2)
      {
        const int p = static_cast<int>(i);
        const Vector3 d1 =
          (this->Position(p) - this->Position(boundaryNeighbours[i][0])).normalized();
        const Vector3 d2 =
          (this->Position(boundaryNeighbours[i][1]) - this->Position(p)).normalized();
        if (!(d1.dot(d2) >= CornerCosine))
        {
          this->Locked[i] = 1;
        }
      }
    }
  } // LockBoundaryCorners

  /// Adds each triangle's plane, weighted by its area, to its points' quadrics; locks the
  /// points of triangles of zero area.
  void AddTrianglePlanes()
  {
    for (int t = 0; t < static_cast<int>(this->Triangles.size()); ++t)
    {
      const Vector3 cross = this->TriangleNormal(t);
      const double area = 0.5 * cross.norm();
      if (!(area > 0.0))
      {
        for (int k = 0; k < 3; ++k)
        {
          this->Locked[this->Triangles[t][k]] = 1;
        }
        continue;
      }
      const Vector3 normal = cross.normalized();
      Quadric q;
      q.AddPlane(normal, -normal.dot(this->Position(this->Triangles[t][0])), area);
      q.Area = area;
      for (int k = 0; k < 3; ++k)
      {
        this->Quadrics[this->Triangles[t][k]] += q;
      }
    }
  } // AddTrianglePlanes

  void CountReferenced()
  {
    const int n = static_cast<int>(this->PointTriangles.size());
    this->Referenced.assign(n, 0);
    for (int i = 0; i < n; ++i)
    {
      this->Referenced[i] = this->PointTriangles[i].empty() ? 0 : 1;
      this->ReferencedPoints += this->Referenced[i];
    }
  }

  /// The coarse mesh: the surviving points and triangles, renumbered in order. Returns the
  /// coarse index of every fine triangle (-1 when it collapsed).
  std::vector<int> MakeCoarseMesh(MeshCoarsening& result) const
  {
    const int n = static_cast<int>(this->Alive.size());
    result.FineToCoarse.assign(n, -1);
    for (int i = 0; i < n; ++i)
    {
      if (this->Alive[i])
      {
        result.FineToCoarse[i] = static_cast<int>(result.CoarseToFine.size());
        result.CoarseToFine.push_back(i);
      }
    }
    const int nc = static_cast<int>(result.CoarseToFine.size());
    result.Coarse.Points.resize(nc, 3);
    for (int c = 0; c < nc; ++c)
    {
      result.Coarse.Points.row(c) = this->Mesh.Points.row(result.CoarseToFine[c]);
    }
    std::vector<int> triangleIndex(this->Triangles.size(), -1);
    int ntc = 0;
    for (std::size_t t = 0; t < this->Triangles.size(); ++t)
    {
      if (this->TriangleAlive[t])
      {
        triangleIndex[t] = ntc++;
      }
    }
    result.Coarse.Triangles.resize(ntc, 3);
    for (std::size_t t = 0; t < this->Triangles.size(); ++t)
    {
      if (this->TriangleAlive[t])
      {
        for (int k = 0; k < 3; ++k)
        {
          result.Coarse.Triangles(triangleIndex[t], k) = result.FineToCoarse[this->Triangles[t][k]];
        }
      }
    }
    return triangleIndex;
  } // MakeCoarseMesh

  /// Marks of the host search, per triangle and point: the fine point last visited from.
  struct HostSearch
  {
    std::vector<int> VisitedTriangle, VisitedPoint;
    std::vector<int> Ring, NextRing;
  };

  /// The (fine) triangle closest to the removed point f among those around the coarse point it
  /// was collapsed into, widened ring by ring (up to 4) while none contains its projection;
  /// -1 when there is none. weights: the closest point's barycentric weights.
  int ClosestHost(int f, HostSearch& search, Vector3& weights)
  {
    const int representative = this->Find(f);
    const Vector3 p = this->Position(f);
    double bestDistance = std::numeric_limits<double>::infinity();
    int best = -1;
    std::vector<int>& ring = search.Ring;
    std::vector<int>& nextRing = search.NextRing;
    ring.assign(1, representative);
    search.VisitedPoint[representative] = f;
    for (int depth = 0; depth < 4 && !ring.empty(); ++depth)
    {
      bool inside = false;
      nextRing.clear();
      for (int v : ring)
      {
        for (int t : this->PointTriangles[v])
        {
          if (search.VisitedTriangle[t] == f)
          {
            continue;
          }
          search.VisitedTriangle[t] = f;
          const auto& tri = this->Triangles[t];
          const Vector3 a = this->Position(tri[0]), b = this->Position(tri[1]),
                        c = this->Position(tri[2]);
          const Vector3 w = ClosestPointWeights(p, a, b, c);
          const double d = (p - (w[0] * a + w[1] * b + w[2] * c)).squaredNorm();
          if (d < bestDistance || (d == bestDistance && t < best))
          {
            bestDistance = d;
            best = t;
            weights = w;
          }
          inside = inside || w.minCoeff() > 0.0;
          for (int k = 0; k < 3; ++k)
          {
            if (search.VisitedPoint[tri[k]] != f)
            {
              search.VisitedPoint[tri[k]] = f;
              nextRing.push_back(tri[k]);
            }
          }
        }
      }
      if (inside)
      {
        break;
      }
      ring.swap(nextRing);
    }
    return best;
  } // ClosestHost

  /// Host triangles of the removed points: the closest point on the triangles around the coarse
  /// point each was collapsed into (its fan covers the removed point's neighbourhood).
  void FindHostTriangles(const std::vector<int>& triangleIndex, MeshCoarsening& result)
  {
    const int n = static_cast<int>(this->Alive.size());
    result.HostTriangle.assign(n, -1);
    result.Weights.assign(n, Vector3::Zero());
    result.Offset.assign(n, Vector3::Zero());
    HostSearch search;
    search.VisitedTriangle.assign(this->Triangles.size(), -1);
    search.VisitedPoint.assign(n, -1);
    for (int f = 0; f < n; ++f)
    {
      if (this->Alive[f] || !this->Referenced[f])
      {
        continue;
      }
      Vector3 weights = Vector3::Zero();
      const int best = this->ClosestHost(f, search, weights);
      if (best < 0)
      {
        continue;
      }
      result.HostTriangle[f] = triangleIndex[best];
      result.Weights[f] = weights;
    }
  } // FindHostTriangles

  /// Offsets in the frame of the host's two edges and the normal interpolated from its points'
  /// normals, which is continuous across coarse edges: a fine point beside a coarse edge moves
  /// alike whichever facet carries it, so the carried surface has no kinks there.
  void SetOffsets(MeshCoarsening& result) const
  {
    const std::vector<Vector3> normals =
      PointNormals(result.Coarse.Triangles, result.Coarse.Points);
    for (int f = 0; f < static_cast<int>(result.HostTriangle.size()); ++f)
    {
      const int t = result.HostTriangle[f];
      if (t < 0)
      {
        continue;
      }
      const int vertices[3] = { result.Coarse.Triangles(t, 0), result.Coarse.Triangles(t, 1),
        result.Coarse.Triangles(t, 2) };
      const Vector3 a = result.Coarse.Points.row(vertices[0]).transpose();
      const Vector3 b = result.Coarse.Points.row(vertices[1]).transpose();
      const Vector3 c = result.Coarse.Points.row(vertices[2]).transpose();
      const Vector3& w = result.Weights[f];
      Eigen::Matrix3d frame;
      frame.col(0) = b - a;
      frame.col(1) = c - a;
      frame.col(2) = InterpolatedNormal(normals, vertices, w, frame.col(0), frame.col(1));
      const Vector3 closest = w[0] * a + w[1] * b + w[2] * c;
      result.Offset[f] = frame.partialPivLu().solve(this->Position(f) - closest);
    }
  } // SetOffsets

  Vector3 Position(int i) const { return this->Mesh.Points.row(i).transpose(); }
  Vector3 TriangleNormal(int t) const
  {
    const auto& tri = this->Triangles[t];
    return (this->Position(tri[1]) - this->Position(tri[0]))
      .cross(this->Position(tri[2]) - this->Position(tri[0]));
  }

  int Find(int i)
  {
    int root = i;
    while (this->Parent[root] != root)
    {
      root = this->Parent[root];
    }
    while (this->Parent[i] != root)
    {
      const int next = this->Parent[i];
      this->Parent[i] = root;
      i = next;
    }
    return root;
  }

  void Neighbours(int v, std::vector<int>& out) const
  {
    out.clear();
    for (int t : this->PointTriangles[v])
    {
      for (int k = 0; k < 3; ++k)
      {
        const int w = this->Triangles[t][k];
        if (w != v && std::find(out.begin(), out.end(), w) == out.end())
        {
          out.push_back(w);
        }
      }
    }
  }

  /// Triangles containing both a and b.
  int SharedTriangles(int a, int b, int* opposite) const
  {
    int count = 0;
    for (int t : this->PointTriangles[a])
    {
      const auto& tri = this->Triangles[t];
      if (tri[0] == b || tri[1] == b || tri[2] == b)
      {
        if (count < 2)
        {
          opposite[count] =
            tri[0] != a && tri[0] != b ? tri[0] : (tri[1] != a && tri[1] != b ? tri[1] : tri[2]);
        }
        ++count;
      }
    }
    return count;
  }

  bool DirectionAllowed(int removed, int kept) const
  {
    if (this->Locked[removed] || (this->Boundary[removed] && !this->Boundary[kept]))
    {
      return false;
    }
    return true;
  }

  double Cost(int removed, int kept) const
  {
    Quadric q = this->Quadrics[removed];
    q += this->Quadrics[kept];
    const Vector3 x = this->Position(kept);
    const double planes = q.Area > 0.0 ? q.Evaluate(x) / q.Area : 0.0;
    return (this->Position(removed) - x).squaredNorm() + PlaneDistanceWeight * planes;
  }

  void PushEdgesOf(int v, bool always)
  {
    std::vector<int> neighbours;
    this->Neighbours(v, neighbours);
    for (int w : neighbours)
    {
      if (!always && w < v)
      {
        continue; // each edge once per sweep
      }
      double best = std::numeric_limits<double>::infinity();
      int removed = -1, kept = -1;
      for (int direction = 0; direction < 2; ++direction)
      {
        const int r = direction == 0 ? v : w, k = direction == 0 ? w : v;
        if (this->DirectionAllowed(r, k))
        {
          const double cost = this->Cost(r, k);
          if (cost < best)
          {
            best = cost;
            removed = r;
            kept = k;
          }
        }
      }
      if (removed >= 0)
      {
        this->Queue.Push({ best, removed, kept, this->Stamp[removed], this->Stamp[kept] });
      }
    }
  }

  bool CanCollapse(int removed, int kept)
  {
    if (!this->DirectionAllowed(removed, kept))
    {
      return false;
    }
    int opposite[2] = { -1, -1 };
    const int shared = this->SharedTriangles(removed, kept, opposite);
    if (shared < 1 || shared > 2)
    {
      return false;
    }
    if (this->Boundary[removed] && shared != 1)
    {
      return false; // a boundary point slides only along a boundary edge
    }
    if (shared == 1 && !this->Boundary[removed])
    {
      return false;
    }
    // Link condition: the common neighbours are exactly the opposite points.
    this->Neighbours(removed, this->ScratchA);
    this->Neighbours(kept, this->ScratchB);
    int common = 0;
    for (int w : this->ScratchA)
    {
      if (std::find(this->ScratchB.begin(), this->ScratchB.end(), w) != this->ScratchB.end())
      {
        if (w != opposite[0] && w != opposite[1])
        {
          return false;
        }
        ++common;
      }
    }
    if (common != shared)
    {
      return false;
    }
    if (this->PointTriangles[removed].size() <= static_cast<std::size_t>(shared))
    {
      return false; // nothing would be left of the removed point's fan
    }
    // Geometry of the triangles that stay (with the removed point replaced).
    const Vector3 target = this->Position(kept);
    for (int t : this->PointTriangles[removed])
    {
      const auto& tri = this->Triangles[t];
      if (tri[0] == kept || tri[1] == kept || tri[2] == kept)
      {
        continue;
      }
      Vector3 p[3], q[3];
      for (int k = 0; k < 3; ++k)
      {
        p[k] = this->Position(tri[k]);
        q[k] = tri[k] == removed ? target : p[k];
      }
      const Vector3 before = (p[1] - p[0]).cross(p[2] - p[0]);
      const Vector3 after = (q[1] - q[0]).cross(q[2] - q[0]);
      const double scale = before.norm() * after.norm();
      if (!(scale > 0.0) || before.dot(after) < MinimumNormalCosine * scale)
      {
        return false;
      }
      const double qualityAfter = Quality(q[0], q[1], q[2]);
      if (qualityAfter < MinimumQuality && qualityAfter < Quality(p[0], p[1], p[2]))
      {
        return false;
      }
    }
    return true;
  }

  void Collapse(int removed, int kept)
  {
    for (int t : this->PointTriangles[removed])
    {
      auto& tri = this->Triangles[t];
      if (tri[0] == kept || tri[1] == kept || tri[2] == kept)
      {
        this->TriangleAlive[t] = 0;
        for (int k = 0; k < 3; ++k)
        {
          if (tri[k] != removed)
          {
            auto& list = this->PointTriangles[tri[k]];
            list.erase(std::find(list.begin(), list.end(), t));
          }
        }
      }
      else
      {
        for (int k = 0; k < 3; ++k)
        {
          if (tri[k] == removed)
          {
            tri[k] = kept;
          }
        }
        this->PointTriangles[kept].push_back(t);
      }
    }
    std::vector<int>().swap(this->PointTriangles[removed]);
    this->Quadrics[kept] += this->Quadrics[removed];
    this->Alive[removed] = 0;
    this->Parent[removed] = kept;
    --this->ReferencedPoints;
    ++this->Stamp[kept];
    this->PushEdgesOf(kept, true);
  }

  const TriangleMesh& Mesh;
  std::vector<std::array<int, 3>> Triangles;
  std::vector<char> TriangleAlive;
  std::vector<std::vector<int>> PointTriangles;
  std::vector<char> Alive, Referenced, Boundary, Locked;
  std::vector<int> Parent;
  std::vector<unsigned> Stamp;
  std::vector<Quadric> Quadrics;
  Eigen::Index ReferencedPoints = 0;
  CandidateQueue Queue;
  std::vector<int> ScratchA, ScratchB;
};
} // namespace

MeshCoarsening CoarsenTriangleMesh(const TriangleMesh& mesh, Eigen::Index targetPoints)
{
  Decimator decimator(mesh);
  decimator.Run(targetPoints);
  return decimator.Result();
}

PointMatrix ProlongDisplacement(const MeshCoarsening& coarsening, const PointMatrix& finePoints,
  const PointMatrix& coarseDisplacement)
{
  const Eigen::Index n = finePoints.rows();
  PointMatrix displacement = PointMatrix::Zero(n, 3);
  const PointMatrix& rest = coarsening.Coarse.Points;
  const PointMatrix deformed = rest + coarseDisplacement;
  const std::vector<Vector3> normals = PointNormals(coarsening.Coarse.Triangles, deformed);
  for (Eigen::Index f = 0; f < n; ++f)
  {
    const int c = coarsening.FineToCoarse[f];
    if (c >= 0)
    {
      displacement.row(f) = coarseDisplacement.row(c);
      continue;
    }
    const int t = coarsening.HostTriangle[f];
    if (t < 0)
    {
      continue;
    }
    const int vertices[3] = { coarsening.Coarse.Triangles(t, 0), coarsening.Coarse.Triangles(t, 1),
      coarsening.Coarse.Triangles(t, 2) };
    Vector3 x[3];
    for (int k = 0; k < 3; ++k)
    {
      x[k] = deformed.row(vertices[k]).transpose();
    }
    const Vector3& w = coarsening.Weights[f];
    const Vector3& o = coarsening.Offset[f];
    const Vector3 e1 = x[1] - x[0], e2 = x[2] - x[0];
    const Vector3 normal = InterpolatedNormal(normals, vertices, w, e1, e2);
    const Vector3 position =
      w[0] * x[0] + w[1] * x[1] + w[2] * x[2] + o[0] * e1 + o[1] * e2 + o[2] * normal;
    displacement.row(f) = position.transpose() - finePoints.row(f);
  }
  return displacement;
}

} // namespace foldremoval
