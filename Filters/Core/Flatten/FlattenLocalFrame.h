/**
 * @file FlattenLocalFrame.h
 * @brief The reference angles of Colon Flatten's local-frame map, VTK-free.
 *
 * The radial map lays a point at angle phi and distance rho from the centerline out at
 * y = phi R_ref, z = R_ref - rho: it widens everything across the axis by R_ref / rho, and a
 * polyp standing high on a fold (small rho) comes out as a mushroom whose rim overhangs. The
 * local-frame map measures y from a reference angle phi0 as arc length at the point's own
 * radius:
 *
 *     y = R_ref phi0 + rho (phi - phi0),   z = R_ref - rho.
 *
 * Where phi0 = phi this is the radial map; on the plain wall (rho = R_ref) it is the radial
 * map whatever phi0 is. Where phi0 is one angle over a bump (a polyp), every circle around the
 * axis through the bump keeps its 3-D arc length, so the bump keeps its width at every height.
 * The heights are the radial map's.
 *
 * phi0 is the angle of a cap's apex (CapApexes) within 1.4 FrameRadius of it (3-D distance),
 * blended back into phi out to 2 FrameRadius, and phi elsewhere. A full-ring fold's crest is a
 * ridge, not a cap, so it keeps phi0 = phi: the radial map. Angles are measured from the apex
 * without crossing the cut, and phi0 = phi within 1 mm of the cut (on the sheet, blended in
 * over FrameRadius / 2 beyond it), on the triangles that straddle it and where rho >= R_ref
 * (where the offset would turn the other way), so y stays within 0
 * and W = 2 pi R_ref and the sheet keeps two straight long edges. y grows with phi at fixed s
 * and rho (dy / dphi >= rho) wherever the blend weight falls off away from the apex, so the
 * map does not fold the sheet over.
 */
#ifndef FoldRemoval_FlattenLocalFrame_h
#define FoldRemoval_FlattenLocalFrame_h

#include "TriangleMesh.h"

#include <cmath>
#include <vector>

namespace foldremoval
{
namespace flatten
{

/// Tube coordinates of the surface's vertices: arc length, angle from the cut in [0, 2 pi),
/// distance from the centerline.
struct TubePoints
{
  std::vector<double> S, Phi, Rho;
};

/// The apexes of the caps (polyp-like bumps) of the surface: local maxima of the height
/// towards the axis (smallest rho) that are the highest point within frameRadius and drop
/// by at least 1 mm in each of 8 directions around them between frameRadius / 2 and
/// frameRadius (a fold's crest, a ridge, does not drop along itself).
std::vector<int> CapApexes(const TriangleMesh& surface, const TubePoints& tube, double frameRadius);

/// Per vertex, delta = phi - phi0 wrapped to (-pi, pi] (see the file comment): within
/// frameRadius of a cap's apex phi0 is the apex's angle, blended back into phi out to 1.5
/// frameRadius, and phi0 = phi on the triangles that straddle the cut and within one
/// frameRadius of it (blended in over the next). apexes, when given, receives CapApexes.
std::vector<double> LocalFrameOffsets(const TriangleMesh& surface, const TubePoints& tube,
  double frameRadius, double rRef, std::vector<int>* apexes = nullptr);

/// The sheet's (y, z) of a point at angle phi (unwrapped as on the sheet), distance rho and
/// offset delta = phi - phi0 from its reference angle.
inline void LocalFrameImage(double phi, double rho, double delta, double rRef, double& y, double& z)
{
  y = rRef * (phi - delta) + rho * delta;
  z = rRef - rho;
}

} // namespace flatten
} // namespace foldremoval

#endif
