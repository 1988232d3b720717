/**
 * @file CapFlip.h
 * @brief Removes the sliver "cap" triangles of an isosurface by flipping their long edges,
 * keeping the points, the surface's topology and its shape, VTK-free.
 *
 * A cap is a triangle whose three vertices are nearly collinear on edges of normal length
 * (largest angle close to 180 degrees, height far below its edges): flying edges makes them
 * where the isosurface passes close to a voxel corner, and the short-edge collapse
 * (CollapseShortEdges) cannot remove them, since none of their edges is short. The normal of
 * such a triangle turns a lot for a small displacement of its apex, so the stretch's hinges on
 * it snap and cut the line search's steps.
 *
 * Rule: a triangle whose largest angle exceeds the bound has its longest edge (the one opposite
 * that angle) flipped, the standard edge flip: the two triangles (a, b, c) and (b, a, d) on
 * edge (a, b) become (a, d, c) and (d, b, c). A flip is made only when the edge lies in exactly
 * two consistently oriented triangles (boundary and non-manifold edges are never flipped), the
 * new edge (c, d) does not exist yet (the surface stays manifold), the worse of the two
 * triangles' quality (4 sqrt(3) area / sum of squared edges) rises, and neither new triangle's
 * normal turns by more than 30 degrees from the pair's summed area vector (which a cap's tiny
 * area hardly moves, so this is the normal of the good triangle beside it): the flip neither
 * folds the surface nor cuts across a crease. Caps are flipped in passes over the mesh,
 * largest angle first, until a pass flips nothing (at most 20 passes). No point moves, no point
 * or triangle is added or removed: the boundary loops, the genus and the point arrays are kept,
 * and the area changes only by the quads' out-of-plane bend.
 *
 * @sa Documentation/Design/LumenSurface.md (why the caps matter to the stretch, and the reasons
 * behind each part of the rule).
 */
#ifndef FoldRemoval_CapFlip_h
#define FoldRemoval_CapFlip_h

#include "TriangleMesh.h"

namespace foldremoval
{

struct CapFlipResult
{
  TriangleMesh Mesh;    ///< the input's points unchanged and the triangles after the flips
  int CapsFound = 0;    ///< triangles of the input with a largest angle above the bound
  int FlippedEdges = 0; ///< flips made
  int CapsLeft = 0;     ///< triangles of the output with a largest angle above the bound
  double LargestAngleBefore = 0.0; ///< degrees, the input's largest triangle angle
  double LargestAngleAfter = 0.0;  ///< degrees, the output's
};

/// Flips the long edge of every triangle whose largest angle exceeds maximumAngle (degrees;
/// 0 = no flips, else above 90 and below 180) where the rule allows it. Throws
/// std::invalid_argument for another angle, or a mesh that ValidateTriangleMesh refuses.
CapFlipResult FlipCapEdges(const TriangleMesh& mesh, double maximumAngle);

/// The largest angle of triangle t, degrees (180 for a degenerate one).
double LargestTriangleAngle(const TriangleMesh& mesh, Eigen::Index t);

} // namespace foldremoval

#endif
