#include "vtkColonLumenSurface.h"

#include "CapFlip.h"
#include "ColonSegments.h"
#include "EdgeCollapse.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalPolyDataMesh.h"
#include "TaggedFluid.h"
#include "VoxelComponents.h"

#include "vtkAppendPolyData.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkFlyingEdges3D.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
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
#include "vtkTriangleMeshPointNormals.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindowedSincPolyDataFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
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

/// With tagged fluid: the lumen mask (foldremoval::MarkTaggedFluid) and the values estimated.
struct FluidContext
{
  std::vector<std::uint8_t> Mask;
  foldremoval::TaggedFluidSummary Summary;
};

/**
 * Writes the contouring field over box (inclusive index bounds of the input): the input's
 * values pushed away from the isovalue, with the air of every component but the lumen (and
 * NaN) turned into tissue. With tagged fluid (`fluid` not null) the values above the tissue
 * value are remapped (foldremoval::RemapFluidValue): the connected fluid becomes air-like, any
 * other bright voxel stays tissue, and the level band becomes air.
 */
template <typename T>
void FillLumenField(const T* values, const std::array<int, 3>& dims,
  const foldremoval::VoxelComponents& components, int lumen, const std::array<int, 6>& box,
  const FieldLevels& levels, const FluidContext* fluid, float* field)
{
  const double tissueHU = fluid ? fluid->Summary.TissueHU : 0.0;
  const double fluidHU = fluid ? fluid->Summary.FluidHU : 0.0;
  const float bandValue = std::min(levels.Air, static_cast<float>(2.0 * levels.Iso - tissueHU));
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
          if (!fluid)
          {
            continue;
          }
          const std::uint8_t m = fluid->Mask[static_cast<std::size_t>(in - values) + i];
          if (m == foldremoval::LevelBandVoxel)
          {
            out[i] = bandValue;
          }
          else if (v > tissueHU)
          {
            const double r = foldremoval::RemapFluidValue(v, tissueHU, fluidHU, levels.Iso);
            out[i] = m == foldremoval::LumenFluidVoxel && r < levels.Iso
              ? std::min(static_cast<float>(r), levels.Air)
              : std::max(static_cast<float>(r), levels.Tissue);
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

/// How a step of RequestData ended: go on, stop with an empty output (aborted), or stop after
/// an error (already reported).
enum class StepResult
{
  Done,
  Aborted,
  Failed
};

//------------------------------------------------------------------------------
/**
 * The input as a volume of at least 2 x 2 x 2 voxels, or null after an error that names the
 * fix (a surface or an empty or flat image given).
 */
vtkImageData* CheckVolume(vtkColonLumenSurface* self, vtkDataObject* inputObject)
{
  vtkImageData* input = vtkImageData::SafeDownCast(inputObject);
  if (!input)
  {
    vtkErrorWithObjectMacro(self,
      "The input is a " << (inputObject ? inputObject->GetClassName() : "null object")
                        << ", not a volume (vtkImageData). Apply Colon Lumen "
                           "Surface to a CT volume (the Colon CT Phantom, an image "
                           "or DICOM reader), or resample the data with Resample "
                           "To Image first.");
    return nullptr;
  }
  int dims[3];
  input->GetDimensions(dims);
  if (input->GetNumberOfPoints() == 0 || dims[0] < 2 || dims[1] < 2 || dims[2] < 2)
  {
    int extent[6];
    input->GetExtent(extent);
    vtkErrorWithObjectMacro(self,
      "The input volume is empty or flat (extent "
        << extent[0] << " " << extent[1] << " " << extent[2] << " " << extent[3] << " " << extent[4]
        << " " << extent[5]
        << "): the lumen surface needs at least 2 voxels along each axis. Give a 3-D volume.");
    return nullptr;
  }
  return input;
} // CheckVolume

//------------------------------------------------------------------------------
/**
 * The chosen array, if it is a one-component point array with a value per voxel; otherwise
 * null after an error that names the fix.
 */
vtkDataArray* CheckScalars(
  vtkColonLumenSurface* self, vtkImageData* input, const foldremoval::VolumeScalars& chosen)
{
  vtkDataArray* scalars = chosen.Array;
  const char* name = chosen.Name;
  if (!scalars)
  {
    vtkErrorWithObjectMacro(self,
      "No scalars to contour: the input volume has "
        << (name ? std::string("no point array named '") + name + "'"
                 : std::string("no point scalars"))
        << " (it has " << input->GetPointData()->GetNumberOfArrays()
        << " point arrays). Select the volume's point array of Hounsfield units as Scalars.");
    return nullptr;
  }
  if (chosen.Association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
  {
    vtkErrorWithObjectMacro(self,
      "The selected array '" << (scalars->GetName() ? scalars->GetName() : "")
                             << "' holds cell data; select a point array of "
                                "Hounsfield units, or apply Cell Data to Point "
                                "Data first.");
    return nullptr;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorWithObjectMacro(self,
      "The selected array '"
        << (scalars->GetName() ? scalars->GetName() : "") << "' has "
        << scalars->GetNumberOfComponents()
        << " components; Colon Lumen Surface contours one value per voxel: select a "
           "one-component array of Hounsfield units, or extract one component first "
           "(Calculator).");
    return nullptr;
  }
  if (scalars->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    vtkErrorWithObjectMacro(self,
      "The selected array has " << scalars->GetNumberOfTuples() << " values for "
                                << input->GetNumberOfPoints()
                                << " voxels; give one value per voxel.");
    return nullptr;
  }
  return scalars;
} // CheckScalars

//------------------------------------------------------------------------------
/**
 * The scalars as the steps read them in place: the array itself, or a float copy of an array
 * in another memory layout (converted once).
 */
vtkSmartPointer<vtkDataArray> InStandardLayout(vtkDataArray* scalars)
{
  vtkSmartPointer<vtkDataArray> values = scalars;
  if (!scalars->HasStandardMemoryLayout())
  {
    values = vtkSmartPointer<vtkFloatArray>::New();
    values->DeepCopy(scalars);
  }
  return values;
} // InStandardLayout

//------------------------------------------------------------------------------
/**
 * Step 1 (the steps are those of the class documentation): labels the face-connected
 * components of the air (values below the isovalue) and makes sure the volume holds both air
 * and tissue there. `range` gets the finite range of the values, which sets the contouring
 * field's margin.
 */
StepResult LabelAir(vtkColonLumenSurface* self, vtkDataArray* values,
  const std::array<int, 3>& dims, double isoValue, foldremoval::VoxelComponents& components,
  double range[2])
{
  components.SetNumberOfThreads(vtkSMPTools::GetEstimatedNumberOfThreads());
  const auto progress =
    foldremoval::CoreProgress(self, 0.0, LabelEnd, foldremoval::AbortTest::Flag);
  bool labelled = false;
  try
  {
    switch (values->GetDataType())
    {
      vtkTemplateMacro(
        labelled = components.LabelBelow(
          static_cast<const VTK_TT*>(values->GetVoidPointer(0)), dims, isoValue, progress));
      default:
        vtkErrorWithObjectMacro(self,
          "The selected array's type " << values->GetDataTypeAsString()
                                       << " is not numeric; select an array of "
                                          "Hounsfield units.");
        return StepResult::Failed;
    }
  }
  catch (const std::exception& error)
  {
    vtkErrorWithObjectMacro(self, << error.what());
    return StepResult::Failed;
  }
  if (!labelled)
  {
    return StepResult::Aborted;
  }
  values->GetFiniteRange(range, 0);
  const vtkIdType voxels = values->GetNumberOfTuples();
  if (components.NumberOfVoxelsBelow() == 0)
  {
    vtkErrorWithObjectMacro(self,
      "No air at IsoValue " << isoValue << ": no voxel is below it (the values"
                            << " range from " << range[0] << " to " << range[1]
                            << "). Raise the IsoValue, or select the array in "
                               "Hounsfield units (rescale slope and intercept "
                               "applied).");
    return StepResult::Failed;
  }
  if (components.NumberOfVoxelsBelow() == voxels)
  {
    vtkErrorWithObjectMacro(self,
      "No tissue at IsoValue " << isoValue << ": every voxel is below it (the "
                               << "values range from " << range[0] << " to " << range[1]
                               << "). Lower the IsoValue, or select the array in "
                                  "Hounsfield units.");
    return StepResult::Failed;
  }
  return StepResult::Done;
} // LabelAir

//------------------------------------------------------------------------------
/**
 * Step 2: which component is the lumen, by the rule the centerline shares
 * (foldremoval::SelectLumenComponent): the one holding the voxel nearest to `seedPoint`
 * (world mm; null: no seed), else the largest one away from the volume's edges. -1 after
 * an error (a seed outside the volume or in tissue, no component away from the edges).
 */
int SelectLumen(vtkColonLumenSurface* self, vtkImageData* input, vtkDataArray* scalars,
  const foldremoval::VoxelComponents& components, const std::array<int, 3>& dims,
  const double* seedPoint, double isoValue)
{
  std::optional<foldremoval::LumenSeed> seed;
  if (seedPoint)
  {
    double continuous[3];
    input->TransformPhysicalPointToContinuousIndex(seedPoint, continuous);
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
      vtkErrorWithObjectMacro(self,
        "The SeedPoint " << foldremoval::DescribeVector(seedPoint)
                         << " mm lies outside the volume (bounds x " << bounds[0] << ".."
                         << bounds[1] << ", y " << bounds[2] << ".." << bounds[3] << ", z "
                         << bounds[4] << ".." << bounds[5]
                         << " mm). Move it into the colon's air, or turn "
                            "UseSeedPoint off.");
      return -1;
    }
  }
  std::string whyNot;
  const int lumen = foldremoval::SelectLumenComponent(components, seed, &whyNot);
  if (lumen < 0 && seed)
  {
    const vtkIdType v =
      (static_cast<vtkIdType>(seed->Voxel[2]) * dims[1] + seed->Voxel[1]) * dims[0] +
      seed->Voxel[0];
    vtkErrorWithObjectMacro(self,
      "The SeedPoint " << foldremoval::DescribeVector(seedPoint) << " mm (its nearest voxel holds "
                       << scalars->GetComponent(v, 0) << ", IsoValue " << isoValue
                       << "): " << whyNot);
  }
  else if (lumen < 0)
  {
    vtkErrorWithObjectMacro(self,
      "At IsoValue " << isoValue << ", " << whyNot
                     << " Turn UseSeedPoint on and place the SeedPoint there.");
  }
  return lumen;
} // SelectLumen

//------------------------------------------------------------------------------
/**
 * Steps 2-3: the contouring field, a float image over the lumen's bounding box plus one voxel
 * (clipped to the volume) placed like the input: the values pushed off the isovalue, the air
 * of every other component turned into tissue (FillLumenField).
 */
vtkSmartPointer<vtkImageData> MakeLumenField(vtkImageData* input, vtkDataArray* values,
  const std::array<int, 3>& dims, const foldremoval::VoxelComponents& components, int lumen,
  const FieldLevels& levels, const FluidContext* fluid)
{
  std::array<int, 6> box = components.Extent(lumen);
  for (int a = 0; a < 3; ++a)
  {
    if (fluid && fluid->Summary.FluidVoxels > 0)
    {
      box[2 * a] = std::min(box[2 * a], fluid->Summary.Extent[2 * a]);
      box[2 * a + 1] = std::max(box[2 * a + 1], fluid->Summary.Extent[2 * a + 1]);
    }
    box[2 * a] = std::max(0, box[2 * a] - 1);
    box[2 * a + 1] = std::min(dims[a] - 1, box[2 * a + 1] + 1);
  }
  vtkNew<vtkFloatArray> fieldValues;
  fieldValues->SetName("LumenField");
  fieldValues->SetNumberOfTuples(
    static_cast<vtkIdType>(box[1] - box[0] + 1) * (box[3] - box[2] + 1) * (box[5] - box[4] + 1));
  switch (values->GetDataType())
  {
    vtkTemplateMacro(FillLumenField(static_cast<const VTK_TT*>(values->GetVoidPointer(0)), dims,
      components, lumen, box, levels, fluid, fieldValues->GetPointer(0)));
  }
  int inputExtent[6];
  input->GetExtent(inputExtent);
  auto field = vtkSmartPointer<vtkImageData>::New();
  field->SetOrigin(input->GetOrigin());
  field->SetSpacing(input->GetSpacing());
  field->SetDirectionMatrix(input->GetDirectionMatrix());
  field->SetExtent(box[0] + inputExtent[0], box[1] + inputExtent[0], box[2] + inputExtent[2],
    box[3] + inputExtent[2], box[4] + inputExtent[4], box[5] + inputExtent[4]);
  field->GetPointData()->SetScalars(fieldValues);
  return field;
} // MakeLumenField

//------------------------------------------------------------------------------
/**
 * Step 3: the isosurface of the field (vtkFlyingEdges3D). Its triangles are wound so that
 * their normals point towards lower values (the air) in index space.
 */
vtkSmartPointer<vtkPolyData> Contour(
  vtkColonLumenSurface* self, vtkImageData* field, double isoValue)
{
  vtkNew<vtkFlyingEdges3D> contour;
  contour->SetInputData(field);
  contour->SetValue(0, isoValue);
  contour->ComputeNormalsOff();
  contour->ComputeGradientsOff();
  contour->ComputeScalarsOff();
  contour->InterpolateAttributesOff();
  foldremoval::InnerFilterProgress stage(self, contour, FieldEnd, ContourEnd);
  contour->Update();
  return contour->GetOutput();
} // Contour

//------------------------------------------------------------------------------
/**
 * Step 3: the surface with every triangle's winding reversed, for a volume whose direction
 * matrix mirrors index space (there the winding from Contour points into the tissue).
 */
vtkSmartPointer<vtkPolyData> Reversed(vtkPolyData* surface)
{
  vtkNew<vtkReverseSense> reverse;
  reverse->SetInputData(surface);
  reverse->ReverseCellsOn();
  reverse->ReverseNormalsOff();
  reverse->Update();
  return reverse->GetOutput();
} // Reversed

//------------------------------------------------------------------------------
/**
 * Step 4 (optional): windowed-sinc smoothing, the open ends kept on the volume's faces.
 */
vtkSmartPointer<vtkPolyData> Smooth(
  vtkColonLumenSurface* self, vtkPolyData* surface, int iterations, double passBand)
{
  vtkNew<vtkWindowedSincPolyDataFilter> smoother;
  smoother->SetInputData(surface);
  smoother->SetNumberOfIterations(iterations);
  smoother->SetPassBand(passBand);
  smoother->NormalizeCoordinatesOn();
  smoother->BoundarySmoothingOff(); // the open ends stay on the volume's faces
  smoother->FeatureEdgeSmoothingOff();
  smoother->NonManifoldSmoothingOff();
  foldremoval::InnerFilterProgress stage(self, smoother, ContourEnd, SmoothEnd);
  smoother->Update();
  return smoother->GetOutput();
} // Smooth

//------------------------------------------------------------------------------
/**
 * Step 4 (optional): volume-preserving quadric decimation by `targetReduction`.
 */
vtkSmartPointer<vtkPolyData> Decimate(
  vtkColonLumenSurface* self, vtkPolyData* surface, double targetReduction)
{
  vtkNew<vtkQuadricDecimation> decimator;
  decimator->SetInputData(surface);
  decimator->SetTargetReduction(targetReduction);
  decimator->VolumePreservationOn();
  foldremoval::InnerFilterProgress stage(self, decimator, SmoothEnd, DecimateEnd);
  decimator->Update();
  return decimator->GetOutput();
} // Decimate

//------------------------------------------------------------------------------
/**
 * Step 4: collapses the edges shorter than `minimumLength` times the smallest voxel spacing
 * (foldremoval::CollapseShortEdges): the needle triangles that vertices close to a voxel
 * make. Null after an error; `collapsed` counts the collapsed edges.
 */
vtkSmartPointer<vtkPolyData> CollapseNeedleEdges(vtkColonLumenSurface* self, vtkImageData* input,
  vtkPolyData* surface, double minimumLength, vtkIdType& collapsed)
{
  double spacing[3];
  input->GetSpacing(spacing);
  foldremoval::TriangleMesh mesh;
  foldremoval::CopyTriangles(surface, mesh);
  foldremoval::EdgeCollapseResult result;
  try
  {
    result = foldremoval::CollapseShortEdges(mesh,
      minimumLength *
        std::min({ std::abs(spacing[0]), std::abs(spacing[1]), std::abs(spacing[2]) }));
  }
  catch (const std::invalid_argument& error)
  {
    // Not expected from the isosurface; said plainly if it happens.
    vtkErrorWithObjectMacro(self,
      "The short-edge collapse refused the isosurface ("
        << error.what() << "): set Minimum Edge Length to 0 to skip it.");
    return nullptr;
  }
  collapsed = result.CollapsedEdges;
  auto collapsedSurface = vtkSmartPointer<vtkPolyData>::New();
  foldremoval::SetTriangles(result.Mesh, collapsedSurface);
  return collapsedSurface;
} // CollapseNeedleEdges

//------------------------------------------------------------------------------
/**
 * Step 4: flips the long edge of the triangles with an angle above `maximumAngle` degrees
 * (foldremoval::FlipCapEdges): the isosurface's sliver caps. Null after an error; `flips`
 * counts the flips, `capsLeft` the triangles still above the bound.
 */
vtkSmartPointer<vtkPolyData> FlipCaps(vtkColonLumenSurface* self, vtkPolyData* surface,
  double maximumAngle, vtkIdType& flips, vtkIdType& capsLeft)
{
  foldremoval::TriangleMesh mesh;
  foldremoval::CopyTriangles(surface, mesh);
  foldremoval::CapFlipResult result;
  try
  {
    result = foldremoval::FlipCapEdges(mesh, maximumAngle);
  }
  catch (const std::invalid_argument& error)
  {
    // Not expected from the isosurface; said plainly if it happens.
    vtkErrorWithObjectMacro(self,
      "The cap-edge flip refused the isosurface ("
        << error.what() << "): set Maximum Triangle Angle to 0 to skip it.");
    return nullptr;
  }
  flips = result.FlippedEdges;
  capsLeft = result.CapsLeft;
  auto flipped = vtkSmartPointer<vtkPolyData>::New();
  foldremoval::SetTriangles(result.Mesh, flipped);
  return flipped;
} // FlipCaps

//------------------------------------------------------------------------------
/**
 * Step 5: point normals from the triangles' winding, which points into the lumen.
 */
vtkSmartPointer<vtkPolyData> ComputeNormals(vtkColonLumenSurface* self, vtkPolyData* surface)
{
  vtkNew<vtkTriangleMeshPointNormals> normals;
  normals->SetInputData(surface);
  foldremoval::InnerFilterProgress stage(self, normals, CollapseEnd, NormalsEnd);
  normals->Update();
  return normals->GetOutput();
} // ComputeNormals

//------------------------------------------------------------------------------
/**
 * Step 6a: adds to the surface each integer point array of the input (labels such as
 * FeatureId), taken from the voxel nearest to each vertex: a label is never interpolated.
 */
void AddNearestVoxelLabels(
  vtkImageData* input, const std::vector<vtkDataArray*>& labels, vtkPolyData* surface)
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
} // AddNearestVoxelLabels

//------------------------------------------------------------------------------
/**
 * Step 6b: the floating-point arrays of `valueSource` (on the input's grid) interpolated
 * trilinearly at the vertices (vtkProbeFilter), without its mask of valid points.
 */
vtkSmartPointer<vtkPolyData> ProbeValues(
  vtkColonLumenSurface* self, vtkImageData* input, vtkImageData* valueSource, vtkPolyData* surface)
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
  foldremoval::InnerFilterProgress stage(self, prober, 0.95, 1.0);
  prober->Update();
  vtkSmartPointer<vtkPolyData> probed = vtkPolyData::SafeDownCast(prober->GetOutput());
  probed->GetPointData()->RemoveArray(prober->GetValidPointMaskArrayName());
  return probed;
} // ProbeValues

