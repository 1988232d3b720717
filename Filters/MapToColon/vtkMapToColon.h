/**
 * @class   vtkMapToColon
 * @brief   Takes points of the flattened or stretched sheet back to the colon: their 3-D
 *          positions on the lumen surface, their voxels and CT values, and the CT slice
 *          through them.
 *
 * Input port 0 (Input): any vtkDataSet whose points carry the point array
 * OriginalCoordinates (3 components, mm: the point's position on the lumen surface in the
 * CT volume's world coordinates), as Colon Flatten writes and Quasistatic Stretch carries:
 * typically the points or cells a user selected on the sheet, extracted with Extract
 * Selection, or the whole sheet.
 * Input port 1 (Volume, optional): the CT volume (vtkImageData) the sheet was made from.
 * VolumeArrayName names its point array sampled (default none: the active scalars, e.g.
 * HU).
 *
 * Output port 0 (vtkPolyData): one vertex per input point, placed at its
 * OriginalCoordinates. Point arrays: every input point array (LumenPointId, the id of the
 * nearest point of the lumen surface the sheet was cut from, when the input has it;
 * FeatureId, vtkOriginalPointIds from Extract Selection, ...), SheetCoordinates (the
 * input point's own position on the sheet, mm) and, with a Volume, VoxelIndex (int, 3
 * components: the structured index i, j, k of the nearest voxel, from the volume's
 * extent, origin, spacing and direction: x = origin + direction diag(spacing) (i, j, k);
 * -1 -1 -1 outside the volume) and HU (double: the sampled array interpolated
 * trilinearly at the position; NaN outside the volume). Field data: Centre (the mean of
 * the positions, mm), and with a Volume CentreVoxelIndex and PointsOutsideVolume.
 *
 * Output port 1 (vtkPolyData): with a Volume, the CT slice through Centre: the volume's
 * index plane along SliceAxis nearest to Centre (clamped into the volume), as quads on the
 * voxel centres, with the sampled array (under its own name) as active scalars. Field data:
 * SliceAxis, SliceIndex, SliceOrigin (the plane's first voxel, mm) and SliceCentre (Centre
 * moved onto the plane along the axis, mm). Empty without a Volume.
 *
 * Progress is reported while mapping; an abort leaves both outputs empty.
 *
 * In a parallel run every process maps the points of its own piece against the whole
 * volume (each asks for the volume's whole extent); each makes the slice through the
 * centre of its own points.
 *
 * @warning Errors (vtkErrorMacro naming the problem and its fix, empty outputs): an input
 * without points (an empty selection), an input without a 3-component OriginalCoordinates
 * point array, no Volume while SampleVolume is on, a volume without the chosen array, an
 * empty volume or one with a bad spacing or direction, and points none of which lie in the
 * volume (the wrong volume). Some points outside the volume give a warning.
 *
 * @sa vtkColonFlatten vtkQuasistaticStretch
 */
#ifndef vtkMapToColon_h
#define vtkMapToColon_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkMapToColon : public vtkPolyDataAlgorithm
{
public:
  static vtkMapToColon* New();
  vtkTypeMacro(vtkMapToColon, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The volume's index axes, for SliceAxis.
  enum SliceAxisType
  {
    SLICE_I = 0,
    SLICE_J = 1,
    SLICE_K = 2
  };

  /**
   * Connects the CT volume to input port 1 (optional).
   */
  void SetVolumeConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

  ///@{
  /**
   * Whether the points are sampled in the Volume (default on). On, a missing Volume is an
   * error (so a state that lost its volume says so); off, the Volume is not needed and,
   * when connected, ignored: the output has the positions alone and an empty slice.
   */
  vtkSetMacro(SampleVolume, bool);
  vtkGetMacro(SampleVolume, bool);
  vtkBooleanMacro(SampleVolume, bool);
  ///@}

  ///@{
  /**
   * The Volume's point array to sample (one component, e.g. HU). Default none (null or
   * empty): the volume's active point scalars.
   */
  vtkSetStringMacro(VolumeArrayName);
  vtkGetStringMacro(VolumeArrayName);
  ///@}

  ///@{
  /**
   * The volume's index axis the slice (output port 1) is normal to: SLICE_I, SLICE_J or
   * SLICE_K (default; the axial slice of a CT scan stored slice by slice).
   */
  vtkSetClampMacro(SliceAxis, int, SLICE_I, SLICE_K);
  vtkGetMacro(SliceAxis, int);
  ///@}

protected:
  vtkMapToColon();
  ~vtkMapToColon() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkMapToColon(const vtkMapToColon&) = delete;
  void operator=(const vtkMapToColon&) = delete;

  bool SampleVolume = true;
  int SliceAxis = SLICE_K;
  char* VolumeArrayName = nullptr;
};

#endif
