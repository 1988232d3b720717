#include "vtkQuasistaticStretch.h"

#include "FoldGrowth.h"
#include "FoldRemovalAlgorithm.h"
#include "FoldRemovalParallel.h"
#include "FoldRemovalPolyDataMesh.h"
#include "QuasistaticSolver.h"
#include "TriangleMesh.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkQuasistaticStretch);

/// The last solve: its inputs' modification times, and either an error or the result.
struct vtkQuasistaticStretch::Solution
{
  bool Cached = false;    ///< valid for FilterMTime / InputMTime (aborted runs are not)
  bool HasResult = false; ///< Result holds a usable (possibly partial) run
  vtkMTimeType FilterMTime = 0;
  vtkMTimeType InputMTime = 0;
  vtkPolyData* Input = nullptr; ///< only compared, never dereferenced
  std::string Error;            ///< problem and fix; non-empty = no output
  foldremoval::TriangleMesh Mesh;
  foldremoval::QuasistaticStretchOptions Options;
  foldremoval::QuasistaticStretchResult Result;
  foldremoval::FoldGrowthField Growth; ///< with the FOLD_GROWTH mechanism
};

namespace
{
/// The triangles and points of the input; false with a problem (and its fix) for an empty
/// surface, strips or non-triangle polygons, or non-finite coordinates. Vertex and line cells
/// are ignored (their points that no triangle uses stay where they are).
bool ToTriangleMesh(vtkPolyData* surface, foldremoval::TriangleMesh& mesh, std::string& problem)
{
  const foldremoval::SurfaceWording wording{ "Quasistatic Stretch", "The input",
    "The input surface", "the Fold Phantom's Surface or Colon Flatten's output" };
  foldremoval::PolyDataCopyReport copied;
  if (!foldremoval::ToTriangleMesh(surface, wording, mesh, copied, problem))
  {
    return false;
  }
  std::ostringstream msg;
  if (copied.NonTriangles > 0)
  {
    msg << "Polygon " << copied.FirstNonTriangle << " of the input has "
        << copied.FirstNonTriangleSize
        << " points; Quasistatic Stretch simulates triangles only (it does not triangulate itself, "
           "so "
           "the output keeps the input's cells): apply Triangulate to the surface first.";
    problem = msg.str();
    return false;
  }
  if (copied.FirstNonFinitePoint >= 0)
  {
    double p[3];
    surface->GetPoint(copied.FirstNonFinitePoint, p);
    msg << "Point " << copied.FirstNonFinitePoint
        << " of the input has a NaN or infinite coordinate (" << p[0] << ", " << p[1] << ", "
        << p[2]
        << "); repair or remove such points upstream (e.g. Clean, or check the filter that made "
           "them).";
    problem = msg.str();
    return false;
  }
  return true;
} // ToTriangleMesh

vtkSmartPointer<vtkDoubleArray> NewDoubleArray(const char* name, int components, vtkIdType tuples)
{
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  return array;
}

/// The per-attempt log as field data columns, and the run's scalars.
void AddLog(vtkFieldData* fieldData, const foldremoval::QuasistaticStretchResult& result,
  const foldremoval::QuasistaticStretchOptions& options)
{
  const vtkIdType rows = static_cast<vtkIdType>(result.Log.size());
  const int finalStep = static_cast<int>(result.StepPoints.size()) - 1;
  vtkNew<vtkIntArray> step, level, iterations, converged, accepted, krylov, projected, failures,
    truncated;
  step->SetName("LoadStep");
  level->SetName("MeshLevel");
  iterations->SetName("Iterations");
  converged->SetName("Converged");
  accepted->SetName("Accepted");
  krylov->SetName("KrylovIterations");
  projected->SetName("ProjectedIterations");
  failures->SetName("FactorizationFailures");
  truncated->SetName("TruncatedSolves");
  for (vtkIntArray* array : { step.Get(), level.Get(), iterations.Get(), converged.Get(),
         accepted.Get(), krylov.Get(), projected.Get(), failures.Get(), truncated.Get() })
  {
    array->SetNumberOfTuples(rows);
  }
  auto fraction = NewDoubleArray("LoadFraction", 1, rows);
  auto growth = NewDoubleArray("GrowthFraction", 1, rows);
  auto load = NewDoubleArray("Load", 1, rows);
  auto separation = NewDoubleArray("SeparationRatio", 1, rows);
  auto percentile = NewDoubleArray("StretchPercentile", 1, rows);
  auto residual = NewDoubleArray("Residual", 1, rows);
  auto energy = NewDoubleArray("Energy", 1, rows);
  auto time = NewDoubleArray("TimeValue", 1, rows);
  auto seconds = NewDoubleArray("Seconds", 1, rows);
  for (vtkIdType r = 0; r < rows; ++r)
  {
    const foldremoval::StretchStepLog& log = result.Log[r];
    step->SetValue(r, log.Step);
    level->SetValue(r, log.Level);
    iterations->SetValue(r, log.Iterations);
    converged->SetValue(r, log.Converged ? 1 : 0);
    accepted->SetValue(r, log.Accepted ? 1 : 0);
    krylov->SetValue(r, log.KrylovIterations);
    projected->SetValue(r, log.ProjectedIterations);
    failures->SetValue(r, log.FactorizationFailures);
    truncated->SetValue(r, log.TruncatedSolves);
    fraction->SetValue(r, log.LoadFraction);
    growth->SetValue(r, log.GrowthFraction);
    load->SetValue(r, log.EndForce);
    separation->SetValue(r, log.SeparationRatio);
    percentile->SetValue(r, log.StretchPercentile);
    residual->SetValue(r, log.Residual);
    energy->SetValue(r, log.Energy);
    time->SetValue(r,
      log.Accepted && log.Step <= finalStep ? log.Step - finalStep
                                            : std::numeric_limits<double>::quiet_NaN());
    seconds->SetValue(r, log.TotalSeconds);
  }
  fieldData->AddArray(step);
  fieldData->AddArray(level);
  fieldData->AddArray(fraction);
  fieldData->AddArray(growth);
  fieldData->AddArray(load);
  fieldData->AddArray(separation);
  fieldData->AddArray(percentile);
  fieldData->AddArray(iterations);
  fieldData->AddArray(residual);
  fieldData->AddArray(energy);
  fieldData->AddArray(converged);
  fieldData->AddArray(accepted);
  fieldData->AddArray(krylov);
  fieldData->AddArray(projected);
  fieldData->AddArray(failures);
  fieldData->AddArray(truncated);
  fieldData->AddArray(time);
  fieldData->AddArray(seconds);
  foldremoval::AddFieldDouble(fieldData, "BendingLength", options.BendingLength);
  foldremoval::AddFieldDouble(fieldData, "BendingRigidity", result.BendingRigidity);
  foldremoval::AddFieldDouble(fieldData, "TotalEndForce", result.TotalEndForce);
  foldremoval::AddFieldDouble(
    fieldData, "StoppedAutomatically", result.StoppedAutomatically ? 1.0 : 0.0);
  foldremoval::AddFieldDouble(fieldData, "SolverCapFlips", result.SolverCapFlips);
  foldremoval::AddFieldString(fieldData, "Status", foldremoval::StretchStatusName(result.Status));
  foldremoval::AddFieldString(fieldData, "StatusMessage", result.Message);
} // AddLog

const char* LoadModeName(int mode)
{
  return mode == vtkQuasistaticStretch::PRESCRIBED_STRETCH ? "PRESCRIBED_STRETCH" : "END_FORCES";
}

/// The accepted step a request asks for: time t = k - K snapped down to a step; no time, or
/// t >= 0, is the final step K.
int RequestedStep(vtkInformation* outInfo, int finalStep)
{
  int step = finalStep;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    const double t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
    if (std::isfinite(t))
    {
      step = std::clamp(static_cast<int>(std::floor(t + finalStep + 1e-9)), 0, finalStep);
    }
  }
  return step;
} // RequestedStep

