/**
 * @class   vtkFoldMetrics
 * @brief   Curvature of a surface, and the height, curvature, widths and diameter of its
 *          folds and polyps, before and after stretching (paper section 3).
 *
 * Input port 0 (Input): the triangulated surface to measure, e.g. after stretching.
 * Input port 1 (Reference, optional): the surface before stretching, with the same points
 * in the same order (what the stretch filter started from). With the Input alone, one
 * surface is measured.
 *
 * Features are groups of points, chosen by FeatureSource:
 * - LABEL_AND_TYPE_ARRAYS (default): the integer point array chosen as input array 0 holds
 *   a feature id per point (0 wall, > 0 one feature; default "FeatureId") and input array 1
 *   a type (1 fold, 2 polyp; default "FeatureType"), as the phantoms write them.
 * - LABEL_ARRAY_ONLY: for real data. Input array 0 is any integer point array; every point
 *   with a nonzero value belongs to a feature, each distinct value being one feature (a 0/1
 *   array is one feature with id 1), all of type DefaultFeatureType. A ParaView selection
 *   becomes such an array with Extract Selection and Preserve Topology on: its output is
 *   the same surface (same points, same order) with the point array vtkInsidedness (signed
 *   char, 1 on the selected points, 0 elsewhere).
 * - AUTOMATIC_DETECTION: folds and polyps found on the Reference when it is connected (folds
 *   are there before stretching), otherwise on the Input, and measured with the same point
 *   ids on both. On a flattened or stretched sheet (foldremoval::IsDetectableSheet) with
 *   SheetDetection on, by foldremoval::DetectSheetFeatures: folds as ridges across the axis,
 *   one per fold, and polyps as caps (see SheetDetection below). Otherwise by
 *   foldremoval::DetectFeatures: folds ridge-like (shape index in [FoldMinimumShapeIndex,
 *   FoldMaximumShapeIndex), curvedness at least FoldMinimumCurvedness) and polyps cap-like
 *   (shape index at least PolypMinimumShapeIndex, curvedness at least
 *   PolypMinimumCurvedness). The labels are added to output 0 as DetectedFeatureId and
 *   DetectedFeatureType.
 * - CURVATURE_ONLY: no features; output 0 gets the curvature arrays, the table no rows.
 * When the label (or type) array is not a point array of the Input but one of the
 * Reference, it is read from the Reference.
 *
 * Output port 0 (vtkPolyData): the Input with the point arrays (double, of the Input
 * surface): MeanCurvature, GaussianCurvature (1/mm^2), MaxPrincipalCurvature,
 * MinPrincipalCurvature (1/mm), ShapeIndex (Koenderink, [-1, 1]), Curvedness (1/mm), all from
 * a local polynomial fit of degree FitDegree over the points within CurvatureRadius (mm)
 * along the mesh (foldremoval::ComputeSurfaceCurvature); curvature is positive where the
 * surface bulges towards its normal (the triangles' counter-clockwise side). And
 * HeightAboveBase (mm): for points of a feature, their distance from the base surface
 * fitted to the ring of wall points within BaseRingWidth (mm) around the feature, positive
 * on the side the feature bulges to; 0 on the wall.
 *
 * Output port 1 (vtkTable): one row per feature, ascending id, with the columns FeatureId,
 * FeatureType (0 when untyped), NumberOfPoints, then for each measure M of
 * Height (mm; a polyp's highest point, a fold's crest height: the FoldHeightPercentile-th
 * percentile of its 1 mm columns' highest points across the axis), MaxCurvature (1/mm; the largest
 * convex principal curvature over the feature's interior, with a Reference the points interior
 * on both surfaces: a fold's crest, a polyp's cap),
 * WidthAlongAxis and WidthAcrossAxis (mm; extent of the feature along the stretch axis projected
 * into the base plane, and across it in that plane) and Diameter (mm; largest distance between two
 * of its points in the base plane: a polyp's base diameter, a fold's length) the columns
 * MBefore_<unit> (the Reference), MAfter_<unit> (the Input) and MChange_percent (100 (after -
 * before) / |before|, NaN when before is 0), e.g. HeightBefore_mm, HeightAfter_mm,
 * HeightChange_percent, MaxCurvatureAfter_per_mm. Without a Reference only the After
 * columns are there (no invented before values). Last, CurvatureFromInterior: 1 when each
 * maximum curvature came from points whose fit saw only the feature itself, 0 when the
 * feature is narrower than two curvature radii and all its points were used, and
 * MeasuredAcrossCut: 1 when the feature was measured on the sheet rolled across its cut (see
 * JoinCutEdges). Then the polyps' intrinsic measures, taken on the polyp itself (NaN for
 * folds): RimPlaneWidth, RimDiameter, RimPlaneHeight, GeodesicDiameter (mm) and PolypArea
 * (mm2), each as the measures above, and ApexPointId: the Input's point id of the polyp's apex,
 * its point farthest from its rim plane (-1 for folds). From the sheet
 * detector also CircumferentialFraction (a fold's share of the circumference; NaN for polyps)
 * and IsFullRing (1 full ring, 0 partial fold, -1 polyp). The table's field data string
 * Detector says where the features came from: "labels", "sheet" or "shape index".
 * Definitions: foldremoval::ComputeFeatureMetrics (Filters/Core/FeatureMetrics.h).
 *
 * Vertex and line cells are ignored (passed to the output); the surface must otherwise be
 * triangles: quads, other polygons and triangle strips are refused (apply Triangulate first).
 *
 * Progress is reported during the curvature fits, which also check for abort (an aborted
 * run leaves empty outputs).
 *
 * In a parallel run the first process gathers the pieces of Input and Reference (see
 * FoldRemovalParallel.h) and measures the whole surfaces; the other processes' outputs are
 * empty.
 *
 * @warning Errors (vtkErrorMacro naming the problem and its fix, empty outputs): an empty
 * Input or Reference, non-triangle cells, a Reference with another number of points, a
 * missing, non-integer or multi-component label or type array, a feature with fewer than 3
 * points, a feature without wall around it, a stretch axis that is zero or normal to the
 * surface, out-of-range radii or detector thresholds.
 *
 * @sa vtkFoldPhantomSource vtkCurvatures
 */
