#include "vtkSheetDistortion.h"

#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"
#include "SheetDistortion.h"
#include "TriangleMesh.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"

#include <sstream>
#include <stdexcept>
#include <string>

vtkStandardNewMacro(vtkSheetDistortion);

namespace
{

/// The sheet's triangles and its points' original coordinates; false with the problem and
/// its fix when the sheet cannot be measured.
bool ReadSheet(vtkPolyData* input, foldremoval::TriangleMesh& sheet,
  foldremoval::PointMatrix& original, std::string& problem)
{
  const foldremoval::SurfaceWording wording{ "Sheet Distortion", "The input sheet",
    "The input sheet", "the sheet of Colon Flatten or Quasistatic Stretch" };
  foldremoval::PolyDataCopyReport copied;
  if (!foldremoval::ToTriangleMesh(input, wording, sheet, copied, problem))
  {
    return false;
  }
  std::ostringstream msg;
  if (copied.NonTriangles > 0)
  {
    msg << "The input sheet has " << copied.NonTriangles
        << " polygons that are not triangles (polygon " << copied.FirstNonTriangle << " has "
        << copied.FirstNonTriangleSize
        << " points); Sheet Distortion maps triangles: apply Triangulate first.";
    problem = msg.str();
    return false;
  }
  vtkDataArray* coordinates = input->GetPointData()->GetArray("OriginalCoordinates");
  if (!coordinates)
  {
    msg << "The input sheet has no point array OriginalCoordinates (the 3-D position of each "
           "sheet point); connect the output of Colon Flatten, or of a Quasistatic Stretch of it.";
    problem = msg.str();
    return false;
  }
  if (!foldremoval::ReadVectorArray(input->GetPointData(), "OriginalCoordinates", original))
  {
    msg << "The point array OriginalCoordinates has " << coordinates->GetNumberOfComponents()
        << " components, not 3; it must hold each sheet point's 3-D position (x, y, z) in mm, "
           "as Colon Flatten writes it.";
    problem = msg.str();
    return false;
  }
  return true;
}

/// The per-triangle values as cell data of `output`, whose cells may start with vertex and
/// line cells before the polygons (vtkPolyData's cell order): those get the neutral value 1
/// (DegenerateTriangle 0).
void AddCellArrays(
  vtkPolyData* output, const foldremoval::SheetDistortionResult& result, vtkIdType firstPolygon)
{
  const vtkIdType cells = output->GetNumberOfCells();
  const Eigen::Index nt = result.AreaRatio.size();
  auto spread = [&](const Eigen::VectorXd& values)
  {
    Eigen::VectorXd all = Eigen::VectorXd::Ones(cells);
    all.segment(firstPolygon, nt) = values;
    return all;
  };
  output->GetCellData()->AddArray(
    foldremoval::NewDoubleArray("AreaRatio", spread(result.AreaRatio)));
  output->GetCellData()->AddArray(
    foldremoval::NewDoubleArray("AngleDistortion", spread(result.AngleDistortion)));
  output->GetCellData()->AddArray(
    foldremoval::NewDoubleArray("ConformalEnergy", spread(result.ConformalEnergy)));
  vtkNew<vtkUnsignedCharArray> degenerate;
  degenerate->SetName("DegenerateTriangle");
  degenerate->SetNumberOfTuples(cells);
  degenerate->FillValue(0);
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    degenerate->SetValue(firstPolygon + t, result.Degenerate[static_cast<std::size_t>(t)]);
  }
  output->GetCellData()->AddArray(degenerate);
}

void AddSummary(vtkFieldData* fd, const char* measure, const foldremoval::DistortionSummary& s)
{
  const std::string m(measure);
  foldremoval::AddFieldDouble(fd, (m + "Minimum").c_str(), s.Minimum);
  foldremoval::AddFieldDouble(fd, (m + "Percentile5").c_str(), s.Percentile5);
  foldremoval::AddFieldDouble(fd, (m + "Median").c_str(), s.Median);
  foldremoval::AddFieldDouble(fd, (m + "Percentile95").c_str(), s.Percentile95);
  foldremoval::AddFieldDouble(fd, (m + "Maximum").c_str(), s.Maximum);
  foldremoval::AddFieldDouble(fd, (m + "Mean").c_str(), s.Mean);
}

} // namespace

