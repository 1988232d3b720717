/**
 * The plugin's VTK filters in plain VTK pipelines, without ParaView or Python: every filter on
 * good input (Fold Phantom > Quasistatic Stretch > Fold Metrics; Colon CT Phantom > Colon
 * Centerline and Colon Lumen Surface > Colon Flatten) and the error path of the surface
 * filters. What it is for: in the sanitizer build (FOLDREMOVAL_SANITIZE, Scripts/run-sanitizers.sh)
 * this executable runs with LeakSanitizer on, which the ParaView executables cannot (ParaView,
 * Python and Qt keep memory until exit), so a vtkObject or buffer a filter forgets to free on
 * its good or its error path fails it. Debian's VTK is built without VTK_DEBUG_LEAKS, so
 * vtkDebugLeaks cannot do this. The asserted numbers make sure each pipeline really ran.
 */
#include "vtkColonCTPhantomSource.h"
#include "vtkColonCenterline.h"
#include "vtkColonFlatten.h"
#include "vtkColonLumenSurface.h"
#include "vtkFoldMetrics.h"
#include "vtkFoldPhantomSource.h"
#include "vtkQuasistaticStretch.h"

#include "vtkCellArray.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTable.h"
#include "vtkTrivialProducer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace
{

/// Collects the ErrorEvent texts of the algorithm it observes (vtkErrorMacro sends them there
/// instead of the output window when someone listens).
class ErrorRecorder : public vtkCommand
{
public:
  static ErrorRecorder* New() { return new ErrorRecorder; }
  void Execute(vtkObject*, unsigned long event, void* callData) override
  {
    if (event == vtkCommand::ErrorEvent && callData)
    {
      this->Text += static_cast<const char*>(callData);
    }
  }
  std::string Text;
};

/// Updates the algorithm, expects an error mentioning fragment and an empty output.
void ExpectError(vtkAlgorithm* algorithm, const std::string& fragment)
{
  vtkNew<ErrorRecorder> errors;
  algorithm->AddObserver(vtkCommand::ErrorEvent, errors);
  algorithm->Update();
  algorithm->RemoveObserver(errors);
  EXPECT_NE(errors->Text.find(fragment), std::string::npos)
    << "expected '" << fragment << "', got: " << errors->Text;
  vtkPolyData* output = vtkPolyData::SafeDownCast(algorithm->GetOutputDataObject(0));
  ASSERT_NE(output, nullptr);
  EXPECT_EQ(output->GetNumberOfPoints(), 0) << fragment;
  EXPECT_EQ(output->GetNumberOfCells(), 0) << fragment;
}

/// A flat nx x ny grid of unit squares split into triangles; extra cells may be appended.
vtkSmartPointer<vtkPolyData> Grid(int nx, int ny)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      points->InsertNextPoint(i, j, 0.0);
    }
  }
  vtkNew<vtkCellArray> triangles;
  for (int j = 0; j + 1 < ny; ++j)
  {
    for (int i = 0; i + 1 < nx; ++i)
    {
      const vtkIdType a = j * nx + i;
      const vtkIdType t1[3] = { a, a + 1, a + nx + 1 }, t2[3] = { a, a + nx + 1, a + nx };
      triangles->InsertNextCell(3, t1);
      triangles->InsertNextCell(3, t2);
    }
  }
  auto grid = vtkSmartPointer<vtkPolyData>::New();
  grid->SetPoints(points);
  grid->SetPolys(triangles);
  return grid;
}

double Value(vtkTable* table, const char* column, vtkIdType row)
{
  vtkDataArray* array = vtkDataArray::SafeDownCast(table->GetColumnByName(column));
  return array ? array->GetTuple1(row) : std::numeric_limits<double>::quiet_NaN();
}

} // namespace

