#include "vtkColonCenterline.h"

#include "Centerline.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalPolyDataMesh.h"
#include "TaggedFluid.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkColonCenterline);

namespace
{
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

/**
 * The line in world coordinates as output: the polyline with ArcLength, Radius and the frame
 * (FoldRemovalPolyDataMesh.h), Radius and Tangent the active scalars and vectors, and the
 * field EndPointMethod.
 */
void FillOutput(
  const foldremoval::CenterlineResult& result, const Placement& placement, vtkPolyData* output)
{
  const std::size_t n = result.Points.size();
  std::vector<Eigen::Vector3d> points(n);
  std::vector<foldremoval::Frame> frames(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    const foldremoval::Frame& f = result.Frames[k];
    points[k] = placement.ToWorld(result.Points[k]);
    frames[k].Tangent = placement.ToWorld(f.Tangent);
    frames[k].Normal = placement.ToWorld(f.Normal);
    // Not Direction * Binormal: a mirroring direction matrix would make the frame left-handed.
    frames[k].Binormal = frames[k].Tangent.cross(frames[k].Normal);
  }
  foldremoval::SetCenterline(points, frames, result.ArcLength, result.Radius, output);
  vtkPointData* pd = output->GetPointData();
  pd->SetActiveScalars("Radius");
  pd->SetActiveVectors("Tangent");
  foldremoval::AddFieldString(output->GetFieldData(), "EndPointMethod", result.EndPointMethod);
} // FillOutput

//------------------------------------------------------------------------------
/**
 * The input as a volume with voxels, or null after an error that names the fix (a surface,
 * e.g. the lumen surface, or an empty image given).
 */
vtkImageData* CheckVolume(vtkColonCenterline* self, vtkDataObject* inputObject)
{
  vtkImageData* input = vtkImageData::SafeDownCast(inputObject);
  if (!input)
  {
    vtkErrorWithObjectMacro(self,
      "The input is a "
        << (inputObject ? inputObject->GetClassName() : "null object")
        << ", not a volume (vtkImageData). Colon Centerline works on the CT volume, not on the "
           "lumen surface: apply it to the Colon CT Phantom's volume or an image/DICOM reader "
           "(the same input as Colon Lumen Surface), or resample the data with Resample To "
           "Image.");
    return nullptr;
  }
  if (input->GetNumberOfPoints() == 0)
  {
    vtkErrorWithObjectMacro(self,
      "The input volume is empty (no voxels). Give a 3-D CT volume that contains "
      "the colon segment.");
    return nullptr;
  }
  return input;
} // CheckVolume

//------------------------------------------------------------------------------
/**
 * The chosen array, if it is a one-component point array of the volume; otherwise null
 * after an error that names the fix.
 */
vtkDataArray* CheckScalars(
  vtkColonCenterline* self, vtkImageData* input, const foldremoval::VolumeScalars& chosen)
{
  vtkDataArray* scalars = chosen.Array;
  const char* name = chosen.Name;
  if (!scalars)
  {
    if (name && *name)
    {
      vtkErrorWithObjectMacro(self,
        "The input volume has no point array named '"
          << name << "'. Choose the CT array in Hounsfield units (e.g. HU) as Scalars.");
    }
    else
    {
      vtkErrorWithObjectMacro(self,
        "No scalars: the input volume has no point array. Give a CT volume with a "
        "point array in Hounsfield units (e.g. HU) and choose it as Scalars.");
    }
    return nullptr;
  }
  if (chosen.Association != vtkDataObject::FIELD_ASSOCIATION_POINTS ||
    scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorWithObjectMacro(self,
      "The array '" << (scalars->GetName() ? scalars->GetName() : "")
                    << "' is not a point array of the volume. Choose a point array "
                       "in Hounsfield units (cell data: apply Cell Data to Point Data).");
    return nullptr;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorWithObjectMacro(self,
      "The array '" << (scalars->GetName() ? scalars->GetName() : "") << "' has "
                    << scalars->GetNumberOfComponents()
                    << " components; the centerline needs one value (HU) per voxel. "
                       "Choose a one-component array, or extract a component first.");
    return nullptr;
  }
  return scalars;
} // CheckScalars

//------------------------------------------------------------------------------
/**
 * The volume's placement, and its voxel grid in the Core's frame. False after an error when
 * the direction matrix is not a rotation or a reflection (it shears or scales the grid).
 */
bool ReadPlacement(vtkColonCenterline* self, vtkImageData* input, Placement& placement,
  foldremoval::VolumeGrid& grid)
{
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
    vtkErrorWithObjectMacro(self,
      "The volume's direction matrix is not orthonormal (it shears or scales the "
      "voxel grid). Resample the volume onto an ordinary grid (Resample To Image).");
    return false;
  }
  int dimensions[3], extent[6];
  input->GetDimensions(dimensions);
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
  return true;
} // ReadPlacement

//------------------------------------------------------------------------------
/**
 * Runs the Core on the scalars: in place when it knows their type and they are contiguous,
 * otherwise through a float copy. False after an error (the Core's message, or not enough
 * memory for the volume).
 */
