#include "FeatureMetrics.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <sstream>
#include <stdexcept>

namespace foldremoval
{

namespace
{

/// Half-length across the axis of a local base fit, in base ring widths: long enough that the
/// ring beside the feature pins a quadratic down, short against the bow of a stretched CT
/// sheet across its width.
constexpr double LocalBaseWindowRings = 4.0;

[[noreturn]] void Fail(const std::string& message)
{
  throw std::invalid_argument("Fold metrics: " + message);
}

struct FeatureGroup
{
  int Id = 0;
  int Type = 0;
  std::vector<int> Points;
};

/// The features of the labels, ascending id, each with its one type.
std::vector<FeatureGroup> GroupFeatures(const Eigen::VectorXi& ids, const Eigen::VectorXi& types)
{
  std::map<int, FeatureGroup> groups;
  for (Eigen::Index v = 0; v < ids.size(); ++v)
  {
    const int id = ids[v];
    if (id < 0)
    {
      std::ostringstream msg;
      msg << "point " << v << " has the negative feature id " << id
          << "; label the wall 0 and each feature with a positive id.";
      Fail(msg.str());
    }
    if (id == 0)
    {
      continue;
    }
    const int type = types.size() > 0 ? types[v] : 0;
    auto found = groups.find(id);
    if (found == groups.end())
    {
      if (types.size() > 0 && type != static_cast<int>(FeatureKind::Fold) &&
        type != static_cast<int>(FeatureKind::Polyp))
      {
        std::ostringstream msg;
        msg << "feature " << id << " has the type " << type << " at point " << v
            << "; give each feature the type 1 (fold) or 2 (polyp).";
        Fail(msg.str());
      }
      FeatureGroup group;
      group.Id = id;
      group.Type = type;
      found = groups.emplace(id, group).first;
    }
    else if (found->second.Type != type)
    {
      std::ostringstream msg;
      msg << "feature " << id << " has points of type " << found->second.Type << " and of type "
          << type << " (point " << v << "); give all points of a feature the same type.";
      Fail(msg.str());
    }
    found->second.Points.push_back(static_cast<int>(v));
  }
  std::vector<FeatureGroup> result;
  for (auto& entry : groups)
  {
    result.push_back(std::move(entry.second));
  }
  return result;
}

/// Which surrounding points a feature's base is fitted to (see the header).
bool IsBasePoint(int featureType, int id, int type, bool typed)
{
  if (!typed)
  {
    return true;
  }
  if (id == 0)
  {
    return true;
  }
  return featureType == static_cast<int>(FeatureKind::Polyp) &&
    type == static_cast<int>(FeatureKind::Fold);
}

/// Multi-source Dijkstra over mesh edges from a feature's points, through the points outside
/// it, up to a path length; scratch arrays are reused from feature to feature.
class RingCollector
{
public:
  explicit RingCollector(Eigen::Index n)
    : Distance(static_cast<size_t>(n), 0.0)
    , Stamp(static_cast<size_t>(n), -1)
  {
  }

  void Collect(const TriangleMesh& mesh, const VertexAdjacency& adjacency,
    const FeatureGroup& feature, const Eigen::VectorXi& ids, const Eigen::VectorXi& types,
    double width, std::vector<int>& ring)
  {
    const int visit = ++this->Visit;
    using Entry = std::pair<double, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (const int p : feature.Points)
    {
      this->Stamp[p] = visit;
      this->Distance[p] = 0.0;
      queue.emplace(0.0, p);
    }
    ring.clear();
    const bool typed = types.size() > 0;
    while (!queue.empty())
    {
      const auto [distance, a] = queue.top();
      queue.pop();
      if (distance > this->Distance[a])
      {
        continue;
      }
      for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
      {
        const int b = adjacency.Neighbours[k];
        if (ids[b] == feature.Id)
        {
          continue;
        }
        const double next = distance + (mesh.Points.row(b) - mesh.Points.row(a)).norm();
        // Ties at exactly the width (regular grids) are taken in, whatever the rounding.
        if (next > width * (1.0 + 1e-9))
        {
          continue;
        }
        if (this->Stamp[b] != visit)
        {
          this->Stamp[b] = visit;
          if (IsBasePoint(feature.Type, ids[b], typed ? types[b] : 0, typed))
          {
            ring.push_back(b);
          }
        }
        else if (next >= this->Distance[b])
        {
          continue;
        }
        this->Distance[b] = next;
        queue.emplace(next, b);
      }
    }
    std::sort(ring.begin(), ring.end());
  }

private:
  std::vector<double> Distance;
  std::vector<int> Stamp;
  int Visit = 0;
};

/// Base surface in the ring's principal frame (u along the axis, v across it, w along the
/// normal): a plane (w = 0), a quadric w = Scale * q(u / Scale, v / Scale), or, along a feature
/// the ring does not surround, a local fit under each point (see LocalHeight).
struct BaseSurface
{
  Eigen::Vector3d Centre;
  Eigen::Vector3d Normal;
  Eigen::Vector3d AlongAxis;
  Eigen::Vector3d AcrossAxis;
  double Scale = 1.0;
  Eigen::Matrix<double, 6, 1> Quadric = Eigen::Matrix<double, 6, 1>::Zero();
  BaseFit Fit = BaseFit::Plane;
  double Window = 0.0;                  ///< half-length across the axis of a local fit, mm
  std::vector<Eigen::Vector3d> RingUVW; ///< the ring in the frame, ascending v (local fits)

  static Eigen::Matrix<double, 6, 1> Monomials(double u, double v)
  {
    Eigen::Matrix<double, 6, 1> phi;
    phi << 1.0, u, v, u * u, u * v, v * v;
    return phi;
  }

  Eigen::Vector3d InFrame(const Eigen::Vector3d& p) const
  {
    const Eigen::Vector3d d = p - this->Centre;
    return { d.dot(this->AlongAxis), d.dot(this->AcrossAxis), d.dot(this->Normal) };
  }

  double HeightAbove(const Eigen::Vector3d& p) const
  {
    const Eigen::Vector3d uvw = this->InFrame(p);
    switch (this->Fit)
    {
      case BaseFit::Quadric:
        return uvw.z() -
          this->Scale * Monomials(uvw.x() / this->Scale, uvw.y() / this->Scale).dot(this->Quadric);
      case BaseFit::LocalAlongFeature:
        return this->LocalHeight(uvw);
      case BaseFit::Plane:
        break;
    }
    return uvw.z();
  }