/**
 * The output: the input's cells and arrays with the points moved to `positions`, and the
 * point arrays Displacement (from the rest points), MaxPrincipalStretch, MinPrincipalStretch
 * and StrainEnergyDensity.
 */
void WriteState(vtkPolyData* input, const foldremoval::PointMatrix& rest,
  const foldremoval::PointMatrix& positions,
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& stretches, const Eigen::VectorXd& energyDensity,
  vtkPolyData* output)
{
  output->CopyStructure(input);
  const vtkIdType n = input->GetNumberOfPoints();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  auto displacement = NewDoubleArray("Displacement", 3, n);
  auto maxStretch = NewDoubleArray("MaxPrincipalStretch", 1, n);
  auto minStretch = NewDoubleArray("MinPrincipalStretch", 1, n);
  auto energy = NewDoubleArray("StrainEnergyDensity", 1, n);
  for (vtkIdType v = 0; v < n; ++v)
  {
    points->SetPoint(v, positions(v, 0), positions(v, 1), positions(v, 2));
    for (int c = 0; c < 3; ++c)
    {
      displacement->SetComponent(v, c, positions(v, c) - rest(v, c));
    }
    maxStretch->SetValue(v, stretches(v, 0));
    minStretch->SetValue(v, stretches(v, 1));
    energy->SetValue(v, energyDensity[v]);
  }
  output->SetPoints(points);
  output->GetPointData()->PassData(input->GetPointData());
  output->GetCellData()->PassData(input->GetCellData());
  output->GetPointData()->AddArray(displacement);
  output->GetPointData()->AddArray(maxStretch);
  output->GetPointData()->AddArray(minStretch);
  output->GetPointData()->AddArray(energy);
} // WriteState

