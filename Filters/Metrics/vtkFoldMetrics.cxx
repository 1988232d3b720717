#include "vtkFoldMetrics.h"

#include "FeatureMetrics.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"
#include "SheetFeatureDetection.h"
#include "SurfaceCurvature.h"
#include "TriangleMesh.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkFoldMetrics);

namespace
{
using foldremoval::FeatureMeasurement;
using foldremoval::FeatureShape;

/// The triangles and points of a surface; false with a problem (and its fix) when the
/// surface is empty or has cells other than triangles, vertices and lines.
bool ToTriangleMesh(
  vtkPolyData* surface, const char* port, foldremoval::TriangleMesh& mesh, std::string& problem)
{
  const std::string subject = std::string("The ") + port + " surface";
  const foldremoval::SurfaceWording wording{ "Fold Metrics", subject, subject,
    "the Fold Phantom's Surface or a Colon Lumen Surface" };
  foldremoval::PolyDataCopyReport copied;
  if (!foldremoval::ToTriangleMesh(surface, wording, mesh, copied, problem))
  {
    return false;
  }
  if (copied.NonTriangles > 0)
  {
    std::ostringstream msg;
    msg << "The " << port << " surface has " << copied.NonTriangles
        << " polygons that are not triangles (polygon " << copied.FirstNonTriangle << " has "
        << copied.FirstNonTriangleSize
        << " points); Fold Metrics fits triangles only: apply Triangulate to the surface first.";
    problem = msg.str();
    return false;
  }
  return true;
} // ToTriangleMesh

/// The names of the one-component integer point arrays of a surface, for error messages.
std::string IntegerPointArrayNames(vtkPolyData* surface)
{
  std::string names;
  vtkPointData* pointData = surface->GetPointData();
  for (int a = 0; a < pointData->GetNumberOfArrays(); ++a)
  {
    vtkDataArray* array = pointData->GetArray(a);
    if (array && array->GetName() && foldremoval::IsIntegerType(array->GetDataType()) &&
      array->GetNumberOfComponents() == 1)
    {
      names += (names.empty() ? "" : ", ") + std::string(array->GetName());
    }
  }
  return names.empty() ? "none" : names;
}

/// The integer values of the point array that input array information `info` names, read
/// from the Input or, when the Input lacks it, the Reference.
bool ReadIntegerPointArray(vtkInformation* info, const char* role, const char* fix,
  vtkPolyData* input, vtkPolyData* reference, Eigen::VectorXi& values, std::string& problem)
{
  std::ostringstream msg;
  const char* name = info && info->Has(vtkDataObject::FIELD_NAME())
    ? info->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (!name || !*name)
  {
    msg << "No " << role << " array is chosen; " << fix << ".";
    problem = msg.str();
    return false;
  }
  vtkAbstractArray* array = input->GetPointData()->GetAbstractArray(name);
  if (!array && reference)
  {
    array = reference->GetPointData()->GetAbstractArray(name);
  }
  if (!array)
  {
    msg << "The " << role << " array '" << name << "' is not a point array of the Input"
        << (reference ? " or the Reference" : "")
        << (input->GetCellData()->GetAbstractArray(name) ? " (it is a cell array)" : "") << "; "
        << fix << ". The Input's integer point arrays: " << IntegerPointArrayNames(input) << ".";
    problem = msg.str();
    return false;
  }
  vtkDataArray* data = vtkDataArray::SafeDownCast(array);
  if (!data || !foldremoval::IsIntegerType(data->GetDataType()))
  {
    msg << "The " << role << " array '" << name << "' holds " << array->GetDataTypeAsString()
        << " values, not integers; " << fix
        << "; a Calculator makes one when its Result Array Type is Int.";
    problem = msg.str();
    return false;
  }
  if (data->GetNumberOfComponents() != 1)
  {
    msg << "The " << role << " array '" << name << "' has " << data->GetNumberOfComponents()
        << " components; " << fix << ".";
    problem = msg.str();
    return false;
  }
  const vtkIdType n = data->GetNumberOfTuples();
  values.resize(n);
  for (vtkIdType v = 0; v < n; ++v)
  {
    const double value = data->GetComponent(v, 0);
    if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    {
      msg << "The " << role << " array '" << name << "' has the value " << value << " at point "
          << v << ", outside the range of labels; " << fix << ".";
      problem = msg.str();
      return false;
    }
    values[v] = static_cast<int>(value);
  }
  return true;
}

void AddPointArray(vtkPolyData* surface, const char* name, const Eigen::VectorXd& values)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfTuples(values.size());
  for (Eigen::Index v = 0; v < values.size(); ++v)
  {
    array->SetValue(v, values[v]);
  }
  surface->GetPointData()->AddArray(array);
}

