#include "CenterlineGraph.h"

#include "ParallelFor.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

namespace foldremoval
{
namespace centerline
{
namespace
{

/// One Felzenszwalb-Huttenlocher pass: d[q] = min_p (h2 (q - p)^2 + f[p]); f = +inf is no
/// site. v and z are scratch of size n and n + 1.
void SquaredDistance1D(const float* f, float* d, int n, double h2, int* v, double* z)
{
  int k = -1;
  for (int q = 0; q < n; ++q)
  {
    if (!(f[q] < kInfinity))
    {
      continue;
    }
    const double fq = static_cast<double>(f[q]) + h2 * q * q;
    double s = -std::numeric_limits<double>::infinity();
    while (k >= 0)
    {
      const int p = v[k];
      s = (fq - (static_cast<double>(f[p]) + h2 * p * p)) / (2.0 * h2 * (q - p));
      if (s <= z[k])
      {
        --k;
      }
      else
      {
        break;
      }
    }
    if (k < 0)
    {
      k = 0;
      v[0] = q;
      z[0] = -std::numeric_limits<double>::infinity();
      z[1] = std::numeric_limits<double>::infinity();
    }
    else
    {
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
    }
  }
  if (k < 0)
  {
    std::fill(d, d + n, kInfinity);
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q)
  {
    while (z[k + 1] < q)
    {
      ++k;
    }
    const double dq = q - v[k];
    d[q] = static_cast<float>(h2 * dq * dq + f[v[k]]);
  }
}

/// Calls progress.Report(fraction) from a worker chunk. An abort is kept in failure, to be
/// rethrown on the calling thread once every chunk has joined.
void ReportFromChunk(const ProgressReporter& progress, double fraction, std::exception_ptr& failure)
{
  try
  {
    progress.Report(fraction);
  }
  catch (...)
  {
    failure = std::current_exception();
  }
} // ReportFromChunk

/// Pass along y over a buffer that already holds the x pass; lines (x, z) without a lumen
/// voxel are skipped (their values are either all 0 or never read). Progress from progressLo
/// to halfway to progressHi.
void DistancePassY(std::vector<float>& buffer, const std::array<int, 3>& dims, double hy2,
  const std::vector<std::uint8_t>& lineY, int threads, const ProgressReporter& progress,
  double progressLo, double progressHi)
{
  const int cx = dims[0], cy = dims[1], cz = dims[2];
  const std::int64_t slab = static_cast<std::int64_t>(cx) * cy;
  std::exception_ptr failure;
  ParallelFor(0, cz, threads,
    [&](int z0, int z1)
    {
      std::vector<float> f(cy), d(cy);
      std::vector<int> v(cy);
      std::vector<double> zz(cy + 1);
      for (int z = z0; z < z1; ++z)
      {
        float* base = buffer.data() + z * slab;
        for (int x = 0; x < cx; ++x)
        {
          if (!lineY[x + static_cast<std::int64_t>(cx) * z])
          {
            continue;
          }
          for (int y = 0; y < cy; ++y)
          {
            f[y] = base[x + static_cast<std::int64_t>(cx) * y];
          }
          SquaredDistance1D(f.data(), d.data(), cy, hy2, v.data(), zz.data());
          for (int y = 0; y < cy; ++y)
          {
            base[x + static_cast<std::int64_t>(cx) * y] = d[y];
          }
        }
        if (z0 == 0 && !failure && z % 8 == 0)
        {
          ReportFromChunk(progress,
            progressLo + 0.5 * (progressHi - progressLo) * (z - z0) / std::max(1, z1 - z0),
            failure);
        }
      }
    });
  if (failure)
  {
    std::rethrow_exception(failure);
  }
} // DistancePassY

/// Pass along z, lines (x, y) without a lumen voxel skipped. The stride is a whole slice:
/// blocks of consecutive x are gathered so that each cache line fetched serves several
/// lines. Progress from halfway to progressHi.
void DistancePassZ(std::vector<float>& buffer, const std::array<int, 3>& dims, double hz2,
  const std::vector<std::uint8_t>& lineZ, int threads, const ProgressReporter& progress,
  double progressLo, double progressHi)
{
  const int cx = dims[0], cy = dims[1], cz = dims[2];
  const std::int64_t slab = static_cast<std::int64_t>(cx) * cy;
  std::exception_ptr failure;
  constexpr int block = 16;
  ParallelFor(0, cy, threads,
    [&](int y0, int y1)
    {
      std::vector<float> gathered(static_cast<std::size_t>(block) * cz), d(cz);
      std::vector<int> v(cz);
      std::vector<double> zz(cz + 1);
      for (int y = y0; y < y1; ++y)
      {
        for (int xb = 0; xb < cx; xb += block)
        {
          const int xe = std::min(cx, xb + block);
          bool any = false;
          for (int x = xb; x < xe; ++x)
          {
            any = any || lineZ[x + static_cast<std::int64_t>(cx) * y];
          }
          if (!any)
          {
            continue;
          }
          for (int z = 0; z < cz; ++z)
          {
            const float* src = buffer.data() + z * slab + static_cast<std::int64_t>(cx) * y;
            for (int x = xb; x < xe; ++x)
            {
              gathered[static_cast<std::size_t>(x - xb) * cz + z] = src[x];
            }
          }
          for (int x = xb; x < xe; ++x)
          {
            if (!lineZ[x + static_cast<std::int64_t>(cx) * y])
            {
              continue;
            }
            float* line = gathered.data() + static_cast<std::size_t>(x - xb) * cz;
            SquaredDistance1D(line, d.data(), cz, hz2, v.data(), zz.data());
            std::copy(d.begin(), d.end(), line);
          }
          for (int z = 0; z < cz; ++z)
          {
            float* dst = buffer.data() + z * slab + static_cast<std::int64_t>(cx) * y;
            for (int x = xb; x < xe; ++x)
            {
              if (lineZ[x + static_cast<std::int64_t>(cx) * y])
              {
                dst[x] = gathered[static_cast<std::size_t>(x - xb) * cz + z];
              }
            }
          }
        }
        if (y0 == 0 && !failure && y % 8 == 0)
        {
          ReportFromChunk(progress,
            progressLo + (progressHi - progressLo) * (0.5 + 0.5 * (y - y0) / std::max(1, y1 - y0)),
            failure);
        }
      }
    });
  if (failure)
  {
    std::rethrow_exception(failure);
  }
} // DistancePassZ

/// The component's bounding box, volume indices, inclusive.
struct ComponentBox
{
  std::array<int, 3> Low, High;
};

/// The squared distances of the x pass on the crop, with flags for the lines along y and z
/// that hold a lumen voxel (the only ones the later passes need).
struct DistanceBuffer
{
  std::vector<float> Squared;
  std::vector<std::uint8_t> LineY, LineZ;
};

/// The crop: the component's box grown by a voxel, within the volume.
void SetCrop(LumenGraph& g, const ComponentBox& box, const std::array<int, 3>& n)
{
  for (int a = 0; a < 3; ++a)
  {
    g.CropLow[a] = std::max(0, box.Low[a] - 1);
    g.CropDims[a] = std::min(n[a] - 1, box.High[a] + 1) - g.CropLow[a] + 1;
  }
} // SetCrop

/// Pass along x straight from the runs: a run's voxels are as far from the wall as from the
/// nearer voxel just outside the run (none where the run meets the volume's face). Voxels
/// outside the component hold 0 (wall).
DistanceBuffer DistanceAlongRuns(const VoxelComponents& air, int component, const ComponentBox& box,
  const LumenGraph& g, double hx)
{
  const std::array<int, 3>& n = air.Dimensions();
  const int cx = g.CropDims[0], cy = g.CropDims[1], cz = g.CropDims[2];
  const std::int64_t cropSize = static_cast<std::int64_t>(cx) * cy * cz;
  DistanceBuffer out;
  out.Squared.assign(cropSize, 0.0f);
  out.LineY.assign(static_cast<std::size_t>(cx) * cz, 0);
  out.LineZ.assign(static_cast<std::size_t>(cx) * cy, 0);
  for (int z = box.Low[2]; z <= box.High[2]; ++z)
  {
    for (int y = box.Low[1]; y <= box.High[1]; ++y)
    {
      const int yc = y - g.CropLow[1], zc = z - g.CropLow[2];
      float* row = out.Squared.data() +
        static_cast<std::int64_t>(cx) * (yc + static_cast<std::int64_t>(cy) * zc);
      for (std::int64_t i = air.RowBegin(y, z); i < air.RowEnd(y, z); ++i)
      {
        if (air.ComponentOfRun(i) != component)
        {
          continue;
        }
        const VoxelRun& run = air.Run(i);
        const bool leftWall = run.Begin > 0, rightWall = run.End < n[0];
        for (int x = run.Begin; x < run.End; ++x)
        {
          const int steps = std::min(leftWall ? x - run.Begin + 1 : std::numeric_limits<int>::max(),
            rightWall ? run.End - x : std::numeric_limits<int>::max());
          const int xc = x - g.CropLow[0];
          row[xc] = steps == std::numeric_limits<int>::max()
            ? kInfinity
            : static_cast<float>(steps * hx * steps * hx);
          out.LineY[xc + static_cast<std::size_t>(cx) * zc] = 1;
          out.LineZ[xc + static_cast<std::size_t>(cx) * yc] = 1;
        }
      }
    }
  }
  return out;
} // DistanceAlongRuns

/// The component's voxels as nodes, compact in (z, y, x) order, with their distance to the
/// wall (D, mm) and the largest D; then the crop's map from voxel to node.
void CompactNodes(const VoxelComponents& air, int component, const ComponentBox& box,
  const std::array<double, 3>& spacing, const std::vector<float>& squared, LumenGraph& g)
{
  const int cx = g.CropDims[0], cy = g.CropDims[1], cz = g.CropDims[2];
  g.Lin.reserve(air.Size(component));
  g.D.reserve(air.Size(component));
  for (int z = box.Low[2]; z <= box.High[2]; ++z)
  {
    for (int y = box.Low[1]; y <= box.High[1]; ++y)
    {
      const std::int64_t rowLin = static_cast<std::int64_t>(cx) *
        ((y - g.CropLow[1]) + static_cast<std::int64_t>(cy) * (z - g.CropLow[2]));
      for (std::int64_t i = air.RowBegin(y, z); i < air.RowEnd(y, z); ++i)
      {
        if (air.ComponentOfRun(i) != component)
        {
          continue;
        }
        const VoxelRun& run = air.Run(i);
        for (int x = run.Begin; x < run.End; ++x)
        {
          const std::int64_t lin = rowLin + (x - g.CropLow[0]);
          g.Lin.push_back(static_cast<std::int32_t>(lin));
          const float d2 = squared[lin];
          // No wall at all (the whole crop is lumen): use the crop's size as the distance.
          const float d = d2 < kInfinity
            ? std::sqrt(d2)
            : static_cast<float>(std::max({ cx * spacing[0], cy * spacing[1], cz * spacing[2] }));
          g.D.push_back(d);
          g.DMax = std::max(g.DMax, d);
        }
      }
    }
  }
} // CompactNodes

/// The crop's map from voxel to node (-1 outside the component).
void MapNodes(LumenGraph& g)
{
  const std::int64_t cropSize =
    static_cast<std::int64_t>(g.CropDims[0]) * g.CropDims[1] * g.CropDims[2];
  g.Map.assign(cropSize, -1);
  for (std::size_t i = 0; i < g.Lin.size(); ++i)
  {
    g.Map[g.Lin[i]] = static_cast<std::int32_t>(i);
  }
} // MapNodes

/// The 26 neighbour steps: index offsets in the crop and lengths (mm).
void SetNeighbourSteps(LumenGraph& g, const std::array<double, 3>& spacing)
{
  const int cx = g.CropDims[0], cy = g.CropDims[1];
  int k = 0;
  for (int dz = -1; dz <= 1; ++dz)
  {
    for (int dy = -1; dy <= 1; ++dy)
    {
      for (int dx = -1; dx <= 1; ++dx)
      {
        if (dx == 0 && dy == 0 && dz == 0)
        {
          continue;
        }
        g.Step[k][0] = dx;
        g.Step[k][1] = dy;
        g.Step[k][2] = dz;
        g.Offsets[k] = static_cast<int>(
          dx + static_cast<std::int64_t>(cx) * (dy + static_cast<std::int64_t>(cy) * dz));
        g.Length[k] = static_cast<float>(std::sqrt(dx * dx * spacing[0] * spacing[0] +
          dy * dy * spacing[1] * spacing[1] + dz * dz * spacing[2] * spacing[2]));
        ++k;
      }
    }
  }
} // SetNeighbourSteps

} // namespace

LumenGraph BuildLumenGraph(const VoxelComponents& air, int component, const VolumeGrid& grid,
  int threads, const ProgressReporter& progress)
{
  const std::array<int, 6> extent = air.Extent(component);
  const ComponentBox box{ { { extent[0], extent[2], extent[4] } },
    { { extent[1], extent[3], extent[5] } } };
  LumenGraph g;
  SetCrop(g, box, air.Dimensions());

  // Exact Euclidean distance transform on the crop: x from the runs, then y and z.
  DistanceBuffer distance = DistanceAlongRuns(air, component, box, g, grid.Spacing[0]);
  progress.Report(0.25);
  DistancePassY(distance.Squared, g.CropDims, grid.Spacing[1] * grid.Spacing[1], distance.LineY,
    threads, progress, 0.25, 0.5);
  DistancePassZ(distance.Squared, g.CropDims, grid.Spacing[2] * grid.Spacing[2], distance.LineZ,
    threads, progress, 0.25, 0.5);
  std::vector<std::uint8_t>().swap(distance.LineY);
  std::vector<std::uint8_t>().swap(distance.LineZ);

  // The graph.
  CompactNodes(air, component, box, grid.Spacing, distance.Squared, g);
  std::vector<float>().swap(distance.Squared);
  MapNodes(g);
  SetNeighbourSteps(g, grid.Spacing);
  return g;
}

void ShortestPaths(const LumenGraph& g, std::int32_t source, std::int32_t target,
  const std::vector<float>& nodeCost, std::vector<float>& dist, std::vector<std::int32_t>& parent,
  const ProgressReporter& progress, double progressLo, double progressHi)
{
  const std::int64_t n = g.Nodes();
  dist.assign(n, kInfinity);
  parent.assign(n, -1);
  using Entry = std::pair<float, std::int32_t>;
  std::vector<Entry> heap;
  heap.reserve(1024);
  auto greater = [](const Entry& a, const Entry& b) { return a.first > b.first; };
  dist[source] = 0.0f;
  heap.emplace_back(0.0f, source);
  std::int64_t settled = 0;
  while (!heap.empty())
  {
    std::pop_heap(heap.begin(), heap.end(), greater);
    const Entry top = heap.back();
    heap.pop_back();
    const std::int32_t u = top.second;
    if (top.first > dist[u])
    {
      continue; // stale entry
    }
    if (u == target)
    {
      break;
    }
    if ((++settled & 0xFFFF) == 0)
    {
      progress.Report(progressLo + (progressHi - progressLo) * static_cast<double>(settled) / n);
    }
    const float du = dist[u];
    const float cu = nodeCost[u];
    g.ForEachNeighbour(u,
      [&](std::int32_t v, int k)
      {
        const float alt = du + g.Length[k] * 0.5f * (cu + nodeCost[v]);
        if (alt < dist[v])
        {
          dist[v] = alt;
          parent[v] = u;
          heap.emplace_back(alt, v);
          std::push_heap(heap.begin(), heap.end(), greater);
        }
      });
  }
}

std::vector<std::int32_t> TracePath(
  const std::vector<std::int32_t>& parent, std::int32_t source, std::int32_t target)
{
  std::vector<std::int32_t> path;
  for (std::int32_t v = target; v >= 0; v = parent[v])
  {
    path.push_back(v);
    if (v == source)
    {
      break;
    }
  }
  std::reverse(path.begin(), path.end());
  return path;
}

std::int32_t CapCentre(const LumenGraph& g, const std::vector<float>& geo, float minSpacing)
{
  const std::int64_t n = g.Nodes();
  std::int32_t far = -1;
  float gMax = -1.0f;
  for (std::int64_t i = 0; i < n; ++i)
  {
    if (geo[i] < kInfinity && geo[i] > gMax)
    {
      gMax = geo[i];
      far = static_cast<std::int32_t>(i);
    }
  }
  float window = 4.0f * minSpacing;
  float dWindow = 0.0f;
  for (int iteration = 0; iteration < 20; ++iteration)
  {
    dWindow = 0.0f;
    for (std::int64_t i = 0; i < n; ++i)
    {
      if (geo[i] < kInfinity && geo[i] >= gMax - window)
      {
        dWindow = std::max(dWindow, g.D[i]);
      }
    }
    if (window >= 2.5f * dWindow || window >= gMax)
    {
      break;
    }
    window = 2.5f * dWindow;
  }
  std::int32_t best = far;
  float bestGeo = -1.0f;
  for (std::int64_t i = 0; i < n; ++i)
  {
    if (geo[i] < kInfinity && geo[i] >= gMax - window && g.D[i] >= 0.9f * dWindow &&
      geo[i] > bestGeo)
    {
      bestGeo = geo[i];
      best = static_cast<std::int32_t>(i);
    }
  }
  return best;
}

std::vector<std::pair<std::int64_t, std::int32_t>> FacePatches(
  const LumenGraph& g, const VolumeGrid& grid)
{
  const std::int64_t n = g.Nodes();
  std::vector<std::int32_t> patch(n, -2); // -2 not on a face, -1 on a face and unvisited
  for (std::int64_t i = 0; i < n; ++i)
  {
    const auto v = g.VolumeIndex(static_cast<std::int32_t>(i));
    for (int a = 0; a < 3; ++a)
    {
      if (v[a] == 0 || v[a] == grid.Dimensions[a] - 1)
      {
        patch[i] = -1;
      }
    }
  }
  std::vector<std::pair<std::int64_t, std::int32_t>> patches;
  std::vector<std::int32_t> stack;
  for (std::int64_t i = 0; i < n; ++i)
  {
    if (patch[i] != -1)
    {
      continue;
    }
    const std::int32_t id = static_cast<std::int32_t>(patches.size());
    std::int64_t size = 0;
    std::int32_t best = static_cast<std::int32_t>(i);
    patch[i] = id;
    stack.push_back(static_cast<std::int32_t>(i));
    while (!stack.empty())
    {
      const std::int32_t u = stack.back();
      stack.pop_back();
      ++size;
      if (g.D[u] > g.D[best])
      {
        best = u;
      }
      g.ForEachNeighbour(u,
        [&](std::int32_t v, int)
        {
          if (patch[v] == -1)
          {
            patch[v] = id;
            stack.push_back(v);
          }
        });
    }
    patches.emplace_back(size, best);
  }
  std::sort(
    patches.begin(), patches.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  // Patches far smaller than the largest are partial-volume specks where the wall grazes a face.
  while (!patches.empty() &&
    patches.back().first < std::max<std::int64_t>(4, patches.front().first / 20))
  {
    patches.pop_back();
  }
  return patches;
}

} // namespace centerline

std::vector<float> SquaredDistanceTransform(const std::array<int, 3>& dims,
  const std::array<double, 3>& spacing, const std::vector<std::uint8_t>& inside)
{
  const int nx = dims[0], ny = dims[1], nz = dims[2];
  const std::int64_t size = static_cast<std::int64_t>(nx) * ny * nz;
  if (static_cast<std::int64_t>(inside.size()) != size)
  {
    throw std::invalid_argument(
      "SquaredDistanceTransform: mask size does not match the dimensions");
  }
  std::vector<float> out(size);
  std::vector<float> f(std::max({ nx, ny, nz })), d(f.size());
  std::vector<int> v(f.size());
  std::vector<double> z(f.size() + 1);
  const double h2[3] = { spacing[0] * spacing[0], spacing[1] * spacing[1],
    spacing[2] * spacing[2] };
  for (std::int64_t i = 0; i < size; ++i)
  {
    out[i] = inside[i] ? centerline::kInfinity : 0.0f;
  }
  const std::int64_t stride[3] = { 1, nx, static_cast<std::int64_t>(nx) * ny };
  for (int axis = 0; axis < 3; ++axis)
  {
    const int n = dims[axis];
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int j = 0; j < dims[a2]; ++j)
    {
      for (int i = 0; i < dims[a1]; ++i)
      {
        const std::int64_t base = i * stride[a1] + j * stride[a2];
        for (int q = 0; q < n; ++q)
        {
          f[q] = out[base + q * stride[axis]];
        }
        centerline::SquaredDistance1D(f.data(), d.data(), n, h2[axis], v.data(), z.data());
        for (int q = 0; q < n; ++q)
        {
          out[base + q * stride[axis]] = d[q];
        }
      }
    }
  }
  return out;
}

} // namespace foldremoval