/// The fold growth's findings as point arrays: the fold height removed, the polyp regions and
/// the growth displacement (the input plus it is the grown rest shape).
void AddGrowthArrays(const foldremoval::FoldGrowthField& growth, vtkPolyData* output)
{
  const vtkIdType n = output->GetNumberOfPoints();
  auto height = NewDoubleArray("FoldGrowthHeight", 1, n);
  auto displacement = NewDoubleArray("GrowthDisplacement", 3, n);
  vtkNew<vtkIntArray> region;
  region->SetName("PolypRegion");
  region->SetNumberOfTuples(n);
  for (vtkIdType v = 0; v < n; ++v)
  {
    height->SetValue(v, growth.FoldHeight[v]);
    region->SetValue(v, growth.PolypRegion[v]);
    for (int c = 0; c < 3; ++c)
    {
      displacement->SetComponent(v, c, growth.GrowthDisplacement(v, c));
    }
  }
  output->GetPointData()->AddArray(height);
  output->GetPointData()->AddArray(region);
  output->GetPointData()->AddArray(displacement);
}
} // namespace

vtkQuasistaticStretch::vtkQuasistaticStretch()
  : Cache(new Solution)
{
  // The Core's defaults, so the filter and the Core cannot drift apart.
  const foldremoval::QuasistaticStretchOptions o;
  this->YoungsModulus = o.YoungModulus;
  this->PoissonRatio = o.PoissonRatio;
  this->Thickness = o.Thickness;
  this->BendingLength = o.BendingLength;
  for (int c = 0; c < 3; ++c)
  {
    this->StretchAxis[c] = o.Axis[c];
  }
  this->EndBandWidth = o.EndBandWidth;
  this->LoadMode =
    o.LoadMode == foldremoval::StretchLoadMode::PrescribedStretch ? PRESCRIBED_STRETCH : END_FORCES;
  this->EndForce = o.EndForce;
  this->StretchRatio = o.StretchRatio;
  this->NumberOfLoadSteps = o.NumberOfLoadSteps;
  this->AutomaticStop = o.AutomaticStop;
  this->StopStretch = o.StopStretch;
  this->StopPercentile = o.StopPercentile;
  this->Tolerance = o.Tolerance;
  this->MaximumIterations = o.MaximumNewtonIterations;
  this->SolverMaximumTriangleAngle = o.SolverMaximumTriangleAngle;
  this->Multilevel = o.Multilevel;
  this->Inertial = o.Inertial;
  this->Mechanism = FOLD_GROWTH;
  this->GrowthShare = o.GrowthShare;
  const foldremoval::FoldGrowthOptions g;
  this->MaximumFoldWidth = g.MaximumFoldWidth;
  this->MaximumPolypDiameter = g.MaximumPolypDiameter;
  this->PolypMargin = g.PolypMargin;
  this->PolypStiffnessFactor = 10.0;
}

vtkQuasistaticStretch::~vtkQuasistaticStretch() = default;

int vtkQuasistaticStretch::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

