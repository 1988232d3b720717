/**
 * @file FeatureMetrics.h
 * @brief Fold and polyp measurements before and after stretching (paper section 3), and an
 * automatic fold / polyp detector for unlabeled surfaces, VTK-free.
 *
 * Features are given per point: FeatureId (0 = wall, > 0 = one feature) and FeatureType
 * (1 fold, 2 polyp), as the phantoms write them. Every measure is taken on each surface on its
 * own (after, and the reference before when given, which must have the same points in the
 * same order), so a sheet that moves or tilts as a whole does not change a feature's numbers.
 *
 * Definitions, per feature:
 * - Base surface: fitted by least squares to the ring of surrounding points within
 *   BaseRingWidth (mm, along mesh edges) of the feature. Which points count as surroundings:
 *   for a fold the wall (id 0); for a polyp the wall and folds, so a polyp on a fold is
 *   measured from the fold around it; without types, every point not in the feature. The
 *   base's frame is the ring's principal plane (u along the stretch axis, v across it, w the
 *   normal, oriented like the surface normals of the ring). BaseSurfaceModel::Plane: that
 *   plane. BaseSurfaceModel::Quadric (default): a quadric height function w(u, v) when the
 *   ring surrounds the feature: along each of four in-plane directions (the stretch axis,
 *   across it and the two diagonals) the ring must reach beyond the feature's extent on both
 *   ends by a quarter of BaseRingWidth. Otherwise (the two strips beside a full-width fold,
 *   a feature along the border) a local fit under each point: w = a + b du + c dv + d dv^2
 *   over the ring points within 4 BaseRingWidth of the point across the axis (du, dv their
 *   offsets from it), linear along the axis and quadratic across it; the point's height is
 *   taken along that surface's normal. Two strips leave a quadric's curvature across the gap
 *   to a short lever arm, but they pin the base down along the fold, where a stretched CT
 *   sheet bows across its width. Where a window has no ring point on one side of the point
 *   along the axis, the plane gives its height. FeatureShape::Base reports which fit was used.
 * - Point height: distance along the base normal from the base to the point, signed so that
 *   the feature's farthest point is positive (the feature's bulge side). Height (mm) of a
 *   polyp or an untyped feature: the maximum point height. Height of a fold: its crest
 *   height along the fold, robust to a few points. The fold's points fall into columns
 *   FoldColumnWidth (1 mm) wide across the stretch axis in the base plane (the fold's
 *   length: around the circumference on a flattened colon); each column's crest is its
 *   highest point height; the height is the FoldHeightPercentile-th percentile (90) of the
 *   column crests, interpolated linearly between them (100 gives the highest point). So a
 *   few columns that stand up, such as the membrane beside a rigid polyp at a sheet's free
 *   edge after a stretch, do not decide it; a fold of even height keeps its crest height
 *   (within the crests' noise). A column is counted from the fold's first point across the
 *   axis; with a reference (or columnsOf, see ComputeFeatureMetrics) the columns are the
 *   reference's on both surfaces, so each column holds the same points before and after.
 *   PointHeight (output per point): the signed point height for points of a feature,
 *   measured from their own feature's base; 0 on the wall.
 * - Maximum curvature (1/mm): maximum, over the feature's interior points, of the larger
 *   principal curvature measured towards the bulge side (SurfaceCurvature's MaxPrincipal when
 *   the feature bulges towards the normals, minus MinPrincipal when it bulges against them).
 *   That is the crest curvature of a fold and the cap curvature of a polyp, whatever the mesh
 *   orientation; the concave crease where a feature meets the wall never counts. Interior
 *   points are those with only the feature's own points, and no mesh-boundary point, both
 *   within the curvature radius (over edges, whatever their normals: a polyp's steep rim,
 *   which the curvature fit drops, still counts) and within as many edge hops as the radius
 *   spans median edges (rounded up). Hops do not lengthen when a stretch lengthens edges, so
 *   a point next to the wall, another feature (a polyp on a fold) or the border stays
 *   excluded after stretching too. With a reference, only points interior on both surfaces
 *   count. When a feature has none (it is narrower than two curvature radii, or lies along the
 *   border), all its points are used and CurvatureFromInterior is false. Note: a stretched
 *   membrane also bends around a rigid polyp several millimetres beyond its rim, and that
 *   genuine curvature is part of the fold.
 * - Supported maximum curvature (1/mm): the largest convex curvature that two of those counted
 *   points joined by a mesh edge both reach (the maximum over their edges of the smaller of the
 *   two curvatures; the maximum itself when no two of them share an edge). On a mesh whose
 *   edges are not much shorter than the curvature radius (the main job's sheets: edges of
 *   0.8-0.9 mm against a radius of 1.5 mm, 7-10 points in a fit) the fit at a single point can
 *   nearly interpolate its few neighbours, and the maximum is then often one point's value,
 *   about twice its neighbours' on an untouched polyp top, which a small move of those
 *   neighbours changes a lot. A cap, a ridge or a crease spans more than one point and keeps
 *   its value here; one point alone does not decide it. Measured for every feature (folds too).
 * - Width along / across the stretch axis (mm): extent of the feature's points projected on
 *   the stretch axis projected into the base plane, and on the in-plane perpendicular.
 * - Diameter (mm): largest distance between two of the feature's points projected into the
 *   base plane (for a polyp its base diameter; for a fold its length).
 * - Change percent: 100 (after - before) / |before|; NaN when before is exactly 0 (undefined).
 *
 * Intrinsic measures, of polyps only (NaN for folds and untyped features): taken on the polyp
 * itself, without the base surface, so a base that tilts as a fold unrolls under a polyp on
 * its side does not change them, and a rigid motion of the polyp leaves them unchanged.
 * - Rim: the polyp's points that have an edge to a point outside the polyp or lie on the mesh
 *   boundary. Rim plane: the least-squares plane of the rim points (through their centroid,
 *   normal their principal axis of least spread), the normal oriented towards the polyp's
 *   point farthest from the plane (the apex). Undefined (the rim-plane measures and the
 *   geodesic diameter NaN) when the rim has fewer than 3 points or lies on a line.
 * - RimPlaneWidth (mm): extent of the polyp's points along the stretch axis projected into
 *   the rim plane (NaN when the axis is within 0.06 degrees of the rim plane's normal).
 * - RimDiameter (mm): the rim's mean diameter, 2 sqrt(mean squared distance of the rim points
 *   from their centroid, within the plane); 2r for a circular rim of radius r.
 * - RimPlaneHeight (mm): the apex's distance from the rim plane. ApexPoint: the apex's point
 *   id, the polyp's own tip whatever the tilt of the wall under it (a polyp on a fold's side).
 * - GeodesicDiameter (mm): the mean geodesic diameter across the apex, twice the mean over
 *   the rim points of the geodesic distance from the apex to the rim point over the polyp's
 *   own edges and triangles (rim points the apex cannot reach are left out); pi r for a
 *   hemisphere of radius r. Distances: Dijkstra along edges, each also updated across the
 *   triangles unfolded into the plane (as fast marching does), so that paths cross triangles
 *   instead of zigzagging along edges, which made them 4 % longer.
 * - SurfaceArea (mm^2): the summed area of the triangles whose three points are the polyp's.
 *
 * Features across the cut (options.Cut given; Fold Metrics' Join Cut Edges): a feature
 * whose points form fewer pieces over edges on the sheet rolled across its cut (SheetCut.h)
 * than on the sheet itself, such as a polyp or a partial fold that the cut divides into two
 * pieces on the sheet's two long edges, is measured, every measure of it, on the rolled
 * sheet(s) (its curvature computed there), where it is whole and away from the border. The
 * decision is made on the reference when there is one, or taken from columnsOf, so that both
 * surfaces measure a feature on the same kind of sheet. A full-ring fold is one piece on
 * both and is measured on the sheet. The output curvature is the sheet's. The cut's points
 * still count as border for the maximum curvature's interior points: a stretch treats the
 * cut as two free edges, which do not stay joined (on the Colon CT Phantom the two copies of
 * a cut vertex drift up to 0.11 mm apart), so the rolled stretched sheet is not smooth there.
 *
 * @sa Documentation/Design/Metrics.md (why the base surfaces and interior points are chosen as
 * they are, and the measures' accuracy).
 */
