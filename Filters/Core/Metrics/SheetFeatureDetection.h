/**
 * @file SheetFeatureDetection.h
 * @brief Folds and polyps of a flattened colon sheet without labels, VTK-free: folds as
 * ridges across the stretch axis (one per fold, with its circumferential extent), polyps as
 * caps told apart from fold crests, wall noise and the sheet's cut edges.
 *
 * The sheet is read as a height field (SheetHeightField.h): the base is the grey opening of
 * the height along the axis over MaximumFoldWidth, and the polyps are the spheres fitted to
 * the curvature's caps, the domes and the compact bumps, as Fold Growth finds them.
 *   - Polyps on a fold's flank or crest: per grid column, the fold's nodes that stand above
 *     the fold part opened around the circumference over MaximumPolypDiameter (less the
 *     fraction by which that opening cuts the fold's own top in the row).
 *   - Polyps: the polyp regions whose cap (height above the fold part) reaches
 *     MinimumPolypHeight, off the sheet's ends; a region on one cut edge (y = 0 or y = width)
 *     is kept only with a partner on the other edge at the same axial position (one polyp the
 *     cut went through, joined), else it is a piece of a fold or of the wall the cut made.
 *     Each region reaches PolypSphereBand beyond the sphere fitted to its upper half in the
 *     coordinates of the tube the sheet was cut from (a closed sheet of width 2 pi R), or,
 *     without a polyp-sized sphere, PolypMargin beyond itself.
 *   - Folds: the fold part (the height above the base with the polyps filled in across the
 *     axis, so a fold under a polyp stays whole), minus the wall's median level, smoothed over
 *     1 mm. A fold is a connected set of nodes at least FoldFootHeight high with a crest of at
 *     least MinimumFoldHeight, spanning at least MinimumFoldExtent across the axis. Pieces
 *     whose crests lie within half their axial width of each other and whose circumferential
 *     gap (around the tube: the two cut edges meet) is at most MaximumFoldGap are one fold.
 *     Its CircumferentialFraction is the share of the sheet's rows (along the circumference)
 *     it covers; a fold covering at least FullRingFraction is a full ring.
 *   - Each fold's footprint grows by FoldDilation (mm, on the sheet, not into polyps), so its
 *     base ring lies on the wall rather than on its own flanks.
 * Features are numbered folds first, then polyps, each in the order of their position along
 * the axis.
 *
 * @sa FeatureMetrics.h (DetectFeatures, the shape-index detector for surfaces that are not
 * sheets), Documentation/Design/Metrics.md ("Sheet detection")
 */
#ifndef FoldRemoval_SheetFeatureDetection_h
#define FoldRemoval_SheetFeatureDetection_h

#include "FeatureMetrics.h"
#include "SurfaceCurvature.h"
#include "TriangleMesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace foldremoval
{

struct SheetDetectionOptions
{
  Eigen::Vector3d Axis = Eigen::Vector3d::UnitX(); ///< the stretch axis (along the colon)
  double MaximumFoldWidth = 25.0;                  ///< mm along the axis: the base's opening window
  double MaximumPolypDiameter = 12.0;              ///< mm: the largest polyp protected as a cap
  double MinimumFoldHeight = 1.5;                  ///< mm: a fold's crest above the wall
  double FoldFootHeight = 0.5;                     ///< mm: a fold's footprint above the wall
  double MinimumFoldExtent = 8.0;                  ///< mm across the axis
  double MaximumFoldGap = 12.0;    ///< mm across the axis between pieces of one fold
  double FullRingFraction = 0.85;  ///< of the circumference, in (0, 1]
  double MinimumPolypHeight = 1.5; ///< mm of a cap above the fold part under it
  double FoldDilation = 0.5;       ///< mm
  double PolypMargin = 2.0;        ///< mm a polyp's region without a sphere grows into its rim
  double PolypSphereBand = 1.0;    ///< mm beyond its fitted sphere a polyp's region reaches
  double GridSpacing = 0.0;        ///< mm; 0: half the mean edge length, at least 0.2 mm
  FeatureDetectionOptions Caps;    ///< the shape-index detection of the caps
};

struct SheetFeatures
{
  bool IsSheet = false;    ///< false: the surface is not a sheet (see NotASheet)
  std::string NotASheet;   ///< why, when IsSheet is false
  DetectedFeatures Labels; ///< per point; FeatureId 1..NumberOfFolds folds, then polyps
  /// Per feature (index id - 1): the share of the circumference covered (folds; NaN polyps).
  std::vector<double> CircumferentialFraction;
  /// Per feature (index id - 1): 1 full ring, 0 partial fold, -1 polyp.
  std::vector<int> FullRing;
  /// Per feature (index id - 1): crest height above the wall (folds) or cap height (polyps), mm.
  std::vector<double> DetectedHeight;
  /// Per feature (index id - 1): position along the axis (crest or apex), mm.
  std::vector<double> AxialPosition;
};

/// The reason the options cannot be used, or an empty string.
std::string ValidateSheetDetectionOptions(const SheetDetectionOptions& options);

/// Whether mesh is a sheet this detector reads: one side across the axis (its area-weighted
/// normal) and a height extent under half its extents along and across the axis. Otherwise
/// reason says why (a closed surface, a tube, a cap).
bool IsDetectableSheet(
  const TriangleMesh& mesh, const Eigen::Vector3d& axis, std::string* reason = nullptr);

/**
 * The folds and polyps of the sheet (see the file's description). curvature is
 * ComputeSurfaceCurvature(mesh, ...), used for the caps. When the mesh is not a sheet,
 * IsSheet is false and nothing is labelled. Throws std::invalid_argument on invalid options,
 * an invalid mesh or a curvature of another size.
 */
SheetFeatures DetectSheetFeatures(const TriangleMesh& mesh, const SurfaceCurvatureResult& curvature,
  const SheetDetectionOptions& options);

} // namespace foldremoval

#endif
