#include "Flatten.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace foldremoval
{
namespace
{
/// Vertices within this fraction of the mean edge length of the cut (along the circumference)
/// are moved onto it.
constexpr double CutSnapFraction = 0.05;

constexpr double kTwoPi = 2.0 * M_PI;

struct AbortRequested
{
};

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

/// Where a point projects on the centerline.
struct Projection
{
  int Segment = -2; ///< -1 start extension, 0..n-2 segments, n-1 end extension
  double T = 0.0;   ///< parameter on the segment (extensions: signed distance along the tangent)
  double S = 0.0;   ///< arc length
  double Distance = std::numeric_limits<double>::infinity(); ///< rho
  double Theta = 0.0;                                        ///< angle from Normal towards Binormal
  Eigen::Vector3d Offset = Eigen::Vector3d::Zero();          ///< P - C(s)
};

class CenterlineProjector
{
public:
  CenterlineProjector(const std::vector<Eigen::Vector3d>& points, const std::vector<Frame>& frames,
    const std::vector<double>& arcLength)
    : C(points)
    , S(arcLength)
  {
    const std::size_t n = points.size();
    this->T.resize(n);
    this->N.resize(n);
    for (std::size_t j = 0; j < n; ++j)
    {
      this->T[j] = frames[j].Tangent.normalized();
      Eigen::Vector3d normal = frames[j].Normal - frames[j].Normal.dot(this->T[j]) * this->T[j];
      this->N[j] = normal.normalized();
    }
    this->MaxSegment = 0.0;
    for (std::size_t j = 0; j + 1 < n; ++j)
    {
      this->MaxSegment = std::max(this->MaxSegment, (points[j + 1] - points[j]).norm());
    }
  }

  int Count() const { return static_cast<int>(this->C.size()); }
  double Length() const { return this->S.back() - this->S.front(); }
  double LongestSegment() const { return this->MaxSegment; }

  /**
   * Jacobian of the sheet map F(P) = (s, R phi, R - rho) at a point P with projection pr,
   * in world coordinates (row i: gradient of sheet coordinate i). Returns the sweep
   * denominator D = d . tau - (P - C) . e of the segment (the rate at which the normal
   * planes advance past P; D <= 0 where neighbouring planes cross, i.e. the map is not
   * injective there). Derivation: s solves (P - C(t)) . tau(t) = 0, so dt = tau . dP / D;
   * rho = |P - C|; phi turns with the offset in the plane and with the frame's rotation.
   * axialStretch: sheet x per mm along the tangent, L |tau| / D (1 / (1 - kappa rho cos) on
   * a circular arc, kappa rho cos the offset's component towards the bend's centre).
   */
  double Jacobian(const Projection& pr, double rRef, Eigen::Matrix3d& J, double& axialStretch) const
  {
    const int n = this->Count();
    Eigen::Vector3d d, e, tau, normalGuess;
    double length;
    if (pr.Segment <= -1 || pr.Segment >= n - 1)
    {
      const int k = pr.Segment <= -1 ? 0 : n - 1;
      d = this->T[k];
      e.setZero();
      tau = this->T[k];
      normalGuess = this->N[k];
      length = 1.0;
    }
    else
    {
      const int j = pr.Segment;
      d = this->C[j + 1] - this->C[j];
      e = this->T[j + 1] - this->T[j];
      tau = (1.0 - pr.T) * this->T[j] + pr.T * this->T[j + 1];
      normalGuess = (1.0 - pr.T) * this->N[j] + pr.T * this->N[j + 1];
      length = this->S[j + 1] - this->S[j];
    }
    const Eigen::Vector3d& o = pr.Offset;
    const double D = d.dot(tau) - o.dot(e);
    const Eigen::Vector3d tauHat = tau.normalized();
    Eigen::Vector3d nHat = normalGuess - normalGuess.dot(tauHat) * tauHat;
    const double nLength = nHat.norm();
    nHat /= nLength;
    const Eigen::Vector3d bHat = tauHat.cross(nHat);
    const double rho = std::max(pr.Distance, 1e-300);
    const Eigen::Vector3d oHat = o / rho;
    const Eigen::Vector3d thetaHat = tauHat.cross(oHat);
    // Rotation of the frame about the tangent per unit t (b . dn/dt).
    const Eigen::Vector3d dN = pr.Segment <= -1 || pr.Segment >= n - 1
      ? Eigen::Vector3d::Zero()
      : Eigen::Vector3d(this->N[pr.Segment + 1] - this->N[pr.Segment]);
    const double omega = bHat.dot(dN) / nLength;
    const Eigen::Vector3d gradT = tau / D;
    J.row(0) = length * gradT.transpose();
    J.row(1) = rRef * ((thetaHat - thetaHat.dot(d) * gradT) / rho - omega * gradT).transpose();
    J.row(2) = -(oHat - oHat.dot(d) * gradT).transpose();
    axialStretch = length * tau.norm() / D; // (J tau_hat)_x
    return D;
  }

  /**
   * Smallest sweep denominator D over centerline segment j (0 <= j <= n - 2) at point p:
   * D(t) = d . tau(t) - (p - C(t)) . e is linear in t, so the smaller of its values at the
   * segment's ends. <= 0: the segment's normal planes cross before they reach p, i.e. the map
   * is not injective in the slab of that segment at p's distance.
   */
  double SegmentSweep(int j, const Eigen::Vector3d& p) const
  {
    const Eigen::Vector3d d = this->C[j + 1] - this->C[j];
    const Eigen::Vector3d e = this->T[j + 1] - this->T[j];
    return std::min(d.dot(this->T[j]) - (p - this->C[j]).dot(e),
      d.dot(this->T[j + 1]) - (p - this->C[j + 1]).dot(e));
  }

  /// Best (nearest) projection among segments [first, last] (extensions included when in range).
  Projection Search(const Eigen::Vector3d& p, int first, int last) const
  {
    Projection best;
    const int n = this->Count();
    first = std::max(first, -1);
    last = std::min(last, n - 1);
    for (int j = first; j <= last; ++j)
    {
      this->Candidates(p, j, best);
    }
    return best;
  }

  /// Projection using segments within `window` of arc length around s.
  Projection SearchNear(const Eigen::Vector3d& p, double s, double window) const
  {
    const int n = this->Count();
    for (int attempt = 0; attempt < 12; ++attempt)
    {
      const int first = this->SegmentAt(s - window);
      const int last = this->SegmentAt(s + window);
      Projection hit = this->Search(p, first, last);
      if (hit.Segment > -2)
      {
        return hit;
      }
      if (first <= -1 && last >= n - 1)
      {
        break;
      }
      window *= 4.0;
    }
    return this->Search(p, -1, n - 1);
  }

  /// Segment index containing arc length s (-1 before the start, n-1 after the end).
  int SegmentAt(double s) const
  {
    const int n = this->Count();
    if (s < this->S.front())
    {
      return -1;
    }
    if (s > this->S.back())
    {
      return n - 1;
    }
    const auto it = std::upper_bound(this->S.begin(), this->S.end(), s);
    return std::min(n - 2, static_cast<int>(it - this->S.begin()) - 1);
  }

private:
  void Accept(const Eigen::Vector3d& p, int j, double t, double s, const Eigen::Vector3d& c,
    const Eigen::Vector3d& tangent, const Eigen::Vector3d& normalGuess, Projection& best) const
  {
    const Eigen::Vector3d offset = p - c;
    const double distance = offset.norm();
    if (!(distance < best.Distance))
    {
      return;
    }
    Eigen::Vector3d normal = normalGuess - normalGuess.dot(tangent) * tangent;
    normal.normalize();
    const Eigen::Vector3d binormal = tangent.cross(normal);
    best.Segment = j;
    best.T = t;
    best.S = s;
    best.Distance = distance;
    best.Offset = offset;
    best.Theta = std::atan2(offset.dot(binormal), offset.dot(normal));
  }

  void Candidates(const Eigen::Vector3d& p, int j, Projection& best) const
  {
    const int n = this->Count();
    if (j == -1 || j == n - 1)
    {
      const int k = j == -1 ? 0 : n - 1;
      const double along = (p - this->C[k]).dot(this->T[k]);
      if ((j == -1 && along <= 0.0) || (j == n - 1 && along >= 0.0))
      {
        this->Accept(p, j, along, this->S[k] + along, this->C[k] + along * this->T[k], this->T[k],
          this->N[k], best);
      }
      return;
    }
    // (P - A - t d) . (T_A + t e) = 0: a quadratic a0 + a1 t + a2 t^2 in t.
    const Eigen::Vector3d& a = this->C[j];
    const Eigen::Vector3d d = this->C[j + 1] - a;
    const Eigen::Vector3d e = this->T[j + 1] - this->T[j];
    const Eigen::Vector3d w = p - a;
    const double a0 = w.dot(this->T[j]);
    const double a1 = w.dot(e) - d.dot(this->T[j]);
    const double a2 = -d.dot(e);
    double roots[2];
    int count = 0;
    const double scale = std::abs(a1) + std::abs(a0) + 1e-300;
    if (std::abs(a2) < 1e-12 * scale)
    {
      if (a1 != 0.0)
      {
        roots[count++] = -a0 / a1;
      }
    }
    else
    {
      double disc = a1 * a1 - 4.0 * a2 * a0;
      if (disc < 0.0 && disc > -1e-12 * a1 * a1)
      {
        disc = 0.0;
      }
      if (disc >= 0.0)
      {
        const double q = -0.5 * (a1 + std::copysign(std::sqrt(disc), a1));
        roots[count++] = q / a2;
        if (q != 0.0)
        {
          roots[count++] = a0 / q;
        }
      }
    }
    for (int r = 0; r < count; ++r)
    {
      double t = roots[r];
      if (!(t >= -1e-9 && t <= 1.0 + 1e-9))
      {
        continue;
      }
      t = std::min(1.0, std::max(0.0, t));
      const Eigen::Vector3d tangent = ((1.0 - t) * this->T[j] + t * this->T[j + 1]).normalized();
      const Eigen::Vector3d normal = (1.0 - t) * this->N[j] + t * this->N[j + 1];
      this->Accept(
        p, j, t, this->S[j] + t * (this->S[j + 1] - this->S[j]), a + t * d, tangent, normal, best);
    }
  }

  std::vector<Eigen::Vector3d> C, T, N;
  std::vector<double> S;
  double MaxSegment = 0.0;
};

/// Sweep ratio of centerline segment j: rho |e_perp| / (d . tau), with d the segment, e the
/// change of the unit tangent along it (its part normal to the mean tangent tau) and rho the
/// surface's largest distance from the line there. The normal planes of the segment's ends
/// meet at distance (d . tau) / |e_perp| from the line, so the map folds over where the ratio
/// reaches 1 (for a circular arc of radius R_b it is rho / R_b).
double SweepRatio(const std::vector<Eigen::Vector3d>& points,
  const std::vector<Eigen::Vector3d>& tangents, const std::vector<double>& rho, std::size_t j)
{
  const Eigen::Vector3d d = points[j + 1] - points[j];
  const Eigen::Vector3d e = tangents[j + 1] - tangents[j];
  const Eigen::Vector3d mid = (tangents[j] + tangents[j + 1]).normalized();
  const double along = d.dot(mid);
  if (!(along > 0.0) || !mid.allFinite())
  {
    return std::numeric_limits<double>::infinity();
  }
  const std::size_t n = points.size();
  double reach = 0.0;
  for (std::size_t k = j > 0 ? j - 1 : 0; k <= std::min(n - 1, j + 2); ++k)
  {
    reach = std::max(reach, rho[k]);
  }
  return reach * (e - e.dot(mid) * mid).norm() / along;
}

struct PlaneRegularisation
{
  int ChangedSamples = 0;
  double MaximumTilt = 0.0;                   ///< deg, largest change of a tangent
  double WorstBefore = 0.0, WorstAfter = 0.0; ///< largest sweep ratio
};

/**
 * Curvature-limited normal planes. The tube coordinates use the plane through each
 * centerline point normal to its tangent; two planes a segment apart meet at distance
 * (d . tau) / |e_perp| from the line, and where the surface reaches that far (the sweep
 * ratio of SweepRatio reaches 1) the map from the surface to the sheet is not injective:
 * the sheet folds over (the under/over-sampling of the paper's section 1). A computed
 * centerline's tangent can kink locally at folds and polyps; a real bend can also be
 * tighter than the lumen is wide. Where the ratio exceeds `limit`, the tangents around the
 * segment are diffused, T_i <- normalize(T_(i-1) + 2 T_i + T_(i+1)), repeatedly: that leaves
 * circular arcs and straight stretches unchanged (the neighbours' mean is parallel to T_i)
 * and spreads a kink's turn over more samples, so the planes there tilt slightly away from
 * normal to the line and stop crossing within the surface. The points, and so the arc
 * length x, are kept; the frames' Normals are re-projected normal to the new tangents. The
 * end samples keep their tangents. Returns what changed.
 */
PlaneRegularisation RegulariseTangents(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& rho, double limit, std::vector<Frame>& frames)
{
  PlaneRegularisation out;
  const std::size_t n = points.size();
  std::vector<Eigen::Vector3d> tangents(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    tangents[i] = frames[i].Tangent.normalized();
  }
  auto worst = [&]()
  {
    double w = 0.0;
    for (std::size_t j = 0; j + 1 < n; ++j)
    {
      w = std::max(w, SweepRatio(points, tangents, rho, j));
    }
    return w;
  };
  out.WorstBefore = worst();
  out.WorstAfter = out.WorstBefore;
  if (!(limit > 0.0) || !std::isfinite(limit) || out.WorstBefore <= limit || n < 3)
  {
    return out;
  }
  const std::vector<Eigen::Vector3d> original = tangents;
  std::vector<char> marked(n, 0);
  std::vector<Eigen::Vector3d> next = tangents;
  const int maxIterations = 500;
  for (int iteration = 0; iteration < maxIterations; ++iteration)
  {
    std::fill(marked.begin(), marked.end(), 0);
    bool any = false;
    for (std::size_t j = 0; j + 1 < n; ++j)
    {
      if (SweepRatio(points, tangents, rho, j) > limit)
      {
        any = true;
        for (std::size_t i = j > 2 ? j - 2 : 1; i <= std::min(n - 2, j + 3); ++i)
        {
          marked[i] = 1;
        }
      }
    }
    if (!any)
    {
      break;
    }
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      if (marked[i])
      {
        const Eigen::Vector3d sum = tangents[i - 1] + 2.0 * tangents[i] + tangents[i + 1];
        next[i] = sum.norm() > 1e-12 ? Eigen::Vector3d(sum.normalized()) : tangents[i];
      }
    }
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      tangents[i] = next[i];
    }
  }
  out.WorstAfter = worst();
  for (std::size_t i = 0; i < n; ++i)
  {
    const double angle =
      std::atan2(original[i].cross(tangents[i]).norm(), original[i].dot(tangents[i]));
    if (angle > 1e-12)
    {
      ++out.ChangedSamples;
      out.MaximumTilt = std::max(out.MaximumTilt, angle * 180.0 / M_PI);
      Frame& f = frames[i];
      Eigen::Vector3d normal = f.Normal - f.Normal.dot(tangents[i]) * tangents[i];
      if (normal.norm() < 1e-9)
      {
        normal = f.Binormal.cross(tangents[i]);
      }
      f.Tangent = tangents[i];
      f.Normal = normal.normalized();
      f.Binormal = f.Tangent.cross(f.Normal);
    }
  }
  return out;
}

