/**
 * @file CenterlineClosedEnds.h
 * @brief A centerline continued into the closed ends of a collapsed colon segment, following
 * the lumen's axis (fitted to the wall a step at a time) instead of a straight line.
 *
 * Colon Centerline (Segments = All) calls it for every segment's line after
 * ComputeCenterline: the Core stops a closed end where the lumen is wide again, up to 2.5
 * local radii before the cap, which would take that much from the segment's coverage and
 * leave the last fold before a collapse without a line. Documentation/Design/Centerline.md
 * ("Closed ends") has the rule and the figures.
 *
 * @sa Centerline.h, CenterlineWallFit.h
 */
#ifndef FoldRemoval_CenterlineClosedEnds_h
#define FoldRemoval_CenterlineClosedEnds_h

#include "Centerline.h"

#include <Eigen/Core>

#include <functional>

namespace foldremoval
{

/// The lumen's volume at a world point (mm): its scalar there (HU, trilinear), +inf outside.
using VolumeValueAt = std::function<double(const Eigen::Vector3d&)>;

struct ClosedEndOptions
{
  double Isovalue = -500.0; ///< HU; the lumen is below it
  double Step = 1.0;        ///< mm between the added points (the line's SampleSpacing)
  /// Longest continuation, in the line's largest Radius (the Core stops up to 2.5 local
  /// radii before a cap).
  double MaximumRadii = 4.0;
  /// true: follow the lumen's axis, fitted to the wall ahead (see ExtendClosedEnds); false:
  /// straight along the end tangent (the rule before; kept for comparison).
  bool FollowLumen = true;
  int Rays = 32; ///< rays in each cross-section plane of a fit
};

/**
 * Continues `line` at each end that closes inside the volume (not within a voxel of a face
 * of `grid`), in Step mm steps while the point a step further still lies in the lumen (below
 * Isovalue), at most MaximumRadii of its largest Radius. With FollowLumen, each round fits
 * the lumen's axis (centerline::FitEndAxis: a surface of revolution around a curved axis
 * with a free radius profile, so that ring folds and the narrowing into the cap are part of
 * the model) to the wall points found along Rays rays across the line at its last points
 * (about one typical radius of line) and at points predicted straight on from its end for as
 * long again, up to where the lumen is narrower than half its typical radius (a cap's apex or
 * a fold's crest); the points added are the fitted axis' over the first half of the
 * prediction, and the tangent becomes the axis' there. Where a fit fails, one straight step.
 * Added points get the shortest wall distance along 16 rays across the line as Radius;
 * ArcLength and the Frames (Normal along initialNormal at the start when nonzero) are
 * recomputed when points were added. Returns the number of points added.
 */
int ExtendClosedEnds(CenterlineResult& line, const VolumeGrid& grid, const VolumeValueAt& value,
  const ClosedEndOptions& options, const Eigen::Vector3d& initialNormal);

} // namespace foldremoval

#endif
