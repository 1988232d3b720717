/**
 * @file FlattenTrim.h
 * @brief Trims a flattened sheet's ragged ends straight, VTK-free.
 *
 * A colon segment's open ends lie where the CT volume (or the lumen surface) stops, mostly
 * not in one normal plane of the centerline, so the sheet's two ends are ragged: near them
 * part of the circumference is missing. The trim keeps the axial range [Start, End] over
 * which the whole circumference is present, shortened by a margin at each end:
 *
 * - the sheet's open ends are its boundary points off the long edges (y strictly between
 *   0 and the sheet's width, the largest y, to 1e-6 of the width): points of edges used by
 *   one triangle only;
 * - those at x below the middle of their x range belong to the first end, the others to the
 *   last one;
 * - Start = the first end's largest x + margin, End = the last end's smallest x - margin;
 * - a triangle is kept when its three corners lie in [Start, End] (so every point keeps its
 *   exact values, labels included); the points the kept triangles use are kept, in their
 *   order, and the triangles renumbered.
 *
 * x is the sheet's arc length (FlattenResult::ArcLength), so this is a threshold on it.
 * This reproduces ParaView's Threshold on the ArcLength point array (All Scalars on) followed
 * by Extract Surface, with the range found from the Feature Edges of the sheet.
 *
 * @warning Bad sheets throw std::invalid_argument naming the fix: no open end, only one,
 * less than MinimumLength between them (after the margins), or (TrimSheetEnds) no triangle
 * wholly within the range.
 *
 * @sa Flatten.h, Documentation/Design/Flatten.md
 */
#ifndef FoldRemoval_FlattenTrim_h
#define FoldRemoval_FlattenTrim_h

#include "Flatten.h"
#include "TriangleMesh.h"

#include <vector>

namespace foldremoval
{

struct SheetTrimOptions
{
  double Margin = 1.0;         ///< mm cut off each straightened end (>= 0)
  double MinimumLength = 10.0; ///< mm the kept range must span at least
};

/// The arc-length range a trim keeps, mm.
struct SheetTrimRange
{
  double Start = 0.0;
  double End = 0.0;
};

/// What a trim keeps of a sheet: the old indices of the kept triangles and points, in order.
struct SheetSubset
{
  std::vector<int> Triangles;
  std::vector<int> Points;
};

/// The range in which the sheet (x = arc length) spans its full circumference, less the
/// margin at each end (see the file comment). Throws std::invalid_argument.
SheetTrimRange FullCircumferenceRange(
  const TriangleMesh& sheet, const SheetTrimOptions& options = SheetTrimOptions());

/// The triangles whose corners all have x in [range.Start, range.End], and their points; of
/// those, the piece connected through shared points with the most triangles (a ragged end can
/// leave a few triangles at a corner that reach the rest only through triangles outside).
SheetSubset TrianglesWithin(const TriangleMesh& sheet, const SheetTrimRange& range);

/// Keeps only the subset's triangles and points of a flattened sheet: its mesh (renumbered),
/// its per-point arrays and its TriangleFlags. The counts and statistics, which describe the
/// whole map, stay as they are.
void KeepSubset(const SheetSubset& subset, FlattenResult& result);

/// FullCircumferenceRange, TrianglesWithin and KeepSubset in one: trims result's sheet and
/// returns the range kept. Throws std::invalid_argument (result unchanged).
SheetTrimRange TrimSheetEnds(
  FlattenResult& result, const SheetTrimOptions& options = SheetTrimOptions());

} // namespace foldremoval

#endif