//------------------------------------------------------------------------------
/**
 * Step 6: every point array of the input that the surface lacks: integer ones from the
 * nearest voxel, floating-point ones interpolated. Null when aborted.
 */
vtkSmartPointer<vtkPolyData> CarryPointArrays(
  vtkColonLumenSurface* self, vtkImageData* input, vtkPolyData* surface)
{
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
    if (!foldremoval::IsFloatingPointType(array->GetDataType()))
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
    AddNearestVoxelLabels(input, labels, surface);
  }
  self->UpdateProgress(0.95);
  if (valueSource->GetPointData()->GetNumberOfArrays() == 0)
  {
    return surface;
  }
  vtkSmartPointer<vtkPolyData> probed = ProbeValues(self, input, valueSource, surface);
  return self->GetAbortExecute() ? nullptr : probed;
} // CarryPointArrays

//------------------------------------------------------------------------------
/**
 * Step 2b (with tagged fluid): the lumen mask, the lumen's air, its connected fluid and the
 * level band between them (foldremoval::MarkTaggedFluid on a float copy of the values). False
 * after an error (a threshold not above the isovalue).
 */
bool FindTaggedFluid(vtkColonLumenSurface* self, vtkDataArray* values,
  const std::array<int, 3>& dims, const foldremoval::VoxelComponents& components, int lumen,
  FluidContext& fluid)
{
  vtkSmartPointer<vtkFloatArray> floats = vtkFloatArray::SafeDownCast(values);
  if (!floats)
  {
    floats = vtkSmartPointer<vtkFloatArray>::New();
    floats->DeepCopy(values);
  }
  fluid.Mask.assign(static_cast<std::size_t>(values->GetNumberOfTuples()), 0);
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (vtkIdType r = components.RowBegin(j, k); r < components.RowEnd(j, k); ++r)
      {
        if (components.ComponentOfRun(r) != lumen)
        {
          continue;
        }
        const foldremoval::VoxelRun& run = components.Run(r);
        std::fill_n(
          fluid.Mask.begin() + (static_cast<vtkIdType>(k) * dims[1] + j) * dims[0] + run.Begin,
          run.End - run.Begin, foldremoval::LumenAirVoxel);
      }
    }
  }
  try
  {
    fluid.Summary = foldremoval::MarkTaggedFluid(floats->GetPointer(0), dims, self->GetIsoValue(),
      self->GetTaggedFluidThreshold(), fluid.Mask);
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorWithObjectMacro(self, "TaggedFluidThreshold: " << error.what());
    return false;
  }
  return true;
} // FindTaggedFluid

