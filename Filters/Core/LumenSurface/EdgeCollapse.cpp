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

struct Collapser
{
  PointMatrix Points;
  TriangleMatrix Triangles;
  std::vector<char> TriangleAlive, PointAlive, OnBoundary;
  std::vector<std::vector<int>> PointTriangles; ///< alive triangles of each point
  std::vector<int> Parent;                      ///< collapsed point -> the point it went into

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

  /// Collapses b into a when the rule allows it.
  bool TryCollapse(int a, int b)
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
    if (shared.empty() || shared.size() > 2)
    {
      return false;
    }
    // Only where the surface is manifold around both ends: next to an edge in three or more
    // triangles (or a duplicated triangle) a collapse could make the defect worse.
    const std::vector<int> na = this->Neighbours(a), nb = this->Neighbours(b);
    for (int q : na)
    {
      if (this->EdgeTriangles(a, q) > 2)
      {
        return false;
      }
    }
    for (int q : nb)
    {
      if (this->EdgeTriangles(b, q) > 2)
      {
        return false;
      }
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
    // The link condition holds on a closed tetrahedron too, whose collapse leaves two
    // triangles on the same three points: refuse any collapse that would repeat a triangle.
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
          return false;
        }
      }
    }
    Eigen::Vector3d position = 0.5 * (this->Points.row(a) + this->Points.row(b)).transpose();
    if (this->OnBoundary[a] != this->OnBoundary[b])
    {
      position = this->Points.row(this->OnBoundary[a] ? a : b).transpose();
    }
    // The worst triangle around the edge, the needles the collapse removes included: no
    // triangle may come out below half its quality (or below AcceptableQuality, whichever is
    // lower). Not lower at all made most needles next to needles stay (the neighbour's
    // quality changes by 1e-3 of itself).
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
    return true;
  }
};
} // namespace

EdgeCollapseResult CollapseShortEdges(const TriangleMesh& mesh, double minimumLength)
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
  const int n = static_cast<int>(mesh.NumberOfPoints());
  const int m = static_cast<int>(mesh.NumberOfTriangles());
  Collapser c;
  c.Points = mesh.Points;
  c.Triangles = mesh.Triangles;
  c.TriangleAlive.assign(m, 1);
  c.PointAlive.assign(n, 1);
  c.OnBoundary.assign(n, 0);
  c.PointTriangles.resize(n);
  c.Parent.resize(n);
  for (int p = 0; p < n; ++p)
  {
    c.Parent[p] = p;
  }
  std::map<std::pair<int, int>, int> edgeUses;
  for (int t = 0; t < m; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int a = mesh.Triangles(t, k), b = mesh.Triangles(t, (k + 1) % 3);
      c.PointTriangles[a].push_back(t);
      ++edgeUses[{ std::min(a, b), std::max(a, b) }];
    }
  }
  using Candidate = std::pair<double, std::pair<int, int>>;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> queue;
  for (const auto& edge : edgeUses)
  {
    if (edge.second == 1)
    {
      c.OnBoundary[edge.first.first] = c.OnBoundary[edge.first.second] = 1;
    }
    const double length = c.Length(edge.first.first, edge.first.second);
    if (length < minimumLength)
    {
      queue.push({ length, edge.first });
    }
  }

  EdgeCollapseResult result;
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
  return result;
}

} // namespace foldremoval
