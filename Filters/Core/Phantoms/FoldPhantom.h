/**
 * @file FoldPhantom.h
 * @brief The paper's mathematical phantoms (section 3.1): a triangulated sheet of colon wall
 * with haustral folds as half-sine ridges and sessile polyps as spheres resting on the wall.
 *
 * Geometry (mm): the sheet covers x in [0, LengthX] (x is the stretch axis) and y in
 * [0, WidthY]; z points towards the lumen. Fold k raises the wall by
 *   z_k(x, y) = h sin(pi (x - x0) / w) T_k(y)   for x0 <= x <= x0 + w,
 * where T_k = 1 for a full-width fold (Extent = 1). A partial fold (Extent < 1) spans
 * Extent * WidthY in y, centred at CenterY, and T_k rises from 0 to 1 over one fold width w at
 * each end of that span with the raised cosine T = (1 - cos(pi d / L)) / 2 (d the distance from
 * the span's end, L = min(w, span / 2)), so the height and its slope vanish at the span's ends
 * (C1). Heights of folds add up.
 *
 * A polyp is the ball of radius r centred on the wall point (cx, cy, z_wall(cx, cy)); the
 * visible surface is the wall outside the ball plus the part of the sphere above the wall. On
 * a flat wall that is exactly a hemisphere; on a fold's crest the sphere reaches a little past
 * its equator; on a fold's side its rim is tilted.
 *
 * Every vertex lies exactly on that surface (up to rounding): wall vertices satisfy
 * z = FoldPhantomHeight(x, y), polyp vertices are at distance r from the polyp's centre, and
 * the rim where sphere and wall meet is a line of the mesh, so no sliver triangles appear
 * there. Triangles are counter-clockwise seen from the lumen (+z), so their normals point into
 * the lumen. The mesh is a structured grid in (x, y) whose lines include every fold's foot
 * lines, with a polar patch of rings around each polyp in a rectangle cut out of the grid
 * (edges of about Spacing throughout).
 *
 * @sa Documentation/Design/Phantoms.md (the meshing in detail, mesh sizes and quality).
 */
#ifndef FoldRemoval_FoldPhantom_h
#define FoldRemoval_FoldPhantom_h

#include "TriangleMesh.h"

#include <functional>
#include <vector>

namespace foldremoval
{

/// A haustral fold running across the sheet in y.
struct FoldSpec
{
  double Position;     ///< x0, where the ridge starts, mm
  double Width;        ///< w, extent of the ridge in x, mm
  double Height;       ///< h, height of the crest above the flat wall, mm
  double Extent = 1.0; ///< fraction of the sheet width the fold spans in y, in (0, 1]
  double CenterY = -1; ///< centre of the fold's span in y, mm; < 0 means the sheet's centre
};

/// A sessile polyp: a sphere of Radius centred on the wall point above (CenterX, CenterY).
struct PolypSpec
{
  double CenterX; ///< mm
  double CenterY; ///< mm
  double Radius;  ///< mm
};

struct FoldPhantomSpec
{
  double LengthX; ///< sheet length along the stretch axis x, mm
  double WidthY;  ///< sheet width in y, mm
  double Spacing; ///< target edge length of the mesh, mm
  std::vector<FoldSpec> Folds;
  std::vector<PolypSpec> Polyps;
};

enum FoldPhantomFeatureType
{
  FeatureWall = 0,
  FeatureFold = 1,
  FeaturePolyp = 2
};

/**
 * Nominal geometry of one feature, one record per FeatureId (record 0 is the wall).
 * - wall:  X, Y = sheet centre, Width = LengthX, Extent = 1, other fields 0.
 * - fold:  X = crest line x0 + w/2, Y = centre of its span in y, Width = w, Extent as given,
 *          Height = h, Radius = 0, CrestCurvature = h pi^2 / w^2 (1/mm, at the crest).
 * - polyp: X, Y = centre (cx, cy), Width = diameter 2r, Extent = 2r / WidthY,
 *          Height = r (apex above the wall point), Radius = r, CrestCurvature = 1/r.
 */
struct FeatureRecord
{
  int Id;
  int Type;
  double X, Y, Width, Extent, Height, Radius, CrestCurvature;
};

struct FoldPhantom
{
  TriangleMesh Mesh;
  std::vector<int> FeatureId;          ///< per vertex: 0 wall, 1..nf folds, nf+1.. polyps
  std::vector<int> FeatureType;        ///< per vertex: FoldPhantomFeatureType
  std::vector<FeatureRecord> Features; ///< indexed by FeatureId
  PointMatrix Normals; ///< per vertex, unit, analytic (towards the lumen); the mean of sphere
                       ///< and wall normal on a polyp's rim, where the surface has a crease
};

/// Paper Fig. 2(a), realistic sizes: sheet 80 x 40 mm, spacing 0.4 mm (an 8 mm polyp spans
/// 20 edges); one full-width fold (x0 = 40, w = 20, h = 5 mm); a polyp of radius 4 mm on the
/// flat wall at (20, 20) and one on the fold's crest at (50, 20). The fold is 20 mm wide so
/// that its crest's radius of curvature (w^2 / (pi^2 h) = 8.1 mm) exceeds the polyp's radius
/// and the side polyp of Fig. 2(d) sits on the fold, not at its foot.
FoldPhantomSpec PaperFig2aSpec();

/// Paper Fig. 2(d): as Fig. 2(a), but the second polyp sits on the fold's rising side at
/// x = x0 + w/4 = 45 mm.
FoldPhantomSpec PaperFig2dSpec();

/// A partial fold, as most haustral folds are (they subtend about a third of the
/// circumference): as Fig. 2(d), but the fold (x0 = 40, w = 20, h = 5 mm) spans only the middle
/// third of the width (Extent 1/3, y = 13.3 to 26.7 mm). Its raised-cosine ends take the whole
/// half-span (L = span / 2 = 6.7 mm), so it is full height on its centre line y = 20 only. The
/// polyps (r = 4 mm): one on the flat wall at (20, 20), one on the fold's rising side at
/// (45, 20), on that centre line, where its footprint (y = 16 to 24) sees the taper fall to
/// 0.35 at its edges.
FoldPhantomSpec PartialFoldSpec();

/// Called with the fraction of the phantom built (rising to 1, once per grid row); return
/// false to stop.
using FoldPhantomProgress = std::function<bool(double fraction)>;

/// Builds the phantom. Throws std::invalid_argument with a message that names the problem
/// and its fix when the spec is unusable (non-positive or non-finite sizes, a spacing too
/// coarse for a feature, features outside the sheet or overlapping, too many vertices).
/// When progress asks to stop, returns an empty phantom (no points, no features).
FoldPhantom GenerateFoldPhantom(
  const FoldPhantomSpec& spec, const FoldPhantomProgress& progress = FoldPhantomProgress());

/// The analytic wall height z(x, y) of the sheet without polyps, mm.
double FoldPhantomHeight(const FoldPhantomSpec& spec, double x, double y);

} // namespace foldremoval

#endif
