#include "CenterlinePath.h"

#include "RotationMinimizingFrame.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace foldremoval
{
namespace centerline
{

namespace
{

/// Distance (in s) from each point to the nearest point of positive weight; +inf everywhere
/// when there is none.
std::vector<double> GapToWeighted(
  const std::vector<double>& s, const std::vector<double>& pointWeights)
{
  const std::size_t n = s.size();
  std::vector<double> gap(n, std::numeric_limits<double>::infinity());
  double last = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i)
  {
    if (pointWeights[i] > 0.0)
    {
      last = s[i];
    }
    gap[i] = s[i] - last;
  }
  last = std::numeric_limits<double>::infinity();
  for (std::size_t i = n; i-- > 0;)
  {
    if (pointWeights[i] > 0.0)
    {
      last = s[i];
    }
    gap[i] = std::min(gap[i], last - s[i]);
  }
  return gap;
} // GapToWeighted

/// The weighted local quadratic fit of the points against s, evaluated at s_i, over the
/// points within three widths. Ill-conditioned (fewer than four points, or a singular
/// system): the weighted mean, else point i itself.
Eigen::Vector3d QuadraticFitAt(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& s, const std::vector<double>& pointWeights, std::size_t i,
  double width)
{
  const double reach = 3.0 * width;
  const std::size_t lo =
    static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), s[i] - reach) - s.begin());
  const std::size_t hi =
    static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), s[i] + reach) - s.begin());
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d rhs = Eigen::Matrix3d::Zero(); // columns: x, y, z
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  int used = 0;
  for (std::size_t j = lo; j < hi; ++j)
  {
    const double u = (s[j] - s[i]) / width;
    const double w = pointWeights[j] * std::exp(-0.5 * u * u);
    if (!(w > 0.0))
    {
      continue;
    }
    const Eigen::Vector3d basis(1.0, u, u * u);
    normal.noalias() += w * basis * basis.transpose();
    rhs.noalias() += w * basis * points[j].transpose();
    mean += w * points[j];
    wsum += w;
    ++used;
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
  const Eigen::Matrix3d coefficients = ldlt.solve(rhs);
  const bool ok = used >= 4 && ldlt.info() == Eigen::Success && coefficients.allFinite() &&
    std::abs(ldlt.vectorD().minCoeff()) > 1e-9 * std::abs(ldlt.vectorD().maxCoeff());
  return ok ? Eigen::Vector3d(coefficients.row(0).transpose())
            : (wsum > 0.0 ? Eigen::Vector3d(mean / wsum) : points[i]);
} // QuadraticFitAt

} // namespace

std::vector<Eigen::Vector3d> SmoothPath(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& s, const std::vector<double>& pointWeights, double sigma)
{
  const std::size_t n = points.size();
  if (n < 3 || !(sigma > 0.0))
  {
    return points;
  }
  const std::vector<double> gap = GapToWeighted(s, pointWeights);
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!std::isfinite(gap[i]))
    {
      return points; // no weighted point at all
    }
    out[i] = QuadraticFitAt(points, s, pointWeights, i, std::max(sigma, gap[i]));
  }
  return out;
}

std::vector<Eigen::Vector3d> SmoothPath(const std::vector<Eigen::Vector3d>& points, double sigma)
{
  return SmoothPath(
    points, CumulativeArcLength(points), std::vector<double>(points.size(), 1.0), sigma);
}