void vtkQuasistaticStretch::UpdateSolution(vtkPolyData* input)
{
  Solution& cache = *this->Cache;
  if (cache.Cached && cache.Input == input && cache.InputMTime == input->GetMTime() &&
    cache.FilterMTime == this->GetMTime())
  {
    return;
  }
  if (cache.Cached && cache.HasResult && cache.FilterMTime == this->GetMTime())
  {
    // A re-executed upstream (ParaView re-runs sources on time requests) that produced the
    // same surface does not need a new solve: compare the geometry itself.
    foldremoval::TriangleMesh mesh;
    std::string problem;
    if (ToTriangleMesh(input, mesh, problem) && mesh.Points == cache.Mesh.Points &&
      mesh.Triangles == cache.Mesh.Triangles)
    {
      cache.Input = input;
      cache.InputMTime = input->GetMTime();
      return;
    }
  }
  cache = Solution();
  cache.Input = input;
  cache.InputMTime = input->GetMTime();
  cache.FilterMTime = this->GetMTime();
  if (!ToTriangleMesh(input, cache.Mesh, cache.Error))
  {
    cache.Cached = true;
    return;
  }

  foldremoval::QuasistaticStretchOptions& o = cache.Options;
  o.YoungModulus = this->YoungsModulus;
  o.PoissonRatio = this->PoissonRatio;
  o.Thickness = this->Thickness;
  o.BendingLength = this->BendingLength;
  o.Axis = Eigen::Vector3d(this->StretchAxis[0], this->StretchAxis[1], this->StretchAxis[2]);
  o.EndBandWidth = this->EndBandWidth;
  o.LoadMode = this->LoadMode == PRESCRIBED_STRETCH
    ? foldremoval::StretchLoadMode::PrescribedStretch
    : foldremoval::StretchLoadMode::EndForces;
  o.EndForce = this->EndForce;
  o.StretchRatio = this->StretchRatio;
  o.NumberOfLoadSteps = this->NumberOfLoadSteps;
  o.AutomaticStop = this->AutomaticStop != 0;
  o.StopStretch = this->StopStretch;
  o.StopPercentile = this->StopPercentile;
  o.Tolerance = this->Tolerance;
  o.MaximumNewtonIterations = this->MaximumIterations;
  o.SolverMaximumTriangleAngle = this->SolverMaximumTriangleAngle;
  o.Multilevel = this->Multilevel != 0;
  o.Inertial = this->Inertial != 0;
  o.StoreStepPoints = true;
  if (this->Mechanism == FOLD_GROWTH && o.Inertial)
  {
    cache.Error = "Quasistatic Stretch: Inertial Mode shows the paper's Fig. 3 with the paper's "
                  "stretch, which has no fold growth: set Mechanism to \"End Pull (paper)\" (or "
                  "turn Inertial Mode off).";
    cache.Cached = true;
    return;
  }
  if (!(this->PolypStiffnessFactor >= 1.0 && std::isfinite(this->PolypStiffnessFactor)))
  {
    std::ostringstream text;
    text << "Quasistatic Stretch: Polyp Stiffness Factor must be a finite number >= 1 (got "
         << this->PolypStiffnessFactor << "); 1 leaves the polyps as stiff as the wall.";
    cache.Error = text.str();
    cache.Cached = true;
    return;
  }
  if (this->Mechanism == FOLD_GROWTH && !this->FindFolds(cache))
  {
    return;
  }

  this->UpdateProgress(0.0);
  // The Core reports the load fraction reached, again during each load step's Newton
  // iterations: each new value is the next load step, which the progress text names
  // ("load step 7, 35 % of the load", what the GUI's progress bar and the main job show).
  const std::function<bool(double)> report =
    foldremoval::CoreProgress(this, 0.0, 1.0, foldremoval::AbortTest::CheckAbort);
  int loadStep = 0;
  double loadReached = 0.0;
  auto progress = [this, &report, &loadStep, &loadReached](double fraction)
  {
    if (fraction > loadReached)
    {
      loadReached = fraction;
      std::ostringstream text;
      text << "load step " << ++loadStep << ", " << std::lround(100.0 * fraction)
           << " % of the load";
      this->SetProgressText(text.str().c_str());
    }
    return report(fraction);
  };
  try
  {
    cache.Result = foldremoval::RunQuasistaticStretch(cache.Mesh, o, progress);
  }
  catch (const std::exception& error)
  {
    cache.Result.Status = foldremoval::StretchStatus::Error;
    cache.Result.Message = std::string("failed: ") + error.what();
  }
  this->SetProgressText(nullptr);
  const foldremoval::QuasistaticStretchResult& r = cache.Result;
  if (r.Status == foldremoval::StretchStatus::Error)
  {
    cache.Error = "Quasistatic Stretch " + r.Message + ".";
    cache.Cached = true;
    return;
  }
  cache.HasResult = true;
  // An aborted run is shown, but solved again at the next update.
  cache.Cached = r.Status != foldremoval::StretchStatus::Aborted;
  if (r.Status == foldremoval::StretchStatus::UnconvergedStep)
  {
    // The Core's message names the step, its load fraction and residual, and what to try.
    vtkWarningMacro("Quasistatic Stretch: " << r.Message << " (tolerance " << o.Tolerance << "; "
                                            << r.StepPoints.size() - 1 << " steps converged).");
  }
  else if (r.Status == foldremoval::StretchStatus::Aborted)
  {
    vtkWarningMacro("Quasistatic Stretch: " << r.Message);
  }
  this->UpdateProgress(1.0);
}

