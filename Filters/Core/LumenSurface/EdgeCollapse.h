/**
 * @file EdgeCollapse.h
 * @brief Removes the needle triangles of an isosurface by collapsing its shortest edges,
 * keeping the surface manifold and unflipped, VTK-free.
 *
 * Why: marching-cubes surfaces have vertices very close to each other wherever the field
 * passes near a voxel (on the CT phantoms, about 5 % of the triangles have an edge below 0.05
 * voxel, the shortest 1e-3 voxel). Their needle triangles are nearly singular elements: on the
 * benchmark phantom's sheet the stretch's Newton iterations stalled at a force residual of
 * 1e-6..1e-5, full steps and back-tracked ones alike, while the same sheet with those edges
 * collapsed converged in 4-15 iterations per load step.
 *
 * Rule: edges shorter than the given length are collapsed, shortest first, each to its midpoint
 * (to the boundary vertex's position when one end lies on the boundary, so open ends stay
 * where they are). An edge is skipped when the collapse would change the topology (the link
 * condition: the two end points share no neighbours but the edge's opposite vertices; both ends
 * on the boundary of an interior edge; a triangle repeated, as on a tetrahedron; a lone
 * triangle, whose component would vanish), turn an
 * adjacent triangle by more than 60 degrees or collapse it (area below 1e-6 of its own), or
 * lower an adjacent triangle's quality (4 sqrt(3) area / sum of squared edges) below both 0.1
 * and half the worst quality around the edge before (needles made elsewhere would defeat the
 * purpose; without this rule the Colon Flatten of the test phantom had 5 inverted slivers
 * instead of 1). The surface stays manifold, with the same boundary loops and genus.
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
