/**
 * @file RotationMinimizingFrame.h
 * @brief Rotation-minimizing frames along a polyline (double-reflection method), VTK-free.
 *
 * Wang, Juttler, Zheng, Liu, "Computation of rotation minimizing frames", ACM TOG 27(1), 2008.
 * The frame does not twist about the tangent: it is the frame a curve "carries" without
 * spinning, which is what straightening a tube needs. Shared by the Colon CT Phantom (to
 * place folds and polyps around the path), the centerline and the flattening.
 *
 * @sa Documentation/Design/Centerline.md
 */
#ifndef FoldRemoval_RotationMinimizingFrame_h
#define FoldRemoval_RotationMinimizingFrame_h

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace foldremoval
{

struct Frame
{
  Eigen::Vector3d Tangent;
  Eigen::Vector3d Normal;
  Eigen::Vector3d Binormal;
};

/// Unit tangents of a polyline (central differences, one-sided at the ends).
std::vector<Eigen::Vector3d> PolylineTangents(const std::vector<Eigen::Vector3d>& points);

/// Rotation-minimizing frames at every point of the polyline. initialNormal is projected
/// onto the plane normal to the first tangent; when it is (nearly) parallel to the tangent,
/// an arbitrary perpendicular is used. Requires at least two distinct points.
std::vector<Frame> RotationMinimizingFrames(
  const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& initialNormal);

/// Any unit vector perpendicular to the unit vector t: the coordinate axis least aligned
/// with t, made orthogonal to it.
Eigen::Vector3d AnyPerpendicular(const Eigen::Vector3d& t);

/// Cumulative arc length at each point (first is 0).
std::vector<double> CumulativeArcLength(const std::vector<Eigen::Vector3d>& points);

} // namespace foldremoval

#endif