/// Vertex neighbours over triangle edges (compressed rows).
struct Adjacency
{
  std::vector<int> Offsets;
  std::vector<int> Neighbours;
};

Adjacency BuildAdjacency(const TriangleMesh& mesh)
{
  const Eigen::Index nv = mesh.NumberOfPoints();
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(6 * mesh.NumberOfTriangles());
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      const int a = mesh.Triangles(t, e), b = mesh.Triangles(t, (e + 1) % 3);
      pairs.emplace_back(a, b);
      pairs.emplace_back(b, a);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  Adjacency adj;
  adj.Offsets.assign(nv + 1, 0);
  for (const auto& p : pairs)
  {
    ++adj.Offsets[p.first + 1];
  }
  for (Eigen::Index v = 0; v < nv; ++v)
  {
    adj.Offsets[v + 1] += adj.Offsets[v];
  }
  adj.Neighbours.resize(pairs.size());
  std::vector<int> fill(adj.Offsets.begin(), adj.Offsets.end() - 1);
  for (const auto& p : pairs)
  {
    adj.Neighbours[fill[p.first]++] = p.second;
  }
  return adj;
}

std::int64_t EdgeKey(int a, int b)
{
  const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
  return (hi << 32) | lo;
}

/// Boundary loops of the mesh (edges used by one triangle, in the triangles' direction).
std::vector<std::vector<int>> BoundaryLoops(const TriangleMesh& mesh)
{
  std::unordered_map<std::int64_t, int> use;
  use.reserve(3 * mesh.NumberOfTriangles());
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      ++use[EdgeKey(mesh.Triangles(t, e), mesh.Triangles(t, (e + 1) % 3))];
    }
  }
  std::unordered_multimap<int, int> next; // directed boundary edges a -> b
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      const int a = mesh.Triangles(t, e), b = mesh.Triangles(t, (e + 1) % 3);
      if (use[EdgeKey(a, b)] == 1)
      {
        next.emplace(a, b);
      }
    }
  }
  std::vector<std::vector<int>> loops;
  while (!next.empty())
  {
    auto it = next.begin();
    const int first = it->first;
    std::vector<int> loop{ first };
    int current = it->second;
    next.erase(it);
    while (current != first)
    {
      loop.push_back(current);
      auto step = next.find(current);
      if (step == next.end())
      {
        break; // an open chain (non-manifold boundary); its winding is still summed below
      }
      current = step->second;
      next.erase(step);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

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
  // ---- Validate.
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
  const std::size_t nc = centerline.Points.size();
  if (nc < 2)
  {
    std::ostringstream msg;
    msg << "Colon flatten: the centerline has " << nc
        << " point(s); it needs at least two. Connect a centerline polyline (e.g. from Colon "
           "Centerline) "
           "to the Centerline port.";
    throw std::invalid_argument(msg.str());
  }
  for (const auto& p : centerline.Points)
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
    if (!((centerline.Points[j + 1] - centerline.Points[j]).norm() > 0.0))
    {
      std::ostringstream msg;
      msg << "Colon flatten: centerline points " << j << " and " << j + 1
          << " coincide; remove repeated points (e.g. Clean filter) or recompute the centerline.";
      throw std::invalid_argument(msg.str());
    }
  }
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
  std::vector<double> arcLength =
    centerline.ArcLength.empty() ? CumulativeArcLength(centerline.Points) : centerline.ArcLength;
  for (std::size_t j = 0; j + 1 < nc; ++j)
  {
    if (!(arcLength[j + 1] > arcLength[j]) ||
      !(std::abs(arcLength[j + 1]) <= MaximumCoordinateMagnitude) ||
      !(std::abs(arcLength[j]) <= MaximumCoordinateMagnitude))
    {
      throw std::invalid_argument(
        "Colon flatten: the centerline's ArcLength must increase strictly along the "
        "polyline and stay within 1e15 mm; recompute it or drop the array.");
    }
  }
  std::vector<Frame> frames = centerline.Frames;
  if (frames.empty())
  {
    frames = RotationMinimizingFrames(centerline.Points, Eigen::Vector3d::Zero());
  }
  for (const auto& f : frames)
  {
    if (!f.Tangent.allFinite() || !f.Normal.allFinite() || f.Tangent.norm() < 1e-12 ||
      (f.Normal - f.Normal.dot(f.Tangent.normalized()) * f.Tangent.normalized()).norm() < 1e-9)
    {
      throw std::invalid_argument(
        "Colon flatten: a centerline frame is degenerate (zero tangent, or normal "
        "parallel to the tangent); recompute the centerline's frames.");
    }
  }
  if (!std::isfinite(options.CutAngle) ||
    !(std::abs(options.ReferenceRadius) <= MaximumCoordinateMagnitude) ||
    std::isnan(options.SweepLimit))
  {
    throw std::invalid_argument(
      "Colon flatten: the cut angle, reference radius and sweep limit must be numbers "
      "(finite cut angle, reference radius at most 1e15 mm).");
  }

  FlattenResult result;
  auto report = [&](double f)
  {
    if (options.Progress && !options.Progress(std::min(1.0, std::max(0.0, f))))
    {
      throw AbortRequested();
    }
  };

  try
  {
    CenterlineProjector projector(centerline.Points, frames, arcLength);
    const Eigen::Index nv = surface.NumberOfPoints();
    const Eigen::Index nt = surface.NumberOfTriangles();
    const Adjacency adj = BuildAdjacency(surface);
    auto point = [&](int v) -> Eigen::Vector3d { return surface.Points.row(v).transpose(); };

    // ---- Tube coordinates by a breadth-first walk over the mesh.
    std::vector<Projection> proj(nv);
    const int n = projector.Count();
    auto walk = [&](double progressLo, double progressHi)
    {
      std::vector<char> done(nv, 0);
      std::deque<int> queue;
      Eigen::Index processed = 0;
      for (Eigen::Index seed = 0; seed < nv; ++seed)
      {
        if (done[seed])
        {
          continue;
        }
        proj[seed] = projector.Search(point(static_cast<int>(seed)), -1, n - 1);
        done[seed] = 1;
        queue.push_back(static_cast<int>(seed));
        while (!queue.empty())
        {
          const int u = queue.front();
          queue.pop_front();
          if ((++processed & 0x3FFF) == 0)
          {
            report(progressLo + (progressHi - progressLo) * processed / nv);
          }
          const Eigen::Vector3d pu = point(u);
          for (int k = adj.Offsets[u]; k < adj.Offsets[u + 1]; ++k)
          {
            const int v = adj.Neighbours[k];
            if (done[v])
            {
              continue;
            }
            const Eigen::Vector3d pv = point(v);
            const double window = 4.0 * (pv - pu).norm() + 2.0 * projector.LongestSegment();
            proj[v] = projector.SearchNear(pv, proj[u].S, window);
            done[v] = 1;
            queue.push_back(v);
          }
        }
      }
    };
    walk(0.0, 0.3);

    // ---- Curvature-limited planes: where the given centerline's tangent turns faster than
    // the surface's distance from it allows, its normal planes cross inside the surface and
    // the map folds over; tilt those planes (see RegulariseTangents) and walk again.
    {
      std::vector<double> rhoMax(n, 0.0);
      for (Eigen::Index v = 0; v < nv; ++v)
      {
        const Projection& pr = proj[v];
        const int j =
          pr.Segment <= -1 ? 0 : (pr.Segment >= n - 1 ? n - 1 : pr.Segment + (pr.T > 0.5 ? 1 : 0));
        if (std::isfinite(pr.Distance))
        {
          rhoMax[j] = std::max(rhoMax[j], pr.Distance);
        }
      }
      std::vector<Frame> planes = frames;
      const PlaneRegularisation regularised =
        RegulariseTangents(centerline.Points, rhoMax, options.SweepLimit, planes);
      result.RegularisedSamples = regularised.ChangedSamples;
      result.MaximumPlaneTilt = regularised.MaximumTilt;
      result.SweepRatioBefore = regularised.WorstBefore;
      result.SweepRatioAfter = regularised.WorstAfter;
      if (regularised.ChangedSamples > 0)
      {
        projector = CenterlineProjector(centerline.Points, planes, arcLength);
        walk(0.3, 0.6);
      }
    }

    // ---- Reference radius.
    {
      std::vector<double> rho(nv);
      for (Eigen::Index v = 0; v < nv; ++v)
      {
        rho[v] = proj[v].Distance;
      }
      std::nth_element(rho.begin(), rho.begin() + nv / 2, rho.end());
      const double medianRho = rho[nv / 2];
      result.ReferenceRadius = options.ReferenceRadius > 0.0 ? options.ReferenceRadius : medianRho;
      if (!(result.ReferenceRadius > 0.0))
      {
        throw std::invalid_argument(
          "Colon flatten: the surface's points lie on the centerline (median distance 0); "
          "the surface is not a tube around it.");
      }
    }
    const double rRef = result.ReferenceRadius;
    result.Width = kTwoPi * rRef;

    // ---- Is it a tube around the centerline?
    std::vector<double> phi(nv);
    for (Eigen::Index v = 0; v < nv; ++v)
    {
      phi[v] = WrapPositive(proj[v].Theta - options.CutAngle);
    }
    const auto loops = BoundaryLoops(surface);
    result.BoundaryLoops = static_cast<int>(loops.size());
    if (loops.empty())
    {
      throw std::invalid_argument(
        "Colon flatten: the surface is closed (it has no boundary, like a sphere, or a "
        "lumen surface capped at both ends), so it cannot be cut open into a sheet. "
        "Use a surface that is open where the colon segment ends (e.g. clip off the caps).");
    }
    for (Eigen::Index t = 0; t < nt; ++t)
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
    for (const auto& loop : loops)
    {
      double turn = 0.0;
      for (std::size_t i = 0; i < loop.size(); ++i)
      {
        turn += WrapSigned(phi[loop[(i + 1) % loop.size()]] - phi[loop[i]]);
      }
      if (std::abs(std::abs(turn) - kTwoPi) < 0.5 * M_PI)
      {
        ++result.WindingLoops;
      }
    }
    if (result.WindingLoops < 2)
    {
      // Median distance and how much of the circle the vertices cover, to say which it is.
      std::vector<char> sector(36, 0);
      for (Eigen::Index v = 0; v < nv; ++v)
      {
        sector[std::min(35, static_cast<int>(phi[v] / kTwoPi * 36))] = 1;
      }
      const int covered = static_cast<int>(std::count(sector.begin(), sector.end(), 1));
      std::ostringstream msg;
      msg << "Colon flatten: the surface is not a tube around the centerline: "
          << result.WindingLoops << " of its " << loops.size()
          << " boundary loop(s) go around the centerline (a tube open at both ends has two), "
          << "its points cover " << covered * 10
          << " of 360 degrees around it, at a median distance of " << rRef
          << " mm. Either the surface is not a tube (e.g. a flat sheet), or the centerline lies "
             "outside it or far "
             "from it: use the centerline computed for this surface, in the same coordinates.";
      throw std::invalid_argument(msg.str());
    }
    report(0.65);

    // ---- Snap vertices that lie (almost) on the cut onto it, so no sliver triangles appear:
    // the cut's new vertices would otherwise lie within a small fraction of an edge of them
    // (with 1e-3 of the mean edge, the benchmark phantom's sheet had cut triangles of 2e-7 mm^2
    // whose forces made the stretch diverge). No vertex moves by more than half the mean of the
    // vertices' shortest edges, so that a mesh of long thin triangles (an analytic cylinder of
    // one ring) keeps its vertices.
    double meanEdge = 0.0;
    std::vector<double> shortestEdge(nv, std::numeric_limits<double>::infinity());
    for (Eigen::Index t = 0; t < nt; ++t)
    {
      for (int e = 0; e < 3; ++e)
      {
        const int a = surface.Triangles(t, e), b = surface.Triangles(t, (e + 1) % 3);
        const double length = (point(b) - point(a)).norm();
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
    const double snapLength = std::min(CutSnapFraction * meanEdge, 0.5 * meanShortestEdge);
    std::vector<char> onCut(nv, 0);
    for (Eigen::Index v = 0; v < nv; ++v)
    {
      const double snap = snapLength / std::max(proj[v].Distance, 1e-12);
      if (phi[v] < snap || kTwoPi - phi[v] < snap)
      {
        phi[v] = 0.0;
        onCut[v] = 1;
      }
    }

    // ---- Output vertices: the input's first, then cut vertices and high copies on demand.
    std::vector<Eigen::Vector3d> sheet;
    std::vector<FlattenSource> sources;
    std::vector<double> sOut, angleOut, rhoOut, sweepOut, axialOut;
    std::vector<Eigen::Vector3d> original;
    // Per output vertex, the map's Jacobian inverse-transposed (it carries a surface normal
    // into the sheet) and the sweep denominator D (<= 0: the normal planes cross there).
    std::vector<Eigen::Matrix3d> normalMap;
    const std::size_t reserve = nv + nv / 8;
    sheet.reserve(reserve);
    sources.reserve(reserve);
    normalMap.reserve(reserve);
    auto addVertex =
      [&](const Eigen::Vector3d& p3, const Projection& pr, double angle, const FlattenSource& src)
    {
      sheet.emplace_back(pr.S, angle * rRef, rRef - pr.Distance);
      sources.push_back(src);
      sOut.push_back(pr.S);
      angleOut.push_back(angle);
      rhoOut.push_back(pr.Distance);
      original.push_back(p3);
      Eigen::Matrix3d J;
      double axial = 0.0;
      const double D = projector.Jacobian(pr, rRef, J, axial);
      axialOut.push_back(std::isfinite(axial) ? axial : 0.0);
      Eigen::Matrix3d inverse;
      bool invertible = false;
      if (J.allFinite())
      {
        J.computeInverseWithCheck(inverse, invertible);
      }
      normalMap.push_back(
        invertible ? Eigen::Matrix3d(inverse.transpose()) : Eigen::Matrix3d::Zero());
      sweepOut.push_back(invertible && std::isfinite(D) ? D : 0.0);
      return static_cast<int>(sheet.size()) - 1;
    };
    for (Eigen::Index v = 0; v < nv; ++v)
    {
      addVertex(point(static_cast<int>(v)), proj[v], phi[v],
        { static_cast<int>(v), static_cast<int>(v), 0.0 });
    }
    std::vector<int> highCopy(nv, -1);
    std::vector<char> lowUsed(nv, 0);
    auto highCopyOf = [&](int v)
    {
      if (highCopy[v] < 0)
      {
        highCopy[v] = addVertex(point(v), proj[v], kTwoPi, { v, v, 0.0 });
      }
      return highCopy[v];
    };
    struct CutPair
    {
      int Low, High;
    };
    std::unordered_map<std::int64_t, CutPair> cutVertices;
    // Unwrapped angles u of an edge's ends (the caller's triangle frame) locate the crossing.
    auto cutVertexOf = [&](int a, double ua, int b, double ub)
    {
      const std::int64_t key = EdgeKey(a, b);
      auto it = cutVertices.find(key);
      if (it != cutVertices.end())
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
      const Eigen::Vector3d p = (1.0 - t) * point(a) + t * point(b);
      const double window = 2.0 * (point(b) - point(a)).norm() + 2.0 * projector.LongestSegment();
      const Projection pr = projector.SearchNear(p, (1.0 - t) * proj[a].S + t * proj[b].S, window);
      const FlattenSource src{ a, b, t };
      CutPair pair{ addVertex(p, pr, 0.0, src), addVertex(p, pr, kTwoPi, src) };
      cutVertices.emplace(key, pair);
      ++result.CutVertices;
      return pair;
    };

    std::vector<std::array<int, 3>> triangles;
    triangles.reserve(nt + nt / 16);
    auto emitPolygon = [&](const std::vector<int>& poly)
    {
      if (poly.size() == 3)
      {
        triangles.push_back({ { poly[0], poly[1], poly[2] } });
      }
      else if (poly.size() == 4)
      {
        // Split the quad along its shorter diagonal (in 3-D).
        const double d02 = (original[poly[0]] - original[poly[2]]).squaredNorm();
        const double d13 = (original[poly[1]] - original[poly[3]]).squaredNorm();
        if (d02 <= d13)
        {
          triangles.push_back({ { poly[0], poly[1], poly[2] } });
          triangles.push_back({ { poly[0], poly[2], poly[3] } });
        }
        else
        {
          triangles.push_back({ { poly[0], poly[1], poly[3] } });
          triangles.push_back({ { poly[1], poly[2], poly[3] } });
        }
      }
    };

    for (Eigen::Index t = 0; t < nt; ++t)
    {
      const int corner[3] = { surface.Triangles(t, 0), surface.Triangles(t, 1),
        surface.Triangles(t, 2) };
      // Unwrap the corners' angles to within pi of the first, then shift so the smallest
      // turn count is 0: u = phi + 2 pi k with k in {0, 1}.
      int k[3] = { 0, 0, 0 };
      for (int c = 1; c < 3; ++c)
      {
        const double d = phi[corner[c]] - phi[corner[0]];
        k[c] = d > M_PI ? -1 : (d < -M_PI ? 1 : 0);
      }
      const int kMin = std::min({ k[0], k[1], k[2] });
      double u[3];
      bool crosses = false;
      for (int c = 0; c < 3; ++c)
      {
        k[c] -= kMin;
        u[c] = phi[corner[c]] + kTwoPi * k[c];
        crosses = crosses || u[c] > kTwoPi;
      }
      if (!crosses)
      {
        std::vector<int> poly(3);
        for (int c = 0; c < 3; ++c)
        {
          if (u[c] >= kTwoPi) // on the cut, seen from the far side
          {
            poly[c] = highCopyOf(corner[c]);
          }
          else
          {
            poly[c] = corner[c];
            lowUsed[corner[c]] = 1;
          }
        }
        emitPolygon(poly);
        continue;
      }
      // Clip at u = 2 pi: the near part keeps u <= 2 pi (cut at y = W), the far part u >= 2 pi
      // (shifted by -2 pi, cut at y = 0).
      ++result.CutTriangles;
      std::vector<int> nearPart, farPart;
      for (int c = 0; c < 3; ++c)
      {
        const int d = (c + 1) % 3;
        const int a = corner[c], b = corner[d];
        if (u[c] < kTwoPi)
        {
          nearPart.push_back(a);
          lowUsed[a] = 1;
        }
        else if (u[c] > kTwoPi)
        {
          farPart.push_back(a);
          lowUsed[a] = 1;
        }
        else // exactly on the cut
        {
          nearPart.push_back(highCopyOf(a));
          farPart.push_back(a);
          lowUsed[a] = 1;
        }
        if ((u[c] - kTwoPi) * (u[d] - kTwoPi) < 0.0)
        {
          const CutPair pair = cutVertexOf(a, u[c], b, u[d]);
          nearPart.push_back(pair.High);
          farPart.push_back(pair.Low);
        }
      }
      emitPolygon(nearPart);
      emitPolygon(farPart);
    }
    report(0.8);

    // An on-cut vertex used only from the far side: move its own copy to y = W instead of
    // keeping an unused copy at y = 0 (so it still appears once).
    std::vector<int> remap(sheet.size());
    for (std::size_t i = 0; i < remap.size(); ++i)
    {
      remap[i] = static_cast<int>(i);
    }
    std::vector<char> dropped(sheet.size(), 0);
    for (Eigen::Index v = 0; v < nv; ++v)
    {
      if (highCopy[v] >= 0)
      {
        if (!lowUsed[v])
        {
          sheet[v] = sheet[highCopy[v]];
          angleOut[v] = kTwoPi;
          remap[highCopy[v]] = static_cast<int>(v);
          dropped[highCopy[v]] = 1;
        }
        else
        {
          ++result.DuplicatedVertices;
        }
      }
    }
    std::vector<int> compact(sheet.size(), -1);
    int kept = 0;
    for (std::size_t i = 0; i < sheet.size(); ++i)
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
    std::vector<Eigen::Matrix3d> keptNormalMap(kept);
    std::vector<double> keptSweep(kept);
    for (std::size_t i = 0; i < sheet.size(); ++i)
    {
      if (dropped[i])
      {
        continue;
      }
      const int o = compact[i];
      result.Sheet.Points.row(o) = sheet[i].transpose();
      result.OriginalCoordinates.row(o) = original[i].transpose();
      result.Sources[o] = sources[i];
      result.ArcLength[o] = sOut[i];
      result.Angle[o] = angleOut[i];
      result.Radius[o] = rhoOut[i];
      keptNormalMap[o] = normalMap[i];
      keptSweep[o] = sweepOut[i];
      result.AxialStretch[o] = axialOut[i];
      result.CircumferentialStretch[o] = rhoOut[i] > 0.0 ? rRef / rhoOut[i] : 0.0;
    }
    std::vector<Eigen::Matrix3d>().swap(normalMap);
    result.Sheet.Triangles.resize(static_cast<Eigen::Index>(triangles.size()), 3);
    for (std::size_t t = 0; t < triangles.size(); ++t)
    {
      for (int c = 0; c < 3; ++c)
      {
        result.Sheet.Triangles(static_cast<Eigen::Index>(t), c) = compact[remap[triangles[t][c]]];
      }
    }

    // ---- Orientation: fold-overs, overhangs and distortion.
    // The input's orientation (normals into the lumen or out of it) gives the sign an
    // upright (x, y) triangle has; only the overhang count needs it.
    double orientation = 0.0;
    for (Eigen::Index t = 0; t < nt; ++t)
    {
      const int a = surface.Triangles(t, 0), b = surface.Triangles(t, 1),
                c = surface.Triangles(t, 2);
      const Eigen::Vector3d normal = (point(b) - point(a)).cross(point(c) - point(a));
      const Eigen::Vector3d inward = -(proj[a].Offset + proj[b].Offset + proj[c].Offset);
      orientation += normal.dot(inward.normalized());
    }
    const double expected = orientation >= 0.0 ? 1.0 : -1.0;
    const Eigen::Index ns = result.Sheet.NumberOfTriangles();
    std::vector<double> areaRatio;
    areaRatio.reserve(ns);
    std::unordered_map<std::int64_t, double> edgeRatio;
    edgeRatio.reserve(2 * ns);
    const double tinyArea = 1e-12 * meanEdge * meanEdge;
    result.TriangleFlags.assign(ns, 0);
    for (Eigen::Index t = 0; t < ns; ++t)
    {
      const int a = result.Sheet.Triangles(t, 0), b = result.Sheet.Triangles(t, 1),
                c = result.Sheet.Triangles(t, 2);
      const Eigen::Vector3d sa = result.Sheet.Points.row(a).transpose();
      const Eigen::Vector3d sb = result.Sheet.Points.row(b).transpose();
      const Eigen::Vector3d sc = result.Sheet.Points.row(c).transpose();
      const Eigen::Vector3d oa = result.OriginalCoordinates.row(a).transpose();
      const Eigen::Vector3d ob = result.OriginalCoordinates.row(b).transpose();
      const Eigen::Vector3d oc = result.OriginalCoordinates.row(c).transpose();
      const Eigen::Vector3d sheetNormal = (sb - sa).cross(sc - sa);
      const Eigen::Vector3d surfaceNormal = (ob - oa).cross(oc - oa);
      std::uint8_t flags = 0;
      if (0.5 * sheetNormal.norm() <= tinyArea)
      {
        flags |= SheetTriangleDegenerate;
        ++result.DegenerateTriangles;
      }
      else if (0.5 * surfaceNormal.norm() > tinyArea)
      {
        // Fold-over: the surface normal carried into the sheet by the map's Jacobian at the
        // corners (J^-T n: the side of the sheet the lumen is on) against the sheet
        // triangle's own normal. A piecewise-linear image that follows an injective map
        // keeps them on the same side; the planes crossing (D <= 0) or the image turning
        // inside out puts them on opposite sides.
        const Eigen::Vector3d carried = keptNormalMap[a] * surfaceNormal +
          keptNormalMap[b] * surfaceNormal + keptNormalMap[c] * surfaceNormal;
        bool crossed = !(keptSweep[a] > 0.0 && keptSweep[b] > 0.0 && keptSweep[c] > 0.0);
        // The planes of every segment between the corners' arc lengths must also reach the
        // corners uncrossed: a triangle whose corners took different branches of a
        // non-injective stretch spans the crossing (the stretch of the line then maps no
        // vertex: the sheet under-samples it, and the triangle is stretched across it).
        const double sLo =
          std::min({ result.ArcLength[a], result.ArcLength[b], result.ArcLength[c] });
        const double sHi =
          std::max({ result.ArcLength[a], result.ArcLength[b], result.ArcLength[c] });
        const int jLo = std::max(0, projector.SegmentAt(sLo)),
                  jHi = std::min(n - 2, projector.SegmentAt(sHi));
        for (int j = jLo; j <= jHi && !crossed; ++j)
        {
          crossed = !(projector.SegmentSweep(j, oa) > 0.0 && projector.SegmentSweep(j, ob) > 0.0 &&
            projector.SegmentSweep(j, oc) > 0.0);
        }
        if (crossed)
        {
          flags |= SheetTriangleFoldedOver;
          ++result.FoldedTriangles;
        }
        else if (!(sheetNormal.dot(carried) > 0.0))
        {
          // Reversed although the planes do not cross: either the image really turns inside
          // out, or the triangle is a sliver thinner than the map's own bending over it (its
          // straight edges map to curves; the sheet keeps the chords). The map's chord error
          // at the middle of the longest edge tells which.
          int p = a, q = b;
          double longest = (ob - oa).squaredNorm();
          if ((oc - ob).squaredNorm() > longest)
          {
            p = b;
            q = c;
            longest = (oc - ob).squaredNorm();
          }
          if ((oa - oc).squaredNorm() > longest)
          {
            p = c;
            q = a;
          }
          const Eigen::Vector3d sp = result.Sheet.Points.row(p).transpose(),
                                sq = result.Sheet.Points.row(q).transpose();
          const Eigen::Vector3d middle = 0.5 *
            (result.OriginalCoordinates.row(p) + result.OriginalCoordinates.row(q)).transpose();
          const Projection pm = projector.SearchNear(middle, 0.5 * (sp.x() + sq.x()),
            2.0 * (sq - sp).norm() + 2.0 * projector.LongestSegment());
          const double chordY = 0.5 * (sp.y() + sq.y());
          double y = WrapPositive(pm.Theta - options.CutAngle) * rRef;
          y += std::round((chordY - y) / result.Width) * result.Width;
          const double bulge =
            (Eigen::Vector3d(pm.S, y, rRef - pm.Distance) - 0.5 * (sp + sq)).norm();
          const double thickness = sheetNormal.norm() / std::max((sq - sp).norm(), 1e-300);
          if (thickness <= 2.0 * bulge)
          {
            flags |= SheetTriangleInvertedSliver;
            ++result.InvertedSlivers;
          }
          else
          {
            flags |= SheetTriangleFoldedOver;
            ++result.FoldedTriangles;
          }
        }
      }
      const double xyArea = 0.5 * sheetNormal.z();
      if (!(flags & SheetTriangleDegenerate) && std::abs(xyArea) > tinyArea &&
        xyArea * expected < 0.0)
      {
        flags |= SheetTriangleOverhang;
        ++result.OverhangingTriangles;
      }
      result.TriangleFlags[t] = flags;
      const double area3 = 0.5 * surfaceNormal.norm();
      if (area3 > tinyArea)
      {
        areaRatio.push_back(0.5 * sheetNormal.norm() / area3);
      }
      const int corners[3] = { a, b, c };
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
    report(1.0);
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
