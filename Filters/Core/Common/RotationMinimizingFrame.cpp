#include "RotationMinimizingFrame.h"

#include <cmath>
#include <stdexcept>

namespace foldremoval
{

std::vector<Eigen::Vector3d> PolylineTangents(const std::vector<Eigen::Vector3d>& points)
{
  const std::size_t n = points.size();
  if (n < 2)
  {
    throw std::invalid_argument("a polyline needs at least two points for tangents");
  }
  std::vector<Eigen::Vector3d> tangents(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const Eigen::Vector3d& a = points[i == 0 ? 0 : i - 1];
    const Eigen::Vector3d& b = points[i + 1 == n ? n - 1 : i + 1];
    Eigen::Vector3d t = b - a;
    const double len = t.norm();
    if (!(len > 0.0))
    {
      throw std::invalid_argument("a polyline has repeated points; tangents are undefined");
    }
    tangents[i] = t / len;
  }
  return tangents;
}

std::vector<Frame> RotationMinimizingFrames(
  const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& initialNormal)
{
  const std::vector<Eigen::Vector3d> tangents = PolylineTangents(points);
  const std::size_t n = points.size();
  std::vector<Frame> frames(n);

  Eigen::Vector3d r = initialNormal - initialNormal.dot(tangents[0]) * tangents[0];
  if (r.norm() < 1e-8 * std::max(1.0, initialNormal.norm()))
  {
    r = AnyPerpendicular(tangents[0]); // any perpendicular will do
  }
  else
  {
    r.normalize();
  }
  frames[0] = { tangents[0], r, tangents[0].cross(r) };

  for (std::size_t i = 0; i + 1 < n; ++i)
  {
    // Reflect the frame by the plane bisecting x_i x_{i+1}, then by the plane that maps the
    // reflected tangent onto the next tangent.
    const Eigen::Vector3d v1 = points[i + 1] - points[i];
    const double c1 = v1.squaredNorm();
    Eigen::Vector3d rL = frames[i].Normal;
    Eigen::Vector3d tL = frames[i].Tangent;
    if (c1 > 0.0)
    {
      rL -= (2.0 / c1) * v1.dot(rL) * v1;
      tL -= (2.0 / c1) * v1.dot(tL) * v1;
    }
    const Eigen::Vector3d v2 = tangents[i + 1] - tL;
    const double c2 = v2.squaredNorm();
    Eigen::Vector3d rNext = rL;
    if (c2 > 1e-30)
    {
      rNext -= (2.0 / c2) * v2.dot(rL) * v2;
    }
    // Remove round-off drift so the frame stays orthonormal over long paths.
    const Eigen::Vector3d& t = tangents[i + 1];
    rNext -= rNext.dot(t) * t;
    rNext.normalize();
    frames[i + 1] = { t, rNext, t.cross(rNext) };
  }
  return frames;
}

Eigen::Vector3d AnyPerpendicular(const Eigen::Vector3d& t)
{
  Eigen::Index axis;
  t.cwiseAbs().minCoeff(&axis);
  Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  e -= e.dot(t) * t;
  return e.normalized();
}

std::vector<double> CumulativeArcLength(const std::vector<Eigen::Vector3d>& points)
{
  std::vector<double> s(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i)
  {
    s[i] = s[i - 1] + (points[i] - points[i - 1]).norm();
  }
  return s;
}

} // namespace foldremoval
