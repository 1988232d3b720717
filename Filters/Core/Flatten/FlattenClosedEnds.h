/**
 * @file FlattenClosedEnds.h
 * @brief Where a colon segment's surface closes over an end of its centerline (a collapsed
 * segment's cap), the plane that opens it where the lumen narrows into the collapse.
 *
 * Colon Flatten opens each segment's surface with these before cutting it (a closed tube
 * cannot be cut open along a line). Documentation/Design/Flatten.md ("Several colon
 * segments") has the rule, its reasons and the figures.
 *
 * @sa Flatten.h
 */
#ifndef FoldRemoval_FlattenClosedEnds_h
#define FoldRemoval_FlattenClosedEnds_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace foldremoval
{

/// The fraction of a segment's typical lumen radius at which a closed end is opened by
/// default: deep in the narrowing, so that the sheet reaches past the last fold before the
/// collapse with room for the stretch's end band (Documentation/Design/Flatten.md).
constexpr double DefaultClosedEndFraction = 0.1;

/// A plane that opens a closed end: the cells whose centroid lies at or beyond it, (c -
/// Origin) . Normal >= 0, are dropped. Normal points out of the segment along its line.
struct ClosedEndPlane
{
  Eigen::Vector3d Origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d Normal = Eigen::Vector3d::UnitX();
  bool AtLineEnd = true; ///< the line's last point's end (false: its first point's)
  double Radius = 0.0;   ///< the lumen's radius at the plane, mm
  double Typical = 0.0;  ///< the segment's typical lumen radius, mm
};

/**
 * The lumen's radius at p across the unit direction t: the median distance from p of the
 * points within `slab` mm of the plane through p across t (0 when there is none). Unlike the
 * distance to the nearest surface point it is not shortened by a cap just ahead.
 */
double LumenRadiusAcross(
  const PointMatrix& points, const Eigen::Vector3d& p, const Eigen::Vector3d& t, double slab);

/**
 * The planes that open a segment's surface (points; cells as VTK-style offsets, size cells
 * + 1, into connectivity) at the ends of its line (at least 3 points) that it closes over:
 * an end is closed when no boundary edge (used by one cell) lies within 1.5 lumen radii +
 * 2 mm of it (the lumen radius there: the distance to the nearest surface point). The
 * segment's typical radius is the median LumenRadiusAcross (slab: half the line's mean
 * spacing; across the chord over two points either side) at up to 64 points spread along
 * the line. When the radius at the line's end is at least `fraction` of the typical one, the
 * plane moves on beyond the end along the end tangent, in steps of the line's spacing, while
 * the radius there stays at least that; otherwise it moves inwards from the end (at most half
 * the line) to the first point where it is. Empty when both ends are open.
 */
std::vector<ClosedEndPlane> FindClosedEndPlanes(const PointMatrix& points,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity,
  const std::vector<Eigen::Vector3d>& line, double fraction = DefaultClosedEndFraction);

/// Per cell, whether it is kept: its centroid lies before every plane, and (when there is a
/// plane) it belongs to the piece of such cells, connected through shared points, with the most
/// cells (a plane deep in the narrowing can cut a strip of the cap off from the tube).
std::vector<char> CellsBeforePlanes(const PointMatrix& points,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity,
  const std::vector<ClosedEndPlane>& planes);

} // namespace foldremoval

#endif
