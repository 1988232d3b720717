/**
 * @file CenterlineGraph.h
 * @brief The lumen component as a graph of voxels: its distance transform, minimal paths
 * through it and the candidates for the centerline's end points.
 *
 * Internal to the Centerline stage (steps 3 to 5 of Documentation/Design/Centerline.md).
 *
 * @sa Centerline.h
 */
#ifndef FoldRemoval_CenterlineGraph_h
#define FoldRemoval_CenterlineGraph_h

#include "Centerline.h"
#include "ProgressReporter.h"
#include "VoxelComponents.h"

#include <array>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace foldremoval
{
namespace centerline
{

constexpr float kInfinity = std::numeric_limits<float>::infinity();

/// The voxels of one air component, cropped to its bounding box (plus a voxel), as the nodes
/// of a 26-connected graph with their distance to the wall.
struct LumenGraph
{
  std::array<int, 3> CropLow{ { 0, 0, 0 } }; ///< volume index of crop voxel (0, 0, 0)
  std::array<int, 3> CropDims{ { 0, 0, 0 } };
  std::vector<std::int32_t> Map; ///< crop voxel -> node, -1 outside the component
  std::vector<std::int32_t> Lin; ///< node -> crop linear index
  std::vector<float> D;          ///< node -> distance to the wall, mm
  float DMax = 0.0f;
  int Offsets[26];
  int Step[26][3];
  float Length[26];

  std::int64_t Nodes() const { return static_cast<std::int64_t>(this->D.size()); }
  std::array<int, 3> CropIndex(std::int32_t node) const
  {
    const std::int64_t lin = this->Lin[node];
    const std::int64_t slab = static_cast<std::int64_t>(this->CropDims[0]) * this->CropDims[1];
    const int z = static_cast<int>(lin / slab);
    const std::int64_t rest = lin - z * slab;
    const int y = static_cast<int>(rest / this->CropDims[0]);
    const int x = static_cast<int>(rest - static_cast<std::int64_t>(y) * this->CropDims[0]);
    return { { x, y, z } };
  }
  std::array<int, 3> VolumeIndex(std::int32_t node) const
  {
    const auto c = this->CropIndex(node);
    return { { c[0] + this->CropLow[0], c[1] + this->CropLow[1], c[2] + this->CropLow[2] } };
  }
  /// Node at a volume index, -1 when outside the crop or not in the component.
  std::int32_t NodeAt(int x, int y, int z) const
  {
    x -= this->CropLow[0];
    y -= this->CropLow[1];
    z -= this->CropLow[2];
    if (x < 0 || y < 0 || z < 0 || x >= this->CropDims[0] || y >= this->CropDims[1] ||
      z >= this->CropDims[2])
    {
      return -1;
    }
    return this->Map[x +
      static_cast<std::int64_t>(this->CropDims[0]) *
        (y + static_cast<std::int64_t>(this->CropDims[1]) * z)];
  }
  /// Calls visit(neighbour, stepIndex) for every 26-neighbour in the component.
  template <typename Visit>
  void ForEachNeighbour(std::int32_t node, const Visit& visit) const
  {
    const std::int64_t lin = this->Lin[node];
    const auto c = this->CropIndex(node);
    const bool interior = c[0] > 0 && c[1] > 0 && c[2] > 0 && c[0] < this->CropDims[0] - 1 &&
      c[1] < this->CropDims[1] - 1 && c[2] < this->CropDims[2] - 1;
    for (int k = 0; k < 26; ++k)
    {
      if (!interior)
      {
        const int x = c[0] + this->Step[k][0], y = c[1] + this->Step[k][1],
                  z = c[2] + this->Step[k][2];
        if (x < 0 || y < 0 || z < 0 || x >= this->CropDims[0] || y >= this->CropDims[1] ||
          z >= this->CropDims[2])
        {
          continue;
        }
      }
      const std::int32_t m = this->Map[lin + this->Offsets[k]];
      if (m >= 0)
      {
        visit(m, k);
      }
    }
  }
};

/// Builds the distance transform of component `component` on its bounding box and the graph.
/// Reports progress from 0.25 to 0.5.
LumenGraph BuildLumenGraph(const VoxelComponents& air, int component, const VolumeGrid& grid,
  int threads, const ProgressReporter& progress);

/// Single-source Dijkstra with per-node costs (edge weight = length * (c_i + c_j) / 2).
/// Stops when target (>= 0) is settled. dist is +inf where not reached.
void ShortestPaths(const LumenGraph& g, std::int32_t source, std::int32_t target,
  const std::vector<float>& nodeCost, std::vector<float>& dist, std::vector<std::int32_t>& parent,
  const ProgressReporter& progress, double progressLo, double progressHi);

/// The nodes from source to target along the parents of a ShortestPaths sweep.
std::vector<std::int32_t> TracePath(
  const std::vector<std::int32_t>& parent, std::int32_t source, std::int32_t target);

/**
 * The end of a closed (capped) lumen seen from a sweep with geodesic distances geo: the
 * farthest voxel, moved back to the centre of the cap, i.e. the farthest voxel within a
 * window around it whose D is at least 90 % of the window's largest D. The window grows
 * until it reaches 2.5 local radii back from the far end.
 */
std::int32_t CapCentre(const LumenGraph& g, const std::vector<float>& geo, float minSpacing);

/// Patches of component voxels on the volume's faces (26-connected among themselves), as
/// (size, most interior voxel), largest first; specks far smaller than the largest dropped.
std::vector<std::pair<std::int64_t, std::int32_t>> FacePatches(
  const LumenGraph& g, const VolumeGrid& grid);

} // namespace centerline
} // namespace foldremoval

#endif
