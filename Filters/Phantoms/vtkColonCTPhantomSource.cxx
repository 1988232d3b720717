#include "vtkColonCTPhantomSource.h"

#include "ColonPhantom.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <new>
#include <stdexcept>
#include <vector>

vtkStandardNewMacro(vtkColonCTPhantomSource);

static_assert(static_cast<int>(foldremoval::ColonFoldProfile::RaisedCosine) ==
      vtkColonCTPhantomSource::RAISED_COSINE &&
    static_cast<int>(foldremoval::ColonFoldProfile::HalfSine) == vtkColonCTPhantomSource::HALF_SINE,
  "FoldProfile values are passed to Core as they are");

static_assert(
  static_cast<int>(foldremoval::ColonPhantomPreset::Test) == vtkColonCTPhantomSource::TEST &&
    static_cast<int>(foldremoval::ColonPhantomPreset::Benchmark) ==
      vtkColonCTPhantomSource::BENCHMARK &&
    static_cast<int>(foldremoval::ColonPhantomPreset::SharpBend) ==
      vtkColonCTPhantomSource::SHARP_BEND,
  "the first Preset values are passed to Core as they are");

namespace
{
/// The Core preset of a Preset other than CUSTOM (the presets after CUSTOM are one further
/// on here than in Core).
foldremoval::ColonPhantomPreset CorePreset(int preset)
{
  return static_cast<foldremoval::ColonPhantomPreset>(
    preset > vtkColonCTPhantomSource::CUSTOM ? preset - 1 : preset);
}

/// One value (or vector) of field data.
void AddField(vtkFieldData* fields, const char* name, std::initializer_list<double> values)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(static_cast<int>(values.size()));
  array->SetNumberOfTuples(1);
  int c = 0;
  for (double v : values)
  {
    array->SetComponent(0, c++, v);
  }
  fields->AddArray(array);
}

/**
 * The analytic truth of the realistic features as field data: the tagged fluid (HU, gravity
 * direction, level along it), the collapse (centre, width, depth, the interval where it is
 * closed), the small bowel (segment ends, radius) and the catheter (tip, radii, HU).
 */
void AddRealismFields(const foldremoval::ColonPhantom& phantom, vtkFieldData* fields)
{
  const foldremoval::ColonPhantomSpec& spec = phantom.Spec();
  if (spec.Fluid.Enabled)
  {
    AddField(fields, "TaggedFluidHU", { spec.Fluid.HU });
    AddField(fields, "TaggedFluidGravity",
      { spec.Fluid.Gravity[0], spec.Fluid.Gravity[1], spec.Fluid.Gravity[2] });
    AddField(fields, "TaggedFluidLevel_mm", { spec.Fluid.Level });
  }
  if (spec.Collapse.Enabled)
  {
    const std::array<double, 2> closed = phantom.CollapsedInterval();
    AddField(fields, "CollapseArcLength_mm", { spec.Collapse.ArcLength });
    AddField(fields, "CollapseWidth_mm", { spec.Collapse.Width });
    AddField(fields, "CollapseDepth_mm", { spec.Collapse.Depth });
    AddField(fields, "CollapseClosedInterval_mm", { closed[0], closed[1] });
  }
  if (spec.SmallBowel.Enabled)
  {
    const auto& b = spec.SmallBowel;
    AddField(fields, "SmallBowelStart_mm", { b.Start[0], b.Start[1], b.Start[2] });
    AddField(fields, "SmallBowelEnd_mm", { b.End[0], b.End[1], b.End[2] });
    AddField(fields, "SmallBowelRadius_mm", { b.Radius });
  }
  if (spec.Catheter.Enabled)
  {
    const auto& c = spec.Catheter;
    AddField(fields, "CatheterTipArcLength_mm", { c.TipArcLength });
    AddField(fields, "CatheterRadii_mm", { c.InnerRadius, c.OuterRadius });
    AddField(fields, "CatheterHU", { c.HU });
  }
}

// Progress: the volume takes almost all of the time, the centerline's radii most of the rest.
constexpr double VolumeProgressStart = 0.02;
constexpr double VolumeProgressEnd = 0.9;