  /// Distance of the point (u, v, w) from the surface w = a + b du + c dv + d dv^2 fitted by
  /// least squares to the ring points within Window across the axis (du, dv: offsets from the
  /// point), measured along that surface's normal at the point. Linear along the axis, since
  /// the ring's two sides leave no lever arm for a curvature across the gap; quadratic across
  /// it, where the ring runs beside the whole feature. So a sheet that bends across its width
  /// moves the base with it, as it does not move a
  /// plane fitted to the whole ring. Where the window holds no ring point on one side of the
  /// point along the axis, or the fit is degenerate, the global plane gives the height.
  double LocalHeight(const Eigen::Vector3d& uvw) const
  {
    auto byV = [](const Eigen::Vector3d& a, double v) { return a.y() < v; };
    const auto first =
      std::lower_bound(this->RingUVW.begin(), this->RingUVW.end(), uvw.y() - this->Window, byV);
    const auto last = std::lower_bound(first, this->RingUVW.end(), uvw.y() + this->Window, byV);
    Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    bool below = false, above = false;
    for (auto q = first; q != last; ++q)
    {
      const double du = (q->x() - uvw.x()) / this->Window, dv = (q->y() - uvw.y()) / this->Window;
      below = below || du < 0.0;
      above = above || du > 0.0;
      const Eigen::Vector4d phi(1.0, du, dv, dv * dv);
      normal.selfadjointView<Eigen::Lower>().rankUpdate(phi);
      rhs += q->z() * phi;
    }
    if (below && above && last - first >= 8)
    {
      const Eigen::LDLT<Eigen::Matrix4d, Eigen::Lower> ldlt(normal);
      const Eigen::Vector4d d = ldlt.vectorD();
      if (ldlt.info() == Eigen::Success && d.minCoeff() > 1e-10 * d.cwiseAbs().maxCoeff())
      {
        const Eigen::Vector4d c = ldlt.solve(rhs);
        const double slopeU = c[1] / this->Window, slopeV = c[2] / this->Window;
        const double height = (uvw.z() - c[0]) / std::sqrt(1.0 + slopeU * slopeU + slopeV * slopeV);
        if (std::isfinite(height))
        {
          return height;
        }
      }
    }
    return uvw.z();
  }
};

/// True when the ring reaches beyond the feature by margin on both ends of each of four
/// in-plane directions (the axis, across it, and the two diagonals): only then does it pin
/// down a quadric's curvature in every direction. Two strips beside a full-width fold leave
/// the quadric's curvature across the gap to a short lever arm, which a slight bend of the
/// strips turns into a large error under the fold.
bool RingSurroundsFeature(const TriangleMesh& mesh, const std::vector<int>& ring,
  const FeatureGroup& feature, const Eigen::Vector3d& along, const Eigen::Vector3d& across,
  double margin)
{
  const double diagonal = std::sqrt(0.5);
  const Eigen::Vector3d directions[4] = { along, across, diagonal * (along + across),
    diagonal * (along - across) };
  for (const Eigen::Vector3d& direction : directions)
  {
    auto extent = [&](const std::vector<int>& points)
    {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const int p : points)
      {
        const double t = mesh.Points.row(p).dot(direction.transpose());
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      return std::make_pair(lo, hi);
    };
    const auto [featureLo, featureHi] = extent(feature.Points);
    const auto [ringLo, ringHi] = extent(ring);
    if (!(ringLo < featureLo - margin && ringHi > featureHi + margin))
    {
      return false;
    }
  }
  return true;
}

/// The base's frame: origin at the ring's centroid, normal its principal axis of least spread
/// (oriented like the ring's surface normals), u the stretch axis projected into the plane.
/// Throws when the ring has fewer than 3 points, lies on a line, or the axis is perpendicular
/// to it.
BaseSurface BaseFrame(const TriangleMesh& mesh, const PointMatrix& normals,
  const std::vector<int>& ring, const FeatureGroup& feature, const Eigen::Vector3d& stretchAxis)
{
  if (ring.size() < 3)
  {
    std::ostringstream msg;
    msg << "feature " << feature.Id << " has only " << ring.size()
        << " surrounding points to fit its base surface to (at least 3 needed); increase the base "
           "ring "
           "width, or label fewer points as the feature so that wall surrounds it.";
    Fail(msg.str());
  }
  BaseSurface base;
  base.Centre.setZero();
  for (const int p : ring)
  {
    base.Centre += mesh.Points.row(p).transpose();
  }
  base.Centre /= static_cast<double>(ring.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d normalSum = Eigen::Vector3d::Zero();
  for (const int p : ring)
  {
    const Eigen::Vector3d d = mesh.Points.row(p).transpose() - base.Centre;
    covariance += d * d.transpose();
    normalSum += normals.row(p).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> principal(covariance);
  const Eigen::Vector3d spread = principal.eigenvalues();
  if (!(spread[1] > 1e-10 * spread[2]))
  {
    std::ostringstream msg;
    msg << "the " << ring.size() << " points around feature " << feature.Id
        << " lie on a line, so no base surface can be fitted; increase the base ring width.";
    Fail(msg.str());
  }
  base.Normal = principal.eigenvectors().col(0);
  if (normalSum.dot(base.Normal) < 0.0)
  {
    base.Normal = -base.Normal;
  }
  const Eigen::Vector3d inPlane = stretchAxis - stretchAxis.dot(base.Normal) * base.Normal;
  if (inPlane.norm() < 1e-3)
  {
    std::ostringstream msg;
    msg << "the stretch axis is perpendicular to the surface around feature " << feature.Id
        << "; give an axis along the surface (the direction the sheet is stretched in).";
    Fail(msg.str());
  }
  base.AlongAxis = inPlane.normalized();
  base.AcrossAxis = base.Normal.cross(base.AlongAxis);
  base.Scale = std::sqrt(spread[2] / static_cast<double>(ring.size()));
  return base;
} // BaseFrame

/// Turns base into a local fit under each point: keeps the ring in the base's frame, sorted by
/// v, and the window of LocalBaseWindowRings ring widths.
void UseLocalFit(
  BaseSurface& base, const TriangleMesh& mesh, const std::vector<int>& ring, double ringWidth)
{
  base.Fit = BaseFit::LocalAlongFeature;
  base.Window = LocalBaseWindowRings * ringWidth;
  base.RingUVW.reserve(ring.size());
  for (const int p : ring)
  {
    base.RingUVW.push_back(base.InFrame(mesh.Points.row(p).transpose()));
  }
  std::sort(base.RingUVW.begin(), base.RingUVW.end(),
    [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.y() < b.y(); });
} // UseLocalFit

/// Fits the quadric height function to the ring (coordinates divided by Scale) by least
/// squares; base keeps the plane when the normal equations are (numerically) singular.
void FitQuadric(BaseSurface& base, const TriangleMesh& mesh, const std::vector<int>& ring)
{
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (const int p : ring)
  {
    const Eigen::Vector3d d = base.InFrame(mesh.Points.row(p).transpose()) / base.Scale;
    const Eigen::Matrix<double, 6, 1> phi = BaseSurface::Monomials(d.x(), d.y());
    normal.selfadjointView<Eigen::Lower>().rankUpdate(phi);
    rhs += d.z() * phi;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>, Eigen::Lower> ldlt(normal);
  const Eigen::Matrix<double, 6, 1> d = ldlt.vectorD();
  if (ldlt.info() == Eigen::Success && d.minCoeff() > 1e-10 * d.cwiseAbs().maxCoeff())
  {
    const Eigen::Matrix<double, 6, 1> quadric = ldlt.solve(rhs);
    if (quadric.allFinite())
    {
      base.Quadric = quadric;
      base.Fit = BaseFit::Quadric;
    }
  }
} // FitQuadric

/// The base surface of a feature from its ring (see the header): a plane, a quadric where the
/// ring surrounds the feature, or else a local fit under each point.
BaseSurface FitBase(const TriangleMesh& mesh, const PointMatrix& normals,
  const std::vector<int>& ring, const FeatureGroup& feature, const Eigen::Vector3d& stretchAxis,
  BaseSurfaceModel model, double ringWidth)
{
  BaseSurface base = BaseFrame(mesh, normals, ring, feature, stretchAxis);
  if (model == BaseSurfaceModel::Plane || ring.size() < 9)
  {
    return base;
  }
  if (!RingSurroundsFeature(mesh, ring, feature, base.AlongAxis, base.AcrossAxis, 0.25 * ringWidth))
  {
    UseLocalFit(base, mesh, ring, ringWidth);
    return base;
  }
  FitQuadric(base, mesh, ring);
  return base;
} // FitBase

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// The column of each of a fold's points (see the header): its offset across the axis from
/// the fold's first point across it (projected: along, across the axis), in FoldColumnWidths.
std::vector<long long> FoldColumns(
  const std::vector<Eigen::Vector2d>& projected, double columnWidth)
{
  double acrossMin = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& q : projected)
  {
    acrossMin = std::min(acrossMin, q.y());
  }
  std::vector<long long> columns;
  columns.reserve(projected.size());
  for (const Eigen::Vector2d& q : projected)
  {
    columns.push_back(static_cast<long long>(std::floor((q.y() - acrossMin) / columnWidth)));
  }
  return columns;
} // FoldColumns

/// A fold's height (see the header): each column's crest is the highest of its points'
/// heights (signed, side the bulge side); the height is the percentile of the crests,
/// interpolated linearly between the sorted crests (100: the highest point).
double FoldCrestHeight(const std::vector<long long>& column, const std::vector<double>& heights,
  double side, double percentile)
{
  std::vector<std::pair<long long, double>> points;
  points.reserve(heights.size());
  for (size_t i = 0; i < heights.size(); ++i)
  {
    points.emplace_back(column[i], side * heights[i]);
  }
  std::sort(points.begin(), points.end());
  std::vector<double> crests;
  for (size_t i = 0; i < points.size(); ++i)
  {
    if (i == 0 || points[i].first != points[i - 1].first)
    {
      crests.push_back(points[i].second);
    }
    else
    {
      crests.back() = std::max(crests.back(), points[i].second);
    }
  }
  std::sort(crests.begin(), crests.end());
  const double rank = percentile / 100.0 * static_cast<double>(crests.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(rank));
  if (below + 1 >= crests.size())
  {
    return crests.back();
  }
  const double t = rank - static_cast<double>(below);
  return (1.0 - t) * crests[below] + t * crests[below + 1];
} // FoldCrestHeight

/// Largest distance between two points: over the convex hull's vertices (monotone chain).
double Diameter(std::vector<Eigen::Vector2d> points)
{
  std::sort(points.begin(), points.end(),
    [](const Eigen::Vector2d& a, const Eigen::Vector2d& b)
    { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (points.size() < 3)
  {
    return points.size() == 2 ? (points[1] - points[0]).norm() : 0.0;
  }
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i)
  {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0)
    {
      --k;
    }
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;)
  {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0)
    {
      --k;
    }
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  double best = 0.0;
  for (size_t i = 0; i < hull.size(); ++i)
  {
    for (size_t j = i + 1; j < hull.size(); ++j)
    {
      best = std::max(best, (hull[i] - hull[j]).squaredNorm());
    }
  }
  return std::sqrt(best);
}

/// The triangles around each vertex, compressed: those of v are
/// Triangles[Offsets[v] .. Offsets[v + 1]).
struct VertexTriangles
{
  std::vector<int> Offsets;
  std::vector<int> Triangles;
};

VertexTriangles BuildVertexTriangles(const TriangleMesh& mesh)
{
  VertexTriangles incident;
  incident.Offsets.assign(static_cast<size_t>(mesh.NumberOfPoints()) + 1, 0);
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      ++incident.Offsets[mesh.Triangles(t, e) + 1];
    }
  }
  for (size_t v = 1; v < incident.Offsets.size(); ++v)
  {
    incident.Offsets[v] += incident.Offsets[v - 1];
  }
  std::vector<int> next(incident.Offsets.begin(), incident.Offsets.end() - 1);
  incident.Triangles.resize(static_cast<size_t>(incident.Offsets.back()));
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      incident.Triangles[next[mesh.Triangles(t, e)]++] = static_cast<int>(t);
    }
  }
  return incident;
}

