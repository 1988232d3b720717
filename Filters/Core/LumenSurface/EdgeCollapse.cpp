#include "EdgeCollapse.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <stdexcept>
#include <utility>

namespace foldremoval
{

namespace
{
/// Largest turn of an adjacent triangle's normal a collapse may cause: cos 60 degrees.
constexpr double MinimumNormalCosine = 0.5;
/// Smallest area an adjacent triangle may keep, relative to its area before the collapse.
constexpr double MinimumAreaRatio = 1e-6;
/// A collapse may lower an adjacent triangle's quality only while it stays above this (a
/// needle made elsewhere would defeat the purpose).
constexpr double AcceptableQuality = 0.1;
/// ... or above this fraction of the worst triangle around the edge before the collapse.
constexpr double QualityLossFactor = 0.5;

/// A candidate edge (a < b) and its length when queued.
using Candidate = std::pair<double, std::pair<int, int>>;
using CandidateQueue =
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>>;

/// The mesh being collapsed: points and triangles (collapsed ones marked dead), each point's
/// alive triangles, boundary flags and where each collapsed point went.
struct Collapser
{
  PointMatrix Points;
  TriangleMatrix Triangles;
  std::vector<char> TriangleAlive, PointAlive, OnBoundary;
  std::vector<std::vector<int>> PointTriangles; ///< alive triangles of each point
  std::vector<int> Parent;                      ///< collapsed point -> the point it went into

  /// The mesh as it is, every point and triangle alive; edgeUses gives each edge's number of
  /// triangles (1: on the boundary).
  Collapser(const TriangleMesh& mesh, const std::map<std::pair<int, int>, int>& edgeUses)
    : Points(mesh.Points)
    , Triangles(mesh.Triangles)
  {
    const int n = static_cast<int>(mesh.NumberOfPoints());
    const int m = static_cast<int>(mesh.NumberOfTriangles());
    this->TriangleAlive.assign(m, 1);
    this->PointAlive.assign(n, 1);
    this->OnBoundary.assign(n, 0);
    this->PointTriangles.resize(n);
    this->Parent.resize(n);
    for (int p = 0; p < n; ++p)
    {
      this->Parent[p] = p;
    }
    for (int t = 0; t < m; ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        this->PointTriangles[mesh.Triangles(t, k)].push_back(t);
      }
    }
    for (const auto& edge : edgeUses)
    {
      if (edge.second == 1)
      {
        this->OnBoundary[edge.first.first] = this->OnBoundary[edge.first.second] = 1;
      }
    }
  }

  int Find(int p)
  {
    while (this->Parent[p] != p)
    {
      p = this->Parent[p] = this->Parent[this->Parent[p]];
    }
    return p;
  }

  double Length(int a, int b) const { return (this->Points.row(a) - this->Points.row(b)).norm(); }

  /// Alive triangles with both p and q.
  int EdgeTriangles(int p, int q) const
  {
    int count = 0;
    for (int t : this->PointTriangles[p])
    {
      count +=
        this->Triangles(t, 0) == q || this->Triangles(t, 1) == q || this->Triangles(t, 2) == q;
    }
    return count;
  }

  std::vector<int> Neighbours(int p) const
  {
    std::vector<int> result;
    for (int t : this->PointTriangles[p])
    {
      for (int k = 0; k < 3; ++k)
      {
        if (this->Triangles(t, k) != p)
        {
          result.push_back(this->Triangles(t, k));
        }
      }
    }
    std::sort(result.begin(), result.end());
    result.erase(std::unique(result.begin(), result.end()), result.end());
    return result;
  }

