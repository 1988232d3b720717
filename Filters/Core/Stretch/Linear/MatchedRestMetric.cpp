#include "MatchedRestMetric.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>

namespace foldremoval
{

namespace
{
using Vector3 = Eigen::Vector3d;

/// The point of the coarse rest surface a fine point maps to: a coarse point itself, or the
/// closest point on its host triangle; false for a point no triangle references.
bool CoarseImage(const MeshCoarsening& c, int fine, Vector3& image)
{
  const int coarse = c.FineToCoarse[fine];
  if (coarse >= 0)
  {
    image = c.Coarse.Points.row(coarse).transpose();
    return true;
  }
  const int host = c.HostTriangle[fine];
  if (host < 0)
  {
    return false;
  }
  image.setZero();
  for (int k = 0; k < 3; ++k)
  {
    image += c.Weights[fine][k] * c.Coarse.Points.row(c.Coarse.Triangles(host, k)).transpose();
  }
  return true;
}

/// The coarse triangle that hosts a fine triangle: the host of its first removed point, or the
/// coarse triangle on the same three points; -1 when there is none.
int HostOfFineTriangle(const MeshCoarsening& c, const TriangleMesh& fine, Eigen::Index f,
  const std::vector<std::pair<std::array<int, 3>, int>>& coarseByPoints)
{
  std::array<int, 3> key{};
  for (int k = 0; k < 3; ++k)
  {
    const int v = fine.Triangles(f, k);
    if (c.FineToCoarse[v] < 0)
    {
      return c.HostTriangle[v];
    }
    key[k] = c.FineToCoarse[v];
  }
  std::sort(key.begin(), key.end());
  const auto it =
    std::lower_bound(coarseByPoints.begin(), coarseByPoints.end(), std::make_pair(key, -1));
  return it != coarseByPoints.end() && it->first == key ? it->second : -1;
}

/// The coarse triangle's frame: its first edge's direction and the in-plane perpendicular.
bool TriangleFrame(const TriangleMesh& mesh, Eigen::Index t, Vector3& e1, Vector3& e2)
{
  const Vector3 x0 = mesh.Points.row(mesh.Triangles(t, 0)).transpose();
  const Vector3 d1 = mesh.Points.row(mesh.Triangles(t, 1)).transpose() - x0;
  const Vector3 n = d1.cross(mesh.Points.row(mesh.Triangles(t, 2)).transpose() - x0);
  if (!(n.norm() > 0.0) || !(d1.norm() > 0.0))
  {
    return false;
  }
  e1 = d1.normalized();
  e2 = n.normalized().cross(e1);
  return true;
}

/// Normal equations of the metric fit of one coarse triangle (unknowns G00, G01, G11).
struct MetricFit
{
  Eigen::Matrix3d Normal = Eigen::Matrix3d::Zero();
  Vector3 RightHandSide = Vector3::Zero();
  double Weight = 0.0;
};
} // namespace

//------------------------------------------------------------------------------
std::vector<Eigen::Vector3d> GeometricRestLengths(const TriangleMesh& mesh)
{
  std::vector<Eigen::Vector3d> lengths(mesh.NumberOfTriangles());
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      lengths[t][k] =
        (mesh.Points.row(mesh.Triangles(t, (k + 1) % 3)) - mesh.Points.row(mesh.Triangles(t, k)))
          .squaredNorm();
    }
  }
  return lengths;
}

//------------------------------------------------------------------------------
double AreaFromSquaredLengths(const Eigen::Vector3d& l)
{
  // 16 A^2 = 4 a^2 b^2 - (a^2 + b^2 - c^2)^2 with a, b the edges at one corner.
  const double s = l[0] + l[2] - l[1];
  const double sixteenAreaSquared = 4.0 * l[0] * l[2] - s * s;
  return sixteenAreaSquared > 0.0 ? 0.25 * std::sqrt(sixteenAreaSquared) : 0.0;
}