//------------------------------------------------------------------------------
int vtkSheetDistortion::RequestData(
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
  if (!input)
  {
    vtkErrorMacro("No input sheet; connect the output of Colon Flatten or Quasistatic Stretch.");
    return 0;
  }
  if (!(this->LowerAreaRatio > 0.0 && this->LowerAreaRatio <= 1.0 && this->UpperAreaRatio >= 1.0 &&
        this->UpperAngleDistortion >= 1.0))
  {
    vtkErrorMacro("Lower Area Ratio is " << this->LowerAreaRatio << ", Upper Area Ratio "
                                         << this->UpperAreaRatio << " and Upper Angle Distortion "
                                         << this->UpperAngleDistortion
                                         << "; give 0 < lower <= 1 <= upper and an upper angle "
                                            "distortion of at least 1 (defaults 0.8, 1.25, 1.25).");
    return 0;
  }
  foldremoval::TriangleMesh sheet;
  foldremoval::PointMatrix original;
  std::string problem;
  if (!ReadSheet(input, sheet, original, problem))
  {
    vtkErrorMacro(<< problem);
    return 0;
  }
  this->UpdateProgress(0.2);
  foldremoval::SheetDistortionOptions options;
  options.LowerAreaRatio = this->LowerAreaRatio;
  options.UpperAreaRatio = this->UpperAreaRatio;
  options.UpperAngleDistortion = this->UpperAngleDistortion;
  foldremoval::SheetDistortionResult result;
  try
  {
    result = foldremoval::ComputeSheetDistortion(original, sheet.Points, sheet.Triangles, options);
  }
  catch (const std::invalid_argument& error)
  {
    vtkErrorMacro(<< error.what());
    return 0;
  }
  if (this->CheckAbort())
  {
    return 1;
  }
  this->UpdateProgress(0.8);

  output->ShallowCopy(input);
  // A field data object of its own, so the summary is not added to the input's.
  vtkNew<vtkFieldData> fieldData;
  fieldData->ShallowCopy(input->GetFieldData());
  output->SetFieldData(fieldData);
  const vtkIdType firstPolygon = input->GetNumberOfVerts() + input->GetNumberOfLines();
  AddCellArrays(output, result, firstPolygon);
  output->GetPointData()->AddArray(foldremoval::NewDoubleArray("AreaRatio", result.PointAreaRatio));
  output->GetPointData()->AddArray(
    foldremoval::NewDoubleArray("AngleDistortion", result.PointAngleDistortion));
  vtkFieldData* fd = output->GetFieldData();
  AddSummary(fd, "AreaRatio", result.AreaRatioSummary);
  AddSummary(fd, "AngleDistortion", result.AngleDistortionSummary);
  foldremoval::AddFieldDouble(fd, "AreaRatioOutsideFraction", result.AreaOutsideFraction);
  foldremoval::AddFieldDouble(fd, "AngleDistortionAboveFraction", result.AngleAboveFraction);
  foldremoval::AddFieldDouble(fd, "DistortionLowerAreaRatio", this->LowerAreaRatio);
  foldremoval::AddFieldDouble(fd, "DistortionUpperAreaRatio", this->UpperAreaRatio);
  foldremoval::AddFieldDouble(fd, "DistortionUpperAngleDistortion", this->UpperAngleDistortion);
  foldremoval::AddFieldDouble(fd, "DistortionSurfaceArea", result.SurfaceArea);
  foldremoval::AddFieldDouble(fd, "DistortionSheetArea", result.SheetArea);
  foldremoval::AddFieldInteger(fd, "DistortionDegenerateTriangles", result.DegenerateTriangles);
  foldremoval::AddFieldInteger(fd, "DistortionCollapsedTriangles", result.CollapsedTriangles);
  if (result.DegenerateTriangles > 0)
  {
    vtkWarningMacro(<< result.DegenerateTriangles << " of " << sheet.NumberOfTriangles()
                    << " triangles have no area in their original coordinates; they are left "
                       "out of the summary and show their corners' averages "
                       "(DegenerateTriangle = 1).");
  }
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSheetDistortion::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LowerAreaRatio: " << this->LowerAreaRatio << "\n";
  os << indent << "UpperAreaRatio: " << this->UpperAreaRatio << "\n";
  os << indent << "UpperAngleDistortion: " << this->UpperAngleDistortion << "\n";
}