bool RunCore(vtkColonCenterline* self, const foldremoval::VolumeGrid& grid, vtkDataArray* scalars,
  const foldremoval::CenterlineOptions& options, foldremoval::CenterlineResult& result)
{
  vtkSmartPointer<vtkDataArray> values = scalars;
  const int type = scalars->GetDataType();
  const bool direct = scalars->HasStandardMemoryLayout() &&
    (type == VTK_FLOAT || type == VTK_DOUBLE || type == VTK_SHORT || type == VTK_UNSIGNED_SHORT ||
      type == VTK_INT);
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
    vtkErrorWithObjectMacro(self, << e.what());
    return false;
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorWithObjectMacro(self,
      "Not enough memory for the centerline of a "
        << grid.Dimensions[0] << " x " << grid.Dimensions[1] << " x " << grid.Dimensions[2]
        << " volume. Crop the volume to the colon segment (Extract Subset) first.");
    return false;
  }
  return true;
} // RunCore

/**
 * With Tagged Fluid: a float copy of the scalars in which the tagged fluid connected to the
 * air, the air-fluid level's band and the tissue islands inside the lumen are air
 * (foldremoval::TaggedFluidAsAir), so the Core's lumen (below IsoValue) holds them; null
 * with an error for a threshold not above IsoValue or too little memory.
 */
vtkSmartPointer<vtkDataArray> LumenWithTaggedFluid(
  vtkColonCenterline* self, const foldremoval::VolumeGrid& grid, vtkDataArray* scalars)
{
  std::vector<float> values(static_cast<std::size_t>(scalars->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < scalars->GetNumberOfTuples(); ++i)
  {
    values[static_cast<std::size_t>(i)] = static_cast<float>(scalars->GetComponent(i, 0));
  }
  const double airValue = self->GetIsoValue() - 500.0;
  try
  {
    foldremoval::TaggedFluidAsAir(values, grid.Dimensions, self->GetIsoValue(),
      self->GetTaggedFluidThreshold(), static_cast<float>(airValue), true);
  }
  catch (const std::invalid_argument& e)
  {
    vtkErrorWithObjectMacro(self, "TaggedFluidThreshold: " << e.what());
    return nullptr;
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorWithObjectMacro(self,
      "Not enough memory for the tagged fluid's copy of the volume ("
        << values.size() << " voxels): crop the volume first, or turn Tagged Fluid off.");
    return nullptr;
  }
  vtkNew<vtkFloatArray> lumen;
  lumen->SetName(scalars->GetName());
  lumen->SetNumberOfTuples(scalars->GetNumberOfTuples());
  std::copy(values.begin(), values.end(), lumen->GetPointer(0));
  return lumen;
} // LumenWithTaggedFluid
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
  // The lumen component and its distance map are global: piece 0 computes the whole line
  // from the whole volume.
  foldremoval::RequestWholeVolumeOnFirstPiece(inputVector, outputVector);
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonCenterline::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (foldremoval::RequestedPiece(outputVector->GetInformationObject(0)) > 0)
  {
    return 1; // the first process computes the whole line
  }
  vtkImageData* input = CheckVolume(this, vtkDataObject::GetData(inputVector[0], 0));
  if (!input)
  {
    return 0;
  }
  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* selected = this->GetInputArrayToProcess(0, inputVector, association);
  vtkDataArray* scalars = CheckScalars(this, input,
    foldremoval::ChooseVolumeScalars(
      selected, association, this->GetInputArrayInformation(0), input));
  Placement placement;
  foldremoval::VolumeGrid grid;
  if (!scalars || !ReadPlacement(this, input, placement, grid))
  {
    return 0;
  }
  vtkSmartPointer<vtkDataArray> lumenValues = scalars;
  if (this->TaggedFluid)
  {
    lumenValues = LumenWithTaggedFluid(this, grid, scalars);
    if (!lumenValues)
    {
      return 0;
    }
  }

  // The properties in the Core's frame.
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
  options.Progress = foldremoval::CoreProgress(this, 0.0, 1.0, foldremoval::AbortTest::Flag);

  foldremoval::CenterlineResult result;
  if (!RunCore(this, grid, lumenValues, options, result))
  {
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
  os << indent << "TaggedFluid: " << (this->TaggedFluid ? "On" : "Off") << "\n";
  os << indent << "TaggedFluidThreshold: " << this->TaggedFluidThreshold << "\n";
  os << indent << "UseEndPoints: " << (this->UseEndPoints ? "On" : "Off") << "\n";
  os << indent << "StartPoint: " << foldremoval::DescribeVector(this->StartPoint) << "\n";
  os << indent << "EndPoint: " << foldremoval::DescribeVector(this->EndPoint) << "\n";
  os << indent << "UseSeedPoint: " << (this->UseSeedPoint ? "On" : "Off") << "\n";
  os << indent << "SeedPoint: " << foldremoval::DescribeVector(this->SeedPoint) << "\n";
  os << indent << "SampleSpacing: " << this->SampleSpacing << "\n";
  os << indent << "SmoothingSigma: " << this->SmoothingSigma << "\n";
  os << indent << "Recenter: " << (this->Recenter ? "On" : "Off") << "\n";
  os << indent << "InitialNormal: " << foldremoval::DescribeVector(this->InitialNormal) << "\n";
}
