#include "vtkFoldPhantomSource.h"

#include "FoldPhantom.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"

#include "vtkDoubleArray.h"
#include "vtkExtractPolyDataPiece.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTable.h"

#include <algorithm>
#include <stdexcept>

vtkStandardNewMacro(vtkFoldPhantomSource);

namespace
{
constexpr int FoldValues = 5;
constexpr int PolypValues = 3;

foldremoval::FoldPhantomSpec CustomSpec(
  const std::vector<double>& folds, const std::vector<double>& polyps)
{
  foldremoval::FoldPhantomSpec spec{};
  for (std::size_t k = 0; k + FoldValues <= folds.size(); k += FoldValues)
  {
    spec.Folds.push_back(
      foldremoval::FoldSpec{ folds[k], folds[k + 1], folds[k + 2], folds[k + 3], folds[k + 4] });
  }
  for (std::size_t k = 0; k + PolypValues <= polyps.size(); k += PolypValues)
  {
    spec.Polyps.push_back(foldremoval::PolypSpec{ polyps[k], polyps[k + 1], polyps[k + 2] });
  }
  return spec;
}

vtkSmartPointer<vtkPolyData> ToPolyData(const foldremoval::FoldPhantom& phantom)
{
  const vtkIdType np = phantom.Mesh.NumberOfPoints();
  auto output = vtkSmartPointer<vtkPolyData>::New();
  foldremoval::SetTriangles(phantom.Mesh, output);

  vtkNew<vtkDoubleArray> normals;
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(np);
  vtkNew<vtkIntArray> featureId;
  featureId->SetName("FeatureId");
  featureId->SetNumberOfTuples(np);
  vtkNew<vtkIntArray> featureType;
  featureType->SetName("FeatureType");
  featureType->SetNumberOfTuples(np);
  for (vtkIdType v = 0; v < np; ++v)
  {
    normals->SetTuple3(v, phantom.Normals(v, 0), phantom.Normals(v, 1), phantom.Normals(v, 2));
    featureId->SetValue(v, phantom.FeatureId[v]);
    featureType->SetValue(v, phantom.FeatureType[v]);
  }

  output->GetPointData()->AddArray(featureId);
  output->GetPointData()->AddArray(featureType);
  output->GetPointData()->SetNormals(normals);
  return output;
}

/**
 * Piece `piece` of `pieces` of the sheet: a contiguous range of its triangles
 * (vtkExtractPolyDataPiece, no ghost cells) with the sheet's double coordinates and the global
 * point ids (ParaView's convention for points that pieces share), by which a filter that
 * gathers the pieces rebuilds the serial mesh, point order included.
 */
void ExtractPiece(
  const foldremoval::FoldPhantom& phantom, int piece, int pieces, vtkPolyData* output)
{
  vtkSmartPointer<vtkPolyData> whole = ToPolyData(phantom);
  vtkNew<vtkIdTypeArray> globalIds;
  globalIds->SetName("GlobalPointIds");
  globalIds->SetNumberOfTuples(whole->GetNumberOfPoints());
  for (vtkIdType v = 0; v < whole->GetNumberOfPoints(); ++v)
  {
    globalIds->SetValue(v, v);
  }
  whole->GetPointData()->AddArray(globalIds); // an attribute only after the extraction,
  vtkNew<vtkExtractPolyDataPiece> extract;    // which would not copy global ids
  extract->SetInputData(whole);
  extract->CreateGhostCellsOff();
  extract->UpdatePiece(piece, pieces, 0);
  output->ShallowCopy(extract->GetOutput());
  vtkDataArray* pieceIds = output->GetPointData()->GetArray("GlobalPointIds");
  output->GetPointData()->SetGlobalIds(pieceIds);
  // vtkExtractPolyDataPiece makes float points: put the sheet's double coordinates back.
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(output->GetNumberOfPoints());
  for (vtkIdType v = 0; v < output->GetNumberOfPoints(); ++v)
  {
    points->SetPoint(v, whole->GetPoint(static_cast<vtkIdType>(pieceIds->GetComponent(v, 0))));
  }
  output->SetPoints(points);
} // ExtractPiece

void FillFeatureTable(const std::vector<foldremoval::FeatureRecord>& features, vtkTable* table)
{
  const auto column = [&](vtkDataArray* array, const char* name)
  {
    array->SetName(name);
    array->SetNumberOfTuples(static_cast<vtkIdType>(features.size()));
    table->AddColumn(array);
    return array;
  };
  vtkNew<vtkIntArray> id, type;
  vtkNew<vtkDoubleArray> x, y, width, extent, height, radius, curvature;
  column(id, "FeatureId");
  column(type, "FeatureType");
  column(x, "X_mm");
  column(y, "Y_mm");
  column(width, "Width_mm");
  column(extent, "Extent");
  column(height, "Height_mm");
  column(radius, "Radius_mm");
  column(curvature, "CrestCurvature_per_mm");
  for (std::size_t k = 0; k < features.size(); ++k)
  {
    const auto& f = features[k];
    const vtkIdType row = static_cast<vtkIdType>(k);
    id->SetValue(row, f.Id);
    type->SetValue(row, f.Type);
    x->SetValue(row, f.X);
    y->SetValue(row, f.Y);
    width->SetValue(row, f.Width);
    extent->SetValue(row, f.Extent);
    height->SetValue(row, f.Height);
    radius->SetValue(row, f.Radius);
    curvature->SetValue(row, f.CrestCurvature);
  }
}
} // namespace

