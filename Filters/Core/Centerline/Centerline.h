/**
 * @file Centerline.h
 * @brief The centerline of a colon lumen in a CT volume given as plain arrays, VTK-free.
 *
 * ComputeCenterline takes the air below Isovalue, picks the lumen's component (the one
 * holding Seed or StartPoint, else the largest that touches none of the box's edges), takes
 * its exact Euclidean distance transform D, finds the end points (the user's, else the
 * lumen's two crossings of the volume's faces, else the centres of its closed caps) and the
 * minimal path between them through the lumen's voxels with the cost
 * c = 1 / (CostEpsilon + (D / Dmax)^CostExponent), which keeps it in the middle through
 * folds. The path is then smoothed by local quadratic regression, recentred (Recenter) on
 * robust circle fits to the wall in its normal planes and on axes fitted in 3-D near its
 * ends, continued onto the faces it crosses, and resampled at SampleSpacing; every point
 * gets its arc length, its distance to the nearest wall point (Radius) and a
 * rotation-minimizing frame (Normal along InitialNormal at the start when given).
 *
 * Documentation/Design/Centerline.md describes the steps one by one, the choices made and
 * their reasons, the accuracy reached and the limits.
 *
 * @warning Bad input throws std::invalid_argument with a message naming the problem and the
 * fix (volume too small, no air below the isovalue, no lumen component, seed or end points
 * outside the volume or in tissue, end points not connected through the lumen, lumen too
 * short).
 *
 * @sa VoxelComponents.h (SelectLumenComponent), RotationMinimizingFrame.h, Flatten.h
 */
#ifndef FoldRemoval_Centerline_h
#define FoldRemoval_Centerline_h

#include "RotationMinimizingFrame.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace foldremoval
{

/// Geometry of a voxel grid (VTK image data layout: x fastest; world = Origin + index * Spacing).
struct VolumeGrid
{
  std::array<int, 3> Dimensions{ { 0, 0, 0 } };
  std::array<double, 3> Spacing{ { 1.0, 1.0, 1.0 } }; ///< mm, may differ per axis
  std::array<double, 3> Origin{ { 0.0, 0.0, 0.0 } };  ///< mm, centre of voxel (0, 0, 0)
};

struct CenterlineOptions
{
  double Isovalue = -500.0;            ///< HU; the lumen is below it
  std::optional<Eigen::Vector3d> Seed; ///< world point inside the lumen (mm); picks the component
  std::optional<Eigen::Vector3d> StartPoint; ///< world mm; give both end points or neither
  std::optional<Eigen::Vector3d> EndPoint;
  double SampleSpacing = 1.0; ///< output point spacing along the path, mm
  double CostExponent = 2.0;  ///< p in c = 1 / (eps + (D / Dmax)^p)
  double CostEpsilon = 1e-3;  ///< eps, relative (D is divided by Dmax)
  double SmoothingSigma =
    0.0;                ///< mm; <= 0: automatic, max(2 voxels, a quarter of the median radius)
  bool Recenter = true; ///< move samples to the centre of robust fits to the wall
  Eigen::Vector3d InitialNormal = Eigen::Vector3d::Zero(); ///< frame's first Normal (zero: any)
  int NumberOfThreads = 0;                                 ///< 0 = all hardware threads
  /// Called with the fraction done (0..1); return false to abort (the result then has
  /// Aborted = true and no points).
  std::function<bool(double)> Progress;
};

struct CenterlineResult
{
  std::vector<Eigen::Vector3d> Points; ///< world mm, uniform arc-length spacing
  std::vector<double> ArcLength;       ///< mm, 0 at the start
  std::vector<double> Radius;          ///< distance from the point to the nearest wall point, mm
  std::vector<Frame> Frames;           ///< rotation-minimizing frames (Binormal = Tangent x Normal)
  bool Aborted = false;

  // Diagnostics.
  std::int64_t LumenVoxels = 0; ///< voxels of the chosen component
  int NumberOfAirComponents = 0;
  std::string EndPointMethod;           ///< "user", "faces", "faces+farthest", "farthest"
  std::vector<Eigen::Vector3d> RawPath; ///< voxel centres of the minimal path, world mm
  int RecenteredSamples = 0;            ///< samples fitted in the last recentring pass
  /// Wall-clock seconds per stage: mask+components, distance transform, end points+path,
  /// smoothing+recentring+radius+frames.
  std::array<double, 4> StageSeconds{ { 0, 0, 0, 0 } };
};

/**
 * Computes the centerline (see the file comment). scalars holds Dimensions[0] * [1] * [2]
 * values, x fastest. Throws std::invalid_argument on bad input.
 */
template <typename T>
CenterlineResult ComputeCenterline(
  const VolumeGrid& grid, const T* scalars, const CenterlineOptions& options);

extern template CenterlineResult ComputeCenterline<float>(
  const VolumeGrid&, const float*, const CenterlineOptions&);
extern template CenterlineResult ComputeCenterline<double>(
  const VolumeGrid&, const double*, const CenterlineOptions&);
extern template CenterlineResult ComputeCenterline<std::int16_t>(
  const VolumeGrid&, const std::int16_t*, const CenterlineOptions&);
extern template CenterlineResult ComputeCenterline<std::uint16_t>(
  const VolumeGrid&, const std::uint16_t*, const CenterlineOptions&);
extern template CenterlineResult ComputeCenterline<std::int32_t>(
  const VolumeGrid&, const std::int32_t*, const CenterlineOptions&);

/**
 * Exact squared Euclidean distance transform (Felzenszwalb-Huttenlocher) of a 3-D binary
 * image: for every voxel, the squared distance (mm^2) to the nearest voxel with inside == 0.
 * Voxels outside the grid are not sites. Returns +inf everywhere when there is no site.
 * Exposed for testing; the centerline uses a run-based variant of the same passes.
 */
std::vector<float> SquaredDistanceTransform(const std::array<int, 3>& dims,
  const std::array<double, 3>& spacing, const std::vector<std::uint8_t>& inside);

} // namespace foldremoval

#endif