#ifndef vtkFoldMetrics_h
#define vtkFoldMetrics_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkFoldMetrics : public vtkPolyDataAlgorithm
{
public:
  static vtkFoldMetrics* New();
  vtkTypeMacro(vtkFoldMetrics, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum FeatureSourceType
  {
    LABEL_AND_TYPE_ARRAYS = 0,
    LABEL_ARRAY_ONLY = 1,
    AUTOMATIC_DETECTION = 2,
    CURVATURE_ONLY = 3
  };

  enum FeatureTypeValue
  {
    FOLD = 1,
    POLYP = 2
  };

  enum BaseSurfaceType
  {
    PLANE = 0,
    QUADRIC = 1
  };

  /**
   * Connects the surface before stretching to input port 1 (optional).
   */
  void SetReferenceConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

  ///@{
  /**
   * Where the features come from (see the class comment). Default LABEL_AND_TYPE_ARRAYS.
   * The label array is input array 0 and the type array input array 1
   * (SetInputArrayToProcess; defaults "FeatureId" and "FeatureType", point arrays).
   */
  vtkSetClampMacro(FeatureSource, int, LABEL_AND_TYPE_ARRAYS, CURVATURE_ONLY);
  vtkGetMacro(FeatureSource, int);
  ///@}

  ///@{
  /**
   * The type of every feature with LABEL_ARRAY_ONLY: FOLD (1) or POLYP (2, default). It
   * decides the base ring: a fold is measured from the wall (label 0) around it, a polyp
   * from the wall and any fold around it.
   */
  vtkSetClampMacro(DefaultFeatureType, int, FOLD, POLYP);
  vtkGetMacro(DefaultFeatureType, int);
  ///@}

  ///@{
  /**
   * Radius of the curvature fit's neighbourhood in mm (default 1.5, a few mesh spacings;
   * larger smooths noise but biases curvature, by about +0.17 (radius / r)^2 on a sphere of
   * radius r with degrees 2 and 3) and the degree of the fitted height polynomial, 2 to 4
   * (default 3; 4 removes most of that bias but overshoots next to creases).
   */
  vtkSetMacro(CurvatureRadius, double);
  vtkGetMacro(CurvatureRadius, double);
  vtkSetClampMacro(FitDegree, int, 2, 4);
  vtkGetMacro(FitDegree, int);
  ///@}

  ///@{
  /**
   * Direction the surface is stretched in (need not be unit length; default 1 0 0). Widths
   * are measured along it and across it within each feature's base plane.
   */
  vtkSetVector3Macro(StretchAxis, double);
  vtkGetVector3Macro(StretchAxis, double);
  ///@}

  ///@{
  /**
   * Width in mm, along the mesh, of the ring of surrounding points each feature's base
   * surface is fitted to (default 2), and the base model: PLANE or QUADRIC (default; a
   * least-squares quadric height function, so a polyp on a fold is measured from the fold,
   * where the ring surrounds the feature; beside a fold spanning the sheet a fit under each
   * point, linear along the axis and quadratic across it: see foldremoval::FeatureMetrics).
   */
  vtkSetMacro(BaseRingWidth, double);
  vtkGetMacro(BaseRingWidth, double);
  vtkSetClampMacro(BaseSurface, int, PLANE, QUADRIC);
  vtkGetMacro(BaseSurface, int);
  ///@}

  ///@{
  /**
   * A fold's height is this percentile (default 90) of its column crests: the highest point
   * of each 1 mm column of the fold across the stretch axis (along the fold). 100 is the
   * fold's highest point. A lower value keeps a few columns that stand up (the membrane
   * beside a rigid polyp at a sheet's edge) from deciding the fold's height. Polyps keep
   * their highest point.
   */
  vtkSetClampMacro(FoldHeightPercentile, double, 0.0, 100.0);
  vtkGetMacro(FoldHeightPercentile, double);
  ///@}

  ///@{
  /**
   * JoinCutEdges (default off; a stretched sheet's two cut edges can drift millimetres apart,
   * see Documentation/Design/Metrics.md, "Features across the cut"): on a sheet that Colon Flatten
   * cut open, whose point array OriginalCoordinates gives each point's place on the tube, the two
   * copies of every cut vertex (mesh-boundary points with identical OriginalCoordinates, taken from
   * the Reference when connected, else from the Input) are one point, and a feature that the cut
   * divides into pieces on the sheet's two long edges is measured whole, on the sheet rolled across
   * its cut (foldremoval::RollAcrossCut; MeasuredAcrossCut 1 in the table). Without that
   * array, or off, every feature is measured on the sheet as it is.
   */
  vtkSetMacro(JoinCutEdges, vtkTypeBool);
  vtkGetMacro(JoinCutEdges, vtkTypeBool);
  vtkBooleanMacro(JoinCutEdges, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Thresholds of AUTOMATIC_DETECTION (defaults those of foldremoval::
   * FeatureDetectionOptions). Shape index: folds in [FoldMinimumShapeIndex (0.375),
   * FoldMaximumShapeIndex (0.8)), polyps at least PolypMinimumShapeIndex (0.8).
   * Curvedness (1/mm): folds at least FoldMinimumCurvedness (0.05), polyps at least
   * PolypMinimumCurvedness (0.15); a feature grows over neighbours down to GrowFraction
   * (0.5) of that. Features smaller than MinimumFoldPoints (50) / MinimumPolypPoints (10)
   * are dropped. FoldDilation / PolypDilation (mm along the mesh, default 0) grow each
   * detected feature into the wall: a detected fold is only its crest region (curvature
   * vanishes at a half-sine's foot), so its height is underestimated unless it is dilated by
   * about a quarter of the fold width. FeaturesBulgeAgainstNormals (default off): set it
   * when the normals point away from the side folds and polyps protrude to.
   */
  vtkSetClampMacro(FoldMinimumShapeIndex, double, -1.0, 1.0);
  vtkGetMacro(FoldMinimumShapeIndex, double);
  vtkSetClampMacro(FoldMaximumShapeIndex, double, -1.0, 1.0);
  vtkGetMacro(FoldMaximumShapeIndex, double);
  vtkSetClampMacro(PolypMinimumShapeIndex, double, -1.0, 1.0);
  vtkGetMacro(PolypMinimumShapeIndex, double);
  vtkSetMacro(FoldMinimumCurvedness, double);
  vtkGetMacro(FoldMinimumCurvedness, double);
  vtkSetMacro(PolypMinimumCurvedness, double);
  vtkGetMacro(PolypMinimumCurvedness, double);
  vtkSetMacro(GrowFraction, double);
  vtkGetMacro(GrowFraction, double);
  vtkSetMacro(FoldDilation, double);
  vtkGetMacro(FoldDilation, double);
  vtkSetMacro(PolypDilation, double);
  vtkGetMacro(PolypDilation, double);
  vtkSetMacro(MinimumFoldPoints, int);
  vtkGetMacro(MinimumFoldPoints, int);
  vtkSetMacro(MinimumPolypPoints, int);
  vtkGetMacro(MinimumPolypPoints, int);
  vtkSetMacro(FeaturesBulgeAgainstNormals, vtkTypeBool);
  vtkGetMacro(FeaturesBulgeAgainstNormals, vtkTypeBool);
  vtkBooleanMacro(FeaturesBulgeAgainstNormals, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Sheet detection (AUTOMATIC_DETECTION on a flattened or stretched sheet; defaults those of
   * foldremoval::SheetDetectionOptions). With SheetDetection on (default) and a surface that
   * is a sheet (foldremoval::IsDetectableSheet), folds are found as ridges across the stretch
   * axis on the height field above a base (the grey opening along the axis over
   * MaximumFoldWidth, default 25 mm), at least MinimumFoldHeight (1.5 mm) high; a fold around
   * at least FullRingFraction (0.85) of the circumference is a full ring. Polyps are caps at
   * least MinimumPolypHeight (1.5 mm) above the fold part and at most MaximumPolypDiameter
   * (12 mm) across. On any other surface, or with SheetDetection off, the shape-index
   * detector above labels the features. Each error names the property and its range.
   */
  vtkSetMacro(SheetDetection, vtkTypeBool);
  vtkGetMacro(SheetDetection, vtkTypeBool);
  vtkBooleanMacro(SheetDetection, vtkTypeBool);
  vtkSetMacro(MaximumFoldWidth, double);
  vtkGetMacro(MaximumFoldWidth, double);
  vtkSetMacro(MinimumFoldHeight, double);
  vtkGetMacro(MinimumFoldHeight, double);
  vtkSetMacro(FullRingFraction, double);
  vtkGetMacro(FullRingFraction, double);
  vtkSetMacro(MinimumPolypHeight, double);
  vtkGetMacro(MinimumPolypHeight, double);
  vtkSetMacro(MaximumPolypDiameter, double);
  vtkGetMacro(MaximumPolypDiameter, double);
  ///@}

protected:
  vtkFoldMetrics();
  ~vtkFoldMetrics() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int FeatureSource = LABEL_AND_TYPE_ARRAYS;
  int DefaultFeatureType = POLYP;
  double CurvatureRadius;
  int FitDegree;
  double StretchAxis[3] = { 1.0, 0.0, 0.0 };
  double BaseRingWidth;
  int BaseSurface = QUADRIC;
  double FoldHeightPercentile;
  vtkTypeBool JoinCutEdges = 0;
  // Detector thresholds: initialised from foldremoval::FeatureDetectionOptions.
  double FoldMinimumShapeIndex;
  double FoldMaximumShapeIndex;
  double PolypMinimumShapeIndex;
  double FoldMinimumCurvedness;
  double PolypMinimumCurvedness;
  double GrowFraction;
  double FoldDilation;
  double PolypDilation;
  int MinimumFoldPoints;
  int MinimumPolypPoints;
  vtkTypeBool FeaturesBulgeAgainstNormals;
  // Sheet detector: initialised from foldremoval::SheetDetectionOptions.
  vtkTypeBool SheetDetection = 1;
  double MaximumFoldWidth;
  double MinimumFoldHeight;
  double FullRingFraction;
  double MinimumPolypHeight;
  double MaximumPolypDiameter;

private:
  vtkFoldMetrics(const vtkFoldMetrics&) = delete;
  void operator=(const vtkFoldMetrics&) = delete;
};

#endif
