#include "SurfaceCurvature.h"

#include "MeshCoarsening.h"
#include "ParallelFor.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace foldremoval
{

namespace
{

constexpr double Pi = 3.14159265358979323846;

/// Curvedness times radius below which a surface counts as flat (its shape index is 0).
constexpr double FlatCurvedness = 1e-8;

constexpr int UnknownsOfDegree(int degree)
{
  return (degree + 1) * (degree + 2) / 2;
}

/// Fewest points accepted for a fit of that degree: a little more than the unknowns, so that a
/// fit never just interpolates a handful of points. Above the quadric they are effective
/// points, Kish's count (sum w)^2 / sum w^2 of the weights, since the weights fall to zero at
/// the radius (on a regular mesh it is 5/9 of the points within it), so that a cubic does not
/// fit noise through points that barely count. The quadric, the fallback, counts every point of
/// positive weight, so that coarse sheets keep a fit. Documentation/Design/Metrics.md has the
/// cases behind both rules.
int MinimumPointsOfDegree(int degree)
{
  const int unknowns = UnknownsOfDegree(degree);
  return degree == 2 ? unknowns + 1 : unknowns + degree;
}

/// One neighbour in the tangent frame, coordinates divided by the radius.
struct LocalPoint
{
  Eigen::Vector3d Offset; ///< (p - p0) / radius, world axes
  double Weight;
};

template <int K, typename Array>
inline void Monomials(double u, double v, Array& phi)
{
  phi[0] = 1.0;
  phi[1] = u;
  phi[2] = v;
  phi[3] = u * u;
  phi[4] = u * v;
  phi[5] = v * v;
  if constexpr (K >= 10)
  {
    phi[6] = u * u * u;
    phi[7] = u * u * v;
    phi[8] = u * v * v;
    phi[9] = v * v * v;
  }
  if constexpr (K >= 15)
  {
    phi[10] = phi[6] * u;
    phi[11] = phi[6] * v;
    phi[12] = phi[7] * v;
    phi[13] = phi[8] * v;
    phi[14] = phi[9] * v;
  }
}

/// The tangent-frame coordinates of the fit's points of positive weight, per thread.
struct FrameCoordinates
{
  std::vector<double> U, V, Height, Weight;
};

/// Adds to the lower triangle of the column-major K x K matrix normal the sums of
/// w phi[i] phi[j] over the points, and to rhs those of w h phi[i]: per entry the operations
/// and their order of Eigen's selfadjoint rankUpdate ((w phi[i]) phi[j], point after point),
/// in loops of fixed length that the compiler unrolls and vectorizes over the entries.
template <int K>
inline __attribute__((always_inline)) void AccumulateNormalEquations(std::size_t count,
  const double* u, const double* v, const double* h, const double* w, double* __restrict normal,
  double* __restrict rhs)
{
  double phi[K];
  for (std::size_t p = 0; p < count; ++p)
  {
    Monomials<K>(u[p], v[p], phi);
#pragma GCC unroll 16
    for (int i = 0; i < K; ++i)
    {
      const double scaled = w[p] * phi[i];
      double* column = normal + i * K;
#pragma GCC unroll 16
      for (int j = i; j < K; ++j)
      {
        column[j] += scaled * phi[j];
      }
    }
    const double scaled = w[p] * h[p];
#pragma GCC unroll 16
    for (int i = 0; i < K; ++i)
    {
      rhs[i] += scaled * phi[i];
    }
  }
}

// Where the compiler and processor allow, an AVX2 version of the accumulation chosen at run
// time (about 60 % of the curvature's time at 500 points per neighbourhood). Without FMA
// (AVX2 does not enable it) every product and sum is rounded as in the SSE2 build, so the
// result is bit for bit the same.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&                             \
  !defined(FOLDREMOVAL_NO_TARGET_CLONES)
#define FOLDREMOVAL_ACCUMULATION_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FOLDREMOVAL_ACCUMULATION_CLONES
#endif

FOLDREMOVAL_ACCUMULATION_CLONES void AccumulateQuadric(std::size_t count, const double* u,
  const double* v, const double* h, const double* w, double* __restrict normal,
  double* __restrict rhs)
{
  AccumulateNormalEquations<6>(count, u, v, h, w, normal, rhs);
}

FOLDREMOVAL_ACCUMULATION_CLONES void AccumulateCubic(std::size_t count, const double* u,
  const double* v, const double* h, const double* w, double* __restrict normal,
  double* __restrict rhs)
{
  AccumulateNormalEquations<10>(count, u, v, h, w, normal, rhs);
}

FOLDREMOVAL_ACCUMULATION_CLONES void AccumulateQuartic(std::size_t count, const double* u,
  const double* v, const double* h, const double* w, double* __restrict normal,
  double* __restrict rhs)
{
  AccumulateNormalEquations<15>(count, u, v, h, w, normal, rhs);
}

/// Fills frame with the coordinates of the points of positive weight in the frame (t1, t2, n).
void FrameOfPoints(const std::vector<LocalPoint>& points, const Eigen::Vector3d& t1,
  const Eigen::Vector3d& t2, const Eigen::Vector3d& n, FrameCoordinates& frame)
{
  frame.U.clear();
  frame.V.clear();
  frame.Height.clear();
  frame.Weight.clear();
  for (const LocalPoint& p : points)
  {
    if (p.Weight <= 0.0)
    {
      continue;
    }
    frame.U.push_back(p.Offset.dot(t1));
    frame.V.push_back(p.Offset.dot(t2));
    frame.Height.push_back(p.Offset.dot(n));
    frame.Weight.push_back(p.Weight);
  }
}

/// Weighted least-squares height fit of the points in frame; returns false when the normal
/// equations are (numerically) singular. Only the first six coefficients are returned: the
/// curvature at the origin needs no more.
template <int K>
bool FitHeight(const FrameCoordinates& frame, Eigen::Matrix<double, 6, 1>& jet)
{
  using Vector = Eigen::Matrix<double, K, 1>;
  using Matrix = Eigen::Matrix<double, K, K>;
  Matrix normal = Matrix::Zero();
  Vector rhs = Vector::Zero();
  void (*accumulate)(std::size_t, const double*, const double*, const double*, const double*,
    double*, double*) = K == 6 ? AccumulateQuadric
    : K == 10                  ? AccumulateCubic
                               : AccumulateQuartic;
  accumulate(frame.U.size(), frame.U.data(), frame.V.data(), frame.Height.data(),
    frame.Weight.data(), normal.data(), rhs.data());
  const Eigen::LDLT<Matrix, Eigen::Lower> ldlt(normal);
  if (ldlt.info() != Eigen::Success)
  {
    return false;
  }
  const Vector d = ldlt.vectorD();
  const double largest = d.cwiseAbs().maxCoeff();
  if (!(largest > 0.0) || d.minCoeff() <= 1e-12 * largest)
  {
    return false;
  }
  const Vector c = ldlt.solve(rhs);
  if (!c.allFinite())
  {
    return false;
  }
  jet = c.template head<6>();
  return true;
}

bool FitOfDegree(int degree, const FrameCoordinates& frame, Eigen::Matrix<double, 6, 1>& jet)
{
  switch (degree)
  {
    case 4:
      return FitHeight<15>(frame, jet);
    case 3:
      return FitHeight<10>(frame, jet);
    default:
      return FitHeight<6>(frame, jet);
  }
}

/// Any orthonormal tangent pair completing n (the fit does not depend on the choice: the
/// polynomial spaces and the weights are invariant under rotation about n).
void TangentFrame(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2)
{
  Eigen::Index axis;
  n.cwiseAbs().minCoeff(&axis);
  t1 = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  t2 = n.cross(t1);
}

/// Throws unless the mesh is valid, the radius positive and finite and both degrees in 2..4.
void ValidateCurvatureInput(const TriangleMesh& mesh, const SurfaceCurvatureOptions& options)
{
  const MeshCheck check = ValidateTriangleMesh(mesh);
  if (!check.Ok)
  {
    throw std::invalid_argument("Surface curvature: " + check.Problem +
      "; give a non-empty triangle surface with finite coordinates.");
  }
  if (!(options.Radius > 0.0) || !std::isfinite(options.Radius))
  {
    std::ostringstream msg;
    msg << "Surface curvature: the neighbourhood radius is " << options.Radius
        << " mm; set a positive radius of a few mesh spacings.";
    throw std::invalid_argument(msg.str());
  }
  for (const int degree : { options.FitDegree, options.BoundaryFitDegree })
  {
    if (degree < 2 || degree > 4)
    {
      std::ostringstream msg;
      msg << "Surface curvature: fit degree " << degree << " is not supported; use 2, 3 or 4.";
      throw std::invalid_argument(msg.str());
    }
  }
  if (!(options.CoarseCopyEdgeLength >= 0.0) || !std::isfinite(options.CoarseCopyEdgeLength))
  {
    std::ostringstream msg;
    msg << "Surface curvature: the coarse copy's edge length is " << options.CoarseCopyEdgeLength
        << " mm; set 0 (fit on the mesh itself) or a positive length, e.g. an eighth of the "
           "radius.";
    throw std::invalid_argument(msg.str());
  }
} // ValidateCurvatureInput

/// The result for n vertices before any fit: curvatures and directions 0, the one-ring
/// normals, every fit Failed.
SurfaceCurvatureResult EmptyResult(Eigen::Index n, const PointMatrix& ringNormals)
{
  SurfaceCurvatureResult result;
  result.MeanCurvature.setZero(n);
  result.GaussianCurvature.setZero(n);
  result.MaxPrincipalCurvature.setZero(n);
  result.MinPrincipalCurvature.setZero(n);
  result.ShapeIndex.setZero(n);
  result.Curvedness.setZero(n);
  result.MaxPrincipalDirection.setZero(n, 3);
  result.MinPrincipalDirection.setZero(n, 3);
  result.Normals = ringNormals;
  result.FitStatus.assign(static_cast<size_t>(n), CurvatureFitStatus::Failed);
  result.NeighbourCount.setZero(n);
  return result;
} // EmptyResult

/// The fit's points around a vertex: offsets from it divided by the radius, weighted by vertex
/// area times (1 - (d / radius)^2)^2, and how many points support a fit.
struct FitPoints
{
  std::vector<LocalPoint> Points;
  FrameCoordinates Frame;       ///< scratch: the points in the current fit's frame
  int WeightedPoints = 0;       ///< points of positive weight
  double EffectivePoints = 0.0; ///< Kish's (sum w)^2 / sum w^2
};

/// Fills points with the members of the neighbourhood of the point at centre.
void GatherFitPoints(const TriangleMesh& mesh, const Eigen::VectorXd& areas,
  const std::vector<int>& members, const Eigen::Vector3d& centre, double radius, FitPoints& points)
{
  points.Points.clear();
  double weightSum = 0.0, weightSquares = 0.0;
  int weightedPoints = 0;
  for (const int m : members)
  {
    LocalPoint p;
    p.Offset = (mesh.Points.row(m).transpose() - centre) / radius;
    const double falloff = 1.0 - p.Offset.squaredNorm();
    p.Weight = areas[m] * falloff * falloff;
    weightSum += p.Weight;
    weightedPoints += p.Weight > 0.0 ? 1 : 0;
    weightSquares += p.Weight * p.Weight;
    points.Points.push_back(p);
  }
  points.WeightedPoints = weightedPoints;
  points.EffectivePoints = weightSquares > 0.0 ? weightSum * weightSum / weightSquares : 0.0;
} // GatherFitPoints

/// The height fit at a vertex: the highest degree from wantedDegree down to 2 that the points
/// support (MinimumPointsOfDegree) and that is not singular, in the frame of normal (in: the
/// one-ring normal). With refine, fits again in the frame of the first fit's normal (normal
/// then holds it). Returns the degree of the last fit, 0 when none succeeded; t1, t2 and jet
/// hold its frame and coefficients.
int FitJet(FitPoints& points, int wantedDegree, bool refine, Eigen::Vector3d& normal,
  Eigen::Vector3d& t1, Eigen::Vector3d& t2, Eigen::Matrix<double, 6, 1>& jet)
{
  int usedDegree = 0;
  const int passes = refine ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass)
  {
    TangentFrame(normal, t1, t2);
    FrameOfPoints(points.Points, t1, t2, normal, points.Frame);
    usedDegree = 0;
    for (int degree = wantedDegree; degree >= 2; --degree)
    {
      const double support =
        degree == 2 ? static_cast<double>(points.WeightedPoints) : points.EffectivePoints;
      if (support >= MinimumPointsOfDegree(degree) && FitOfDegree(degree, points.Frame, jet))
      {
        usedDegree = degree;
        break;
      }
    }
    if (usedDegree == 0)
    {
      break;
    }
    if (pass + 1 < passes)
    {
      normal = (normal - jet[1] * t1 - jet[2] * t2).normalized();
    }
  }
  return usedDegree;
} // FitJet

/// Stores in row v of result the principal curvatures k1 >= k2 and the measures derived from
/// them (on a plane the shape index is atan2 of rounding noise: 0, planar,
/// instead).
void StorePrincipalCurvatures(
  double k1, double k2, double radius, Eigen::Index v, SurfaceCurvatureResult& result)
{
  result.MaxPrincipalCurvature[v] = k1;
  result.MinPrincipalCurvature[v] = k2;
  result.MeanCurvature[v] = 0.5 * (k1 + k2);
  result.GaussianCurvature[v] = k1 * k2;
  result.Curvedness[v] = KoenderinkCurvedness(k1, k2);
  result.ShapeIndex[v] =
    result.Curvedness[v] * radius > FlatCurvedness ? KoenderinkShapeIndex(k1, k2) : 0.0;
}

/// Stores in row v of result the principal curvatures and directions, their derived measures
/// and the normal of the fitted graph w(u, v) at the origin of the frame (t1, t2, normal).
void StoreCurvatures(const Eigen::Matrix<double, 6, 1>& jet, const Eigen::Vector3d& t1,
  const Eigen::Vector3d& t2, const Eigen::Vector3d& normal, double radius, Eigen::Index v,
  SurfaceCurvatureResult& result)
{
  // Derivatives of the graph at the origin, in mm (the fit used coordinates / radius: slopes
  // are unchanged, second derivatives scale by 1 / radius).
  const double wu = jet[1], wv = jet[2];
  const double wuu = 2.0 * jet[3] / radius, wuv = jet[4] / radius, wvv = 2.0 * jet[5] / radius;
  const double stretch = std::sqrt(1.0 + wu * wu + wv * wv);
  Eigen::Matrix2d first, second;
  first << 1.0 + wu * wu, wu * wv, wu * wv, 1.0 + wv * wv;
  second << wuu / stretch, wuv / stretch, wuv / stretch, wvv / stretch;
  // Eigenvalues of the shape operator w.r.t. the fitted normal, ascending; negated for the
  // convention "positive where bulging towards the normal", so the first becomes k1.
  // Generalized problem second x = k first x, whitened by first = L L^T.
  const Eigen::Matrix2d lower = first.llt().matrixL();
  const Eigen::Matrix2d lowerInverse = lower.inverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> shape;
  shape.computeDirect(lowerInverse * second * lowerInverse.transpose());
  const double k1 = -shape.eigenvalues()[0];
  const double k2 = -shape.eigenvalues()[1];
  const Eigen::Vector3d du = t1 + wu * normal, dv = t2 + wv * normal;
  const Eigen::Vector2d e1 = lowerInverse.transpose() * shape.eigenvectors().col(0);
  const Eigen::Vector2d e2 = lowerInverse.transpose() * shape.eigenvectors().col(1);

  StorePrincipalCurvatures(k1, k2, radius, v, result);
  result.MaxPrincipalDirection.row(v) = (e1[0] * du + e1[1] * dv).normalized().transpose();
  result.MinPrincipalDirection.row(v) = (e2[0] * du + e2[1] * dv).normalized().transpose();
  result.Normals.row(v) = (normal - wu * t1 - wv * t2).normalized().transpose();
} // StoreCurvatures

} // namespace

