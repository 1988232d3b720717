#include "TriangleMesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

namespace foldremoval
{

Eigen::Vector3d TriangleNormalTimesTwiceArea(const TriangleMesh& mesh, Eigen::Index t)
{
  const Eigen::Vector3d a = mesh.Points.row(mesh.Triangles(t, 0)).transpose();
  const Eigen::Vector3d b = mesh.Points.row(mesh.Triangles(t, 1)).transpose();
  const Eigen::Vector3d c = mesh.Points.row(mesh.Triangles(t, 2)).transpose();
  return (b - a).cross(c - a);
}

double TriangleArea(const TriangleMesh& mesh, Eigen::Index t)
{
  return 0.5 * TriangleNormalTimesTwiceArea(mesh, t).norm();
}

double MeanEdgeLength(const TriangleMesh& mesh)
{
  double sum = 0.0;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      sum +=
        (mesh.Points.row(mesh.Triangles(t, k)) - mesh.Points.row(mesh.Triangles(t, (k + 1) % 3)))
          .norm();
    }
  }
  return sum / (3.0 * static_cast<double>(std::max<Eigen::Index>(1, mesh.NumberOfTriangles())));
}

std::vector<char> PointsUsedByTriangles(const TriangleMesh& mesh)
{
  std::vector<char> used(static_cast<std::size_t>(mesh.NumberOfPoints()), 0);
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      used[static_cast<std::size_t>(mesh.Triangles(t, k))] = 1;
    }
  }
  return used;
}

namespace
{
/// What is wrong with the mesh's points (a NaN, infinite or too large coordinate), or "".
std::string PointProblem(const TriangleMesh& mesh)
{
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    if (!mesh.Points.row(i).allFinite())
    {
      std::ostringstream msg;
      msg << "point " << i << " has a NaN or infinite coordinate";
      return msg.str();
    }
    const double magnitude = mesh.Points.row(i).cwiseAbs().maxCoeff();
    if (magnitude > MaximumCoordinateMagnitude)
    {
      std::ostringstream msg;
      msg << "point " << i << " has a coordinate of magnitude " << magnitude << ", beyond "
          << MaximumCoordinateMagnitude
          << " mm (lengths would overflow); give the surface in mm, or scale it down";
      return msg.str();
    }
  }
  return std::string();
} // PointProblem

/// What is wrong with the mesh's triangles (an index out of range, a repeated vertex, an area
/// below minArea when it is positive, an edge in three triangles when requireManifold), or "".
std::string TriangleProblem(const TriangleMesh& mesh, double minArea, bool requireManifold)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  std::unordered_map<long long, int> edgeUse;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const int a = mesh.Triangles(t, 0), b = mesh.Triangles(t, 1), c = mesh.Triangles(t, 2);
    if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n)
    {
      std::ostringstream msg;
      msg << "triangle " << t << " refers to a point index outside 0.." << n - 1;
      return msg.str();
    }
    if (a == b || b == c || a == c)
    {
      std::ostringstream msg;
      msg << "triangle " << t << " uses the same point twice (degenerate)";
      return msg.str();
    }
    if (minArea > 0.0 && !(TriangleArea(mesh, t) >= minArea))
    {
      std::ostringstream msg;
      msg << "triangle " << t << " has (near) zero area (" << TriangleArea(mesh, t) << ")";
      return msg.str();
    }
    if (requireManifold)
    {
      const int v[3] = { a, b, c };
      for (int e = 0; e < 3; ++e)
      {
        const long long lo = std::min(v[e], v[(e + 1) % 3]);
        const long long hi = std::max(v[e], v[(e + 1) % 3]);
        if (++edgeUse[lo * n + hi] > 2)
        {
          std::ostringstream msg;
          msg << "edge (" << lo << ", " << hi
              << ") is shared by more than two triangles (non-manifold)";
          return msg.str();
        }
      }
    }
  }
  return std::string();
} // TriangleProblem
} // namespace

MeshCheck ValidateTriangleMesh(const TriangleMesh& mesh, double minArea, bool requireManifold)
{
  MeshCheck result;
  if (mesh.NumberOfTriangles() == 0 || mesh.NumberOfPoints() == 0)
  {
    result.Problem = "the mesh has no triangles";
  }
  else
  {
    result.Problem = PointProblem(mesh);
    if (result.Problem.empty())
    {
      result.Problem = TriangleProblem(mesh, minArea, requireManifold);
    }
  }
  result.Ok = result.Problem.empty();
  return result;
} // ValidateTriangleMesh

std::vector<char> LargestConnectedPiece(std::int64_t numberOfPoints,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity,
  const std::vector<char>& candidate)
{
  const std::size_t cells = offsets.empty() ? 0 : offsets.size() - 1;
  std::vector<std::int64_t> parent(static_cast<std::size_t>(numberOfPoints));
  for (std::size_t p = 0; p < parent.size(); ++p)
  {
    parent[p] = static_cast<std::int64_t>(p);
  }
  const auto root = [&parent](std::int64_t p)
  {
    while (parent[p] != p)
    {
      parent[p] = parent[parent[p]];
      p = parent[p];
    }
    return p;
  };
  // Union by the smaller root, so a piece's root is its smallest point id.
  for (std::size_t c = 0; c < cells; ++c)
  {
    for (std::int64_t k = offsets[c] + 1; candidate[c] && k < offsets[c + 1]; ++k)
    {
      const std::int64_t a = root(connectivity[offsets[c]]), b = root(connectivity[k]);
      parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<std::int64_t> size(parent.size(), 0);
  for (std::size_t c = 0; c < cells; ++c)
  {
    if (candidate[c] && offsets[c + 1] > offsets[c])
    {
      ++size[root(connectivity[offsets[c]])];
    }
  }
  const std::int64_t largest = size.empty()
    ? -1
    : static_cast<std::int64_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<char> keep(cells, 0);
  for (std::size_t c = 0; c < cells; ++c)
  {
    keep[c] = candidate[c] && offsets[c + 1] > offsets[c] &&
      root(connectivity[offsets[c]]) == largest && size[largest] > 0;
  }
  return keep;
}

} // namespace foldremoval