void AddPointArray(vtkPolyData* surface, const char* name, const Eigen::VectorXi& values)
{
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  array->SetNumberOfTuples(values.size());
  for (Eigen::Index v = 0; v < values.size(); ++v)
  {
    array->SetValue(v, values[v]);
  }
  surface->GetPointData()->AddArray(array);
}

/// Before / after / change columns of one measure (only After without a reference).
void AddMeasureColumns(vtkTable* table, const std::vector<FeatureMeasurement>& features,
  bool hasReference, const std::string& measure, const std::string& unit,
  double FeatureShape::*value)
{
  const vtkIdType rows = static_cast<vtkIdType>(features.size());
  auto column = [&](const std::string& name, auto pick)
  {
    vtkNew<vtkDoubleArray> array;
    array->SetName(name.c_str());
    array->SetNumberOfTuples(rows);
    for (vtkIdType r = 0; r < rows; ++r)
    {
      array->SetValue(r, pick(features[r]));
    }
    table->AddColumn(array);
  };
  if (hasReference)
  {
    column(
      measure + "Before_" + unit, [&](const FeatureMeasurement& m) { return m.Before.*value; });
  }
  column(measure + "After_" + unit, [&](const FeatureMeasurement& m) { return m.After.*value; });
  if (hasReference)
  {
    column(measure + "Change_percent",
      [&](const FeatureMeasurement& m) { return m.ChangePercent.*value; });
  }
}

void FillFeatureTable(
  vtkTable* table, const std::vector<FeatureMeasurement>& features, bool hasReference)
{
  const vtkIdType rows = static_cast<vtkIdType>(features.size());
  vtkNew<vtkIntArray> id, type, count, fromInterior, acrossCut;
  id->SetName("FeatureId");
  type->SetName("FeatureType");
  count->SetName("NumberOfPoints");
  fromInterior->SetName("CurvatureFromInterior");
  acrossCut->SetName("MeasuredAcrossCut");
  for (vtkIntArray* array :
    { id.Get(), type.Get(), count.Get(), fromInterior.Get(), acrossCut.Get() })
  {
    array->SetNumberOfTuples(rows);
  }
  for (vtkIdType r = 0; r < rows; ++r)
  {
    const FeatureMeasurement& m = features[r];
    id->SetValue(r, m.Id);
    type->SetValue(r, m.Type);
    count->SetValue(r, static_cast<int>(m.NumberOfPoints));
    fromInterior->SetValue(r,
      m.After.CurvatureFromInterior && (!hasReference || m.Before.CurvatureFromInterior) ? 1 : 0);
    acrossCut->SetValue(r, m.MeasuredAcrossCut ? 1 : 0);
  }
  table->AddColumn(id);
  table->AddColumn(type);
  table->AddColumn(count);
  AddMeasureColumns(table, features, hasReference, "Height", "mm", &FeatureShape::Height);
  AddMeasureColumns(
    table, features, hasReference, "MaxCurvature", "per_mm", &FeatureShape::MaximumCurvature);
  AddMeasureColumns(table, features, hasReference, "SupportedMaxCurvature", "per_mm",
    &FeatureShape::SupportedMaximumCurvature);
  AddMeasureColumns(
    table, features, hasReference, "WidthAlongAxis", "mm", &FeatureShape::WidthAlongAxis);
  AddMeasureColumns(
    table, features, hasReference, "WidthAcrossAxis", "mm", &FeatureShape::WidthAcrossAxis);
  AddMeasureColumns(table, features, hasReference, "Diameter", "mm", &FeatureShape::Diameter);
  table->AddColumn(fromInterior);
  table->AddColumn(acrossCut);
  // The polyps' intrinsic measures (NaN for folds).
  AddMeasureColumns(
    table, features, hasReference, "RimPlaneWidth", "mm", &FeatureShape::RimPlaneWidth);
  AddMeasureColumns(table, features, hasReference, "RimDiameter", "mm", &FeatureShape::RimDiameter);
  AddMeasureColumns(
    table, features, hasReference, "RimPlaneHeight", "mm", &FeatureShape::RimPlaneHeight);
  AddMeasureColumns(
    table, features, hasReference, "GeodesicDiameter", "mm", &FeatureShape::GeodesicDiameter);
  AddMeasureColumns(table, features, hasReference, "PolypArea", "mm2", &FeatureShape::SurfaceArea);
  vtkNew<vtkIdTypeArray> apex;
  apex->SetName("ApexPointId");
  apex->SetNumberOfTuples(rows);
  for (vtkIdType r = 0; r < rows; ++r)
  {
    apex->SetValue(r, static_cast<vtkIdType>(features[r].After.ApexPoint));
  }
  table->AddColumn(apex);
}

