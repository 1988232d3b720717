/**
 * @class   vtkColonLumenSurface
 * @brief   The air-mucosa isosurface of the colon lumen in a CT volume: one clean, manifold
 *          triangle surface with normals into the lumen.
 *
 * The first stage of the fold-removal pipeline. The input is a vtkImageData with a
 * one-component point array in Hounsfield units (chosen with SetInputArrayToProcess; any
 * scalar type; spacing, origin and direction are honoured). The steps:
 *
 * 1. Air is every voxel with a value below IsoValue (NaN counts as tissue). Its
 *    face-connected components are labelled (foldremoval::VoxelComponents, Core).
 * 2. One component is kept, by the rule the centerline shares
 *    (foldremoval::SelectLumenComponent): with UseSeedPoint, the one holding the voxel
 *    nearest to SeedPoint; otherwise the largest component that touches none of the 12
 *    edges of the volume's box (air outside the body fills the box's corners and reaches its
 *    edges; a colon segment only crosses its faces). Air of the other components is
 *    turned into tissue in a float copy of the volume restricted to the kept component's
 *    bounding box plus one voxel, so only the lumen's own wall is extracted. With
 *    TaggedFluid, the tagged fluid connected to that air and the air-fluid level's band join
 *    the lumen, and the fluid's values are remapped to air-like ones (foldremoval::
 *    MarkTaggedFluid, RemapFluidValue, Core). With FillLumenIslands, pieces of tissue inside
 *    the lumen (a catheter) become air (foldremoval::FillLumenIslands).
 * 3. vtkFlyingEdges3D extracts the IsoValue surface of that copy. Values within
 *    1e-3 x (data range) of IsoValue are first moved to IsoValue +- that amount so that no
 *    vertex falls onto a voxel: two vertices never coincide and no triangle has zero area.
 *    Where the colon leaves the volume the surface is open.
 * 4. Optional vtkWindowedSincPolyDataFilter smoothing (boundary vertices stay on the
 *    volume's faces) and optional vtkQuadricDecimation. Then the edges shorter than
 *    MinimumEdgeLength voxels are collapsed (foldremoval::CollapseShortEdges, Core): the
 *    needle triangles that vertices close to a voxel make, on which the stretch stalls.
 *    Then the long edge of every triangle with an angle above MaximumTriangleAngle degrees
 *    is flipped where that keeps the shape (foldremoval::FlipCapEdges, Core): the sliver
 *    caps, three nearly collinear vertices on edges of normal length, whose hinges snap in
 *    the stretch.
 * 5. Point normals (vtkTriangleMeshPointNormals) from the triangles' winding, which points
 *    into the lumen, towards a fly-through viewer.
 * 6. Every point array of the input arrives on the surface: integer arrays (labels such as
 *    FeatureId, FeatureType) from the nearest voxel, floating-point arrays interpolated
 *    trilinearly (vtkProbeFilter).
 *
 * With Segments = SEGMENTS_ALL, steps 2-6 run for every air component that is a colon
 * segment (foldremoval::ClassifyColonSegments), in colon order, and the surfaces are
 * appended with the point and cell array SegmentId.
 * The output is triangles only, with no duplicate points, no zero-area triangles and no
 * edge shared by more than two triangles; field data MinimumEdgeCollapses counts the
 * collapsed edges and, with MaximumTriangleAngle above 0, CapEdgeFlips the flipped edges and
 * CapTrianglesLeft the triangles still above the angle.
 *
 * In a parallel run piece 0 requests the whole volume and makes the whole surface; the other
 * pieces request an empty extent and stay empty.
 *
 * @warning Errors (named with their fix, empty output): input not an image, no or a
 * multi-component scalar array, an empty or flat extent, no air or no tissue at IsoValue,
 * a seed outside the volume or in tissue, no air component away from the volume's edges.
 * @warning vtkQuadricDecimation does not prevent flips: with Decimation on, a very few
 * triangles may be folded over.
 *
 * Documentation/Design/LumenSurface.md explains the steps, their reasons and measurements.
 *
 * @sa vtkFlyingEdges3D vtkWindowedSincPolyDataFilter vtkQuadricDecimation vtkProbeFilter
 * vtkColonCenterline
 */
