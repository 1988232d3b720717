/**
 * @file MeshCoarsening.h
 * @brief A coarser triangle mesh of the same surface, whose points are a subset of the fine
 * points, and the map that carries a displacement of the coarse mesh to the fine one, VTK-free.
 *
 * Used by the quasistatic stretch (QuasistaticSolver.h) to trace the load path on a coarse
 * simulation mesh and start the fine Newton iterations from the carried-over state.
 *
 * Coarsening: half-edge collapses (a point is removed and its triangles re-attached to a
 * neighbour, so the surviving points keep their rest positions), cheapest first, with the cost
 *   |edge|^2 + 50 * (mean squared distance from the planes the two points have absorbed),
 * a quadric error (Garland and Heckbert 1997) normalised by the absorbed area: on flat parts the
 * edge length decides and the coarse mesh comes out about uniform (what a simulation mesh needs),
 * on curved parts (fold crests, polyps) points are kept about twice as densely. A collapse is
 * refused when it would break the manifold (link condition), move the boundary (a boundary point
 * only slides along a boundary edge, and boundary corners turning by more than 45 degrees stay),
 * turn a triangle by more than 60 degrees, or make a triangle worse than the quality 0.2
 * (4 sqrt(3) area / sum of squared edges, 1 for an equilateral triangle) and worse than it was.
 *
 * Carrying a displacement over: each removed fine point is located on the coarse rest surface
 * (the closest point on the triangles near the coarse point it was collapsed into), as barycentric
 * weights plus an offset in a frame of the coarse triangle (its two edges and the unit normal
 * interpolated from its points' normals, continuous across coarse edges). The carried position
 * is the weighted coarse position plus the offset in the deformed frame, so a fine point off a
 * coarse facet (on a curved fold) turns with the surface instead of being projected onto the
 * chord. Linear interpolation of the displacement alone would shorten the fine arcs to chords
 * and compress the sheet there (Documentation/Design/Stretch.md, "Multilevel solve").
 *
 * Deterministic: no threads, ties broken by point index.
 */
#ifndef FoldRemoval_MeshCoarsening_h
#define FoldRemoval_MeshCoarsening_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <vector>

namespace foldremoval
{

struct MeshCoarsening
{
  TriangleMesh Coarse;           ///< points are fine points (same coordinates)
  std::vector<int> CoarseToFine; ///< per coarse point: its fine index
  std::vector<int> FineToCoarse; ///< per fine point: its coarse index, or -1 if removed
  /// Per fine point: the coarse triangle that carries it (-1 for coarse points and for points
  /// referenced by no triangle, which keep a zero displacement).
  std::vector<int> HostTriangle;
  std::vector<Eigen::Vector3d>
    Weights; ///< barycentric weights of the closest point on the host (rest)
  /// Rest offset from that point in the host's frame: its edges 1 and 2 and the unit normal
  /// interpolated from its points' normals.
  std::vector<Eigen::Vector3d> Offset;
};

/// Coarsens the mesh to about targetPoints referenced points (fewer collapses when the
/// constraints forbid more). Triangle indices must be valid; degenerate or non-manifold parts
/// are left as they are.
MeshCoarsening CoarsenTriangleMesh(const TriangleMesh& mesh, Eigen::Index targetPoints);

/// The displacement of every fine point (rows) carried over from a displacement of the coarse
/// points (rows); finePoints are the fine rest positions the coarsening was made from.
PointMatrix ProlongDisplacement(const MeshCoarsening& coarsening, const PointMatrix& finePoints,
  const PointMatrix& coarseDisplacement);

} // namespace foldremoval

#endif
