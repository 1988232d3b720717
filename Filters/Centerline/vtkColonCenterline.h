/**
 * @class   vtkColonCenterline
 * @brief   The centerline of the colon lumen in a CT volume: one polyline from end to end at
 *          uniform arc length, with the lumen radius and a rotation-minimizing frame.
 *
 * The input is the CT VOLUME (vtkImageData with a one-component point array in Hounsfield
 * units, chosen with SetInputArrayToProcess; any scalar type, spacing, origin and an
 * orthonormal direction matrix are honoured), not the lumen surface: the lumen's distance
 * map is computed on the voxel grid. The work is done by foldremoval::ComputeCenterline
 * (Filters/Core/Centerline.h):
 *
 * 1. The lumen is the 6-connected air (below IsoValue) component holding SeedPoint (with
 *    UseSeedPoint), else the one holding StartPoint (with UseEndPoints), else the largest air
 *    component that touches none of the 12 edges of the volume's box (air outside the body
 *    reaches the box's edges; a colon segment only crosses its faces).
 * 2. An exact Euclidean distance map of the lumen (anisotropic spacing).
 * 3. End points: StartPoint and EndPoint (with UseEndPoints; world mm, snapped to the lumen),
 *    otherwise the lumen's crossings of the volume's faces, or for a closed end the
 *    geodesically farthest point moved back into the wide lumen.
 * 4. A minimal path (Dijkstra, 26-neighbourhood) whose cost grows steeply towards the wall,
 *    so it keeps to the middle where haustral folds indent the lumen.
 * 5. Smoothing by local quadratic regression (SmoothingSigma mm; 0 = automatic) and robust
 *    recentring (Recenter): each sample moves to the centre of a circle fitted to the wall in
 *    its normal plane, with folds and polyps rejected as outliers; within one lumen radius
 *    of each end (where the lumen may leave the volume obliquely, or end on a fold's flank)
 *    to the axis of a surface of revolution fitted in 3-D to the wall over the last two
 *    radii; then smoothed over half a lumen radius, so the line's curvature follows the
 *    lumen's (Centerline.h, step 7).
 * 6. Uniform resampling every SampleSpacing mm (adjusted down so the last point is the end).
 * 7. Orientation: automatic end points come in no particular order, so the line is turned to
 *    start at its lower end in world z (for an axial CT in patient coordinates the inferior
 *    end; ArcLength, and so Colon Flatten's x, is then reproducible). User end points keep
 *    their order: the line runs from StartPoint to EndPoint.
 *
 * Output: vtkPolyData with one polyline and the point arrays ArcLength (mm from the start),
 * Radius (mm, distance to the nearest wall point), Tangent, Normal and Binormal (the
 * rotation-minimizing frame by double reflection: it does not twist; Normal starts along
 * InitialNormal projected normal to the first tangent, or an arbitrary perpendicular when
 * InitialNormal is zero). Field data: EndPointMethod ("user", "faces", "faces+farthest" or
 * "farthest").
 *
 * With Segments = SEGMENTS_ALL: a polyline per colon segment (see SetSegments).
 *
 * In a parallel run piece 0 requests the whole volume and computes the whole line; the other
 * pieces request an empty extent and stay empty.
 *
 * @warning Errors (named with their fix, empty output): input not an image (e.g. the lumen
 * surface), no or a multi-component scalar array, a volume too small, no air or no wall at
 * IsoValue, no lumen component, a seed or end point outside the volume or in tissue, end
 * points not connected through the lumen, a lumen too short.
 *
 * @sa vtkColonLumenSurface vtkColonFlatten
 */
