#include "vtkColonFlatten.h"

#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"

#include "Flatten.h"
#include "FlattenClosedEnds.h"
#include "FlattenTrim.h"

#include "vtkAppendPolyData.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStripper.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <map>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkColonFlatten);

namespace
{
/// The names of the arrays the sheet adds; input arrays of these names are replaced.
const char* const SheetArrayNames[] = { "ArcLength", "Angle", "Radius", "OriginalCoordinates",
  "AxialStretch", "CircumferentialStretch", "FrameOffset", "LumenPointId" };

bool IsSheetArrayName(const char* name)
{
  if (!name)
  {
    return false;
  }
  for (const char* own : SheetArrayNames)
  {
    if (std::string(name) == own)
    {
      return true;
    }
  }
  return false;
}

/// Reads a 3-component point array at the given point ids; false when absent or malformed.
bool ReadVectors(vtkPointData* pd, const char* name, const std::vector<vtkIdType>& ids,
  std::vector<Eigen::Vector3d>& out)
{
  vtkDataArray* array = pd->GetArray(name);
  if (!array || array->GetNumberOfComponents() != 3)
  {
    return false;
  }
  out.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
  {
    double v[3];
    array->GetTuple(ids[i], v);
    out[i] = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  return true;
}

/// A distortion statistic as a one-tuple field array with a named component per statistic.
vtkSmartPointer<vtkDoubleArray> StatisticsField(
  const char* name, const foldremoval::DistortionStatistics& st)
{
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  const char* components[] = { "Mean", "StandardDeviation", "Minimum", "Maximum", "Median",
    "Percentile5", "Percentile95" };
  const double values[] = { st.Mean, st.StandardDeviation, st.Minimum, st.Maximum, st.Median,
    st.Percentile5, st.Percentile95 };
  array->SetNumberOfComponents(7);
  for (int c = 0; c < 7; ++c)
  {
    array->SetComponentName(c, components[c]);
  }
  array->InsertNextTuple(values);
  return array;
}

/// The sheet's point arrays: the input's, carried through the sources, then the sheet's own.
void CarryPointArrays(vtkPointData* in, const foldremoval::FlattenResult& result, vtkPointData* out)
{
  const vtkIdType n = static_cast<vtkIdType>(result.Sources.size());
  for (int a = 0; a < in->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* source = in->GetAbstractArray(a);
    if (!source || IsSheetArrayName(source->GetName()))
    {
      continue;
    }
    vtkSmartPointer<vtkAbstractArray> carried = vtk::TakeSmartPointer(source->NewInstance());
    carried->SetName(source->GetName());
    carried->SetNumberOfComponents(source->GetNumberOfComponents());
    for (int c = 0; c < source->GetNumberOfComponents(); ++c)
    {
      if (source->HasAComponentName() && source->GetComponentName(c))
      {
        carried->SetComponentName(c, source->GetComponentName(c));
      }
    }
    carried->SetNumberOfTuples(n);
    const bool interpolate = foldremoval::IsFloatingPointType(source->GetDataType());
    for (vtkIdType o = 0; o < n; ++o)
    {
      const foldremoval::FlattenSource& src = result.Sources[o];
      if (interpolate && src.A != src.B)
      {
        carried->InterpolateTuple(o, src.A, source, src.B, source, src.Weight);
      }
      else
      {
        // Labels (FeatureId, ...) from the nearer end: never a mixture of two ids.
        carried->SetTuple(o, src.Nearest(), source);
      }
    }
    out->AddArray(carried);
  }
  vtkDataArray* scalars = in->GetScalars();
  if (scalars && scalars->GetName() && !IsSheetArrayName(scalars->GetName()))
  {
    out->SetActiveScalars(scalars->GetName());
  }

  vtkNew<vtkDoubleArray> arcLength, angle, radius, original, axialStretch, circumferentialStretch,
    frameOffset;
  frameOffset->SetName("FrameOffset");
  frameOffset->SetNumberOfTuples(n);
  arcLength->SetName("ArcLength");
  angle->SetName("Angle");
  radius->SetName("Radius");
  original->SetName("OriginalCoordinates");
  axialStretch->SetName("AxialStretch");
  circumferentialStretch->SetName("CircumferentialStretch");
  original->SetNumberOfComponents(3);
  arcLength->SetNumberOfTuples(n);
  angle->SetNumberOfTuples(n);
  radius->SetNumberOfTuples(n);
  original->SetNumberOfTuples(n);
  axialStretch->SetNumberOfTuples(n);
  circumferentialStretch->SetNumberOfTuples(n);
  for (vtkIdType o = 0; o < n; ++o)
  {
    arcLength->SetValue(o, result.ArcLength[o]);
    angle->SetValue(o, result.Angle[o]);
    radius->SetValue(o, result.Radius[o]);
    original->SetTuple3(o, result.OriginalCoordinates(o, 0), result.OriginalCoordinates(o, 1),
      result.OriginalCoordinates(o, 2));
    axialStretch->SetValue(o, result.AxialStretch[o]);
    circumferentialStretch->SetValue(o, result.CircumferentialStretch[o]);
    frameOffset->SetValue(o, result.FrameOffset[o]);
  }
  // The surface point each sheet point came from (the nearer end of a cut edge), so that a
  // selection on the sheet can be found on the surface (Map To Colon, selection by value).
  vtkNew<vtkIdTypeArray> lumenPointId;
  lumenPointId->SetName("LumenPointId");
  lumenPointId->SetNumberOfTuples(n);
  for (vtkIdType o = 0; o < n; ++o)
  {
    lumenPointId->SetValue(o, result.Sources[o].Nearest());
  }
  out->AddArray(arcLength);
  out->AddArray(angle);
  out->AddArray(radius);
  out->AddArray(original);
  out->AddArray(axialStretch);
  out->AddArray(circumferentialStretch);
  out->AddArray(frameOffset);
  out->AddArray(lumenPointId);
} // CarryPointArrays

/// Per sheet triangle, 0/1: folded over (the map reverses it) and overhanging (the sheet is
/// not a height field there); see Flatten.h.
void AddTriangleFlags(const foldremoval::FlattenResult& result, vtkCellData* out)
{
  vtkNew<vtkUnsignedCharArray> folded, overhang;
  folded->SetName("FoldedOver");
  overhang->SetName("Overhang");
  const vtkIdType nt = static_cast<vtkIdType>(result.TriangleFlags.size());
  folded->SetNumberOfTuples(nt);
  overhang->SetNumberOfTuples(nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    folded->SetValue(t, (result.TriangleFlags[t] & foldremoval::SheetTriangleFoldedOver) ? 1 : 0);
    overhang->SetValue(t, (result.TriangleFlags[t] & foldremoval::SheetTriangleOverhang) ? 1 : 0);
  }
  out->AddArray(folded);
  out->AddArray(overhang);
} // AddTriangleFlags

/// The run's counts and statistics as field data (Flatten.h documents them).
void AddSheetFields(const foldremoval::FlattenResult& result, vtkFieldData* fd)
{
  foldremoval::AddFieldInteger(fd, "FoldedTriangles", result.FoldedTriangles);
  foldremoval::AddFieldInteger(fd, "OverhangingTriangles", result.OverhangingTriangles);
  foldremoval::AddFieldInteger(fd, "DegenerateTriangles", result.DegenerateTriangles);
  foldremoval::AddFieldInteger(fd, "InvertedSlivers", result.InvertedSlivers);
  foldremoval::AddFieldInteger(fd, "RegularisedCenterlineSamples", result.RegularisedSamples);
  foldremoval::AddFieldDouble(fd, "MaximumPlaneTilt", result.MaximumPlaneTilt);
  foldremoval::AddFieldDouble(fd, "SweepRatio", result.SweepRatioBefore);
  foldremoval::AddFieldDouble(fd, "SweepRatioUsed", result.SweepRatioAfter);
  foldremoval::AddFieldInteger(fd, "CutTriangles", result.CutTriangles);
  foldremoval::AddFieldInteger(fd, "LocalFrameCaps", result.Caps);
  foldremoval::AddFieldInteger(fd, "CutVertices", result.CutVertices);
  foldremoval::AddFieldInteger(fd, "DuplicatedVertices", result.DuplicatedVertices);
  foldremoval::AddFieldInteger(fd, "BoundaryLoops", result.BoundaryLoops);
  foldremoval::AddFieldDouble(fd, "ReferenceRadius", result.ReferenceRadius);
  foldremoval::AddFieldDouble(fd, "SheetWidth", result.Width);
  fd->AddArray(StatisticsField("AreaRatio", result.AreaRatio));
  fd->AddArray(StatisticsField("EdgeLengthRatio", result.EdgeLengthRatio));
} // AddSheetFields

//------------------------------------------------------------------------------
/**
 * The surface (Input) as the Core's mesh; false after an error when it is empty, too large
 * to index, or has cells that are not triangles.
 */
bool ReadSurface(vtkColonFlatten* self, vtkPolyData* surface, foldremoval::TriangleMesh& mesh)
{
  if (surface->GetNumberOfPoints() == 0 || surface->GetNumberOfCells() == 0)
  {
    vtkErrorWithObjectMacro(self,
      "The surface (Input) is empty: it has "
        << surface->GetNumberOfPoints() << " points and " << surface->GetNumberOfCells()
        << " cells. Connect the colon's lumen surface (e.g. Colon Lumen Surface) to Input.");
    return false;
  }
  if (surface->GetNumberOfPoints() > INT_MAX || surface->GetNumberOfCells() > INT_MAX)
  {
    vtkErrorWithObjectMacro(self,
      "The surface has too many points or cells (more than " << INT_MAX << "); decimate it first.");
    return false;
  }
  const foldremoval::PolyDataCopyReport copied = foldremoval::CopyTriangles(surface, mesh);
  const vtkIdType notTriangles =
    surface->GetNumberOfVerts() + surface->GetNumberOfLines() + copied.Strips + copied.NonTriangles;
  if (notTriangles > 0)
  {
    vtkErrorWithObjectMacro(self,
      "The surface has " << notTriangles << " of " << surface->GetNumberOfCells()
                         << " cells that are not triangles (quads, polygons, strips, "
                            "lines or vertices). Colon Flatten needs a triangle surface: "
                            "apply Triangulate first.");
    return false;
  }
  return true;
} // ReadSurface

//------------------------------------------------------------------------------
/**
 * The ids of the centerline's points in order along it: its line cells joined into one
 * polyline (vtkStripper, whose output then replaces `line`), or all its points when it has
 * no line cells. False after an error when the lines do not join into one.
 */
bool OrderCenterlinePoints(
  vtkColonFlatten* self, vtkSmartPointer<vtkPolyData>& line, std::vector<vtkIdType>& lineIds)
{
  vtkSmartPointer<vtkPolyData> joined = line;
  if (line->GetNumberOfLines() > 1)
  {
    vtkNew<vtkStripper> stripper;
    stripper->SetInputData(line);
    stripper->JoinContiguousSegmentsOn();
    stripper->Update();
    joined = stripper->GetOutput();
  }
  if (joined->GetNumberOfLines() > 1)
  {
    vtkErrorWithObjectMacro(self,
      "The Centerline input has " << joined->GetNumberOfLines()
                                  << " separate polylines. Give one continuous "
                                     "centerline (e.g. from Colon Centerline).");
    return false;
  }
  if (joined->GetNumberOfLines() == 1)
  {
    vtkNew<vtkIdList> ids;
    joined->GetLines()->InitTraversal();
    joined->GetLines()->GetNextCell(ids);
    for (vtkIdType i = 0; i < ids->GetNumberOfIds(); ++i)
    {
      lineIds.push_back(ids->GetId(i));
    }
    line = joined; // vtkStripper keeps the points and their arrays
  }
  else
  {
    for (vtkIdType i = 0; i < line->GetNumberOfPoints(); ++i)
    {
      lineIds.push_back(i);
    }
  }
  return true;
} // OrderCenterlinePoints

//------------------------------------------------------------------------------
/**
 * The centerline as the Core takes it: its points in order, with ArcLength and the frame
 * (Tangent, Normal, and Binormal or else Tangent x Normal) where its point arrays have them.
 * False after an error (an empty centerline, several polylines).
 */
bool ReadCenterline(
  vtkColonFlatten* self, vtkPolyData* input, foldremoval::FlattenCenterline& centerline)
{
  if (input->GetNumberOfPoints() == 0)
  {
    vtkErrorWithObjectMacro(self,
      "The Centerline input is empty (no points). Connect the lumen's centerline "
      "(e.g. Colon Centerline applied to the CT volume) to Centerline.");
    return false;
  }
  vtkSmartPointer<vtkPolyData> line = input;
  std::vector<vtkIdType> lineIds;
  if (!OrderCenterlinePoints(self, line, lineIds))
  {
    return false;
  }
  for (vtkIdType id : lineIds)
  {
    double x[3];
    line->GetPoint(id, x);
    centerline.Points.emplace_back(x[0], x[1], x[2]);
  }
  vtkPointData* linePd = line->GetPointData();
  if (vtkDataArray* arcLength = linePd->GetArray("ArcLength"))
  {
    if (arcLength->GetNumberOfComponents() == 1)
    {
      for (vtkIdType id : lineIds)
      {
        centerline.ArcLength.push_back(arcLength->GetComponent(id, 0));
      }
    }
  }
  std::vector<Eigen::Vector3d> tangents, normals, binormals;
  if (ReadVectors(linePd, "Tangent", lineIds, tangents) &&
    ReadVectors(linePd, "Normal", lineIds, normals))
  {
    const bool haveBinormals = ReadVectors(linePd, "Binormal", lineIds, binormals);
    for (std::size_t i = 0; i < lineIds.size(); ++i)
    {
      const Eigen::Vector3d b = haveBinormals ? binormals[i] : tangents[i].cross(normals[i]);
      centerline.Frames.push_back({ tangents[i], normals[i], b });
    }
  }
  return true;
} // ReadCenterline

//------------------------------------------------------------------------------
/**
 * Trims the sheet's ragged ends (Core: TrimSheetEnds) and writes the kept range into `kept`;
 * false after an error.
 */
bool TrimSheet(
  vtkColonFlatten* self, foldremoval::FlattenResult& result, foldremoval::SheetTrimRange& kept)
{
  foldremoval::SheetTrimOptions options;
  options.Margin = self->GetTrimMargin();
  try
  {
    kept = foldremoval::TrimSheetEnds(result, options);
  }
  catch (const std::invalid_argument& e)
  {
    vtkErrorWithObjectMacro(self, << e.what());
    return false;
  }
  return true;
} // TrimSheet

//------------------------------------------------------------------------------
/**
 * One tube flattened into `output`: the surface and its centerline read, FlattenTube, the
 * ends trimmed, the arrays and field data written. False after an error.
 */
bool FlattenPiece(vtkColonFlatten* self, vtkPolyData* surface, vtkPolyData* line,
  vtkPolyData* output, std::string* failure = nullptr)
{
  foldremoval::TriangleMesh mesh;
  foldremoval::FlattenCenterline centerline;
  if (!ReadSurface(self, surface, mesh) || !ReadCenterline(self, line, centerline))
  {
    return false;
  }

  foldremoval::FlattenOptions options;
  options.CutAngle = vtkMath::RadiansFromDegrees(self->GetCutAngle());
  options.ReferenceRadius = self->GetUseReferenceRadius() ? self->GetReferenceRadius() : 0.0;
  options.Map = static_cast<foldremoval::FlattenMap>(self->GetCircumferentialMap());
  options.FrameRadius = self->GetFrameRadius();
  options.Progress = foldremoval::CoreProgress(self, 0.0, 0.95, foldremoval::AbortTest::Flag);
  foldremoval::FlattenResult result;
  try
  {
    result = foldremoval::FlattenTube(mesh, centerline, options);
  }
  catch (const std::invalid_argument& e)
  {
    if (failure)
    {
      *failure = e.what(); // the caller tries again, or reports it
      return false;
    }
    vtkErrorWithObjectMacro(self, << e.what());
    return false;
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorWithObjectMacro(self,
      "Not enough memory to flatten a surface of " << surface->GetNumberOfPoints()
                                                   << " points; decimate it first.");
    return false;
  }
  if (result.Aborted)
  {
    return true;
  }
  foldremoval::SheetTrimRange kept;
  if (self->GetTrimEnds() && !TrimSheet(self, result, kept))
  {
    return false;
  }

  foldremoval::SetTriangles(result.Sheet, output);
  CarryPointArrays(surface->GetPointData(), result, output->GetPointData());
  AddTriangleFlags(result, output->GetCellData());
  self->UpdateProgress(0.99);
  AddSheetFields(result, output->GetFieldData());
  if (self->GetTrimEnds())
  {
    foldremoval::AddFieldDouble(output->GetFieldData(), "TrimStart", kept.Start);
    foldremoval::AddFieldDouble(output->GetFieldData(), "TrimEnd", kept.End);
  }
  self->UpdateProgress(1.0);
  return true;
} // FlattenPiece

//------------------------------------------------------------------------------
/**
 * The triangles of a surface whose cell SegmentId is `segment`, with their points (in input
 * order; `pointIds` gets each one's id in the surface, or, given `through`, through[that id])
 * and all point arrays.
 */
vtkSmartPointer<vtkPolyData> SurfaceOfSegment(vtkPolyData* surface, int segment,
  std::vector<vtkIdType>& pointIds, const std::vector<vtkIdType>* through = nullptr)
{
  vtkDataArray* ids = surface->GetCellData()->GetArray("SegmentId");
  std::vector<vtkIdType> newId(surface->GetNumberOfPoints(), -1);
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkIdList> cell;
  for (vtkIdType c = 0; c < surface->GetNumberOfCells(); ++c)
  {
    if (static_cast<int>(ids->GetComponent(c, 0)) != segment)
    {
      continue;
    }
    surface->GetCellPoints(c, cell);
    for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
    {
      newId[cell->GetId(k)] = 0;
    }
  }
  pointIds.clear();
  for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
  {
    if (newId[p] == 0)
    {
      newId[p] = static_cast<vtkIdType>(pointIds.size());
      pointIds.push_back(p);
    }
  }
  std::vector<vtkIdType> local = pointIds;
  if (through)
  {
    for (vtkIdType& id : pointIds)
    {
      id = (*through)[static_cast<std::size_t>(id)];
    }
  }
  for (vtkIdType c = 0; c < surface->GetNumberOfCells(); ++c)
  {
    if (static_cast<int>(ids->GetComponent(c, 0)) != segment)
    {
      continue;
    }
    surface->GetCellPoints(c, cell);
    polys->InsertNextCell(cell->GetNumberOfIds());
    for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
    {
      polys->InsertCellPoint(newId[cell->GetId(k)]);
    }
  }
  auto part = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataType(surface->GetPoints()->GetDataType());
  points->SetNumberOfPoints(static_cast<vtkIdType>(pointIds.size()));
  vtkPointData* in = surface->GetPointData();
  vtkPointData* out = part->GetPointData();
  out->CopyAllocate(in, static_cast<vtkIdType>(pointIds.size()));
  for (std::size_t p = 0; p < local.size(); ++p)
  {
    points->SetPoint(static_cast<vtkIdType>(p), surface->GetPoint(local[p]));
    out->CopyData(in, local[p], static_cast<vtkIdType>(p));
  }
  part->SetPoints(points);
  part->SetPolys(polys);
  return part;
} // SurfaceOfSegment

//------------------------------------------------------------------------------
/// The polyline of a centerline whose cell SegmentId is `segment`, its points in order.
vtkSmartPointer<vtkPolyData> LineOfSegment(vtkPolyData* line, int segment)
{
  vtkDataArray* ids = line->GetCellData()->GetArray("SegmentId");
  auto part = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  vtkPointData* in = line->GetPointData();
  vtkPointData* out = part->GetPointData();
  vtkNew<vtkIdList> order;
  vtkNew<vtkIdList> cell;
  for (vtkIdType c = 0; c < line->GetNumberOfCells(); ++c)
  {
    if (static_cast<int>(ids->GetComponent(c, 0)) == segment)
    {
      line->GetCellPoints(c, cell);
      for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
      {
        order->InsertNextId(cell->GetId(k));
      }
    }
  }
  out->CopyAllocate(in, order->GetNumberOfIds());
  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(order->GetNumberOfIds());
  for (vtkIdType k = 0; k < order->GetNumberOfIds(); ++k)
  {
    points->InsertNextPoint(line->GetPoint(order->GetId(k)));
    out->CopyData(in, order->GetId(k), k);
    lines->InsertCellPoint(k);
  }
  part->SetPoints(points);
  if (order->GetNumberOfIds() > 0)
  {
    part->SetLines(lines);
  }
  return part;
} // LineOfSegment

//------------------------------------------------------------------------------
/**
 * A colon segment's surface opened where it closes over an end of its line (a collapsed
 * segment's cap): the planes of foldremoval::FindClosedEndPlanes (where the lumen narrows
 * to half its typical radius), the cells whose centroid lies beyond one dropped, and the
 * points no cell uses (SurfaceOfSegment; the ragged edge is what Trim Ends cuts off).
 * Returns the surface itself when both ends are open; `clipped` counts the ends opened, and
 * `pointIds` (the ids of the surface's points in Input) is then updated to the opened
 * surface's points.
 */
vtkSmartPointer<vtkPolyData> OpenClosedEnds(vtkPolyData* surface, vtkPolyData* line,
  double fraction, int& clipped, std::vector<vtkIdType>& pointIds)
{
  clipped = 0;
  foldremoval::PointMatrix points(surface->GetNumberOfPoints(), 3);
  for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
  {
    double x[3];
    surface->GetPoint(p, x);
    points.row(p) << x[0], x[1], x[2];
  }
  std::vector<std::int64_t> offsets{ 0 }, connectivity;
  vtkNew<vtkIdList> cell;
  for (vtkIdType c = 0; c < surface->GetNumberOfCells(); ++c)
  {
    surface->GetCellPoints(c, cell);
    for (vtkIdType k = 0; k < cell->GetNumberOfIds(); ++k)
    {
      connectivity.push_back(cell->GetId(k));
    }
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
  }
  std::vector<Eigen::Vector3d> linePoints(static_cast<std::size_t>(line->GetNumberOfPoints()));
  for (vtkIdType k = 0; k < line->GetNumberOfPoints(); ++k)
  {
    double x[3];
    line->GetPoint(k, x);
    linePoints[static_cast<std::size_t>(k)] = Eigen::Vector3d(x[0], x[1], x[2]);
  }
  const std::vector<foldremoval::ClosedEndPlane> planes =
    foldremoval::FindClosedEndPlanes(points, offsets, connectivity, linePoints, fraction);
  if (planes.empty())
  {
    return surface;
  }
  clipped = static_cast<int>(planes.size());
  const std::vector<char> keep =
    foldremoval::CellsBeforePlanes(points, offsets, connectivity, planes);
  vtkNew<vtkCellArray> polys;
  for (vtkIdType c = 0; c < surface->GetNumberOfCells(); ++c)
  {
    if (keep[static_cast<std::size_t>(c)])
    {
      surface->GetCellPoints(c, cell);
      polys->InsertNextCell(cell);
    }
  }
  // SurfaceOfSegment drops the points no kept cell uses.
  vtkNew<vtkPolyData> opened;
  opened->SetPoints(surface->GetPoints());
  opened->GetPointData()->ShallowCopy(surface->GetPointData());
  opened->SetPolys(polys);
  vtkNew<vtkIntArray> all;
  all->SetName("SegmentId");
  all->SetNumberOfTuples(polys->GetNumberOfCells());
  all->FillValue(0);
  opened->GetCellData()->AddArray(all);
  std::vector<vtkIdType> mapped;
  vtkSmartPointer<vtkPolyData> result = SurfaceOfSegment(opened, 0, mapped, &pointIds);
  pointIds = mapped;
  return result;
} // OpenClosedEnds

//------------------------------------------------------------------------------
/// LumenPointId of a segment's sheet back to the ids of the whole surface (Input).
void RestoreLumenPointIds(const std::vector<vtkIdType>& surfacePoints, vtkPolyData* sheet)
{
  vtkIdTypeArray* ids =
    vtkIdTypeArray::SafeDownCast(sheet->GetPointData()->GetArray("LumenPointId"));
  if (!ids)
  {
    return;
  }
  for (vtkIdType p = 0; p < ids->GetNumberOfTuples(); ++p)
  {
    const vtkIdType local = ids->GetValue(p);
    if (local >= 0 && local < static_cast<vtkIdType>(surfacePoints.size()))
    {
      ids->SetValue(p, surfacePoints[static_cast<std::size_t>(local)]);
    }
  }
} // RestoreLumenPointIds

//------------------------------------------------------------------------------
/// Moves a sheet's points by `offset` mm along x.
void ShiftAlongX(vtkPolyData* sheet, double offset)
{
  vtkNew<vtkPoints> moved;
  moved->DeepCopy(sheet->GetPoints());
  for (vtkIdType p = 0; p < moved->GetNumberOfPoints(); ++p)
  {
    double x[3];
    moved->GetPoint(p, x);
    x[0] += offset;
    moved->SetPoint(p, x);
  }
  sheet->SetPoints(moved);
} // ShiftAlongX
} // namespace

//------------------------------------------------------------------------------
vtkColonFlatten::vtkColonFlatten()
{
  this->SetNumberOfInputPorts(2);
}

//------------------------------------------------------------------------------
void vtkColonFlatten::SetCenterlineConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

//------------------------------------------------------------------------------
int vtkColonFlatten::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonFlatten::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // Every process asks both inputs for its own piece (without ghost cells); RequestData
  // gathers the pieces on the first process, which flattens the whole surface.
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int piece = foldremoval::RequestedPiece(outInfo);
  const int pieces = foldremoval::RequestedNumberOfPieces(outInfo);
  for (int port = 0; port < 2; ++port)
  {
    vtkInformation* inInfo = inputVector[port]->GetInformationObject(0);
    if (!inInfo)
    {
      continue;
    }
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), piece);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), pieces);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonFlatten::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  // A parallel run: the first process gathers the pieces of both inputs and flattens the
  // whole surface; the other processes' outputs stay empty.
  const vtkSmartPointer<vtkPolyData> surface =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[0], 0));
  const vtkSmartPointer<vtkPolyData> line =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[1], 0));
  if (!foldremoval::IsFirstProcess())
  {
    return 1;
  }
  if (!surface || !line)
  {
    vtkErrorMacro("Colon flatten needs two inputs: connect the lumen surface (e.g. Colon Lumen "
                  "Surface) to Input and its centerline (e.g. Colon Centerline) to Centerline.");
    return 0;
  }
  vtkDataArray* surfaceSegments = surface->GetCellData()->GetArray("SegmentId");
  vtkDataArray* lineSegments = line->GetCellData()->GetArray("SegmentId");
  if (!surfaceSegments && !lineSegments)
  {
    if (this->Segment >= 0)
    {
      vtkErrorMacro("Segment is " << this->Segment
                                  << " but the inputs carry no cell array SegmentId (one colon "
                                     "segment): set Segment to -1, or set Segments to All colon "
                                     "segments on Colon Lumen Surface and Colon Centerline.");
      return 0;
    }
    return FlattenPiece(this, surface, line, output) ? 1 : 0;
  }
  return this->FlattenSegments(surface, line, output) ? 1 : 0;
}