  /// Twice the area vector of triangle t with point `moved` at `position`, and its quality
  /// 4 sqrt(3) area / (sum of squared edges): 1 equilateral, 0 degenerate.
  Eigen::Vector3d Normal(int t, int moved, const Eigen::Vector3d& position, double& quality) const
  {
    Eigen::Vector3d x[3];
    for (int k = 0; k < 3; ++k)
    {
      const int p = this->Triangles(t, k);
      x[k] = p == moved ? position : Eigen::Vector3d(this->Points.row(p).transpose());
    }
    const Eigen::Vector3d normal = (x[1] - x[0]).cross(x[2] - x[0]);
    const double squares =
      (x[1] - x[0]).squaredNorm() + (x[2] - x[1]).squaredNorm() + (x[0] - x[2]).squaredNorm();
    quality = squares > 0.0 ? 2.0 * std::sqrt(3.0) * normal.norm() / squares : 0.0;
    return normal;
  }

  /// The alive triangles with both a and b.
  std::vector<int> SharedTriangles(int a, int b) const
  {
    std::vector<int> shared;
    for (int t : this->PointTriangles[a])
    {
      for (int k = 0; k < 3; ++k)
      {
        if (this->Triangles(t, k) == b)
        {
          shared.push_back(t);
        }
      }
    }
    return shared;
  }

  /// Whether every edge from p to its neighbours lies in at most two triangles: next to an edge
  /// in three or more triangles (or a duplicated triangle) a collapse could make the defect
  /// worse.
  bool ManifoldAround(int p, const std::vector<int>& neighbours) const
  {
    for (int q : neighbours)
    {
      if (this->EdgeTriangles(p, q) > 2)
      {
        return false;
      }
    }
    return true;
  }

  /// Whether one of b's triangles other than the shared ones would, with b moved into a,
  /// repeat one of a's: the link condition holds on a closed tetrahedron too, whose collapse
  /// leaves two triangles on the same three points.
  bool WouldRepeatTriangle(int a, int b, const std::vector<int>& shared) const
  {
    for (int t : this->PointTriangles[b])
    {
      if (std::find(shared.begin(), shared.end(), t) != shared.end())
      {
        continue;
      }
      for (int u : this->PointTriangles[a])
      {
        int matches = 0;
        for (int k = 0; k < 3; ++k)
        {
          const int p = this->Triangles(t, k);
          matches += p != b &&
            (this->Triangles(u, 0) == p || this->Triangles(u, 1) == p ||
              this->Triangles(u, 2) == p);
        }
        if (matches == 2)
        {
          return true;
        }
      }
    }
    return false;
  }

  /// Whether collapsing edge (a, b), in the triangles `shared`, keeps the surface's topology:
  /// an edge of one or two triangles, manifold around both ends, not pinching the surface, the
  /// link condition, no lone triangle vanishing and no triangle repeated.
  bool KeepsTopology(int a, int b, const std::vector<int>& shared) const
  {
    if (shared.empty() || shared.size() > 2)
    {
      return false;
    }
    const std::vector<int> na = this->Neighbours(a), nb = this->Neighbours(b);
    if (!this->ManifoldAround(a, na) || !this->ManifoldAround(b, nb))
    {
      return false;
    }
    if (shared.size() == 2 && this->OnBoundary[a] && this->OnBoundary[b])
    {
      return false; // would pinch the surface at one point
    }
    // Link condition: the common neighbours are exactly the shared triangles' third points.
    std::vector<int> opposite;
    for (int t : shared)
    {
      for (int k = 0; k < 3; ++k)
      {
        const int p = this->Triangles(t, k);
        if (p != a && p != b)
        {
          opposite.push_back(p);
        }
      }
    }
    std::sort(opposite.begin(), opposite.end());
    std::vector<int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common != opposite)
    {
      return false;
    }
    // A lone triangle (all three edges on the boundary) would vanish with its component.
    if (shared.size() == 1 && this->EdgeTriangles(a, opposite[0]) == 1 &&
      this->EdgeTriangles(b, opposite[0]) == 1)
    {
      return false;
    }
    return !this->WouldRepeatTriangle(a, b, shared);
  }

