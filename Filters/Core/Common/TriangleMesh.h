/**
 * @file TriangleMesh.h
 * @brief The VTK-free triangle mesh shared by every Core algorithm, and its validation.
 *
 * Row-major n x 3 arrays, the memory layout of vtkPoints (double) and of a triangle-only
 * vtkCellArray's connectivity, so a filter can copy in and out with one memcpy-like loop.
 */
#ifndef FoldRemoval_TriangleMesh_h
#define FoldRemoval_TriangleMesh_h

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace foldremoval
{

using PointMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using TriangleMatrix = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct TriangleMesh
{
  PointMatrix Points;       ///< one row per vertex (x, y, z), in mm
  TriangleMatrix Triangles; ///< one row per triangle, vertex indices, counter-clockwise

  Eigen::Index NumberOfPoints() const { return this->Points.rows(); }
  Eigen::Index NumberOfTriangles() const { return this->Triangles.rows(); }
};

/// What is wrong with a mesh, in words a user can act on; empty when nothing is.
struct MeshCheck
{
  bool Ok = true;
  std::string Problem;
};

/// Largest coordinate magnitude accepted, mm: the algorithms square and multiply lengths
/// (areas, normals, fits), which overflow to infinity beyond about 1e154, and no surface in mm
/// comes near this (1e15 mm is a million million metres).
constexpr double MaximumCoordinateMagnitude = 1e15;

/// Checks what every algorithm needs: at least one triangle, finite coordinates of magnitude at
/// most MaximumCoordinateMagnitude, indices in range, no triangle repeating a vertex, and (when
/// minArea > 0) no triangle with an area below minArea. Optionally checks that no edge is
/// shared by more than two triangles.
MeshCheck ValidateTriangleMesh(
  const TriangleMesh& mesh, double minArea = 0.0, bool requireManifold = false);

/// Area of triangle t.
double TriangleArea(const TriangleMesh& mesh, Eigen::Index t);

/// (b - a) x (c - a) of triangle t = (a, b, c): its normal, by the winding, times twice its area.
Eigen::Vector3d TriangleNormalTimesTwiceArea(const TriangleMesh& mesh, Eigen::Index t);

/// Mean length of the triangles' edges (each triangle's three edges; 0 without triangles), mm.
double MeanEdgeLength(const TriangleMesh& mesh);

/// Per point, whether a triangle uses it (1) or not (0).
std::vector<char> PointsUsedByTriangles(const TriangleMesh& mesh);

/// Per cell (offsets and connectivity as in a vtkCellArray, point ids below numberOfPoints),
/// whether it is a candidate (candidate[c]) of the piece of candidates, connected through
/// shared points, with the most cells; of pieces of equal size the one whose smallest point id
/// is smallest. Cells without points are never kept.
std::vector<char> LargestConnectedPiece(std::int64_t numberOfPoints,
  const std::vector<std::int64_t>& offsets, const std::vector<std::int64_t>& connectivity,
  const std::vector<char>& candidate);

} // namespace foldremoval

#endif
