#include "CapFlip.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace foldremoval
{

namespace
{
/// Largest turn of a new triangle's normal from the pair's summed area vector: cos 30 degrees.
constexpr double MinimumNormalCosine = 0.86602540378443865;
/// Passes over the mesh at most (each flips the caps it can; a pass without a flip ends).
constexpr int MaximumPasses = 20;

constexpr double DegreesPerRadian = 57.295779513082321;

/// The largest angle (degrees) of the triangle (x0, x1, x2) and its corner.
double LargestAngle(
  const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2, int& corner)
{
  const Eigen::Vector3d x[3] = { x0, x1, x2 };
  double largest = -1.0;
  corner = 0;
  for (int k = 0; k < 3; ++k)
  {
    const Eigen::Vector3d u = x[(k + 1) % 3] - x[k], v = x[(k + 2) % 3] - x[k];
    const double angle = u.squaredNorm() > 0.0 && v.squaredNorm() > 0.0
      ? std::atan2(u.cross(v).norm(), u.dot(v)) * DegreesPerRadian
      : 180.0;
    if (angle > largest)
    {
      largest = angle;
      corner = k;
    }
  }
  return largest;
}

/// The mesh being flipped: the points (fixed), the triangles and each point's triangles.
struct Flipper
{
  const PointMatrix& Points;
  TriangleMatrix Triangles;
  std::vector<std::vector<int>> PointTriangles;

  explicit Flipper(const TriangleMesh& mesh)
    : Points(mesh.Points)
    , Triangles(mesh.Triangles)
  {
    this->PointTriangles.resize(mesh.NumberOfPoints());
    for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
    {
      for (int k = 0; k < 3; ++k)
      {
        this->PointTriangles[mesh.Triangles(t, k)].push_back(static_cast<int>(t));
      }
    }
  }

  Eigen::Vector3d X(int p) const { return this->Points.row(p).transpose(); }

  /// The largest angle of triangle t (degrees) and its corner.
  double LargestAngleOf(int t, int& corner) const
  {
    return LargestAngle(this->X(this->Triangles(t, 0)), this->X(this->Triangles(t, 1)),
      this->X(this->Triangles(t, 2)), corner);
  }

  /// Twice the area vector of (a, b, c).
  Eigen::Vector3d AreaVector(int a, int b, int c) const
  {
    return (this->X(b) - this->X(a)).cross(this->X(c) - this->X(a));
  }

  /// 4 sqrt(3) area / sum of squared edges: 1 equilateral, 0 degenerate.
  double Quality(int a, int b, int c) const
  {
    const double squares = (this->X(b) - this->X(a)).squaredNorm() +
      (this->X(c) - this->X(b)).squaredNorm() + (this->X(a) - this->X(c)).squaredNorm();
    return squares > 0.0 ? 2.0 * std::sqrt(3.0) * this->AreaVector(a, b, c).norm() / squares : 0.0;
  }

  /// Whether an edge joins p and q.
  bool HasEdge(int p, int q) const
  {
    for (int t : this->PointTriangles[p])
    {
      if (this->Triangles(t, 0) == q || this->Triangles(t, 1) == q || this->Triangles(t, 2) == q)
      {
        return true;
      }
    }
    return false;
  }

  /// Whether the new triangle's area vector n is not degenerate and lies within 30 degrees of
  /// the pair's summed area vector.
  static bool KeepsNormal(const Eigen::Vector3d& n, const Eigen::Vector3d& sum)
  {
    const double lengths = n.norm() * sum.norm();
    return lengths > 0.0 && n.dot(sum) > MinimumNormalCosine * lengths;
  }

  /// Flips the edge of triangle t opposite its corner k when the rule allows it.
  bool TryFlip(int t, int k)
  {
    const int c = this->Triangles(t, k);
    const int a = this->Triangles(t, (k + 1) % 3), b = this->Triangles(t, (k + 2) % 3);
    // The other triangle on (a, b), which must run it from b to a.
    int u = -1, d = -1, count = 0;
    for (int s : this->PointTriangles[a])
    {
      for (int j = 0; j < 3; ++j)
      {
        if (this->Triangles(s, j) == b)
        {
          ++count;
          if (s != t && this->Triangles(s, (j + 1) % 3) == a)
          {
            u = s;
            d = this->Triangles(s, (j + 2) % 3);
          }
        }
      }
    }
    if (count != 2 || u < 0 || d == c || this->HasEdge(c, d))
    {
      return false; // a boundary or non-manifold edge, inconsistent winding, or c-d exists
    }
    const double before = std::min(this->Quality(c, a, b), this->Quality(b, a, d));
    const double after = std::min(this->Quality(a, d, c), this->Quality(d, b, c));
    const Eigen::Vector3d sum = this->AreaVector(c, a, b) + this->AreaVector(b, a, d);
    if (!(after > before) || !KeepsNormal(this->AreaVector(a, d, c), sum) ||
      !KeepsNormal(this->AreaVector(d, b, c), sum))
    {
      return false;
    }
    this->Triangles.row(t) << a, d, c;
    this->Triangles.row(u) << d, b, c;
    auto drop = [this](int p, int s)
    {
      std::vector<int>& list = this->PointTriangles[p];
      list.erase(std::remove(list.begin(), list.end(), s), list.end());
    };
    drop(a, u);
    drop(b, t);
    this->PointTriangles[c].push_back(u);
    this->PointTriangles[d].push_back(t);
    return true;
  }

  /// The triangles above the bound, largest angle first.
  std::vector<std::pair<double, int>> Caps(double maximumAngle) const
  {
    std::vector<std::pair<double, int>> caps;
    for (int t = 0; t < static_cast<int>(this->Triangles.rows()); ++t)
    {
      int corner = 0;
      const double angle = this->LargestAngleOf(t, corner);
      if (angle > maximumAngle)
      {
        caps.emplace_back(angle, t);
      }
    }
    std::sort(caps.begin(), caps.end(), std::greater<std::pair<double, int>>());
    return caps;
  }

  /// The largest angle of any triangle, degrees.
  double LargestAngleOfAll() const
  {
    double largest = 0.0;
    for (int t = 0; t < static_cast<int>(this->Triangles.rows()); ++t)
    {
      int corner = 0;
      largest = std::max(largest, this->LargestAngleOf(t, corner));
    }
    return largest;
  }
}; // Flipper
} // namespace

double LargestTriangleAngle(const TriangleMesh& mesh, Eigen::Index t)
{
  int corner = 0;
  return LargestAngle(mesh.Points.row(mesh.Triangles(t, 0)).transpose(),
    mesh.Points.row(mesh.Triangles(t, 1)).transpose(),
    mesh.Points.row(mesh.Triangles(t, 2)).transpose(), corner);
}

CapFlipResult FlipCapEdges(const TriangleMesh& mesh, double maximumAngle)
{
  if (!std::isfinite(maximumAngle) ||
    !(maximumAngle == 0.0 || (maximumAngle > 90.0 && maximumAngle < 180.0)))
  {
    throw std::invalid_argument("the maximum triangle angle must be 0 degrees (no flips) or "
                                "above 90 and below 180 degrees");
  }
  const MeshCheck check = ValidateTriangleMesh(mesh);
  if (!check.Ok)
  {
    throw std::invalid_argument("the surface is not a valid triangle mesh: " + check.Problem);
  }
  CapFlipResult result;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    result.LargestAngleBefore = std::max(result.LargestAngleBefore, LargestTriangleAngle(mesh, t));
  }
  if (!(maximumAngle > 0.0 && result.LargestAngleBefore > maximumAngle))
  {
    // Nothing to flip: no point-to-triangle lists (the stretch asks every sheet).
    result.LargestAngleAfter = result.LargestAngleBefore;
    result.Mesh = mesh;
    return result;
  }
  Flipper f(mesh);
  result.CapsFound = static_cast<int>(f.Caps(maximumAngle).size());
  for (int pass = 0; pass < MaximumPasses; ++pass)
  {
    int flips = 0;
    for (const auto& cap : f.Caps(maximumAngle))
    {
      int corner = 0;
      if (f.LargestAngleOf(cap.second, corner) > maximumAngle && f.TryFlip(cap.second, corner))
      {
        ++flips;
      }
    }
    result.FlippedEdges += flips;
    if (flips == 0)
    {
      break;
    }
  }
  result.CapsLeft = static_cast<int>(f.Caps(maximumAngle).size());
  result.LargestAngleAfter = f.LargestAngleOfAll();
  result.Mesh.Points = mesh.Points;
  result.Mesh.Triangles = f.Triangles;
  return result;
} // FlipCapEdges

} // namespace foldremoval
