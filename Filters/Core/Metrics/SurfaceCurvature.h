/**
 * @file SurfaceCurvature.h
 * @brief Per-vertex curvature of a triangle mesh from a local polynomial height-function fit
 * over a neighbourhood of given radius (mm), VTK-free.
 *
 * One-ring formulas (vtkCurvatures) see only the nearest triangles and are too noisy on
 * marching-cubes surfaces; this fits over every vertex within a radius instead:
 * - Neighbourhood: the vertices strictly within Euclidean distance Radius of the vertex that are
 *   connected to it through such vertices over mesh edges and whose one-ring normal agrees
 *   with its own (cosine above MinimumNormalCosine). Walking the mesh instead of a spatial
 *   search keeps the two sides of a thin fold apart.
 * - Frame: origin at the vertex, normal first the area-weighted one-ring normal (so oriented
 *   like the triangles: counter-clockwise triangles give right-hand normals), then the normal
 *   of the first fit (one refinement), tangents any orthonormal pair.
 * - Fit: weighted least squares of the height w(u, v) over the tangent plane by a complete
 *   polynomial of degree 2, 3 (default: absorbs the cubic terms that bias a quadric next to
 *   feature edges) or 4 (also absorbs the quartic term of spheres and sines, but overshoots
 *   next to creases), constant term included (approximation, not interpolation, so noise at
 *   the vertex is smoothed). Mesh-boundary vertices use BoundaryFitDegree. Weights: vertex area
 *   times (1 - (d / Radius)^2)^2, smooth and zero at the radius, so results vary continuously
 *   with the mesh. A cubic or quartic is fitted only when the neighbourhood's effective number
 *   of points, (sum w)^2 / sum w^2, exceeds its unknowns by the degree (13 for a cubic, 19 for
 *   a quartic), a quadric when 7 points have a positive weight; otherwise the next lower
 *   degree (ReducedDegree). So a Radius of two or three mesh spacings gives quadrics rather
 *   than cubics that fit the noise.
 * - Curvatures: eigenvalues of the shape operator of the fitted graph at the origin
 *   (first and second fundamental forms, exact for a tilted graph).
 *
 * Sign convention: curvature is positive where the surface bulges towards its normal
 * (convex seen from the side the normal points to). A sphere or a polyp cap with outward
 * normals has MaxPrincipal = MinPrincipal = +1/r; a fold crest bulging into the lumen, with
 * normals pointing into the lumen, has MaxPrincipal > 0. Flipping the triangles negates every
 * curvature and the shape index.
 *
 * Koenderink's shape index S = (2 / pi) atan2(k1 + k2, k1 - k2) (k1 >= k2) lies in [-1, 1]:
 * +1 cap (dome-shaped peak), +0.5 ridge, 0 saddle, -0.5 rut (valley), -1 cup; 0 on a plane
 * (reported where Curvedness * Radius < 1e-8, so rounding noise on flat parts gives no index).
 * Curvedness C = sqrt((k1^2 + k2^2) / 2) (1/mm) says how strongly curved, whatever the shape.
 *
 * Cost O(n * neighbourhood size): about Radius^2 / spacing^2 points per vertex, on
 * SurfaceCurvatureOptions::Threads threads.
 *
 * Opt-in coarse copy (SurfaceCurvatureOptions::CoarseCopyEdgeLength): on a mesh much finer than
 * the radius needs (mean edge below half that length), the fits are made only at the points of a
 * coarser copy of the mesh whose points are a subset of the mesh's (MeshCoarsening.h: half-edge
 * collapses, edges about that long, curved parts kept denser), over the copy's neighbourhoods,
 * and carried to the other points by the barycentric weights of their closest place on the
 * copy: principal curvatures, normals and directions interpolated (the measures derived from
 * k1 and k2 again), fit status and neighbour count of the copy's point with the largest weight.
 * The points the copy keeps get its values unchanged. Cost about the coarsening's (serial,
 * O(n log n)) plus n_coarse * Radius^2 / edge^2 fits (figures in Documentation/Performance.md,
 * "Surface curvature"). Off by default; on a mesh coarser than the threshold the arrays are those
 * of the plain computation, bit for bit.
 *
 * @sa Documentation/Design/Metrics.md (the fit's biases and accuracy, the degree rules and
 * their reasons).
 */
#ifndef FoldRemoval_SurfaceCurvature_h
#define FoldRemoval_SurfaceCurvature_h

#include "TriangleMesh.h"

#include <functional>
#include <vector>

namespace foldremoval
{

/// Vertex-to-vertex adjacency over mesh edges, compressed: the neighbours of v are
/// Neighbours[Offsets[v] .. Offsets[v + 1]).
struct VertexAdjacency
{
  std::vector<int> Offsets;
  std::vector<int> Neighbours;
};

/// Adjacency of every vertex over the triangles' edges (each neighbour listed once).
VertexAdjacency BuildVertexAdjacency(const TriangleMesh& mesh);

/// 1 for vertices on the mesh boundary (or at a non-manifold pinch): those whose number of
/// neighbours differs from their number of triangles; 0 elsewhere.
std::vector<char> BoundaryVertices(const TriangleMesh& mesh, const VertexAdjacency& adjacency);

/// Unit area-weighted vertex normals (sum of the incident triangles' cross products), oriented
/// by the triangles' orientation. Rows of vertices in no triangle are zero.
PointMatrix AreaWeightedVertexNormals(const TriangleMesh& mesh);

/// One third of the area of the triangles around each vertex (mm^2).
Eigen::VectorXd VertexAreas(const TriangleMesh& mesh);

/**
 * The fit neighbourhood described in the file comment, reusable by callers that need the
 * same point sets as the curvature (e.g. to know which fits saw only one feature's points).
 * Holds references to its arguments: keep them alive. Not thread-safe (scratch stamps).
 */
class RadiusNeighbourhood
{
public:
  RadiusNeighbourhood(const TriangleMesh& mesh, const VertexAdjacency& adjacency,
    const PointMatrix& normals, double radius, double minimumNormalCosine);