void FillFeatureTable(const std::vector<foldremoval::ColonFeature>& features, vtkTable* table)
{
  const vtkIdType rows = static_cast<vtkIdType>(features.size());
  const auto column = [&](vtkAbstractArray* array, const char* name)
  {
    array->SetName(name);
    array->SetNumberOfTuples(rows);
    table->AddColumn(array);
  };
  vtkNew<vtkIntArray> id, type, placement, host;
  vtkNew<vtkDoubleArray> arcLength, angle, width, height, extent, radius, cx, cy, cz;
  vtkNew<vtkStringArray> description;
  column(id, "FeatureId");
  column(type, "FeatureType");
  column(placement, "Placement");
  column(host, "HostFeatureId");
  column(arcLength, "ArcLength_mm");
  column(angle, "Angle_rad");
  column(width, "Width_mm");
  column(height, "Height_mm");
  column(extent, "AngularExtent");
  column(radius, "Radius_mm");
  column(cx, "CenterX_mm");
  column(cy, "CenterY_mm");
  column(cz, "CenterZ_mm");
  column(description, "Description");
  for (vtkIdType row = 0; row < rows; ++row)
  {
    const foldremoval::ColonFeature& f = features[row];
    id->SetValue(row, f.Id);
    type->SetValue(row, f.Type);
    placement->SetValue(row, f.Placement);
    host->SetValue(row, f.HostId);
    arcLength->SetValue(row, f.ArcLength);
    angle->SetValue(row, f.Angle);
    width->SetValue(row, f.Width);
    height->SetValue(row, f.Height);
    extent->SetValue(row, f.AngularExtent);
    radius->SetValue(row, f.Radius);
    cx->SetValue(row, f.Center.x());
    cy->SetValue(row, f.Center.y());
    cz->SetValue(row, f.Center.z());
    description->SetValue(row, f.Description);
  }
}

/// The Core spec for the source's properties; throws std::invalid_argument when unusable.
foldremoval::ColonPhantomSpec MakeSpec(vtkColonCTPhantomSource* self)
{
  foldremoval::ColonPhantomSpec spec;
  const int preset = self->GetPreset();
  if (preset == vtkColonCTPhantomSource::CUSTOM)
  {
    for (int a = 0; a < 3; ++a)
    {
      spec.Dimensions[a] = self->GetDimensions()[a];
      spec.Spacing[a] = self->GetSpacing()[a];
      spec.Origin[a] = self->GetOrigin()[a];
    }
    spec.Shape = static_cast<foldremoval::ColonPathShape>(self->GetPathShape());
    spec.LumenRadius = self->GetLumenRadius();
  }
  else
  {
    spec = foldremoval::ColonPhantomPresetSpec(CorePreset(preset));
  }
  spec.FoldProfile = static_cast<foldremoval::ColonFoldProfile>(self->GetFoldProfile());
  spec.LumenAirHU = self->GetLumenAirHU();
  spec.TissueHU = self->GetTissueHU();
  spec.OutsideAirHU = self->GetOutsideAirHU();
  spec.BlurSigma = self->GetBlurSigma();
  spec.NoiseSigma = self->GetNoiseSigma();
  spec.RandomSeed = static_cast<std::uint32_t>(self->GetRandomSeed());
  spec.LabelBand = self->GetLabelBand();
  spec.CenterlineStep = self->GetCenterlineStep();
  if (preset == vtkColonCTPhantomSource::CUSTOM)
  {
    foldremoval::ColonFeatureLayout layout;
    layout.NumberOfFolds = self->GetNumberOfFolds();
    layout.FoldHeight = self->GetFoldHeight();
    layout.FoldWidth = self->GetFoldWidth();
    layout.PartialFolds = self->GetPartialFolds() != 0;
    layout.PolypRadius = self->GetPolypRadius();
    foldremoval::LayOutColonFeatures(spec, layout);
  }
  return spec;
} // MakeSpec

/**
 * The requested part of the volume, as an extent clipped to the whole one: all of it unless
 * a parallel run (one z-slab per process) or a consumer asks for less. Empty (min > max
 * along an axis) when the request misses the volume.
 */
void RequestedExtent(vtkInformation* imageInfo, const std::array<int, 3>& dimensions, int extent[6])
{
  for (int a = 0; a < 3; ++a)
  {
    extent[2 * a] = 0;
    extent[2 * a + 1] = dimensions[a] - 1;
  }
  if (imageInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT()))
  {
    int requested[6];
    imageInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), requested);
    for (int a = 0; a < 3; ++a)
    {
      extent[2 * a] = std::max(extent[2 * a], requested[2 * a]);
      extent[2 * a + 1] = std::min(extent[2 * a + 1], requested[2 * a + 1]);
    }
  }
} // RequestedExtent

