/**
 * @file FoldGrowth.h
 * @brief The fold-selective part of the stretch: finds the folds and the polyps of a sheet
 * without labels and gives the growth displacement that takes the folds' rest shape to their
 * flat footprint while every polyp keeps its own shape, VTK-free.
 *
 * The sheet is read as a height field over the plane of the stretch axis a and the
 * circumferential direction c = n x a (n: the sheet's area-weighted mean normal, pointing to
 * the side the folds rise to), on a grid in (a, c):
 *   - the base: a morphological opening of the height along a with a window of Maximum Fold
 *     Width, so the base follows the wall under anything narrower along the axis (folds,
 *     polyps) and follows the wall's own slow changes (the sheet's bow, the radius);
 *   - the polyps: the caps of the curvature (Fold Metrics' shape-index detection), each
 *     replaced by the sphere fitted to it (caps whose spheres overlap merged), the domes that
 *     stand above their surroundings along and across the axis within half the Maximum Polyp
 *     Diameter, and bumps at most that diameter across in both directions, or up to 4/3 of it
 *     when their two extents differ by at most 1.6 times and they stand full across the axis
 *     (half their height over at least 0.65 of their width: Colon Flatten widens a polyp across
 *     the axis, a partial fold tapers off along its crest), these read on the grid continued
 *     across the cut when the sheet is closed around it (a bump on the cut is whole there, a
 *     fold's piece at the cut as long as the fold) and marked whole down to their rim (so
 *     the fill under them is the wall, not their flanks); the pieces closed
 *     into one (a closing of a quarter of that diameter: Colon Flatten widens the top of a
 *     polyp that reaches towards the centerline, and the curvature then finds two caps on it);
 *     then the polyps of Fold Metrics' sheet detection (SheetFeatureDetection.h), trimmed to
 *     the polyp above the fold under it: the fold part filled in across the axis under the
 *     detector's region, a polyp the other finders missed (under tagged fluid, across the cut)
 *     keeps its nodes off a fold and those on a fold at least PolypFootFraction of its height
 *     above that fill; a polyp they found adds only its nodes at least
 *     DetectedPolypTopFraction of its height above it (its top, e.g. an overhanging lip),
 *     unless the piece lies on the cut, where the caps' curvature is one-sided and their
 *     sphere can miss a flank: it is trimmed as one the other finders missed;
 *     a polyp whose body (above its foot over that fill) all the finders together hold by less
 *     than 95 % has its marks extended across the axis down its flanks to its rim, within the
 *     detector's region (a polyp on a fold's flank that stands highest over the wall beside
 *     the fold, whose top alone the finders hold: the fill under that top ends on its own
 *     flanks and would grow them with the fold), then closed within that region (a column
 *     the finders missed would stay open inside it and be grown as fold);
 *     then the bumps on the folds that the regions kept so far hold by at most half: the
 *     height above the base opened across the axis over Maximum Polyp Diameter is the fold's
 *     own smooth profile across the axis (per row, each run of nodes on a fold has the
 *     fraction of its height that the opening cuts off the fold's own top, its lower quartile,
 *     taken off), and a compact bump standing Minimum Polyp Height above it on a fold is
 *     marked whole down to its rim (a small polyp on a fold's side stands less than that above
 *     the fold's flank uphill of it, and marks on its top only leave the fill under it to
 *     start on its flanks); one standing at least half that is walked down its flanks across
 *     the axis to its rims and marked where it stands a quarter of that height above the chord
 *     of its rims, when it stands Minimum Polyp Height above it somewhere (a small polyp on a
 *     partial fold's taper, which the opening bridges to the fold's top uphill); these bumps
 *     read on the grid continued across the cut, each from its copy whose top lies on the
 *     sheet's own rows;
 *     and a piece of the other finders' marks on the sheet's edge that holds none of the
 *     detector's polyps and lies mostly on one of its folds is not a polyp (a partial fold the
 *     cut divided into two short ridges, which the curvature reads as caps);
 *     then, in each grid column, the steep flank beyond each end of a run of marks (a fall of
 *     at least the Minimum Polyp Height within 1 mm, down to a foot within 2.5 mm that stays
 *     flat for 1 mm beyond and stands on a fold, at least twice the Minimum Fold Height high)
 *     is marked from the Minimum Polyp Height above that foot up: it is the polyp's own flank
 *     (a polyp that covers most of its fold's width along the axis falls steeply onto the
 *     fold's flanks at its ends across the axis), which the fill under the run would otherwise
 *     start on and grow with the fold; a fold's taper falls less steeply or still falls, and
 *     a cliff down to the wall can be a short partial fold's end under a crest polyp; a cliff
 *     less than 0.44 mm long along the axis (one column of a finer grid) is left: its column's
 *     fill alone would start at the foot, a growth one node wide;
 *   - each polyp's core: its nodes above its foot (the lowest PolypFootFraction of its height
 *     above the fold part), so the fold tissue its sphere took in is not part of it;
 *   - the fold part: the height above the base, filled in under each core across the axis
 *     (along a fold's crest, where a fold keeps its cross-section) by the cubic that continues
 *     the fold's slope beside the polyp (a partial fold's taper), softly cut below Minimum
 *     Fold Height and never below the base.
 * The growth displacement moves each point down by its fold part. Each polyp's core moves
 * instead rigidly with the ring of wall around its footprint, which takes its growth: the ring's
 * plane tilted onto its grown place's, centroid to centroid, then sunk by a share of the ring's
 * largest misfit (at most 1 mm below the wall for the core); Kabsch on the region when the ring
 * spans no plane. A wall polyp (the fold part under its core below Minimum Fold Height, but at
 * most a fifth of its points) is fitted only to the points of its ring and region that grow no
 * more than its core's points off the fold: its marks
 * can reach onto the flank of a fold beside it, whose growth is not the wall's under it, so it
 * stays where it is. A region whose core falls apart into a piece on the wall and one on a fold
 * (a polyp near a fold's foot joined to a crest or side polyp over the fold's flank) has each
 * wall piece that stands Minimum Polyp Height split off as a region of its own, held as a wall
 * polyp; the rest keeps the motion fitted to the whole region, as before the split.
 * The core is read on the grid, so the underside of an overhanging polyp moves
 * with its top. The foot and margin
 * blend from that motion to the growth with the distance from the core. No point of a polyp
 * region is moved below the base: the wall is a floor for the fold tissue under a polyp's
 * overhang and for the edges of the foot of a polyp on a crest.
 * The stretch clamps the end bands where they lie, so with an EndBandWidth the growth (fold
 * part and polyp motion alike) is held at nothing in the bands and brought in over the next
 * band width (HoldGrowthAtEndBands): a grown place the clamp cannot reach would lift the wall
 * beside the band (a collapsed segment's narrowing at the sheet's closed end reads as fold).
 *
 * @sa QuasistaticSolver.h (QuasistaticStretchOptions::GrowthDisplacement),
 * Documentation/Design/Stretch.md ("Partial folds: growth of the folds' rest shape")
 */
