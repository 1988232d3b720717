/**
 * @file CenterlineSampler.h
 * @brief Trilinear sampling of a CT volume and the march along a ray to the lumen's wall.
 *
 * Internal to the Centerline stage (steps 7 and 8 of Documentation/Design/Centerline.md).
 *
 * @sa Centerline.h
 */
#ifndef FoldRemoval_CenterlineSampler_h
#define FoldRemoval_CenterlineSampler_h

#include "Centerline.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace foldremoval
{
namespace centerline
{

/// Trilinear scalars of a volume (x fastest) and wall distances along rays.
template <typename T>
class ScalarSampler
{
public:
  ScalarSampler(const VolumeGrid& grid, const T* scalars)
    : Grid(grid)
    , Scalars(scalars)
  {
  }
  /// Trilinear value at a world point; false outside the volume's box of voxel centres.
  bool Sample(const Eigen::Vector3d& p, double& value) const
  {
    double f[3];
    int i[3];
    for (int a = 0; a < 3; ++a)
    {
      const double u = (p[a] - this->Grid.Origin[a]) / this->Grid.Spacing[a];
      const int n = this->Grid.Dimensions[a];
      if (!(u >= 0.0 && u <= n - 1))
      {
        return false;
      }
      i[a] = std::min(static_cast<int>(u), n - 2);
      f[a] = u - i[a];
    }
    const std::int64_t nx = this->Grid.Dimensions[0];
    const std::int64_t nxy = nx * this->Grid.Dimensions[1];
    const T* c = this->Scalars + i[0] + nx * i[1] + nxy * i[2];
    auto v = [&](int dx, int dy, int dz)
    { return static_cast<double>(c[dx + nx * dy + nxy * dz]); };
    const double c00 = v(0, 0, 0) * (1 - f[0]) + v(1, 0, 0) * f[0];
    const double c10 = v(0, 1, 0) * (1 - f[0]) + v(1, 1, 0) * f[0];
    const double c01 = v(0, 0, 1) * (1 - f[0]) + v(1, 0, 1) * f[0];
    const double c11 = v(0, 1, 1) * (1 - f[0]) + v(1, 1, 1) * f[0];
    const double c0 = c00 * (1 - f[1]) + c10 * f[1];
    const double c1 = c01 * (1 - f[1]) + c11 * f[1];
    value = c0 * (1 - f[2]) + c1 * f[2];
    return std::isfinite(value);
  }
  /// Distance from p along unit direction u to the first point where the scalars rise to the
  /// isovalue, marching from tStart to tMax in steps of step and refining by bisection;
  /// +inf when the ray leaves the volume or meets no wall.
  double WallDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& u, double isovalue,
    double tStart, double tMax, double step) const
  {
    double previous = tStart;
    double value;
    if (!this->Sample(p + tStart * u, value))
    {
      return std::numeric_limits<double>::infinity();
    }
    if (value >= isovalue)
    {
      return tStart; // already in the wall at tStart (only possible when tStart is 0)
    }
    for (double t = tStart + step; t <= tMax + 0.5 * step; t += step)
    {
      if (!this->Sample(p + t * u, value))
      {
        return std::numeric_limits<double>::infinity();
      }
      if (value >= isovalue)
      {
        double lo = previous, hi = t;
        for (int k = 0; k < 12; ++k)
        {
          const double mid = 0.5 * (lo + hi);
          double vm;
          if (this->Sample(p + mid * u, vm) && vm >= isovalue)
          {
            hi = mid;
          }
          else
          {
            lo = mid;
          }
        }
        return 0.5 * (lo + hi);
      }
      previous = t;
    }
    return std::numeric_limits<double>::infinity();
  }

private:
  const VolumeGrid& Grid;
  const T* Scalars;
};

} // namespace centerline
} // namespace foldremoval

#endif