vtkFoldPhantomSource::vtkFoldPhantomSource()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(2);
  // The Custom defaults reproduce Fig. 2a, so switching to Custom starts from a sensible layout.
  const foldremoval::FoldPhantomSpec defaults = foldremoval::PaperFig2aSpec();
  for (const auto& f : defaults.Folds)
  {
    this->AddFold(f.Position, f.Width, f.Height, f.Extent, f.CenterY);
  }
  for (const auto& p : defaults.Polyps)
  {
    this->AddPolyp(p.CenterX, p.CenterY, p.Radius);
  }
}

void vtkFoldPhantomSource::SetNumberOfFolds(int count)
{
  const std::size_t size = static_cast<std::size_t>(std::max(count, 0)) * FoldValues;
  if (size != this->Folds.size())
  {
    this->Folds.resize(size, 0.0);
    this->Modified();
  }
}

int vtkFoldPhantomSource::GetNumberOfFolds() const
{
  return static_cast<int>(this->Folds.size() / FoldValues);
}

void vtkFoldPhantomSource::SetFold(
  int index, double position, double width, double height, double extent, double centerY)
{
  if (index < 0)
  {
    vtkErrorMacro("SetFold: negative fold index " << index << "; folds count from 0.");
    return;
  }
  if (index >= this->GetNumberOfFolds())
  {
    this->SetNumberOfFolds(index + 1);
  }
  const double values[FoldValues] = { position, width, height, extent, centerY };
  double* fold = this->Folds.data() + static_cast<std::size_t>(index) * FoldValues;
  if (!std::equal(values, values + FoldValues, fold))
  {
    std::copy(values, values + FoldValues, fold);
    this->Modified();
  }
}

void vtkFoldPhantomSource::AddFold(
  double position, double width, double height, double extent, double centerY)
{
  this->SetFold(this->GetNumberOfFolds(), position, width, height, extent, centerY);
}

void vtkFoldPhantomSource::RemoveAllFolds()
{
  this->SetNumberOfFolds(0);
}

void vtkFoldPhantomSource::SetNumberOfPolyps(int count)
{
  const std::size_t size = static_cast<std::size_t>(std::max(count, 0)) * PolypValues;
  if (size != this->Polyps.size())
  {
    this->Polyps.resize(size, 0.0);
    this->Modified();
  }
}

int vtkFoldPhantomSource::GetNumberOfPolyps() const
{
  return static_cast<int>(this->Polyps.size() / PolypValues);
}