std::vector<Eigen::Vector3d> CarryDisplacement(const std::vector<Eigen::Vector3d>& path,
  const std::vector<Eigen::Vector3d>& moved, const std::vector<double>& weight,
  const std::vector<double>& s, double sigma)
{
  const std::size_t n = path.size();
  std::vector<Eigen::Vector3d> out = moved;
  constexpr double prior = 0.5;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (weight[i] > 0.0)
    {
      continue;
    }
    const std::size_t lo = static_cast<std::size_t>(
      std::lower_bound(s.begin(), s.end(), s[i] - 3.0 * sigma) - s.begin());
    const std::size_t hi = static_cast<std::size_t>(
      std::upper_bound(s.begin(), s.end(), s[i] + 3.0 * sigma) - s.begin());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double wsum = prior;
    for (std::size_t j = lo; j < hi; ++j)
    {
      if (weight[j] > 0.0)
      {
        const double u = (s[j] - s[i]) / sigma;
        const double w = weight[j] * std::exp(-0.5 * u * u);
        sum += w * (moved[j] - path[j]);
        wsum += w;
      }
    }
    out[i] = path[i] + sum / wsum;
  }
  return out;
}

void ExtendToFace(
  std::vector<Eigen::Vector3d>& path, bool first, const VolumeGrid& grid, double reach)
{
  const std::size_t n = path.size();
  if (n < 3)
  {
    return;
  }
  const std::size_t e = first ? 0 : n - 1;
  const std::size_t inner =
    first ? std::min<std::size_t>(2, n - 1) : n - 1 - std::min<std::size_t>(2, n - 1);
  const Eigen::Vector3d dir = (path[e] - path[inner]).normalized();
  double tExit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    const double lo = grid.Origin[a],
                 hi = grid.Origin[a] + (grid.Dimensions[a] - 1) * grid.Spacing[a];
    if (dir[a] > 1e-12)
    {
      tExit = std::min(tExit, (hi - path[e][a]) / dir[a]);
    }
    else if (dir[a] < -1e-12)
    {
      tExit = std::min(tExit, (lo - path[e][a]) / dir[a]);
    }
  }
  if (std::isfinite(tExit) && tExit > 0.0 && tExit <= reach)
  {
    const Eigen::Vector3d end = path[e] + tExit * dir;
    if (first)
    {
      path.insert(path.begin(), end);
    }
    else
    {
      path.push_back(end);
    }
  }
}

std::vector<Eigen::Vector3d> ResampleUniform(
  const std::vector<Eigen::Vector3d>& points, double spacing)
{
  const std::vector<double> s = CumulativeArcLength(points);
  const double length = s.back();
  const int segments = std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
  std::vector<Eigen::Vector3d> out;
  out.reserve(segments + 1);
  std::size_t j = 0;
  for (int k = 0; k <= segments; ++k)
  {
    const double target = length * k / segments;
    while (j + 2 < points.size() && s[j + 1] < target)
    {
      ++j;
    }
    const double span = s[j + 1] - s[j];
    const double t = span > 0.0 ? std::min(1.0, std::max(0.0, (target - s[j]) / span)) : 0.0;
    out.push_back((1.0 - t) * points[j] + t * points[j + 1]);
  }
  return out;
}

std::vector<Eigen::Vector3d> RemoveDuplicates(
  const std::vector<Eigen::Vector3d>& points, double tolerance)
{
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points)
  {
    if (out.empty() || (p - out.back()).norm() > tolerance)
    {
      out.push_back(p);
    }
  }
  return out;
}

double LargestDeviation(
  const std::vector<Eigen::Vector3d>& path, const std::vector<Eigen::Vector3d>& reference)
{
  double worst = 0.0;
  const std::size_t m = reference.size();
  for (std::size_t i = 0; i < path.size(); ++i)
  {
    const std::size_t centre =
      m > 1 ? std::min(m - 2, i * (m - 1) / std::max<std::size_t>(1, path.size() - 1)) : 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = centre > 4 ? centre - 4 : 0; j + 1 < m && j <= centre + 4; ++j)
    {
      const Eigen::Vector3d ab = reference[j + 1] - reference[j];
      const double t = std::min(
        1.0, std::max(0.0, (path[i] - reference[j]).dot(ab) / std::max(1e-300, ab.squaredNorm())));
      best = std::min(best, (reference[j] + t * ab - path[i]).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

} // namespace centerline
} // namespace foldremoval
