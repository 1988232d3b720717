/**
 * @file Flatten.h
 * @brief Cuts a tube surface (the colon wall) open along a line parallel to its centerline
 * and lays it out as a sheet, VTK-free.
 *
 * Tube coordinates of a vertex P: the centerline point C(s) whose normal plane contains P,
 * i.e. (P - C(s)) . T(s) = 0, with C piecewise linear between the centerline's points and the
 * tangent T, Normal and Binormal interpolated linearly along each segment (then
 * re-orthonormalised; Binormal = Tangent x Normal). Because T turns continuously, these
 * normal planes sweep space without gaps or overlaps within a bend radius of the
 * centerline, so s changes continuously and monotonically along the tube, also on the
 * inside of sharp bends: the projection onto a polyline's segments, which jumps at the
 * polyline's vertices, would fold the sheet there. Beyond the centerline's ends, C and T
 * continue along the end tangents (the surface may reach past the ends). rho = |P - C(s)|,
 * theta = angle of P - C(s) from Normal towards Binormal.
 *
 * Local consistency: s is found by a walk over the mesh from a seed vertex (one per connected
 * component, projected globally); every other vertex looks only at the part of the centerline
 * within a few edge lengths (in arc length) of the vertex it was reached from, so a vertex
 * never jumps to a distant part of a path that loops back near itself.
 *
 * Sheet (mm): x = s, y = phi * R_ref, z = R_ref - rho, where phi = theta - CutAngle wrapped to
 * [0, 2 pi) is the angle from the cut and R_ref the reference radius (by default the median
 * rho of the surface's vertices: the typical lumen radius, so the sheet's width 2 pi R_ref is
 * the typical circumference). z is the height towards the lumen's centre: folds and polyps,
 * which reach in from the wall, stand up (+z); the plain wall is near z = 0.
 *
 * The cut: triangles whose vertices' angles straddle phi = 0 are clipped at the cut: new
 * vertices are made where their edges cross it (linear in the angle along the edge), each
 * twice, one at y = 0 and one at y = W = 2 pi R_ref. So the sheet has two clean long edges and
 * no triangle spans its width. Every input vertex appears exactly once, except a vertex lying
 * on the cut itself (within 1e-3 of a mean edge length): it belongs to both edges and appears
 * twice when triangles on both sides use it. Sources records, per output vertex, where it
 * came from, so a caller can carry every input array: values interpolate with Weight, labels
 * (such as FeatureId) take the nearer source, Nearest().
 *
 * Curvature-limited planes: two normal planes a segment apart meet at distance
 * (d . tau) / |e_perp| from the line (d the segment, e the change of the unit tangent along
 * it); where the surface reaches that far the map is not injective and the sheet folds over
 * (the paper's under/over-sampling at sharp bends). A computed centerline's tangent can kink
 * at folds and polyps, and a real bend can be tighter than the lumen is wide. After a first
 * walk, the sweep ratio rho_max |e_perp| / (d . tau) of every segment is measured (rho_max
 * the largest distance of the vertices there); where it exceeds SweepLimit the tangents
 * around the segment are diffused (T_i <- normalize(T_(i-1) + 2 T_i + T_(i+1)), which leaves
 * circular arcs and straight lines unchanged and spreads a kink's turn over more samples)
 * until it does not, and the walk is repeated with the tilted planes. Points and arc lengths
 * are kept. RegularisedSamples and MaximumPlaneTilt say what changed.
 *
 * Fold-over and overhang, two different things:
 * - A sheet triangle is FOLDED OVER when the piecewise-linear map reverses its orientation
 *   relative to the surface: its sheet normal m (vertex order) and the surface normal n
 *   (same order) carried into the sheet by the map's Jacobian, J^-T n summed over the
 *   corners, point to opposite sides (m . J^-T n <= 0), or the normal planes cross at one of
 *   its corners (the sweep denominator D = d . tau - (P - C) . e <= 0, where J's determinant
 *   changes sign). This is the map's non-injectivity (at bends, or where the centerline leaves
 *   the lumen); the sheet shows such a piece of wall mirrored and overlapping its neighbours.
 *   It does not depend on which way the surface's normals point.
 * - A sheet triangle OVERHANGS when the sheet, though a faithful image, is not a height field
 *   over (x, y) there: its (x, y) area has the sign opposite to the plain wall's (with (T, N, B)
 *   right-handed, a triangle whose normal points into the lumen is counter-clockwise seen
 *   from +z). A polyp (a ball centred on the wall) has flanks perpendicular to the wall that
 *   curve back over its base, so its rim overhangs in the radial mapping although the map is
 *   injective there; steep fold flanks can too.
 * - An INVERTED SLIVER is reversed in the sheet although the planes do not cross, and is
 *   thinner there than the map's own bending over it: the sheet's straight edges are chords
 *   of the curved images of the surface's edges, and a needle triangle (flying edges makes
 *   a few, 0.001 mm^2 against a typical 0.3 mm^2) can turn over between its chords. Such a
 *   triangle is counted when its sheet thickness (twice its area over its longest edge) is
 *   at most twice the distance between the image of its longest edge's middle and the
 *   chord's middle; it is not a fold-over of the map and overlaps its neighbours by no more
 *   than that distance. Reversed triangles that are thicker are fold-overs.
 * - DEGENERATE: zero area in the sheet (none of the above is tested).
 * TriangleFlags holds, per sheet triangle, the bits of SheetTriangleFlag.
 *
 * AxialStretch (per vertex): sheet x per mm along the centerline's direction on the surface,
 * L |tau| / D, which is 1 / (1 - kappa rho cos(theta - theta_k)) at distance rho from an arc of
 * curvature kappa bending towards theta_k: the inner side of a bend is stretched, the outer
 * compressed. CircumferentialStretch: R_ref / rho. A tube bent along its axis has Gaussian
 * curvature, so no flat sheet preserves lengths on it; with x = arc length (straight fold
 * ridges across the sheet, the stretch axis along x) the sheet's lengths along x differ from
 * the surface's by exactly AxialStretch, and a feature's sheet size by that factor.
 *
 * Bad input (std::invalid_argument, message naming the problem and the fix): empty or invalid
 * surface, fewer than two centerline points, repeated points, mismatched frame or arc-length
 * arrays, a closed surface (no boundary: e.g. a sphere, or a lumen capped at its ends), a
 * triangle that surrounds the centerline (the surface closes over it), and a surface that is
 * not a tube around the centerline (fewer than two boundary loops winding once around it: a
 * flat sheet, or a centerline far from or outside the surface).
 */