/// The points of a feature with an edge to a point outside it or on the mesh boundary.
std::vector<int> RimPoints(const VertexAdjacency& adjacency, const std::vector<char>& onBoundary,
  const Eigen::VectorXi& ids, const FeatureGroup& feature)
{
  std::vector<int> rim;
  for (const int p : feature.Points)
  {
    bool onRim = onBoundary[p] != 0;
    for (int k = adjacency.Offsets[p]; k < adjacency.Offsets[p + 1] && !onRim; ++k)
    {
      onRim = ids[adjacency.Neighbours[k]] != feature.Id;
    }
    if (onRim)
    {
      rim.push_back(p);
    }
  }
  return rim;
}

/// The least-squares plane of a polyp's rim, its normal towards the apex: the feature's point
/// farthest from the plane, at Height above it. Valid is false for a rim of fewer than 3
/// points or on a line.
struct RimPlane
{
  bool Valid = false;
  Eigen::Vector3d Centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d Normal = Eigen::Vector3d::UnitZ();
  int Apex = -1;
  double Height = 0.0;
};

RimPlane FitRimPlane(
  const TriangleMesh& mesh, const std::vector<int>& rim, const FeatureGroup& feature)
{
  RimPlane plane;
  if (rim.size() < 3)
  {
    return plane;
  }
  for (const int p : rim)
  {
    plane.Centre += mesh.Points.row(p).transpose();
  }
  plane.Centre /= static_cast<double>(rim.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const int p : rim)
  {
    const Eigen::Vector3d d = mesh.Points.row(p).transpose() - plane.Centre;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> principal(covariance);
  const Eigen::Vector3d spread = principal.eigenvalues();
  if (!(spread[1] > 1e-10 * spread[2]))
  {
    return plane;
  }
  plane.Normal = principal.eigenvectors().col(0);
  double farthest = 0.0;
  for (const int p : feature.Points)
  {
    const double d = (mesh.Points.row(p).transpose() - plane.Centre).dot(plane.Normal);
    if (plane.Apex < 0 || std::abs(d) > std::abs(farthest))
    {
      farthest = d;
      plane.Apex = p;
    }
  }
  if (farthest < 0.0)
  {
    plane.Normal = -plane.Normal;
  }
  plane.Height = std::abs(farthest);
  plane.Valid = true;
  return plane;
}

/// Extent of the feature's points along the stretch axis projected into the plane; NaN when
/// the axis is (nearly) normal to it.
double WidthInPlane(const TriangleMesh& mesh, const FeatureGroup& feature, const RimPlane& plane,
  const Eigen::Vector3d& stretchAxis)
{
  const Eigen::Vector3d inPlane = stretchAxis - stretchAxis.dot(plane.Normal) * plane.Normal;
  if (inPlane.norm() < 1e-3)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const Eigen::Vector3d along = inPlane.normalized();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const int p : feature.Points)
  {
    const double t = mesh.Points.row(p).dot(along.transpose());
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return hi - lo;
}

/// 2 sqrt(mean squared in-plane distance of the rim points from their centroid).
double RimMeanDiameter(const TriangleMesh& mesh, const std::vector<int>& rim, const RimPlane& plane)
{
  double sum = 0.0;
  for (const int p : rim)
  {
    const Eigen::Vector3d d = mesh.Points.row(p).transpose() - plane.Centre;
    sum += (d - d.dot(plane.Normal) * plane.Normal).squaredNorm();
  }
  return 2.0 * std::sqrt(sum / static_cast<double>(rim.size()));
}

/// Summed area of the triangles whose three points belong to the feature.
double FeatureArea(const TriangleMesh& mesh, const VertexTriangles& incident,
  const Eigen::VectorXi& ids, const FeatureGroup& feature)
{
  double area = 0.0;
  for (const int p : feature.Points)
  {
    for (int k = incident.Offsets[p]; k < incident.Offsets[p + 1]; ++k)
    {
      const int t = incident.Triangles[k];
      const int a = mesh.Triangles(t, 0), b = mesh.Triangles(t, 1), c = mesh.Triangles(t, 2);
      // Each triangle once: from its lowest point.
      if (p == std::min({ a, b, c }) && ids[a] == feature.Id && ids[b] == feature.Id &&
        ids[c] == feature.Id)
      {
        area += TriangleArea(mesh, t);
      }
    }
  }
  return area;
}

/// Length of the straight path on triangle (a, b, c) unfolded into the plane, from a virtual
/// source at distances da from a and db from b, across the edge ab, to c; infinity when that
/// path misses the edge (then a path along an edge is shorter) or the distances do not fit
/// the edge.
double UnfoldedDistance(const Eigen::Vector3d& a, double da, const Eigen::Vector3d& b, double db,
  const Eigen::Vector3d& c)
{
  const double infinity = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d ab = b - a, ac = c - a;
  const double length = ab.norm();
  if (!(length > 0.0))
  {
    return infinity;
  }
  const Eigen::Vector3d e = ab / length;
  const double cx = ac.dot(e), cy = (ac - cx * e).norm();
  const double sx = (da * da - db * db + length * length) / (2.0 * length);
  const double sy2 = da * da - sx * sx;
  if (!(sy2 >= 0.0) || !(cy > 0.0))
  {
    return infinity;
  }
  const double sy = -std::sqrt(sy2);
  const double crossing = sx + (cx - sx) * (-sy / (cy - sy));
  if (crossing < 0.0 || crossing > length)
  {
    return infinity;
  }
  return std::hypot(cx - sx, cy - sy);
}

/// Geodesic distances within one feature: Dijkstra along mesh edges, each distance also
/// updated across the feature's triangles unfolded into the plane (as fast marching does), so
/// that paths may cross triangles instead of zigzagging along edges. Scratch arrays are
/// reused from feature to feature.
class FeaturePaths
{
public:
  explicit FeaturePaths(Eigen::Index n)
    : Distance(static_cast<size_t>(n), 0.0)
    , Stamp(static_cast<size_t>(n), -1)
    , Done(static_cast<size_t>(n), -1)
  {
  }

  /// Twice the mean distance from source to the targets it reaches; NaN when it reaches none.
  double MeanDiameterAcross(const TriangleMesh& mesh, const VertexAdjacency& adjacency,
    const VertexTriangles& incident, const Eigen::VectorXi& ids, int id, int source,
    const std::vector<int>& targets)
  {
    this->Run(mesh, adjacency, incident, ids, id, source);
    double sum = 0.0;
    size_t reached = 0;
    for (const int p : targets)
    {
      if (this->Stamp[p] == this->Visit)
      {
        sum += this->Distance[p];
        ++reached;
      }
    }
    return reached > 0 ? 2.0 * sum / static_cast<double>(reached)
                       : std::numeric_limits<double>::quiet_NaN();
  }

private:
  using Entry = std::pair<double, int>;
  using Queue = std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>>;

  void Offer(int v, double distance, Queue& queue)
  {
    if (this->Done[v] == this->Visit || !std::isfinite(distance))
    {
      return;
    }
    if (this->Stamp[v] != this->Visit || distance < this->Distance[v])
    {
      this->Stamp[v] = this->Visit;
      this->Distance[v] = distance;
      queue.emplace(distance, v);
    }
  }

  void Run(const TriangleMesh& mesh, const VertexAdjacency& adjacency,
    const VertexTriangles& incident, const Eigen::VectorXi& ids, int id, int source)
  {
    ++this->Visit;
    Queue queue;
    this->Offer(source, 0.0, queue);
    auto point = [&](int v) -> Eigen::Vector3d { return mesh.Points.row(v).transpose(); };
    while (!queue.empty())
    {
      const auto [distance, a] = queue.top();
      queue.pop();
      if (this->Done[a] == this->Visit || distance > this->Distance[a])
      {
        continue;
      }
      this->Done[a] = this->Visit;
      for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
      {
        const int b = adjacency.Neighbours[k];
        if (ids[b] == id)
        {
          this->Offer(b, distance + (point(b) - point(a)).norm(), queue);
        }
      }
      for (int k = incident.Offsets[a]; k < incident.Offsets[a + 1]; ++k)
      {
        const auto corner = mesh.Triangles.row(incident.Triangles[k]);
        const int at = corner[0] == a ? 0 : corner[1] == a ? 1 : 2;
        for (int turn = 1; turn < 3; ++turn)
        {
          // Across the edge from a to the reached corner b, to the triangle's third corner c.
          const int b = corner[(at + turn) % 3], c = corner[(at + 3 - turn) % 3];
          if (ids[b] == id && ids[c] == id && this->Done[b] == this->Visit)
          {
            this->Offer(c,
              UnfoldedDistance(point(a), distance, point(b), this->Distance[b], point(c)), queue);
          }
        }
      }
    }
  }

  std::vector<double> Distance;
  std::vector<int> Stamp;
  std::vector<int> Done;
  int Visit = 0;
};

/// Everything one surface needs to measure its features.
struct SurfaceMeasurer
{
  const TriangleMesh& Mesh;
  const SurfaceCurvatureResult& Curvature;
  const FeatureMetricsOptions& Options;
  const Eigen::VectorXi& Ids;
  const Eigen::VectorXi& Types;
  Eigen::Vector3d StretchAxis;
  VertexAdjacency Adjacency;
  PointMatrix RingNormals;
  RingCollector Rings;
  /// The curvature radius's ball over edges, without the curvature fit's normal test: a
  /// polyp's steep rim, which the fit drops, still marks the fold points next to it.
  RadiusNeighbourhood Neighbourhood;
  std::vector<char> OnBoundary;
  /// Points no interior point may have within its curvature radius: the mesh boundary, and on
  /// a sheet rolled across its cut the cut's points (AddBorder).
  std::vector<char> Border;
  std::vector<int> Scratch;
  int HopRadius = 1;
  std::vector<int> HopStamp;
  int HopVisit = 0;
  std::vector<int> CountedStamp;
  int CountedVisit = 0;
  VertexTriangles Incident;
  FeaturePaths Paths;

  SurfaceMeasurer(const TriangleMesh& mesh, const SurfaceCurvatureResult& curvature,
    const FeatureMetricsOptions& options, const Eigen::VectorXi& ids, const Eigen::VectorXi& types,
    const Eigen::Vector3d& stretchAxis)
    : Mesh(mesh)
    , Curvature(curvature)
    , Options(options)
    , Ids(ids)
    , Types(types)
    , StretchAxis(stretchAxis)
    , Adjacency(BuildVertexAdjacency(mesh))
    , RingNormals(AreaWeightedVertexNormals(mesh))
    , Rings(mesh.NumberOfPoints())
    , Neighbourhood(mesh, this->Adjacency, this->RingNormals, options.Curvature.Radius, -2.0)
    , OnBoundary(BoundaryVertices(mesh, this->Adjacency))
    , Border(this->OnBoundary)
    , HopRadius(RadiusInHops(mesh, this->Adjacency, options.Curvature.Radius))
    , HopStamp(static_cast<size_t>(mesh.NumberOfPoints()), -1)
    , CountedStamp(static_cast<size_t>(mesh.NumberOfPoints()), 0)
    , Incident(BuildVertexTriangles(mesh))
    , Paths(mesh.NumberOfPoints())
  {
  }

  /// True when every point within the curvature radius of p (over edges, whatever its normal)
  /// belongs to feature id and none lies on the mesh boundary: the fit at p then neither
  /// straddles a junction with the wall or another feature (a polyp's rim crease) nor
  /// extrapolates from a one-sided neighbourhood.
  bool IsInterior(int p, int id)
  {
    this->Neighbourhood.Collect(p, this->Scratch);
    for (const int q : this->Scratch)
    {
      if (this->Ids[q] != id || this->Border[q])
      {
        return false;
      }
    }
    // The same radius in edge hops (breadth-first, Scratch doubles as the queue): hops do not
    // lengthen when a stretch does, so a point next to the wall stays excluded after it.
    const int visit = ++this->HopVisit;
    this->Scratch.assign(1, p);
    this->HopStamp[p] = visit;
    std::vector<int> hops(1, 0);
    for (size_t head = 0; head < this->Scratch.size(); ++head)
    {
      const int a = this->Scratch[head];
      if (hops[head] == this->HopRadius)
      {
        continue;
      }
      for (int k = this->Adjacency.Offsets[a]; k < this->Adjacency.Offsets[a + 1]; ++k)
      {
        const int b = this->Adjacency.Neighbours[k];
        if (this->HopStamp[b] == visit)
        {
          continue;
        }
        if (this->Ids[b] != id || this->Border[b])
        {
          return false;
        }
        this->HopStamp[b] = visit;
        this->Scratch.push_back(b);
        hops.push_back(hops[head] + 1);
      }
    }
    return true;
  }

  /// Makes points border for IsInterior (not for the rim).
  void AddBorder(const std::vector<int>& points)
  {
    for (const int p : points)
    {
      this->Border[p] = 1;
    }
  }

  /// The curvature radius in edge hops: radius / median edge length, rounded up.
  static int RadiusInHops(const TriangleMesh& mesh, const VertexAdjacency& adjacency, double radius)
  {
    std::vector<double> lengths;
    for (Eigen::Index a = 0; a < mesh.NumberOfPoints(); ++a)
    {
      for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
      {
        const int b = adjacency.Neighbours[k];
        if (b > a)
        {
          lengths.push_back((mesh.Points.row(b) - mesh.Points.row(a)).norm());
        }
      }
    }
    if (lengths.empty())
    {
      return 1;
    }
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    const double median = lengths[lengths.size() / 2];
    if (!(median > 0.0))
    {
      return 1;
    }
    // No path has more hops than the mesh has points (and a radius of many edges would not fit
    // an int).
    const double hops =
      std::min(std::ceil(radius / median - 1e-9), static_cast<double>(mesh.NumberOfPoints()));
    return std::max(1, static_cast<int>(hops));
  }

  /// Per point of the feature: whether it is interior (IsInterior) and its fit did not fail.
  std::vector<char> InteriorPoints(const FeatureGroup& feature)
  {
    std::vector<char> interior(feature.Points.size(), 0);
    for (size_t i = 0; i < feature.Points.size(); ++i)
    {
      const int p = feature.Points[i];
      interior[i] = this->Curvature.FitStatus[p] != CurvatureFitStatus::Failed &&
        this->IsInterior(p, feature.Id);
    }
    return interior;
  }

  /// interior: which of the feature's points the maximum curvature is taken over (both
  /// surfaces' interior points when a reference is measured too); null: this surface's own.
  /// columns: a fold's columns (see FoldColumns), taken from this surface when null or empty
  /// (and then stored when not null), so that the reference's columns serve both surfaces.
  FeatureShape Measure(const FeatureGroup& feature, Eigen::VectorXd* pointHeight,
    const std::vector<char>* interior, std::vector<long long>* columns = nullptr)
  {
    std::vector<int> ring;
    this->Rings.Collect(this->Mesh, this->Adjacency, feature, this->Ids, this->Types,
      this->Options.BaseRingWidth, ring);
    const BaseSurface base = FitBase(this->Mesh, this->Curvature.Normals, ring, feature,
      this->StretchAxis, this->Options.BaseModel, this->Options.BaseRingWidth);

    FeatureShape shape;
    shape.NumberOfBasePoints = static_cast<Eigen::Index>(ring.size());
    shape.Base = base.Fit;
    const double side = this->MeasureExtent(feature, base, pointHeight, columns, shape);
    this->MeasureMaximumCurvature(feature, side, interior, shape);
    if (feature.Type == static_cast<int>(FeatureKind::Polyp))
    {
      this->MeasureIntrinsic(feature, shape);
    }
    return shape;
  } // Measure

  /// A polyp's measures on itself, without the base: in its rim plane, its geodesic diameter
  /// across the apex and its surface area (see the header).
  void MeasureIntrinsic(const FeatureGroup& feature, FeatureShape& shape)
  {
    const std::vector<int> rim = RimPoints(this->Adjacency, this->OnBoundary, this->Ids, feature);
    shape.NumberOfRimPoints = static_cast<Eigen::Index>(rim.size());
    shape.SurfaceArea = FeatureArea(this->Mesh, this->Incident, this->Ids, feature);
    // Points without an edge (the first copies of a sheet rolled across its cut, which their
    // second copies replace) are not the polyp's surface: never its apex.
    FeatureGroup connected = feature;
    connected.Points.erase(
      std::remove_if(connected.Points.begin(), connected.Points.end(),
        [&](int p) { return this->Adjacency.Offsets[p] == this->Adjacency.Offsets[p + 1]; }),
      connected.Points.end());
    const RimPlane plane = FitRimPlane(this->Mesh, rim, connected);
    if (!plane.Valid)
    {
      return;
    }
    shape.RimPlaneWidth = WidthInPlane(this->Mesh, feature, plane, this->StretchAxis);
    shape.RimDiameter = RimMeanDiameter(this->Mesh, rim, plane);
    shape.RimPlaneHeight = plane.Height;
    shape.ApexPoint = plane.Apex;
    shape.GeodesicDiameter = this->Paths.MeanDiameterAcross(
      this->Mesh, this->Adjacency, this->Incident, this->Ids, feature.Id, plane.Apex, rim);
  } // MeasureIntrinsic

  /// Height, widths along and across the axis and diameter of the feature's points over base.
  /// Heights count positive towards the bulge side, where the farthest point lies, which is
  /// returned (+1 along the base normal, -1 against it); pointHeight, when given, gets them.
  double MeasureExtent(const FeatureGroup& feature, const BaseSurface& base,
    Eigen::VectorXd* pointHeight, std::vector<long long>* columns, FeatureShape& shape) const
  {
    std::vector<double> heights;
    heights.reserve(feature.Points.size());
    double farthest = 0.0;
    std::vector<Eigen::Vector2d> projected;
    projected.reserve(feature.Points.size());
    double alongMin = std::numeric_limits<double>::infinity(), alongMax = -alongMin;
    double acrossMin = alongMin, acrossMax = -alongMin;
    for (const int p : feature.Points)
    {
      const Eigen::Vector3d point = this->Mesh.Points.row(p).transpose();
      heights.push_back(base.HeightAbove(point));
      if (std::abs(heights.back()) > std::abs(farthest))
      {
        farthest = heights.back();
      }
      const double along = point.dot(base.AlongAxis), across = point.dot(base.AcrossAxis);
      alongMin = std::min(alongMin, along);
      alongMax = std::max(alongMax, along);
      acrossMin = std::min(acrossMin, across);
      acrossMax = std::max(acrossMax, across);
      projected.emplace_back(along, across);
    }
    const double side = farthest < 0.0 ? -1.0 : 1.0;
    shape.Height = std::abs(farthest);
    if (feature.Type == static_cast<int>(FeatureKind::Fold))
    {
      std::vector<long long> own;
      if (!columns || columns->empty())
      {
        own = FoldColumns(projected, this->Options.FoldColumnWidth);
        if (columns)
        {
          *columns = own;
        }
      }
      shape.Height = FoldCrestHeight(
        own.empty() ? *columns : own, heights, side, this->Options.FoldHeightPercentile);
    }
    shape.WidthAlongAxis = alongMax - alongMin;
    shape.WidthAcrossAxis = acrossMax - acrossMin;
    shape.Diameter = Diameter(std::move(projected));
    if (pointHeight)
    {
      for (size_t i = 0; i < feature.Points.size(); ++i)
      {
        (*pointHeight)[feature.Points[i]] = side * heights[i];
      }
    }
    return side;
  } // MeasureExtent

  /// The largest convex curvature (towards the bulge side) over the counted points whose fit
  /// did not fail: the interior ones (see Measure), or every point when none of them is.
  /// Throws when no point of the feature has a curvature.
  void MeasureMaximumCurvature(const FeatureGroup& feature, double side,
    const std::vector<char>* interior, FeatureShape& shape)
  {
    // The base normal agrees with the surface normals around the feature, so a feature that
    // bulges along it bulges towards the surface normals: its convex curvature is k1 then,
    // and -k2 (the larger curvature of the flipped surface) otherwise.
    auto convexCurvature = [&](int p)
    {
      return side > 0.0 ? this->Curvature.MaxPrincipalCurvature[p]
                        : -this->Curvature.MinPrincipalCurvature[p];
    };
    double maximum = -std::numeric_limits<double>::infinity();
    Eigen::Index used = 0;
    const std::vector<char> own = interior ? std::vector<char>() : this->InteriorPoints(feature);
    const std::vector<char>& counted = interior ? *interior : own;
    for (size_t i = 0; i < feature.Points.size(); ++i)
    {
      const int p = feature.Points[i];
      if (counted[i] && this->Curvature.FitStatus[p] != CurvatureFitStatus::Failed)
      {
        maximum = std::max(maximum, convexCurvature(p));
        ++used;
      }
    }
    if (used == 0)
    {
      shape.CurvatureFromInterior = false;
      for (const int p : feature.Points)
      {
        if (this->Curvature.FitStatus[p] != CurvatureFitStatus::Failed)
        {
          maximum = std::max(maximum, convexCurvature(p));
          ++used;
        }
      }
    }
    if (used == 0)
    {
      std::ostringstream msg;
      msg << "the curvature could not be fitted at any of the " << feature.Points.size()
          << " points of feature " << feature.Id << " (too few neighbours within "
          << this->Options.Curvature.Radius
          << " mm); increase the curvature radius to a few mesh spacings.";
      Fail(msg.str());
    }
    shape.MaximumCurvature = maximum;
    shape.NumberOfCurvaturePoints = used;
    shape.SupportedMaximumCurvature =
      this->SupportedMaximum(feature, counted, shape, convexCurvature);
  } // MeasureMaximumCurvature

  /// The largest curvature two counted points joined by a mesh edge both reach: the maximum
  /// over those edges of the smaller of their two curvatures (see the header); the maximum
  /// itself when no two counted points share an edge. counted: as for the maximum (every point
  /// whose fit did not fail when the maximum fell back to them).
  template <typename CurvatureOf>
  double SupportedMaximum(const FeatureGroup& feature, const std::vector<char>& counted,
    const FeatureShape& shape, const CurvatureOf& convexCurvature)
  {
    const int visit = ++this->CountedVisit;
    for (size_t i = 0; i < feature.Points.size(); ++i)
    {
      const int p = feature.Points[i];
      if ((!shape.CurvatureFromInterior || counted[i]) &&
        this->Curvature.FitStatus[p] != CurvatureFitStatus::Failed)
      {
        this->CountedStamp[p] = visit;
      }
    }
    double supported = -std::numeric_limits<double>::infinity();
    for (const int p : feature.Points)
    {
      if (this->CountedStamp[p] != visit)
      {
        continue;
      }
      const double own = convexCurvature(p);
      if (!(own > supported))
      {
        continue; // no edge of p can do better
      }
      for (int k = this->Adjacency.Offsets[p]; k < this->Adjacency.Offsets[p + 1]; ++k)
      {
        const int q = this->Adjacency.Neighbours[k];
        if (this->CountedStamp[q] == visit)
        {
          supported = std::max(supported, std::min(own, convexCurvature(q)));
        }
      }
    }
    return std::isfinite(supported) ? supported : shape.MaximumCurvature;
  } // SupportedMaximum
};

void CheckSurface(const TriangleMesh& mesh, const char* which)
{
  if (mesh.NumberOfPoints() == 0 || mesh.NumberOfTriangles() == 0)
  {
    std::ostringstream msg;
    msg << "the " << which
        << " surface is empty (no points or no triangles); connect a triangulated surface.";
    Fail(msg.str());
  }
  const MeshCheck check = ValidateTriangleMesh(mesh);
  if (!check.Ok)
  {
    std::ostringstream msg;
    msg << "the " << which << " surface is invalid: " << check.Problem
        << "; clean it (e.g. Clean, Triangulate) before measuring.";
    Fail(msg.str());
  }
}

/// Throws unless the surfaces, the label arrays, the stretch axis, the curvature radius, the
/// ring width and a precomputed curvature (when given) are usable together.
void ValidateMetricsInput(const TriangleMesh& surface, const TriangleMesh* reference,
  const Eigen::VectorXi& featureIds, const Eigen::VectorXi& featureTypes,
  const FeatureMetricsOptions& options, const SurfaceCurvatureResult* surfaceCurvature)
{
  CheckSurface(surface, "input");
  const Eigen::Index n = surface.NumberOfPoints();
  if (reference)
  {
    CheckSurface(*reference, "reference");
    if (reference->NumberOfPoints() != n)
    {
      std::ostringstream msg;
      msg << "the reference surface has " << reference->NumberOfPoints()
          << " points but the input has " << n
          << "; connect as reference the surface the stretch started from (same points in the same "
             "order).";
      Fail(msg.str());
    }
  }
  if (featureIds.size() != n)
  {
    std::ostringstream msg;
    msg << "the feature id array has " << featureIds.size() << " values but the surface has " << n
        << " points; choose a point array with one integer label per point.";
    Fail(msg.str());
  }
  if (featureTypes.size() != 0 && featureTypes.size() != n)
  {
    std::ostringstream msg;
    msg << "the feature type array has " << featureTypes.size() << " values but the surface has "
        << n << " points; choose a point array with one type (1 fold, 2 polyp) per point.";
    Fail(msg.str());
  }
  const double axisLength = options.StretchAxis.norm();
  if (!std::isfinite(axisLength) || axisLength < 1e-12)
  {
    Fail("the stretch axis is zero or not finite; give the direction the surface is stretched in.");
  }
  if (!(options.Curvature.Radius > 0.0) || !std::isfinite(options.Curvature.Radius))
  {
    std::ostringstream msg;
    msg << "the curvature radius is " << options.Curvature.Radius
        << " mm; set a positive radius of a few mesh spacings.";
    Fail(msg.str());
  }
  if (!(options.BaseRingWidth > 0.0) || !std::isfinite(options.BaseRingWidth))
  {
    std::ostringstream msg;
    msg << "the base ring width is " << options.BaseRingWidth
        << " mm; set a positive width of a few mesh spacings.";
    Fail(msg.str());
  }
  if (!(options.FoldHeightPercentile >= 0.0 && options.FoldHeightPercentile <= 100.0))
  {
    std::ostringstream msg;
    msg << "the fold height percentile is " << options.FoldHeightPercentile
        << "; set it between 0 and 100 (100: a fold's highest point, 90 by default).";
    Fail(msg.str());
  }
  if (!(options.FoldColumnWidth > 0.0) || !std::isfinite(options.FoldColumnWidth))
  {
    std::ostringstream msg;
    msg << "the fold column width is " << options.FoldColumnWidth
        << " mm; set a positive width of about a mesh spacing or more.";
    Fail(msg.str());
  }
  if (surfaceCurvature && surfaceCurvature->MaxPrincipalCurvature.size() != n)
  {
    Fail("the precomputed curvature belongs to another surface (wrong number of points); recompute "
         "it.");
  }
  const std::string cut = ValidateCutPairs(options.Cut, n);
  if (!cut.empty())
  {
    Fail(cut);
  }
} // ValidateMetricsInput

/// Throws when a feature has fewer points than MinimumFeaturePoints (at least 1).
void CheckFeatureSizes(
  const std::vector<FeatureGroup>& features, const FeatureMetricsOptions& options)
{
  for (const FeatureGroup& feature : features)
  {
    if (static_cast<Eigen::Index>(feature.Points.size()) <
      std::max<Eigen::Index>(1, options.MinimumFeaturePoints))
    {
      std::ostringstream msg;
      msg << "feature " << feature.Id << " has only " << feature.Points.size()
          << (feature.Points.size() == 1 ? " point" : " points") << " (at least "
          << options.MinimumFeaturePoints
          << " needed to measure it); relabel it as wall (0) or merge it with a "
             "neighbouring feature.";
      Fail(msg.str());
    }
  }
} // CheckFeatureSizes

/// Throws unless columnsOf (when given) measured the same features: the same ids, types and
/// numbers of points, in the same order.
void CheckColumnsOf(
  const std::vector<FeatureGroup>& features, const FeatureMetricsResult* columnsOf)
{
  if (!columnsOf)
  {
    return;
  }
  bool same = columnsOf->Features.size() == features.size();
  for (size_t f = 0; same && f < features.size(); ++f)
  {
    const FeatureMeasurement& m = columnsOf->Features[f];
    same = m.Id == features[f].Id && m.Type == features[f].Type &&
      m.NumberOfPoints == static_cast<Eigen::Index>(features[f].Points.size()) &&
      (m.FoldColumns.empty() || m.FoldColumns.size() == features[f].Points.size());
  }
  if (!same)
  {
    Fail("the measurement the folds' columns are to be taken from has other features; measure the "
         "reference with the same labels first.");
  }
} // CheckColumnsOf

/// One feature measured on the surface (after) and, when before is given, on the reference
/// with its maximum curvature over the points interior on both, and the changes. Stretching
/// moves points apart, so a point next to the wall, another feature or the border can leave
/// the curvature radius of it on the stretched surface alone. pointHeight gets the after
/// surface's point heights. givenColumns (without before): a fold's columns, from another
/// surface (see ComputeFeatureMetrics).
FeatureMeasurement MeasureFeature(SurfaceMeasurer& after, SurfaceMeasurer* before,
  const FeatureGroup& feature, Eigen::VectorXd* pointHeight,
  const std::vector<long long>* givenColumns)
{
  FeatureMeasurement m;
  m.Id = feature.Id;
  m.Type = feature.Type;
  m.NumberOfPoints = static_cast<Eigen::Index>(feature.Points.size());
  if (!before)
  {
    if (givenColumns)
    {
      m.FoldColumns = *givenColumns;
    }
    m.After = after.Measure(feature, pointHeight, nullptr, &m.FoldColumns);
    return m;
  }
  std::vector<char> interior = after.InteriorPoints(feature);
  const std::vector<char> interiorBefore = before->InteriorPoints(feature);
  bool any = false;
  for (size_t i = 0; i < interior.size(); ++i)
  {
    interior[i] = interior[i] && interiorBefore[i];
    any = any || interior[i];
  }
  // A fold's columns are those of the reference, so that each column holds the same points on
  // both surfaces.
  m.Before = before->Measure(feature, nullptr, any ? &interior : nullptr, &m.FoldColumns);
  m.HasReference = true;
  m.After = after.Measure(feature, pointHeight, any ? &interior : nullptr, &m.FoldColumns);
  m.ChangePercent = PercentChanges(m.Before, m.After);
  return m;
} // MeasureFeature

/// Throws unless the mesh is valid, the curvature is the mesh's and the thresholds are in
/// range.
void ValidateDetectionInput(const TriangleMesh& mesh, const SurfaceCurvatureResult& curvature,
  const FeatureDetectionOptions& options)
{
  CheckSurface(mesh, "input");
  const Eigen::Index n = mesh.NumberOfPoints();
  if (curvature.ShapeIndex.size() != n || curvature.Curvedness.size() != n ||
    static_cast<Eigen::Index>(curvature.FitStatus.size()) != n)
  {
    Fail("feature detection was given the curvature of another surface (wrong number of points); "
         "recompute it.");
  }
  auto inRange = [](double x, double lo, double hi)
  { return std::isfinite(x) && x >= lo && x <= hi; };
  if (!inRange(options.FoldMinimumShapeIndex, -1.0, 1.0) ||
    !inRange(options.FoldMaximumShapeIndex, -1.0, 1.0) ||
    !inRange(options.PolypMinimumShapeIndex, -1.0, 1.0) ||
    !(options.FoldMinimumShapeIndex < options.FoldMaximumShapeIndex))
  {
    Fail(
      "the shape-index thresholds must lie in [-1, 1] with the fold minimum below the fold maximum "
      "(ridges are +0.5, caps +1).");
  }
  if (!inRange(options.FoldMinimumCurvedness, 0.0, 1e300) ||
    !inRange(options.PolypMinimumCurvedness, 0.0, 1e300) ||
    !(options.GrowFraction > 0.0 && options.GrowFraction <= 1.0))
  {
    Fail("the curvedness thresholds must be non-negative (1/mm) and the grow fraction in (0, 1].");
  }
  if (!inRange(options.FoldDilation, 0.0, 1e300) || !inRange(options.PolypDilation, 0.0, 1e300))
  {
    Fail("the dilation distances must be non-negative (mm).");
  }
  if (options.MinimumFoldPoints < 1 || options.MinimumPolypPoints < 1)
  {
    Fail("the minimum feature sizes must be at least 1 point.");
  }
} // ValidateDetectionInput

/// Per point: its class by shape index (0 none, fold, polyp) where its curvedness reaches
/// GrowFraction of the class's minimum, and whether it reaches the minimum itself (strong).
void ClassifyPoints(const SurfaceCurvatureResult& curvature, const FeatureDetectionOptions& options,
  std::vector<int>& kind, std::vector<char>& strong)
{
  const Eigen::Index n = curvature.ShapeIndex.size();
  const int fold = static_cast<int>(FeatureKind::Fold),
            polyp = static_cast<int>(FeatureKind::Polyp);
  const double orientation = options.FeaturesBulgeAgainstNormals ? -1.0 : 1.0;
  kind.assign(static_cast<size_t>(n), 0);
  strong.assign(static_cast<size_t>(n), 0);
  for (Eigen::Index v = 0; v < n; ++v)
  {
    if (curvature.FitStatus[v] == CurvatureFitStatus::Failed)
    {
      continue;
    }
    const double shapeIndex = orientation * curvature.ShapeIndex[v];
    const double curvedness = curvature.Curvedness[v];
    if (shapeIndex >= options.PolypMinimumShapeIndex &&
      curvedness >= options.GrowFraction * options.PolypMinimumCurvedness)
    {
      kind[v] = polyp;
      strong[v] = curvedness >= options.PolypMinimumCurvedness;
    }
    else if (shapeIndex >= options.FoldMinimumShapeIndex &&
      shapeIndex < options.FoldMaximumShapeIndex &&
      curvedness >= options.GrowFraction * options.FoldMinimumCurvedness)
    {
      kind[v] = fold;
      strong[v] = curvedness >= options.FoldMinimumCurvedness;
    }
  }
} // ClassifyPoints

/// The connected sets of points of one class (over edges) that hold a strong point and have
/// at least the class's minimum number of points, per class in order of their lowest point.
void ConnectedFeatures(const VertexAdjacency& adjacency, const std::vector<int>& kind,
  const std::vector<char>& strong, const FeatureDetectionOptions& options,
  std::vector<std::vector<int>>& folds, std::vector<std::vector<int>>& polyps)
{
  const int fold = static_cast<int>(FeatureKind::Fold);
  const Eigen::Index n = static_cast<Eigen::Index>(kind.size());
  std::vector<char> seen(static_cast<size_t>(n), 0);
  std::vector<int> component;
  for (Eigen::Index start = 0; start < n; ++start)
  {
    if (kind[start] == 0 || seen[start])
    {
      continue;
    }
    const int type = kind[start];
    component.assign(1, static_cast<int>(start));
    seen[start] = 1;
    bool hasStrong = false;
    for (size_t head = 0; head < component.size(); ++head)
    {
      const int a = component[head];
      hasStrong = hasStrong || strong[a];
      for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
      {
        const int b = adjacency.Neighbours[k];
        if (!seen[b] && kind[b] == type)
        {
          seen[b] = 1;
          component.push_back(b);
        }
      }
    }
    const Eigen::Index minimum =
      type == fold ? options.MinimumFoldPoints : options.MinimumPolypPoints;
    if (hasStrong && static_cast<Eigen::Index>(component.size()) >= minimum)
    {
      (type == fold ? folds : polyps).push_back(component);
    }
  }
} // ConnectedFeatures

/// Grows the features into the surroundings, each point joining the nearest feature within its
/// class's dilation distance (multi-source Dijkstra over edges). Returns per point its feature,
/// numbered folds first, or -1.
std::vector<int> DilateFeatures(const TriangleMesh& mesh, const VertexAdjacency& adjacency,
  const std::vector<std::vector<int>>& folds, const std::vector<std::vector<int>>& polyps,
  const FeatureDetectionOptions& options)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  const int numberOfFolds = static_cast<int>(folds.size());
  std::vector<int> owner(static_cast<size_t>(n), -1);
  std::vector<double> reach(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  int feature = 0;
  for (const auto* group : { &folds, &polyps })
  {
    for (const auto& members : *group)
    {
      for (const int v : members)
      {
        owner[v] = feature;
        reach[v] = 0.0;
        queue.emplace(0.0, v);
      }
      ++feature;
    }
  }
  while (!queue.empty())
  {
    const auto [distance, a] = queue.top();
    queue.pop();
    if (distance > reach[a])
    {
      continue;
    }
    const double limit = owner[a] < numberOfFolds ? options.FoldDilation : options.PolypDilation;
    for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
    {
      const int b = adjacency.Neighbours[k];
      const double next = distance + (mesh.Points.row(b) - mesh.Points.row(a)).norm();
      if (next < reach[b] && next <= limit * (1.0 + 1e-9))
      {
        reach[b] = next;
        owner[b] = owner[a];
        queue.emplace(next, b);
      }
    }
  }
  return owner;
} // DilateFeatures

} // namespace

