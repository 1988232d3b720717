/**
 * @file Flatten.h
 * @brief Cuts a tube surface (the colon wall) open along a line parallel to its centerline
 * and lays it out as a sheet, VTK-free.
 *
 * Tube coordinates of a vertex P: the centerline point C(s) whose normal plane contains P
 * (C piecewise linear between the centerline's points, the tangent and Normal interpolated
 * linearly along each segment, C and the tangent continued beyond the ends), rho =
 * |P - C(s)| and theta, the angle of P - C(s) from Normal towards Binormal. These planes
 * sweep space without gaps or overlaps within a bend radius of the line, so s changes
 * continuously along the tube, also on the inside of bends. s is found by a walk over the
 * mesh from one seed vertex per connected component, each vertex looking only near the arc
 * length of the vertex it was reached from. Where the planes would cross inside the surface
 * (the sweep ratio rho_max |e_perp| / (d . tau) of a segment above SweepLimit) the tangents
 * around it are diffused and the walk repeated; RegularisedSamples and MaximumPlaneTilt say
 * what changed.
 *
 * Sheet (mm): x = s, y = phi R_ref, z = R_ref - rho (the Radial map), with phi = theta -
 * CutAngle wrapped to [0, 2 pi) and R_ref the reference radius (by default the median rho of
 * the vertices). The LocalFrame map (an option) measures y on and around each cap (polyp-like
 * bump) as arc length at the point's own radius from the cap's apex angle phi0, y = R_ref phi0
 * + rho (phi - phi0), so a polyp high on a fold keeps its 3-D width (FlattenLocalFrame.h). z is
 * the height towards the lumen's centre: folds and polyps stand up (+z), the plain wall is
 * near z = 0. Triangles that straddle the cut (phi = 0) are clipped there: the new vertices
 * are made twice, at y = 0 and at y = W = 2 pi R_ref, so the sheet has two clean long edges.
 * Every input vertex appears once, except one on the cut used from both sides, which
 * appears twice. Sources says, per output vertex, where it came from (values interpolate
 * with Weight, labels take Nearest()).
 *
 * TriangleFlags holds, per sheet triangle, the bits of SheetTriangleFlag:
 * - FOLDED OVER: the map reverses the triangle's orientation (its sheet normal against the
 *   surface normal carried through the map's Jacobian, J^-T n), or the normal planes cross
 *   at a corner or between its corners' arc lengths. The map is not injective there.
 * - OVERHANG: a faithful image that is not a height field over (x, y): its (x, y) area has
 *   the sign opposite to the plain wall's (a polyp's rim, a steep fold flank).
 * - INVERTED SLIVER: a needle triangle reversed only because the sheet keeps the chords of
 *   its curved image: no thicker than twice the chord error at its longest edge's middle.
 * - DEGENERATE: zero area in the sheet.
 *
 * AxialStretch (per vertex): sheet x per mm along the centerline's direction, L |tau| / D,
 * 1 / (1 - kappa rho cos(theta - theta_k)) on an arc of curvature kappa bending towards
 * theta_k. CircumferentialStretch: sheet y per mm of rho dphi (R_ref / rho on the Radial map).
 *
 * Documentation/Design/Flatten.md explains the map, the plane tilting, the cut and the
 * triangle classification step by step, with the reasons for each choice.
 *
 * @warning Bad input throws std::invalid_argument with a message naming the problem and the
 * fix: empty or invalid surface, fewer than two centerline points, repeated points,
 * mismatched frame or arc-length arrays, a closed surface (no boundary: e.g. a sphere, or a
 * lumen capped at its ends), a triangle that surrounds the centerline (the surface closes
 * over it), and a surface that is not a tube around the centerline (fewer than two boundary
 * loops winding once around it: a flat sheet, or a centerline far from or outside it).
 *
 * @sa Centerline.h, RotationMinimizingFrame.h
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

/// How the circumference is laid out across the sheet (Flatten.h, FlattenLocalFrame.h).
enum class FlattenMap
{
  Radial = 0, ///< the paper's: y = phi R_ref, z = R_ref - rho
  LocalFrame =
    1 ///< y = R_ref phi0 + rho (phi - phi0), phi0 a cap's apex angle (FlattenLocalFrame.h)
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
  /// The circumferential map; LocalFrame lays polyps out at their 3-D width.
  FlattenMap Map = FlattenMap::Radial;
  /// mm, LocalFrame only: the radius of the cap test around an apex (about a polyp's
  /// diameter); the apex's angle holds within 1.4 times it, blended out to 2 times it. Must be
  /// positive and at most 1000.
  double FrameRadius = 6.0;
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
  std::vector<double> CircumferentialStretch; ///< sheet y per mm of rho dphi (R_ref / rho radial)
  std::vector<double> FrameOffset;         ///< phi - phi0, rad (0 on the radial map and at the cut)
  std::vector<std::uint8_t> TriangleFlags; ///< per sheet triangle, SheetTriangleFlag bits

  double ReferenceRadius = 0.0;   ///< R_ref used, mm
  double Width = 0.0;             ///< 2 pi R_ref, mm
  int CutTriangles = 0;           ///< input triangles split at the cut
  int CutVertices = 0;            ///< new vertices on the cut (each counted once, stored twice)
  int DuplicatedVertices = 0;     ///< input vertices on the cut stored twice
  int FoldedTriangles = 0;        ///< sheet triangles the map folds over (file comment)
  int OverhangingTriangles = 0;   ///< sheet triangles that overhang in (x, y) (file comment)
  int DegenerateTriangles = 0;    ///< sheet triangles with (near) zero area
  int InvertedSlivers = 0;        ///< needle triangles reversed by the map's bending (file comment)
  int Caps = 0;                   ///< LocalFrame: caps (polyp-like bumps) laid out in their frame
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
