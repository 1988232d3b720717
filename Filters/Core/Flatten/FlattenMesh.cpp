#include "FlattenMesh.h"

#include <unordered_map>

namespace foldremoval
{
namespace flatten
{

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

} // namespace flatten
} // namespace foldremoval