bool vtkQuasistaticStretch::FindFolds(Solution& cache)
{
  foldremoval::FoldGrowthOptions g;
  g.Axis = cache.Options.Axis;
  g.MaximumFoldWidth = this->MaximumFoldWidth;
  g.MaximumPolypDiameter = this->MaximumPolypDiameter;
  g.PolypMargin = this->PolypMargin;
  g.EndBandWidth = cache.Options.EndBandWidth; // the clamp holds the bands where they are
  try
  {
    cache.Growth = foldremoval::ComputeFoldGrowth(cache.Mesh, g);
  }
  catch (const std::exception& error)
  {
    cache.Growth.Error = std::string("failed: ") + error.what();
  }
  if (!cache.Growth.Error.empty())
  {
    // What the stretch itself refuses is the more basic problem: name it first.
    const std::string stretchProblem = foldremoval::CheckStretchInput(cache.Mesh, cache.Options);
    cache.Error = stretchProblem.empty()
      ? "Quasistatic Stretch, Fold Growth: " + cache.Growth.Error + "."
      : "Quasistatic Stretch " + stretchProblem + ".";
    cache.Cached = true;
    return false;
  }
  cache.Options.GrowthDisplacement = cache.Growth.GrowthDisplacement;
  cache.Options.GrowthShare = this->GrowthShare;
  const double factor = this->PolypStiffnessFactor;
  if (factor != 1.0)
  {
    const std::vector<int>& region = cache.Growth.PolypRegion;
    cache.Options.PointStiffnessFactor.assign(region.size(), 1.0);
    for (std::size_t v = 0; v < region.size(); ++v)
    {
      if (region[v] > 0)
      {
        cache.Options.PointStiffnessFactor[v] = factor;
      }
    }
  }
  return true;
}

int vtkQuasistaticStretch::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  // The time steps are the converged load steps, which only the solve knows (the automatic
  // stop decides how many), so the input is brought up to date and solved here.
  int producerPort = 0;
  vtkAlgorithm* producer = this->GetNumberOfInputConnections(0) > 0
    ? this->GetInputAlgorithm(0, 0, producerPort)
    : nullptr;
  if (!producer || !inputVector[0]->GetInformationObject(0))
  {
    return 1;
  }
  // A parallel run: every process updates its own piece, the first one gathers the pieces and
  // solves, and every process publishes the first one's time steps.
  foldremoval::UpdateLocalPiece(producer, producerPort);
  vtkPolyData* piece = vtkPolyData::SafeDownCast(producer->GetOutputDataObject(producerPort));
  if (!piece)
  {
    return 1; // RequestData reports it
  }
  const vtkSmartPointer<vtkPolyData> input = foldremoval::GatherPolyDataOnFirstProcess(piece);
  if (foldremoval::IsFirstProcess())
  {
    this->UpdateSolution(input);
  }
  const int steps =
    foldremoval::BroadcastFromFirstProcess(foldremoval::IsFirstProcess() && this->Cache->HasResult
        ? static_cast<int>(this->Cache->Result.StepPoints.size())
        : 0);
  if (steps == 0)
  {
    return 1;
  }
  std::vector<double> times(steps);
  for (int k = 0; k < steps; ++k)
  {
    times[k] = k - (steps - 1);
  }
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(), steps);
  const double range[2] = { times.front(), times.back() };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  return 1;
}

