/**
 * @class   vtkColonFlatten
 * @brief   Cuts the colon's lumen surface open along a line parallel to its centerline and
 *          lays it out as a sheet: x = arc length, y = around the circumference, z = height.
 *
 * Input port 0 ("Input"): the lumen surface (vtkPolyData, triangles only, open where the
 * colon segment ends), e.g. from vtkColonLumenSurface. Cells that are not triangles (quads,
 * polygons, strips, lines, vertices) are refused with an error: apply Triangulate first.
 * Input port 1 ("Centerline"): one polyline along the lumen's centre (e.g. vtkColonCenterline)
 * in the same coordinates; its point arrays ArcLength (mm) and the frame Tangent, Normal
 * (and Binormal; else Tangent x Normal) are used when present. Without a frame a
 * rotation-minimizing frame is computed (first Normal an arbitrary perpendicular), without
 * ArcLength the cumulative chord length. Several line cells are joined (vtkStripper) and
 * must form one polyline; a centerline without line cells is taken as its points in order.
 *
 * The work is done by foldremoval::FlattenTube (Filters/Core/Flatten.h). Each vertex P gets
 * tube coordinates: s, the arc length of the centerline point whose normal plane holds P (the
 * frames are interpolated along the segments, so s changes continuously also inside sharp
 * bends), rho = its distance from that point and
 * theta its angle from Normal towards Binormal. The sheet (mm):
 *   x = s,  y = phi * R_ref,  z = R_ref - rho,
 * phi = theta - CutAngle in [0, 2 pi), R_ref the reference radius (by default the median rho
 * of the vertices; with UseReferenceRadius, ReferenceRadius). Folds and polyps, which reach
 * into the lumen, stand up (+z); the plain wall lies near z = 0; the sheet is 2 pi R_ref wide.
 * Triangles straddling the cut are split at it, with the new vertices stored twice (at
 * y = 0 and at y = 2 pi R_ref), so the sheet has two clean long edges and no triangle spans
 * its width. Before the trim (below) every input vertex appears exactly once (a vertex lying
 * exactly on the cut twice), the input's vertices first and in their order, then the cut
 * vertices.
 *
 * Point arrays: every point array of the surface, floating-point ones interpolated along the
 * cut edges, integer and string ones (labels such as FeatureId, FeatureType) copied from the
 * nearer end, never interpolated; the input's Normals travel as an ordinary array (they are
 * the 3-D surface's normals). Then ArcLength (s, mm), Angle (phi, radians from the cut, 0 to
 * 2 pi), Radius (rho, mm), OriginalCoordinates (the vertex's 3-D position), AxialStretch
 * (sheet x per mm along the centerline's direction on the colon: 1 / (1 - kappa rho cos) on
 * a bend, above 1 on its inner side), CircumferentialStretch (R_ref / rho) and LumenPointId
 * (vtkIdType: the id of the Input point the vertex came from, the nearer end of a cut edge;
 * Map To Colon and selections by value relate the sheet to the surface with it), which
 * replace input arrays of the same names. Input cell arrays are not carried; the sheet's
 * cell arrays FoldedOver and Overhang (0/1) mark the triangles counted below.
 * Where the centerline's normal planes would cross inside the surface (a kink of a computed
 * centerline, or a bend tighter than the lumen is wide) the planes are tilted first
 * (curvature-limited, Flatten.h), so the map stays one-to-one.
 * Field data: FoldedTriangles (sheet triangles the map folds over: the sheet normal against
 * the surface normal carried through the map's Jacobian, or the normal planes crossing
 * between the corners; zero when the map is one-to-one), OverhangingTriangles (a faithful
 * image, but not a height field over (x, y): the flanks of polyps, balls centred on the
 * wall, curve back over their base), DegenerateTriangles (zero sheet area),
 * RegularisedCenterlineSamples, MaximumPlaneTilt (deg), SweepRatio and SweepRatioUsed (the
 * largest rho_max |dT| / |dC| of the given and of the tilted planes; the map folds at 1),
 * CutTriangles, CutVertices, DuplicatedVertices, BoundaryLoops, ReferenceRadius (mm),
 * SheetWidth (mm), and the distortion statistics AreaRatio (sheet / 3-D triangle area) and
 * EdgeLengthRatio (sheet / 3-D edge length), each with the components Mean,
 * StandardDeviation, Minimum, Maximum, Median, Percentile5, Percentile95.
 *
 * Trim Ends (TrimEnds, on by default): the sheet's ragged ends (where the open ends of the
 * surface cross the centerline's normal planes obliquely, part of the circumference is
 * missing) are cut off, so that the stretch's end bands clamp the whole width. Kept is the
 * arc-length range over which the full circumference is present, less TrimMargin (mm) at each
 * end: the triangles whose three corners lie in it, their points (in order) with all their
 * arrays, and the triangles' cell arrays (foldremoval::TrimSheetEnds, FlattenTrim.h). The
 * field data TrimStart and TrimEnd (mm) give the range; the counts and statistics below
 * describe the whole map, before the trim. Without TrimEnds the whole sheet is output.
 *
 * In a parallel run the first process gathers the pieces of both inputs (see
 * FoldRemovalParallel.h) and flattens the whole surface; the other processes' outputs are
 * empty.
 *
 * @warning Errors (named with their fix, empty output): a missing or empty surface or
 * centerline, non-triangle cells, a centerline with fewer than two points or repeated
 * points, or several separate polylines, a closed surface (a sphere, capped ends), a
 * surface that is not a tube around the centerline (a flat sheet, or a centerline far from
 * or outside the surface); with TrimEnds, a sheet with less than 10 mm of full
 * circumference between its ends (after TrimMargin) or without two open ends.
 *
 * @sa vtkColonCenterline vtkColonLumenSurface
 */
