/**
 * @file FoldRemovalPolyDataMesh.h
 * @brief Copies a vtkPolyData's points and triangles into the Core's TriangleMesh and back
 *        (private to the FoldRemoval::Filters module).
 *
 * The one conversion the surface filters share. It reports what it could not copy (strips,
 * polygons that are not triangles, non-finite coordinates) and leaves the wording of the
 * error, which names the filter and the fix, to each filter.
 */
#ifndef FoldRemovalPolyDataMesh_h
#define FoldRemovalPolyDataMesh_h

#include "TriangleMesh.h"

#include "vtkType.h"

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

/// Sets output's points (double precision) and polygons to mesh's points and triangles; its
/// other cells and its attribute arrays are left as they are.
void SetTriangles(const TriangleMesh& mesh, vtkPolyData* output);

} // namespace foldremoval

#endif
