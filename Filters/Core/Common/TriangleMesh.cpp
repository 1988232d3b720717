#include "TriangleMesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

namespace foldremoval
{

double TriangleArea(const TriangleMesh& mesh, Eigen::Index t)
{
  const Eigen::Vector3d a = mesh.Points.row(mesh.Triangles(t, 0)).transpose();
  const Eigen::Vector3d b = mesh.Points.row(mesh.Triangles(t, 1)).transpose();
  const Eigen::Vector3d c = mesh.Points.row(mesh.Triangles(t, 2)).transpose();
  return 0.5 * (b - a).cross(c - a).norm();
}

MeshCheck ValidateTriangleMesh(const TriangleMesh& mesh, double minArea, bool requireManifold)
{
  MeshCheck result;
  auto fail = [&result](const std::string& problem)
  {
    result.Ok = false;
    result.Problem = problem;
    return result;
  };
  const Eigen::Index n = mesh.NumberOfPoints();
  if (mesh.NumberOfTriangles() == 0 || n == 0)
  {
    return fail("the mesh has no triangles");
  }
  for (Eigen::Index i = 0; i < n; ++i)
  {
    if (!mesh.Points.row(i).allFinite())
    {
      std::ostringstream msg;
      msg << "point " << i << " has a NaN or infinite coordinate";
      return fail(msg.str());
    }
    const double magnitude = mesh.Points.row(i).cwiseAbs().maxCoeff();
    if (magnitude > MaximumCoordinateMagnitude)
    {
      std::ostringstream msg;
      msg << "point " << i << " has a coordinate of magnitude " << magnitude << ", beyond "
          << MaximumCoordinateMagnitude
          << " mm (lengths would overflow); give the surface in mm, or scale it down";
      return fail(msg.str());
    }
  }
  std::unordered_map<long long, int> edgeUse;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const int a = mesh.Triangles(t, 0), b = mesh.Triangles(t, 1), c = mesh.Triangles(t, 2);
    if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n)
    {
      std::ostringstream msg;
      msg << "triangle " << t << " refers to a point index outside 0.." << n - 1;
      return fail(msg.str());
    }
    if (a == b || b == c || a == c)
    {
      std::ostringstream msg;
      msg << "triangle " << t << " uses the same point twice (degenerate)";
      return fail(msg.str());
    }
    if (minArea > 0.0 && !(TriangleArea(mesh, t) >= minArea))
    {
      std::ostringstream msg;
      msg << "triangle " << t << " has (near) zero area (" << TriangleArea(mesh, t) << ")";
      return fail(msg.str());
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
          return fail(msg.str());
        }
      }
    }
  }
  return result;
}

} // namespace foldremoval