VertexAdjacency BuildVertexAdjacency(const TriangleMesh& mesh)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  VertexAdjacency adjacency;
  std::vector<int> count(static_cast<size_t>(n) + 1, 0);
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      count[mesh.Triangles(t, e) + 1] += 2;
    }
  }
  for (Eigen::Index v = 0; v < n; ++v)
  {
    count[v + 1] += count[v];
  }
  std::vector<int> fill(count.begin(), count.end() - 1);
  std::vector<int> all(count.back());
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      const int a = mesh.Triangles(t, e);
      all[fill[a]++] = mesh.Triangles(t, (e + 1) % 3);
      all[fill[a]++] = mesh.Triangles(t, (e + 2) % 3);
    }
  }
  adjacency.Offsets.assign(static_cast<size_t>(n) + 1, 0);
  adjacency.Neighbours.reserve(all.size() / 2 + 1);
  for (Eigen::Index v = 0; v < n; ++v)
  {
    auto first = all.begin() + count[v];
    auto last = all.begin() + count[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    adjacency.Neighbours.insert(adjacency.Neighbours.end(), first, last);
    adjacency.Offsets[v + 1] = static_cast<int>(adjacency.Neighbours.size());
  }
  return adjacency;
}

std::vector<char> BoundaryVertices(const TriangleMesh& mesh, const VertexAdjacency& adjacency)
{
  // Around an inner manifold vertex triangles and neighbours alternate in a closed fan.
  std::vector<int> triangles(static_cast<size_t>(mesh.NumberOfPoints()), 0);
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      ++triangles[mesh.Triangles(t, e)];
    }
  }
  std::vector<char> boundary(triangles.size(), 0);
  for (size_t v = 0; v < triangles.size(); ++v)
  {
    boundary[v] =
      triangles[v] > 0 && adjacency.Offsets[v + 1] - adjacency.Offsets[v] != triangles[v];
  }
  return boundary;
}