/// The sheet detector's columns: CircumferentialFraction (folds; NaN for polyps) and
/// IsFullRing (1 full ring, 0 partial fold, -1 polyp), and the table's field data string
/// Detector: "sheet", "shape index" (automatic detection on a surface that is not a sheet,
/// or with Sheet Detection off) or "labels".
void AddDetectionColumns(vtkTable* table, const std::vector<FeatureMeasurement>& features,
  const foldremoval::SheetFeatures* sheet, const char* detector)
{
  vtkNew<vtkStringArray> name;
  name->SetName("Detector");
  name->InsertNextValue(detector);
  table->GetFieldData()->AddArray(name);
  if (!sheet)
  {
    return;
  }
  vtkNew<vtkDoubleArray> fraction;
  vtkNew<vtkIntArray> fullRing;
  fraction->SetName("CircumferentialFraction");
  fullRing->SetName("IsFullRing");
  const vtkIdType rows = static_cast<vtkIdType>(features.size());
  fraction->SetNumberOfTuples(rows);
  fullRing->SetNumberOfTuples(rows);
  for (vtkIdType r = 0; r < rows; ++r)
  {
    const std::size_t k = static_cast<std::size_t>(features[r].Id - 1);
    const bool known = features[r].Id > 0 && k < sheet->FullRing.size();
    fraction->SetValue(
      r, known ? sheet->CircumferentialFraction[k] : std::numeric_limits<double>::quiet_NaN());
    fullRing->SetValue(r, known ? sheet->FullRing[k] : -1);
  }
  table->AddColumn(fraction);
  table->AddColumn(fullRing);
}

//------------------------------------------------------------------------------
/**
 * The Input (and the Reference, when connected) as the Core's meshes; false after an error
 * naming the surface and the fix (empty, non-triangle cells, a Reference with other points).
 */
bool ReadSurfaces(vtkFoldMetrics* self, vtkPolyData* input, vtkPolyData* reference,
  foldremoval::TriangleMesh& after, foldremoval::TriangleMesh& before)
{
  std::string problem;
  if (!ToTriangleMesh(input, "Input", after, problem))
  {
    vtkErrorWithObjectMacro(self, << problem);
    return false;
  }
  if (!reference)
  {
    return true;
  }
  if (reference->GetNumberOfPoints() != input->GetNumberOfPoints())
  {
    vtkErrorWithObjectMacro(self,
      "The Reference has " << reference->GetNumberOfPoints() << " points but the Input has "
                           << input->GetNumberOfPoints()
                           << "; connect as Reference the surface before stretching, with the "
                              "same points in the same order (the stretch filter's input), or "
                              "disconnect it to measure the Input alone.");
    return false;
  }
  if (!ToTriangleMesh(reference, "Reference", before, problem))
  {
    vtkErrorWithObjectMacro(self, << problem);
    return false;
  }
  return true;
} // ReadSurfaces

//------------------------------------------------------------------------------
/**
 * The two copies of each cut vertex of a sheet that Colon Flatten cut open
 * (foldremoval::FindCutPairs on its OriginalCoordinates point array); none when the array is
 * missing. False, with an error, when the array is not 3 numeric components.
 */