//------------------------------------------------------------------------------
/**
 * Step 6c (with tagged fluid): the point array Tagged, 1 where a voxel of the cell holding the
 * vertex is connected fluid (the wall there was under fluid), else 0.
 */
void AddTaggedArray(vtkImageData* input, const FluidContext& fluid, vtkPolyData* surface)
{
  int extent[6];
  input->GetExtent(extent);
  int dims[3];
  input->GetDimensions(dims);
  vtkNew<vtkUnsignedCharArray> tagged;
  tagged->SetName("Tagged");
  tagged->SetNumberOfTuples(surface->GetNumberOfPoints());
  for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
  {
    double x[3], u[3];
    surface->GetPoint(p, x);
    input->TransformPhysicalPointToContinuousIndex(x, u);
    int base[3];
    for (int a = 0; a < 3; ++a)
    {
      base[a] = std::clamp(static_cast<int>(std::floor(u[a])) - extent[2 * a], 0, dims[a] - 2);
    }
    unsigned char value = 0;
    for (int corner = 0; corner < 8 && !value; ++corner)
    {
      const vtkIdType v = (static_cast<vtkIdType>(base[2] + (corner >> 2)) * dims[1] + base[1] +
                            ((corner >> 1) & 1)) *
          dims[0] +
        base[0] + (corner & 1);
      value = fluid.Mask[v] == foldremoval::LumenFluidVoxel ? 1 : 0;
    }
    tagged->SetValue(p, value);
  }
  surface->GetPointData()->AddArray(tagged);
} // AddTaggedArray