PointMatrix AreaWeightedVertexNormals(const TriangleMesh& mesh)
{
  PointMatrix normals = PointMatrix::Zero(mesh.NumberOfPoints(), 3);
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const Eigen::Vector3d a = mesh.Points.row(mesh.Triangles(t, 0)).transpose();
    const Eigen::Vector3d b = mesh.Points.row(mesh.Triangles(t, 1)).transpose();
    const Eigen::Vector3d c = mesh.Points.row(mesh.Triangles(t, 2)).transpose();
    const Eigen::RowVector3d areaNormal = (b - a).cross(c - a).transpose();
    for (int e = 0; e < 3; ++e)
    {
      normals.row(mesh.Triangles(t, e)) += areaNormal;
    }
  }
  for (Eigen::Index v = 0; v < normals.rows(); ++v)
  {
    const double length = normals.row(v).norm();
    if (length > 0.0)
    {
      normals.row(v) /= length;
    }
  }
  return normals;
}

Eigen::VectorXd VertexAreas(const TriangleMesh& mesh)
{
  Eigen::VectorXd areas = Eigen::VectorXd::Zero(mesh.NumberOfPoints());
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const double third = TriangleArea(mesh, t) / 3.0;
    for (int e = 0; e < 3; ++e)
    {
      areas[mesh.Triangles(t, e)] += third;
    }
  }
  return areas;
}