bool ReadCutPairs(vtkFoldMetrics* self, vtkPolyData* surface, const foldremoval::TriangleMesh& mesh,
  foldremoval::CutPairs& pairs)
{
  pairs.clear();
  vtkAbstractArray* abstract = surface->GetPointData()->GetAbstractArray("OriginalCoordinates");
  if (!abstract)
  {
    return true;
  }
  vtkDataArray* array = vtkDataArray::SafeDownCast(abstract);
  if (!array || array->GetNumberOfComponents() != 3 ||
    array->GetNumberOfTuples() != mesh.NumberOfPoints())
  {
    vtkErrorWithObjectMacro(self,
      "The point array OriginalCoordinates must hold 3 numbers per point (each point's place on "
      "the surface a sheet was cut from, as Colon Flatten writes it); remove or rename it, or "
      "turn Join Cut Edges off.");
    return false;
  }
  foldremoval::PointMatrix original(mesh.NumberOfPoints(), 3);
  for (vtkIdType p = 0; p < array->GetNumberOfTuples(); ++p)
  {
    for (int c = 0; c < 3; ++c)
    {
      original(p, c) = array->GetComponent(p, c);
    }
  }
  pairs = foldremoval::FindCutPairs(mesh, original);
  return true;
} // ReadCutPairs

//------------------------------------------------------------------------------
/**
 * True (with a warning saying so) when the labels are asked for with the default label array
 * (FeatureId) and neither the Input nor the Reference has such a point array, e.g. a lumen
 * surface of a patient's volume or a ParaView Sphere: then only the curvature is computed. A
 * label array the user named that is not there stays an error (ReadLabels).
 */
bool UnlabelledWithDefaults(vtkFoldMetrics* self, vtkPolyData* input, vtkPolyData* reference)
{
  if (self->GetFeatureSource() != vtkFoldMetrics::LABEL_AND_TYPE_ARRAYS)
  {
    return false;
  }
  vtkInformation* info = self->GetInputArrayInformation(0);
  const char* name = info && info->Has(vtkDataObject::FIELD_NAME())
    ? info->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (!name || std::string(name) != "FeatureId" || input->GetPointData()->GetAbstractArray(name) ||
    (reference && reference->GetPointData()->GetAbstractArray(name)))
  {
    return false;
  }
  vtkWarningWithObjectMacro(self,
    "Fold Metrics: the Input has no FeatureId point array (no labels), so only the curvature is "
    "computed (the point arrays) and the features table is empty. To measure folds and polyps, "
    "set Feature Source to 'Automatic Detection', or choose the Label Array that holds them.");
  return true;
}

//------------------------------------------------------------------------------
/**
 * The labels of LABEL_AND_TYPE_ARRAYS and LABEL_ARRAY_ONLY: feature ids from input array 0,
 * and types from input array 1 or, with the label array only, `defaultType` on every
 * feature point. False after an error naming the array and the fix.
 */
bool ReadLabels(vtkFoldMetrics* self, vtkPolyData* input, vtkPolyData* reference, bool withTypes,
  int defaultType, Eigen::VectorXi& ids, Eigen::VectorXi& types)
{
  std::string problem;
  const char* labelFix =
    "choose an integer point array with 0 on the wall and a positive id per feature "
    "(e.g. FeatureId, or vtkInsidedness from Extract Selection with Preserve Topology)";
  if (!ReadIntegerPointArray(
        self->GetInputArrayInformation(0), "label", labelFix, input, reference, ids, problem))
  {
    vtkErrorWithObjectMacro(self, << problem);
    return false;
  }
  if (!withTypes)
  {
    types = (ids.array() != 0).cast<int>() * defaultType;
    return true;
  }
  const char* typeFix =
    "choose an integer point array with the type of each feature point (1 fold, "
    "2 polyp; e.g. FeatureType), or set Feature Source to 'Label Array Only' to give "
    "every feature the Default Feature Type";
  if (!ReadIntegerPointArray(
        self->GetInputArrayInformation(1), "type", typeFix, input, reference, types, problem))
  {
    vtkErrorWithObjectMacro(self, << problem);
    return false;
  }
  return true;
} // ReadLabels

//------------------------------------------------------------------------------
/**
 * The curvature of the Input and, with `before`, of the Reference: the long part of the run,
 * over [0, 0.9] of the progress, where abort is checked. False when aborted.
 */
