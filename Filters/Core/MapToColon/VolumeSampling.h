/**
 * @file VolumeSampling.h
 * @brief From 3-D positions in a CT volume's world coordinates to the volume's voxels: the
 *        structured index of a point, its nearest voxel, the trilinear value there, and the
 *        index plane (slice) through a point. Used by Map To Colon to relate sheet points,
 *        through their OriginalCoordinates, to the CT volume.
 *
 * The geometry is VTK's image geometry without VTK: a point of structured index (i, j, k)
 * (within Extent, which need not start at 0) lies at
 *     x = Origin + Direction diag(Spacing) (i, j, k)^T,
 * Direction a rotation (or any invertible matrix: the inverse is used, not the transpose).
 * The voxel values are read through a callback on the linear point id
 * (i - i0) + nx ((j - j0) + ny (k - k0)), so the caller keeps its own array type.
 */
#ifndef foldremoval_VolumeSampling_h
#define foldremoval_VolumeSampling_h

#include <Eigen/Dense>

#include <array>
#include <functional>
#include <vector>

namespace foldremoval
{
/// A volume's geometry (mm, world coordinates).
struct VolumeGeometry
{
  std::array<int, 6> Extent{ { 0, -1, 0, -1, 0, -1 } }; ///< i0, i1, j0, j1, k0, k1 (inclusive)
  Eigen::Vector3d Origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d Spacing = Eigen::Vector3d::Ones();
  Eigen::Matrix3d Direction = Eigen::Matrix3d::Identity();

  /// Points along index axis `axis` (0, 1, 2); 0 for an empty extent.
  int Dimension(int axis) const;
  /// True when some axis has no point (an empty volume).
  bool IsEmpty() const;
  /// The linear point id of a structured index inside the extent.
  long long PointId(const std::array<int, 3>& ijk) const;
  /// The position of a structured index (need not be an integer index).
  Eigen::Vector3d PhysicalPoint(const Eigen::Vector3d& ijk) const;
  /// The continuous structured index of a position.
  Eigen::Vector3d ContinuousIndex(const Eigen::Vector3d& x) const;
};

/**
 * Throws std::invalid_argument naming the problem when the grid cannot be sampled: an
 * empty extent, a spacing that is zero, negative or not finite, a direction matrix that is
 * singular or not finite.
 */
void CheckVolumeGrid(const VolumeGeometry& grid);

/**
 * The nearest voxel of a position: its continuous index rounded. False (and `ijk` the
 * rounded index anyway) when that voxel is outside the extent, i.e. the position is more
 * than half a voxel outside the volume's points.
 */
bool NearestVoxel(const VolumeGeometry& grid, const Eigen::Vector3d& x, std::array<int, 3>& ijk);

/**
 * The value at a position, interpolated trilinearly between the 8 voxels around it (along
 * an axis of one point, that point's value). NaN outside the volume's points (beyond a
 * relative 1e-9 of a voxel).
 */
double SampleTrilinear(const VolumeGeometry& grid, const std::function<double(long long)>& value,
  const Eigen::Vector3d& x);

/// Where a set of points lies in a volume: per point, as NearestVoxel and SampleTrilinear.
struct VolumeMapping
{
  std::vector<std::array<int, 3>> VoxelIndex; ///< nearest voxel; -1 -1 -1 when outside
  std::vector<double> Value;                  ///< trilinear value; NaN when outside
  int Outside = 0;                            ///< points whose nearest voxel is outside
};

/**
 * Maps every point (CheckVolumeGrid first). `progress` gets the fraction done every few
 * thousand points and returns false to stop (the mapping then has fewer entries than
 * points).
 */
VolumeMapping MapPointsToVolume(const VolumeGeometry& grid,
  const std::vector<Eigen::Vector3d>& points, const std::function<double(long long)>& value,
  const std::function<bool(double)>& progress = nullptr);

/**
 * The index plane along `axis` (0 i, 1 j, 2 k) through a position: its nearest index along
 * that axis, clamped into the extent (a position outside the volume gets the nearest face's
 * plane). Throws std::invalid_argument for an axis outside 0..2.
 */
int SliceIndex(const VolumeGeometry& grid, const Eigen::Vector3d& x, int axis);
} // namespace foldremoval

#endif
