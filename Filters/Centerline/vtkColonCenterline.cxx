#include "vtkColonCenterline.h"

#include "Centerline.h"
#include "CenterlineClosedEnds.h"
#include "ColonSegments.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalPolyDataMesh.h"
#include "TaggedFluid.h"

#include "vtkAppendPolyData.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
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
#include "vtkStringArray.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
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

//------------------------------------------------------------------------------
/**
 * Segments = All: the colon segments of the air below IsoValue in the raw scalars (the same
 * air and rules as Colon Lumen Surface's, so SegmentId means the same there), in the Core's
 * frame. Null after an error naming each component and the rule that excluded it.
 */
std::unique_ptr<foldremoval::ColonSegmentClassification> ClassifySegments(vtkColonCenterline* self,
  const foldremoval::VolumeGrid& grid, const Placement& placement, vtkDataArray* scalars,
  foldremoval::VoxelComponents& air)
{
  vtkSmartPointer<vtkDataArray> values = scalars;
  if (!scalars->HasStandardMemoryLayout())
  {
    values = vtkSmartPointer<vtkFloatArray>::New();
    values->DeepCopy(scalars);
  }
  foldremoval::ColonSegmentRules rules;
  rules.MinimumVolume = self->GetMinimumSegmentVolume();
  rules.MinimumLength = self->GetMinimumSegmentLength();
  rules.MinimumRadius = self->GetMinimumSegmentRadius();
  rules.MaximumRadius = self->GetMaximumSegmentRadius();
  const Eigen::Vector3d up = placement.Direction.transpose() * Eigen::Vector3d::UnitZ();
  rules.Up = { { up.x(), up.y(), up.z() } };
  auto result = std::make_unique<foldremoval::ColonSegmentClassification>();
  try
  {
    bool labelled = false;
    switch (values->GetDataType())
    {
      vtkTemplateMacro(
        labelled = air.LabelBelow(static_cast<const VTK_TT*>(values->GetVoidPointer(0)),
          grid.Dimensions, self->GetIsoValue()));
    }
    if (!labelled)
    {
      vtkErrorWithObjectMacro(self, "The scalars' type is not numeric; choose the CT array in HU.");
      return nullptr;
    }
    *result = foldremoval::ClassifyColonSegments(air, grid.Spacing, grid.Origin, rules);
  }
  catch (const std::invalid_argument& e)
  {
    vtkErrorWithObjectMacro(self, << e.what());
    return nullptr;
  }
  if (result->Segments.empty())
  {
    vtkErrorWithObjectMacro(self,
      "Colon centerline, Segments All colon segments, at IsoValue "
        << self->GetIsoValue() << ": " << foldremoval::NoColonSegmentMessage(*result, rules));
    return nullptr;
  }
  return result;
} // ClassifySegments

/// Trilinear values of a volume's point array at Core-frame points (mm); +inf outside.
struct VolumeSampler
{
  const foldremoval::VolumeGrid& Grid;
  vtkDataArray* Values;

  double operator()(const Eigen::Vector3d& p) const
  {
    int base[3];
    double w[3];
    for (int a = 0; a < 3; ++a)
    {
      const double u = (p[a] - this->Grid.Origin[a]) / this->Grid.Spacing[a];
      if (!(u >= 0.0 && u <= this->Grid.Dimensions[a] - 1))
      {
        return std::numeric_limits<double>::infinity();
      }
      base[a] = std::min(static_cast<int>(u), std::max(0, this->Grid.Dimensions[a] - 2));
      w[a] = u - base[a];
    }
    double value = 0.0;
    for (int corner = 0; corner < 8; ++corner)
    {
      const int c[3] = { corner & 1, (corner >> 1) & 1, (corner >> 2) & 1 };
      double weight = 1.0;
      vtkIdType id = 0;
      for (int a = 2; a >= 0; --a)
      {
        const int index = std::min(base[a] + c[a], this->Grid.Dimensions[a] - 1);
        id = id * this->Grid.Dimensions[a] + index;
        weight *= c[a] ? w[a] : 1.0 - w[a];
      }
      if (weight > 0.0)
      {
        value += weight * this->Values->GetComponent(id, 0);
      }
    }
    return value;
  }
};

/// A voxel centre of a component (its first run's first voxel), Core frame, mm.
Eigen::Vector3d VoxelOfComponent(
  const foldremoval::VoxelComponents& air, const foldremoval::VolumeGrid& grid, int component)
{
  for (int k = 0; k < grid.Dimensions[2]; ++k)
  {
    for (int j = 0; j < grid.Dimensions[1]; ++j)
    {
      for (std::int64_t r = air.RowBegin(j, k); r < air.RowEnd(j, k); ++r)
      {
        if (air.ComponentOfRun(r) == component)
        {
          return Eigen::Vector3d(grid.Origin[0] + air.Run(r).Begin * grid.Spacing[0],
            grid.Origin[1] + j * grid.Spacing[1], grid.Origin[2] + k * grid.Spacing[2]);
        }
      }
    }
  }
  return Eigen::Vector3d::Zero();
}

