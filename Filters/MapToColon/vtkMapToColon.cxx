#include "vtkMapToColon.h"

#include "FoldRemovalAlgorithm.h"

#include "VolumeSampling.h"

#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkMapToColon);

namespace
{
const char* const CoordinatesName = "OriginalCoordinates";

/// The volume's geometry as the Core takes it.
foldremoval::VolumeGeometry GridOf(vtkImageData* volume)
{
  foldremoval::VolumeGeometry grid;
  int extent[6];
  volume->GetExtent(extent);
  for (int e = 0; e < 6; ++e)
  {
    grid.Extent[e] = extent[e];
  }
  const double* origin = volume->GetOrigin();
  const double* spacing = volume->GetSpacing();
  vtkMatrix3x3* direction = volume->GetDirectionMatrix();
  for (int r = 0; r < 3; ++r)
  {
    grid.Origin[r] = origin[r];
    grid.Spacing[r] = spacing[r];
    for (int c = 0; c < 3; ++c)
    {
      grid.Direction(r, c) = direction->GetElement(r, c);
    }
  }
  return grid;
}

/// A 3-component double field array of one tuple.
void AddFieldVector(vtkFieldData* fd, const char* name, const double* v)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->InsertNextTuple(v);
  fd->AddArray(array);
}

/// A 3-component int field array of one tuple.
void AddFieldIndex(vtkFieldData* fd, const char* name, const std::array<int, 3>& ijk)
{
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->InsertNextTypedTuple(ijk.data());
  fd->AddArray(array);
}

/**
 * The sheet points' positions on the colon (OriginalCoordinates) as the output's points and
 * vertices, with the input's point arrays and SheetCoordinates. Returns the positions; an
 * empty vector after an error.
 */
std::vector<Eigen::Vector3d> PlacePoints(vtkMapToColon* self, vtkDataSet* input, vtkPolyData* out)
{
  const vtkIdType n = input->GetNumberOfPoints();
  if (n == 0)
  {
    vtkErrorWithObjectMacro(self,
      "The input has no points: the selection is empty. Select points or cells on the sheet "
      "(e.g. the Stretched Sheet), extract them with Extract Selection (Copy Active "
      "Selection, Apply) and connect that to Map To Colon's Input.");
    return {};
  }
  vtkDataArray* coordinates = input->GetPointData()->GetArray(CoordinatesName);
  if (!coordinates || coordinates->GetNumberOfComponents() != 3)
  {
    vtkErrorWithObjectMacro(self,
      "The input has no 3-component point array "
        << CoordinatesName
        << " (the points' positions on the colon). Connect points of a sheet made by Colon "
           "Flatten (or stretched by Quasistatic Stretch after it), e.g. a selection of the "
           "Stretched Sheet extracted with Extract Selection.");
    return {};
  }
  std::vector<Eigen::Vector3d> positions(n);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  vtkNew<vtkDoubleArray> sheet;
  sheet->SetName("SheetCoordinates");
  sheet->SetNumberOfComponents(3);
  sheet->SetNumberOfTuples(n);
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(n, n);
  for (vtkIdType p = 0; p < n; ++p)
  {
    double x[3];
    coordinates->GetTuple(p, x);
    points->SetPoint(p, x);
    positions[p] = Eigen::Vector3d(x[0], x[1], x[2]);
    sheet->SetTuple(p, input->GetPoint(p));
    verts->InsertNextCell(1, &p);
  }
  out->SetPoints(points);
  out->SetVerts(verts);
  out->GetPointData()->PassData(input->GetPointData());
  out->GetPointData()->AddArray(sheet);
  return positions;
} // PlacePoints

/**
 * The volume's array to sample: the named point array, or the active point scalars; null
 * after an error.
 */
vtkDataArray* VolumeValues(vtkMapToColon* self, vtkImageData* volume)
{
  const char* name = self->GetVolumeArrayName();
  const bool named = name && *name;
  vtkDataArray* values =
    named ? volume->GetPointData()->GetArray(name) : volume->GetPointData()->GetScalars();
  if (!values)
  {
    vtkErrorWithObjectMacro(self,
      "The Volume has " << (named ? std::string("no point array named '") + name + "'"
                                  : std::string("no active point scalars"))
                        << " (it has " << volume->GetPointData()->GetNumberOfArrays()
                        << " point arrays). Choose its array of Hounsfield units as Volume "
                           "Array.");
    return nullptr;
  }
  if (values->GetNumberOfComponents() != 1)
  {
    vtkErrorWithObjectMacro(self,
      "The Volume's array '" << (values->GetName() ? values->GetName() : "") << "' has "
                             << values->GetNumberOfComponents()
                             << " components; choose a one-component array of Hounsfield "
                                "units as Volume Array.");
    return nullptr;
  }
  return values;
} // VolumeValues