bool ComputeCurvatures(vtkFoldMetrics* self, const foldremoval::TriangleMesh& after,
  const foldremoval::TriangleMesh* before, const foldremoval::SurfaceCurvatureOptions& options,
  foldremoval::SurfaceCurvatureResult& afterCurvature,
  foldremoval::SurfaceCurvatureResult& beforeCurvature)
{
  using foldremoval::AbortTest;
  const double curvatureEnd = 0.9, afterEnd = before ? 0.45 : curvatureEnd;
  foldremoval::SurfaceCurvatureOptions curvatureOptions = options;
  curvatureOptions.Progress = foldremoval::CoreProgress(self, 0.0, afterEnd, AbortTest::CheckAbort);
  afterCurvature = foldremoval::ComputeSurfaceCurvature(after, curvatureOptions);
  if (afterCurvature.Aborted)
  {
    return false;
  }
  if (before)
  {
    curvatureOptions.Progress =
      foldremoval::CoreProgress(self, afterEnd, curvatureEnd, AbortTest::CheckAbort);
    beforeCurvature = foldremoval::ComputeSurfaceCurvature(*before, curvatureOptions);
    if (beforeCurvature.Aborted)
    {
      return false;
    }
  }
  return true;
} // ComputeCurvatures

//------------------------------------------------------------------------------
/**
 * The features to measure: with `detection`, the folds and polyps that
 * foldremoval::DetectFeatures finds from the curvature, on the Reference when it is measured
 * too (folds stand out before the stretch flattens them); otherwise the labels read. Warns
 * when there is no feature to measure.
 */
void FindFeatures(vtkFoldMetrics* self, const foldremoval::FeatureDetectionOptions* detection,
  const foldremoval::SheetDetectionOptions* sheetDetection, const foldremoval::TriangleMesh& after,
  const foldremoval::SurfaceCurvatureResult& afterCurvature,
  const foldremoval::TriangleMesh* before,
  const foldremoval::SurfaceCurvatureResult& beforeCurvature, bool measured,
  foldremoval::DetectedFeatures& detected, foldremoval::SheetFeatures& sheet, Eigen::VectorXi& ids,
  Eigen::VectorXi& types)
{
  if (detection)
  {
    const foldremoval::TriangleMesh& mesh = before ? *before : after;
    const foldremoval::SurfaceCurvatureResult& curvature =
      before ? beforeCurvature : afterCurvature;
    if (sheetDetection)
    {
      sheet = foldremoval::DetectSheetFeatures(mesh, curvature, *sheetDetection);
    }
    detected =
      sheet.IsSheet ? sheet.Labels : foldremoval::DetectFeatures(mesh, curvature, *detection);
    ids = detected.FeatureId;
    types = detected.FeatureType;
    if (detected.NumberOfFolds + detected.NumberOfPolyps == 0)
    {
      vtkWarningWithObjectMacro(self,
        "Automatic detection found no fold or polyp; lower the curvedness thresholds or the "
        "minimum feature sizes, or check Features Bulge Against Normals.");
    }
  }
  else if (measured && (ids.array() == 0).all())
  {
    vtkWarningWithObjectMacro(self,
      "The label array is 0 at every point, so there is no feature to measure; label the "
      "features with nonzero values.");
  }
} // FindFeatures

//------------------------------------------------------------------------------
/**
 * The features' measures on the Input (`afterMetrics`, whose curvature and point heights the
 * output gets) and, with `before`, the Reference's measures and the percent changes joined
 * in. Throws std::invalid_argument for features the Core cannot measure.
 */
std::vector<FeatureMeasurement> MeasureFeatures(const foldremoval::TriangleMesh& after,
  const foldremoval::SurfaceCurvatureResult& afterCurvature,
  const foldremoval::TriangleMesh* before,
  const foldremoval::SurfaceCurvatureResult& beforeCurvature, const Eigen::VectorXi& ids,
  const Eigen::VectorXi& types, const foldremoval::FeatureMetricsOptions& options,
  foldremoval::FeatureMetricsResult& afterMetrics)
{
  // The Reference in the same call: each fold's columns are the Reference's (a column holds the
  // same points on both surfaces), and a maximum curvature comes from the points interior on
  // both surfaces (measured apart, a point next to the wall could count after the stretch
  // alone, once the stretch had moved the wall out of its curvature radius).
  afterMetrics = foldremoval::ComputeFeatureMetrics(after, before, ids, types, options,
    &afterCurvature, nullptr, before ? &beforeCurvature : nullptr);
  return afterMetrics.Features;
} // MeasureFeatures

//------------------------------------------------------------------------------
/**
 * Output 0: the Input with the curvature arrays, HeightAboveBase and, from automatic
 * detection, the detected labels.
 */