  /// Where the merged point goes: the edge's midpoint, or the boundary end's position when
  /// just one end lies on the boundary (so open ends stay where they are).
  Eigen::Vector3d CollapsePosition(int a, int b) const
  {
    Eigen::Vector3d position = 0.5 * (this->Points.row(a) + this->Points.row(b)).transpose();
    if (this->OnBoundary[a] != this->OnBoundary[b])
    {
      position = this->Points.row(this->OnBoundary[a] ? a : b).transpose();
    }
    return position;
  }

  /// Whether, with a and b at position, every triangle that remains around them keeps its
  /// orientation (turns by at most MinimumNormalCosine), an area of MinimumAreaRatio of its own
  /// and a quality of at least QualityLossFactor times the worst around the edge before (the
  /// needles the collapse removes included), or AcceptableQuality, whichever is lower.
  bool KeepsShape(
    int a, int b, const std::vector<int>& shared, const Eigen::Vector3d& position) const
  {
    double worstBefore = 1.0;
    for (int p : { a, b })
    {
      for (int t : this->PointTriangles[p])
      {
        double quality = 0.0;
        this->Normal(t, -1, position, quality);
        worstBefore = std::min(worstBefore, quality);
      }
    }
    for (int p : { a, b })
    {
      for (int t : this->PointTriangles[p])
      {
        if (std::find(shared.begin(), shared.end(), t) != shared.end())
        {
          continue;
        }
        double qualityBefore = 0.0, qualityAfter = 0.0;
        const Eigen::Vector3d before = this->Normal(t, -1, position, qualityBefore);
        const Eigen::Vector3d after = this->Normal(t, p, position, qualityAfter);
        if (!(after.norm() > MinimumAreaRatio * before.norm()) ||
          !(before.dot(after) > MinimumNormalCosine * before.norm() * after.norm()) ||
          qualityAfter < std::min(QualityLossFactor * worstBefore, AcceptableQuality))
        {
          return false;
        }
      }
    }
    return true;
  }

  /// Merges b into a at position: the shared triangles die, b's others move to a.
  void Collapse(int a, int b, const std::vector<int>& shared, const Eigen::Vector3d& position)
  {
    this->Points.row(a) = position.transpose();
    for (int t : shared)
    {
      this->TriangleAlive[t] = 0;
      for (int k = 0; k < 3; ++k)
      {
        std::vector<int>& list = this->PointTriangles[this->Triangles(t, k)];
        list.erase(std::remove(list.begin(), list.end(), t), list.end());
      }
    }
    for (int t : this->PointTriangles[b])
    {
      for (int k = 0; k < 3; ++k)
      {
        if (this->Triangles(t, k) == b)
        {
          this->Triangles(t, k) = a;
        }
      }
      this->PointTriangles[a].push_back(t);
    }
    this->PointTriangles[b].clear();
    this->PointAlive[b] = 0;
    this->OnBoundary[a] = this->OnBoundary[a] || this->OnBoundary[b];
    this->Parent[b] = a;
  }

  /// Collapses b into a when the rule allows it.
  bool TryCollapse(int a, int b)
  {
    const std::vector<int> shared = this->SharedTriangles(a, b);
    if (!this->KeepsTopology(a, b, shared))
    {
      return false;
    }
    const Eigen::Vector3d position = this->CollapsePosition(a, b);
    if (!this->KeepsShape(a, b, shared, position))
    {
      return false;
    }
    this->Collapse(a, b, shared, position);
    return true;
  }
}; // Collapser

/// Throws for a length that is negative or not finite, or a mesh ValidateTriangleMesh refuses.
void ValidateCollapseInput(const TriangleMesh& mesh, double minimumLength)
{
  if (!(minimumLength >= 0.0) || !std::isfinite(minimumLength))
  {
    throw std::invalid_argument(
      "the minimum edge length must be a finite length of at least 0 mm (0: no collapses)");
  }
  const MeshCheck check = ValidateTriangleMesh(mesh);
  if (!check.Ok)
  {
    throw std::invalid_argument("the surface is not a valid triangle mesh: " + check.Problem);
  }
} // ValidateCollapseInput