#ifndef vtkColonCenterline_h
#define vtkColonCenterline_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkColonCenterline : public vtkPolyDataAlgorithm
{
public:
  static vtkColonCenterline* New();
  vtkTypeMacro(vtkColonCenterline, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The air-mucosa boundary in the array's units (HU); voxels below it are the lumen's air.
   * Default -500, the same as Colon Lumen Surface's, so the line is centred in that surface.
   */
  vtkSetMacro(IsoValue, double);
  vtkGetMacro(IsoValue, double);
  ///@}

  ///@{
  /**
   * Tagged fluid (default off): the lumen is the air plus the tagged fluid connected to it
   * (values at or above TaggedFluidThreshold, HU, default 200) and the air-fluid level's band
   * between them, and tissue islands inside it (a catheter) are filled, as Colon Lumen
   * Surface's Tagged Fluid and Fill Lumen Islands make its surface; so the line is centred in
   * the lumen under the fluid as well (foldremoval::TaggedFluidAsAir).
   */
  vtkSetMacro(TaggedFluid, vtkTypeBool);
  vtkGetMacro(TaggedFluid, vtkTypeBool);
  vtkBooleanMacro(TaggedFluid, vtkTypeBool);
  vtkSetMacro(TaggedFluidThreshold, double);
  vtkGetMacro(TaggedFluidThreshold, double);
  ///@}

  ///@{
  /**
   * With UseEndPoints (default off) the line runs from StartPoint to EndPoint (world mm; each
   * must lie in the lumen's air, within two voxels). Off: the end points are found
   * automatically (where the lumen leaves the volume, or the ends of a closed lumen).
   */
  vtkSetMacro(UseEndPoints, vtkTypeBool);
  vtkGetMacro(UseEndPoints, vtkTypeBool);
  vtkBooleanMacro(UseEndPoints, vtkTypeBool);
  vtkSetVector3Macro(StartPoint, double);
  vtkGetVector3Macro(StartPoint, double);
  vtkSetVector3Macro(EndPoint, double);
  vtkGetVector3Macro(EndPoint, double);
  ///@}

  ///@{
  /**
   * With UseSeedPoint (default off) the lumen is the air component holding SeedPoint (world
   * mm). Off: the component holding StartPoint (with UseEndPoints), else the largest air
   * component touching none of the volume box's edges.
   */
  vtkSetMacro(UseSeedPoint, vtkTypeBool);
  vtkGetMacro(UseSeedPoint, vtkTypeBool);
  vtkBooleanMacro(UseSeedPoint, vtkTypeBool);
  vtkSetVector3Macro(SeedPoint, double);
  vtkGetVector3Macro(SeedPoint, double);
  ///@}

  ///@{
  /**
   * Distance between output points along the line, mm (default 1).
   */
  vtkSetClampMacro(SampleSpacing, double, 0.01, 100.0);
  vtkGetMacro(SampleSpacing, double);
  ///@}

  ///@{
  /**
   * Smoothing of the minimal path: Gaussian width of the local quadratic regression, mm
   * (default 0: automatic, the larger of 2 voxels and a quarter of the median lumen radius).
   * Recenter (default on) moves each sample to the centre of a robust circle fit to the wall.
   */
  vtkSetClampMacro(SmoothingSigma, double, 0.0, 1000.0);
  vtkGetMacro(SmoothingSigma, double);
  vtkSetMacro(Recenter, vtkTypeBool);
  vtkGetMacro(Recenter, vtkTypeBool);
  vtkBooleanMacro(Recenter, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Direction of the first Normal of the frame, projected normal to the first tangent
   * (default 0 0 0: an arbitrary perpendicular). Colon Flatten measures angles (and its cut
   * angle) from Normal, so this fixes where the sheet is cut.
   */
  vtkSetVector3Macro(InitialNormal, double);
  vtkGetVector3Macro(InitialNormal, double);
  ///@}

  /// Values of Segments.
  enum SegmentsMode
  {
    SEGMENTS_LARGEST = 0,
    SEGMENTS_ALL = 1
  };

  ///@{
  /**
   * Which lumen the line follows. SEGMENTS_LARGEST (0, default): one component (the seed's,
   * the start point's, or the largest away from the box's edges), as before. SEGMENTS_ALL
   * (1): a line for every air component that is a colon segment by the rules Colon Lumen
   * Surface applies (foldremoval::ClassifyColonSegments on the air below IsoValue, with the
   * same MinimumSegmentVolume ml, MinimumSegmentLength mm, MinimumSegmentRadius and
   * MaximumSegmentRadius mm), in colon order, each oriented to start at its end nearer the
   * previous segment (the first at the segment end lowest in world z); UseSeedPoint and
   * UseEndPoints are then ignored. The output has a polyline per segment with the point and
   * cell array SegmentId, ArcLength from each line's own start, and the coverage in field
   * data: SegmentLength (mm per segment), SegmentStart (mm along the colon: the lengths and
   * gaps before it), GapLength (mm, straight distance from each line's end to the next one's
   * start) and CoveredLength (mm, the sum of the lengths).
   */
  vtkSetClampMacro(Segments, int, SEGMENTS_LARGEST, SEGMENTS_ALL);
  vtkGetMacro(Segments, int);
  vtkSetClampMacro(MinimumSegmentVolume, double, 0.0, 1e6);
  vtkGetMacro(MinimumSegmentVolume, double);
  vtkSetClampMacro(MinimumSegmentLength, double, 0.0, 1e6);
  vtkGetMacro(MinimumSegmentLength, double);
  vtkSetClampMacro(MinimumSegmentRadius, double, 0.0, 1e6);
  vtkGetMacro(MinimumSegmentRadius, double);
  vtkSetClampMacro(MaximumSegmentRadius, double, 0.0, 1e6);
  vtkGetMacro(MaximumSegmentRadius, double);
  ///@}

protected:
  vtkColonCenterline();
  ~vtkColonCenterline() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double IsoValue = -500.0;
  vtkTypeBool TaggedFluid = 0;
  double TaggedFluidThreshold = 200.0;
  vtkTypeBool UseEndPoints = 0;
  double StartPoint[3] = { 0.0, 0.0, 0.0 };
  double EndPoint[3] = { 0.0, 0.0, 0.0 };
  vtkTypeBool UseSeedPoint = 0;
  double SeedPoint[3] = { 0.0, 0.0, 0.0 };
  double SampleSpacing = 1.0;
  double SmoothingSigma = 0.0;
  vtkTypeBool Recenter = 1;
  double InitialNormal[3] = { 0.0, 0.0, 0.0 };
  int Segments = SEGMENTS_LARGEST;
  double MinimumSegmentVolume = 2.0;
  double MinimumSegmentLength = 20.0;
  double MinimumSegmentRadius = 7.0;
  double MaximumSegmentRadius = 40.0;

private:
  vtkColonCenterline(const vtkColonCenterline&) = delete;
  void operator=(const vtkColonCenterline&) = delete;
};

#endif