//------------------------------------------------------------------------------
std::vector<Eigen::Vector3d> MatchedRestLengths(const MeshCoarsening& coarsening,
  const TriangleMesh& fine, const std::vector<Eigen::Vector3d>& fineLengths)
{
  const TriangleMesh& coarse = coarsening.Coarse;
  const Eigen::Index nc = coarse.NumberOfTriangles();
  std::vector<std::pair<std::array<int, 3>, int>> coarseByPoints(nc);
  for (Eigen::Index t = 0; t < nc; ++t)
  {
    std::array<int, 3> key = { coarse.Triangles(t, 0), coarse.Triangles(t, 1),
      coarse.Triangles(t, 2) };
    std::sort(key.begin(), key.end());
    coarseByPoints[t] = { key, static_cast<int>(t) };
  }
  std::sort(coarseByPoints.begin(), coarseByPoints.end());

  std::vector<Vector3> e1(nc), e2(nc);
  std::vector<char> hasFrame(nc);
  for (Eigen::Index t = 0; t < nc; ++t)
  {
    hasFrame[t] = TriangleFrame(coarse, t, e1[t], e2[t]) ? 1 : 0;
  }

  std::vector<MetricFit> fits(nc);
  for (Eigen::Index f = 0; f < fine.NumberOfTriangles(); ++f)
  {
    const int host = HostOfFineTriangle(coarsening, fine, f, coarseByPoints);
    const double area = AreaFromSquaredLengths(fineLengths[f]);
    std::array<Vector3, 3> image;
    bool mapped = host >= 0 && hasFrame[host] && area > 0.0;
    for (int k = 0; k < 3 && mapped; ++k)
    {
      mapped = CoarseImage(coarsening, fine.Triangles(f, k), image[k]);
    }
    if (!mapped)
    {
      continue;
    }
    MetricFit& fit = fits[host];
    for (int k = 0; k < 3; ++k)
    {
      const double lengthSquared = fineLengths[f][k];
      // The image edge in the host's plane, at its own length: an image that crosses onto a
      // neighbouring coarse triangle would otherwise be foreshortened by the coarse hinge.
      const Vector3 d = image[(k + 1) % 3] - image[k];
      Eigen::Vector2d inPlane(d.dot(e1[host]), d.dot(e2[host]));
      if (!(inPlane.norm() > 0.0))
      {
        continue;
      }
      inPlane *= d.norm() / inPlane.norm();
      const double a = inPlane[0], b = inPlane[1];
      if (!(lengthSquared > 0.0))
      {
        continue;
      }
      const Vector3 row = Vector3(a * a, 2.0 * a * b, b * b) / lengthSquared;
      fit.Normal += area * row * row.transpose();
      fit.RightHandSide += area * row;
    }
    fit.Weight += area;
  }

  // The fitted metric of every coarse triangle as a tangent tensor in 3-D (identity in the plane
  // where there is no fit).
  std::vector<Eigen::Matrix3d> tensor(nc);
  for (Eigen::Index t = 0; t < nc; ++t)
  {
    tensor[t].setZero();
    if (!hasFrame[t])
    {
      continue;
    }
    Eigen::Matrix<double, 3, 2> frame;
    frame << e1[t], e2[t];
    Eigen::Matrix2d G = Eigen::Matrix2d::Identity();
    MetricFit& fit = fits[t];
    if (fit.Weight > 0.0)
    {
      // A light pull towards the coarse triangle's own shape keeps an ill-posed fit (edges of
      // one direction only) near it.
      const double regularization = 1e-3 * fit.Normal.trace();
      fit.Normal += regularization * Eigen::Matrix3d::Identity();
      fit.RightHandSide += regularization * Vector3(1.0, 0.0, 1.0);
      const Eigen::LDLT<Eigen::Matrix3d> solver(fit.Normal);
      const Vector3 g = solver.solve(fit.RightHandSide);
      if (solver.info() == Eigen::Success && g.allFinite())
      {
        G << g[0], g[1], g[1], g[2];
      }
    }
    tensor[t] = frame * G * frame.transpose();
  }
  std::vector<Eigen::Vector3d> lengths = GeometricRestLengths(coarse);
  for (Eigen::Index t = 0; t < nc; ++t)
  {
    if (!hasFrame[t])
    {
      continue;
    }
    Eigen::Matrix<double, 3, 2> frame;
    frame << e1[t], e2[t];
    Eigen::Matrix2d G = frame.transpose() * tensor[t] * frame;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(G);
    if (eigen.info() != Eigen::Success)
    {
      continue;
    }
    const Eigen::Vector2d clamped =
      eigen.eigenvalues().cwiseMax(MinimumMetricEigenvalue).cwiseMin(MaximumMetricEigenvalue);
    G = eigen.eigenvectors() * clamped.asDiagonal() * eigen.eigenvectors().transpose();
    for (int k = 0; k < 3; ++k)
    {
      const Vector3 d = (coarse.Points.row(coarse.Triangles(t, (k + 1) % 3)) -
        coarse.Points.row(coarse.Triangles(t, k)))
                          .transpose();
      const Eigen::Vector2d d2(d.dot(e1[t]), d.dot(e2[t]));
      lengths[t][k] = d2.dot(G * d2);
    }
  }
  return lengths;
}

} // namespace foldremoval