/// Sizes the voxel arrays; false after an error when the memory is not there.
bool AllocateVolume(vtkColonCTPhantomSource* self, vtkIdType voxels, vtkFloatArray* hu,
  vtkIntArray* featureId, vtkIntArray* featureType)
{
  try
  {
    hu->SetNumberOfTuples(voxels);
    featureId->SetNumberOfTuples(voxels);
    featureType->SetNumberOfTuples(voxels);
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorWithObjectMacro(self,
      "Not enough memory for a volume of " << voxels << " voxels (about " << voxels * 12.0 / 1e9
                                           << " GB): reduce Dimensions.");
    return false;
  }
  if (hu->GetNumberOfTuples() != voxels || featureId->GetNumberOfTuples() != voxels ||
    featureType->GetNumberOfTuples() != voxels)
  {
    vtkErrorWithObjectMacro(self,
      "Not enough memory for a volume of " << voxels << " voxels (about " << voxels * 12.0 / 1e9
                                           << " GB): reduce Dimensions.");
    return false;
  }
  return true;
} // AllocateVolume

/**
 * Fills the voxel arrays over `extent` (size[] voxels along each axis, none empty): the
 * phantom makes whole z-slices, which are cut to the requested rows and columns when the
 * extent is narrower. False when aborted.
 */
bool GenerateVolume(const foldremoval::ColonPhantom& phantom, const int extent[6],
  const int size[3], const foldremoval::ColonProgressCallback& progress, vtkFloatArray* hu,
  vtkIntArray* featureId, vtkIntArray* featureType)
{
  const foldremoval::ColonPhantomSpec& spec = phantom.Spec();
  if (size[0] == spec.Dimensions[0] && size[1] == spec.Dimensions[1])
  {
    return phantom.GenerateSlices(extent[4], size[2], hu->GetPointer(0), featureId->GetPointer(0),
      featureType->GetPointer(0), progress);
  }
  const std::size_t slab = std::size_t(spec.Dimensions[0]) * spec.Dimensions[1] * size[2];
  std::vector<float> slabHU(slab);
  std::vector<int> slabId(slab), slabType(slab);
  if (!phantom.GenerateSlices(
        extent[4], size[2], slabHU.data(), slabId.data(), slabType.data(), progress))
  {
    return false;
  }
  vtkIdType out = 0;
  for (int k = 0; k < size[2]; ++k)
  {
    for (int j = extent[2]; j <= extent[3]; ++j)
    {
      const std::size_t row = (std::size_t(k) * spec.Dimensions[1] + j) * spec.Dimensions[0];
      for (int i = extent[0]; i <= extent[1]; ++i, ++out)
      {
        hu->SetValue(out, slabHU[row + i]);
        featureId->SetValue(out, slabId[row + i]);
        featureType->SetValue(out, slabType[row + i]);
      }
    }
  }
  return true;
} // GenerateVolume
} // namespace

vtkColonCTPhantomSource::vtkColonCTPhantomSource()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(3);
}

int vtkColonCTPhantomSource::FillOutputPortInformation(int port, vtkInformation* info)
{
  if (port == 1)
  {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkPolyData");
    return 1;
  }
  if (port == 2)
  {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkTable");
    return 1;
  }
  return this->Superclass::FillOutputPortInformation(port, info);
}

int vtkColonCTPhantomSource::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  // Only the grid is needed here; errors are reported (once) by RequestData.
  int dimensions[3];
  double spacing[3], origin[3];
  if (this->Preset == CUSTOM)
  {
    std::copy(this->Dimensions, this->Dimensions + 3, dimensions);
    std::copy(this->Spacing, this->Spacing + 3, spacing);
    std::copy(this->Origin, this->Origin + 3, origin);
  }
  else
  {
    const foldremoval::ColonPhantomSpec spec =
      foldremoval::ColonPhantomPresetSpec(CorePreset(this->Preset));
    for (int a = 0; a < 3; ++a)
    {
      dimensions[a] = spec.Dimensions[a];
      spacing[a] = spec.Spacing[a];
      origin[a] = spec.Origin[a];
    }
  }
  int extent[6];
  for (int a = 0; a < 3; ++a)
  {
    extent[2 * a] = 0;
    extent[2 * a + 1] = std::max(dimensions[a], 1) - 1;
    if (!(spacing[a] > 0.0) || !std::isfinite(spacing[a]))
    {
      spacing[a] = 1.0;
    }
    if (!std::isfinite(origin[a]))
    {
      origin[a] = 0.0;
    }
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  // Any sub-extent (a parallel run's pieces) is made from the whole z-slices it spans: the
  // phantom is generated slice by slice.
  outInfo->Set(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT(), 1);
  // The centerline and the table go to piece 0 only (without this the pipeline would ask
  // every process for all of them).
  outputVector->GetInformationObject(1)->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  outputVector->GetInformationObject(2)->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, VTK_FLOAT, 1);
  return 1;
}

