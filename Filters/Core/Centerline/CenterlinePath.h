/**
 * @file CenterlinePath.h
 * @brief Smoothing, resampling and comparison of the centerline's polyline.
 *
 * Internal to the Centerline stage (steps 6 to 8 of Documentation/Design/Centerline.md).
 *
 * @sa Centerline.h
 */
#ifndef FoldRemoval_CenterlinePath_h
#define FoldRemoval_CenterlinePath_h

#include "Centerline.h"

#include <Eigen/Core>

#include <vector>

namespace foldremoval
{
namespace centerline
{

/// Local quadratic regression of points against a parameter (arc length) with Gaussian
/// weights times per-point weights, evaluated at every point's parameter. Points with zero
/// weight take the fit of their neighbours: the kernel widens to the distance of the nearest
/// weighted point, so an untrusted stretch at an end is extrapolated from a stretch of
/// trusted points at least as long, not from a narrow (unstable) window.
std::vector<Eigen::Vector3d> SmoothPath(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& s, const std::vector<double>& pointWeights, double sigma);

/// SmoothPath over the path's own cumulative arc length, every point weighted 1.
std::vector<Eigen::Vector3d> SmoothPath(const std::vector<Eigen::Vector3d>& points, double sigma);

/**
 * Observations for the samples that kept no circle fit (weight 0): their own position moved
 * by the fitted samples' displacements (moved - path) averaged with Gaussian weights (sigma)
 * and shrunk towards zero by a prior worth half a sample. So a stretch without fits (near
 * a face, where rays leave the volume) follows the minimal path, corrected as its fitted
 * neighbours are, and never a polynomial extrapolated from them.
 */
std::vector<Eigen::Vector3d> CarryDisplacement(const std::vector<Eigen::Vector3d>& path,
  const std::vector<Eigen::Vector3d>& moved, const std::vector<double>& weight,
  const std::vector<double>& s, double sigma);

/// Moves an end of the path that lies within `reach` of the volume's box of voxel centres
/// onto it, along the end tangent (a face crossing's most interior voxel sits off the
/// axis where the lumen meets the face obliquely). first: the start, else the end.
void ExtendToFace(
  std::vector<Eigen::Vector3d>& path, bool first, const VolumeGrid& grid, double reach);

/// Points at uniform arc length along a polyline, spacing at most `spacing`, both ends kept.
std::vector<Eigen::Vector3d> ResampleUniform(
  const std::vector<Eigen::Vector3d>& points, double spacing);

/// Drops consecutive duplicates (RMF and tangents need distinct points).
std::vector<Eigen::Vector3d> RemoveDuplicates(
  const std::vector<Eigen::Vector3d>& points, double tolerance);

/// Largest distance from a point of `path` to the polyline `reference` (searched near the
/// same index: both are uniform resamplings of nearly the same curve).
double LargestDeviation(
  const std::vector<Eigen::Vector3d>& path, const std::vector<Eigen::Vector3d>& reference);

} // namespace centerline
} // namespace foldremoval

#endif
