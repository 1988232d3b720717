#include "FoldRemovalPolyDataMesh.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

#include <cmath>

namespace foldremoval
{

PolyDataCopyReport CopyTriangles(vtkPolyData* surface, TriangleMesh& mesh)
{
  PolyDataCopyReport report;
  report.Strips = surface->GetNumberOfStrips();
  const vtkIdType numberOfPoints = surface->GetNumberOfPoints();
  mesh.Points.resize(numberOfPoints, 3);
  for (vtkIdType v = 0; v < numberOfPoints; ++v)
  {
    double p[3];
    surface->GetPoint(v, p);
    if (report.FirstNonFinitePoint < 0 &&
      !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
    {
      report.FirstNonFinitePoint = v;
    }
    mesh.Points.row(v) << p[0], p[1], p[2];
  }
  vtkCellArray* polys = surface->GetPolys();
  mesh.Triangles.resize(polys->GetNumberOfCells(), 3);
  Eigen::Index t = 0;
  auto cells = vtk::TakeSmartPointer(polys->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType size;
    const vtkIdType* ids;
    cells->GetCurrentCell(size, ids);
    if (size != 3)
    {
      if (report.NonTriangles++ == 0)
      {
        report.FirstNonTriangle = cells->GetCurrentCellId();
        report.FirstNonTriangleSize = size;
      }
      continue;
    }
    mesh.Triangles.row(t++) << static_cast<int>(ids[0]), static_cast<int>(ids[1]), static_cast<int>(ids[2]);
  }
  mesh.Triangles.conservativeResize(t, 3);
  return report;
}

} // namespace foldremoval