RadiusNeighbourhood::RadiusNeighbourhood(const TriangleMesh& mesh, const VertexAdjacency& adjacency,
  const PointMatrix& normals, double radius, double minimumNormalCosine)
  : Mesh(mesh)
  , Adjacency(adjacency)
  , Normals(normals)
  , Radius2(radius * radius * (1.0 - 1e-10))
  , MinimumNormalCosine(minimumNormalCosine)
  , Stamp(static_cast<size_t>(mesh.NumberOfPoints()), -1)
{
}

void RadiusNeighbourhood::Collect(int vertex, std::vector<int>& members)
{
  if (this->Visit == std::numeric_limits<int>::max())
  {
    std::fill(this->Stamp.begin(), this->Stamp.end(), -1);
    this->Visit = 0;
  }
  const int visit = ++this->Visit;
  members.clear();
  members.push_back(vertex);
  this->Stamp[vertex] = visit;
  const Eigen::RowVector3d centre = this->Mesh.Points.row(vertex);
  const Eigen::RowVector3d normal = this->Normals.row(vertex);
  // Breadth-first over edges, expanding only through accepted vertices; members doubles as
  // the queue. A vertex rejected once is rejected from every path (the test is path-free).
  for (size_t head = 0; head < members.size(); ++head)
  {
    const int a = members[head];
    for (int k = this->Adjacency.Offsets[a]; k < this->Adjacency.Offsets[a + 1]; ++k)
    {
      const int b = this->Adjacency.Neighbours[k];
      if (this->Stamp[b] == visit)
      {
        continue;
      }
      this->Stamp[b] = visit;
      if ((this->Mesh.Points.row(b) - centre).squaredNorm() < this->Radius2 &&
        this->Normals.row(b).dot(normal) > this->MinimumNormalCosine)
      {
        members.push_back(b);
      }
    }
  }
}

