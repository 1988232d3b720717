#include "vtkFoldMetrics.h"

#include "FeatureMetrics.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"
#include "SurfaceCurvature.h"
#include "TriangleMesh.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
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

bool IsIntegerType(int type)
{
  switch (type)
  {
    case VTK_BIT:
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

/// The triangles and points of a surface; false with a problem (and its fix) when the
/// surface is empty or has cells other than triangles, vertices and lines.
bool ToTriangleMesh(
  vtkPolyData* surface, const char* port, foldremoval::TriangleMesh& mesh, std::string& problem)
{
  std::ostringstream msg;
  const vtkIdType numberOfPoints = surface->GetNumberOfPoints();
  if (surface->GetNumberOfStrips() > 0)
  {
    msg << "The " << port << " surface has " << surface->GetNumberOfStrips()
        << " triangle strips, which Fold Metrics does not take; apply Triangulate to it first.";
    problem = msg.str();
    return false;
  }
  if (numberOfPoints == 0 || surface->GetNumberOfPolys() == 0)
  {
    msg << "The " << port << " surface is empty (" << numberOfPoints << " points, "
        << surface->GetNumberOfPolys()
        << " polygons); connect a triangulated surface (e.g. the Fold Phantom's Surface or a Colon "
           "Lumen Surface).";
    problem = msg.str();
    return false;
  }
  if (numberOfPoints > std::numeric_limits<int>::max())
  {
    msg << "The " << port << " surface has " << numberOfPoints
        << " points, more than Fold Metrics can index; decimate it first.";
    problem = msg.str();
    return false;
  }

  const foldremoval::PolyDataCopyReport copied = foldremoval::CopyTriangles(surface, mesh);
  if (copied.NonTriangles > 0)
  {
    msg << "The " << port << " surface has " << copied.NonTriangles
        << " polygons that are not triangles (polygon " << copied.FirstNonTriangle << " has "
        << copied.FirstNonTriangleSize
        << " points); Fold Metrics fits triangles only: apply Triangulate to the surface first.";
    problem = msg.str();
    return false;
  }
  return true;
}

/// The names of the one-component integer point arrays of a surface, for error messages.
std::string IntegerPointArrayNames(vtkPolyData* surface)
{
  std::string names;
  vtkPointData* pointData = surface->GetPointData();
  for (int a = 0; a < pointData->GetNumberOfArrays(); ++a)
  {
    vtkDataArray* array = pointData->GetArray(a);
    if (array && array->GetName() && IsIntegerType(array->GetDataType()) &&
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
  if (!data || !IsIntegerType(data->GetDataType()))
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

/// Maps the Core's curvature progress of one surface onto [Begin, End] of the filter's.
struct ProgressRange
{
  vtkFoldMetrics* Filter;
  double Begin;
  double End;

  bool operator()(double fraction) const
  {
    this->Filter->UpdateProgress(this->Begin + (this->End - this->Begin) * fraction);
    return !this->Filter->CheckAbort();
  }
};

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
  vtkNew<vtkIntArray> id, type, count, fromInterior;
  id->SetName("FeatureId");
  type->SetName("FeatureType");
  count->SetName("NumberOfPoints");
  fromInterior->SetName("CurvatureFromInterior");
  for (vtkIntArray* array : { id.Get(), type.Get(), count.Get(), fromInterior.Get() })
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
  }
  table->AddColumn(id);
  table->AddColumn(type);
  table->AddColumn(count);
  AddMeasureColumns(table, features, hasReference, "Height", "mm", &FeatureShape::Height);
  AddMeasureColumns(
    table, features, hasReference, "MaxCurvature", "per_mm", &FeatureShape::MaximumCurvature);
  AddMeasureColumns(
    table, features, hasReference, "WidthAlongAxis", "mm", &FeatureShape::WidthAlongAxis);
  AddMeasureColumns(
    table, features, hasReference, "WidthAcrossAxis", "mm", &FeatureShape::WidthAcrossAxis);
  AddMeasureColumns(table, features, hasReference, "Diameter", "mm", &FeatureShape::Diameter);
  table->AddColumn(fromInterior);
}

/// The reference's measures and the percent changes joined into the input's features
/// (both measured with the same labels, so in the same order).
void JoinReference(
  std::vector<FeatureMeasurement>& after, const std::vector<FeatureMeasurement>& before)
{
  using foldremoval::PercentChange;
  for (size_t f = 0; f < after.size(); ++f)
  {
    FeatureMeasurement& m = after[f];
    m.HasReference = true;
    m.Before = before[f].After;
    m.ChangePercent.Height = PercentChange(m.Before.Height, m.After.Height);
    m.ChangePercent.MaximumCurvature =
      PercentChange(m.Before.MaximumCurvature, m.After.MaximumCurvature);
    m.ChangePercent.WidthAlongAxis = PercentChange(m.Before.WidthAlongAxis, m.After.WidthAlongAxis);
    m.ChangePercent.WidthAcrossAxis =
      PercentChange(m.Before.WidthAcrossAxis, m.After.WidthAcrossAxis);
    m.ChangePercent.Diameter = PercentChange(m.Before.Diameter, m.After.Diameter);
  }
}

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
  const vtkSmartPointer<vtkPolyData> wholeInput =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[0], 0));
  const vtkSmartPointer<vtkPolyData> wholeReference =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[1], 0));
  if (!foldremoval::IsFirstProcess())
  {
    return 1;
  }
  vtkPolyData* input = wholeInput;
  vtkPolyData* reference = wholeReference;
  if (!input)
  {
    vtkErrorMacro("No Input surface; connect a triangulated vtkPolyData to port 0.");
    return 0;
  }

  std::string problem;
  foldremoval::TriangleMesh after, before;
  if (!ToTriangleMesh(input, "Input", after, problem))
  {
    vtkErrorMacro(<< problem);
    return 0;
  }
  if (reference)
  {
    if (reference->GetNumberOfPoints() != input->GetNumberOfPoints())
    {
      vtkErrorMacro("The Reference has "
        << reference->GetNumberOfPoints() << " points but the Input has "
        << input->GetNumberOfPoints()
        << "; connect as Reference the surface before stretching, with the "
           "same points in the same order (the stretch filter's input), or "
           "disconnect it to measure the Input alone.");
      return 0;
    }
    if (!ToTriangleMesh(reference, "Reference", before, problem))
    {
      vtkErrorMacro(<< problem);
      return 0;
    }
  }

  // Labels.
  const Eigen::Index n = after.NumberOfPoints();
  Eigen::VectorXi ids = Eigen::VectorXi::Zero(n), types = Eigen::VectorXi::Zero(n);
  if (this->FeatureSource == LABEL_AND_TYPE_ARRAYS || this->FeatureSource == LABEL_ARRAY_ONLY)
  {
    const char* labelFix =
      "choose an integer point array with 0 on the wall and a positive id per feature "
      "(e.g. FeatureId, or vtkInsidedness from Extract Selection with Preserve Topology)";
    if (!ReadIntegerPointArray(
          this->GetInputArrayInformation(0), "label", labelFix, input, reference, ids, problem))
    {
      vtkErrorMacro(<< problem);
      return 0;
    }
    if (this->FeatureSource == LABEL_AND_TYPE_ARRAYS)
    {
      const char* typeFix =
        "choose an integer point array with the type of each feature point (1 fold, "
        "2 polyp; e.g. FeatureType), or set Feature Source to 'Label Array Only' to give "
        "every feature the Default Feature Type";
      if (!ReadIntegerPointArray(
            this->GetInputArrayInformation(1), "type", typeFix, input, reference, types, problem))
      {
        vtkErrorMacro(<< problem);
        return 0;
      }
    }
    else
    {
      types = (ids.array() != 0).cast<int>() * this->DefaultFeatureType;
    }
  }

  // Curvature of each surface (the long part: progress and abort live here).
  foldremoval::FeatureMetricsOptions options;
  options.StretchAxis =
    Eigen::Vector3d(this->StretchAxis[0], this->StretchAxis[1], this->StretchAxis[2]);
  options.Curvature.Radius = this->CurvatureRadius;
  options.Curvature.FitDegree = this->FitDegree;
  options.Curvature.BoundaryFitDegree =
    std::min(options.Curvature.BoundaryFitDegree, this->FitDegree);
  options.BaseRingWidth = this->BaseRingWidth;
  options.BaseModel = this->BaseSurface == PLANE ? foldremoval::BaseSurfaceModel::Plane
                                                 : foldremoval::BaseSurfaceModel::Quadric;
  const bool measured = this->FeatureSource != CURVATURE_ONLY;
  const bool twoSurfaces = reference && measured;
  const double curvatureEnd = 0.9, afterEnd = twoSurfaces ? 0.45 : curvatureEnd;

  foldremoval::FeatureMetricsResult afterMetrics;
  std::vector<FeatureMeasurement> features;
  foldremoval::DetectedFeatures detected;
  try
  {
    foldremoval::SurfaceCurvatureOptions curvatureOptions = options.Curvature;
    curvatureOptions.Progress = ProgressRange{ this, 0.0, afterEnd };
    const foldremoval::SurfaceCurvatureResult afterCurvature =
      foldremoval::ComputeSurfaceCurvature(after, curvatureOptions);
    if (afterCurvature.Aborted)
    {
      return 1;
    }
    foldremoval::SurfaceCurvatureResult beforeCurvature;
    if (twoSurfaces)
    {
      curvatureOptions.Progress = ProgressRange{ this, afterEnd, curvatureEnd };
      beforeCurvature = foldremoval::ComputeSurfaceCurvature(before, curvatureOptions);
      if (beforeCurvature.Aborted)
      {
        return 1;
      }
    }

    if (this->FeatureSource == AUTOMATIC_DETECTION)
    {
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
      // Folds stand out before the stretch flattens them: detect on the Reference if given.
      detected = twoSurfaces ? foldremoval::DetectFeatures(before, beforeCurvature, detection)
                             : foldremoval::DetectFeatures(after, afterCurvature, detection);
      ids = detected.FeatureId;
      types = detected.FeatureType;
      if (detected.NumberOfFolds + detected.NumberOfPolyps == 0)
      {
        vtkWarningMacro(
          "Automatic detection found no fold or polyp; lower the curvedness thresholds or the "
          "minimum feature sizes, or check Features Bulge Against Normals.");
      }
    }
    else if (measured && (ids.array() == 0).all())
    {
      vtkWarningMacro(
        "The label array is 0 at every point, so there is no feature to measure; label the "
        "features with nonzero values.");
    }

    if (measured)
    {
      afterMetrics =
        foldremoval::ComputeFeatureMetrics(after, nullptr, ids, types, options, &afterCurvature);
      features = afterMetrics.Features;
      if (twoSurfaces)
      {
        const foldremoval::FeatureMetricsResult beforeMetrics = foldremoval::ComputeFeatureMetrics(
          before, nullptr, ids, types, options, &beforeCurvature);
        JoinReference(features, beforeMetrics.Features);
      }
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

  output->ShallowCopy(input);
  const foldremoval::SurfaceCurvatureResult& curvature = afterMetrics.Curvature;
  AddPointArray(output, "MeanCurvature", curvature.MeanCurvature);
  AddPointArray(output, "GaussianCurvature", curvature.GaussianCurvature);
  AddPointArray(output, "MaxPrincipalCurvature", curvature.MaxPrincipalCurvature);
  AddPointArray(output, "MinPrincipalCurvature", curvature.MinPrincipalCurvature);
  AddPointArray(output, "ShapeIndex", curvature.ShapeIndex);
  AddPointArray(output, "Curvedness", curvature.Curvedness);
  AddPointArray(output, "HeightAboveBase", afterMetrics.PointHeight);
  if (this->FeatureSource == AUTOMATIC_DETECTION)
  {
    AddPointArray(output, "DetectedFeatureId", detected.FeatureId);
    AddPointArray(output, "DetectedFeatureType", detected.FeatureType);
  }
  if (curvature.NumberOfFailedFits > 0)
  {
    vtkWarningMacro(
      << curvature.NumberOfFailedFits << " of " << n << " points had too few neighbours within "
      << this->CurvatureRadius
      << " mm for a curvature fit (their curvature is 0); increase Curvature Radius to a few "
         "mesh spacings.");
  }
  FillFeatureTable(table, features, twoSurfaces);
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
}