int vtkQuasistaticStretch::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  // A parallel run: the first process gathers the pieces and outputs the whole stretched
  // surface; the other processes' outputs stay empty.
  const vtkSmartPointer<vtkPolyData> wholeInput =
    foldremoval::GatherPolyDataOnFirstProcess(vtkPolyData::GetData(inputVector[0], 0));
  if (!foldremoval::IsFirstProcess())
  {
    return 1;
  }
  vtkPolyData* input = wholeInput;
  if (!input)
  {
    vtkErrorMacro("Quasistatic Stretch has no input surface; connect a triangulated vtkPolyData.");
    return 0;
  }
  this->UpdateSolution(input); // normally solved in RequestInformation already
  const Solution& cache = *this->Cache;
  if (!cache.Error.empty() || !cache.HasResult)
  {
    vtkErrorMacro(<< (cache.Error.empty() ? std::string("Quasistatic Stretch has no result.")
                                          : cache.Error));
    return 0;
  }
  const foldremoval::QuasistaticStretchResult& r = cache.Result;

  const int finalStep = static_cast<int>(r.StepPoints.size()) - 1;
  const int step = RequestedStep(outInfo, finalStep);
  if (step == finalStep)
  {
    WriteState(input, cache.Mesh.Points, r.Points, r.PointStretches, r.PointEnergyDensity, output);
  }
  else
  {
    const foldremoval::StretchFieldOutputs fields = foldremoval::ComputeStretchFields(
      cache.Mesh, cache.Options, r.StepPoints[step], r.StepLoadFractions[step]);
    WriteState(input, cache.Mesh.Points, r.StepPoints[step], fields.PointStretches,
      fields.PointEnergyDensity, output);
  }
  if (cache.Options.GrowthDisplacement.rows() != 0)
  {
    AddGrowthArrays(cache.Growth, output);
  }

  vtkNew<vtkFieldData> fieldData;
  fieldData->PassData(input->GetFieldData());
  AddLog(fieldData, r, cache.Options);
  output->SetFieldData(fieldData);
  output->GetInformation()->Set(
    vtkDataObject::DATA_TIME_STEP(), static_cast<double>(step - finalStep));
  return 1;
}

void vtkQuasistaticStretch::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "YoungsModulus: " << this->YoungsModulus << " Pa\n";
  os << indent << "PoissonRatio: " << this->PoissonRatio << "\n";
  os << indent << "Thickness: " << this->Thickness << " mm\n";
  os << indent << "BendingLength: " << this->BendingLength << " mm\n";
  os << indent << "StretchAxis: (" << this->StretchAxis[0] << ", " << this->StretchAxis[1] << ", "
     << this->StretchAxis[2] << ")\n";
  os << indent << "EndBandWidth: " << this->EndBandWidth << " mm\n";
  os << indent << "LoadMode: " << LoadModeName(this->LoadMode) << "\n";
  os << indent << "EndForce: " << this->EndForce << " N\n";
  os << indent << "StretchRatio: " << this->StretchRatio << "\n";
  os << indent << "NumberOfLoadSteps: " << this->NumberOfLoadSteps << "\n";
  os << indent << "AutomaticStop: " << (this->AutomaticStop ? "On" : "Off") << "\n";
  os << indent << "StopStretch: " << this->StopStretch << "\n";
  os << indent << "StopPercentile: " << this->StopPercentile << "\n";
  os << indent << "Tolerance: " << this->Tolerance << "\n";
  os << indent << "MaximumIterations: " << this->MaximumIterations << "\n";
  os << indent << "SolverMaximumTriangleAngle: " << this->SolverMaximumTriangleAngle
     << " degrees\n";
  os << indent << "Multilevel: " << (this->Multilevel ? "On" : "Off") << "\n";
  os << indent << "Inertial: " << (this->Inertial ? "On" : "Off") << "\n";
  os << indent << "Mechanism: " << (this->Mechanism == FOLD_GROWTH ? "Fold Growth" : "End Pull")
     << "\n";
  os << indent << "GrowthShare: " << this->GrowthShare << "\n";
  os << indent << "MaximumFoldWidth: " << this->MaximumFoldWidth << " mm\n";
  os << indent << "MaximumPolypDiameter: " << this->MaximumPolypDiameter << " mm\n";
  os << indent << "PolypMargin: " << this->PolypMargin << " mm\n";
  os << indent << "PolypStiffnessFactor: " << this->PolypStiffnessFactor << "\n";
}
