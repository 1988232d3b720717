/**
 * @file FoldRemovalAlgorithm.h
 * @brief The steps every filter of the plugin takes around its call into the Core: piece
 *        requests, the volume's scalar array, progress and abort, field-data values (private
 *        to the FoldRemoval::Filters module).
 *
 * Each filter's RequestData reads as "fetch the input's arrays, call the Core, write the
 * arrays"; what they all need around that lives here once. These are free functions, not a
 * common base class: the filters derive from different VTK algorithms (vtkPolyDataAlgorithm,
 * vtkImageAlgorithm), and a base class in the module would be wrapped for ParaView's
 * client-server layer with them. Error texts stay with each filter, which names itself and
 * the fix: the helpers here only report what they found (FoldRemovalPolyDataMesh's
 * ToTriangleMesh words the checks that several filters share from the filter's names).
 *
 * @sa FoldRemovalParallel.h FoldRemovalPolyDataMesh.h
 */
#ifndef FoldRemovalAlgorithm_h
#define FoldRemovalAlgorithm_h

#include "vtkCallbackCommand.h"
#include "vtkNew.h"

#include <functional>
#include <string>

class vtkAlgorithm;
class vtkDataArray;
class vtkFieldData;
class vtkImageData;
class vtkInformation;
class vtkInformationVector;
class vtkObject;

namespace foldremoval
{
///@{
/**
 * The piece a pipeline request asks of an output (UPDATE_PIECE_NUMBER; 0 when the request
 * names none) and the number of pieces (UPDATE_NUMBER_OF_PIECES; 1 when it names none).
 */
int RequestedPiece(vtkInformation* outInfo);
int RequestedNumberOfPieces(vtkInformation* outInfo);
///@}

/**
 * RequestUpdateExtent of a filter that needs the whole volume on input port 0 at once (its
 * result is global, e.g. the lumen's connected component): piece 0 asks for the whole extent,
 * as piece 0 of 1, so that a producer making sub-extents (image readers, the Colon CT
 * Phantom) gives all of it; every later piece of a parallel run asks for the empty extent
 * alone, so that the volume is read or generated once. Both ask for exactly that extent.
 */
void RequestWholeVolumeOnFirstPiece(
  vtkInformationVector** inputVector, vtkInformationVector* outputVector);

/**
 * The point array a volume filter works on: the one chosen with SetInputArrayToProcess, or,
 * when none is chosen (e.g. a ParaView proxy made before its input was updated), the volume's
 * active point scalars.
 */
struct VolumeScalars
{
  vtkDataArray* Array = nullptr; ///< null when the chosen array (or the active scalars) is absent
  int Association = 0;           ///< vtkDataObject::FIELD_ASSOCIATION_POINTS, CELLS, ...
  const char* Name = nullptr;    ///< the chosen array's name; null when none is chosen
};

/**
 * Completes the filter's GetInputArrayToProcess(0, ...) answer (`selected`, `association`)
 * with the falling back described at VolumeScalars; `arrayInfo` is the filter's
 * GetInputArrayInformation(0).
 */
VolumeScalars ChooseVolumeScalars(
  vtkDataArray* selected, int association, vtkInformation* arrayInfo, vtkImageData* volume);

/// What stops a Core computation that a filter runs.
enum class AbortTest
{
  Flag,      ///< the filter's AbortExecute flag (vtkAlgorithm::GetAbortExecute)
  CheckAbort ///< vtkAlgorithm::CheckAbort: the flag, or an aborted pipeline; marks the output
};

/**
 * The progress callback the Core's algorithms take: reports the Core's fraction f of its work
 * as begin + (end - begin) f of the filter's progress, and returns false (stop) once `test`
 * says the filter is aborted.
 */
std::function<bool(double)> CoreProgress(
  vtkAlgorithm* filter, double begin, double end, AbortTest test);

/**
 * While it lives, forwards the progress of an inner VTK filter into [begin, end] of the outer
 * filter's progress (never backwards: threaded filters may report out of order) and passes an
 * abort of the outer filter on to the inner one.
 */
class InnerFilterProgress
{
public:
  InnerFilterProgress(vtkAlgorithm* outer, vtkAlgorithm* inner, double begin, double end);
  ~InnerFilterProgress();
  InnerFilterProgress(const InnerFilterProgress&) = delete;
  void operator=(const InnerFilterProgress&) = delete;

private:
  static void Forward(vtkObject* caller, unsigned long, void* clientData, void* callData);

  vtkAlgorithm* Outer;
  vtkAlgorithm* Inner;
  double Begin, End;
  double Fraction = 0.0;
  unsigned long Tag = 0;
  vtkNew<vtkCallbackCommand> Callback;
};

///@{
/**
 * Adds to `fieldData` an array `name` of one value: a vtkIntArray, vtkDoubleArray or
 * vtkStringArray.
 */
void AddFieldInteger(vtkFieldData* fieldData, const char* name, int value);
void AddFieldDouble(vtkFieldData* fieldData, const char* name, double value);
void AddFieldString(vtkFieldData* fieldData, const char* name, const std::string& value);
///@}

///@{
/**
 * Array types as the filters treat them. Floating-point arrays (VTK_FLOAT, VTK_DOUBLE) are
 * interpolated where a filter makes new points; any other array (integer labels such as
 * FeatureId, strings) is copied from the nearest point or voxel, never mixed. Integer types
 * (VTK_BIT to VTK_ID_TYPE) are what a label array must hold.
 */
bool IsFloatingPointType(int dataType);
bool IsIntegerType(int dataType);
///@}

/// "(x, y, z)": how the filters quote a point or vector property in messages and PrintSelf.
std::string DescribeVector(const double* v);
} // namespace foldremoval

#endif