//------------------------------------------------------------------------------
/// One lumen component's surface (steps 2b-6) and what the field data report of it.
struct LumenPiece
{
  vtkSmartPointer<vtkPolyData> Surface;
  vtkIdType Collapsed = 0;
  vtkIdType CapFlips = 0;
  vtkIdType CapsLeft = 0;
  vtkIdType IslandVoxels = 0;
  std::unique_ptr<FluidContext> Fluid;
};

/**
 * Steps 2b-6 for the air component `lumen`: the tagged fluid connected to it (with
 * TaggedFluid), the contouring field, the islands filled, the contour, smoothing, decimation,
 * the short edges collapsed, normals, the input's point arrays and Tagged.
 */
StepResult MakeLumenSurface(vtkColonLumenSurface* self, vtkImageData* input, vtkDataArray* values,
  const std::array<int, 3>& dims, const foldremoval::VoxelComponents& components, int lumen,
  const FieldLevels& levels, LumenPiece& piece)
{
  // 2b. With tagged fluid: the fluid connected to the lumen's air and the level band.
  if (self->GetTaggedFluid())
  {
    piece.Fluid = std::make_unique<FluidContext>();
    if (!FindTaggedFluid(self, values, dims, components, lumen, *piece.Fluid))
    {
      return StepResult::Failed;
    }
  }

  // 2-3. The isosurface of the lumen's own wall.
  const double iso = self->GetIsoValue();
  const vtkSmartPointer<vtkImageData> field =
    MakeLumenField(input, values, dims, components, lumen, levels, piece.Fluid.get());
  if (self->GetFillLumenIslands())
  {
    int fieldDims[3];
    field->GetDimensions(fieldDims);
    piece.IslandVoxels = foldremoval::FillLumenIslands(
      vtkFloatArray::SafeDownCast(field->GetPointData()->GetScalars())->GetPointer(0),
      { { fieldDims[0], fieldDims[1], fieldDims[2] } }, iso, levels.Air,
      vtkSMPTools::GetEstimatedNumberOfThreads());
  }
  self->UpdateProgress(FieldEnd);
  if (self->GetAbortExecute())
  {
    return StepResult::Aborted;
  }
  vtkSmartPointer<vtkPolyData> surface = Contour(self, field, iso);
  if (self->GetAbortExecute())
  {
    return StepResult::Aborted;
  }
  if (input->GetDirectionMatrix()->Determinant() < 0.0)
  {
    surface = Reversed(surface);
  }

  // 4. Optional smoothing and decimation; the needle triangles out.
  if (self->GetSmoothing())
  {
    surface = Smooth(self, surface, self->GetSmoothingIterations(), self->GetSmoothingPassBand());
    if (self->GetAbortExecute())
    {
      return StepResult::Aborted;
    }
  }
  if (self->GetDecimation() && self->GetTargetReduction() > 0.0)
  {
    surface = Decimate(self, surface, self->GetTargetReduction());
    if (self->GetAbortExecute())
    {
      return StepResult::Aborted;
    }
  }
  if (self->GetMinimumEdgeLength() > 0.0)
  {
    surface =
      CollapseNeedleEdges(self, input, surface, self->GetMinimumEdgeLength(), piece.Collapsed);
    if (!surface)
    {
      return StepResult::Failed;
    }
  }
  if (self->GetMaximumTriangleAngle() > 0.0)
  {
    surface =
      FlipCaps(self, surface, self->GetMaximumTriangleAngle(), piece.CapFlips, piece.CapsLeft);
    if (!surface)
    {
      return StepResult::Failed;
    }
  }
  self->UpdateProgress(CollapseEnd);
  if (self->GetAbortExecute())
  {
    return StepResult::Aborted;
  }

  // 5-6. Normals into the lumen; the input's point arrays; where the wall was under fluid.
  surface = ComputeNormals(self, surface);
  if (self->GetAbortExecute())
  {
    return StepResult::Aborted;
  }
  surface = CarryPointArrays(self, input, surface);
  if (!surface)
  {
    return StepResult::Aborted;
  }
  if (piece.Fluid)
  {
    AddTaggedArray(input, *piece.Fluid, surface);
  }
  piece.Surface = surface;
  return StepResult::Done;
} // MakeLumenSurface