/// VoxelIndex and HU of every output point, and the mapping's field data.
void AddVolumeArrays(const foldremoval::VolumeMapping& mapping, vtkPolyData* out)
{
  const vtkIdType n = static_cast<vtkIdType>(mapping.Value.size());
  vtkNew<vtkIntArray> voxel;
  voxel->SetName("VoxelIndex");
  voxel->SetNumberOfComponents(3);
  voxel->SetComponentName(0, "i");
  voxel->SetComponentName(1, "j");
  voxel->SetComponentName(2, "k");
  voxel->SetNumberOfTuples(n);
  vtkNew<vtkDoubleArray> hu;
  hu->SetName("HU");
  hu->SetNumberOfTuples(n);
  for (vtkIdType p = 0; p < n; ++p)
  {
    voxel->SetTypedTuple(p, mapping.VoxelIndex[p].data());
    hu->SetValue(p, mapping.Value[p]);
  }
  out->GetPointData()->AddArray(voxel);
  out->GetPointData()->AddArray(hu);
  foldremoval::AddFieldInteger(out->GetFieldData(), "PointsOutsideVolume", mapping.Outside);
}

/**
 * The volume's index plane number `index` along `axis` as quads on the voxel centres, with
 * the sampled array; and its field data.
 */
void MakeSlice(const foldremoval::VolumeGeometry& grid, vtkDataArray* values, int axis, int index,
  const Eigen::Vector3d& centre, vtkPolyData* slice)
{
  const int u = (axis + 1) % 3;
  const int v = (axis + 2) % 3;
  const int nu = grid.Dimension(u);
  const int nv = grid.Dimension(v);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(nu) * nv);
  vtkSmartPointer<vtkDataArray> sliceValues = vtk::TakeSmartPointer(values->NewInstance());
  sliceValues->SetName(values->GetName() ? values->GetName() : "HU");
  sliceValues->SetNumberOfTuples(static_cast<vtkIdType>(nu) * nv);
  vtkIdType p = 0;
  for (int b = 0; b < nv; ++b)
  {
    for (int a = 0; a < nu; ++a, ++p)
    {
      std::array<int, 3> ijk;
      ijk[axis] = index;
      ijk[u] = grid.Extent[2 * u] + a;
      ijk[v] = grid.Extent[2 * v] + b;
      const Eigen::Vector3d x = grid.PhysicalPoint(Eigen::Vector3d(ijk[0], ijk[1], ijk[2]));
      points->SetPoint(p, x.data());
      sliceValues->SetTuple(p, static_cast<vtkIdType>(grid.PointId(ijk)), values);
    }
  }
  vtkNew<vtkCellArray> quads;
  if (nu > 1 && nv > 1)
  {
    quads->AllocateExact(static_cast<vtkIdType>(nu - 1) * (nv - 1), 4 * (nu - 1) * (nv - 1));
    for (int b = 0; b + 1 < nv; ++b)
    {
      for (int a = 0; a + 1 < nu; ++a)
      {
        const vtkIdType c = static_cast<vtkIdType>(b) * nu + a;
        const vtkIdType quad[4] = { c, c + 1, c + 1 + nu, c + nu };
        quads->InsertNextCell(4, quad);
      }
    }
  }
  slice->SetPoints(points);
  slice->SetPolys(quads);
  slice->GetPointData()->SetScalars(sliceValues);

  // Only the slice's own field data (not the sheet's, which the pipeline passes on).
  vtkNew<vtkFieldData> fd;
  slice->SetFieldData(fd);
  foldremoval::AddFieldInteger(fd, "SliceAxis", axis);
  foldremoval::AddFieldInteger(fd, "SliceIndex", index);
  std::array<int, 3> first{ { grid.Extent[0], grid.Extent[2], grid.Extent[4] } };
  first[axis] = index;
  const Eigen::Vector3d origin = grid.PhysicalPoint(Eigen::Vector3d(first[0], first[1], first[2]));
  AddFieldVector(fd, "SliceOrigin", origin.data());
  Eigen::Vector3d c = grid.ContinuousIndex(centre);
  c[axis] = index;
  const Eigen::Vector3d onPlane = grid.PhysicalPoint(c);
  AddFieldVector(fd, "SliceCentre", onPlane.data());
} // MakeSlice
} // namespace

