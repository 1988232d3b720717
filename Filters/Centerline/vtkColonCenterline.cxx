#include "vtkColonCenterline.h"

#include "Centerline.h"

#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

vtkStandardNewMacro(vtkColonCenterline);

namespace
{
std::string DescribeVector(const double* v)
{
  std::ostringstream text;
  text << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return text.str();
}

/**
 * The image's placement: physical = Origin + Direction * (index * spacing). The Core works on
 * an axis-aligned grid, so it gets the volume in a frame rotated by Direction^T (the world
 * itself when Direction is the identity, so its messages quote the user's coordinates).
 */
struct Placement
{
  Eigen::Matrix3d Direction;

  Eigen::Vector3d ToCore(const double* world) const
  {
    return this->Direction.transpose() * Eigen::Vector3d(world[0], world[1], world[2]);
  }
  Eigen::Vector3d ToWorld(const Eigen::Vector3d& v) const { return this->Direction * v; }
};

/// Runs the Core on the scalar type the array holds (one of the Core's instantiations).
template <typename T>
foldremoval::CenterlineResult Compute(const foldremoval::VolumeGrid& grid, vtkDataArray* scalars,
  const foldremoval::CenterlineOptions& options)
{
  return foldremoval::ComputeCenterline<T>(
    grid, static_cast<const T*>(scalars->GetVoidPointer(0)), options);
}

/**
 * Automatic end points come in no particular order; a fixed one makes ArcLength (the sheet's
 * x in Colon Flatten) reproducible: the line starts at its lower end in world z (for an axial
 * CT in patient coordinates, the inferior end). Reversed, the arc length and the frames are
 * recomputed from the new start, so they stay rotation-minimizing from InitialNormal.
 */
void OrientUpwards(foldremoval::CenterlineResult& result, const Placement& placement,
  const Eigen::Vector3d& initialNormal)
{
  if (result.Points.size() < 2 ||
    !(placement.ToWorld(result.Points.back()).z() < placement.ToWorld(result.Points.front()).z()))
  {
    return;
  }
  std::reverse(result.Points.begin(), result.Points.end());
  std::reverse(result.Radius.begin(), result.Radius.end());
  result.ArcLength = foldremoval::CumulativeArcLength(result.Points);
  result.Frames = foldremoval::RotationMinimizingFrames(result.Points, initialNormal);
}

void FillOutput(
  const foldremoval::CenterlineResult& result, const Placement& placement, vtkPolyData* output)
{
  const vtkIdType n = static_cast<vtkIdType>(result.Points.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  vtkNew<vtkDoubleArray> arcLength, radius, tangent, normal, binormal;
  arcLength->SetName("ArcLength");
  radius->SetName("Radius");
  tangent->SetName("Tangent");
  normal->SetName("Normal");
  binormal->SetName("Binormal");
  arcLength->SetNumberOfTuples(n);
  radius->SetNumberOfTuples(n);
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
    const Eigen::Vector3d p = placement.ToWorld(result.Points[k]);
    const foldremoval::Frame& f = result.Frames[k];
    const Eigen::Vector3d t = placement.ToWorld(f.Tangent);
    const Eigen::Vector3d nrm = placement.ToWorld(f.Normal);
    // Not Direction * Binormal: a mirroring direction matrix would make the frame left-handed.
    const Eigen::Vector3d b = t.cross(nrm);
    points->SetPoint(k, p.x(), p.y(), p.z());
    arcLength->SetValue(k, result.ArcLength[k]);
    radius->SetValue(k, result.Radius[k]);
    tangent->SetTuple3(k, t.x(), t.y(), t.z());
    normal->SetTuple3(k, nrm.x(), nrm.y(), nrm.z());
    binormal->SetTuple3(k, b.x(), b.y(), b.z());
    connectivity->SetValue(k, k);
  }
  offsets->SetValue(0, 0);
  offsets->SetValue(1, n);
  vtkNew<vtkCellArray> lines;
  lines->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetLines(lines);
  vtkPointData* pd = output->GetPointData();
  pd->AddArray(arcLength);
  pd->AddArray(radius);
  pd->AddArray(tangent);
  pd->AddArray(normal);
  pd->AddArray(binormal);
  pd->SetActiveScalars("Radius");
  pd->SetActiveVectors("Tangent");

  vtkNew<vtkStringArray> method;
  method->SetName("EndPointMethod");
  method->InsertNextValue(result.EndPointMethod);
  output->GetFieldData()->AddArray(method);
}
} // namespace