/// The number of triangles of each edge (a < b).
std::map<std::pair<int, int>, int> EdgeUses(const TriangleMesh& mesh)
{
  std::map<std::pair<int, int>, int> edgeUses;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int a = mesh.Triangles(t, k), b = mesh.Triangles(t, (k + 1) % 3);
      ++edgeUses[{ std::min(a, b), std::max(a, b) }];
    }
  }
  return edgeUses;
} // EdgeUses

/// Collapses the queued edges shortest first, each that is still current (its ends alive and
/// its length unchanged) and that the rule allows; the edges shortened at the merged point
/// join the queue.
void CollapseQueuedEdges(
  Collapser& c, CandidateQueue& queue, double minimumLength, EdgeCollapseResult& result)
{
  while (!queue.empty())
  {
    const Candidate candidate = queue.top();
    queue.pop();
    const int a = candidate.second.first, b = candidate.second.second;
    if (!c.PointAlive[a] || !c.PointAlive[b] || c.Length(a, b) != candidate.first)
    {
      continue; // stale: an end point moved or went
    }
    if (!c.TryCollapse(a, b))
    {
      ++result.SkippedEdges;
      continue;
    }
    ++result.CollapsedEdges;
    for (int q : c.Neighbours(a))
    {
      const double length = c.Length(a, q);
      if (length < minimumLength)
      {
        queue.push({ length, { std::min(a, q), std::max(a, q) } });
      }
    }
  }
} // CollapseQueuedEdges

/// The surviving points (alive and in a triangle) in their input order and the alive
/// triangles; PointMap sends every input point to where it went.
void StoreCollapsedMesh(Collapser& c, EdgeCollapseResult& result)
{
  const int n = static_cast<int>(c.Points.rows());
  const int m = static_cast<int>(c.Triangles.rows());
  result.PointMap.assign(n, -1);
  int kept = 0;
  for (int p = 0; p < n; ++p)
  {
    if (c.PointAlive[p] && !c.PointTriangles[p].empty())
    {
      result.PointMap[p] = kept++;
    }
  }
  result.Mesh.Points.resize(kept, 3);
  for (int p = 0; p < n; ++p)
  {
    if (result.PointMap[p] >= 0)
    {
      result.Mesh.Points.row(result.PointMap[p]) = c.Points.row(p);
    }
  }
  for (int p = 0; p < n; ++p)
  {
    const int root = c.Find(p);
    result.PointMap[p] = result.PointMap[root];
  }
  int triangles = 0;
  for (int t = 0; t < m; ++t)
  {
    triangles += c.TriangleAlive[t];
  }
  result.Mesh.Triangles.resize(triangles, 3);
  for (int t = 0, row = 0; t < m; ++t)
  {
    if (c.TriangleAlive[t])
    {
      for (int k = 0; k < 3; ++k)
      {
        result.Mesh.Triangles(row, k) = result.PointMap[c.Triangles(t, k)];
      }
      ++row;
    }
  }
} // StoreCollapsedMesh
} // namespace

EdgeCollapseResult CollapseShortEdges(const TriangleMesh& mesh, double minimumLength)
{
  ValidateCollapseInput(mesh, minimumLength);
  const std::map<std::pair<int, int>, int> edgeUses = EdgeUses(mesh);
  Collapser c(mesh, edgeUses);
  CandidateQueue queue;
  for (const auto& edge : edgeUses)
  {
    const double length = c.Length(edge.first.first, edge.first.second);
    if (length < minimumLength)
    {
      queue.push({ length, edge.first });
    }
  }
  EdgeCollapseResult result;
  CollapseQueuedEdges(c, queue, minimumLength, result);
  StoreCollapsedMesh(c, result);
  return result;
} // CollapseShortEdges

} // namespace foldremoval