double PercentChange(double before, double after)
{
  if (before == 0.0)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return 100.0 * (after - before) / std::abs(before);
}

FeatureShape PercentChanges(const FeatureShape& before, const FeatureShape& after)
{
  FeatureShape change;
  change.Height = PercentChange(before.Height, after.Height);
  change.MaximumCurvature = PercentChange(before.MaximumCurvature, after.MaximumCurvature);
  change.SupportedMaximumCurvature =
    PercentChange(before.SupportedMaximumCurvature, after.SupportedMaximumCurvature);
  change.WidthAlongAxis = PercentChange(before.WidthAlongAxis, after.WidthAlongAxis);
  change.WidthAcrossAxis = PercentChange(before.WidthAcrossAxis, after.WidthAcrossAxis);
  change.Diameter = PercentChange(before.Diameter, after.Diameter);
  change.RimPlaneWidth = PercentChange(before.RimPlaneWidth, after.RimPlaneWidth);
  change.RimDiameter = PercentChange(before.RimDiameter, after.RimDiameter);
  change.RimPlaneHeight = PercentChange(before.RimPlaneHeight, after.RimPlaneHeight);
  change.GeodesicDiameter = PercentChange(before.GeodesicDiameter, after.GeodesicDiameter);
  change.SurfaceArea = PercentChange(before.SurfaceArea, after.SurfaceArea);
  return change;
}

