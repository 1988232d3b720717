/**
 * @file FlattenMesh.h
 * @brief Mesh connectivity the flattening needs: vertex neighbours, edge keys and boundary
 * loops.
 *
 * Internal to the Flatten stage (Documentation/Design/Flatten.md).
 *
 * @sa Flatten.h
 */
#ifndef FoldRemoval_FlattenMesh_h
#define FoldRemoval_FlattenMesh_h

#include "TriangleMesh.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace foldremoval
{
namespace flatten
{

/// Vertex neighbours over triangle edges (compressed rows).
struct Adjacency
{
  std::vector<int> Offsets;
  std::vector<int> Neighbours;
};

Adjacency BuildAdjacency(const TriangleMesh& mesh);

/// A key for the undirected edge (a, b).
inline std::int64_t EdgeKey(int a, int b)
{
  const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
  return (hi << 32) | lo;
}

/// Boundary loops of the mesh (edges used by one triangle, in the triangles' direction).
std::vector<std::vector<int>> BoundaryLoops(const TriangleMesh& mesh);

} // namespace flatten
} // namespace foldremoval

#endif
