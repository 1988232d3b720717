/**
 * @class   vtkWallIntensity
 * @brief   CT values of the colon wall under each point of a sheet (or of the lumen surface):
 *          the mean and maximum of the volume along the wall normal over a slab below the
 *          surface, as point arrays WallMeanHU and WallMaxHU.
 *
 * Input port 0 (Input): a triangulated sheet with the point array OriginalCoordinates (the
 * output of Colon Flatten or Quasistatic Stretch), or a 3-D surface itself when
 * UseOriginalCoordinates is off (e.g. the Colon Lumen Surface). Input port 1 (Volume): the
 * CT volume (vtkImageData) the surface was made from; the scalars are input array 0 (default
 * the volume's active point scalars; SetInputArrayToProcess(0, 1, 0, POINTS, name)).
 *
 * For each point p (its OriginalCoordinates) the wall normal n is the area-weighted normal
 * of the 3-D surface made of the sheet's triangles at their original positions
 * (foldremoval::VertexNormals), pointed into the wall: by NormalDirection AUTOMATIC
 * (default) towards the side where the volume is brighter 1 mm from the surface for most
 * points (the lumen is air, the wall soft tissue), or along / against the triangles'
 * counter-clockwise normals. The volume is sampled by trilinear interpolation at
 * NumberOfSamples midpoints of [SlabStart, SlabStart + SlabDepth] mm along n
 * (foldremoval::SampleWallSlab, Filters/Core/WallIntensity/WallIntensity.h); WallMeanHU is
 * their mean (the slab's mean value by the midpoint rule), WallMaxHU the largest. The volume's
 * direction matrix is honoured (the points are taken into its index frame). Points whose
 * slab lies wholly outside the volume get NaN (counted in the field data's
 * WallPointsOutsideVolume); the field data also records WallSlabStart, WallSlabDepth,
 * WallNumberOfSamples and WallNormalSign (+1 along, -1 against the counter-clockwise
 * normals). The output is the Input with those arrays added; the volume's scalar names
 * its units (HU for a CT volume).
 *
 * The whole volume is requested (the sheet may reach any part of it); a parallel run gathers
 * the sheet and computes on the first process.
 *
 * @warning Errors (vtkErrorMacro naming the problem and the fix, empty output): no Input or
 * Volume, an empty sheet, no OriginalCoordinates, non-triangle cells, a volume without the
 * chosen scalars or with several components, a slab depth <= 0, a start < 0, fewer than one
 * sample, no point whose normal crosses from air to wall (AUTOMATIC cannot choose a side).
 *
 * @sa vtkSheetDistortion vtkColonFlatten vtkProbeFilter
 */
#ifndef vtkWallIntensity_h
#define vtkWallIntensity_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkWallIntensity : public vtkPolyDataAlgorithm
{
public:
  static vtkWallIntensity* New();
  vtkTypeMacro(vtkWallIntensity, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum NormalDirectionType
  {
    AUTOMATIC = 0,
    ALONG_NORMALS = 1,
    AGAINST_NORMALS = 2
  };

  /// Connects the CT volume to input port 1.
  void SetVolumeConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

  ///@{
  /**
   * The slab sampled below the surface along the wall normal: it begins SlabStart mm into
   * the wall (default 0, the surface) and is SlabDepth mm thick (default 2), sampled at
   * NumberOfSamples midpoints (default 8: every 0.25 mm).
   */
  vtkSetMacro(SlabStart, double);
  vtkGetMacro(SlabStart, double);
  vtkSetMacro(SlabDepth, double);
  vtkGetMacro(SlabDepth, double);
  vtkSetMacro(NumberOfSamples, int);
  vtkGetMacro(NumberOfSamples, int);
  ///@}

  ///@{
  /**
   * Which way the wall lies from the surface: AUTOMATIC (default; the brighter side),
   * ALONG_NORMALS or AGAINST_NORMALS (the triangles' counter-clockwise side).
   */
  vtkSetClampMacro(NormalDirection, int, AUTOMATIC, AGAINST_NORMALS);
  vtkGetMacro(NormalDirection, int);
  ///@}

  ///@{
  /**
   * On (default): the 3-D positions are the point array OriginalCoordinates (a sheet). Off:
   * the Input's own points (a 3-D surface such as the Colon Lumen Surface).
   */
  vtkSetMacro(UseOriginalCoordinates, vtkTypeBool);
  vtkGetMacro(UseOriginalCoordinates, vtkTypeBool);
  vtkBooleanMacro(UseOriginalCoordinates, vtkTypeBool);
  ///@}

protected:
  vtkWallIntensity();
  ~vtkWallIntensity() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double SlabStart = 0.0;
  double SlabDepth = 2.0;
  int NumberOfSamples = 8;
  int NormalDirection = AUTOMATIC;
  vtkTypeBool UseOriginalCoordinates = 1;

private:
  vtkWallIntensity(const vtkWallIntensity&) = delete;
  void operator=(const vtkWallIntensity&) = delete;
};

#endif
