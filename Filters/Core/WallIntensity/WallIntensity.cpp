#include "WallIntensity.h"

#include <Eigen/Geometry>

#include <sstream>
#include <stdexcept>

namespace foldremoval
{

PointMatrix VertexNormals(const PointMatrix& points, const TriangleMatrix& triangles)
{
  PointMatrix normals = PointMatrix::Zero(points.rows(), 3);
  for (Eigen::Index t = 0; t < triangles.rows(); ++t)
  {
    const Eigen::Vector3d a = points.row(triangles(t, 0)), b = points.row(triangles(t, 1)),
                          c = points.row(triangles(t, 2));
    // |cross| is twice the area: the sum is area-weighted.
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();
    for (int k = 0; k < 3; ++k)
    {
      normals.row(triangles(t, k)) += n;
    }
  }
  for (Eigen::Index v = 0; v < normals.rows(); ++v)
  {
    const double length = normals.row(v).norm();
    if (length > 0.0)
    {
      normals.row(v) /= length;
    }
  }
  return normals;
}

void ValidateWallSlabOptions(const WallSlabOptions& options)
{
  std::ostringstream msg;
  if (!(options.SlabDepth > 0.0) || !std::isfinite(options.SlabDepth))
  {
    msg << "Slab Depth is " << options.SlabDepth
        << " mm; give the thickness of the sampled slab, more than 0 mm (default 2).";
  }
  else if (!(options.SlabStart >= 0.0) || !std::isfinite(options.SlabStart))
  {
    msg << "Slab Start is " << options.SlabStart
        << " mm; give where the slab begins below the surface, 0 mm or more (default 0).";
  }
  else if (options.NumberOfSamples < 1)
  {
    msg << "Number Of Samples is " << options.NumberOfSamples
        << "; give at least 1 sample along each normal (default 8).";
  }
  else
  {
    return;
  }
  throw std::invalid_argument(msg.str());
}

} // namespace foldremoval
