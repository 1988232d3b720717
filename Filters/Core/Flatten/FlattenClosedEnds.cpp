#include "FlattenClosedEnds.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace foldremoval
{

double LumenRadiusAcross(
  const PointMatrix& points, const Eigen::Vector3d& p, const Eigen::Vector3d& t, double slab)
{
  std::vector<double> distances;
  for (Eigen::Index q = 0; q < points.rows(); ++q)
  {
    const Eigen::Vector3d d = points.row(q).transpose() - p;
    if (std::abs(d.dot(t)) <= slab)
    {
      distances.push_back(d.norm());
    }
  }
  if (distances.empty())
  {
    return 0.0;
  }
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  return distances[distances.size() / 2];
}

namespace
{

/// The ends of the edges used by one cell (the surface's open rims).
std::vector<Eigen::Vector3d> BoundaryPoints(const PointMatrix& points,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity)
{
  std::map<std::pair<std::int64_t, std::int64_t>, int> uses;
  for (std::size_t c = 0; c + 1 < offsets.size(); ++c)
  {
    const std::int64_t begin = offsets[c], size = offsets[c + 1] - offsets[c];
    for (std::int64_t k = 0; k < size; ++k)
    {
      const std::int64_t a = connectivity[begin + k], b = connectivity[begin + (k + 1) % size];
      ++uses[{ std::min(a, b), std::max(a, b) }];
    }
  }
  std::vector<Eigen::Vector3d> rim;
  for (const auto& [edge, count] : uses)
  {
    if (count == 1)
    {
      rim.emplace_back(points.row(edge.first).transpose());
    }
  }
  return rim;
}

} // namespace

std::vector<ClosedEndPlane> FindClosedEndPlanes(const PointMatrix& points,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity,
  const std::vector<Eigen::Vector3d>& line, double fraction)
{
  std::vector<ClosedEndPlane> planes;
  const std::int64_t n = static_cast<std::int64_t>(line.size());
  if (n < 3 || points.rows() == 0)
  {
    return planes;
  }
  const std::vector<Eigen::Vector3d> rim = BoundaryPoints(points, offsets, connectivity);
  const std::int64_t back = std::min<std::int64_t>(5, n - 1);
  // The line's tangent at point k (the chord over two points either side) and the lumen's
  // radius across it, in a slab of half the line's mean spacing.
  const auto tangentAt = [&line, n](std::int64_t k)
  {
    const Eigen::Vector3d chord =
      line[std::min<std::int64_t>(k + 2, n - 1)] - line[std::max<std::int64_t>(k - 2, 0)];
    return chord.norm() > 0.0 ? Eigen::Vector3d(chord.normalized()) : Eigen::Vector3d::UnitX();
  };
  double length = 0.0;
  for (std::int64_t k = 1; k < n; ++k)
  {
    length += (line[k] - line[k - 1]).norm();
  }
  const double slab = 0.5 * length / static_cast<double>(n - 1);
  const auto radiusAt = [&](std::int64_t k)
  { return LumenRadiusAcross(points, line[k], tangentAt(k), slab); };
  // The segment's typical lumen radius: the median radius at up to 64 points along the line.
  std::vector<double> sampled;
  const std::int64_t samples = std::min<std::int64_t>(64, n);
  for (std::int64_t k = 0; k < samples; ++k)
  {
    sampled.push_back(radiusAt(k * (n - 1) / std::max<std::int64_t>(1, samples - 1)));
  }
  std::nth_element(sampled.begin(), sampled.begin() + sampled.size() / 2, sampled.end());
  const double typical = sampled[sampled.size() / 2];
  for (const auto& [endId, beforeId] :
    { std::make_pair(n - 1, n - 1 - back), std::make_pair(std::int64_t(0), back) })
  {
    const Eigen::Vector3d end = line[endId], before = line[beforeId];
    double radius = std::numeric_limits<double>::infinity();
    for (Eigen::Index p = 0; p < points.rows(); ++p)
    {
      radius = std::min(radius, (points.row(p).transpose() - end).norm());
    }
    double toRim = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& r : rim)
    {
      toRim = std::min(toRim, (r - end).norm());
    }
    if (toRim <= 1.5 * radius + 2.0 || !((end - before).norm() > 0.0))
    {
      continue;
    }
    // Where the lumen's radius falls below half the typical one: beyond the line's end, along
    // its end tangent, when the lumen is still that wide at the end (a line that stops short
    // of the cap, as the one-component rule's does); else inwards from the end (at most half
    // the line) to the first point where it is that wide again.
    const std::int64_t inward = endId == 0 ? 1 : -1;
    std::int64_t at = endId;
    for (std::int64_t k = 0; k < n / 2 && radiusAt(at) < fraction * typical; ++k)
    {
      at += inward;
    }
    ClosedEndPlane plane;
    plane.AtLineEnd = endId != 0;
    plane.Typical = typical;
    plane.Normal = endId == 0 ? Eigen::Vector3d(-tangentAt(at)) : tangentAt(at);
    plane.Origin = line[at];
    if (at == endId)
    {
      for (int k = 1; k <= static_cast<int>(4.0 * typical / slab); ++k)
      {
        const Eigen::Vector3d next = end + (2.0 * slab * k) * plane.Normal;
        if (LumenRadiusAcross(points, next, plane.Normal, slab) < fraction * typical)
        {
          break;
        }
        plane.Origin = next;
      }
    }
    plane.Radius = LumenRadiusAcross(points, plane.Origin, plane.Normal, slab);
    planes.push_back(plane);
  }
  return planes;
}

std::vector<char> CellsBeforePlanes(const PointMatrix& points,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity,
  const std::vector<ClosedEndPlane>& planes)
{
  const std::size_t cells = offsets.empty() ? 0 : offsets.size() - 1;
  std::vector<char> keep(cells, 1);
  for (std::size_t c = 0; c < cells; ++c)
  {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    const std::int64_t size = offsets[c + 1] - offsets[c];
    for (std::int64_t k = offsets[c]; k < offsets[c + 1]; ++k)
    {
      centroid += points.row(connectivity[k]).transpose();
    }
    centroid /= static_cast<double>(std::max<std::int64_t>(1, size));
    for (const ClosedEndPlane& plane : planes)
    {
      keep[c] = keep[c] && (centroid - plane.Origin).dot(plane.Normal) < 0.0;
    }
  }
  if (planes.empty())
  {
    return keep;
  }
  // Of the kept cells, the piece with the most cells: a plane deep in the narrowing can cut a
  // strip of the cap off from the tube.
  return LargestConnectedPiece(points.rows(), offsets, connectivity, keep);
}

} // namespace foldremoval
