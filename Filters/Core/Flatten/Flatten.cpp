#include "Flatten.h"

#include "FlattenLocalFrame.h"
#include "FlattenMesh.h"
#include "FlattenProjector.h"
#include "ProgressReporter.h"
#include "Statistics.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace foldremoval
{
namespace
{

using flatten::Adjacency;
using flatten::CenterlineProjector;
using flatten::EdgeKey;
using flatten::Projection;

/// Vertices within this fraction of the mean edge length of the cut (along the circumference)
/// are moved onto it.
constexpr double CutSnapFraction = 0.05;

constexpr double kTwoPi = 2.0 * M_PI;

/// Angle wrapped to (-pi, pi].
double WrapSigned(double a)
{
  a = std::fmod(a, kTwoPi);
  if (a <= -M_PI)
  {
    a += kTwoPi;
  }
  else if (a > M_PI)
  {
    a -= kTwoPi;
  }
  return a;
}

/// Angle wrapped to [0, 2 pi).
double WrapPositive(double a)
{
  a = std::fmod(a, kTwoPi);
  if (a < 0.0)
  {
    a += kTwoPi;
  }
  if (a >= kTwoPi)
  {
    a = 0.0;
  }
  return a;
}

Eigen::Vector3d Vertex(const TriangleMesh& mesh, int v)
{
  return mesh.Points.row(v).transpose();
}

// ---------------------------------------------------------------------------------------
// Input.

/// The centerline's arc length and frames, given or computed, checked.
struct CheckedCenterline
{
  std::vector<double> ArcLength;
  std::vector<Frame> Frames;
};

/// Throws unless the surface has triangles and passes ValidateTriangleMesh.
void ValidateSurface(const TriangleMesh& surface)
{
  if (surface.NumberOfPoints() == 0 || surface.NumberOfTriangles() == 0)
  {
    throw std::invalid_argument(
      "Colon flatten: the surface is empty (no points or no triangles); connect the "
      "lumen surface to the Input port.");
  }
  const MeshCheck check = ValidateTriangleMesh(surface, 0.0, false);
  if (!check.Ok)
  {
    throw std::invalid_argument("Colon flatten: the surface is invalid: " + check.Problem +
      ". Clean the surface (e.g. Clean and Triangulate filters) first.");
  }
} // ValidateSurface

/// Throws unless the centerline has at least two distinct, finite points of sane size.
void ValidateCenterlinePoints(const std::vector<Eigen::Vector3d>& points)
{
  const std::size_t nc = points.size();
  if (nc < 2)
  {
    std::ostringstream msg;
    msg << "Colon flatten: the centerline has " << nc
        << " point(s); it needs at least two. Connect a centerline polyline (e.g. from Colon "
           "Centerline) "
           "to the Centerline port.";
    throw std::invalid_argument(msg.str());
  }
  for (const auto& p : points)
  {
    if (!p.allFinite())
    {
      throw std::invalid_argument(
        "Colon flatten: the centerline has a NaN or infinite coordinate; recompute it.");
    }
    if (p.cwiseAbs().maxCoeff() > MaximumCoordinateMagnitude)
    {
      throw std::invalid_argument(
        "Colon flatten: the centerline has a coordinate beyond 1e15 mm (lengths would "
        "overflow); give it in mm, as the surface.");
    }
  }
  for (std::size_t j = 0; j + 1 < nc; ++j)
  {
    if (!((points[j + 1] - points[j]).norm() > 0.0))
    {
      std::ostringstream msg;
      msg << "Colon flatten: centerline points " << j << " and " << j + 1
          << " coincide; remove repeated points (e.g. Clean filter) or recompute the centerline.";
      throw std::invalid_argument(msg.str());
    }
  }
} // ValidateCenterlinePoints

/// The centerline's arc length (given, else cumulative chord length) and frames (given,
/// else rotation-minimizing); throws when an array does not match the points, the arc
/// length does not increase, or a frame is degenerate.
CheckedCenterline CheckCenterlineArrays(const FlattenCenterline& centerline)
{
  const std::size_t nc = centerline.Points.size();
  if (!centerline.Frames.empty() && centerline.Frames.size() != nc)
  {
    throw std::invalid_argument(
      "Colon flatten: the centerline's frame arrays do not have one entry per point; "
      "recompute the centerline.");
  }
  if (!centerline.ArcLength.empty() && centerline.ArcLength.size() != nc)
  {
    throw std::invalid_argument(
      "Colon flatten: the centerline's ArcLength array does not have one value per point.");
  }
  CheckedCenterline out;
  out.ArcLength =
    centerline.ArcLength.empty() ? CumulativeArcLength(centerline.Points) : centerline.ArcLength;
  for (std::size_t j = 0; j + 1 < nc; ++j)
  {
    if (!(out.ArcLength[j + 1] > out.ArcLength[j]) ||
      !(std::abs(out.ArcLength[j + 1]) <= MaximumCoordinateMagnitude) ||
      !(std::abs(out.ArcLength[j]) <= MaximumCoordinateMagnitude))
    {
      throw std::invalid_argument(
        "Colon flatten: the centerline's ArcLength must increase strictly along the "
        "polyline and stay within 1e15 mm; recompute it or drop the array.");
    }
  }
  out.Frames = centerline.Frames;
  if (out.Frames.empty())
  {
    out.Frames = RotationMinimizingFrames(centerline.Points, Eigen::Vector3d::Zero());
  }
  for (const auto& f : out.Frames)
  {
    if (!f.Tangent.allFinite() || !f.Normal.allFinite() || f.Tangent.norm() < 1e-12 ||
      (f.Normal - f.Normal.dot(f.Tangent.normalized()) * f.Tangent.normalized()).norm() < 1e-9)
    {
      throw std::invalid_argument(
        "Colon flatten: a centerline frame is degenerate (zero tangent, or normal "
        "parallel to the tangent); recompute the centerline's frames.");
    }
  }
  return out;
} // CheckCenterlineArrays

void ValidateOptions(const FlattenOptions& options)
{
  if (!std::isfinite(options.CutAngle) ||
    !(std::abs(options.ReferenceRadius) <= MaximumCoordinateMagnitude) ||
    std::isnan(options.SweepLimit))
  {
    throw std::invalid_argument(
      "Colon flatten: the cut angle, reference radius and sweep limit must be numbers "
      "(finite cut angle, reference radius at most 1e15 mm).");
  }
  if (options.Map != FlattenMap::Radial && options.Map != FlattenMap::LocalFrame)
  {
    throw std::invalid_argument(
      "Colon flatten: unknown circumferential map; use 0 (Radial) or 1 (Local Frame).");
  }
  if (options.Map == FlattenMap::LocalFrame &&
    !(options.FrameRadius > 0.0 && options.FrameRadius <= 1000.0))
  {
    std::ostringstream msg;
    msg << "Colon flatten: the frame radius is " << options.FrameRadius
        << " mm; it must be positive and at most 1000 mm (about a polyp's diameter, e.g. 5 mm), "
           "or use the Radial map.";
    throw std::invalid_argument(msg.str());
  }
} // ValidateOptions

// ---------------------------------------------------------------------------------------
// Tube coordinates.

/// Tube coordinates of every vertex by a breadth-first walk over the mesh: a seed per
/// connected component is projected onto the whole centerline, every other vertex onto the
/// part near the arc length of the vertex it was reached from. Reports progress from
/// progressLo to progressHi.
void WalkTubeCoordinates(const TriangleMesh& surface, const Adjacency& adj,
  const CenterlineProjector& projector, const ProgressReporter& progress, double progressLo,
  double progressHi, std::vector<Projection>& proj)
{
  const Eigen::Index nv = surface.NumberOfPoints();
  const int n = projector.Count();
  std::vector<char> done(nv, 0);
  std::deque<int> queue;
  Eigen::Index processed = 0;
  // About 64 reports over the walk (at most 16384 vertices apart).
  const Eigen::Index reportEvery =
    std::max<Eigen::Index>(1, std::min<Eigen::Index>(16384, nv / 64));
  for (Eigen::Index seed = 0; seed < nv; ++seed)
  {
    if (done[seed])
    {
      continue;
    }
    proj[seed] = projector.Search(Vertex(surface, static_cast<int>(seed)), -1, n - 1);
    done[seed] = 1;
    queue.push_back(static_cast<int>(seed));
    while (!queue.empty())
    {
      const int u = queue.front();
      queue.pop_front();
      if (++processed % reportEvery == 0)
      {
        progress.Report(progressLo + (progressHi - progressLo) * processed / nv);
      }
      const Eigen::Vector3d pu = Vertex(surface, u);
      for (int k = adj.Offsets[u]; k < adj.Offsets[u + 1]; ++k)
      {
        const int v = adj.Neighbours[k];
        if (done[v])
        {
          continue;
        }
        const Eigen::Vector3d pv = Vertex(surface, v);
        const double window = 4.0 * (pv - pu).norm() + 2.0 * projector.LongestSegment();
        proj[v] = projector.SearchNear(pv, proj[u].S, window);
        done[v] = 1;
        queue.push_back(v);
      }
    }
  }
} // WalkTubeCoordinates

/// Curvature-limited planes: where the given centerline's tangent turns faster than the
/// surface's distance from it allows, its normal planes cross inside the surface and the
/// map folds over; those planes are tilted (flatten::RegulariseTangents), measured against
/// the largest distance of the vertices nearest to each sample. Reports what changed in
/// result; when a plane tilted, the projector takes the new planes and returns true.
bool TiltCrossingPlanes(const std::vector<Projection>& proj,
  const std::vector<Eigen::Vector3d>& points, const CheckedCenterline& line, double sweepLimit,
  CenterlineProjector& projector, FlattenResult& result)
{
  const int n = projector.Count();
  std::vector<double> rhoMax(n, 0.0);
  for (const Projection& pr : proj)
  {
    const int j =
      pr.Segment <= -1 ? 0 : (pr.Segment >= n - 1 ? n - 1 : pr.Segment + (pr.T > 0.5 ? 1 : 0));
    if (std::isfinite(pr.Distance))
    {
      rhoMax[j] = std::max(rhoMax[j], pr.Distance);
    }
  }
  std::vector<Frame> planes = line.Frames;
  const flatten::PlaneRegularisation regularised =
    flatten::RegulariseTangents(points, rhoMax, sweepLimit, planes);
  result.RegularisedSamples = regularised.ChangedSamples;
  result.MaximumPlaneTilt = regularised.MaximumTilt;
  result.SweepRatioBefore = regularised.WorstBefore;
  result.SweepRatioAfter = regularised.WorstAfter;
  if (regularised.ChangedSamples == 0)
  {
    return false;
  }
  projector = CenterlineProjector(points, planes, line.ArcLength);
  return true;
} // TiltCrossingPlanes

/// The requested reference radius when positive, else the median distance of the vertices
/// from the centerline; throws when that is 0.
double ReferenceRadiusOf(const std::vector<Projection>& proj, double requested)
{
  std::vector<double> rho(proj.size());
  for (std::size_t v = 0; v < proj.size(); ++v)
  {
    rho[v] = proj[v].Distance;
  }
  const double medianRho = Median(std::move(rho));
  const double radius = requested > 0.0 ? requested : medianRho;
  if (!(radius > 0.0))
  {
    throw std::invalid_argument(
      "Colon flatten: the surface's points lie on the centerline (median distance 0); "
      "the surface is not a tube around it.");
  }
  return radius;
} // ReferenceRadiusOf

// ---------------------------------------------------------------------------------------
// Is it a tube around the centerline?

/// Throws when a triangle's corners turn once around the centerline (the surface closes
/// over it).
void ThrowIfTriangleSurrounds(const TriangleMesh& surface, const std::vector<double>& phi)
{
  for (Eigen::Index t = 0; t < surface.NumberOfTriangles(); ++t)
  {
    double turn = 0.0;
    for (int e = 0; e < 3; ++e)
    {
      turn += WrapSigned(phi[surface.Triangles(t, (e + 1) % 3)] - phi[surface.Triangles(t, e)]);
    }
    if (std::abs(turn) > M_PI)
    {
      std::ostringstream msg;
      msg << "Colon flatten: triangle " << t
          << " surrounds the centerline: the surface closes over it (a cap at "
          << "an end of the tube?). Clip the surface open at the ends, or use a centerline that "
             "stays inside "
             "the open tube.";
      throw std::invalid_argument(msg.str());
    }
  }
} // ThrowIfTriangleSurrounds

/// Boundary loops that wind once around the centerline.
int CountWindingLoops(const std::vector<std::vector<int>>& loops, const std::vector<double>& phi)
{
  int winding = 0;
  for (const auto& loop : loops)
  {
    double turn = 0.0;
    for (std::size_t i = 0; i < loop.size(); ++i)
    {
      turn += WrapSigned(phi[loop[(i + 1) % loop.size()]] - phi[loop[i]]);
    }
    if (std::abs(std::abs(turn) - kTwoPi) < 0.5 * M_PI)
    {
      ++winding;
    }
  }
  return winding;
} // CountWindingLoops

/// Throws unless the surface is a tube around the centerline: open, no triangle around the
/// centerline, and at least two boundary loops winding once around it. Records the loops in
/// result.
void CheckTube(
  const TriangleMesh& surface, const std::vector<double>& phi, double rRef, FlattenResult& result)
{
  const auto loops = flatten::BoundaryLoops(surface);
  result.BoundaryLoops = static_cast<int>(loops.size());
  if (loops.empty())
  {
    throw std::invalid_argument(
      "Colon flatten: the surface is closed (it has no boundary, like a sphere, or a "
      "lumen surface capped at both ends), so it cannot be cut open into a sheet. "
      "Use a surface that is open where the colon segment ends (e.g. clip off the caps).");
  }
  ThrowIfTriangleSurrounds(surface, phi);
  result.WindingLoops = CountWindingLoops(loops, phi);
  if (result.WindingLoops < 2)
  {
    // How much of the circle the vertices cover, and their median distance, say which it is.
    std::vector<char> sector(36, 0);
    for (const double angle : phi)
    {
      sector[std::min(35, static_cast<int>(angle / kTwoPi * 36))] = 1;
    }
    const int covered = static_cast<int>(std::count(sector.begin(), sector.end(), 1));
    std::ostringstream msg;
    msg << "Colon flatten: the surface is not a tube around the centerline: " << result.WindingLoops
        << " of its " << loops.size()
        << " boundary loop(s) go around the centerline (a tube open at both ends has two), "
        << "its points cover " << covered * 10
        << " of 360 degrees around it, at a median distance of " << rRef
        << " mm. Either the surface is not a tube (e.g. a flat sheet), or the centerline lies "
           "outside it or far "
           "from it: use the centerline computed for this surface, in the same coordinates.";
    throw std::invalid_argument(msg.str());
  }
} // CheckTube

// ---------------------------------------------------------------------------------------
// The cut.

/// The input's mean edge length (first edge of each triangle) and how close to the cut a
/// vertex is moved onto it: CutSnapFraction of the mean edge, but at most half the mean of
/// the vertices' shortest edges, so that a mesh of long thin triangles keeps its vertices.
struct EdgeScales
{
  double MeanEdge = 0.0;
  double SnapLength = 0.0;
};

EdgeScales EdgeScalesOf(const TriangleMesh& surface)
{
  const Eigen::Index nv = surface.NumberOfPoints();
  const Eigen::Index nt = surface.NumberOfTriangles();
  double meanEdge = 0.0;
  std::vector<double> shortestEdge(nv, std::numeric_limits<double>::infinity());
  for (Eigen::Index t = 0; t < nt; ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      const int a = surface.Triangles(t, e), b = surface.Triangles(t, (e + 1) % 3);
      const double length = (Vertex(surface, b) - Vertex(surface, a)).norm();
      shortestEdge[a] = std::min(shortestEdge[a], length);
      shortestEdge[b] = std::min(shortestEdge[b], length);
      meanEdge += e == 0 ? length : 0.0;
    }
  }
  meanEdge /= nt;
  double meanShortestEdge = 0.0;
  for (Eigen::Index v = 0; v < nv; ++v)
  {
    meanShortestEdge += std::isfinite(shortestEdge[v]) ? shortestEdge[v] / nv : 0.0;
  }
  EdgeScales scales;
  scales.MeanEdge = meanEdge;
  scales.SnapLength = std::min(CutSnapFraction * meanEdge, 0.5 * meanShortestEdge);
  return scales;
} // EdgeScalesOf

/// Moves the vertices within snapLength of the cut (along the circumference) onto it, so
/// that the cut's new vertices make no sliver triangles next to them.
void SnapToCut(const std::vector<Projection>& proj, double snapLength, std::vector<double>& phi)
{
  for (std::size_t v = 0; v < phi.size(); ++v)
  {
    const double snap = snapLength / std::max(proj[v].Distance, 1e-12);
    if (phi[v] < snap || kTwoPi - phi[v] < snap)
    {
      phi[v] = 0.0;
    }
  }
} // SnapToCut

/// The sheet's vertices as they are made, with per vertex the map's Jacobian
/// inverse-transposed (it carries a surface normal into the sheet) and the sweep
/// denominator D (<= 0: the normal planes cross there), for the classification.
/// Per vertex, sheet y per mm around the circumference (3-D rho dphi): R_ref / rho on the
/// radial map; on the local-frame map (R_ref k + rho (1 - k)) / rho, with k = dphi0 / dphi
/// fitted over the vertex's edges (k = 1 where phi0 = phi).
std::vector<double> CircumferentialStretchOf(const Adjacency& adj,
  const std::vector<Projection>& proj, const std::vector<double>& phi,
  const std::vector<double>& delta, double rRef)
{
  std::vector<double> stretch(proj.size(), 0.0);
  for (std::size_t v = 0; v < proj.size(); ++v)
  {
    const double rho = proj[v].Distance;
    if (!(rho > 0.0))
    {
      continue;
    }
    double aa = 0.0, ab = 0.0;
    for (int e = adj.Offsets[v]; e < adj.Offsets[v + 1]; ++e)
    {
      const int u = adj.Neighbours[e];
      const double a = WrapSigned(phi[u] - phi[v]);
      aa += a * a;
      ab += a * (a - (delta[u] - delta[v]));
    }
    const double k = aa > 0.0 ? ab / aa : 1.0;
    stretch[v] = (rRef * k + rho * (1.0 - k)) / rho;
  }
  return stretch;
} // CircumferentialStretchOf

struct SheetVertices
{
  std::vector<Eigen::Vector3d> Sheet, Original;
  std::vector<FlattenSource> Sources;
  std::vector<double> S, Angle, Rho, Sweep, Axial, Circumferential, Delta;
  std::vector<Eigen::Matrix3d> NormalMap;

  /// Adds the image of point p3 (projection pr) at angle from the cut, delta = phi - phi0 from
  /// its reference angle (0: the radial map) and its circumferential stretch; returns its
  /// index.
  int Add(const CenterlineProjector& projector, double rRef, const Eigen::Vector3d& p3,
    const Projection& pr, double angle, const FlattenSource& src, double delta,
    double circumferential)
  {
    double y = angle * rRef, z = rRef - pr.Distance;
    if (delta != 0.0)
    {
      flatten::LocalFrameImage(angle, pr.Distance, delta, rRef, y, z);
    }
    this->Sheet.emplace_back(pr.S, y, z);
    this->Circumferential.push_back(circumferential);
    this->Delta.push_back(delta);
    this->Sources.push_back(src);
    this->S.push_back(pr.S);
    this->Angle.push_back(angle);
    this->Rho.push_back(pr.Distance);
    this->Original.push_back(p3);
    Eigen::Matrix3d J;
    double axial = 0.0;
    const double D = projector.Jacobian(pr, rRef, J, axial);
    this->Axial.push_back(std::isfinite(axial) ? axial : 0.0);
    if (delta != 0.0)
    {
      // The local frame's y = R phi0 + rho (phi - phi0) as a function of the radial map's
      // y_r = R phi and z_r = R - rho, phi0 held fixed (det rho / R > 0).
      const double k = pr.Distance / rRef;
      Eigen::Matrix3d G;
      G << 1.0, 0.0, 0.0, 0.0, k, -delta, 0.0, 0.0, 1.0;
      J = G * J;
    }
    Eigen::Matrix3d inverse;
    bool invertible = false;
    if (J.allFinite())
    {
      J.computeInverseWithCheck(inverse, invertible);
    }
    this->NormalMap.push_back(
      invertible ? Eigen::Matrix3d(inverse.transpose()) : Eigen::Matrix3d::Zero());
    this->Sweep.push_back(invertible && std::isfinite(D) ? D : 0.0);
    return static_cast<int>(this->Sheet.size()) - 1;
  }
};

/**
 * Lays the input's triangles out in the sheet, clipped at the cut. The output vertices are
 * the input's first (at their angle from the cut), then, on demand, the cut's new vertices
 * (each twice: y = 0 and y = W) and the far-edge copies (y = W) of input vertices on the cut.
 */
class SheetCutter
{
public:
  /// delta: per input vertex, phi - phi0 (0 everywhere: the radial map); circumferential:
  /// its circumferential stretch.
  SheetCutter(const TriangleMesh& surface, const std::vector<Projection>& proj,
    const std::vector<double>& phi, const CenterlineProjector& projector, double rRef,
    const std::vector<double>& delta, const std::vector<double>& circumferential)
    : Surface(surface)
    , Proj(proj)
    , Phi(phi)
    , Projector(projector)
    , RRef(rRef)
  {
    const Eigen::Index nv = surface.NumberOfPoints();
    const std::size_t reserve = nv + nv / 8;
    this->Vertices.Sheet.reserve(reserve);
    this->Vertices.Sources.reserve(reserve);
    this->Vertices.NormalMap.reserve(reserve);
    for (Eigen::Index v = 0; v < nv; ++v)
    {
      this->Vertices.Add(this->Projector, this->RRef, Vertex(surface, static_cast<int>(v)), proj[v],
        phi[v], { static_cast<int>(v), static_cast<int>(v), 0.0 }, delta[v], circumferential[v]);
    }
    this->HighCopy.assign(nv, -1);
    this->LowUsed.assign(nv, 0);
    this->Triangles.reserve(surface.NumberOfTriangles() + surface.NumberOfTriangles() / 16);
  }

  /// Emits input triangle t: as it is, or split at the cut into its near part (u <= 2 pi,
  /// cut at y = W) and its far part (u >= 2 pi, shifted by -2 pi, cut at y = 0).
  void AddTriangle(Eigen::Index t)
  {
    const int corner[3] = { this->Surface.Triangles(t, 0), this->Surface.Triangles(t, 1),
      this->Surface.Triangles(t, 2) };
    // Unwrap the corners' angles to within pi of the first, then shift so the smallest
    // turn count is 0: u = phi + 2 pi k with k in {0, 1}.
    int k[3] = { 0, 0, 0 };
    for (int c = 1; c < 3; ++c)
    {
      const double d = this->Phi[corner[c]] - this->Phi[corner[0]];
      k[c] = d > M_PI ? -1 : (d < -M_PI ? 1 : 0);
    }
    const int kMin = std::min({ k[0], k[1], k[2] });
    double u[3];
    bool crosses = false;
    for (int c = 0; c < 3; ++c)
    {
      k[c] -= kMin;
      u[c] = this->Phi[corner[c]] + kTwoPi * k[c];
      crosses = crosses || u[c] > kTwoPi;
    }
    if (crosses)
    {
      this->ClipAtCut(corner, u);
      return;
    }
    std::vector<int> poly(3);
    for (int c = 0; c < 3; ++c)
    {
      if (u[c] >= kTwoPi) // on the cut, seen from the far side
      {
        poly[c] = this->HighCopyOf(corner[c]);
      }
      else
      {
        poly[c] = corner[c];
        this->LowUsed[corner[c]] = 1;
      }
    }
    this->EmitPolygon(poly);
  }

  /// Writes the sheet into result. An on-cut vertex used only from the far side takes its
  /// far copy's place, at y = W (so it still appears once); the other far copies count as
  /// duplicated vertices. keptNormalMap and keptSweep: per kept vertex, for the classification.
  void WriteSheet(FlattenResult& result, std::vector<Eigen::Matrix3d>& keptNormalMap,
    std::vector<double>& keptSweep)
  {
    SheetVertices& vx = this->Vertices;
    std::vector<int> remap(vx.Sheet.size());
    for (std::size_t i = 0; i < remap.size(); ++i)
    {
      remap[i] = static_cast<int>(i);
    }
    std::vector<char> dropped(vx.Sheet.size(), 0);
    for (std::size_t v = 0; v < this->HighCopy.size(); ++v)
    {
      if (this->HighCopy[v] >= 0)
      {
        if (!this->LowUsed[v])
        {
          vx.Sheet[v] = vx.Sheet[this->HighCopy[v]];
          vx.Angle[v] = kTwoPi;
          remap[this->HighCopy[v]] = static_cast<int>(v);
          dropped[this->HighCopy[v]] = 1;
        }
        else
        {
          ++result.DuplicatedVertices;
        }
      }
    }
    const std::vector<int> compact = this->WriteVertices(dropped, result, keptNormalMap, keptSweep);
    result.Sheet.Triangles.resize(static_cast<Eigen::Index>(this->Triangles.size()), 3);
    for (std::size_t t = 0; t < this->Triangles.size(); ++t)
    {
      for (int c = 0; c < 3; ++c)
      {
        result.Sheet.Triangles(static_cast<Eigen::Index>(t), c) =
          compact[remap[this->Triangles[t][c]]];
      }
    }
  }

  int CutTriangles = 0; ///< input triangles split at the cut
  int CutVertices = 0;  ///< new vertices on the cut, each counted once

private:
  struct CutPair
  {
    int Low, High;
  };

  /// Splits a triangle whose unwrapped angles u cross 2 pi into the polygon below the cut
  /// (its cut vertices the high copies) and the one above it (the low copies).
  void ClipAtCut(const int corner[3], const double u[3])
  {
    ++this->CutTriangles;
    std::vector<int> nearPart, farPart;
    for (int c = 0; c < 3; ++c)
    {
      const int d = (c + 1) % 3;
      const int a = corner[c], b = corner[d];
      if (u[c] < kTwoPi)
      {
        nearPart.push_back(a);
        this->LowUsed[a] = 1;
      }
      else if (u[c] > kTwoPi)
      {
        farPart.push_back(a);
        this->LowUsed[a] = 1;
      }
      else // exactly on the cut
      {
        nearPart.push_back(this->HighCopyOf(a));
        farPart.push_back(a);
        this->LowUsed[a] = 1;
      }
      if ((u[c] - kTwoPi) * (u[d] - kTwoPi) < 0.0)
      {
        const CutPair pair = this->CutVertexOf(a, u[c], b, u[d]);
        nearPart.push_back(pair.High);
        farPart.push_back(pair.Low);
      }
    }
    this->EmitPolygon(nearPart);
    this->EmitPolygon(farPart);
  }

  /// The far-edge (y = W) copy of input vertex v, made on first use.
  int HighCopyOf(int v)
  {
    if (this->HighCopy[v] < 0)
    {
      this->HighCopy[v] = this->Vertices.Add(this->Projector, this->RRef, Vertex(this->Surface, v),
        this->Proj[v], kTwoPi, { v, v, 0.0 }, 0.0, this->Vertices.Circumferential[v]);
    }
    return this->HighCopy[v];
  }

  /// The two vertices (y = 0 and y = W) where edge (a, b) crosses the cut, made on first
  /// use. ua and ub: the ends' unwrapped angles in the caller's triangle, which locate the
  /// crossing.
  CutPair CutVertexOf(int a, double ua, int b, double ub)
  {
    const std::int64_t key = EdgeKey(a, b);
    auto it = this->CutVertexPairs.find(key);
    if (it != this->CutVertexPairs.end())
    {
      return it->second;
    }
    // Parameter from the lower index, so both triangles sharing the edge agree.
    if (a > b)
    {
      std::swap(a, b);
      std::swap(ua, ub);
    }
    const double t = (kTwoPi - ua) / (ub - ua);
    const Eigen::Vector3d pa = Vertex(this->Surface, a), pb = Vertex(this->Surface, b);
    const Eigen::Vector3d p = (1.0 - t) * pa + t * pb;
    const double window = 2.0 * (pb - pa).norm() + 2.0 * this->Projector.LongestSegment();
    const Projection pr =
      this->Projector.SearchNear(p, (1.0 - t) * this->Proj[a].S + t * this->Proj[b].S, window);
    const FlattenSource src{ a, b, t };
    const double circumferential = pr.Distance > 0.0 ? this->RRef / pr.Distance : 0.0;
    CutPair pair{ this->Vertices.Add(
                    this->Projector, this->RRef, p, pr, 0.0, src, 0.0, circumferential),
      this->Vertices.Add(this->Projector, this->RRef, p, pr, kTwoPi, src, 0.0, circumferential) };
    this->CutVertexPairs.emplace(key, pair);
    ++this->CutVertices;
    return pair;
  }

  /// A triangle, or a quad split along its shorter diagonal (in 3-D).
  void EmitPolygon(const std::vector<int>& poly)
  {
    const std::vector<Eigen::Vector3d>& original = this->Vertices.Original;
    if (poly.size() == 3)
    {
      this->Triangles.push_back({ { poly[0], poly[1], poly[2] } });
    }
    else if (poly.size() == 4)
    {
      const double d02 = (original[poly[0]] - original[poly[2]]).squaredNorm();
      const double d13 = (original[poly[1]] - original[poly[3]]).squaredNorm();
      if (d02 <= d13)
      {
        this->Triangles.push_back({ { poly[0], poly[1], poly[2] } });
        this->Triangles.push_back({ { poly[0], poly[2], poly[3] } });
      }
      else
      {
        this->Triangles.push_back({ { poly[0], poly[1], poly[3] } });
        this->Triangles.push_back({ { poly[1], poly[2], poly[3] } });
      }
    }
  }

  /// The per-vertex arrays of the vertices not dropped, in order; returns the map from the
  /// vertices made to the kept ones.
  std::vector<int> WriteVertices(const std::vector<char>& dropped, FlattenResult& result,
    std::vector<Eigen::Matrix3d>& keptNormalMap, std::vector<double>& keptSweep)
  {
    SheetVertices& vx = this->Vertices;
    std::vector<int> compact(vx.Sheet.size(), -1);
    int kept = 0;
    for (std::size_t i = 0; i < vx.Sheet.size(); ++i)
    {
      if (!dropped[i])
      {
        compact[i] = kept++;
      }
    }
    result.Sheet.Points.resize(kept, 3);
    result.OriginalCoordinates.resize(kept, 3);
    result.Sources.resize(kept);
    result.ArcLength.resize(kept);
    result.Angle.resize(kept);
    result.Radius.resize(kept);
    result.AxialStretch.resize(kept);
    result.CircumferentialStretch.resize(kept);
    result.FrameOffset.resize(kept);
    keptNormalMap.resize(kept);
    keptSweep.resize(kept);
    for (std::size_t i = 0; i < vx.Sheet.size(); ++i)
    {
      if (dropped[i])
      {
        continue;
      }
      const int o = compact[i];
      result.Sheet.Points.row(o) = vx.Sheet[i].transpose();
      result.OriginalCoordinates.row(o) = vx.Original[i].transpose();
      result.Sources[o] = vx.Sources[i];
      result.ArcLength[o] = vx.S[i];
      result.Angle[o] = vx.Angle[i];
      result.Radius[o] = vx.Rho[i];
      keptNormalMap[o] = vx.NormalMap[i];
      keptSweep[o] = vx.Sweep[i];
      result.AxialStretch[o] = vx.Axial[i];
      result.CircumferentialStretch[o] = vx.Circumferential[i];
      result.FrameOffset[o] = vx.Delta[i];
    }
    std::vector<Eigen::Matrix3d>().swap(vx.NormalMap);
    return compact;
  }

  const TriangleMesh& Surface;
  const std::vector<Projection>& Proj;
  const std::vector<double>& Phi;
  const CenterlineProjector& Projector;
  const double RRef;
  SheetVertices Vertices;
  std::vector<int> HighCopy; ///< per input vertex, its far-edge copy (-1: none)
  std::vector<char> LowUsed; ///< per input vertex, used at its own angle
  std::unordered_map<std::int64_t, CutPair> CutVertexPairs;
  std::vector<std::array<int, 3>> Triangles;
};

// ---------------------------------------------------------------------------------------
// Orientation: fold-overs, overhangs and distortion.

/// The sign an upright (x, y) sheet triangle's area has: the input's orientation (normals
/// into the lumen or out of it), summed over its triangles against the inward direction.
double UprightSign(const TriangleMesh& surface, const std::vector<Projection>& proj)
{
  double orientation = 0.0;
  for (Eigen::Index t = 0; t < surface.NumberOfTriangles(); ++t)
  {
    const int a = surface.Triangles(t, 0), b = surface.Triangles(t, 1), c = surface.Triangles(t, 2);
    const Eigen::Vector3d normal =
      (Vertex(surface, b) - Vertex(surface, a)).cross(Vertex(surface, c) - Vertex(surface, a));
    const Eigen::Vector3d inward = -(proj[a].Offset + proj[b].Offset + proj[c].Offset);
    orientation += normal.dot(inward.normalized());
  }
  return orientation >= 0.0 ? 1.0 : -1.0;
} // UprightSign

/// A sheet triangle: its corners, their sheet and 3-D positions, and both (unnormalised)
/// normals in corner order.
struct SheetTriangle
{
  int A, B, C;
  Eigen::Vector3d SA, SB, SC, OA, OB, OC;
  Eigen::Vector3d SheetNormal, SurfaceNormal;

  SheetTriangle(const FlattenResult& result, Eigen::Index t)
    : A(result.Sheet.Triangles(t, 0))
    , B(result.Sheet.Triangles(t, 1))
    , C(result.Sheet.Triangles(t, 2))
    , SA(result.Sheet.Points.row(A).transpose())
    , SB(result.Sheet.Points.row(B).transpose())
    , SC(result.Sheet.Points.row(C).transpose())
    , OA(result.OriginalCoordinates.row(A).transpose())
    , OB(result.OriginalCoordinates.row(B).transpose())
    , OC(result.OriginalCoordinates.row(C).transpose())
    , SheetNormal((SB - SA).cross(SC - SA))
    , SurfaceNormal((OB - OA).cross(OC - OA))
  {
  }
};

/// The SheetTriangleFlag bits of the sheet's triangles (see Flatten.h).
class TriangleClassifier
{
public:
  TriangleClassifier(const FlattenResult& result, const CenterlineProjector& projector,
    const std::vector<Eigen::Matrix3d>& normalMap, const std::vector<double>& sweep,
    double tinyArea, double upright, double cutAngle)
    : Result(result)
    , Projector(projector)
    , NormalMap(normalMap)
    , Sweep(sweep)
    , TinyArea(tinyArea)
    , Upright(upright)
    , CutAngle(cutAngle)
  {
  }

  std::uint8_t Flags(const SheetTriangle& tri) const
  {
    std::uint8_t flags = 0;
    if (0.5 * tri.SheetNormal.norm() <= this->TinyArea)
    {
      flags |= SheetTriangleDegenerate;
    }
    else if (0.5 * tri.SurfaceNormal.norm() > this->TinyArea)
    {
      // Fold-over: the surface normal carried into the sheet by the map's Jacobian at the
      // corners (J^-T n: the side of the sheet the lumen is on) against the sheet
      // triangle's own normal. A piecewise-linear image that follows an injective map
      // keeps them on the same side; the planes crossing (D <= 0) or the image turning
      // inside out puts them on opposite sides.
      const Eigen::Vector3d carried = this->NormalMap[tri.A] * tri.SurfaceNormal +
        this->NormalMap[tri.B] * tri.SurfaceNormal + this->NormalMap[tri.C] * tri.SurfaceNormal;
      if (this->PlanesCross(tri))
      {
        flags |= SheetTriangleFoldedOver;
      }
      else if (!(tri.SheetNormal.dot(carried) > 0.0))
      {
        flags |=
          this->IsInvertedSliver(tri) ? SheetTriangleInvertedSliver : SheetTriangleFoldedOver;
      }
    }
    const double xyArea = 0.5 * tri.SheetNormal.z();
    if (!(flags & SheetTriangleDegenerate) && std::abs(xyArea) > this->TinyArea &&
      xyArea * this->Upright < 0.0)
    {
      flags |= SheetTriangleOverhang;
    }
    return flags;
  }

private:
  /// The normal planes cross at a corner (D <= 0), or those of a segment between the
  /// corners' arc lengths cross before they reach a corner: a triangle whose corners took
  /// different branches of a non-injective stretch spans the crossing (that stretch of the
  /// line then maps no vertex: the sheet under-samples it).
  bool PlanesCross(const SheetTriangle& tri) const
  {
    bool crossed =
      !(this->Sweep[tri.A] > 0.0 && this->Sweep[tri.B] > 0.0 && this->Sweep[tri.C] > 0.0);
    const std::vector<double>& s = this->Result.ArcLength;
    const double sLo = std::min({ s[tri.A], s[tri.B], s[tri.C] });
    const double sHi = std::max({ s[tri.A], s[tri.B], s[tri.C] });
    const int jLo = std::max(0, this->Projector.SegmentAt(sLo)),
              jHi = std::min(this->Projector.Count() - 2, this->Projector.SegmentAt(sHi));
    for (int j = jLo; j <= jHi && !crossed; ++j)
    {
      crossed = !(this->Projector.SegmentSweep(j, tri.OA) > 0.0 &&
        this->Projector.SegmentSweep(j, tri.OB) > 0.0 &&
        this->Projector.SegmentSweep(j, tri.OC) > 0.0);
    }
    return crossed;
  }

  /// A triangle reversed although the planes do not cross is either an image turned inside
  /// out, or a sliver thinner than the map's own bending over it (its straight edges map to
  /// curves; the sheet keeps the chords). The chord error at the middle of the longest edge
  /// tells which: a sliver is at most twice as thick as that error.
  bool IsInvertedSliver(const SheetTriangle& tri) const
  {
    const FlattenResult& result = this->Result;
    int p = tri.A, q = tri.B;
    double longest = (tri.OB - tri.OA).squaredNorm();
    if ((tri.OC - tri.OB).squaredNorm() > longest)
    {
      p = tri.B;
      q = tri.C;
      longest = (tri.OC - tri.OB).squaredNorm();
    }
    if ((tri.OA - tri.OC).squaredNorm() > longest)
    {
      p = tri.C;
      q = tri.A;
    }
    const Eigen::Vector3d sp = result.Sheet.Points.row(p).transpose(),
                          sq = result.Sheet.Points.row(q).transpose();
    const Eigen::Vector3d middle =
      0.5 * (result.OriginalCoordinates.row(p) + result.OriginalCoordinates.row(q)).transpose();
    const Projection pm = this->Projector.SearchNear(middle, 0.5 * (sp.x() + sq.x()),
      2.0 * (sq - sp).norm() + 2.0 * this->Projector.LongestSegment());
    const double rRef = result.ReferenceRadius;
    const double chordY = 0.5 * (sp.y() + sq.y());
    const double angle = WrapPositive(pm.Theta - this->CutAngle);
    double y = angle * rRef, z = rRef - pm.Distance;
    const double delta = 0.5 * (result.FrameOffset[p] + result.FrameOffset[q]);
    if (delta != 0.0)
    {
      flatten::LocalFrameImage(angle, pm.Distance, delta, rRef, y, z);
    }
    y += std::round((chordY - y) / result.Width) * result.Width;
    const double bulge = (Eigen::Vector3d(pm.S, y, z) - 0.5 * (sp + sq)).norm();
    const double thickness = tri.SheetNormal.norm() / std::max((sq - sp).norm(), 1e-300);
    return thickness <= 2.0 * bulge;
  }

  const FlattenResult& Result;
  const CenterlineProjector& Projector;
  const std::vector<Eigen::Matrix3d>& NormalMap;
  const std::vector<double>& Sweep;
  const double TinyArea;
  const double Upright;
  const double CutAngle;
};

/// Flags and counts every sheet triangle, and the distortion statistics: sheet over 3-D
/// triangle area, and sheet over 3-D length of every edge (once).
void ClassifyTriangles(
  const TriangleClassifier& classifier, double meanEdge, double tinyArea, FlattenResult& result)
{
  const Eigen::Index ns = result.Sheet.NumberOfTriangles();
  std::vector<double> areaRatio;
  areaRatio.reserve(ns);
  std::unordered_map<std::int64_t, double> edgeRatio;
  edgeRatio.reserve(2 * ns);
  result.TriangleFlags.assign(ns, 0);
  for (Eigen::Index t = 0; t < ns; ++t)
  {
    const SheetTriangle tri(result, t);
    const std::uint8_t flags = classifier.Flags(tri);
    result.DegenerateTriangles += (flags & SheetTriangleDegenerate) ? 1 : 0;
    result.FoldedTriangles += (flags & SheetTriangleFoldedOver) ? 1 : 0;
    result.InvertedSlivers += (flags & SheetTriangleInvertedSliver) ? 1 : 0;
    result.OverhangingTriangles += (flags & SheetTriangleOverhang) ? 1 : 0;
    result.TriangleFlags[t] = flags;
    const double area3 = 0.5 * tri.SurfaceNormal.norm();
    if (area3 > tinyArea)
    {
      areaRatio.push_back(0.5 * tri.SheetNormal.norm() / area3);
    }
    const int corners[3] = { tri.A, tri.B, tri.C };
    for (int e = 0; e < 3; ++e)
    {
      const int p = corners[e], q = corners[(e + 1) % 3];
      const double len3 =
        (result.OriginalCoordinates.row(p) - result.OriginalCoordinates.row(q)).norm();
      if (len3 > 1e-9 * meanEdge)
      {
        edgeRatio.emplace(
          EdgeKey(p, q), (result.Sheet.Points.row(p) - result.Sheet.Points.row(q)).norm() / len3);
      }
    }
  }
  result.AreaRatio = ComputeStatistics(std::move(areaRatio));
  std::vector<double> edges;
  edges.reserve(edgeRatio.size());
  for (const auto& kv : edgeRatio)
  {
    edges.push_back(kv.second);
  }
  result.EdgeLengthRatio = ComputeStatistics(std::move(edges));
} // ClassifyTriangles

} // namespace