int vtkColonCTPhantomSource::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* image = vtkImageData::GetData(outputVector, 0);
  vtkPolyData* centerline = vtkPolyData::GetData(outputVector, 1);
  vtkTable* table = vtkTable::GetData(outputVector, 2);
  image->Initialize();
  centerline->Initialize();
  table->Initialize();

  std::unique_ptr<foldremoval::ColonPhantom> phantom;
  try
  {
    phantom = std::make_unique<foldremoval::ColonPhantom>(MakeSpec(this));
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorMacro(<< error.what());
    return 0;
  }
  this->UpdateProgress(VolumeProgressStart);

  // The volume: the requested part of it.
  const foldremoval::ColonPhantomSpec& spec = phantom->Spec();
  int extent[6];
  RequestedExtent(outputVector->GetInformationObject(0), spec.Dimensions, extent);
  const bool empty = extent[0] > extent[1] || extent[2] > extent[3] || extent[4] > extent[5];
  const int size[3] = { empty ? 0 : extent[1] - extent[0] + 1,
    empty ? 0 : extent[3] - extent[2] + 1, empty ? 0 : extent[5] - extent[4] + 1 };
  const vtkIdType voxels = static_cast<vtkIdType>(size[0]) * size[1] * size[2];
  vtkNew<vtkFloatArray> hu;
  vtkNew<vtkIntArray> featureId, featureType;
  hu->SetName("HU");
  featureId->SetName("FeatureId");
  featureType->SetName("FeatureType");
  if (!AllocateVolume(this, voxels, hu, featureId, featureType))
  {
    return 0;
  }
  if (voxels > 0 &&
    !GenerateVolume(*phantom, extent, size,
      foldremoval::CoreProgress(
        this, VolumeProgressStart, VolumeProgressEnd, foldremoval::AbortTest::CheckAbort),
      hu, featureId, featureType))
  {
    return 1; // aborted: leave the outputs empty
  }
  image->SetExtent(extent);
  image->SetSpacing(spec.Spacing[0], spec.Spacing[1], spec.Spacing[2]);
  image->SetOrigin(spec.Origin[0], spec.Origin[1], spec.Origin[2]);
  image->GetPointData()->SetScalars(hu);
  image->GetPointData()->AddArray(featureId);
  image->GetPointData()->AddArray(featureType);
  AddRealismFields(*phantom, image->GetFieldData());

  // The centerline and the table are single objects: only piece 0, on the first process of a
  // parallel run, has them (ParaView may ask the other processes for a table's piece 0 too).
  const auto firstPiece = [outputVector](int port)
  {
    return foldremoval::IsFirstProcess() &&
      foldremoval::RequestedPiece(outputVector->GetInformationObject(port)) == 0;
  };
  if (firstPiece(1))
  {
    const foldremoval::ColonCenterline& line = phantom->TrueCenterline();
    foldremoval::SetCenterline(line.Points, line.Frames, line.ArcLength, line.Radius, centerline);
  }
  this->UpdateProgress(0.98);
  if (firstPiece(2))
  {
    FillFeatureTable(phantom->Features(), table);
    AddRealismFields(*phantom, table->GetFieldData());
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkColonCTPhantomSource::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Preset: " << this->Preset << "\n";
  os << indent << "Dimensions: " << this->Dimensions[0] << " " << this->Dimensions[1] << " "
     << this->Dimensions[2] << "\n";
  os << indent << "Spacing: " << this->Spacing[0] << " " << this->Spacing[1] << " "
     << this->Spacing[2] << "\n";
  os << indent << "Origin: " << this->Origin[0] << " " << this->Origin[1] << " " << this->Origin[2]
     << "\n";
  os << indent << "PathShape: " << this->PathShape << "\n";
  os << indent << "LumenRadius: " << this->LumenRadius << "\n";
  os << indent << "NumberOfFolds: " << this->NumberOfFolds << "\n";
  os << indent << "FoldHeight: " << this->FoldHeight << "\n";
  os << indent << "FoldWidth: " << this->FoldWidth << "\n";
  os << indent << "PartialFolds: " << this->PartialFolds << "\n";
  os << indent << "PolypRadius: " << this->PolypRadius << "\n";
  os << indent
     << "FoldProfile: " << (this->FoldProfile == HALF_SINE ? "HALF_SINE" : "RAISED_COSINE") << "\n";
  os << indent << "NoiseSigma: " << this->NoiseSigma << "\n";
  os << indent << "RandomSeed: " << this->RandomSeed << "\n";
  os << indent << "BlurSigma: " << this->BlurSigma << "\n";
  os << indent << "LumenAirHU: " << this->LumenAirHU << "\n";
  os << indent << "TissueHU: " << this->TissueHU << "\n";
  os << indent << "OutsideAirHU: " << this->OutsideAirHU << "\n";
  os << indent << "LabelBand: " << this->LabelBand << "\n";
  os << indent << "CenterlineStep: " << this->CenterlineStep << "\n";
}