//------------------------------------------------------------------------------
/**
 * Segments = All, step 2: every air component judged by the colon segment rules
 * (foldremoval::ClassifyColonSegments, in index space with the volume's spacing; up is world
 * z). Null after an error when no component is a colon segment, listing each component with
 * the rule that excluded it and the fixes.
 */
std::unique_ptr<foldremoval::ColonSegmentClassification> ClassifySegments(
  vtkColonLumenSurface* self, vtkImageData* input, const foldremoval::VoxelComponents& components)
{
  foldremoval::ColonSegmentRules rules;
  rules.MinimumVolume = self->GetMinimumSegmentVolume();
  rules.MinimumLength = self->GetMinimumSegmentLength();
  rules.MinimumRadius = self->GetMinimumSegmentRadius();
  rules.MaximumRadius = self->GetMaximumSegmentRadius();
  vtkMatrix3x3* direction = input->GetDirectionMatrix();
  // world z = row 2 of the direction matrix . (index * spacing)
  rules.Up = { { direction->GetElement(2, 0), direction->GetElement(2, 1),
    direction->GetElement(2, 2) } };
  double spacing[3];
  input->GetSpacing(spacing);
  auto result = std::make_unique<foldremoval::ColonSegmentClassification>();
  try
  {
    *result = foldremoval::ClassifyColonSegments(
      components, { { spacing[0], spacing[1], spacing[2] } }, { { 0.0, 0.0, 0.0 } }, rules);
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorWithObjectMacro(self, << error.what());
    return nullptr;
  }
  if (result->Segments.empty())
  {
    vtkErrorWithObjectMacro(self,
      "At IsoValue " << self->GetIsoValue() << ", "
                     << foldremoval::NoColonSegmentMessage(*result, rules));
    return nullptr;
  }
  return result;
} // ClassifySegments