void WriteSurface(vtkPolyData* input, const foldremoval::FeatureMetricsResult& afterMetrics,
  const foldremoval::DetectedFeatures* detected, vtkPolyData* output)
{
  output->ShallowCopy(input);
  const foldremoval::SurfaceCurvatureResult& curvature = afterMetrics.Curvature;
  AddPointArray(output, "MeanCurvature", curvature.MeanCurvature);
  AddPointArray(output, "GaussianCurvature", curvature.GaussianCurvature);
  AddPointArray(output, "MaxPrincipalCurvature", curvature.MaxPrincipalCurvature);
  AddPointArray(output, "MinPrincipalCurvature", curvature.MinPrincipalCurvature);
  AddPointArray(output, "ShapeIndex", curvature.ShapeIndex);
  AddPointArray(output, "Curvedness", curvature.Curvedness);
  AddPointArray(output, "HeightAboveBase", afterMetrics.PointHeight);
  if (detected)
  {
    AddPointArray(output, "DetectedFeatureId", detected->FeatureId);
    AddPointArray(output, "DetectedFeatureType", detected->FeatureType);
  }
} // WriteSurface

const char* FeatureSourceName(int source)
{
  switch (source)
  {
    case vtkFoldMetrics::LABEL_AND_TYPE_ARRAYS:
      return "LABEL_AND_TYPE_ARRAYS";
    case vtkFoldMetrics::LABEL_ARRAY_ONLY:
      return "LABEL_ARRAY_ONLY";
    case vtkFoldMetrics::AUTOMATIC_DETECTION:
      return "AUTOMATIC_DETECTION";
    default:
      return "CURVATURE_ONLY";
  }
}
} // namespace

vtkFoldMetrics::vtkFoldMetrics()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(2);
  this->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "FeatureId");
  this->SetInputArrayToProcess(1, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "FeatureType");

  // The Core's defaults, so the filter and the Core cannot drift apart.
  const foldremoval::FeatureMetricsOptions metrics;
  this->CurvatureRadius = metrics.Curvature.Radius;
  this->FitDegree = metrics.Curvature.FitDegree;
  this->BaseRingWidth = metrics.BaseRingWidth;
  this->FoldHeightPercentile = metrics.FoldHeightPercentile;
  const foldremoval::FeatureDetectionOptions detection;
  this->FoldMinimumShapeIndex = detection.FoldMinimumShapeIndex;
  this->FoldMaximumShapeIndex = detection.FoldMaximumShapeIndex;
  this->PolypMinimumShapeIndex = detection.PolypMinimumShapeIndex;
  this->FoldMinimumCurvedness = detection.FoldMinimumCurvedness;
  this->PolypMinimumCurvedness = detection.PolypMinimumCurvedness;
  this->GrowFraction = detection.GrowFraction;
  this->FoldDilation = detection.FoldDilation;
  this->PolypDilation = detection.PolypDilation;
  this->MinimumFoldPoints = static_cast<int>(detection.MinimumFoldPoints);
  this->MinimumPolypPoints = static_cast<int>(detection.MinimumPolypPoints);
  this->FeaturesBulgeAgainstNormals = detection.FeaturesBulgeAgainstNormals;
  const foldremoval::SheetDetectionOptions sheet;
  this->MaximumFoldWidth = sheet.MaximumFoldWidth;
  this->MinimumFoldHeight = sheet.MinimumFoldHeight;
  this->FullRingFraction = sheet.FullRingFraction;
  this->MinimumPolypHeight = sheet.MinimumPolypHeight;
  this->MaximumPolypDiameter = sheet.MaximumPolypDiameter;
}

int vtkFoldMetrics::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int vtkFoldMetrics::FillOutputPortInformation(int port, vtkInformation* info)
{
  if (port == 1)
  {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkTable");
    return 1;
  }
  return this->Superclass::FillOutputPortInformation(port, info);
}