#ifndef FoldRemoval_FeatureMetrics_h
#define FoldRemoval_FeatureMetrics_h

#include "SheetCut.h"
#include "SurfaceCurvature.h"
#include "TriangleMesh.h"

#include <limits>
#include <vector>

namespace foldremoval
{

/// Values of the FeatureType point array.
enum class FeatureKind : int
{
  Wall = 0,
  Fold = 1,
  Polyp = 2
};

enum class BaseSurfaceModel : int
{
  Plane = 0,
  Quadric = 1 ///< a plane unless the ring surrounds the feature (see the file comment)
};

/// The base surface a feature was measured from.
enum class BaseFit : int
{
  Plane = 0,
  Quadric = 1,
  LocalAlongFeature =
    2 ///< a local fit under each point, along a feature the ring does not surround
};

struct FeatureMetricsOptions
{
  Eigen::Vector3d StretchAxis = Eigen::Vector3d::UnitX(); ///< normalised internally
  SurfaceCurvatureOptions Curvature; ///< Curvature.Radius is the curvature radius, mm
  double BaseRingWidth = 2.0;        ///< width of the ring the base is fitted to, mm
  BaseSurfaceModel BaseModel = BaseSurfaceModel::Quadric;
  Eigen::Index MinimumFeaturePoints = 3;
  double FoldHeightPercentile = 90.0; ///< of a fold's column crests, in [0, 100]
  double FoldColumnWidth = 1.0;       ///< width of a fold's columns across the axis, mm
  /// The two copies of each cut vertex of a flattened sheet (FindCutPairs); empty: no cut.
  /// A feature the cut divides is measured on the sheet rolled across its cut (see the file
  /// comment, "Features across the cut").
  CutPairs Cut;
};

/// The measures of one feature on one surface (see the file comment for definitions).
struct FeatureShape
{
  double Height = 0.0;                    ///< mm
  double MaximumCurvature = 0.0;          ///< 1/mm
  double SupportedMaximumCurvature = 0.0; ///< 1/mm (see the file comment)
  double WidthAlongAxis = 0.0;            ///< mm
  double WidthAcrossAxis = 0.0;           ///< mm
  double Diameter = 0.0;                  ///< mm
  Eigen::Index NumberOfBasePoints = 0;
  Eigen::Index NumberOfCurvaturePoints = 0; ///< points the maximum curvature was taken over
  BaseFit Base = BaseFit::Plane;            ///< the base surface used (see the file comment)
  bool CurvatureFromInterior = true;
  // Polyps only, NaN otherwise (see the file comment).
  double RimPlaneWidth = std::numeric_limits<double>::quiet_NaN();    ///< mm
  double RimDiameter = std::numeric_limits<double>::quiet_NaN();      ///< mm
  double RimPlaneHeight = std::numeric_limits<double>::quiet_NaN();   ///< mm
  double GeodesicDiameter = std::numeric_limits<double>::quiet_NaN(); ///< mm
  double SurfaceArea = std::numeric_limits<double>::quiet_NaN();      ///< mm^2
  Eigen::Index NumberOfRimPoints = 0;
  Eigen::Index ApexPoint = -1; ///< the apex's point id (the rim-plane measures'); -1: undefined
};

struct FeatureMeasurement
{
  int Id = 0;
  int Type = 0; ///< FeatureKind, 0 when no types were given
  Eigen::Index NumberOfPoints = 0;
  FeatureShape After;
  bool HasReference = false;
  FeatureShape Before;        ///< when HasReference
  FeatureShape ChangePercent; ///< when HasReference; only the eleven measures are set
  /// A fold's column of each of its points (ascending point ids) that its height was measured
  /// over (the reference's when there is one); empty for other features.
  std::vector<long long> FoldColumns;
  /// Whether it was measured on the sheet rolled across its cut (see the file comment).
  bool MeasuredAcrossCut = false;
};

struct FeatureMetricsResult
{
  std::vector<FeatureMeasurement> Features; ///< ascending Id
  SurfaceCurvatureResult Curvature;         ///< of the (after) surface
  Eigen::VectorXd PointHeight;              ///< of the (after) surface, mm
  bool Aborted = false;                     ///< the curvature's Progress callback said stop
};

/// 100 (after - before) / |before|; NaN when before == 0.
double PercentChange(double before, double after);

/// The change in percent (PercentChange) of each of the eleven measures (height, maximum
/// curvature, supported maximum curvature, the two widths, diameter, and the polyps' rim-plane
/// width, rim diameter, rim-plane height, geodesic diameter and surface area) from before to after.
FeatureShape PercentChanges(const FeatureShape& before, const FeatureShape& after);

/**
 * Measures every feature of surface (after) and, when reference is not null, of the
 * reference (before) with the same labels. featureTypes may be empty (untyped features).
 * surfaceCurvature, when given, must be ComputeSurfaceCurvature(surface, options.Curvature)
 * (lets a caller reuse the curvature it already computed, e.g. for detection).
 * columnsOf, when given (and reference is null), is the result of measuring another surface
 * with the same points and labels, normally the reference on its own: each fold's columns are
 * taken from it, so that a column holds the same points on both surfaces (as with a
 * reference). Otherwise they come from the surface itself (from the reference, when given).
 * referenceCurvature, when given (with reference), must be ComputeSurfaceCurvature(*reference,
 * options.Curvature). Only a reference measured in the same call (not on its own and passed
 * as columnsOf) makes a maximum curvature come from the points interior on both surfaces.
 * Throws std::invalid_argument naming the problem and the fix: empty or invalid surface,
 * reference with another number of points, label or type arrays of the wrong length, negative
 * ids, a feature of mixed or unknown type, a feature with fewer than MinimumFeaturePoints
 * points, a feature without enough surrounding points for a base, a stretch axis that is zero
 * or perpendicular to the surface, a non-positive radius, ring width or fold column width, a
 * fold height percentile outside [0, 100], columnsOf with other features, cut pairs naming
 * points out of range, a point twice, or a point in two pairs.
 */
FeatureMetricsResult ComputeFeatureMetrics(const TriangleMesh& surface,
  const TriangleMesh* reference, const Eigen::VectorXi& featureIds,
  const Eigen::VectorXi& featureTypes, const FeatureMetricsOptions& options,
  const SurfaceCurvatureResult* surfaceCurvature = nullptr,
  const FeatureMetricsResult* columnsOf = nullptr,
  const SurfaceCurvatureResult* referenceCurvature = nullptr);

/**
 * Thresholds of the automatic detector. A point is fold-like when its shape index is in
 * [FoldMinimumShapeIndex, FoldMaximumShapeIndex) (ridge, +0.5) and polyp-like when it is at
 * least PolypMinimumShapeIndex (cap, +1). Hysteresis: a feature is a connected set of
 * like points whose curvedness is at least GrowFraction times the class's minimum curvedness,
 * containing at least one point at or above the minimum itself, with at least the minimum
 * number of points. Set FeaturesBulgeAgainstNormals when the surface normals point away from
 * the side the folds and polyps protrude to (it negates the shape index).
 * Dilation: curvature fades out towards a fold's foot (a half-sine's curvature is 0 there), so
 * a detected fold is its crest region and its base ring would sit on its own flanks, making
 * it look lower. FoldDilation / PolypDilation (mm, along edges) grow each detected feature
 * into the surrounding points (each point joins the nearest feature), so that the measures
 * see the whole feature: about a quarter of the fold width suits half-sine folds; polyps,
 * whose rim is a concave crease, need little or none.
 */
struct FeatureDetectionOptions
{
  double FoldMinimumShapeIndex = 0.375;
  double FoldMaximumShapeIndex = 0.8;
  double PolypMinimumShapeIndex = 0.8;
  double FoldMinimumCurvedness = 0.05;  ///< 1/mm
  double PolypMinimumCurvedness = 0.15; ///< 1/mm
  double GrowFraction = 0.5;            ///< in (0, 1]
  double FoldDilation = 0.0;            ///< mm
  double PolypDilation = 0.0;           ///< mm
  Eigen::Index MinimumFoldPoints = 50;
  Eigen::Index MinimumPolypPoints = 10;
  bool FeaturesBulgeAgainstNormals = false;
};

struct DetectedFeatures
{
  Eigen::VectorXi FeatureId;   ///< per point: 0 wall, 1..NumberOfFolds folds, then polyps
  Eigen::VectorXi FeatureType; ///< per point: FeatureKind
  int NumberOfFolds = 0;
  int NumberOfPolyps = 0;
};

/// Labels folds and polyps from the curvature of mesh (ComputeSurfaceCurvature's result).
/// Features are numbered folds first, each class by its lowest point index.
/// Throws std::invalid_argument on an invalid mesh, a curvature of another size, or
/// thresholds out of range.
DetectedFeatures DetectFeatures(const TriangleMesh& mesh, const SurfaceCurvatureResult& curvature,
  const FeatureDetectionOptions& options);

} // namespace foldremoval

#endif