#ifndef vtkColonFlatten_h
#define vtkColonFlatten_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkColonFlatten : public vtkPolyDataAlgorithm
{
public:
  static vtkColonFlatten* New();
  vtkTypeMacro(vtkColonFlatten, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * The centerline polyline (input port 1). Same as SetInputConnection(1, output).
   */
  void SetCenterlineConnection(vtkAlgorithmOutput* output);

  ///@{
  /**
   * Where the tube is cut open: the angle around the centerline, from the frame's Normal
   * towards its Binormal, in degrees (default 0, range -360 to 360).
   */
  vtkSetClampMacro(CutAngle, double, -360.0, 360.0);
  vtkGetMacro(CutAngle, double);
  ///@}

  ///@{
  /**
   * The reference radius R_ref (mm) at which the circumference is laid out without
   * stretching, and z = 0: with UseReferenceRadius off (default) the median distance of the
   * surface's vertices from the centerline (the typical lumen radius); on, ReferenceRadius
   * (default 10 mm).
   */
  vtkSetMacro(UseReferenceRadius, vtkTypeBool);
  vtkGetMacro(UseReferenceRadius, vtkTypeBool);
  vtkBooleanMacro(UseReferenceRadius, vtkTypeBool);
  vtkSetClampMacro(ReferenceRadius, double, 0.01, 10000.0);
  vtkGetMacro(ReferenceRadius, double);
  ///@}

  ///@{
  /**
   * How the circumference is laid out across the sheet. 0, Radial (default), or 1, Local
   * Frame: on and
   * around each cap (a polyp-like bump: an apex that drops by 1 mm in every direction within
   * FrameRadius, mm, default 6) y is arc length at the point's own radius from the apex's
   * angle, so a polyp keeps its 3-D width where it stands high on a fold; elsewhere, and on
   * the plain wall and full-ring folds everywhere, it is Radial (the paper's y = phi R_ref,
   * z = R_ref - rho, which widens what stands above the wall by R_ref / rho). Heights are the
   * same in both. Other values, or a frame radius that is not positive or above 1000 mm, are
   * an error.
   */
  vtkSetMacro(CircumferentialMap, int);
  vtkGetMacro(CircumferentialMap, int);
  vtkSetMacro(FrameRadius, double);
  vtkGetMacro(FrameRadius, double);
  ///@}

  ///@{
  /**
   * Trim the sheet's ragged ends (default on): keep only the arc-length range over which the
   * sheet has its full circumference, less TrimMargin (mm, default 1, range 0 to 1000) at
   * each end. Off: the whole sheet, every input vertex included.
   */
  vtkSetMacro(TrimEnds, vtkTypeBool);
  vtkGetMacro(TrimEnds, vtkTypeBool);
  vtkBooleanMacro(TrimEnds, vtkTypeBool);
  vtkSetClampMacro(TrimMargin, double, 0.0, 1000.0);
  vtkGetMacro(TrimMargin, double);
  ///@}

  ///@{
  /**
   * Colon segments (inputs carrying the cell array SegmentId, from Colon Lumen Surface and
   * Colon Centerline with Segments All colon segments): which one to flatten. -1 (default):
   * every segment, each flattened on its own with its own line, the sheets appended with the
   * point and cell array SegmentId and laid one after the other along x at each segment's
   * start along the colon (the centerline's SegmentStart; field data SegmentSheetOffset,
   * SegmentTrimStart, SegmentTrimEnd, SegmentClosedEndFraction). k >= 0: segment k alone, x
   * its own arc length, with that sheet's field data as for one tube: what Quasistatic
   * Stretch needs, which clamps a sheet's two ends and so takes one segment. A segment's end
   * that closes over its line (a collapse) is opened where the lumen's radius is a tenth of its
   * typical one, else a quarter, else half, as deep as the tube can then be cut; field data
   * ClosedEndFraction (0: no end was closed). LumenPointId refers to the whole Input
   * surface. Inputs without SegmentId are one tube, as before (Segment must then be -1).
   */
  vtkSetClampMacro(Segment, int, -1, 100000);
  vtkGetMacro(Segment, int);
  ///@}

protected:
  vtkColonFlatten();
  ~vtkColonFlatten() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double CutAngle = 0.0;
  vtkTypeBool UseReferenceRadius = 0;
  double ReferenceRadius = 10.0;
  vtkTypeBool TrimEnds = 1;
  double TrimMargin = 1.0;
  int CircumferentialMap = 0;
  double FrameRadius = 6.0;
  int Segment = -1;

  /// Inputs with SegmentId: the segment (or all of them) flattened; false after an error.
  bool FlattenSegments(vtkPolyData* surface, vtkPolyData* line, vtkPolyData* output);

private:
  vtkColonFlatten(const vtkColonFlatten&) = delete;
  void operator=(const vtkColonFlatten&) = delete;
};

#endif