//------------------------------------------------------------------------------
vtkColonCenterline::vtkColonCenterline()
{
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

//------------------------------------------------------------------------------
int vtkColonCenterline::FillInputPortInformation(int, vtkInformation* info)
{
  // Any data set is accepted so that a surface given by mistake gets an error naming the fix.
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonCenterline::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The lumen component and its distance map are global: piece 0 asks for the whole volume
  // and computes the whole line; the other pieces of a parallel run ask for none of it, so
  // that the volume is read or generated once.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const bool firstPiece = !outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) ||
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) == 0;
  if (inInfo && inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    static const int nothing[6] = { 0, -1, 0, -1, 0, -1 };
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
      firstPiece ? inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()) : nothing, 6);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
    // A producer that makes sub-extents (image readers, the Colon CT Phantom) would turn a
    // piece request into a part of the volume: piece 0 asks for piece 0 of 1 (the whole
    // volume), the others for the empty extent alone.
    if (firstPiece)
    {
      inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
      inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
    }
    else
    {
      inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
      inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
    }
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonCenterline::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) &&
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) > 0)
  {
    return 1; // the first process computes the whole line
  }

  vtkDataObject* inputObject = vtkDataObject::GetData(inputVector[0], 0);
  vtkImageData* input = vtkImageData::SafeDownCast(inputObject);
  if (!input)
  {
    vtkErrorMacro("The input is a "
      << (inputObject ? inputObject->GetClassName() : "null object")
      << ", not a volume (vtkImageData). Colon Centerline works on the CT volume, not on the "
         "lumen surface: apply it to the Colon CT Phantom's volume or an image/DICOM reader "
         "(the same input as Colon Lumen Surface), or resample the data with Resample To Image.");
    return 0;
  }
  int dimensions[3];
  input->GetDimensions(dimensions);
  if (input->GetNumberOfPoints() == 0)
  {
    vtkErrorMacro("The input volume is empty (no voxels). Give a 3-D CT volume that contains "
                  "the colon segment.");
    return 0;
  }

  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* scalars = this->GetInputArrayToProcess(0, inputVector, association);
  vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
  const char* name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  if (!scalars && (!name || !*name))
  {
    // No array chosen (e.g. a proxy made before its input was updated): the active scalars.
    scalars = input->GetPointData()->GetScalars();
    association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  }
  if (!scalars)
  {
    if (name && *name)
    {
      vtkErrorMacro("The input volume has no point array named '"
        << name << "'. Choose the CT array in Hounsfield units (e.g. HU) as Scalars.");
    }
    else
    {
      vtkErrorMacro("No scalars: the input volume has no point array. Give a CT volume with a "
                    "point array in Hounsfield units (e.g. HU) and choose it as Scalars.");
    }
    return 0;
  }
  if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS ||
    scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorMacro(
      "The array '" << (scalars->GetName() ? scalars->GetName() : "")
                    << "' is not a point array of the volume. Choose a point array "
                       "in Hounsfield units (cell data: apply Cell Data to Point Data).");
    return 0;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("The array '" << (scalars->GetName() ? scalars->GetName() : "") << "' has "
                                << scalars->GetNumberOfComponents()
                                << " components; the centerline needs one value (HU) per voxel. "
                                   "Choose a one-component array, or extract a component first.");
    return 0;
  }

  // Placement: the direction matrix must be a rotation (or a reflection).
  Placement placement;
  vtkMatrix3x3* direction = input->GetDirectionMatrix();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      placement.Direction(r, c) = direction->GetElement(r, c);
    }
  }
  if (!((placement.Direction.transpose() * placement.Direction - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff() < 1e-6))
  {
    vtkErrorMacro("The volume's direction matrix is not orthonormal (it shears or scales the "
                  "voxel grid). Resample the volume onto an ordinary grid (Resample To Image).");
    return 0;
  }
  foldremoval::VolumeGrid grid;
  {
    int extent[6];
    input->GetExtent(extent);
    double spacing[3];
    input->GetSpacing(spacing);
    const Eigen::Vector3d origin = placement.ToCore(input->GetOrigin());
    for (int a = 0; a < 3; ++a)
    {
      grid.Dimensions[a] = dimensions[a];
      grid.Spacing[a] = spacing[a];
      grid.Origin[a] = origin[a] + extent[2 * a] * spacing[a]; // the first voxel's centre
    }
  }

  foldremoval::CenterlineOptions options;
  options.Isovalue = this->IsoValue;
  if (this->UseSeedPoint)
  {
    options.Seed = placement.ToCore(this->SeedPoint);
  }
  if (this->UseEndPoints)
  {
    options.StartPoint = placement.ToCore(this->StartPoint);
    options.EndPoint = placement.ToCore(this->EndPoint);
  }
  options.SampleSpacing = this->SampleSpacing;
  options.SmoothingSigma = this->SmoothingSigma;
  options.Recenter = this->Recenter != 0;
  options.InitialNormal = placement.ToCore(this->InitialNormal);
  options.Progress = [this](double fraction)
  {
    this->UpdateProgress(fraction);
    return !this->GetAbortExecute();
  };

  // The Core reads the values in place when it knows their type and they are contiguous;
  // anything else goes through a float copy.
  vtkSmartPointer<vtkDataArray> values = scalars;
  const int type = scalars->GetDataType();
  const bool direct = scalars->HasStandardMemoryLayout() &&
    (type == VTK_FLOAT || type == VTK_DOUBLE || type == VTK_SHORT || type == VTK_UNSIGNED_SHORT ||
      type == VTK_INT);
  foldremoval::CenterlineResult result;
  try
  {
    if (!direct)
    {
      vtkNew<vtkFloatArray> copy;
      copy->DeepCopy(scalars);
      values = copy;
    }
    switch (direct ? type : VTK_FLOAT)
    {
      case VTK_DOUBLE:
        result = Compute<double>(grid, values, options);
        break;
      case VTK_SHORT:
        result = Compute<std::int16_t>(grid, values, options);
        break;
      case VTK_UNSIGNED_SHORT:
        result = Compute<std::uint16_t>(grid, values, options);
        break;
      case VTK_INT:
        result = Compute<std::int32_t>(grid, values, options);
        break;
      default:
        result = Compute<float>(grid, values, options);
        break;
    }
  }
  catch (const std::invalid_argument& e)
  {
    vtkErrorMacro(<< e.what());
    return 0;
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorMacro("Not enough memory for the centerline of a "
      << dimensions[0] << " x " << dimensions[1] << " x " << dimensions[2]
      << " volume. Crop the volume to the colon segment (Extract Subset) first.");
    return 0;
  }
  if (result.Aborted)
  {
    return 1;
  }
  if (!this->UseEndPoints)
  {
    OrientUpwards(result, placement, options.InitialNormal);
  }

  FillOutput(result, placement, output);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkColonCenterline::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "UseEndPoints: " << (this->UseEndPoints ? "On" : "Off") << "\n";
  os << indent << "StartPoint: " << DescribeVector(this->StartPoint) << "\n";
  os << indent << "EndPoint: " << DescribeVector(this->EndPoint) << "\n";
  os << indent << "UseSeedPoint: " << (this->UseSeedPoint ? "On" : "Off") << "\n";
  os << indent << "SeedPoint: " << DescribeVector(this->SeedPoint) << "\n";
  os << indent << "SampleSpacing: " << this->SampleSpacing << "\n";
  os << indent << "SmoothingSigma: " << this->SmoothingSigma << "\n";
  os << indent << "Recenter: " << (this->Recenter ? "On" : "Off") << "\n";
  os << indent << "InitialNormal: " << DescribeVector(this->InitialNormal) << "\n";
}