namespace
{

/// The features the sheet's cut divides (Across) and the rolled sheets they are measured on
/// (see the header, "Features across the cut"). The decision is the reference's when there is
/// one, columnsOf's when given, otherwise the surface's.
struct CutSheets
{
  std::vector<char> Across;
  TriangleMesh RolledSurface, RolledReference;
  SurfaceCurvatureResult SurfaceCurvature, ReferenceCurvature;
  std::unique_ptr<SurfaceMeasurer> After, Before;
  std::vector<int> Seam; ///< the rolled sheets' points on the cut (the pairs' second copies)
  const FeatureMetricsOptions& Options;
  const Eigen::Vector3d Axis;
  bool Any = false;

  CutSheets(const TriangleMesh& surface, const TriangleMesh* reference,
    const std::vector<FeatureGroup>& features, const FeatureMetricsOptions& options,
    const FeatureMetricsResult* columnsOf, const Eigen::Vector3d& axis)
    : Across(features.size(), 0)
    , Options(options)
    , Axis(axis)
  {
    if (options.Cut.empty())
    {
      return;
    }
    const TriangleMesh& decides = reference ? *reference : surface;
    const CutPairs pairs = OrientCutPairs(decides, options.Cut);
    for (const std::array<int, 2>& pair : pairs)
    {
      this->Seam.push_back(pair[1]);
    }
    const std::vector<char> sides = CutSides(decides, pairs);
    this->RolledSurface = RollAcrossCut(surface, pairs, sides);
    if (reference)
    {
      this->RolledReference = RollAcrossCut(*reference, pairs, sides);
    }
    const TriangleMesh& rolled = reference ? this->RolledReference : this->RolledSurface;
    for (size_t f = 0; f < features.size(); ++f)
    {
      this->Across[f] = !reference && columnsOf
        ? columnsOf->Features[f].MeasuredAcrossCut
        : CountPieces(rolled, features[f].Points) < CountPieces(decides, features[f].Points);
      this->Any = this->Any || this->Across[f];
    }
  }