double KoenderinkShapeIndex(double k1, double k2)
{
  return (2.0 / Pi) * std::atan2(k1 + k2, k1 - k2);
}

double KoenderinkCurvedness(double k1, double k2)
{
  return std::sqrt(0.5 * (k1 * k1 + k2 * k2));
}

namespace
{

/// The fits on the mesh itself (inputs already validated).
SurfaceCurvatureResult CurvatureOnMesh(
  const TriangleMesh& mesh, const SurfaceCurvatureOptions& options)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  const double radius = options.Radius;
  const VertexAdjacency adjacency = BuildVertexAdjacency(mesh);
  const PointMatrix ringNormals = AreaWeightedVertexNormals(mesh);
  const Eigen::VectorXd areas = VertexAreas(mesh);
  const std::vector<char> onBoundary = BoundaryVertices(mesh, adjacency);
  SurfaceCurvatureResult result = EmptyResult(n, ringNormals);
  // Contiguous chunks of vertices, one per thread, each with its own neighbourhood stamps and
  // buffers; a vertex's fit reads only shared inputs and writes only its own rows, so the
  // arrays do not depend on the number of threads. Chunks below a few thousand vertices are not
  // worth a thread.
  const int threads = static_cast<int>(
    std::max<Eigen::Index>(1, std::min<Eigen::Index>(ThreadCount(options.Threads), n / 4096)));
  std::atomic<Eigen::Index> reducedFits(0), failedFits(0);
  std::atomic<bool> aborted(false);
  const Eigen::Index firstChunkEnd = n / threads; // chunk 0: the calling thread, which reports
  // About 64 reports over the points (at most 4096 points apart).
  const Eigen::Index reportEvery =
    std::max<Eigen::Index>(1, std::min<Eigen::Index>(4096, firstChunkEnd / 64));
  auto body = [&](int lo, int hi)
  {
    Eigen::Index reduced = 0, failed = 0;
    const bool reports = lo == 0;
    RadiusNeighbourhood neighbourhood(
      mesh, adjacency, ringNormals, radius, options.MinimumNormalCosine);
    std::vector<int> members;
    FitPoints points;
    for (Eigen::Index v = lo; v < hi; ++v)
    {
      if (((v - lo) % reportEvery) == 0)
      {
        if (reports && options.Progress &&
          !options.Progress(static_cast<double>(v) / static_cast<double>(firstChunkEnd)))
        {
          aborted = true;
        }
        if (aborted)
        {
          break;
        }
      }
      neighbourhood.Collect(static_cast<int>(v), members);
      result.NeighbourCount[v] = static_cast<int>(members.size());
      GatherFitPoints(mesh, areas, members, mesh.Points.row(v).transpose(), radius, points);
      Eigen::Vector3d normal = ringNormals.row(v).transpose();
      if (normal.squaredNorm() == 0.0)
      {
        ++failed;
        continue;
      }

      Eigen::Vector3d t1, t2;
      Eigen::Matrix<double, 6, 1> jet;
      const int wantedDegree =
        onBoundary[v] ? std::min(options.FitDegree, options.BoundaryFitDegree) : options.FitDegree;
      const int usedDegree =
        FitJet(points, wantedDegree, options.RefineNormal, normal, t1, t2, jet);
      if (usedDegree == 0)
      {
        ++failed;
        continue;
      }
      if (usedDegree < wantedDegree)
      {
        ++reduced;
      }
      result.FitStatus[v] =
        usedDegree == wantedDegree ? CurvatureFitStatus::Full : CurvatureFitStatus::ReducedDegree;
      StoreCurvatures(jet, t1, t2, normal, radius, v, result);
    }
    reducedFits += reduced;
    failedFits += failed;
  };
  ParallelFor(0, static_cast<int>(n), threads, body);
  result.NumberOfReducedFits = reducedFits;
  result.NumberOfFailedFits = failedFits;
  if (aborted)
  {
    result.Aborted = true;
    return result;
  }
  if (options.Progress)
  {
    options.Progress(1.0);
  }
  return result;
} // CurvatureOnMesh

