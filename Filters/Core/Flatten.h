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
 * Orientation: with (T, N, B) right-handed, a triangle whose normal points into the lumen is
 * counter-clockwise seen from +z in the sheet. A triangle is flipped when the sign of its
 * (x, y) area is opposite to the input's orientation (the sign of the area-weighted sum of
 * normal . inward direction over the input).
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
  double CutAngle = 0.0;        ///< rad, around the tangent from Normal towards Binormal
  double ReferenceRadius = 0.0; ///< mm; <= 0: the median distance of the vertices from the centerline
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

struct DistortionStatistics
{
  int Count = 0;
  double Mean = 0.0, StandardDeviation = 0.0, Minimum = 0.0, Maximum = 0.0;
  double Median = 0.0, Percentile5 = 0.0, Percentile95 = 0.0;
};

struct FlattenResult
{
  TriangleMesh Sheet;                ///< (x, y, z) as in the file comment, mm
  std::vector<FlattenSource> Sources; ///< per output vertex
  std::vector<double> ArcLength;     ///< s, mm
  std::vector<double> Angle;         ///< phi, rad from the cut, [0, 2 pi] (2 pi on the far edge)
  std::vector<double> Radius;        ///< rho, mm
  PointMatrix OriginalCoordinates;   ///< the vertex's 3-D position on the tube

  double ReferenceRadius = 0.0;      ///< R_ref used, mm
  double Width = 0.0;                ///< 2 pi R_ref, mm
  int CutTriangles = 0;              ///< input triangles split at the cut
  int CutVertices = 0;               ///< new vertices on the cut (each counted once, stored twice)
  int DuplicatedVertices = 0;        ///< input vertices on the cut stored twice
  int FlippedTriangles = 0;          ///< output triangles with the wrong (x, y) orientation
  int DegenerateTriangles = 0;       ///< output triangles with (near) zero (x, y) area
  int BoundaryLoops = 0;             ///< boundary loops of the input
  int WindingLoops = 0;              ///< of them, loops winding once around the centerline
  DistortionStatistics AreaRatio;    ///< sheet / 3-D triangle area (sheet area in 3-D, z included)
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