  /// The rolled sheets' curvature and measurers, when a feature is across the cut; false when
  /// the curvature was aborted.
  bool Measure(const Eigen::VectorXi& ids, const Eigen::VectorXi& types)
  {
    if (!this->Any)
    {
      return true;
    }
    this->SurfaceCurvature = ComputeSurfaceCurvature(this->RolledSurface, this->Options.Curvature);
    if (this->SurfaceCurvature.Aborted)
    {
      return false;
    }
    this->After = std::make_unique<SurfaceMeasurer>(
      this->RolledSurface, this->SurfaceCurvature, this->Options, ids, types, this->Axis);
    this->After->AddBorder(this->Seam);
    if (this->RolledReference.NumberOfPoints() > 0)
    {
      this->ReferenceCurvature =
        ComputeSurfaceCurvature(this->RolledReference, this->Options.Curvature);
      if (this->ReferenceCurvature.Aborted)
      {
        return false;
      }
      this->Before = std::make_unique<SurfaceMeasurer>(
        this->RolledReference, this->ReferenceCurvature, this->Options, ids, types, this->Axis);
      this->Before->AddBorder(this->Seam);
    }
    return true;
  }
};

} // namespace

FeatureMetricsResult ComputeFeatureMetrics(const TriangleMesh& surface,
  const TriangleMesh* reference, const Eigen::VectorXi& featureIds,
  const Eigen::VectorXi& featureTypes, const FeatureMetricsOptions& options,
  const SurfaceCurvatureResult* surfaceCurvature, const FeatureMetricsResult* columnsOf,
  const SurfaceCurvatureResult* referenceCurvature)
{
  ValidateMetricsInput(surface, reference, featureIds, featureTypes, options, surfaceCurvature);
  if (reference && referenceCurvature &&
    referenceCurvature->MaxPrincipalCurvature.size() != reference->NumberOfPoints())
  {
    Fail("the precomputed curvature of the reference belongs to another surface (wrong number of "
         "points); recompute it.");
  }
  const Eigen::Index n = surface.NumberOfPoints();
  const Eigen::Vector3d axis = options.StretchAxis / options.StretchAxis.norm();
  const std::vector<FeatureGroup> features = GroupFeatures(featureIds, featureTypes);
  CheckFeatureSizes(features, options);
  CheckColumnsOf(features, columnsOf);

  FeatureMetricsResult result;
  result.Curvature =
    surfaceCurvature ? *surfaceCurvature : ComputeSurfaceCurvature(surface, options.Curvature);
  if (result.Curvature.Aborted)
  {
    result.Aborted = true;
    return result;
  }
  result.PointHeight.setZero(n);
  SurfaceMeasurer after(surface, result.Curvature, options, featureIds, featureTypes, axis);
  SurfaceCurvatureResult ownReferenceCurvature;
  std::unique_ptr<SurfaceMeasurer> before;
  if (reference)
  {
    if (!referenceCurvature)
    {
      ownReferenceCurvature = ComputeSurfaceCurvature(*reference, options.Curvature);
      if (ownReferenceCurvature.Aborted)
      {
        result.Aborted = true;
        return result;
      }
    }
    before = std::make_unique<SurfaceMeasurer>(*reference,
      referenceCurvature ? *referenceCurvature : ownReferenceCurvature, options, featureIds,
      featureTypes, axis);
  }
  CutSheets cut(surface, reference, features, options, columnsOf, axis);
  if (!cut.Measure(featureIds, featureTypes))
  {
    result.Aborted = true;
    return result;
  }
  for (size_t f = 0; f < features.size(); ++f)
  {
    const bool across = cut.Across[f] != 0;
    SurfaceMeasurer& onAfter = across ? *cut.After : after;
    SurfaceMeasurer* onBefore = across ? cut.Before.get() : before.get();
    result.Features.push_back(MeasureFeature(onAfter, onBefore, features[f], &result.PointHeight,
      !reference && columnsOf && !columnsOf->Features[f].FoldColumns.empty()
        ? &columnsOf->Features[f].FoldColumns
        : nullptr));
    result.Features.back().MeasuredAcrossCut = across;
  }
  return result;
} // ComputeFeatureMetrics