#ifndef vtkColonLumenSurface_h
#define vtkColonLumenSurface_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkColonLumenSurface : public vtkPolyDataAlgorithm
{
public:
  static vtkColonLumenSurface* New();
  vtkTypeMacro(vtkColonLumenSurface, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The air-mucosa boundary in the array's units (HU). Default -500: between air (-1000)
   * and soft tissue (about +40), close to their midpoint -480, the usual CTC choice.
   */
  vtkSetMacro(IsoValue, double);
  vtkGetMacro(IsoValue, double);
  ///@}

  ///@{
  /**
   * With UseSeedPoint (default off) the lumen is the air component holding the voxel
   * nearest to SeedPoint (world coordinates, mm). Off: the largest air component that
   * touches none of the 12 edges of the volume's box.
   */
  vtkSetMacro(UseSeedPoint, vtkTypeBool);
  vtkGetMacro(UseSeedPoint, vtkTypeBool);
  vtkBooleanMacro(UseSeedPoint, vtkTypeBool);
  vtkSetVector3Macro(SeedPoint, double);
  vtkGetVector3Macro(SeedPoint, double);
  ///@}

  ///@{
  /**
   * Windowed-sinc smoothing (default off: the flying-edges vertices already lie close to
   * the wall): SmoothingIterations (default 10) and SmoothingPassBand (default 0.1; smaller
   * smooths more). With these defaults smoothing removes the voxel staircase and keeps the
   * polyps' diameters.
   */
  vtkSetMacro(Smoothing, vtkTypeBool);
  vtkGetMacro(Smoothing, vtkTypeBool);
  vtkBooleanMacro(Smoothing, vtkTypeBool);
  vtkSetClampMacro(SmoothingIterations, int, 1, 500);
  vtkGetMacro(SmoothingIterations, int);
  vtkSetClampMacro(SmoothingPassBand, double, 0.001, 2.0);
  vtkGetMacro(SmoothingPassBand, double);
  ///@}

  ///@{
  /**
   * Quadric decimation (default off) removing TargetReduction (default 0.5) of the
   * triangles.
   */
  vtkSetMacro(Decimation, vtkTypeBool);
  vtkGetMacro(Decimation, vtkTypeBool);
  vtkBooleanMacro(Decimation, vtkTypeBool);
  vtkSetClampMacro(TargetReduction, double, 0.0, 0.99);
  vtkGetMacro(TargetReduction, double);
  ///@}

  ///@{
  /**
   * Edges shorter than this fraction of the smallest voxel spacing are collapsed, shortest
   * first, unless that would change the topology or turn a triangle by more than 60 degrees
   * (default 0.1; 0 keeps every edge). Flying edges puts vertices within about 1e-3 voxel of
   * each other where the field passes near a voxel; their needle triangles stall the
   * stretch's Newton iterations. Moves the surface by at most half this length.
   */
  vtkSetClampMacro(MinimumEdgeLength, double, 0.0, 0.5);
  vtkGetMacro(MinimumEdgeLength, double);
  ///@}

  ///@{
  /**
   * Triangles with an angle above this (degrees; default 0 = off; else above 90 and below
   * 180) have their long edge flipped after the short-edge collapse, when the flip raises the
   * worse quality of the two triangles, makes no edge that exists and turns neither new
   * triangle by more than 30 degrees: the sliver caps of the isosurface, whose hinges snap in
   * the stretch. No point moves. Another value is an error that names the property.
   */
  vtkSetMacro(MaximumTriangleAngle, double);
  vtkGetMacro(MaximumTriangleAngle, double);
  ///@}

  ///@{
  /**
   * Tagged residual fluid (default off: the lumen is its air only, as before). On, the lumen
   * is its air plus the tagged fluid connected to it: voxels at or above TaggedFluidThreshold
   * (HU, default 200; tagged fluid is about 450 to 950 HU, soft tissue about +40) face-connected
   * to voxels within 3 voxels of the lumen's air, and the air-fluid level's partial-volume band
   * between the two (at most 3 voxels along an axis). The fluid's values are remapped so that
   * the tissue-fluid mid value (from the medians of the tissue and the fluid) falls on
   * IsoValue: the surface follows the wall under the fluid as under the air, not the air-fluid
   * level, and leaves no membrane there. The point array Tagged is 1 where the wall was under
   * fluid; the field data give the estimated values (TaggedFluidEstimatedHU) and the voxel
   * counts (TaggedFluidVoxels, LevelBandVoxels).
   */
  vtkSetMacro(TaggedFluid, vtkTypeBool);
  vtkGetMacro(TaggedFluid, vtkTypeBool);
  vtkBooleanMacro(TaggedFluid, vtkTypeBool);
  vtkSetMacro(TaggedFluidThreshold, double);
  vtkGetMacro(TaggedFluidThreshold, double);
  ///@}

  ///@{
  /**
   * Fill the tissue islands inside the lumen (default on): every connected piece of
   * non-lumen voxels but the largest (the body's tissue, with the colon wall, its folds and
   * polyps) becomes lumen, so that a rectal catheter, or debris, floating in the lumen is not
   * part of the surface. A catheter that touches the wall is part of the body and stays.
   * The field data LumenIslandVoxels counts the voxels filled.
   */
  vtkSetMacro(FillLumenIslands, vtkTypeBool);
  vtkGetMacro(FillLumenIslands, vtkTypeBool);
  vtkBooleanMacro(FillLumenIslands, vtkTypeBool);
  ///@}

  /// Values of Segments.
  enum SegmentsMode
  {
    SEGMENTS_LARGEST = 0,
    SEGMENTS_ALL = 1
  };

  ///@{
  /**
   * Which air components become surface. SEGMENTS_LARGEST (0, default): one component, by
   * the one-component rule (SeedPoint, else the largest away from the box's edges), as
   * before. SEGMENTS_ALL (1): every component that is a colon segment by the size and shape
   * rules (foldremoval::ClassifyColonSegments: off the box's edges, at least
   * MinimumSegmentVolume ml, at least MinimumSegmentLength mm along its own axis, a radius
   * between MinimumSegmentRadius and MaximumSegmentRadius mm), each contoured on its own,
   * ordered along the colon (from the segment end lowest in world z), with the point and cell
   * array SegmentId (0.. in that order) and the field data SegmentVolume (ml),
   * SegmentAxisLength (mm) and AirComponents (each component and the rule that excluded it).
   * A volume with no colon segment is an error listing every component and its rule.
   * UseSeedPoint applies to SEGMENTS_LARGEST only.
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
  vtkColonLumenSurface();
  ~vtkColonLumenSurface() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double IsoValue = -500.0;
  vtkTypeBool UseSeedPoint = 0;
  double SeedPoint[3] = { 0.0, 0.0, 0.0 };
  vtkTypeBool Smoothing = 0;
  int SmoothingIterations = 10;
  double SmoothingPassBand = 0.1;
  vtkTypeBool Decimation = 0;
  double TargetReduction = 0.5;
  double MinimumEdgeLength = 0.1;
  double MaximumTriangleAngle = 0.0;
  vtkTypeBool TaggedFluid = 0;
  double TaggedFluidThreshold = 200.0;
  vtkTypeBool FillLumenIslands = 1;
  int Segments = SEGMENTS_LARGEST;
  double MinimumSegmentVolume = 2.0;
  double MinimumSegmentLength = 20.0;
  double MinimumSegmentRadius = 7.0;
  double MaximumSegmentRadius = 40.0;

private:
  vtkColonLumenSurface(const vtkColonLumenSurface&) = delete;
  void operator=(const vtkColonLumenSurface&) = delete;
};

#endif
