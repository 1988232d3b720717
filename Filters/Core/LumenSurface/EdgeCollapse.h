/**
 * @file EdgeCollapse.h
 * @brief Removes the needle triangles of an isosurface by collapsing its shortest edges,
 * keeping the surface manifold and unflipped, VTK-free.
 *
 * Marching-cubes surfaces have vertices very close to each other wherever the field passes
 * near a voxel; their needle triangles are nearly singular elements, on which the stretch's
 * Newton iterations stall.
 *
 * Rule: edges shorter than the given length are collapsed, shortest first, each to its midpoint
 * (to the boundary vertex's position when one end lies on the boundary, so open ends stay
 * where they are). An edge is skipped when the collapse would change the topology (the link
 * condition: the two end points share no neighbours but the edge's opposite vertices; both ends
 * on the boundary of an interior edge; a triangle repeated, as on a tetrahedron; a lone
 * triangle, whose component would vanish), turn an adjacent triangle by more than 60 degrees
 * or collapse it (area below 1e-6 of its own), or lower an adjacent triangle's quality
 * (4 sqrt(3) area / sum of squared edges) below both 0.1 and half the worst quality around the
 * edge before (needles made elsewhere would defeat the purpose). The surface stays manifold,
 * with the same boundary loops and genus.
 *
 * @sa Documentation/Design/LumenSurface.md (why needles stall the stretch, and the reasons
 * behind each part of the rule).
 */
#ifndef FoldRemoval_EdgeCollapse_h
#define FoldRemoval_EdgeCollapse_h

#include "TriangleMesh.h"

#include <vector>

namespace foldremoval
{

struct EdgeCollapseResult
{
  TriangleMesh Mesh; ///< the surviving points in their input order (unreferenced ones dropped),
                     ///< then the triangles
  std::vector<int> PointMap; ///< per input point: its point in Mesh (a collapsed one: where it
                             ///< went; an unreferenced one: -1)
  int CollapsedEdges = 0;
  int SkippedEdges = 0; ///< short edges kept because collapsing them would break the rule
};

/// Collapses the edges shorter than minimumLength (mm; 0 = none) of a manifold triangle mesh
/// (no collapse touches a point with an edge in three or more triangles). Throws
/// std::invalid_argument for a length that is negative or not finite, or a mesh that
/// ValidateTriangleMesh refuses.
EdgeCollapseResult CollapseShortEdges(const TriangleMesh& mesh, double minimumLength);

} // namespace foldremoval

#endif