#ifndef FoldRemoval_FoldGrowth_h
#define FoldRemoval_FoldGrowth_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace foldremoval
{

struct FoldGrowthOptions
{
  Eigen::Vector3d Axis = Eigen::Vector3d::UnitX(); ///< the stretch axis
  double MaximumFoldWidth = 25.0;     ///< mm, along the axis (window of the base's opening)
  double MaximumPolypDiameter = 12.0; ///< mm, across the axis (window of the folds' opening)
  double MinimumFoldHeight = 0.5;     ///< mm: lower fold parts are softly left (wall relief)
  double MinimumPolypHeight = 1.5;    ///< mm: lower caps are not protected as polyps
  double PolypMargin =
    1.5; ///< mm: the band over which a polyp's rigid motion blends into the growth
  double PolypFootFraction = 0.1; ///< of a polyp's height: its foot blends into the wall, in [0, 1)
  /// Whether the polyps of Fold Metrics' sheet detection are polyps too (trimmed, see above),
  /// and its folds at the cut are not.
  bool SheetDetectionPolyps = true;
  /// Of a polyp's height above the fold under it: the part of a polyp the other finders found
  /// too that the sheet detection's region adds (its top), in [0, 1).
  double DetectedPolypTopFraction = 0.6;
  double GridSpacing = 0.0; ///< mm; 0: half the mean edge length, at least 0.2 mm
  /// mm: the caps' curvature (radius 1.5 mm) of a sheet whose mean edge is below half this is
  /// computed on a coarser copy with edges about this long (an eighth of the radius;
  /// SurfaceCurvatureOptions::CoarseCopyEdgeLength); 0: always on the sheet itself. Coarser
  /// sheets, the main job's among them, are not affected.
  double CurvatureCopyEdgeLength = 0.1875;
  /// mm: the stretch's End Band Width. Its clamp holds the points within it of either axial
  /// end where they are, so none of them grows, and the growth rises from nothing at the
  /// band's edge to all of it one band width further in (a smooth step). 0: no band.
  double EndBandWidth = 0.0;
};

struct FoldGrowthField
{
  std::string Error;              ///< empty, or the problem and its fix
  PointMatrix GrowthDisplacement; ///< per point, mm (rows, the mesh's frame)
  Eigen::VectorXd FoldHeight;     ///< per point: the fold part removed, mm
  Eigen::VectorXd CapHeight;      ///< per point: the height above the fold part, mm
  std::vector<int> PolypRegion;   ///< per point: 0, or the 1-based polyp region
  int NumberOfPolypRegions = 0;
  double LargestFoldHeight = 0.0;                    ///< mm
  Eigen::Vector3d Normal = Eigen::Vector3d::UnitZ(); ///< the side the heights are measured to
};

/// The reason the options cannot be used, or an empty string.
std::string ValidateFoldGrowthOptions(const FoldGrowthOptions& options);

/// The growth field of the sheet (see the file's description).
FoldGrowthField ComputeFoldGrowth(const TriangleMesh& mesh, const FoldGrowthOptions& options);

/// Scales each point's growth displacement and fold height by its weight from the end bands
/// (points whose coordinate along the unit axis lies within bandWidth of the mesh's smallest
/// or largest, as the stretch's bands): 0 in a band, smoothstep(d / bandWidth) at a distance d
/// beyond its edge, 1 from one band width on. Nothing changes when bandWidth is 0.
void HoldGrowthAtEndBands(
  const TriangleMesh& mesh, const Eigen::Vector3d& axis, double bandWidth, FoldGrowthField& field);

} // namespace foldremoval

#endif
