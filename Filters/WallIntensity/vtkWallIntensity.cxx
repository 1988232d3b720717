#include "vtkWallIntensity.h"

#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"
#include "TriangleMesh.h"
#include "WallIntensity.h"

#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <sstream>
#include <stdexcept>
#include <string>

vtkStandardNewMacro(vtkWallIntensity);

namespace
{

/// How far from the surface (mm) AUTOMATIC compares the two sides.
constexpr double SideProbe = 1.0;

const char* DirectionName(int direction)
{
  switch (direction)
  {
    case vtkWallIntensity::ALONG_NORMALS:
      return "ALONG_NORMALS";
    case vtkWallIntensity::AGAINST_NORMALS:
      return "AGAINST_NORMALS";
    default:
      return "AUTOMATIC";
  }
}

/// The surface's triangles and the 3-D position of each point; false with the problem.
bool ReadSurface(
  vtkPolyData* input, bool useOriginal, foldremoval::TriangleMesh& surface, std::string& problem)
{
  const foldremoval::SurfaceWording wording{ "Wall Intensity", "The Input", "The Input sheet",
    "the sheet of Colon Flatten or Quasistatic Stretch" };
  foldremoval::PolyDataCopyReport copied;
  if (!foldremoval::ToTriangleMesh(input, wording, surface, copied, problem))
  {
    return false;
  }
  std::ostringstream msg;
  if (copied.NonTriangles > 0)
  {
    msg << "The Input has " << copied.NonTriangles << " polygons that are not triangles (polygon "
        << copied.FirstNonTriangle << " has " << copied.FirstNonTriangleSize
        << " points); Wall Intensity needs triangles for the wall normals: apply Triangulate "
           "first.";
    problem = msg.str();
    return false;
  }
  if (!useOriginal)
  {
    return true;
  }
  if (!foldremoval::ReadVectorArray(input->GetPointData(), "OriginalCoordinates", surface.Points))
  {
    msg << "The Input has no three-component point array OriginalCoordinates (each sheet "
           "point's 3-D position); connect the output of Colon Flatten or Quasistatic Stretch, "
           "or turn Use Original Coordinates off for a 3-D surface.";
    problem = msg.str();
    return false;
  }
  return true;
}

/// Points and unit vectors taken into the volume's axis-aligned frame origin + D^-1 (p -
/// origin), in which voxel (i, j, k) lies at origin + (i, j, k) * spacing (D the direction
/// matrix, a rotation, so lengths are kept).
void ToVolumeFrame(
  vtkImageData* volume, foldremoval::PointMatrix& points, foldremoval::PointMatrix& normals)
{
  vtkMatrix3x3* direction = volume->GetDirectionMatrix();
  if (direction->IsIdentity())
  {
    return;
  }
  vtkNew<vtkMatrix3x3> inverse;
  vtkMatrix3x3::Invert(direction, inverse);
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      m(r, c) = inverse->GetElement(r, c);
    }
  }
  const double* o = volume->GetOrigin();
  const Eigen::RowVector3d origin(o[0], o[1], o[2]);
  for (Eigen::Index v = 0; v < points.rows(); ++v)
  {
    points.row(v) = origin + (m * (points.row(v) - origin).transpose()).transpose();
    const Eigen::Vector3d n = m * normals.row(v).transpose();
    normals.row(v) =
      n.norm() > 0.0 ? Eigen::RowVector3d(n.normalized().transpose()) : Eigen::RowVector3d::Zero();
  }
}

/// The sampling, for the scalar type T of the volume's array.
template <typename T>
int SampleVolume(const T* values, vtkImageData* volume, const foldremoval::PointMatrix& points,
  const foldremoval::PointMatrix& normals, int directionChoice,
  const foldremoval::WallSlabOptions& options, foldremoval::WallSlabResult& result)
{
  foldremoval::VoxelGrid<T> grid;
  grid.Values = values;
  volume->GetDimensions(grid.Dimensions);
  volume->GetSpacing(grid.Spacing);
  volume->GetOrigin(grid.Origin);
  // The volume's extent may not start at 0: voxel (0, 0, 0) of the array is at its start.
  int extent[6];
  volume->GetExtent(extent);
  for (int d = 0; d < 3; ++d)
  {
    grid.Origin[d] += extent[2 * d] * grid.Spacing[d];
  }
  int sign = directionChoice == vtkWallIntensity::ALONG_NORMALS ? 1 : -1;
  if (directionChoice == vtkWallIntensity::AUTOMATIC)
  {
    sign = foldremoval::BrighterSide(grid, points, normals, SideProbe);
    if (sign == 0)
    {
      return 0;
    }
  }
  result = foldremoval::SampleWallSlab(grid, points, normals, sign, options);
  return sign;
}

} // namespace

//------------------------------------------------------------------------------
vtkWallIntensity::vtkWallIntensity()
{
  this->SetNumberOfInputPorts(2);
  this->SetInputArrayToProcess(
    0, 1, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

//------------------------------------------------------------------------------
int vtkWallIntensity::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), port == 1 ? "vtkImageData" : "vtkPolyData");
  return 1;
}

