/**
 * @file FoldRemovalPolyDataMesh.h
 * @brief Copies a vtkPolyData's points and triangles into the Core's TriangleMesh and back,
 *        and writes the Core's centerlines as polylines (private to the FoldRemoval::Filters
 *        module).
 *
 * The one conversion the surface filters share. CopyTriangles reports what it could not copy
 * (strips, polygons that are not triangles, non-finite coordinates) and leaves the wording of
 * the error, which names the filter and the fix, to each filter; ToTriangleMesh adds the
 * checks that the filters taking triangles only share, worded from the filter's names.
 *
 * @sa FoldRemovalAlgorithm.h
 */
#ifndef FoldRemovalPolyDataMesh_h
#define FoldRemovalPolyDataMesh_h

#include "RotationMinimizingFrame.h"
#include "TriangleMesh.h"

#include "vtkSmartPointer.h"
#include "vtkType.h"

#include <string>
#include <vector>

class vtkDataSetAttributes;
class vtkDoubleArray;
class vtkPolyData;

namespace foldremoval
{

struct PolyDataCopyReport
{
  vtkIdType Strips = 0;            ///< triangle strips (not copied)
  vtkIdType NonTriangles = 0;      ///< polygons with other than 3 points (not copied)
  vtkIdType FirstNonTriangle = -1; ///< id among the polygons of the first one
  vtkIdType FirstNonTriangleSize = 0;
  vtkIdType FirstNonFinitePoint = -1; ///< first point with a NaN or infinite coordinate
};

/// Copies every point and every triangle of surface's polygons into mesh (vertex and line
/// cells are ignored) and says what it skipped.
PolyDataCopyReport CopyTriangles(vtkPolyData* surface, TriangleMesh& mesh);

/// How a filter names itself and its surface input in the problems ToTriangleMesh reports.
struct SurfaceWording
{
  std::string Filter;       ///< e.g. "Fold Metrics"
  std::string Subject;      ///< the input in "<Subject> has 2 triangle strips", e.g. "The input"
  std::string EmptySubject; ///< the input in "<EmptySubject> is empty", e.g. "The input surface"
  std::string Examples;     ///< what to connect instead of an empty surface
};

/**
 * CopyTriangles for a filter that simulates or fits triangles only: false, with the problem
 * and its fix in `problem`, when the surface has triangle strips, is empty (no points or no
 * polygons) or has more points than an int indexes (checked in that order, before copying);
 * otherwise true with the copy's report, whose polygons that are not triangles and non-finite
 * points the filter words itself.
 */
bool ToTriangleMesh(vtkPolyData* surface, const SurfaceWording& wording, TriangleMesh& mesh,
  PolyDataCopyReport& copied, std::string& problem);

/// Sets output's points (double precision) and polygons to mesh's points and triangles; its
/// other cells and its attribute arrays are left as they are.
void SetTriangles(const TriangleMesh& mesh, vtkPolyData* output);

/**
 * Sets output's points (double precision) to `points` and its lines to one polyline through
 * them in order, and adds the point arrays ArcLength, Radius (mm) and the frame's Tangent,
 * Normal and Binormal (double): a centerline as the Core's algorithms give it.
 */
void SetCenterline(const std::vector<Eigen::Vector3d>& points, const std::vector<Frame>& frames,
  const std::vector<double>& arcLength, const std::vector<double>& radius, vtkPolyData* output);

/// The three-component array `name` of `attributes` copied into `values` (one row per
/// tuple); false, leaving `values` as it was, when there is no such array or it has another
/// number of components (each filter words that problem itself).
bool ReadVectorArray(vtkDataSetAttributes* attributes, const char* name, PointMatrix& values);

/// A one-component double array named `name` holding `values`.
vtkSmartPointer<vtkDoubleArray> NewDoubleArray(const char* name, const Eigen::VectorXd& values);

/// The int cell array SegmentId, all `segment`, and the point array of that name too unless
/// the points already carry one (a sheet's points keep their surface's segment).
void AddSegmentId(int segment, vtkPolyData* data);

} // namespace foldremoval

#endif
