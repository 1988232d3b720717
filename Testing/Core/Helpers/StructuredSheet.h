// A structured triangle sheet for the stretch and coarsening tests and the stretch benchmark.
#ifndef FoldRemoval_Testing_StructuredSheet_h
#define FoldRemoval_Testing_StructuredSheet_h

#include "TriangleMesh.h"

#include <cmath>
#include <functional>

namespace foldremoval
{
namespace testmesh
{
/// A structured sheet over [0, L] x [0, W] (z = height(x, y)), with the diagonal of each cell
/// alternating so that the mesh has no preferred shear direction.
inline TriangleMesh StructuredSheet(
  double length, double width, double spacing,
  const std::function<double(double, double)>& height = [](double, double) { return 0.0; })
{
  const int nx = static_cast<int>(std::lround(length / spacing)) + 1;
  const int ny = static_cast<int>(std::lround(width / spacing)) + 1;
  TriangleMesh m;
  m.Points.resize(static_cast<Eigen::Index>(nx) * ny, 3);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const double x = length * i / (nx - 1), y = width * j / (ny - 1);
      m.Points.row(static_cast<Eigen::Index>(j) * nx + i) << x, y, height(x, y);
    }
  }
  m.Triangles.resize(2 * static_cast<Eigen::Index>(nx - 1) * (ny - 1), 3);
  Eigen::Index t = 0;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const int v = j * nx + i;
      if ((i + j) % 2 == 0)
      {
        m.Triangles.row(t++) << v, v + 1, v + nx + 1;
        m.Triangles.row(t++) << v, v + nx + 1, v + nx;
      }
      else
      {
        m.Triangles.row(t++) << v, v + 1, v + nx;
        m.Triangles.row(t++) << v + 1, v + nx + 1, v + nx;
      }
    }
  }
  return m;
}
} // namespace testmesh
} // namespace foldremoval

#endif
