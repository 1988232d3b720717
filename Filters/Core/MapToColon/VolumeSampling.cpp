#include "VolumeSampling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace foldremoval
{
namespace
{
/// How far outside the extent (in voxels) a position still counts as on its face.
constexpr double FaceTolerance = 1e-9;
} // namespace

int VolumeGeometry::Dimension(int axis) const
{
  const int n = this->Extent[2 * axis + 1] - this->Extent[2 * axis] + 1;
  return n > 0 ? n : 0;
}

bool VolumeGeometry::IsEmpty() const
{
  return this->Dimension(0) == 0 || this->Dimension(1) == 0 || this->Dimension(2) == 0;
}

long long VolumeGeometry::PointId(const std::array<int, 3>& ijk) const
{
  const long long nx = this->Dimension(0);
  const long long ny = this->Dimension(1);
  return (ijk[0] - this->Extent[0]) +
    nx * ((ijk[1] - this->Extent[2]) + ny * static_cast<long long>(ijk[2] - this->Extent[4]));
}

Eigen::Vector3d VolumeGeometry::PhysicalPoint(const Eigen::Vector3d& ijk) const
{
  return this->Origin + this->Direction * this->Spacing.cwiseProduct(ijk);
}

Eigen::Vector3d VolumeGeometry::ContinuousIndex(const Eigen::Vector3d& x) const
{
  return (this->Direction.inverse() * (x - this->Origin)).cwiseQuotient(this->Spacing);
}

void CheckVolumeGrid(const VolumeGeometry& grid)
{
  if (grid.IsEmpty())
  {
    throw std::invalid_argument("The volume is empty (its extent has no points).");
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!(std::isfinite(grid.Spacing[a]) && grid.Spacing[a] > 0.0))
    {
      throw std::invalid_argument("The volume's spacing along axis " + std::to_string(a) + " is " +
        std::to_string(grid.Spacing[a]) + "; it must be positive.");
    }
  }
  const double det = grid.Direction.determinant();
  if (!grid.Direction.allFinite() || !grid.Origin.allFinite() || !(std::abs(det) > 1e-12))
  {
    throw std::invalid_argument(
      "The volume's direction matrix or origin is singular or not finite.");
  }
}

bool NearestVoxel(const VolumeGeometry& grid, const Eigen::Vector3d& x, std::array<int, 3>& ijk)
{
  const Eigen::Vector3d c = grid.ContinuousIndex(x);
  bool inside = true;
  for (int a = 0; a < 3; ++a)
  {
    const double r = std::floor(c[a] + 0.5);
    if (!std::isfinite(r) || r < grid.Extent[2 * a] || r > grid.Extent[2 * a + 1])
    {
      inside = false;
    }
    const double limit = static_cast<double>(std::numeric_limits<int>::max());
    ijk[a] = std::isfinite(r) ? static_cast<int>(std::max(-limit, std::min(limit, r))) : -1;
  }
  return inside;
}

double SampleTrilinear(const VolumeGeometry& grid, const std::function<double(long long)>& value,
  const Eigen::Vector3d& x)
{
  const Eigen::Vector3d c = grid.ContinuousIndex(x);
  std::array<int, 3> base;
  std::array<double, 3> t;
  for (int a = 0; a < 3; ++a)
  {
    const double lo = grid.Extent[2 * a];
    const double hi = grid.Extent[2 * a + 1];
    double ca = c[a];
    if (!(ca >= lo - FaceTolerance && ca <= hi + FaceTolerance))
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    ca = std::max(lo, std::min(hi, ca));
    // The lower corner of the cell, so that base + 1 stays inside (one point: t = 0).
    base[a] = std::min(
      static_cast<int>(std::floor(ca)), std::max(grid.Extent[2 * a], grid.Extent[2 * a + 1] - 1));
    t[a] = grid.Dimension(a) > 1 ? ca - base[a] : 0.0;
  }
  double sum = 0.0;
  for (int corner = 0; corner < 8; ++corner)
  {
    double w = 1.0;
    std::array<int, 3> ijk = base;
    for (int a = 0; a < 3; ++a)
    {
      const bool up = (corner >> a) & 1;
      w *= up ? t[a] : 1.0 - t[a];
      ijk[a] += up ? 1 : 0;
    }
    if (w != 0.0)
    {
      sum += w * value(grid.PointId(ijk));
    }
  }
  return sum;
}

VolumeMapping MapPointsToVolume(const VolumeGeometry& grid,
  const std::vector<Eigen::Vector3d>& points, const std::function<double(long long)>& value,
  const std::function<bool(double)>& progress)
{
  CheckVolumeGrid(grid);
  VolumeMapping mapping;
  mapping.VoxelIndex.reserve(points.size());
  mapping.Value.reserve(points.size());
  for (std::size_t p = 0; p < points.size(); ++p)
  {
    if (progress && p % 4096 == 0 && !progress(static_cast<double>(p) / points.size()))
    {
      break;
    }
    std::array<int, 3> ijk;
    if (NearestVoxel(grid, points[p], ijk))
    {
      mapping.VoxelIndex.push_back(ijk);
    }
    else
    {
      mapping.VoxelIndex.push_back({ { -1, -1, -1 } });
      ++mapping.Outside;
    }
    mapping.Value.push_back(SampleTrilinear(grid, value, points[p]));
  }
  return mapping;
}

int SliceIndex(const VolumeGeometry& grid, const Eigen::Vector3d& x, int axis)
{
  if (axis < 0 || axis > 2)
  {
    throw std::invalid_argument(
      "The slice axis must be 0 (i), 1 (j) or 2 (k); got " + std::to_string(axis) + ".");
  }
  const double c = std::floor(grid.ContinuousIndex(x)[axis] + 0.5);
  const double lo = grid.Extent[2 * axis];
  const double hi = grid.Extent[2 * axis + 1];
  return static_cast<int>(std::isfinite(c) ? std::max(lo, std::min(hi, c)) : lo);
}
} // namespace foldremoval
