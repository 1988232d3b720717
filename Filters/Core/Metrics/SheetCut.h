/**
 * @file SheetCut.h
 * @brief A flattened sheet's cut: the two copies of each cut vertex, and the sheet rolled
 * across its cut so that a feature the cut divides is whole again, VTK-free.
 *
 * Colon Flatten cuts the tube along one line and lays it out between two long edges; every
 * vertex on the cut appears twice, once on each edge, with the same OriginalCoordinates (its
 * place on the 3-D surface). The sheet is therefore periodic across its cut: a polyp or a fold
 * that the cut goes through lies in two pieces on the two edges, and measures taken on the
 * sheet see each piece on its own (a curvature fitted at an edge sees one side only).
 *
 * Rolled sheet: the same points, in the same order, with the side of the first copies
 * translated by the period so that each first copy lands on its second copy, which replaces
 * it in every triangle; the triangles between the two sides (about halfway across the sheet)
 * are dropped, so the rolled sheet has its cut there. Sides: each point belongs to the copies
 * it is fewer edge hops from (breadth-first from both edges at once), which depends only on
 * the triangles, so a sheet and its stretched copy have the same sides. Translation: the mean
 * offset between the two copies of the cut pairs, one rigid translation. A stretched sheet is no
 * longer exactly periodic (the two copies of a cut vertex drift apart by up to 0.11 mm on the
 * Colon CT Phantom); a translation that followed each pair's offset would bend the whole moved
 * side by that drift, whereas one translation leaves the drift at the cut itself, in the
 * triangles of the first copies, which their second copies replace. The first copies keep no
 * triangle; their coordinates are their second copies'.
 *
 * @sa Documentation/Design/Metrics.md, "Features across the cut".
 */
#ifndef FoldRemoval_SheetCut_h
#define FoldRemoval_SheetCut_h

#include "TriangleMesh.h"

#include <array>
#include <string>
#include <vector>

namespace foldremoval
{

/// Pairs of point ids that are one point of the tube a sheet was cut from.
using CutPairs = std::vector<std::array<int, 2>>;

/// The pairs of mesh-boundary points whose original coordinates (one row per point, the
/// point's place on the surface the sheet was cut from) are identical; coordinates that more
/// than two boundary points share are skipped. Ascending by the first id. Throws
/// std::invalid_argument when originalCoordinates has another number of rows.
CutPairs FindCutPairs(const TriangleMesh& sheet, const PointMatrix& originalCoordinates);

/// Empty when pairs suits a mesh of numberOfPoints points (ids in range, the two of a pair
/// distinct, no point in two pairs); otherwise the problem and its fix.
std::string ValidateCutPairs(const CutPairs& pairs, Eigen::Index numberOfPoints);

/// The pairs ordered so that each first copy lies on the same edge as the first pair's first
/// copy (their offsets point the same way as the first pair's).
CutPairs OrientCutPairs(const TriangleMesh& sheet, const CutPairs& pairs);

/// Per point: 1 on the side of the (oriented) first copies, 2 on the second copies', 0 for
/// points no copy reaches over edges.
std::vector<char> CutSides(const TriangleMesh& sheet, const CutPairs& oriented);

/// The sheet rolled across its cut (see the file comment); oriented and sides as above.
TriangleMesh RollAcrossCut(
  const TriangleMesh& sheet, const CutPairs& oriented, const std::vector<char>& sides);

/// The number of pieces the given points form over the mesh's edges between two of them;
/// points with no edge at all (a rolled sheet's first copies) are not counted.
int CountPieces(const TriangleMesh& mesh, const std::vector<int>& points);

} // namespace foldremoval

#endif