/// Turns a line around when its end is nearer than its start to `entry` (Core frame).
void OrientFrom(foldremoval::CenterlineResult& result, const Eigen::Vector3d& entry,
  const Eigen::Vector3d& initialNormal)
{
  if (result.Points.size() < 2 ||
    !((result.Points.back() - entry).norm() < (result.Points.front() - entry).norm()))
  {
    return;
  }
  std::reverse(result.Points.begin(), result.Points.end());
  std::reverse(result.Radius.begin(), result.Radius.end());
  result.ArcLength = foldremoval::CumulativeArcLength(result.Points);
  result.Frames = foldremoval::RotationMinimizingFrames(result.Points, initialNormal);
}

/// The coverage field data of the segments' lines (world mm), in colon order.
void AddCoverage(const std::vector<foldremoval::CenterlineResult>& lines, vtkFieldData* fd)
{
  vtkNew<vtkDoubleArray> length, start, gap, covered;
  length->SetName("SegmentLength");
  start->SetName("SegmentStart");
  gap->SetName("GapLength");
  covered->SetName("CoveredLength");
  double position = 0.0, total = 0.0;
  for (std::size_t s = 0; s < lines.size(); ++s)
  {
    const double l = lines[s].ArcLength.empty() ? 0.0 : lines[s].ArcLength.back();
    if (s > 0)
    {
      const double g = (lines[s].Points.front() - lines[s - 1].Points.back()).norm();
      gap->InsertNextValue(g);
      position += g;
    }
    start->InsertNextValue(position);
    length->InsertNextValue(l);
    position += l;
    total += l;
  }
  covered->InsertNextValue(total);
  for (vtkDoubleArray* a : { length.Get(), start.Get(), gap.Get(), covered.Get() })
  {
    fd->AddArray(a);
  }
}

//------------------------------------------------------------------------------
/**
 * Segments = All: a line per colon segment, appended in colon order with SegmentId, the
 * coverage and each line's EndPointMethod in field data. False after an error.
 */
bool AllSegments(vtkColonCenterline* self, const foldremoval::VolumeGrid& grid,
  const Placement& placement, vtkDataArray* scalars, vtkDataArray* lumenValues,
  foldremoval::CenterlineOptions options, vtkPolyData* output)
{
  foldremoval::VoxelComponents air;
  const std::unique_ptr<foldremoval::ColonSegmentClassification> classification =
    ClassifySegments(self, grid, placement, scalars, air);
  if (!classification)
  {
    return false;
  }
  options.StartPoint.reset();
  options.EndPoint.reset();
  const std::size_t n = classification->Segments.size();
  std::vector<foldremoval::CenterlineResult> lines(n);
  vtkNew<vtkAppendPolyData> append;
  for (std::size_t s = 0; s < n; ++s)
  {
    const foldremoval::ColonSegment& segment = classification->Segments[s];
    options.Seed = VoxelOfComponent(air, grid, segment.Component);
    options.Progress = foldremoval::CoreProgress(self, static_cast<double>(s) / n,
      static_cast<double>(s + 1) / n, foldremoval::AbortTest::Flag);
    if (!RunCore(self, grid, lumenValues, options, lines[s]))
    {
      return false;
    }
    if (lines[s].Aborted)
    {
      return true;
    }
    // Start at the end that faces the previous segment (the first: its lowest end), or, for
    // a segment after a gap, at the end nearer the previous line's end.
    const Eigen::Vector3d entry = s == 0
      ? Eigen::Vector3d(segment.Entry[0], segment.Entry[1], segment.Entry[2])
      : lines[s - 1].Points.back();
    // Continued into closed ends (a collapse's cap), following the lumen.
    foldremoval::ClosedEndOptions closed;
    closed.Isovalue = self->GetIsoValue();
    closed.Step = options.SampleSpacing;
    const VolumeSampler sample{ grid, lumenValues };
    foldremoval::ExtendClosedEnds(lines[s], grid, sample, closed, options.InitialNormal);
    OrientFrom(lines[s], entry, options.InitialNormal);
    vtkNew<vtkPolyData> line;
    FillOutput(lines[s], placement, line);
    foldremoval::AddSegmentId(static_cast<int>(s), line);
    append->AddInputData(line);
  }
  append->Update();
  output->ShallowCopy(append->GetOutput());
  output->GetPointData()->SetActiveScalars("Radius");
  output->GetPointData()->SetActiveVectors("Tangent");
  vtkNew<vtkStringArray> methods;
  methods->SetName("EndPointMethod");
  for (const foldremoval::CenterlineResult& line : lines)
  {
    methods->InsertNextValue(line.EndPointMethod);
  }
  output->GetFieldData()->AddArray(methods);
  // The coverage in world mm: lengths are invariant under the placement's rotation.
  AddCoverage(lines, output->GetFieldData());
  self->UpdateProgress(1.0);
  return true;
} // AllSegments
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

  if (this->Segments == SEGMENTS_ALL)
  {
    return AllSegments(this, grid, placement, scalars, lumenValues, options, output) ? 1 : 0;
  }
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
  os << indent << "Segments: " << (this->Segments == SEGMENTS_ALL ? "All" : "Largest") << "\n";
  os << indent << "MinimumSegmentVolume: " << this->MinimumSegmentVolume << "\n";
  os << indent << "MinimumSegmentLength: " << this->MinimumSegmentLength << "\n";
  os << indent << "MinimumSegmentRadius: " << this->MinimumSegmentRadius << "\n";
  os << indent << "MaximumSegmentRadius: " << this->MaximumSegmentRadius << "\n";
}