//------------------------------------------------------------------------------
/**
 * The pieces appended into the output (one piece: itself), Normals active, and the field
 * data: MinimumEdgeCollapses, CapEdgeFlips and CapTrianglesLeft (with Maximum Triangle
 * Angle), LumenIslandVoxels, the tagged fluid's (summed over the pieces;
 * TaggedFluidEstimatedHU a tuple per piece) and, with a classification, the segments'.
 */
void WriteOutput(vtkColonLumenSurface* self, const std::vector<LumenPiece>& pieces,
  const foldremoval::ColonSegmentClassification* classification, vtkPolyData* output)
{
  if (pieces.size() == 1)
  {
    output->ShallowCopy(pieces[0].Surface);
  }
  else
  {
    vtkNew<vtkAppendPolyData> append;
    for (const LumenPiece& piece : pieces)
    {
      append->AddInputData(piece.Surface);
    }
    append->Update();
    output->ShallowCopy(append->GetOutput());
  }
  output->GetPointData()->SetActiveNormals("Normals");
  vtkIdType collapsed = 0, flips = 0, capsLeft = 0, islands = 0, fluidVoxels = 0, bandVoxels = 0;
  for (const LumenPiece& piece : pieces)
  {
    collapsed += piece.Collapsed;
    flips += piece.CapFlips;
    capsLeft += piece.CapsLeft;
    islands += piece.IslandVoxels;
    if (piece.Fluid)
    {
      fluidVoxels += piece.Fluid->Summary.FluidVoxels;
      bandVoxels += piece.Fluid->Summary.BandVoxels;
    }
  }
  vtkFieldData* fd = output->GetFieldData();
  foldremoval::AddFieldInteger(fd, "MinimumEdgeCollapses", static_cast<int>(collapsed));
  if (self->GetMaximumTriangleAngle() > 0.0)
  {
    foldremoval::AddFieldInteger(fd, "CapEdgeFlips", static_cast<int>(flips));
    foldremoval::AddFieldInteger(fd, "CapTrianglesLeft", static_cast<int>(capsLeft));
  }
  if (self->GetFillLumenIslands())
  {
    foldremoval::AddFieldInteger(fd, "LumenIslandVoxels", static_cast<int>(islands));
  }
  if (pieces[0].Fluid)
  {
    foldremoval::AddFieldInteger(fd, "TaggedFluidVoxels", static_cast<int>(fluidVoxels));
    foldremoval::AddFieldInteger(fd, "LevelBandVoxels", static_cast<int>(bandVoxels));
    vtkNew<vtkDoubleArray> estimates;
    estimates->SetName("TaggedFluidEstimatedHU");
    estimates->SetNumberOfComponents(2);
    estimates->SetComponentName(0, "Tissue");
    estimates->SetComponentName(1, "Fluid");
    for (const LumenPiece& piece : pieces)
    {
      estimates->InsertNextTuple2(piece.Fluid->Summary.TissueHU, piece.Fluid->Summary.FluidHU);
    }
    fd->AddArray(estimates);
  }
  if (classification)
  {
    vtkNew<vtkDoubleArray> volume, length;
    volume->SetName("SegmentVolume");
    length->SetName("SegmentAxisLength");
    for (const foldremoval::ColonSegment& segment : classification->Segments)
    {
      volume->InsertNextValue(classification->Components[segment.Component].Volume);
      length->InsertNextValue(classification->Components[segment.Component].Length);
    }
    fd->AddArray(volume);
    fd->AddArray(length);
    foldremoval::AddFieldString(
      fd, "AirComponents", foldremoval::DescribeAirComponents(*classification));
  }
} // WriteOutput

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
  // The components are global: piece 0 makes the whole surface from the whole volume.
  foldremoval::RequestWholeVolumeOnFirstPiece(inputVector, outputVector);
  return 1;
}