//------------------------------------------------------------------------------
vtkMapToColon::vtkMapToColon()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(2);
}

//------------------------------------------------------------------------------
vtkMapToColon::~vtkMapToColon()
{
  this->SetVolumeArrayName(nullptr);
}

//------------------------------------------------------------------------------
int vtkMapToColon::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  }
  else
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkMapToColon::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkPolyData");
  return 1;
}

//------------------------------------------------------------------------------
int vtkMapToColon::RequestUpdateExtent(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (!this->Superclass::RequestUpdateExtent(request, inputVector, outputVector))
  {
    return 0;
  }
  // Every process maps its own points against the whole volume.
  if (vtkInformation* volumeInfo = inputVector[1]->GetInformationObject(0))
  {
    if (volumeInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    {
      volumeInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
        volumeInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()), 6);
    }
    volumeInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
    volumeInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
    volumeInfo->Set(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT(), 1);
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkMapToColon::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkDataSet* input = vtkDataSet::GetData(inputVector[0], 0);
  vtkImageData* volume =
    this->GetNumberOfInputConnections(1) > 0 ? vtkImageData::GetData(inputVector[1], 0) : nullptr;
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkPolyData* slice = vtkPolyData::GetData(outputVector, 1);
  if (!input)
  {
    vtkErrorMacro("Map To Colon needs an Input: connect points of the sheet (e.g. a selection "
                  "of the Stretched Sheet extracted with Extract Selection).");
    return 0;
  }
  if (this->SampleVolume && !volume)
  {
    vtkErrorMacro("No CT volume is connected to Volume while Sample Volume is on: connect "
                  "the volume the sheet was made from (e.g. the CT volume), or turn Sample "
                  "Volume off to get the 3-D positions alone.");
    return 0;
  }
  vtkDataArray* values = nullptr;
  foldremoval::VolumeGeometry grid;
  if (this->SampleVolume)
  {
    values = VolumeValues(this, volume);
    if (!values)
    {
      return 0;
    }
    grid = GridOf(volume);
    try
    {
      foldremoval::CheckVolumeGrid(grid);
    }
    catch (const std::invalid_argument& e)
    {
      vtkErrorMacro(<< e.what() << " Connect the CT volume the sheet was made from to Volume.");
      return 0;
    }
  }

  const std::vector<Eigen::Vector3d> positions = PlacePoints(this, input, output);
  if (positions.empty())
  {
    output->Initialize();
    return 0;
  }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : positions)
  {
    centre += x;
  }
  centre /= static_cast<double>(positions.size());
  AddFieldVector(output->GetFieldData(), "Centre", centre.data());
  if (!this->SampleVolume)
  {
    this->UpdateProgress(1.0);
    return 1;
  }

  const foldremoval::VolumeMapping mapping = foldremoval::MapPointsToVolume(
    grid, positions, [values](long long id) { return values->GetComponent(id, 0); },
    foldremoval::CoreProgress(this, 0.0, 0.9, foldremoval::AbortTest::Flag));
  if (mapping.Value.size() != positions.size())
  {
    output->Initialize(); // aborted
    return 1;
  }
  if (mapping.Outside == static_cast<int>(positions.size()))
  {
    vtkErrorMacro("None of the " << positions.size()
                                 << " points lies in the Volume: their OriginalCoordinates "
                                    "are outside it. Connect the CT volume the sheet was made "
                                    "from to Volume.");
    output->Initialize();
    return 0;
  }
  if (mapping.Outside > 0)
  {
    vtkWarningMacro(<< mapping.Outside << " of " << positions.size()
                    << " points lie outside the Volume: their VoxelIndex is -1 -1 -1 and "
                       "their HU NaN.");
  }
  AddVolumeArrays(mapping, output);
  std::array<int, 3> centreVoxel;
  if (!foldremoval::NearestVoxel(grid, centre, centreVoxel))
  {
    centreVoxel = { { -1, -1, -1 } };
  }
  AddFieldIndex(output->GetFieldData(), "CentreVoxelIndex", centreVoxel);
  this->UpdateProgress(0.9);
  MakeSlice(grid, values, this->SliceAxis, foldremoval::SliceIndex(grid, centre, this->SliceAxis),
    centre, slice);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkMapToColon::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SampleVolume: " << (this->SampleVolume ? "On" : "Off") << "\n";
  os << indent << "VolumeArrayName: " << (this->VolumeArrayName ? this->VolumeArrayName : "(none)")
     << "\n";
  os << indent << "SliceAxis: " << this->SliceAxis << "\n";
}