DetectedFeatures DetectFeatures(const TriangleMesh& mesh, const SurfaceCurvatureResult& curvature,
  const FeatureDetectionOptions& options)
{
  ValidateDetectionInput(mesh, curvature, options);
  const Eigen::Index n = mesh.NumberOfPoints();
  std::vector<int> kind;
  std::vector<char> strong;
  ClassifyPoints(curvature, options, kind, strong);
  const VertexAdjacency adjacency = BuildVertexAdjacency(mesh);
  std::vector<std::vector<int>> folds, polyps;
  ConnectedFeatures(adjacency, kind, strong, options, folds, polyps);
  const std::vector<int> owner = DilateFeatures(mesh, adjacency, folds, polyps, options);

  const int numberOfFolds = static_cast<int>(folds.size());
  DetectedFeatures detected;
  detected.FeatureId.setZero(n);
  detected.FeatureType.setZero(n);
  detected.NumberOfFolds = numberOfFolds;
  detected.NumberOfPolyps = static_cast<int>(polyps.size());
  for (Eigen::Index v = 0; v < n; ++v)
  {
    if (owner[v] >= 0)
    {
      detected.FeatureId[v] = owner[v] + 1;
      detected.FeatureType[v] =
        static_cast<int>(owner[v] < numberOfFolds ? FeatureKind::Fold : FeatureKind::Polyp);
    }
  }
  return detected;
} // DetectFeatures

} // namespace foldremoval