//------------------------------------------------------------------------------
bool vtkColonFlatten::FlattenSegments(vtkPolyData* surface, vtkPolyData* line, vtkPolyData* output)
{
  vtkDataArray* surfaceSegments = surface->GetCellData()->GetArray("SegmentId");
  vtkDataArray* lineSegments = line->GetCellData()->GetArray("SegmentId");
  if (!surfaceSegments || !lineSegments)
  {
    vtkErrorMacro("Only the " << (surfaceSegments ? "surface (Input)" : "centerline")
                              << " carries the cell array SegmentId: set Segments to the same "
                                 "value (All colon segments, or Largest) on Colon Lumen "
                                 "Surface and Colon Centerline.");
    return false;
  }
  const int segments = static_cast<int>(surfaceSegments->GetRange(0)[1]) + 1;
  const int lineSegmentCount = static_cast<int>(lineSegments->GetRange(0)[1]) + 1;
  if (segments != lineSegmentCount)
  {
    vtkErrorMacro("The surface has " << segments << " colon segments and the centerline "
                                     << lineSegmentCount
                                     << ": give both the same volume and segment rules.");
    return false;
  }
  if (this->Segment >= segments)
  {
    vtkErrorMacro("Segment " << this->Segment << " does not exist: the inputs have " << segments
                             << " colon segment(s), 0 to " << segments - 1
                             << " (-1: all of them).");
    return false;
  }
  std::vector<int> wanted;
  for (int s = this->Segment >= 0 ? this->Segment : 0;
       s < (this->Segment >= 0 ? this->Segment + 1 : segments); ++s)
  {
    wanted.push_back(s);
  }
  vtkDataArray* starts = line->GetFieldData()->GetArray("SegmentStart");
  std::vector<vtkSmartPointer<vtkPolyData>> sheets;
  vtkNew<vtkDoubleArray> trimStart, trimEnd, offsets;
  trimStart->SetName("SegmentTrimStart");
  trimEnd->SetName("SegmentTrimEnd");
  offsets->SetName("SegmentSheetOffset");
  vtkNew<vtkDoubleArray> closedEnds;
  closedEnds->SetName("SegmentClosedEndFraction");
  for (const int s : wanted)
  {
    std::vector<vtkIdType> segmentPoints;
    const vtkSmartPointer<vtkPolyData> whole = SurfaceOfSegment(surface, s, segmentPoints);
    const vtkSmartPointer<vtkPolyData> partLine = LineOfSegment(line, s);
    // Closed ends opened as deep in the narrowing as the flatten can cut the tube there: where
    // the lumen's radius is a tenth of its typical one, else a quarter, else half (a steep cap
    // left in the tube can surround the line's end).
    std::vector<vtkIdType> surfacePoints;
    auto sheet = vtkSmartPointer<vtkPolyData>::New();
    bool flattened = false;
    double opened = 0.0; // the fraction the closed ends were opened at (0: none was closed)
    const double fractions[] = { foldremoval::DefaultClosedEndFraction, 0.25, 0.5 };
    for (const double fraction : fractions)
    {
      surfacePoints = segmentPoints;
      int clippedEnds = 0;
      const vtkSmartPointer<vtkPolyData> part =
        OpenClosedEnds(whole, partLine, fraction, clippedEnds, surfacePoints);
      const bool last = clippedEnds == 0 || fraction == fractions[2];
      std::string failure;
      sheet = vtkSmartPointer<vtkPolyData>::New();
      if (FlattenPiece(this, part, partLine, sheet, last ? nullptr : &failure))
      {
        flattened = true;
        opened = clippedEnds > 0 ? fraction : 0.0;
        break;
      }
      if (last)
      {
        break;
      }
    }
    if (!flattened)
    {
      vtkErrorMacro("(The error above is about colon segment " << s << ".)");
      return false;
    }
    if (this->GetAbortExecute())
    {
      return true;
    }
    RestoreLumenPointIds(surfacePoints, sheet);
    foldremoval::AddSegmentId(s, sheet);
    foldremoval::AddFieldDouble(sheet->GetFieldData(), "ClosedEndFraction", opened);
    closedEnds->InsertNextValue(opened);
    // All segments at once: the sheets laid one after the other along x, each at its
    // segment's start along the colon (the centerline's SegmentStart).
    const double offset = this->Segment < 0 && starts && s < starts->GetNumberOfTuples()
      ? starts->GetComponent(s, 0)
      : 0.0;
    if (offset != 0.0)
    {
      ShiftAlongX(sheet, offset);
    }
    offsets->InsertNextValue(offset);
    if (vtkDataArray* t = sheet->GetFieldData()->GetArray("TrimStart"))
    {
      trimStart->InsertNextValue(t->GetComponent(0, 0));
      trimEnd->InsertNextValue(sheet->GetFieldData()->GetArray("TrimEnd")->GetComponent(0, 0));
    }
    sheets.push_back(sheet);
  }
  if (sheets.size() == 1)
  {
    output->ShallowCopy(sheets[0]);
  }
  else
  {
    vtkNew<vtkAppendPolyData> append;
    for (const auto& sheet : sheets)
    {
      append->AddInputData(sheet);
    }
    append->Update();
    output->ShallowCopy(append->GetOutput());
    output->GetFieldData()->AddArray(offsets);
    output->GetFieldData()->AddArray(closedEnds);
    if (trimStart->GetNumberOfTuples() > 0)
    {
      output->GetFieldData()->AddArray(trimStart);
      output->GetFieldData()->AddArray(trimEnd);
    }
  }
  this->UpdateProgress(1.0);
  return true;
}

//------------------------------------------------------------------------------
void vtkColonFlatten::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "CutAngle: " << this->CutAngle << "\n";
  os << indent << "UseReferenceRadius: " << (this->UseReferenceRadius ? "On" : "Off") << "\n";
  os << indent << "ReferenceRadius: " << this->ReferenceRadius << "\n";
  os << indent << "TrimEnds: " << (this->TrimEnds ? "On" : "Off") << "\n";
  os << indent << "TrimMargin: " << this->TrimMargin << "\n";
  os << indent << "CircumferentialMap: " << this->CircumferentialMap << "\n";
  os << indent << "FrameRadius: " << this->FrameRadius << "\n";
  os << indent << "Segment: " << this->Segment << "\n";
}