TEST(FilterPipelines, FoldPhantomStretchAndMetrics)
{
  vtkNew<vtkFoldPhantomSource> phantom; // Paper Fig. 2a on a coarse mesh (fast)
  phantom->SetMeshSpacing(1.0);
  vtkNew<vtkQuasistaticStretch> stretch;
  stretch->SetInputConnection(phantom->GetOutputPort(0));
  vtkNew<vtkFoldMetrics> metrics;
  metrics->SetInputConnection(stretch->GetOutputPort(0));
  metrics->SetReferenceConnection(phantom->GetOutputPort(0));
  metrics->SetCurvatureRadius(2.5);
  metrics->Update();

  vtkPolyData* rest = vtkPolyData::SafeDownCast(phantom->GetOutputDataObject(0));
  vtkPolyData* stretched = vtkPolyData::SafeDownCast(stretch->GetOutputDataObject(0));
  ASSERT_GT(rest->GetNumberOfPoints(), 2000);
  EXPECT_EQ(stretched->GetNumberOfPoints(), rest->GetNumberOfPoints());
  EXPECT_NE(stretched->GetPointData()->GetArray("Displacement"), nullptr);
  double restBounds[6], stretchedBounds[6];
  rest->GetBounds(restBounds);
  stretched->GetBounds(stretchedBounds);
  // 80 mm long at rest; Fold Growth grows the fold flat where it stands, and the end pull to
  // the automatic stop at about 0.5 % strain lengthens the sheet: about 80.4 mm.
  EXPECT_GT(stretchedBounds[1] - stretchedBounds[0], 1.003 * (restBounds[1] - restBounds[0]))
    << "the ends were pulled apart";

  vtkTable* table = vtkTable::SafeDownCast(metrics->GetOutputDataObject(1));
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->GetNumberOfRows(), 3) << "the fold and two polyps";
  EXPECT_EQ(Value(table, "FeatureId", 0), 1.0);
  // The paper reports -70 % for this phantom; the coarse mesh must still more than halve it.
  EXPECT_LT(Value(table, "HeightChange_percent", 0), -50.0);
  EXPECT_GT(Value(table, "HeightBefore_mm", 0), 4.5);
}

TEST(FilterPipelines, CTPhantomCenterlineLumenSurfaceFlatten)
{
  vtkNew<vtkColonCTPhantomSource> ct; // Test preset: 80 x 80 x 100 voxels
  vtkNew<vtkColonCenterline> centerline;
  centerline->SetInputConnection(ct->GetOutputPort(0));
  centerline->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "HU");
  vtkNew<vtkColonLumenSurface> lumen;
  lumen->SetInputConnection(ct->GetOutputPort(0));
  lumen->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "HU");
  vtkNew<vtkColonFlatten> flatten;
  flatten->SetInputConnection(lumen->GetOutputPort(0));
  flatten->SetCenterlineConnection(centerline->GetOutputPort(0));
  flatten->TrimEndsOff(); // every surface point on the sheet
  flatten->Update();

  vtkPolyData* line = vtkPolyData::SafeDownCast(centerline->GetOutputDataObject(0));
  vtkPolyData* truth = vtkPolyData::SafeDownCast(ct->GetOutputDataObject(1));
  vtkPolyData* surface = vtkPolyData::SafeDownCast(lumen->GetOutputDataObject(0));
  vtkPolyData* sheet = vtkPolyData::SafeDownCast(flatten->GetOutputDataObject(0));
  ASSERT_GT(line->GetNumberOfPoints(), 10);
  ASSERT_GT(truth->GetNumberOfPoints(), 10);
  vtkDataArray* arcLength = line->GetPointData()->GetArray("ArcLength");
  vtkDataArray* trueArcLength = truth->GetPointData()->GetArray("ArcLength");
  ASSERT_NE(arcLength, nullptr);
  const double length = arcLength->GetTuple1(line->GetNumberOfPoints() - 1);
  if (trueArcLength)
  {
    const double trueLength = trueArcLength->GetTuple1(truth->GetNumberOfPoints() - 1);
    EXPECT_NEAR(length, trueLength, 0.15 * trueLength)
      << "the centerline runs along the phantom's lumen";
  }
  ASSERT_GT(surface->GetNumberOfPoints(), 1000);
  EXPECT_GE(sheet->GetNumberOfPoints(), surface->GetNumberOfPoints())
    << "every vertex maps, cut vertices twice";
  double bounds[6];
  sheet->GetBounds(bounds);
  EXPECT_NEAR(bounds[1] - bounds[0], length, 0.2 * length)
    << "the sheet is as long as the centerline";
  EXPECT_GT(bounds[3] - bounds[2], 10.0) << "the sheet is the lumen's circumference wide";
}