int vtkFoldMetrics::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkTable* table = vtkTable::GetData(outputVector, 1);
  output->Initialize();
  table->Initialize();
  // A parallel run: the first process gathers the pieces of both surfaces and measures them
  // whole; the other processes' outputs (surface and table) stay empty.
  const vtkSmartPointer<vtkPolyData> input =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[0], 0));
  const vtkSmartPointer<vtkPolyData> reference =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[1], 0));
  if (!foldremoval::IsFirstProcess())
  {
    return 1;
  }
  if (!input)
  {
    vtkErrorMacro("No Input surface; connect a triangulated vtkPolyData to port 0.");
    return 0;
  }
  foldremoval::TriangleMesh after, before;
  if (!ReadSurfaces(this, input, reference, after, before))
  {
    return 0;
  }
  const Eigen::Index n = after.NumberOfPoints();
  Eigen::VectorXi ids = Eigen::VectorXi::Zero(n), types = Eigen::VectorXi::Zero(n);
  const int source = UnlabelledWithDefaults(this, input, reference)
    ? static_cast<int>(CURVATURE_ONLY)
    : this->FeatureSource;
  if ((source == LABEL_AND_TYPE_ARRAYS || source == LABEL_ARRAY_ONLY) &&
    !ReadLabels(this, input, reference, source == LABEL_AND_TYPE_ARRAYS, this->DefaultFeatureType,
      ids, types))
  {
    return 0;
  }

  // The properties as the Core's options.
  foldremoval::FeatureMetricsOptions options;
  options.StretchAxis =
    Eigen::Vector3d(this->StretchAxis[0], this->StretchAxis[1], this->StretchAxis[2]);
  options.Curvature.Radius = this->CurvatureRadius;
  options.Curvature.FitDegree = this->FitDegree;
  options.Curvature.BoundaryFitDegree =
    std::min(options.Curvature.BoundaryFitDegree, this->FitDegree);
  options.BaseRingWidth = this->BaseRingWidth;
  options.FoldHeightPercentile = this->FoldHeightPercentile;
  options.BaseModel = this->BaseSurface == PLANE ? foldremoval::BaseSurfaceModel::Plane
                                                 : foldremoval::BaseSurfaceModel::Quadric;
  foldremoval::FeatureDetectionOptions detection;
  detection.FoldMinimumShapeIndex = this->FoldMinimumShapeIndex;
  detection.FoldMaximumShapeIndex = this->FoldMaximumShapeIndex;
  detection.PolypMinimumShapeIndex = this->PolypMinimumShapeIndex;
  detection.FoldMinimumCurvedness = this->FoldMinimumCurvedness;
  detection.PolypMinimumCurvedness = this->PolypMinimumCurvedness;
  detection.GrowFraction = this->GrowFraction;
  detection.FoldDilation = this->FoldDilation;
  detection.PolypDilation = this->PolypDilation;
  detection.MinimumFoldPoints = this->MinimumFoldPoints;
  detection.MinimumPolypPoints = this->MinimumPolypPoints;
  detection.FeaturesBulgeAgainstNormals = this->FeaturesBulgeAgainstNormals != 0;
  foldremoval::SheetDetectionOptions sheetDetection;
  sheetDetection.Axis = options.StretchAxis;
  sheetDetection.MaximumFoldWidth = this->MaximumFoldWidth;
  sheetDetection.MinimumFoldHeight = this->MinimumFoldHeight;
  sheetDetection.FoldFootHeight = std::min(sheetDetection.FoldFootHeight, this->MinimumFoldHeight);
  sheetDetection.FullRingFraction = this->FullRingFraction;
  sheetDetection.MinimumPolypHeight = this->MinimumPolypHeight;
  sheetDetection.MaximumPolypDiameter = this->MaximumPolypDiameter;
  sheetDetection.Caps = detection;
  const bool measured = source != CURVATURE_ONLY;
  const bool detect = source == AUTOMATIC_DETECTION;
  // With a Reference, features are measured on both surfaces.
  const bool twoSurfaces = reference && measured;
  const foldremoval::TriangleMesh* beforeMesh = twoSurfaces ? &before : nullptr;
  // The cut's pairs of points (a sheet Colon Flatten cut open), from the Reference when there is
  // one, so that both surfaces are rolled alike.
  if (this->JoinCutEdges && measured &&
    !ReadCutPairs(
      this, twoSurfaces ? reference.Get() : input.Get(), twoSurfaces ? before : after, options.Cut))
  {
    return 0;
  }

  // Curvature, the features (detected, or labelled) and their measures.
  foldremoval::FeatureMetricsResult afterMetrics;
  std::vector<FeatureMeasurement> features;
  foldremoval::DetectedFeatures detected;
  foldremoval::SheetFeatures sheet;
  try
  {
    foldremoval::SurfaceCurvatureResult afterCurvature, beforeCurvature;
    if (!ComputeCurvatures(
          this, after, beforeMesh, options.Curvature, afterCurvature, beforeCurvature))
    {
      return 1; // aborted
    }
    if (detect && this->SheetDetection)
    {
      const std::string problem = foldremoval::ValidateSheetDetectionOptions(sheetDetection);
      if (!problem.empty())
      {
        throw std::invalid_argument("Sheet detection: " + problem +
          " (or turn Sheet Detection off to use the shape-index detector).");
      }
    }
    FindFeatures(this, detect ? &detection : nullptr,
      detect && this->SheetDetection ? &sheetDetection : nullptr, after, afterCurvature, beforeMesh,
      beforeCurvature, measured, detected, sheet, ids, types);
    if (measured)
    {
      features = MeasureFeatures(
        after, afterCurvature, beforeMesh, beforeCurvature, ids, types, options, afterMetrics);
    }
    else
    {
      afterMetrics.Curvature = afterCurvature;
      afterMetrics.PointHeight.setZero(n);
    }
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorMacro(<< error.what());
    output->Initialize();
    table->Initialize();
    return 0;
  }
  this->UpdateProgress(0.95);

  WriteSurface(input, afterMetrics, detect ? &detected : nullptr, output);
  const foldremoval::SurfaceCurvatureResult& curvature = afterMetrics.Curvature;
  if (curvature.NumberOfFailedFits > 0)
  {
    vtkWarningMacro(
      << curvature.NumberOfFailedFits << " of " << n << " points had too few neighbours within "
      << this->CurvatureRadius
      << " mm for a curvature fit (their curvature is 0); increase Curvature Radius to a few "
         "mesh spacings.");
  }
  FillFeatureTable(table, features, twoSurfaces);
  AddDetectionColumns(table, features, sheet.IsSheet ? &sheet : nullptr,
    !detect ? "labels" : (sheet.IsSheet ? "sheet" : "shape index"));
  this->UpdateProgress(1.0);
  return 1;
}