DistortionStatistics ComputeStatistics(std::vector<double> values)
{
  DistortionStatistics st;
  values.erase(
    std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
    values.end());
  st.Count = static_cast<int>(values.size());
  if (values.empty())
  {
    return st;
  }
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values)
  {
    sum += v;
  }
  st.Mean = sum / values.size();
  double var = 0.0;
  for (double v : values)
  {
    var += (v - st.Mean) * (v - st.Mean);
  }
  st.StandardDeviation = std::sqrt(var / values.size());
  st.Minimum = values.front();
  st.Maximum = values.back();
  auto quantile = [&](double q)
  {
    const double pos = q * (values.size() - 1);
    const std::size_t i = static_cast<std::size_t>(pos);
    const double f = pos - i;
    return i + 1 < values.size() ? (1 - f) * values[i] + f * values[i + 1] : values[i];
  };
  st.Median = quantile(0.5);
  st.Percentile5 = quantile(0.05);
  st.Percentile95 = quantile(0.95);
  return st;
}

FlattenResult FlattenTube(
  const TriangleMesh& surface, const FlattenCenterline& centerline, const FlattenOptions& options)
{
  ValidateSurface(surface);
  ValidateCenterlinePoints(centerline.Points);
  const CheckedCenterline line = CheckCenterlineArrays(centerline);
  ValidateOptions(options);

  FlattenResult result;
  const ProgressReporter progress(options.Progress);
  try
  {
    // Tube coordinates by a walk over the mesh; again with tilted planes where the given
    // ones cross inside the surface.
    CenterlineProjector projector(centerline.Points, line.Frames, line.ArcLength);
    const Adjacency adj = flatten::BuildAdjacency(surface);
    std::vector<Projection> proj(surface.NumberOfPoints());
    WalkTubeCoordinates(surface, adj, projector, progress, 0.0, 0.3, proj);
    if (TiltCrossingPlanes(proj, centerline.Points, line, options.SweepLimit, projector, result))
    {
      WalkTubeCoordinates(surface, adj, projector, progress, 0.3, 0.6, proj);
    }
    result.ReferenceRadius = ReferenceRadiusOf(proj, options.ReferenceRadius);
    const double rRef = result.ReferenceRadius;
    result.Width = kTwoPi * rRef;

    // Angles from the cut; the surface must be a tube around the centerline.
    std::vector<double> phi(proj.size());
    for (std::size_t v = 0; v < proj.size(); ++v)
    {
      phi[v] = WrapPositive(proj[v].Theta - options.CutAngle);
    }
    CheckTube(surface, phi, rRef, result);
    progress.Report(0.65);

    // The sheet, clipped at the cut (vertices almost on it moved onto it first).
    const EdgeScales edges = EdgeScalesOf(surface);
    SnapToCut(proj, edges.SnapLength, phi);
    std::vector<double> delta(proj.size(), 0.0);
    if (options.Map == FlattenMap::LocalFrame)
    {
      flatten::TubePoints tube;
      tube.Phi = phi;
      for (const Projection& pr : proj)
      {
        tube.S.push_back(pr.S);
        tube.Rho.push_back(pr.Distance);
      }
      std::vector<int> apexes;
      delta = flatten::LocalFrameOffsets(surface, tube, options.FrameRadius, rRef, &apexes);
      result.Caps = static_cast<int>(apexes.size());
    }
    const std::vector<double> circumferential =
      CircumferentialStretchOf(adj, proj, phi, delta, rRef);
    SheetCutter cutter(surface, proj, phi, projector, rRef, delta, circumferential);
    for (Eigen::Index t = 0; t < surface.NumberOfTriangles(); ++t)
    {
      cutter.AddTriangle(t);
    }
    result.CutTriangles = cutter.CutTriangles;
    result.CutVertices = cutter.CutVertices;
    progress.Report(0.8);
    std::vector<Eigen::Matrix3d> normalMap;
    std::vector<double> sweep;
    cutter.WriteSheet(result, normalMap, sweep);

    // Orientation: fold-overs, overhangs and distortion.
    const double tinyArea = 1e-12 * edges.MeanEdge * edges.MeanEdge;
    const TriangleClassifier classifier(
      result, projector, normalMap, sweep, tinyArea, UprightSign(surface, proj), options.CutAngle);
    ClassifyTriangles(classifier, edges.MeanEdge, tinyArea, result);
    progress.Report(1.0);
  }
  catch (const AbortRequested&)
  {
    FlattenResult aborted;
    aborted.Aborted = true;
    return aborted;
  }
  return result;
}

} // namespace foldremoval
