#include "vtkColonLumenSurface.h"

#include "EdgeCollapse.h"
#include "FoldRemovalPolyDataMesh.h"
#include "VoxelComponents.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkFlyingEdges3D.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkProbeFilter.h"
#include "vtkQuadricDecimation.h"
#include "vtkReverseSense.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTriangleMeshPointNormals.h"
#include "vtkWindowedSincPolyDataFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkColonLumenSurface);

namespace
{
// Share of the progress bar of each stage.
constexpr double LabelEnd = 0.25;
constexpr double FieldEnd = 0.32;
constexpr double ContourEnd = 0.6;
constexpr double SmoothEnd = 0.8;
constexpr double DecimateEnd = 0.88;
constexpr double CollapseEnd = 0.9;
constexpr double NormalsEnd = 0.93;

/// Forwards an inner filter's progress into [Begin, End] of the outer filter's progress and
/// passes an abort of the outer filter on to the inner one.
class StageProgress
{
public:
  StageProgress(vtkAlgorithm* outer, vtkAlgorithm* inner, double begin, double end)
    : Outer(outer)
    , Inner(inner)
    , Begin(begin)
    , End(end)
  {
    this->Callback->SetCallback(&StageProgress::Forward);
    this->Callback->SetClientData(this);
    this->Tag = inner->AddObserver(vtkCommand::ProgressEvent, this->Callback);
  }
  ~StageProgress() { this->Inner->RemoveObserver(this->Tag); }
  StageProgress(const StageProgress&) = delete;
  void operator=(const StageProgress&) = delete;

private:
  static void Forward(vtkObject* caller, unsigned long, void* clientData, void* callData)
  {
    auto* self = static_cast<StageProgress*>(clientData);
    // Threaded filters may report out of order: keep the bar moving forward.
    self->Fraction = std::max(self->Fraction, callData ? *static_cast<double*>(callData) : 0.0);
    self->Outer->UpdateProgress(self->Begin + (self->End - self->Begin) * self->Fraction);
    if (self->Outer->GetAbortExecute())
    {
      static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
    }
  }

  vtkAlgorithm* Outer;
  vtkAlgorithm* Inner;
  double Begin, End;
  double Fraction = 0.0;
  unsigned long Tag = 0;
  vtkNew<vtkCallbackCommand> Callback;
};

std::string DescribeVector(const double* v)
{
  std::ostringstream text;
  text << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return text.str();
}

/// Values of the contouring field: air stays below the isovalue and tissue above it by at
/// least Margin, so that no vertex of the isosurface falls onto a voxel.
struct FieldLevels
{
  double Iso;   ///< the isovalue, as classification threshold (air: value < Iso)
  float Air;    ///< highest air value
  float Tissue; ///< lowest tissue value, also given to other components' air and to NaN
};

FieldLevels MakeFieldLevels(double iso, double dataRange)
{
  const double margin = 1e-3 * std::max(dataRange, 1e-6);
  FieldLevels levels{ iso, static_cast<float>(iso - margin), static_cast<float>(iso + margin) };
  const float isoF = static_cast<float>(iso);
  // Keep the levels distinct from the isovalue in float precision.
  if (!(static_cast<double>(levels.Air) < iso))
  {
    levels.Air = std::nextafter(std::min(isoF, levels.Air), -HUGE_VALF);
    while (!(static_cast<double>(levels.Air) < iso))
    {
      levels.Air = std::nextafter(levels.Air, -HUGE_VALF);
    }
  }
  if (!(static_cast<double>(levels.Tissue) > iso))
  {
    levels.Tissue = std::nextafter(std::max(isoF, levels.Tissue), HUGE_VALF);
    while (!(static_cast<double>(levels.Tissue) > iso))
    {
      levels.Tissue = std::nextafter(levels.Tissue, HUGE_VALF);
    }
  }
  return levels;
}

/**
 * Writes the contouring field over box (inclusive index bounds of the input): the input's
 * values pushed away from the isovalue, with the air of every component but the lumen (and
 * NaN) turned into tissue.
 */
template <typename T>
void FillLumenField(const T* values, const std::array<int, 3>& dims,
  const foldremoval::VoxelComponents& components, int lumen, const std::array<int, 6>& box,
  const FieldLevels& levels, float* field)
{
  const int bx = box[1] - box[0] + 1, by = box[3] - box[2] + 1, bz = box[5] - box[4] + 1;
  const vtkIdType rows = static_cast<vtkIdType>(by) * bz;
  vtkSMPTools::For(0, rows,
    [&](vtkIdType firstRow, vtkIdType lastRow)
    {
      for (vtkIdType row = firstRow; row < lastRow; ++row)
      {
        const int j = box[2] + static_cast<int>(row % by);
        const int k = box[4] + static_cast<int>(row / by);
        const T* in = values + (static_cast<vtkIdType>(k) * dims[1] + j) * dims[0] + box[0];
        float* out = field + row * bx;
        for (int i = 0; i < bx; ++i)
        {
          const double v = static_cast<double>(in[i]);
          if (v < levels.Iso)
          {
            out[i] = std::min(static_cast<float>(v), levels.Air);
          }
          else if (v >= levels.Iso)
          {
            out[i] = std::max(static_cast<float>(v), levels.Tissue);
          }
          else // NaN
          {
            out[i] = levels.Tissue;
          }
        }
        for (vtkIdType r = components.RowBegin(j, k); r < components.RowEnd(j, k); ++r)
        {
          if (components.ComponentOfRun(r) == lumen)
          {
            continue;
          }
          const foldremoval::VoxelRun& run = components.Run(r);
          const int begin = std::max(run.Begin, box[0]) - box[0];
          const int end = std::min(run.End, box[1] + 1) - box[0];
          for (int i = begin; i < end; ++i)
          {
            out[i] = levels.Tissue;
          }
        }
      }
    });
}

bool IsIntegerType(int dataType)
{
  return dataType != VTK_FLOAT && dataType != VTK_DOUBLE;
}
} // namespace