void vtkFoldMetrics::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FeatureSource: " << FeatureSourceName(this->FeatureSource) << "\n";
  os << indent << "DefaultFeatureType: " << (this->DefaultFeatureType == FOLD ? "FOLD" : "POLYP")
     << "\n";
  os << indent << "CurvatureRadius: " << this->CurvatureRadius << "\n";
  os << indent << "FitDegree: " << this->FitDegree << "\n";
  os << indent << "StretchAxis: " << this->StretchAxis[0] << " " << this->StretchAxis[1] << " "
     << this->StretchAxis[2] << "\n";
  os << indent << "BaseRingWidth: " << this->BaseRingWidth << "\n";
  os << indent << "BaseSurface: " << (this->BaseSurface == PLANE ? "PLANE" : "QUADRIC") << "\n";
  os << indent << "FoldHeightPercentile: " << this->FoldHeightPercentile << "\n";
  os << indent << "JoinCutEdges: " << (this->JoinCutEdges ? "On" : "Off") << "\n";
  os << indent << "FoldMinimumShapeIndex: " << this->FoldMinimumShapeIndex << "\n";
  os << indent << "FoldMaximumShapeIndex: " << this->FoldMaximumShapeIndex << "\n";
  os << indent << "PolypMinimumShapeIndex: " << this->PolypMinimumShapeIndex << "\n";
  os << indent << "FoldMinimumCurvedness: " << this->FoldMinimumCurvedness << "\n";
  os << indent << "PolypMinimumCurvedness: " << this->PolypMinimumCurvedness << "\n";
  os << indent << "GrowFraction: " << this->GrowFraction << "\n";
  os << indent << "FoldDilation: " << this->FoldDilation << "\n";
  os << indent << "PolypDilation: " << this->PolypDilation << "\n";
  os << indent << "MinimumFoldPoints: " << this->MinimumFoldPoints << "\n";
  os << indent << "MinimumPolypPoints: " << this->MinimumPolypPoints << "\n";
  os << indent
     << "FeaturesBulgeAgainstNormals: " << (this->FeaturesBulgeAgainstNormals ? "On" : "Off")
     << "\n";
  os << indent << "SheetDetection: " << (this->SheetDetection ? "On" : "Off") << "\n";
  os << indent << "MaximumFoldWidth: " << this->MaximumFoldWidth << "\n";
  os << indent << "MinimumFoldHeight: " << this->MinimumFoldHeight << "\n";
  os << indent << "FullRingFraction: " << this->FullRingFraction << "\n";
  os << indent << "MinimumPolypHeight: " << this->MinimumPolypHeight << "\n";
  os << indent << "MaximumPolypDiameter: " << this->MaximumPolypDiameter << "\n";
}
