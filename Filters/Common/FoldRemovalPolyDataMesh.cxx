#include "FoldRemovalPolyDataMesh.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

#include <cmath>
#include <limits>
#include <sstream>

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

bool ToTriangleMesh(vtkPolyData* surface, const SurfaceWording& wording, TriangleMesh& mesh,
  PolyDataCopyReport& copied, std::string& problem)
{
  std::ostringstream msg;
  const vtkIdType numberOfPoints = surface->GetNumberOfPoints();
  if (surface->GetNumberOfStrips() > 0)
  {
    msg << wording.Subject << " has " << surface->GetNumberOfStrips() << " triangle strips, which "
        << wording.Filter << " does not take; apply Triangulate to it first.";
    problem = msg.str();
    return false;
  }
  if (numberOfPoints == 0 || surface->GetNumberOfPolys() == 0)
  {
    msg << wording.EmptySubject << " is empty (" << numberOfPoints << " points, "
        << surface->GetNumberOfPolys() << " polygons); connect a triangulated surface (e.g. "
        << wording.Examples << ").";
    problem = msg.str();
    return false;
  }
  if (numberOfPoints > std::numeric_limits<int>::max())
  {
    msg << wording.Subject << " has " << numberOfPoints << " points, more than " << wording.Filter
        << " can index; decimate it first.";
    problem = msg.str();
    return false;
  }
  copied = CopyTriangles(surface, mesh);
  return true;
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

void SetCenterline(const std::vector<Eigen::Vector3d>& points, const std::vector<Frame>& frames,
  const std::vector<double>& arcLength, const std::vector<double>& radius, vtkPolyData* output)
{
  const vtkIdType n = static_cast<vtkIdType>(points.size());
  vtkNew<vtkPoints> coordinates;
  coordinates->SetDataTypeToDouble();
  coordinates->SetNumberOfPoints(n);
  vtkNew<vtkDoubleArray> arcLengths, radii, tangent, normal, binormal;
  arcLengths->SetName("ArcLength");
  radii->SetName("Radius");
  tangent->SetName("Tangent");
  normal->SetName("Normal");
  binormal->SetName("Binormal");
  arcLengths->SetNumberOfTuples(n);
  radii->SetNumberOfTuples(n);
  for (vtkDoubleArray* frame : { tangent.Get(), normal.Get(), binormal.Get() })
  {
    frame->SetNumberOfComponents(3);
    frame->SetNumberOfTuples(n);
  }
  vtkNew<vtkIdTypeArray> connectivity, offsets;
  connectivity->SetNumberOfTuples(n);
  offsets->SetNumberOfTuples(2);
  for (vtkIdType k = 0; k < n; ++k)
  {
    const Eigen::Vector3d& p = points[k];
    const Frame& f = frames[k];
    coordinates->SetPoint(k, p.x(), p.y(), p.z());
    arcLengths->SetValue(k, arcLength[k]);
    radii->SetValue(k, radius[k]);
    tangent->SetTuple3(k, f.Tangent.x(), f.Tangent.y(), f.Tangent.z());
    normal->SetTuple3(k, f.Normal.x(), f.Normal.y(), f.Normal.z());
    binormal->SetTuple3(k, f.Binormal.x(), f.Binormal.y(), f.Binormal.z());
    connectivity->SetValue(k, k);
  }
  offsets->SetValue(0, 0);
  offsets->SetValue(1, n);
  vtkNew<vtkCellArray> lines;
  lines->SetData(offsets, connectivity);
  output->SetPoints(coordinates);
  output->SetLines(lines);
  vtkPointData* pd = output->GetPointData();
  pd->AddArray(arcLengths);
  pd->AddArray(radii);
  pd->AddArray(tangent);
  pd->AddArray(normal);
  pd->AddArray(binormal);
}

//------------------------------------------------------------------------------
bool ReadVectorArray(vtkDataSetAttributes* attributes, const char* name, PointMatrix& values)
{
  vtkDataArray* array = attributes ? attributes->GetArray(name) : nullptr;
  if (!array || array->GetNumberOfComponents() != 3)
  {
    return false;
  }
  values.resize(array->GetNumberOfTuples(), 3);
  for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      values(i, c) = array->GetComponent(i, c);
    }
  }
  return true;
}

//------------------------------------------------------------------------------
vtkSmartPointer<vtkDoubleArray> NewDoubleArray(const char* name, const Eigen::VectorXd& values)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfTuples(values.size());
  for (Eigen::Index i = 0; i < values.size(); ++i)
  {
    array->SetValue(i, values[i]);
  }
  return array;
}

void AddSegmentId(int segment, vtkPolyData* data)
{
  vtkNew<vtkIntArray> cells;
  cells->SetName("SegmentId");
  cells->SetNumberOfTuples(data->GetNumberOfCells());
  cells->FillValue(segment);
  data->GetCellData()->AddArray(cells);
  if (!data->GetPointData()->HasArray("SegmentId"))
  {
    vtkNew<vtkIntArray> points;
    points->SetName("SegmentId");
    points->SetNumberOfTuples(data->GetNumberOfPoints());
    points->FillValue(segment);
    data->GetPointData()->AddArray(points);
  }
}

} // namespace foldremoval
