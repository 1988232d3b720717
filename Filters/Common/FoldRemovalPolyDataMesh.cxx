#include "FoldRemovalPolyDataMesh.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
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
    // An id outside the points becomes -1, which the Core's validation reports as out of range;
    // a plain cast would wrap ids beyond 32 bits onto real points (2^32 + 22 -> 22).
    auto index = [numberOfPoints](vtkIdType id)
    { return id >= 0 && id < numberOfPoints ? static_cast<int>(id) : -1; };
    mesh.Triangles.row(t++) << index(ids[0]), index(ids[1]), index(ids[2]);
  }
  mesh.Triangles.conservativeResize(t, 3);
  return report;
}

void SetTriangles(const TriangleMesh& mesh, vtkPolyData* output)
{
  const vtkIdType np = mesh.NumberOfPoints();
  const vtkIdType nt = mesh.NumberOfTriangles();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(np);
  for (vtkIdType p = 0; p < np; ++p)
  {
    points->SetPoint(p, mesh.Points(p, 0), mesh.Points(p, 1), mesh.Points(p, 2));
  }
  vtkNew<vtkIdTypeArray> connectivity, offsets;
  connectivity->SetNumberOfTuples(3 * nt);
  offsets->SetNumberOfTuples(nt + 1);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    offsets->SetValue(t, 3 * t);
    for (int c = 0; c < 3; ++c)
    {
      connectivity->SetValue(3 * t + c, mesh.Triangles(t, c));
    }
  }
  offsets->SetValue(nt, 3 * nt);
  vtkNew<vtkCellArray> triangles;
  triangles->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetPolys(triangles);
}

} // namespace foldremoval