TEST(FilterPipelines, SurfaceFiltersRejectBadMeshes)
{
  // Each bad surface through Quasistatic Stretch and Fold Metrics (curvature only).
  struct Case
  {
    const char* What;
    vtkSmartPointer<vtkPolyData> Surface;
    const char* StretchFragment;
    const char* MetricsFragment;
  };
  std::vector<Case> cases;
  {
    auto nan = Grid(21, 6);
    nan->GetPoints()->SetPoint(30, std::nan(""), 1.0, 0.0);
    cases.push_back({ "NaN point", nan, "NaN", "NaN" });
  }
  {
    auto outside = Grid(21, 6);
    const vtkIdType ids[3] = { 1, 2, 21 * 6 + 4 };
    outside->GetPolys()->InsertNextCell(3, ids);
    cases.push_back({ "point index past the end", outside, "outside", "outside" });
  }
  {
    // An index that a 32-bit copy would wrap onto a real point (2^32 + 22 -> 22).
    auto wrapped = Grid(21, 6);
    const vtkIdType ids[3] = { 1, 2, (vtkIdType(1) << 32) + 22 };
    wrapped->GetPolys()->InsertNextCell(3, ids);
    cases.push_back({ "point index beyond 32 bits", wrapped, "outside", "outside" });
  }
  {
    auto negative = Grid(21, 6);
    const vtkIdType ids[3] = { 1, 2, -5 };
    negative->GetPolys()->InsertNextCell(3, ids);
    cases.push_back({ "negative point index", negative, "outside", "outside" });
  }
  {
    auto repeated = Grid(21, 6);
    const vtkIdType ids[3] = { 1, 2, 2 };
    repeated->GetPolys()->InsertNextCell(3, ids);
    cases.push_back(
      { "triangle repeating a point", repeated, "same point twice", "same point twice" });
  }
  {
    auto quad = Grid(21, 6);
    const vtkIdType ids[4] = { 0, 1, 22, 21 };
    quad->GetPolys()->InsertNextCell(4, ids);
    cases.push_back({ "a quad", quad, "Triangulate", "Triangulate" });
  }
  cases.push_back({ "empty surface", vtkSmartPointer<vtkPolyData>::New(), "empty", "empty" });

  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.What);
    vtkNew<vtkTrivialProducer> producer;
    producer->SetOutput(c.Surface);
    for (const int mechanism :
      { vtkQuasistaticStretch::END_PULL, vtkQuasistaticStretch::FOLD_GROWTH })
    {
      SCOPED_TRACE(mechanism == vtkQuasistaticStretch::END_PULL ? "End Pull" : "Fold Growth");
      vtkNew<vtkQuasistaticStretch> stretch;
      stretch->SetInputConnection(producer->GetOutputPort());
      stretch->SetEndBandWidth(1.5);
      stretch->SetMechanism(mechanism);
      ExpectError(stretch, c.StretchFragment);
    }
    vtkNew<vtkFoldMetrics> metrics;
    metrics->SetInputConnection(producer->GetOutputPort());
    metrics->SetFeatureSource(vtkFoldMetrics::CURVATURE_ONLY);
    ExpectError(metrics, c.MetricsFragment);
  }
}
