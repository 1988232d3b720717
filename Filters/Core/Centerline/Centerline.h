/**
 * @file Centerline.h
 * @brief The centerline of a colon lumen from a CT volume given as plain arrays, VTK-free.
 *
 * Steps (each chosen to stay robust where haustral folds indent the lumen, and fast on
 * ~512 x 512 x 400 volumes):
 * 1. Lumen mask: voxels whose value is below Isovalue (air), labelled into 6-connected
 *    components by VoxelComponents (runs along x, scanned on NumberOfThreads threads, and a
 *    union-find on the runs), so a whole CT volume costs a few megabytes, not one byte per voxel.
 * 2. Lumen component, by the rule the Colon Lumen Surface filter shares
 *    (SelectLumenComponent, VoxelComponents.h):
 *    - the component of the air voxel nearest to Seed when given, else to StartPoint when
 *      given (within two voxels of the point's voxel, so a point on the wall still counts);
 *    - otherwise the largest air component that touches none of the 12 edges of the volume's
 *      box. Air outside the body fills the corners of a CT volume and reaches its edges; a
 *      colon segment only crosses the box's faces (give a seed if it runs along an edge).
 * 3. Euclidean distance transform D (mm, anisotropic spacing; Felzenszwalb-Huttenlocher exact
 *    separable EDT) of the component, on its bounding box only. The walls are every voxel not
 *    in the component; outside the volume is not a wall, so D stays the distance to the real
 *    wall where the lumen leaves the volume.
 * 4. End points:
 *    - StartPoint and EndPoint when given (world mm; snapped to the nearest component voxel
 *      within two voxels);
 *    - otherwise the component's crossings of the volume's faces (the two largest patches of
 *      its voxels on the faces), each reduced to its most interior voxel (largest D);
 *    - for an end that does not leave the volume (a closed cap), the geodesically farthest
 *      voxel (plain path length through the lumen; two sweeps when no end leaves the volume),
 *      moved back to where the lumen is wide again: the farthest voxel near it whose D is at
 *      least 90 % of the local lumen radius (the centre of the cap).
 * 5. Minimal path between the end points: Dijkstra on the 26-neighbourhood of the component's
 *    voxels (binary heap, compact node index), edge cost = length * (c_i + c_j) / 2 with
 *    c = 1 / (CostEpsilon + (D / Dmax)^CostExponent), Dmax the component's largest D. The
 *    cost grows steeply towards the wall, so the path keeps to the middle through folds.
 * 6. Smoothing: local quadratic regression of the path against its arc length with Gaussian
 *    weights (sigma SmoothingSigma). Unlike plain Gaussian averaging it does not pull the path
 *    towards the inside of bends, and it needs no special treatment at the ends.
 * 7. Recentring (Recenter), on the samples at SampleSpacing, up to three passes (each with
 *    the previous pass's path, stopping when nothing moves by a tenth of a voxel):
 *    - the wall is found along 72 rays in the plane normal to the path (isovalue crossing of
 *      the trilinearly interpolated scalars) and a circle is fitted to those wall points:
 *      least median of squares over circles through ray triples, then Tukey-biweight
 *      reweighting, so partial folds and polyps (which indent only part of the
 *      circumference) weigh nothing; the sample moves to the circle's centre. The planes'
 *      tangents come from the path smoothed over 0.75 median radii (a plane tilted on a
 *      steep fold flank biases the centre, and short-window tangents would feed that back).
 *      A sample keeps no circle when its rays reach the wall on less than 90 % of the
 *      circle (near the volume's faces rays leave it, and a circle fitted to part of the wall
 *      cannot tell a fold's flank from the wall), fewer than half are inliers, or the move
 *      would exceed half the fitted radius.
 *    - Ends: the samples within one median radius of each end take instead the nearest
 *      point of an axis fitted in 3-D over the last two radii (FitEndAxis in the .cpp): a
 *      surface of revolution around a curved axis with a free radius profile, fitted
 *      robustly to the wall points of all those samples' rays. Near an end the tangent, so
 *      the planes' tilt, is least certain, a circle in a tilted plane on a fold's flank is off
 *      centre by about r r' times the tilt, and where the lumen leaves the volume obliquely
 *      the circles are cut off by the face; the fitted axis suffers from neither.
 *    - Samples without a fit follow the path moved by their fitted neighbours' displacement
 *      (Gaussian-weighted, shrunk towards no move), never a polynomial extrapolated from them.
 *    - The result is smoothed by local quadratic regression over half a median radius (at
 *      least a voxel): a circular arc stays unbiased (sigma^4 / (8 R_b^3)), and the line's
 *      curvature follows the lumen's instead of kinking where neighbouring circle centres
 *      differ by a few tenths of a mm (a kink whose radius drops below the lumen's makes the
 *      normal planes cross inside the lumen, which folds a flattened sheet over).
 *    Ends on the volume's faces are then continued along the end tangent onto the face.
 * 8. Uniform resampling at SampleSpacing (adjusted down so the last point is the end), and per
 *    point: ArcLength (mm from the start), Radius (distance to the nearest wall point in 3-D,
 *    searched along 256 directions, isovalue crossing of the trilinear scalars) and a
 *    rotation-minimizing frame (double reflection; Normal starts along InitialNormal projected
 *    normal to the first tangent, or an arbitrary perpendicular when InitialNormal is zero).
 *
 * Errors: std::invalid_argument with a message naming the problem and the fix (volume too
 * small, no air below the isovalue, no lumen component, seed or end points outside the volume
 * or in tissue, end points not connected through the lumen, lumen too short).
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
  bool Recenter = true; ///< move samples to the centre of a robust circle fit to the wall (step 7)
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