/// The unit tangent (to normal) nearest the weighted sum of the directions, each turned to the
/// side of the first's (a principal direction has no sign); fallback when that sum vanishes.
Eigen::Vector3d BlendDirections(const Eigen::Vector3d* directions, const double* weights, int count,
  const Eigen::Vector3d& normal, const Eigen::Vector3d& fallback)
{
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < count; ++k)
  {
    sum += weights[k] * (directions[k].dot(directions[0]) < 0.0 ? -1.0 : 1.0) * directions[k];
  }
  sum -= sum.dot(normal) * normal;
  const double length = sum.norm();
  return length > 1e-12 ? Eigen::Vector3d(sum / length) : fallback;
}

/// The fits on a coarse copy of the mesh, carried to every point (the file comment of the
/// header).
SurfaceCurvatureResult CurvatureOnCoarseCopy(
  const TriangleMesh& mesh, const SurfaceCurvatureOptions& options)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  const std::vector<char> referenced = PointsUsedByTriangles(mesh);
  const double referencedPoints =
    static_cast<double>(std::count(referenced.begin(), referenced.end(), 1));
  const double ratio = MeanEdgeLength(mesh) / options.CoarseCopyEdgeLength;
  const MeshCoarsening copy = CoarsenTriangleMesh(
    mesh, std::max<Eigen::Index>(3, static_cast<Eigen::Index>(referencedPoints * ratio * ratio)));
  SurfaceCurvatureOptions coarseOptions = options;
  coarseOptions.CoarseCopyEdgeLength = 0.0;
  const SurfaceCurvatureResult coarse = CurvatureOnMesh(copy.Coarse, coarseOptions);
  SurfaceCurvatureResult result = EmptyResult(n, AreaWeightedVertexNormals(mesh));
  result.CoarseCopyPoints = copy.Coarse.NumberOfPoints();
  if (coarse.Aborted)
  {
    result.Aborted = true;
    return result;
  }
  auto failed = [&coarse](int c) { return coarse.FitStatus[c] == CurvatureFitStatus::Failed; };
  for (Eigen::Index i = 0; i < n; ++i)
  {
    // The coarse points that carry point i and their weights: itself, or its host's corners
    // whose fits succeeded.
    int corners[3];
    double weights[3];
    int count = 0;
    if (copy.FineToCoarse[i] >= 0)
    {
      corners[0] = copy.FineToCoarse[i];
      weights[0] = 1.0;
      count = failed(corners[0]) ? 0 : 1;
    }
    else if (copy.HostTriangle[i] >= 0)
    {
      double total = 0.0;
      for (int e = 0; e < 3; ++e)
      {
        const int c = copy.Coarse.Triangles(copy.HostTriangle[i], e);
        const double w = std::max(0.0, copy.Weights[i][e]);
        if (!failed(c) && w > 0.0)
        {
          corners[count] = c;
          weights[count++] = w;
          total += w;
        }
      }
      for (int k = 0; k < count; ++k)
      {
        weights[k] /= total;
      }
      // The heaviest first: its status and neighbour count are the point's, and the other
      // directions are turned to its side.
      for (int k = 1; k < count; ++k)
      {
        if (weights[k] > weights[0])
        {
          std::swap(weights[k], weights[0]);
          std::swap(corners[k], corners[0]);
        }
      }
    }
    if (count == 0)
    {
      continue; // Failed, as EmptyResult says
    }
    const int first = corners[0];
    result.FitStatus[i] = coarse.FitStatus[first];
    result.NeighbourCount[i] = coarse.NeighbourCount[first];
    if (count == 1)
    {
      result.MaxPrincipalCurvature[i] = coarse.MaxPrincipalCurvature[first];
      result.MinPrincipalCurvature[i] = coarse.MinPrincipalCurvature[first];
      result.MeanCurvature[i] = coarse.MeanCurvature[first];
      result.GaussianCurvature[i] = coarse.GaussianCurvature[first];
      result.Curvedness[i] = coarse.Curvedness[first];
      result.ShapeIndex[i] = coarse.ShapeIndex[first];
      result.MaxPrincipalDirection.row(i) = coarse.MaxPrincipalDirection.row(first);
      result.MinPrincipalDirection.row(i) = coarse.MinPrincipalDirection.row(first);
      result.Normals.row(i) = coarse.Normals.row(first);
      continue;
    }
    double k1 = 0.0, k2 = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    Eigen::Vector3d maxDirections[3], minDirections[3];
    for (int k = 0; k < count; ++k)
    {
      k1 += weights[k] * coarse.MaxPrincipalCurvature[corners[k]];
      k2 += weights[k] * coarse.MinPrincipalCurvature[corners[k]];
      normal += weights[k] * coarse.Normals.row(corners[k]).transpose();
      maxDirections[k] = coarse.MaxPrincipalDirection.row(corners[k]).transpose();
      minDirections[k] = coarse.MinPrincipalDirection.row(corners[k]).transpose();
    }
    normal = normal.norm() > 1e-12 ? Eigen::Vector3d(normal.normalized())
                                   : Eigen::Vector3d(coarse.Normals.row(first).transpose());
    StorePrincipalCurvatures(k1, k2, options.Radius, i, result);
    const Eigen::Vector3d maxDirection =
      BlendDirections(maxDirections, weights, count, normal, maxDirections[0]);
    Eigen::Vector3d minDirection = normal.cross(maxDirection);
    if (minDirection.dot(minDirections[0]) < 0.0)
    {
      minDirection = -minDirection;
    }
    result.MaxPrincipalDirection.row(i) = maxDirection.transpose();
    result.MinPrincipalDirection.row(i) = minDirection.normalized().transpose();
    result.Normals.row(i) = normal.transpose();
  }
  for (Eigen::Index i = 0; i < n; ++i)
  {
    result.NumberOfReducedFits += result.FitStatus[i] == CurvatureFitStatus::ReducedDegree ? 1 : 0;
    result.NumberOfFailedFits += result.FitStatus[i] == CurvatureFitStatus::Failed ? 1 : 0;
  }
  return result;
} // CurvatureOnCoarseCopy

} // namespace

bool UsesCoarseCopy(const TriangleMesh& mesh, const SurfaceCurvatureOptions& options)
{
  return options.CoarseCopyEdgeLength > 0.0 &&
    MeanEdgeLength(mesh) < 0.5 * options.CoarseCopyEdgeLength;
}

SurfaceCurvatureResult ComputeSurfaceCurvature(
  const TriangleMesh& mesh, const SurfaceCurvatureOptions& options)
{
  ValidateCurvatureInput(mesh, options);
  return UsesCoarseCopy(mesh, options) ? CurvatureOnCoarseCopy(mesh, options)
                                       : CurvatureOnMesh(mesh, options);
} // ComputeSurfaceCurvature

} // namespace foldremoval