#ifndef FoldRemoval_Flatten_h
#define FoldRemoval_Flatten_h

#include "RotationMinimizingFrame.h"
#include "TriangleMesh.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace foldremoval
{

/// A centerline: points, and optionally their frames and arc lengths (e.g. the output of
/// ComputeCenterline). Empty Frames: rotation-minimizing frames are computed (first Normal
/// an arbitrary perpendicular). Empty ArcLength: cumulative chord length.
struct FlattenCenterline
{
  std::vector<Eigen::Vector3d> Points;
  std::vector<Frame> Frames;
  std::vector<double> ArcLength;
};

struct FlattenOptions
{
  double CutAngle = 0.0; ///< rad, around the tangent from Normal towards Binormal
  double ReferenceRadius =
    0.0; ///< mm; <= 0: the median distance of the vertices from the centerline
  /// Largest sweep ratio allowed before the planes are tilted (see the file comment); at 0.8
  /// the inner wall of a bend is laid out stretched at most 1 / (1 - 0.8) = 5 times along x.
  /// <= 0: never tilt them (the given tangents are used as they are).
  double SweepLimit = 0.8;
  /// Called with the fraction done; return false to abort (result.Aborted = true, empty sheet).
  std::function<bool(double)> Progress;
};

/// Where an output vertex comes from: the point (1 - Weight) A + Weight B of the input.
/// A copy of input vertex v has A = B = v and Weight 0.
struct FlattenSource
{
  int A = -1;
  int B = -1;
  double Weight = 0.0;
  int Nearest() const { return this->Weight <= 0.5 ? this->A : this->B; }
};

/// Bits of FlattenResult::TriangleFlags (see the file comment).
enum SheetTriangleFlag : std::uint8_t
{
  SheetTriangleFoldedOver = 1, ///< the map reverses the triangle's orientation
  SheetTriangleOverhang = 2,   ///< (x, y) orientation against the plain wall's: not a height field
  SheetTriangleDegenerate = 4, ///< zero area in the sheet
  SheetTriangleInvertedSliver = 8 ///< reversed only by the map's bending over a needle triangle
};

struct DistortionStatistics
{
  int Count = 0;
  double Mean = 0.0, StandardDeviation = 0.0, Minimum = 0.0, Maximum = 0.0;
  double Median = 0.0, Percentile5 = 0.0, Percentile95 = 0.0;
};

struct FlattenResult
{
  TriangleMesh Sheet;                 ///< (x, y, z) as in the file comment, mm
  std::vector<FlattenSource> Sources; ///< per output vertex
  std::vector<double> ArcLength;      ///< s, mm
  std::vector<double> Angle;          ///< phi, rad from the cut, [0, 2 pi] (2 pi on the far edge)
  std::vector<double> Radius;         ///< rho, mm
  PointMatrix OriginalCoordinates;    ///< the vertex's 3-D position on the tube
  std::vector<double>
    AxialStretch; ///< sheet x per mm along the centerline's direction (file comment)
  std::vector<double> CircumferentialStretch; ///< R_ref / rho
  std::vector<std::uint8_t> TriangleFlags;    ///< per sheet triangle, SheetTriangleFlag bits

  double ReferenceRadius = 0.0;   ///< R_ref used, mm
  double Width = 0.0;             ///< 2 pi R_ref, mm
  int CutTriangles = 0;           ///< input triangles split at the cut
  int CutVertices = 0;            ///< new vertices on the cut (each counted once, stored twice)
  int DuplicatedVertices = 0;     ///< input vertices on the cut stored twice
  int FoldedTriangles = 0;        ///< sheet triangles the map folds over (file comment)
  int OverhangingTriangles = 0;   ///< sheet triangles that overhang in (x, y) (file comment)
  int DegenerateTriangles = 0;    ///< sheet triangles with (near) zero area
  int InvertedSlivers = 0;        ///< needle triangles reversed by the map's bending (file comment)
  int RegularisedSamples = 0;     ///< centerline samples whose plane was tilted
  double MaximumPlaneTilt = 0.0;  ///< deg, the largest tilt
  double SweepRatioBefore = 0.0;  ///< the largest sweep ratio of the given centerline
  double SweepRatioAfter = 0.0;   ///< and of the planes used
  int BoundaryLoops = 0;          ///< boundary loops of the input
  int WindingLoops = 0;           ///< of them, loops winding once around the centerline
  DistortionStatistics AreaRatio; ///< sheet / 3-D triangle area (sheet area in 3-D, z included)
  DistortionStatistics EdgeLengthRatio; ///< sheet / 3-D edge length
  bool Aborted = false;
};

/// Flattens a tube surface (see the file comment). Throws std::invalid_argument on bad input.
FlattenResult FlattenTube(const TriangleMesh& surface, const FlattenCenterline& centerline,
  const FlattenOptions& options = FlattenOptions());

/// Statistics of a list of values (sorted copy for the quantiles).
DistortionStatistics ComputeStatistics(std::vector<double> values);

} // namespace foldremoval

#endif