//------------------------------------------------------------------------------
vtkColonLumenSurface::vtkColonLumenSurface()
{
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

//------------------------------------------------------------------------------
int vtkColonLumenSurface::FillInputPortInformation(int, vtkInformation* info)
{
  // Any data set is accepted so that a wrong input type gets an error that names the fix.
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataSet");
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonLumenSurface::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The components are global: piece 0 asks for the whole volume (never a part of it) and
  // makes the whole surface; the other pieces of a parallel run ask for none of it, so that
  // the volume is read or generated once.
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
int vtkColonLumenSurface::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) &&
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) > 0)
  {
    return 1; // the first process makes the whole surface
  }

  vtkDataObject* inputObject = vtkDataObject::GetData(inputVector[0], 0);
  vtkImageData* input = vtkImageData::SafeDownCast(inputObject);
  if (!input)
  {
    vtkErrorMacro("The input is a " << (inputObject ? inputObject->GetClassName() : "null object")
                                    << ", not a volume (vtkImageData). Apply Colon Lumen "
                                       "Surface to a CT volume (the Colon CT Phantom, an image "
                                       "or DICOM reader), or resample the data with Resample "
                                       "To Image first.");
    return 0;
  }

  int dimensions[3];
  input->GetDimensions(dimensions);
  const std::array<int, 3> dims{ { dimensions[0], dimensions[1], dimensions[2] } };
  if (input->GetNumberOfPoints() == 0 || dims[0] < 2 || dims[1] < 2 || dims[2] < 2)
  {
    int extent[6];
    input->GetExtent(extent);
    vtkErrorMacro("The input volume is empty or flat (extent "
      << extent[0] << " " << extent[1] << " " << extent[2] << " " << extent[3] << " " << extent[4]
      << " " << extent[5]
      << "): the lumen surface needs at least 2 voxels along each axis. Give a 3-D volume.");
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
    name = nullptr;
  }
  if (!scalars)
  {
    vtkErrorMacro("No scalars to contour: the input volume has "
      << (name ? std::string("no point array named '") + name + "'"
               : std::string("no point scalars"))
      << " (it has " << input->GetPointData()->GetNumberOfArrays()
      << " point arrays). Select the volume's point array of Hounsfield units as Scalars.");
    return 0;
  }
  if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
  {
    vtkErrorMacro("The selected array '" << (scalars->GetName() ? scalars->GetName() : "")
                                         << "' holds cell data; select a point array of "
                                            "Hounsfield units, or apply Cell Data to Point "
                                            "Data first.");
    return 0;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("The selected array '"
      << (scalars->GetName() ? scalars->GetName() : "") << "' has "
      << scalars->GetNumberOfComponents()
      << " components; Colon Lumen Surface contours one value per voxel: select a "
         "one-component array of Hounsfield units, or extract one component first (Calculator).");
    return 0;
  }
  if (scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorMacro("The selected array has " << scalars->GetNumberOfTuples() << " values for "
                                            << input->GetNumberOfPoints()
                                            << " voxels; give one value per voxel.");
    return 0;
  }

  // Arrays in another memory layout are converted once; the usual ones are read in place.
  vtkSmartPointer<vtkDataArray> values = scalars;
  if (!scalars->HasStandardMemoryLayout())
  {
    values = vtkSmartPointer<vtkFloatArray>::New();
    values->DeepCopy(scalars);
  }

  // 1. Air components.
  foldremoval::VoxelComponents components;
  components.SetNumberOfThreads(vtkSMPTools::GetEstimatedNumberOfThreads());
  const auto progress = [this](double fraction)
  {
    this->UpdateProgress(LabelEnd * fraction);
    return !this->GetAbortExecute();
  };
  bool labelled = false;
  try
  {
    switch (values->GetDataType())
    {
      vtkTemplateMacro(
        labelled = components.LabelBelow(
          static_cast<const VTK_TT*>(values->GetVoidPointer(0)), dims, this->IsoValue, progress));
      default:
        vtkErrorMacro("The selected array's type " << values->GetDataTypeAsString()
                                                   << " is not numeric; select an array of "
                                                      "Hounsfield units.");
        return 0;
    }
  }
  catch (const std::exception& error)
  {
    vtkErrorMacro(<< error.what());
    return 0;
  }
  if (!labelled)
  {
    return 1; // aborted
  }
  double range[2];
  values->GetFiniteRange(range, 0);
  const vtkIdType voxels = input->GetNumberOfPoints();
  if (components.NumberOfVoxelsBelow() == 0)
  {
    vtkErrorMacro("No air at IsoValue " << this->IsoValue << ": no voxel is below it (the values"
                                        << " range from " << range[0] << " to " << range[1]
                                        << "). Raise the IsoValue, or select the array in "
                                           "Hounsfield units (rescale slope and intercept "
                                           "applied).");
    return 0;
  }
  if (components.NumberOfVoxelsBelow() == voxels)
  {
    vtkErrorMacro("No tissue at IsoValue " << this->IsoValue << ": every voxel is below it (the "
                                           << "values range from " << range[0] << " to " << range[1]
                                           << "). Lower the IsoValue, or select the array in "
                                              "Hounsfield units.");
    return 0;
  }

  // 2. Which component is the lumen (the rule shared with the centerline, VoxelComponents.h).
  std::optional<foldremoval::LumenSeed> seed;
  if (this->UseSeedPoint)
  {
    double continuous[3];
    input->TransformPhysicalPointToContinuousIndex(this->SeedPoint, continuous);
    int extent[6];
    input->GetExtent(extent);
    seed.emplace();
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      seed->Voxel[a] = static_cast<int>(std::floor(continuous[a] + 0.5)) - extent[2 * a];
      inside =
        inside && std::isfinite(continuous[a]) && seed->Voxel[a] >= 0 && seed->Voxel[a] < dims[a];
    }
    if (!inside)
    {
      double bounds[6];
      input->GetBounds(bounds);
      vtkErrorMacro("The SeedPoint "
        << DescribeVector(this->SeedPoint) << " mm lies outside the volume (bounds x " << bounds[0]
        << ".." << bounds[1] << ", y " << bounds[2] << ".." << bounds[3] << ", z " << bounds[4]
        << ".." << bounds[5]
        << " mm). Move it into the colon's air, or turn "
           "UseSeedPoint off.");
      return 0;
    }
  }
  std::string whyNot;
  const int lumen = foldremoval::SelectLumenComponent(components, seed, &whyNot);
  if (lumen < 0)
  {
    if (seed)
    {
      const vtkIdType v =
        (static_cast<vtkIdType>(seed->Voxel[2]) * dims[1] + seed->Voxel[1]) * dims[0] +
        seed->Voxel[0];
      vtkErrorMacro("The SeedPoint "
        << DescribeVector(this->SeedPoint) << " mm (its nearest voxel holds "
        << scalars->GetComponent(v, 0) << ", IsoValue " << this->IsoValue << "): " << whyNot);
    }
    else
    {
      vtkErrorMacro("At IsoValue " << this->IsoValue << ", " << whyNot
                                   << " Turn UseSeedPoint on and place the SeedPoint there.");
    }
    return 0;
  }
  if (this->GetAbortExecute())
  {
    return 1;
  }

  // 3. The contouring field over the lumen's bounding box plus one voxel.
  std::array<int, 6> box = components.Extent(lumen);
  for (int a = 0; a < 3; ++a)
  {
    box[2 * a] = std::max(0, box[2 * a] - 1);
    box[2 * a + 1] = std::min(dims[a] - 1, box[2 * a + 1] + 1);
  }
  const FieldLevels levels = MakeFieldLevels(this->IsoValue, range[1] - range[0]);
  vtkNew<vtkFloatArray> fieldValues;
  fieldValues->SetName("LumenField");
  fieldValues->SetNumberOfTuples(
    static_cast<vtkIdType>(box[1] - box[0] + 1) * (box[3] - box[2] + 1) * (box[5] - box[4] + 1));
  switch (values->GetDataType())
  {
    vtkTemplateMacro(FillLumenField(static_cast<const VTK_TT*>(values->GetVoidPointer(0)), dims,
      components, lumen, box, levels, fieldValues->GetPointer(0)));
  }
  int inputExtent[6];
  input->GetExtent(inputExtent);
  vtkNew<vtkImageData> field;
  field->SetOrigin(input->GetOrigin());
  field->SetSpacing(input->GetSpacing());
  field->SetDirectionMatrix(input->GetDirectionMatrix());
  field->SetExtent(box[0] + inputExtent[0], box[1] + inputExtent[0], box[2] + inputExtent[2],
    box[3] + inputExtent[2], box[4] + inputExtent[4], box[5] + inputExtent[4]);
  field->GetPointData()->SetScalars(fieldValues);
  this->UpdateProgress(FieldEnd);
  if (this->GetAbortExecute())
  {
    return 1;
  }

  // 4. The isosurface.
  vtkSmartPointer<vtkPolyData> surface;
  {
    vtkNew<vtkFlyingEdges3D> contour;
    contour->SetInputData(field);
    contour->SetValue(0, this->IsoValue);
    contour->ComputeNormalsOff();
    contour->ComputeGradientsOff();
    contour->ComputeScalarsOff();
    contour->InterpolateAttributesOff();
    StageProgress stage(this, contour, FieldEnd, ContourEnd);
    contour->Update();
    surface = contour->GetOutput();
  }
  if (this->GetAbortExecute())
  {
    return 1;
  }
  // Flying edges winds triangles so that their normals point towards lower values (the
  // air) in index space; a mirroring direction matrix turns that round.
  if (input->GetDirectionMatrix()->Determinant() < 0.0)
  {
    vtkNew<vtkReverseSense> reverse;
    reverse->SetInputData(surface);
    reverse->ReverseCellsOn();
    reverse->ReverseNormalsOff();
    reverse->Update();
    surface = reverse->GetOutput();
  }

  // 5. Optional smoothing and decimation.
  if (this->Smoothing)
  {
    vtkNew<vtkWindowedSincPolyDataFilter> smoother;
    smoother->SetInputData(surface);
    smoother->SetNumberOfIterations(this->SmoothingIterations);
    smoother->SetPassBand(this->SmoothingPassBand);
    smoother->NormalizeCoordinatesOn();
    smoother->BoundarySmoothingOff(); // the open ends stay on the volume's faces
    smoother->FeatureEdgeSmoothingOff();
    smoother->NonManifoldSmoothingOff();
    StageProgress stage(this, smoother, ContourEnd, SmoothEnd);
    smoother->Update();
    surface = smoother->GetOutput();
    if (this->GetAbortExecute())
    {
      return 1;
    }
  }
  if (this->Decimation && this->TargetReduction > 0.0)
  {
    vtkNew<vtkQuadricDecimation> decimator;
    decimator->SetInputData(surface);
    decimator->SetTargetReduction(this->TargetReduction);
    decimator->VolumePreservationOn();
    StageProgress stage(this, decimator, SmoothEnd, DecimateEnd);
    decimator->Update();
    surface = decimator->GetOutput();
    if (this->GetAbortExecute())
    {
      return 1;
    }
  }

  // Needle triangles out: collapse the shortest edges.
  vtkIdType collapsed = 0;
  if (this->MinimumEdgeLength > 0.0)
  {
    double spacing[3];
    input->GetSpacing(spacing);
    foldremoval::TriangleMesh mesh;
    foldremoval::CopyTriangles(surface, mesh);
    foldremoval::EdgeCollapseResult result;
    try
    {
      result = foldremoval::CollapseShortEdges(mesh,
        this->MinimumEdgeLength *
          std::min({ std::abs(spacing[0]), std::abs(spacing[1]), std::abs(spacing[2]) }));
    }
    catch (const std::invalid_argument& error)
    {
      // Not expected from the isosurface; said plainly if it happens.
      vtkErrorMacro("The short-edge collapse refused the isosurface ("
        << error.what() << "): set Minimum Edge Length to 0 to skip it.");
      return 0;
    }
    collapsed = result.CollapsedEdges;
    auto collapsedSurface = vtkSmartPointer<vtkPolyData>::New();
    foldremoval::SetTriangles(result.Mesh, collapsedSurface);
    surface = collapsedSurface;
  }
  this->UpdateProgress(CollapseEnd);
  if (this->GetAbortExecute())
  {
    return 1;
  }

  // 6. Normals from the winding: into the lumen.
  {
    vtkNew<vtkTriangleMeshPointNormals> normals;
    normals->SetInputData(surface);
    StageProgress stage(this, normals, CollapseEnd, NormalsEnd);
    normals->Update();
    surface = normals->GetOutput();
  }
  if (this->GetAbortExecute())
  {
    return 1;
  }

  // 7. The input's point arrays: labels from the nearest voxel, values interpolated.
  vtkNew<vtkImageData> valueSource;
  valueSource->CopyStructure(input);
  vtkPointData* inputPoints = input->GetPointData();
  std::vector<vtkDataArray*> labels;
  for (int a = 0; a < inputPoints->GetNumberOfArrays(); ++a)
  {
    vtkDataArray* array = inputPoints->GetArray(a);
    if (!array || !array->GetName() || surface->GetPointData()->HasArray(array->GetName()))
    {
      continue;
    }
    if (IsIntegerType(array->GetDataType()))
    {
      labels.push_back(array);
    }
    else
    {
      valueSource->GetPointData()->AddArray(array);
    }
  }
  if (!labels.empty())
  {
    const vtkIdType nPoints = surface->GetNumberOfPoints();
    std::vector<vtkIdType> nearest(nPoints);
    int extent[6];
    input->GetExtent(extent);
    vtkSMPTools::For(0, nPoints,
      [&](vtkIdType first, vtkIdType last)
      {
        double x[3], continuous[3];
        int index[3];
        for (vtkIdType p = first; p < last; ++p)
        {
          surface->GetPoint(p, x);
          input->TransformPhysicalPointToContinuousIndex(x, continuous);
          for (int a = 0; a < 3; ++a)
          {
            const int rounded = static_cast<int>(std::floor(continuous[a] + 0.5));
            index[a] = std::min(std::max(rounded, extent[2 * a]), extent[2 * a + 1]);
          }
          nearest[p] = input->ComputePointId(index);
        }
      });
    for (vtkDataArray* label : labels)
    {
      vtkSmartPointer<vtkDataArray> onSurface = vtk::TakeSmartPointer(label->NewInstance());
      onSurface->SetName(label->GetName());
      onSurface->SetNumberOfComponents(label->GetNumberOfComponents());
      onSurface->SetNumberOfTuples(nPoints);
      for (vtkIdType p = 0; p < nPoints; ++p)
      {
        onSurface->SetTuple(p, nearest[p], label);
      }
      surface->GetPointData()->AddArray(onSurface);
    }
  }
  this->UpdateProgress(0.95);
  if (valueSource->GetPointData()->GetNumberOfArrays() > 0)
  {
    double spacing[3];
    input->GetSpacing(spacing);
    vtkNew<vtkProbeFilter> prober;
    prober->SetInputData(surface);
    prober->SetSourceData(valueSource);
    prober->PassPointArraysOn();
    prober->ComputeToleranceOff();
    // Smoothing may move a vertex a little past a face of the volume.
    prober->SetTolerance(0.5 * std::min({ spacing[0], spacing[1], spacing[2] }));
    StageProgress stage(this, prober, 0.95, 1.0);
    prober->Update();
    surface = vtkPolyData::SafeDownCast(prober->GetOutput());
    surface->GetPointData()->RemoveArray(prober->GetValidPointMaskArrayName());
    if (this->GetAbortExecute())
    {
      return 1;
    }
  }

  output->ShallowCopy(surface);
  output->GetPointData()->SetActiveNormals("Normals");
  vtkNew<vtkIntArray> collapses;
  collapses->SetName("MinimumEdgeCollapses");
  collapses->InsertNextValue(static_cast<int>(collapsed));
  output->GetFieldData()->AddArray(collapses);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkColonLumenSurface::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "UseSeedPoint: " << (this->UseSeedPoint ? "On" : "Off") << "\n";
  os << indent << "SeedPoint: " << DescribeVector(this->SeedPoint) << "\n";
  os << indent << "Smoothing: " << (this->Smoothing ? "On" : "Off") << "\n";
  os << indent << "SmoothingIterations: " << this->SmoothingIterations << "\n";
  os << indent << "SmoothingPassBand: " << this->SmoothingPassBand << "\n";
  os << indent << "Decimation: " << (this->Decimation ? "On" : "Off") << "\n";
  os << indent << "TargetReduction: " << this->TargetReduction << "\n";
  os << indent << "MinimumEdgeLength: " << this->MinimumEdgeLength << "\n";
}