  /// Fills members with the vertex itself (first) and its neighbourhood.
  void Collect(int vertex, std::vector<int>& members);

private:
  const TriangleMesh& Mesh;
  const VertexAdjacency& Adjacency;
  const PointMatrix& Normals;
  double Radius2;
  double MinimumNormalCosine;
  std::vector<int> Stamp;
  int Visit = 0;
};

struct SurfaceCurvatureOptions
{
  double Radius = 1.5; ///< neighbourhood radius, mm (a few mesh spacings)
  int FitDegree = 3;   ///< degree of the height polynomial, 2..4
  /// Degree at mesh-boundary vertices, at most FitDegree: there the fit extrapolates from a
  /// one-sided neighbourhood, and a cubic overshoots next to a crease.
  int BoundaryFitDegree = 2;
  double MinimumNormalCosine =
    0.0;                    ///< neighbours whose normal turns more than 90 degrees are dropped
  bool RefineNormal = true; ///< refit once in the frame of the first fit's normal
  /// Threads for the loop over vertices (0 = the machine's hardware threads; meshes below
  /// 8192 points use one). The arrays are bit for bit those of one thread.
  int Threads = 0;
  /// Opt-in speed-up, mm (0: off): when positive and the mesh's mean edge length is below half
  /// of it, the fits are made on a coarser copy of the mesh with edges about this long and
  /// carried back to every point (see the file comment). A few edges per Radius are enough for
  /// the fit; Radius / 8 keeps about 200 points in each neighbourhood.
  double CoarseCopyEdgeLength = 0.0;
  /// Optional: called on the calling thread with the fraction done every few thousand
  /// vertices; return false to abort (the result then has Aborted = true and partial arrays).
  std::function<bool(double)> Progress;
};

/// How the fit at a vertex went.
enum class CurvatureFitStatus : unsigned char
{
  Full = 0,          ///< requested degree (BoundaryFitDegree on the mesh boundary)
  ReducedDegree = 1, ///< too few (or degenerate) neighbours for it: a lower degree was used
  Failed = 2         ///< not even a quadric could be fitted: curvatures 0, directions 0
};

struct SurfaceCurvatureResult
{
  Eigen::VectorXd MeanCurvature;         ///< (k1 + k2) / 2, 1/mm
  Eigen::VectorXd GaussianCurvature;     ///< k1 k2, 1/mm^2
  Eigen::VectorXd MaxPrincipalCurvature; ///< k1, 1/mm
  Eigen::VectorXd MinPrincipalCurvature; ///< k2 <= k1, 1/mm
  Eigen::VectorXd ShapeIndex;            ///< Koenderink, [-1, 1]; 0 where flat
  Eigen::VectorXd Curvedness;            ///< 1/mm
  PointMatrix MaxPrincipalDirection;     ///< unit tangent of k1
  PointMatrix MinPrincipalDirection;     ///< unit tangent of k2
  PointMatrix Normals;                   ///< unit normal of the fitted surface
  std::vector<CurvatureFitStatus> FitStatus;
  Eigen::VectorXi NeighbourCount; ///< points in each vertex's fit, itself included
  Eigen::Index NumberOfReducedFits = 0;
  Eigen::Index NumberOfFailedFits = 0;
  /// Points of the coarse copy the fits were made on (CoarseCopyEdgeLength), 0 when they were
  /// made on the mesh itself. NeighbourCount then counts the copy's points.
  Eigen::Index CoarseCopyPoints = 0;
  bool Aborted = false;
};

/// Koenderink's shape index of principal curvatures k1 >= k2 (0 for a plane).
double KoenderinkShapeIndex(double k1, double k2);

/// Curvedness sqrt((k1^2 + k2^2) / 2).
double KoenderinkCurvedness(double k1, double k2);

/// Whether ComputeSurfaceCurvature makes its fits on a coarse copy of this mesh with these
/// options (CoarseCopyEdgeLength positive and above twice the mean edge length).
bool UsesCoarseCopy(const TriangleMesh& mesh, const SurfaceCurvatureOptions& options);

/// Curvature of every vertex. Throws std::invalid_argument (message naming the problem and
/// its fix) on an empty or invalid mesh, a non-positive radius, a degree outside 2..4 or a
/// negative or non-finite CoarseCopyEdgeLength.
/// Vertices with too few neighbours are reported in FitStatus / NumberOf*Fits, not thrown.
SurfaceCurvatureResult ComputeSurfaceCurvature(
  const TriangleMesh& mesh, const SurfaceCurvatureOptions& options);

} // namespace foldremoval

#endif