void vtkFoldPhantomSource::SetPolyp(int index, double centerX, double centerY, double radius)
{
  if (index < 0)
  {
    vtkErrorMacro("SetPolyp: negative polyp index " << index << "; polyps count from 0.");
    return;
  }
  if (index >= this->GetNumberOfPolyps())
  {
    this->SetNumberOfPolyps(index + 1);
  }
  const double values[PolypValues] = { centerX, centerY, radius };
  double* polyp = this->Polyps.data() + static_cast<std::size_t>(index) * PolypValues;
  if (!std::equal(values, values + PolypValues, polyp))
  {
    std::copy(values, values + PolypValues, polyp);
    this->Modified();
  }
}

void vtkFoldPhantomSource::AddPolyp(double centerX, double centerY, double radius)
{
  this->SetPolyp(this->GetNumberOfPolyps(), centerX, centerY, radius);
}

void vtkFoldPhantomSource::RemoveAllPolyps()
{
  this->SetNumberOfPolyps(0);
}

int vtkFoldPhantomSource::FillOutputPortInformation(int port, vtkInformation* info)
{
  if (port == 1)
  {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkTable");
    return 1;
  }
  return this->Superclass::FillOutputPortInformation(port, info);
}

int vtkFoldPhantomSource::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  // Both outputs take piece requests: the sheet is split, the table goes to piece 0.
  outputVector->GetInformationObject(0)->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  outputVector->GetInformationObject(1)->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  return 1;
}

int vtkFoldPhantomSource::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkTable* table = vtkTable::GetData(outputVector, 1);
  output->Initialize();
  table->Initialize();

  foldremoval::FoldPhantomSpec spec;
  switch (this->Preset)
  {
    case PAPER_FIG_2A:
      spec = foldremoval::PaperFig2aSpec();
      break;
    case PAPER_FIG_2D:
      spec = foldremoval::PaperFig2dSpec();
      break;
    case PARTIAL_FOLD:
      spec = foldremoval::PartialFoldSpec();
      break;
    default:
      spec = CustomSpec(this->Folds, this->Polyps);
      break;
  }
  spec.LengthX = this->SheetLength;
  spec.WidthY = this->SheetWidth;
  spec.Spacing = this->MeshSpacing;

  this->UpdateProgress(0.0);
  foldremoval::FoldPhantom phantom;
  try
  {
    phantom = foldremoval::GenerateFoldPhantom(
      spec, foldremoval::CoreProgress(this, 0.0, 0.8, foldremoval::AbortTest::CheckAbort));
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorMacro(<< error.what());
    return 0;
  }
  this->UpdateProgress(0.8);
  if (this->CheckAbort())
  {
    return 1;
  }

  // A piece of a parallel run: a contiguous range of the triangles (the whole sheet is cheap
  // to make on every process); the table only with piece 0 on the first process (ParaView may
  // ask every process of a parallel run for a table's piece 0).
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int pieces = foldremoval::RequestedNumberOfPieces(outInfo);
  if (pieces > 1)
  {
    ExtractPiece(phantom, foldremoval::RequestedPiece(outInfo), pieces, output);
  }
  else
  {
    output->ShallowCopy(ToPolyData(phantom));
  }
  if (foldremoval::IsFirstProcess() &&
    foldremoval::RequestedPiece(outputVector->GetInformationObject(1)) == 0)
  {
    FillFeatureTable(phantom.Features, table);
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkFoldPhantomSource::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Preset: " << this->Preset << "\n";
  os << indent << "SheetLength: " << this->SheetLength << "\n";
  os << indent << "SheetWidth: " << this->SheetWidth << "\n";
  os << indent << "MeshSpacing: " << this->MeshSpacing << "\n";
  os << indent << "Folds (x0 w h extent centerY):";
  for (int k = 0; k < this->GetNumberOfFolds(); ++k)
  {
    const double* f = this->Folds.data() + static_cast<std::size_t>(k) * FoldValues;
    os << " [" << f[0] << " " << f[1] << " " << f[2] << " " << f[3] << " " << f[4] << "]";
  }
  os << "\n" << indent << "Polyps (cx cy r):";
  for (int k = 0; k < this->GetNumberOfPolyps(); ++k)
  {
    const double* p = this->Polyps.data() + static_cast<std::size_t>(k) * PolypValues;
    os << " [" << p[0] << " " << p[1] << " " << p[2] << "]";
  }
  os << "\n";
}