//------------------------------------------------------------------------------
int vtkWallIntensity::RequestUpdateExtent(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  this->Superclass::RequestUpdateExtent(request, inputVector, outputVector);
  // The sheet may reach anywhere in the volume: the first piece asks for all of it, the
  // others (whose outputs stay empty) for nothing.
  vtkInformation* volumeInfo = inputVector[1]->GetInformationObject(0);
  if (!volumeInfo || !volumeInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return 1;
  }
  const bool firstPiece = foldremoval::RequestedPiece(outputVector->GetInformationObject(0)) == 0;
  static const int nothing[6] = { 0, -1, 0, -1, 0, -1 };
  volumeInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
    firstPiece ? volumeInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()) : nothing, 6);
  volumeInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
  if (firstPiece)
  {
    volumeInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
    volumeInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  }
  else
  {
    volumeInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
    volumeInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkWallIntensity::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  const vtkSmartPointer<vtkPolyData> input =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[0], 0));
  if (!foldremoval::IsFirstProcess())
  {
    return 1;
  }
  vtkImageData* volume = vtkImageData::GetData(inputVector[1], 0);
  if (!input)
  {
    vtkErrorMacro("No Input sheet; connect the output of Colon Flatten or Quasistatic Stretch.");
    return 0;
  }
  if (!volume || volume->GetNumberOfPoints() == 0)
  {
    vtkErrorMacro("No CT volume on the Volume port; connect the volume the lumen surface was "
                  "made from (a reader or the Colon CT Phantom's Volume).");
    return 0;
  }
  foldremoval::WallSlabOptions options;
  options.SlabStart = this->SlabStart;
  options.SlabDepth = this->SlabDepth;
  options.NumberOfSamples = this->NumberOfSamples;
  options.Progress = foldremoval::CoreProgress(this, 0.1, 0.95, foldremoval::AbortTest::CheckAbort);
  try
  {
    foldremoval::ValidateWallSlabOptions(options);
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorMacro(<< error.what());
    return 0;
  }
  // The chosen array is looked up by name on the Volume itself (a Server Manager array
  // selection names its port 0, the sheet, which may carry an interpolated array of the same
  // name); no name: the volume's active scalars.
  vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
  const char* name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  vtkDataArray* selected = name && *name ? volume->GetPointData()->GetArray(name) : nullptr;
  const foldremoval::VolumeScalars chosen = foldremoval::ChooseVolumeScalars(
    selected, vtkDataObject::FIELD_ASSOCIATION_POINTS, arrayInfo, volume);
  if (!chosen.Array || chosen.Association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
  {
    vtkErrorMacro("The Volume has no point array "
      << (chosen.Name ? std::string("'") + chosen.Name + "'" : std::string("of active scalars"))
      << "; choose the volume's Hounsfield-unit point array as Scalars.");
    return 0;
  }
  if (chosen.Array->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("The Volume's array '" << (chosen.Array->GetName() ? chosen.Array->GetName() : "")
                                         << "' has " << chosen.Array->GetNumberOfComponents()
                                         << " components; choose a one-component array of "
                                            "Hounsfield units.");
    return 0;
  }

  foldremoval::TriangleMesh surface;
  std::string problem;
  if (!ReadSurface(input, this->UseOriginalCoordinates != 0, surface, problem))
  {
    vtkErrorMacro(<< problem);
    return 0;
  }
  foldremoval::PointMatrix points = surface.Points;
  foldremoval::PointMatrix normals = foldremoval::VertexNormals(surface.Points, surface.Triangles);
  ToVolumeFrame(volume, points, normals);
  this->UpdateProgress(0.1);

  vtkSmartPointer<vtkDataArray> values = chosen.Array;
  if (!values->HasStandardMemoryLayout())
  {
    values = vtkSmartPointer<vtkDoubleArray>::New();
    values->DeepCopy(chosen.Array);
  }
  foldremoval::WallSlabResult result;
  int sign = 0;
  try
  {
    switch (values->GetDataType())
    {
      vtkTemplateMacro(sign = SampleVolume(static_cast<const VTK_TT*>(values->GetVoidPointer(0)),
                         volume, points, normals, this->NormalDirection, options, result));
      default:
        vtkErrorMacro("The Volume's array has the unsupported type "
          << values->GetDataTypeAsString() << "; convert it to a numeric array.");
        return 0;
    }
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorMacro(<< error.what());
    return 0;
  }
  if (sign == 0)
  {
    vtkErrorMacro("No point of the surface has air on one side and brighter wall on the other "
                  "within the volume; check that the Volume is the one the surface was made "
                  "from (same position in mm), or set Normal Direction by hand.");
    return 0;
  }
  if (result.Aborted)
  {
    return 1;
  }

  output->ShallowCopy(input);
  vtkNew<vtkFieldData> fieldData;
  fieldData->ShallowCopy(input->GetFieldData());
  output->SetFieldData(fieldData);
  output->GetPointData()->AddArray(foldremoval::NewDoubleArray("WallMeanHU", result.Mean));
  output->GetPointData()->AddArray(foldremoval::NewDoubleArray("WallMaxHU", result.Max));
  foldremoval::AddFieldDouble(fieldData, "WallSlabStart", this->SlabStart);
  foldremoval::AddFieldDouble(fieldData, "WallSlabDepth", this->SlabDepth);
  foldremoval::AddFieldInteger(fieldData, "WallNumberOfSamples", this->NumberOfSamples);
  foldremoval::AddFieldInteger(fieldData, "WallNormalSign", sign);
  foldremoval::AddFieldInteger(fieldData, "WallPointsOutsideVolume", result.PointsOutside);
  if (result.PointsOutside > 0)
  {
    vtkWarningMacro(<< result.PointsOutside << " of " << points.rows()
                    << " points have their whole slab outside the volume (WallMeanHU and "
                       "WallMaxHU are NaN there); is the Volume the one the surface came from?");
  }
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkWallIntensity::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SlabStart: " << this->SlabStart << "\n";
  os << indent << "SlabDepth: " << this->SlabDepth << "\n";
  os << indent << "NumberOfSamples: " << this->NumberOfSamples << "\n";
  os << indent << "NormalDirection: " << DirectionName(this->NormalDirection) << "\n";
  os << indent << "UseOriginalCoordinates: " << (this->UseOriginalCoordinates ? "On" : "Off")
     << "\n";
}