//------------------------------------------------------------------------------
int vtkColonLumenSurface::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (foldremoval::RequestedPiece(outputVector->GetInformationObject(0)) > 0)
  {
    return 1; // the first process makes the whole surface
  }
  const double angle = this->MaximumTriangleAngle;
  if (!std::isfinite(angle) || !(angle == 0.0 || (angle > 90.0 && angle < 180.0)))
  {
    vtkErrorMacro("Maximum Triangle Angle is " << angle
                                               << " degrees: set it above 90 and below 180 degrees "
                                                  "(e.g. 160), or to 0 (the default) to keep "
                                                  "the sliver caps.");
    return 0;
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
  if (!scalars)
  {
    return 0;
  }
  const vtkSmartPointer<vtkDataArray> values = InStandardLayout(scalars);
  int dimensions[3];
  input->GetDimensions(dimensions);
  const std::array<int, 3> dims{ { dimensions[0], dimensions[1], dimensions[2] } };

  // 1-2. The air components, and which of them is the lumen.
  foldremoval::VoxelComponents components;
  double range[2];
  const StepResult labelled = LabelAir(this, values, dims, this->IsoValue, components, range);
  if (labelled != StepResult::Done)
  {
    return labelled == StepResult::Aborted ? 1 : 0;
  }
  // 2. The lumen: one component, or every colon segment in colon order.
  std::vector<int> lumens;
  std::unique_ptr<foldremoval::ColonSegmentClassification> classification;
  if (this->Segments == SEGMENTS_ALL)
  {
    classification = ClassifySegments(this, input, components);
    if (!classification)
    {
      return 0;
    }
    for (const foldremoval::ColonSegment& segment : classification->Segments)
    {
      lumens.push_back(segment.Component);
    }
  }
  else
  {
    const int lumen = SelectLumen(this, input, scalars, components, dims,
      this->UseSeedPoint ? this->SeedPoint : nullptr, this->IsoValue);
    if (lumen < 0)
    {
      return 0;
    }
    lumens.push_back(lumen);
  }
  if (this->GetAbortExecute())
  {
    return 1;
  }

  // 2b-6 for each of them.
  const FieldLevels levels = MakeFieldLevels(this->IsoValue, range[1] - range[0]);
  std::vector<LumenPiece> pieces(lumens.size());
  for (std::size_t p = 0; p < lumens.size(); ++p)
  {
    const StepResult made =
      MakeLumenSurface(this, input, values, dims, components, lumens[p], levels, pieces[p]);
    if (made != StepResult::Done)
    {
      return made == StepResult::Aborted ? 1 : 0;
    }
    if (classification)
    {
      foldremoval::AddSegmentId(static_cast<int>(p), pieces[p].Surface);
    }
  }
  WriteOutput(this, pieces, classification.get(), output);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkColonLumenSurface::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "UseSeedPoint: " << (this->UseSeedPoint ? "On" : "Off") << "\n";
  os << indent << "SeedPoint: " << foldremoval::DescribeVector(this->SeedPoint) << "\n";
  os << indent << "Smoothing: " << (this->Smoothing ? "On" : "Off") << "\n";
  os << indent << "SmoothingIterations: " << this->SmoothingIterations << "\n";
  os << indent << "SmoothingPassBand: " << this->SmoothingPassBand << "\n";
  os << indent << "Decimation: " << (this->Decimation ? "On" : "Off") << "\n";
  os << indent << "TargetReduction: " << this->TargetReduction << "\n";
  os << indent << "MinimumEdgeLength: " << this->MinimumEdgeLength << "\n";
  os << indent << "MaximumTriangleAngle: " << this->MaximumTriangleAngle << "\n";
  os << indent << "TaggedFluid: " << (this->TaggedFluid ? "On" : "Off") << "\n";
  os << indent << "TaggedFluidThreshold: " << this->TaggedFluidThreshold << "\n";
  os << indent << "FillLumenIslands: " << (this->FillLumenIslands ? "On" : "Off") << "\n";
  os << indent << "Segments: " << (this->Segments == SEGMENTS_ALL ? "All" : "Largest") << "\n";
  os << indent << "MinimumSegmentVolume: " << this->MinimumSegmentVolume << "\n";
  os << indent << "MinimumSegmentLength: " << this->MinimumSegmentLength << "\n";
  os << indent << "MinimumSegmentRadius: " << this->MinimumSegmentRadius << "\n";
  os << indent << "MaximumSegmentRadius: " << this->MaximumSegmentRadius << "\n";
}
