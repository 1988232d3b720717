/**
 * @file WallIntensity.h
 * @brief CT values in the colon wall under each point of a surface or sheet: a trilinear
 *        sampler over a plain voxel array, vertex normals, and the mean and maximum of the
 *        volume along each point's wall normal over a slab [SlabStart, SlabStart + SlabDepth].
 *
 * The sampler works on any voxel type through a template over a plain array with origin and
 * spacing (axis-aligned voxels, x fastest, the layout of vtkImageData's scalars), so the
 * caller passes its array without a copy. Point p's slab is sampled at the midpoints
 * t_k = SlabStart + SlabDepth (k + 1/2) / NumberOfSamples, k = 0 .. NumberOfSamples - 1, of
 * the normal line p + t n: WallMean is the midpoint rule's mean of the volume over the slab,
 * WallMax the largest sample. Samples outside the volume are left out; a point with none
 * inside has NaN for both (no data, not a value).
 */
#ifndef FoldRemoval_WallIntensity_h
#define FoldRemoval_WallIntensity_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <stdexcept>

namespace foldremoval
{

/// A scalar volume as a plain array: value of voxel (i, j, k) at
/// Values[i + Dimensions[0] (j + Dimensions[1] k)], centred at Origin + (i, j, k) * Spacing.
template <typename T>
struct VoxelGrid
{
  const T* Values = nullptr;
  int Dimensions[3] = { 0, 0, 0 };
  double Origin[3] = { 0.0, 0.0, 0.0 };
  double Spacing[3] = { 1.0, 1.0, 1.0 };
  std::ptrdiff_t Components = 1; ///< values per voxel; component 0 is sampled

  /// The trilinear interpolation at point p (mm); false (value untouched) outside the box of
  /// voxel centres.
  bool Sample(const Eigen::Vector3d& p, double& value) const
  {
    std::ptrdiff_t base[3];
    double frac[3];
    for (int d = 0; d < 3; ++d)
    {
      const double u = (p[d] - this->Origin[d]) / this->Spacing[d];
      const double last = static_cast<double>(this->Dimensions[d] - 1);
      if (!(u >= -1e-9 && u <= last + 1e-9))
      {
        return false;
      }
      const double clamped = std::min(std::max(u, 0.0), last);
      double whole = std::floor(clamped);
      if (whole >= last && this->Dimensions[d] > 1)
      {
        whole = last - 1.0;
      }
      base[d] = static_cast<std::ptrdiff_t>(whole);
      frac[d] = this->Dimensions[d] > 1 ? clamped - whole : 0.0;
    }
    const std::ptrdiff_t nx = this->Dimensions[0], nxy = nx * this->Dimensions[1];
    const std::ptrdiff_t step[3] = { this->Dimensions[0] > 1 ? 1 : 0,
      this->Dimensions[1] > 1 ? nx : 0, this->Dimensions[2] > 1 ? nxy : 0 };
    const std::ptrdiff_t origin = base[0] + nx * base[1] + nxy * base[2];
    double result = 0.0;
    for (int corner = 0; corner < 8; ++corner)
    {
      double w = 1.0;
      std::ptrdiff_t index = origin;
      for (int d = 0; d < 3; ++d)
      {
        const bool upper = (corner >> d) & 1;
        w *= upper ? frac[d] : 1.0 - frac[d];
        index += upper ? step[d] : 0;
      }
      if (w != 0.0)
      {
        result += w * static_cast<double>(this->Values[index * this->Components]);
      }
    }
    value = result;
    return true;
  }
};

struct WallSlabOptions
{
  double SlabStart = 0.0;  ///< mm along the normal where the slab begins (>= 0)
  double SlabDepth = 2.0;  ///< mm, > 0
  int NumberOfSamples = 8; ///< >= 1
  /// Called with the fraction done; return false to abort (the result's Aborted is set).
  std::function<bool(double)> Progress;
};

struct WallSlabResult
{
  Eigen::VectorXd Mean;  ///< per point; NaN where no sample fell inside the volume
  Eigen::VectorXd Max;   ///< per point; NaN likewise
  int PointsOutside = 0; ///< points without any sample inside the volume
  bool Aborted = false;
};

/**
 * Unit vertex normals of a triangle mesh: the area-weighted sum of the normals of the
 * triangles around each vertex (counter-clockwise side); a vertex of no triangle, or whose
 * sum vanishes, gets (0, 0, 0).
 */
PointMatrix VertexNormals(const PointMatrix& points, const TriangleMatrix& triangles);

/// Checks the slab options; throws std::invalid_argument naming the property and its range.
void ValidateWallSlabOptions(const WallSlabOptions& options);

/**
 * Which way along `normals` the wall lies: +1 or -1, the side on which the volume is
 * brighter at `probe` mm from the points for the majority of the points with both probes
 * inside the volume (the lumen is air, the wall soft tissue). 0 when no point has both.
 */
template <typename T>
int BrighterSide(
  const VoxelGrid<T>& grid, const PointMatrix& points, const PointMatrix& normals, double probe)
{
  long votes = 0;
  for (Eigen::Index v = 0; v < points.rows(); ++v)
  {
    const Eigen::Vector3d p = points.row(v), n = normals.row(v);
    double ahead = 0.0, behind = 0.0;
    if (n.squaredNorm() > 0.0 && grid.Sample(p + probe * n, ahead) &&
      grid.Sample(p - probe * n, behind) && ahead != behind)
    {
      votes += ahead > behind ? 1 : -1;
    }
  }
  return votes > 0 ? 1 : (votes < 0 ? -1 : 0);
}

/**
 * The slab's mean and maximum at each point, along direction * normals (direction +1 or -1;
 * the normals unit length, a zero normal samples the point itself). Throws
 * std::invalid_argument on bad options or when normals and points differ in number.
 */
template <typename T>
WallSlabResult SampleWallSlab(const VoxelGrid<T>& grid, const PointMatrix& points,
  const PointMatrix& normals, double direction, const WallSlabOptions& options)
{
  ValidateWallSlabOptions(options);
  if (normals.rows() != points.rows())
  {
    throw std::invalid_argument("Wall Intensity: one normal per point is needed.");
  }
  WallSlabResult result;
  const Eigen::Index n = points.rows();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.Mean.setConstant(n, nan);
  result.Max.setConstant(n, nan);
  const Eigen::Index chunk = std::max<Eigen::Index>(1, n / 50);
  for (Eigen::Index v = 0; v < n; ++v)
  {
    if (options.Progress && v % chunk == 0 && !options.Progress(static_cast<double>(v) / n))
    {
      result.Aborted = true;
      return result;
    }
    const Eigen::Vector3d p = points.row(v), dir = direction * normals.row(v).transpose();
    double sum = 0.0, largest = -std::numeric_limits<double>::infinity();
    int inside = 0;
    for (int k = 0; k < options.NumberOfSamples; ++k)
    {
      const double t = options.SlabStart + options.SlabDepth * (k + 0.5) / options.NumberOfSamples;
      double value = 0.0;
      if (grid.Sample(p + t * dir, value))
      {
        sum += value;
        largest = std::max(largest, value);
        ++inside;
      }
    }
    if (inside > 0)
    {
      result.Mean[v] = sum / inside;
      result.Max[v] = largest;
    }
    else
    {
      ++result.PointsOutside;
    }
  }
  if (options.Progress)
  {
    options.Progress(1.0);
  }
  return result;
}

} // namespace foldremoval

#endif
