#include "Centerline.h"

#include "ParallelFor.h"
#include "VoxelComponents.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace foldremoval
{
namespace
{

constexpr float kInfinity = std::numeric_limits<float>::infinity();

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Thrown internally when the progress callback asks to stop.
struct AbortRequested
{
};

class ProgressReporter
{
public:
  explicit ProgressReporter(const std::function<bool(double)>& callback)
    : Callback(callback)
  {
  }
  void Report(double fraction) const
  {
    if (this->Callback && !this->Callback(std::min(1.0, std::max(0.0, fraction))))
    {
      throw AbortRequested();
    }
  }

private:
  const std::function<bool(double)>& Callback;
};

std::string FormatPoint(const Eigen::Vector3d& p)
{
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

// ---------------------------------------------------------------------------------------
// Distance transform.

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

/// Passes along y and z over a buffer that already holds the x pass. Lines without a lumen
/// voxel are skipped (their values are either all 0 or never read).
void DistancePassesYZ(std::vector<float>& buffer, const std::array<int, 3>& dims,
  const std::array<double, 3>& spacing, const std::vector<std::uint8_t>& lineY,
  const std::vector<std::uint8_t>& lineZ, int threads, const ProgressReporter& progress,
  double progressLo, double progressHi)
{
  const int cx = dims[0], cy = dims[1], cz = dims[2];
  const std::int64_t slab = static_cast<std::int64_t>(cx) * cy;
  const double hy2 = spacing[1] * spacing[1];
  const double hz2 = spacing[2] * spacing[2];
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
          try
          {
            progress.Report(
              progressLo + 0.5 * (progressHi - progressLo) * (z - z0) / std::max(1, z1 - z0));
          }
          catch (...)
          {
            failure = std::current_exception();
          }
        }
      }
    });
  if (failure)
  {
    std::rethrow_exception(failure);
  }

  // Along z the stride is a whole slice: gather blocks of consecutive x so that each cache
  // line fetched serves several lines.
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
          try
          {
            progress.Report(progressLo +
              (progressHi - progressLo) * (0.5 + 0.5 * (y - y0) / std::max(1, y1 - y0)));
          }
          catch (...)
          {
            failure = std::current_exception();
          }
        }
      }
    });
  if (failure)
  {
    std::rethrow_exception(failure);
  }
}

// ---------------------------------------------------------------------------------------
// The lumen as a graph of voxels.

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
LumenGraph BuildLumenGraph(const VoxelComponents& air, int component, const VolumeGrid& grid,
  int threads, const ProgressReporter& progress)
{
  const std::array<int, 6> extent = air.Extent(component);
  const std::array<int, 3> low{ { extent[0], extent[2], extent[4] } };
  const std::array<int, 3> high{ { extent[1], extent[3], extent[5] } };
  const std::array<int, 3>& n = air.Dimensions();
  LumenGraph g;
  for (int a = 0; a < 3; ++a)
  {
    g.CropLow[a] = std::max(0, low[a] - 1);
    g.CropDims[a] = std::min(n[a] - 1, high[a] + 1) - g.CropLow[a] + 1;
  }
  const int cx = g.CropDims[0], cy = g.CropDims[1], cz = g.CropDims[2];
  const std::int64_t cropSize = static_cast<std::int64_t>(cx) * cy * cz;
  const double hx = grid.Spacing[0];

  // Pass along x straight from the runs: a run's voxels are as far from the wall as from
  // the nearer voxel just outside the run (none where the run meets the volume's face).
  std::vector<float> buffer(cropSize, 0.0f);
  std::vector<std::uint8_t> lineY(static_cast<std::size_t>(cx) * cz, 0),
    lineZ(static_cast<std::size_t>(cx) * cy, 0);
  for (int z = low[2]; z <= high[2]; ++z)
  {
    for (int y = low[1]; y <= high[1]; ++y)
    {
      const int yc = y - g.CropLow[1], zc = z - g.CropLow[2];
      float* row =
        buffer.data() + static_cast<std::int64_t>(cx) * (yc + static_cast<std::int64_t>(cy) * zc);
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
          lineY[xc + static_cast<std::size_t>(cx) * zc] = 1;
          lineZ[xc + static_cast<std::size_t>(cx) * yc] = 1;
        }
      }
    }
  }
  progress.Report(0.25);
  DistancePassesYZ(buffer, g.CropDims, grid.Spacing, lineY, lineZ, threads, progress, 0.25, 0.5);
  std::vector<std::uint8_t>().swap(lineY);
  std::vector<std::uint8_t>().swap(lineZ);

  // Compact nodes in (z, y, x) order.
  g.Lin.reserve(air.Size(component));
  g.D.reserve(air.Size(component));
  for (int z = low[2]; z <= high[2]; ++z)
  {
    for (int y = low[1]; y <= high[1]; ++y)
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
          const float d2 = buffer[lin];
          // No wall at all (the whole crop is lumen): use the crop's size as the distance.
          const float d = d2 < kInfinity
            ? std::sqrt(d2)
            : static_cast<float>(
                std::max({ cx * grid.Spacing[0], cy * grid.Spacing[1], cz * grid.Spacing[2] }));
          g.D.push_back(d);
          g.DMax = std::max(g.DMax, d);
        }
      }
    }
  }
  std::vector<float>().swap(buffer);
  g.Map.assign(cropSize, -1);
  for (std::size_t i = 0; i < g.Lin.size(); ++i)
  {
    g.Map[g.Lin[i]] = static_cast<std::int32_t>(i);
  }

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
        g.Length[k] = static_cast<float>(std::sqrt(dx * dx * grid.Spacing[0] * grid.Spacing[0] +
          dy * dy * grid.Spacing[1] * grid.Spacing[1] +
          dz * dz * grid.Spacing[2] * grid.Spacing[2]));
        ++k;
      }
    }
  }
  return g;
}

/// Single-source Dijkstra with per-node costs (edge weight = length * (c_i + c_j) / 2).
/// Stops when target (>= 0) is settled. dist is +inf where not reached.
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

/**
 * The end of a closed (capped) lumen seen from a sweep with geodesic distances geo: the
 * farthest voxel, moved back to the centre of the cap, i.e. the farthest voxel within a
 * window around it whose D is at least 90 % of the window's largest D. The window grows
 * until it reaches 2.5 local radii back from the far end.
 */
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

/// Patches of component voxels on the volume's faces (26-connected among themselves), as
/// (size, most interior voxel), largest first.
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

// ---------------------------------------------------------------------------------------
// Sampling the scalars and the path.

template <typename T>
class ScalarSampler
{
public:
  ScalarSampler(const VolumeGrid& grid, const T* scalars)
    : Grid(grid)
    , Scalars(scalars)
  {
  }
  /// Trilinear value at a world point; false outside the volume's box of voxel centres.
  bool Sample(const Eigen::Vector3d& p, double& value) const
  {
    double f[3];
    int i[3];
    for (int a = 0; a < 3; ++a)
    {
      const double u = (p[a] - this->Grid.Origin[a]) / this->Grid.Spacing[a];
      const int n = this->Grid.Dimensions[a];
      if (!(u >= 0.0 && u <= n - 1))
      {
        return false;
      }
      i[a] = std::min(static_cast<int>(u), n - 2);
      f[a] = u - i[a];
    }
    const std::int64_t nx = this->Grid.Dimensions[0];
    const std::int64_t nxy = nx * this->Grid.Dimensions[1];
    const T* c = this->Scalars + i[0] + nx * i[1] + nxy * i[2];
    auto v = [&](int dx, int dy, int dz)
    { return static_cast<double>(c[dx + nx * dy + nxy * dz]); };
    const double c00 = v(0, 0, 0) * (1 - f[0]) + v(1, 0, 0) * f[0];
    const double c10 = v(0, 1, 0) * (1 - f[0]) + v(1, 1, 0) * f[0];
    const double c01 = v(0, 0, 1) * (1 - f[0]) + v(1, 0, 1) * f[0];
    const double c11 = v(0, 1, 1) * (1 - f[0]) + v(1, 1, 1) * f[0];
    const double c0 = c00 * (1 - f[1]) + c10 * f[1];
    const double c1 = c01 * (1 - f[1]) + c11 * f[1];
    value = c0 * (1 - f[2]) + c1 * f[2];
    return std::isfinite(value);
  }
  /// Distance from p along unit direction u to the first point where the scalars rise to the
  /// isovalue, marching from tStart to tMax in steps of step and refining by bisection;
  /// +inf when the ray leaves the volume or meets no wall.
  double WallDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& u, double isovalue,
    double tStart, double tMax, double step) const
  {
    double previous = tStart;
    double value;
    if (!this->Sample(p + tStart * u, value))
    {
      return std::numeric_limits<double>::infinity();
    }
    if (value >= isovalue)
    {
      return tStart; // already in the wall at tStart (only possible when tStart is 0)
    }
    for (double t = tStart + step; t <= tMax + 0.5 * step; t += step)
    {
      if (!this->Sample(p + t * u, value))
      {
        return std::numeric_limits<double>::infinity();
      }
      if (value >= isovalue)
      {
        double lo = previous, hi = t;
        for (int k = 0; k < 12; ++k)
        {
          const double mid = 0.5 * (lo + hi);
          double vm;
          if (this->Sample(p + mid * u, vm) && vm >= isovalue)
          {
            hi = mid;
          }
          else
          {
            lo = mid;
          }
        }
        return 0.5 * (lo + hi);
      }
      previous = t;
    }
    return std::numeric_limits<double>::infinity();
  }

private:
  const VolumeGrid& Grid;
  const T* Scalars;
};

/// Local quadratic regression of points against a parameter (arc length) with Gaussian
/// weights times per-point weights, evaluated at every point's parameter. Points with zero
/// weight take the fit of their neighbours: the kernel widens to the distance of the nearest
/// weighted point, so an untrusted stretch at an end is extrapolated from a stretch of
/// trusted points at least as long, not from a narrow (unstable) window.
std::vector<Eigen::Vector3d> SmoothPath(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& s, const std::vector<double>& pointWeights, double sigma)
{
  const std::size_t n = points.size();
  if (n < 3 || !(sigma > 0.0))
  {
    return points;
  }
  // Distance (in s) from each point to the nearest weighted point.
  std::vector<double> gap(n, std::numeric_limits<double>::infinity());
  double last = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i)
  {
    if (pointWeights[i] > 0.0)
    {
      last = s[i];
    }
    gap[i] = s[i] - last;
  }
  last = std::numeric_limits<double>::infinity();
  for (std::size_t i = n; i-- > 0;)
  {
    if (pointWeights[i] > 0.0)
    {
      last = s[i];
    }
    gap[i] = std::min(gap[i], last - s[i]);
  }
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!std::isfinite(gap[i]))
    {
      return points; // no weighted point at all
    }
    const double width = std::max(sigma, gap[i]);
    const double reach = 3.0 * width;
    const std::size_t lo =
      static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), s[i] - reach) - s.begin());
    const std::size_t hi =
      static_cast<std::size_t>(std::upper_bound(s.begin(), s.end(), s[i] + reach) - s.begin());
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d rhs = Eigen::Matrix3d::Zero(); // columns: x, y, z
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double wsum = 0.0;
    int used = 0;
    for (std::size_t j = lo; j < hi; ++j)
    {
      const double u = (s[j] - s[i]) / width;
      const double w = pointWeights[j] * std::exp(-0.5 * u * u);
      if (!(w > 0.0))
      {
        continue;
      }
      const Eigen::Vector3d basis(1.0, u, u * u);
      normal.noalias() += w * basis * basis.transpose();
      rhs.noalias() += w * basis * points[j].transpose();
      mean += w * points[j];
      wsum += w;
      ++used;
    }
    Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
    const Eigen::Matrix3d coefficients = ldlt.solve(rhs);
    const bool ok = used >= 4 && ldlt.info() == Eigen::Success && coefficients.allFinite() &&
      std::abs(ldlt.vectorD().minCoeff()) > 1e-9 * std::abs(ldlt.vectorD().maxCoeff());
    out[i] = ok ? Eigen::Vector3d(coefficients.row(0).transpose())
                : (wsum > 0.0 ? Eigen::Vector3d(mean / wsum) : points[i]);
  }
  return out;
}

std::vector<Eigen::Vector3d> SmoothPath(const std::vector<Eigen::Vector3d>& points, double sigma)
{
  return SmoothPath(
    points, CumulativeArcLength(points), std::vector<double>(points.size(), 1.0), sigma);
}

/**
 * Observations for the samples that kept no circle fit (weight 0): their own position moved
 * by the fitted samples' displacements (moved - path) averaged with Gaussian weights (sigma)
 * and shrunk towards zero by a prior worth half a sample. So a stretch without fits (near
 * a face, where rays leave the volume) follows the minimal path, corrected as its fitted
 * neighbours are, and never a polynomial extrapolated from them.
 */
std::vector<Eigen::Vector3d> CarryDisplacement(const std::vector<Eigen::Vector3d>& path,
  const std::vector<Eigen::Vector3d>& moved, const std::vector<double>& weight,
  const std::vector<double>& s, double sigma)
{
  const std::size_t n = path.size();
  std::vector<Eigen::Vector3d> out = moved;
  constexpr double prior = 0.5;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (weight[i] > 0.0)
    {
      continue;
    }
    const std::size_t lo = static_cast<std::size_t>(
      std::lower_bound(s.begin(), s.end(), s[i] - 3.0 * sigma) - s.begin());
    const std::size_t hi = static_cast<std::size_t>(
      std::upper_bound(s.begin(), s.end(), s[i] + 3.0 * sigma) - s.begin());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double wsum = prior;
    for (std::size_t j = lo; j < hi; ++j)
    {
      if (weight[j] > 0.0)
      {
        const double u = (s[j] - s[i]) / sigma;
        const double w = weight[j] * std::exp(-0.5 * u * u);
        sum += w * (moved[j] - path[j]);
        wsum += w;
      }
    }
    out[i] = path[i] + sum / wsum;
  }
  return out;
}

/// Moves an end of the path that lies within `reach` of the volume's box of voxel centres
/// onto it, along the end tangent (a face crossing's most interior voxel sits off the
/// axis where the lumen meets the face obliquely). first: the start, else the end.
void ExtendToFace(
  std::vector<Eigen::Vector3d>& path, bool first, const VolumeGrid& grid, double reach)
{
  const std::size_t n = path.size();
  if (n < 3)
  {
    return;
  }
  const std::size_t e = first ? 0 : n - 1;
  const std::size_t inner =
    first ? std::min<std::size_t>(2, n - 1) : n - 1 - std::min<std::size_t>(2, n - 1);
  const Eigen::Vector3d dir = (path[e] - path[inner]).normalized();
  double tExit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    const double lo = grid.Origin[a],
                 hi = grid.Origin[a] + (grid.Dimensions[a] - 1) * grid.Spacing[a];
    if (dir[a] > 1e-12)
    {
      tExit = std::min(tExit, (hi - path[e][a]) / dir[a]);
    }
    else if (dir[a] < -1e-12)
    {
      tExit = std::min(tExit, (lo - path[e][a]) / dir[a]);
    }
  }
  if (std::isfinite(tExit) && tExit > 0.0 && tExit <= reach)
  {
    const Eigen::Vector3d end = path[e] + tExit * dir;
    if (first)
    {
      path.insert(path.begin(), end);
    }
    else
    {
      path.push_back(end);
    }
  }
}

/// Points at uniform arc length along a polyline, spacing at most `spacing`, both ends kept.
std::vector<Eigen::Vector3d> ResampleUniform(
  const std::vector<Eigen::Vector3d>& points, double spacing)
{
  const std::vector<double> s = CumulativeArcLength(points);
  const double length = s.back();
  const int segments = std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
  std::vector<Eigen::Vector3d> out;
  out.reserve(segments + 1);
  std::size_t j = 0;
  for (int k = 0; k <= segments; ++k)
  {
    const double target = length * k / segments;
    while (j + 2 < points.size() && s[j + 1] < target)
    {
      ++j;
    }
    const double span = s[j + 1] - s[j];
    const double t = span > 0.0 ? std::min(1.0, std::max(0.0, (target - s[j]) / span)) : 0.0;
    out.push_back((1.0 - t) * points[j] + t * points[j + 1]);
  }
  return out;
}

/// Drops consecutive duplicates (RMF and tangents need distinct points).
std::vector<Eigen::Vector3d> RemoveDuplicates(
  const std::vector<Eigen::Vector3d>& points, double tolerance)
{
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points)
  {
    if (out.empty() || (p - out.back()).norm() > tolerance)
    {
      out.push_back(p);
    }
  }
  return out;
}

/// Largest distance from a point of `path` to the polyline `reference` (searched near the
/// same index: both are uniform resamplings of nearly the same curve).
double LargestDeviation(
  const std::vector<Eigen::Vector3d>& path, const std::vector<Eigen::Vector3d>& reference)
{
  double worst = 0.0;
  const std::size_t m = reference.size();
  for (std::size_t i = 0; i < path.size(); ++i)
  {
    const std::size_t centre =
      m > 1 ? std::min(m - 2, i * (m - 1) / std::max<std::size_t>(1, path.size() - 1)) : 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = centre > 4 ? centre - 4 : 0; j + 1 < m && j <= centre + 4; ++j)
    {
      const Eigen::Vector3d ab = reference[j + 1] - reference[j];
      const double t = std::min(
        1.0, std::max(0.0, (path[i] - reference[j]).dot(ab) / std::max(1e-300, ab.squaredNorm())));
      best = std::min(best, (reference[j] + t * ab - path[i]).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

struct CircleFit
{
  bool Ok = false;
  Eigen::Vector2d Centre = Eigen::Vector2d::Zero();
  double Radius = 0.0;
  int Inliers = 0;
};

double Median(std::vector<double> values)
{
  if (values.empty())
  {
    return 0.0;
  }
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

/// Circle through three points; false when they are (nearly) collinear.
bool CircleThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
  Eigen::Vector2d& centre, double& radius)
{
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double det = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (!(std::abs(det) * std::abs(det) > 1e-6 * scale))
  {
    return false;
  }
  const Eigen::Vector2d offset((ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm()) / det,
    (ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm()) / det);
  centre = a + offset;
  radius = offset.norm();
  return std::isfinite(radius);
}

/**
 * Robust geometric circle fit to wall points found along rays (in ray order):
 * 1. Least median of squares over circles through ray triples spanning 60 to 120 degrees:
 *    some triples miss a partial fold or polyp entirely, and the median residual picks one.
 *    (Starting iterative reweighting from the plain least-squares circle instead would stay
 *    biased: a fold a third of the way round moves it by about half the fold's height, and
 *    the residual scale then hides the fold.)
 * 2. Tukey-biweight reweighted Gauss-Newton from there, residual scale from step 1 (floored
 *    at minScale for noise-free data), so inliers all count and the fold's rays weigh zero.
 */
CircleFit RobustCircleFit(const std::vector<Eigen::Vector2d>& q, double minScale)
{
  CircleFit fit;
  const std::size_t n = q.size();
  if (n < 8)
  {
    return fit;
  }
  std::vector<double> absResidual(n);
  double bestMedian = std::numeric_limits<double>::infinity();
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0.0;
  for (const std::size_t spread : { n / 6, n / 4, n / 3 })
  {
    const std::size_t half = std::max<std::size_t>(1, spread / 2);
    for (std::size_t k = 0; k < n; ++k)
    {
      Eigen::Vector2d centre;
      double radius;
      if (!CircleThrough(q[k], q[(k + half) % n], q[(k + 2 * half) % n], centre, radius))
      {
        continue;
      }
      for (std::size_t i = 0; i < n; ++i)
      {
        absResidual[i] = std::abs((q[i] - centre).norm() - radius);
      }
      const double median = Median(absResidual);
      if (median < bestMedian)
      {
        bestMedian = median;
        c = centre;
        r = radius;
      }
    }
  }
  if (!std::isfinite(bestMedian))
  {
    return fit;
  }
  const double scale = std::max(minScale, 1.4826 * (1.0 + 5.0 / (n - 3.0)) * bestMedian);
  std::vector<double> weights(n, 0.0);
  for (int round = 0; round < 10; ++round)
  {
    for (std::size_t k = 0; k < n; ++k)
    {
      const double u = ((q[k] - c).norm() - r) / (4.685 * scale);
      weights[k] = std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
    }
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k)
    {
      if (weights[k] <= 0.0)
      {
        continue;
      }
      const Eigen::Vector2d d = q[k] - c;
      const double len = d.norm();
      if (len < 1e-12)
      {
        continue;
      }
      const Eigen::Vector3d jac(-d.x() / len, -d.y() / len, -1.0);
      jtj.noalias() += weights[k] * jac * jac.transpose();
      jtr.noalias() += weights[k] * jac * (len - r);
    }
    Eigen::LDLT<Eigen::Matrix3d> ldlt(jtj);
    const Eigen::Vector3d delta = ldlt.solve(-jtr);
    if (ldlt.info() != Eigen::Success || !delta.allFinite())
    {
      break;
    }
    c += delta.head<2>();
    r += delta.z();
    if (delta.norm() < 1e-6 * scale)
    {
      break;
    }
  }
  fit.Inliers = static_cast<int>(
    std::count_if(weights.begin(), weights.end(), [](double w) { return w > 0.0; }));
  fit.Centre = c;
  fit.Radius = r;
  fit.Ok = std::isfinite(r) && r > 0.0 && c.allFinite();
  return fit;
}

/// Any unit vector perpendicular to t.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& t)
{
  Eigen::Index axis;
  t.cwiseAbs().minCoeff(&axis);
  Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  e -= e.dot(t) * t;
  return e.normalized();
}

std::vector<Eigen::Vector3d> FibonacciDirections(int count)
{
  std::vector<Eigen::Vector3d> dirs(count);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k)
  {
    const double z = 1.0 - 2.0 * (k + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs[k] = Eigen::Vector3d(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  return dirs;
}

/**
 * The lumen's axis near an end of the path, fitted in 3-D: a surface of revolution around a
 * curved axis X(h) = A + h a + h^2 k / 2 (h along the axis from the end's plane, k normal to
 * a) with a free radius profile r(h) (piecewise linear, knots every 1.5 mm or 2 voxels), fitted
 * to the wall points found along rays in the normal planes of the path's samples within
 * `window` of the end (rays that leave the volume give none), by Gauss-Newton on the axis
 * and weighted least squares on the profile, Tukey-biweight reweighted.
 * Why: a circle fitted in one plane is biased where the wall's radius changes along the axis
 * (a fold's flank) and the plane is tilted: a plane tilted by e moves the centre by about
 * r r' e. Near an end the tangent, and so the tilt, is least certain, and where the lumen
 * leaves the volume obliquely the planes are cut off by the face (their circles are partial).
 * A surface of revolution fitted over a stretch of the lumen determines its axis's position
 * and direction together, so neither the tilt nor a fold's flank biases it; the profile
 * absorbs full-ring folds, and partial folds and polyps, which break the rotational
 * symmetry on part of the circumference, are rejected as outliers.
 */
struct EndAxis
{
  bool Ok = false;
  Eigen::Vector3d A = Eigen::Vector3d::Zero(); ///< axis point in the end's plane
  Eigen::Vector3d Direction =
    Eigen::Vector3d::UnitZ();                     ///< a, unit, pointing into the lumen from the end
  Eigen::Vector3d Bend = Eigen::Vector3d::Zero(); ///< k, normal to a, 1/mm
  int Points = 0, Inliers = 0;
  Eigen::Vector3d At(double h) const
  {
    return this->A + h * this->Direction + 0.5 * h * h * this->Bend;
  }
  /// The axis point nearest to p (h by projection on the tangent line, refined once).
  Eigen::Vector3d Nearest(const Eigen::Vector3d& p) const
  {
    double h = (p - this->A).dot(this->Direction);
    const Eigen::Vector3d tangent = (this->Direction + h * this->Bend).normalized();
    h += (p - this->At(h)).dot(tangent);
    return this->At(h);
  }
};

template <typename T>
EndAxis FitEndAxis(const ScalarSampler<T>& sampler, const std::vector<Eigen::Vector3d>& path,
  const std::vector<Eigen::Vector3d>& tangents, bool atStart, double window, double isovalue,
  double rayMax, double rayStep, double minSpacing)
{
  EndAxis axis;
  const std::size_t n = path.size();
  const std::vector<double> arc = CumulativeArcLength(path);
  std::vector<std::size_t> samples;
  for (std::size_t k = 0; k < n; ++k)
  {
    const std::size_t i = atStart ? k : n - 1 - k;
    const double fromEnd = atStart ? arc[i] : arc.back() - arc[i];
    if (fromEnd > window)
    {
      break;
    }
    samples.push_back(i);
  }
  if (samples.size() < 6)
  {
    return axis;
  }
  const Eigen::Vector3d endPoint = path[samples.front()];
  const Eigen::Vector3d a0 = (path[samples.back()] - endPoint).normalized();
  const Eigen::Vector3d e1 = Perpendicular(a0), e2 = a0.cross(e1);

  // Wall points.
  constexpr int rays = 48;
  std::vector<Eigen::Vector3d> wall;
  wall.reserve(rays * samples.size());
  for (const std::size_t i : samples)
  {
    const Eigen::Vector3d u1 = Perpendicular(tangents[i]), u2 = tangents[i].cross(u1);
    for (int r = 0; r < rays; ++r)
    {
      const double angle = 2.0 * M_PI * r / rays;
      const Eigen::Vector3d u = std::cos(angle) * u1 + std::sin(angle) * u2;
      const double t = sampler.WallDistance(path[i], u, isovalue, 0.0, rayMax, rayStep);
      if (std::isfinite(t))
      {
        wall.push_back(path[i] + t * u);
      }
    }
  }
  const std::size_t m = wall.size();
  if (m < 6 * rays)
  {
    return axis;
  }

  // Parameters: A = end + p0 e1 + p1 e2, a = normalize(a0 + p2 e1 + p3 e2), k from p4, p5.
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  auto geometry = [&](const Vector6d& p, Eigen::Vector3d& A, Eigen::Vector3d& a, Eigen::Vector3d& k)
  {
    A = endPoint + p[0] * e1 + p[1] * e2;
    a = (a0 + p[2] * e1 + p[3] * e2).normalized();
    k = p[4] * e1 + p[5] * e2;
    k -= k.dot(a) * a;
  };
  std::vector<double> h(m), rho(m);
  auto coordinates = [&](const Vector6d& p, std::vector<double>& hOut, std::vector<double>& rhoOut)
  {
    Eigen::Vector3d A, a, k;
    geometry(p, A, a, k);
    for (std::size_t j = 0; j < m; ++j)
    {
      double hj = (wall[j] - A).dot(a);
      const Eigen::Vector3d tangent = (a + hj * k).normalized();
      const Eigen::Vector3d foot = A + hj * a + 0.5 * hj * hj * k;
      hj += (wall[j] - foot).dot(tangent);
      hOut[j] = hj;
      rhoOut[j] = (wall[j] - (A + hj * a + 0.5 * hj * hj * k)).norm();
    }
  };
  Vector6d p = Vector6d::Zero();
  coordinates(p, h, rho);
  const double hLo = *std::min_element(h.begin(), h.end()) - 1e-6;
  const double hHi = *std::max_element(h.begin(), h.end()) + 1e-6;
  const double knotSpacing = std::max(1.5, 2.0 * minSpacing);
  const int knots = std::max(2, static_cast<int>(std::ceil((hHi - hLo) / knotSpacing)) + 1);
  const double step = (hHi - hLo) / (knots - 1);
  auto hat = [&](double hj, int& k0, double& f)
  {
    const double u = std::min(std::max((hj - hLo) / step, 0.0), knots - 1.0 - 1e-9);
    k0 = static_cast<int>(u);
    f = u - k0;
  };
  Eigen::VectorXd profile = Eigen::VectorXd::Constant(knots, Median(rho));
  auto profileAt = [&](double hj)
  {
    int k0;
    double f;
    hat(hj, k0, f);
    return (1.0 - f) * profile[k0] + f * profile[k0 + 1];
  };
  std::vector<double> weight(m, 1.0), residual(m), absResidual(m);
  const double minScale = 0.1 * minSpacing;
  double scale = 0.0;
  for (int iteration = 0; iteration < 25; ++iteration)
  {
    // Profile: weighted least squares on the hat functions, with a light second-difference
    // penalty so knots without points follow their neighbours.
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(knots, knots);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(knots);
    for (std::size_t j = 0; j < m; ++j)
    {
      int k0;
      double f;
      hat(h[j], k0, f);
      const double w = weight[j];
      normal(k0, k0) += w * (1 - f) * (1 - f);
      normal(k0, k0 + 1) += w * (1 - f) * f;
      normal(k0 + 1, k0) += w * (1 - f) * f;
      normal(k0 + 1, k0 + 1) += w * f * f;
      rhs[k0] += w * (1 - f) * rho[j];
      rhs[k0 + 1] += w * f * rho[j];
    }
    const double penalty = 1e-3 * (normal.trace() / knots + 1e-12);
    for (int k = 1; k + 1 < knots; ++k)
    {
      const int idx[3] = { k - 1, k, k + 1 };
      const double c[3] = { 1.0, -2.0, 1.0 };
      for (int u = 0; u < 3; ++u)
      {
        for (int v = 0; v < 3; ++v)
        {
          normal(idx[u], idx[v]) += penalty * c[u] * c[v];
        }
      }
    }
    profile = normal.ldlt().solve(rhs);
    if (!profile.allFinite())
    {
      return axis;
    }
    // Residuals, scale, weights.
    for (std::size_t j = 0; j < m; ++j)
    {
      residual[j] = rho[j] - profileAt(h[j]);
      absResidual[j] = std::abs(residual[j]);
    }
    scale = std::max(minScale, 1.4826 * Median(absResidual));
    for (std::size_t j = 0; j < m; ++j)
    {
      const double u = residual[j] / (4.685 * scale);
      weight[j] = std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
    }
    // Gauss-Newton step on the axis (forward differences; the profile held fixed).
    Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
    Vector6d jtr = Vector6d::Zero();
    std::vector<Eigen::Matrix<double, 6, 1>> jac(m);
    std::vector<double> hd(m), rd(m);
    const double deltas[6] = { 1e-4, 1e-4, 1e-5, 1e-5, 1e-6, 1e-6 };
    for (int c = 0; c < 6; ++c)
    {
      Vector6d q = p;
      q[c] += deltas[c];
      coordinates(q, hd, rd);
      for (std::size_t j = 0; j < m; ++j)
      {
        jac[j][c] = ((rd[j] - profileAt(hd[j])) - residual[j]) / deltas[c];
      }
    }
    for (std::size_t j = 0; j < m; ++j)
    {
      if (weight[j] > 0.0)
      {
        jtj.noalias() += weight[j] * jac[j] * jac[j].transpose();
        jtr.noalias() += weight[j] * jac[j] * residual[j];
      }
    }
    jtj.diagonal() += Vector6d::Constant(1e-9 * (jtj.trace() / 6.0 + 1e-12));
    const Vector6d delta = jtj.ldlt().solve(-jtr);
    if (!delta.allFinite())
    {
      return axis;
    }
    p += delta;
    coordinates(p, h, rho);
    if (delta.head<2>().norm() < 1e-4 * minSpacing && delta.segment<2>(2).norm() < 1e-6 &&
      iteration >= 3)
    {
      break;
    }
  }
  geometry(p, axis.A, axis.Direction, axis.Bend);
  axis.Points = static_cast<int>(m);
  axis.Inliers =
    static_cast<int>(std::count_if(weight.begin(), weight.end(), [](double w) { return w > 0.0; }));
  const double medianRadius = Median(rho);
  axis.Ok = p.allFinite() && axis.Inliers >= 0.5 * m && p.head<2>().norm() <= 0.5 * medianRadius &&
    axis.Direction.dot(a0) >= std::cos(M_PI / 6.0) && axis.Bend.norm() * medianRadius < 1.0;
  return axis;
}

struct EndNodes
{
  std::int32_t Start = -1;
  std::int32_t End = -1;
};

} // namespace

// -----------------------------------------------------------------------------------------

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
    out[i] = inside[i] ? kInfinity : 0.0f;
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
        SquaredDistance1D(f.data(), d.data(), n, h2[axis], v.data(), z.data());
        for (int q = 0; q < n; ++q)
        {
          out[base + q * stride[axis]] = d[q];
        }
      }
    }
  }
  return out;
}

template <typename T>
CenterlineResult ComputeCenterline(
  const VolumeGrid& grid, const T* scalars, const CenterlineOptions& options)
{
  // ---- Validate.
  for (int a = 0; a < 3; ++a)
  {
    if (grid.Dimensions[a] < 3)
    {
      std::ostringstream msg;
      msg << "Colon centerline: the volume is too small (" << grid.Dimensions[0] << " x "
          << grid.Dimensions[1] << " x " << grid.Dimensions[2]
          << " voxels); it needs at least 3 voxels along every axis. "
          << "Give a 3-D CT volume that contains the colon segment.";
      throw std::invalid_argument(msg.str());
    }
    if (!(grid.Spacing[a] > 0.0) || !std::isfinite(grid.Spacing[a]) ||
      !std::isfinite(grid.Origin[a]))
    {
      throw std::invalid_argument(
        "Colon centerline: the volume's spacing must be positive and finite and "
        "its origin finite; fix the image's spacing/origin.");
    }
  }
  if (scalars == nullptr)
  {
    throw std::invalid_argument(
      "Colon centerline: the volume has no scalar values; select the CT array (HU).");
  }
  if (!(options.SampleSpacing > 0.0) || !std::isfinite(options.SampleSpacing))
  {
    throw std::invalid_argument(
      "Colon centerline: the sample spacing must be a positive number of mm.");
  }
  if (!(options.CostExponent > 0.0) || !(options.CostEpsilon > 0.0))
  {
    throw std::invalid_argument(
      "Colon centerline: the cost exponent and epsilon must be positive.");
  }
  if (options.StartPoint.has_value() != options.EndPoint.has_value())
  {
    throw std::invalid_argument(
      "Colon centerline: give both end points (start and end) or neither.");
  }
  if (!std::isfinite(options.Isovalue))
  {
    throw std::invalid_argument("Colon centerline: the isovalue must be a finite number (HU).");
  }

  CenterlineResult result;
  const ProgressReporter progress(options.Progress);
  const int threads = ThreadCount(options.NumberOfThreads);
  const double minSpacing = std::min({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
  const double maxSpacing = std::max({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
  const std::int64_t totalVoxels =
    static_cast<std::int64_t>(grid.Dimensions[0]) * grid.Dimensions[1] * grid.Dimensions[2];

  try
  {
    // ---- Mask and components.
    auto start = Clock::now();
    progress.Report(0.0);
    VoxelComponents air;
    air.SetNumberOfThreads(threads);
    const bool labelled = air.LabelBelow(scalars, grid.Dimensions, options.Isovalue,
      [&options](double fraction)
      { return !options.Progress || options.Progress(0.2 * fraction); });
    if (!labelled)
    {
      throw AbortRequested();
    }
    if (air.NumberOfVoxelsBelow() == 0)
    {
      std::ostringstream msg;
      msg << "Colon centerline: no voxel is below the isovalue " << options.Isovalue
          << " HU, so there is no air (lumen) in the volume. Check that the selected array is in "
             "Hounsfield units and that the isovalue lies between air (about -1000 HU) and tissue.";
      throw std::invalid_argument(msg.str());
    }
    if (air.NumberOfVoxelsBelow() == totalVoxels)
    {
      std::ostringstream msg;
      msg << "Colon centerline: every voxel is below the isovalue " << options.Isovalue
          << " HU, so there is no wall. Check the isovalue and that the array is in Hounsfield "
             "units.";
      throw std::invalid_argument(msg.str());
    }
    result.NumberOfAirComponents = air.NumberOfComponents();

    auto worldToVoxel = [&](const Eigen::Vector3d& p, const char* what)
    {
      std::array<int, 3> v;
      for (int a = 0; a < 3; ++a)
      {
        const double u = (p[a] - grid.Origin[a]) / grid.Spacing[a];
        if (!std::isfinite(u) || u < -0.5 || u > grid.Dimensions[a] - 0.5)
        {
          std::ostringstream msg;
          Eigen::Vector3d lo, hi;
          for (int b = 0; b < 3; ++b)
          {
            lo[b] = grid.Origin[b];
            hi[b] = grid.Origin[b] + (grid.Dimensions[b] - 1) * grid.Spacing[b];
          }
          msg << "Colon centerline: the " << what << " " << FormatPoint(p)
              << " lies outside the volume, whose "
              << "voxel centres span " << FormatPoint(lo) << " to " << FormatPoint(hi)
              << " mm. Place it inside the lumen, in the volume's world coordinates.";
          throw std::invalid_argument(msg.str());
        }
        v[a] = std::min(grid.Dimensions[a] - 1, std::max(0, static_cast<int>(std::lround(u))));
      }
      return v;
    };
    auto voxelValue = [&](const std::array<int, 3>& v)
    {
      return static_cast<double>(scalars[v[0] +
        static_cast<std::int64_t>(grid.Dimensions[0]) *
          (v[1] + static_cast<std::int64_t>(grid.Dimensions[1]) * v[2])]);
    };

    // The lumen: the rule shared with the lumen-surface filter (VoxelComponents.h); a user
    // point stands for the air voxel nearest to it within two voxels.
    const Eigen::Vector3d* userPoint = options.Seed ? &*options.Seed
      : options.StartPoint                          ? &*options.StartPoint
                                                    : nullptr;
    const char* userPointName = options.Seed ? "seed point" : "start point";
    std::optional<LumenSeed> seed;
    if (userPoint)
    {
      seed = LumenSeed{ worldToVoxel(*userPoint, userPointName), 2, grid.Spacing };
    }
    std::string whyNot;
    const int lumen = SelectLumenComponent(air, seed, &whyNot);
    if (lumen < 0)
    {
      std::ostringstream msg;
      msg << "Colon centerline: ";
      if (seed)
      {
        msg << "the " << userPointName << " " << FormatPoint(*userPoint)
            << " mm picks the lumen component; its voxel holds " << voxelValue(seed->Voxel)
            << " HU (isovalue " << options.Isovalue << " HU): ";
      }
      msg << whyNot;
      throw std::invalid_argument(msg.str());
    }
    result.LumenVoxels = air.Size(lumen);
    if (result.LumenVoxels < 27)
    {
      std::ostringstream msg;
      msg << "Colon centerline: the lumen component has only " << result.LumenVoxels
          << " voxels, too few for a centerline. Check the isovalue and the seed point.";
      throw std::invalid_argument(msg.str());
    }
    result.StageSeconds[0] = SecondsSince(start);

    // ---- Distance transform and graph.
    start = Clock::now();
    const LumenGraph g = BuildLumenGraph(air, lumen, grid, threads, progress);
    result.StageSeconds[1] = SecondsSince(start);

    // ---- End points and minimal path.
    start = Clock::now();
    const std::int64_t nodes = g.Nodes();
    std::vector<float> geodesicCost(nodes, 1.0f), centralCost(nodes);
    const double dMax = std::max(1e-9, static_cast<double>(g.DMax));
    for (std::int64_t i = 0; i < nodes; ++i)
    {
      centralCost[i] = static_cast<float>(
        1.0 / (options.CostEpsilon + std::pow(g.D[i] / dMax, options.CostExponent)));
    }
    auto snapToLumen = [&](const Eigen::Vector3d& p, const char* what)
    {
      const auto v = worldToVoxel(p, what);
      std::int32_t best = -1;
      double bestDistance = std::numeric_limits<double>::infinity();
      for (int dz = -2; dz <= 2; ++dz)
      {
        for (int dy = -2; dy <= 2; ++dy)
        {
          for (int dx = -2; dx <= 2; ++dx)
          {
            const std::int32_t node = g.NodeAt(v[0] + dx, v[1] + dy, v[2] + dz);
            const double d =
              std::hypot(dx * grid.Spacing[0], dy * grid.Spacing[1], dz * grid.Spacing[2]);
            if (node >= 0 && d < bestDistance)
            {
              bestDistance = d;
              best = node;
            }
          }
        }
      }
      if (best < 0)
      {
        std::ostringstream msg;
        msg << "Colon centerline: the " << what << " " << FormatPoint(p)
            << (voxelValue(v) < options.Isovalue ? " lies in air that is not connected to the lumen"
                                                 : " lies in tissue (not below the isovalue)")
            << "; the path cannot reach it. Place both end points inside the same air-filled lumen"
            << (options.Seed ? " as the seed point." : ".");
        throw std::invalid_argument(msg.str());
      }
      return best;
    };

    EndNodes ends;
    std::vector<float> dist;
    std::vector<std::int32_t> parent;
    if (options.StartPoint)
    {
      ends.Start = snapToLumen(*options.StartPoint, "start point");
      ends.End = snapToLumen(*options.EndPoint, "end point");
      result.EndPointMethod = "user";
    }
    else
    {
      const auto patches = FacePatches(g, grid);
      if (patches.size() >= 2)
      {
        ends.Start = patches[0].second;
        ends.End = patches[1].second;
        result.EndPointMethod = "faces";
      }
      else if (patches.size() == 1)
      {
        ends.Start = patches[0].second;
        ShortestPaths(g, ends.Start, -1, geodesicCost, dist, parent, progress, 0.5, 0.6);
        ends.End = CapCentre(g, dist, static_cast<float>(minSpacing));
        result.EndPointMethod = "faces+farthest";
      }
      else
      {
        const std::int32_t centre =
          static_cast<std::int32_t>(std::max_element(g.D.begin(), g.D.end()) - g.D.begin());
        ShortestPaths(g, centre, -1, geodesicCost, dist, parent, progress, 0.5, 0.55);
        ends.Start = CapCentre(g, dist, static_cast<float>(minSpacing));
        ShortestPaths(g, ends.Start, -1, geodesicCost, dist, parent, progress, 0.55, 0.6);
        ends.End = CapCentre(g, dist, static_cast<float>(minSpacing));
        result.EndPointMethod = "farthest";
      }
    }
    if (ends.Start == ends.End)
    {
      throw std::invalid_argument(
        "Colon centerline: the two end points fall on the same voxel; give end points "
        "at the two ends of the colon segment.");
    }
    ShortestPaths(g, ends.Start, ends.End, centralCost, dist, parent, progress, 0.6, 0.8);
    if (!(dist[ends.End] < kInfinity))
    {
      throw std::invalid_argument(
        "Colon centerline: no path through the lumen connects the end points; place "
        "them in the same air-filled lumen.");
    }
    const std::vector<std::int32_t> pathNodes = TracePath(parent, ends.Start, ends.End);
    std::vector<float>().swap(dist);
    std::vector<std::int32_t>().swap(parent);

    auto nodeWorld = [&](std::int32_t node)
    {
      const auto v = g.VolumeIndex(node);
      return Eigen::Vector3d(grid.Origin[0] + v[0] * grid.Spacing[0],
        grid.Origin[1] + v[1] * grid.Spacing[1], grid.Origin[2] + v[2] * grid.Spacing[2]);
    };
    result.RawPath.reserve(pathNodes.size());
    for (std::int32_t node : pathNodes)
    {
      result.RawPath.push_back(nodeWorld(node));
    }
    const double rawLength = CumulativeArcLength(result.RawPath).back();
    if (result.RawPath.size() < 2 || rawLength < 2.0 * options.SampleSpacing)
    {
      std::ostringstream msg;
      msg << "Colon centerline: the path between the end points is only " << rawLength
          << " mm long, too short for samples every " << options.SampleSpacing
          << " mm. Give end points farther apart or a smaller sample spacing.";
      throw std::invalid_argument(msg.str());
    }
    result.StageSeconds[2] = SecondsSince(start);
    progress.Report(0.8);

    // ---- Smoothing, recentring, resampling, radius, frames.
    start = Clock::now();
    std::vector<double> pathRadii;
    pathRadii.reserve(pathNodes.size());
    for (std::int32_t node : pathNodes)
    {
      pathRadii.push_back(g.D[node]);
    }
    const double medianRadius = Median(pathRadii);
    const double sigma = options.SmoothingSigma > 0.0
      ? options.SmoothingSigma
      : std::max(2.0 * maxSpacing, 0.25 * medianRadius);
    const double tangentSigma = std::max(sigma, 0.75 * medianRadius);
    std::vector<Eigen::Vector3d> path = SmoothPath(result.RawPath, sigma);
    path = RemoveDuplicates(path, 1e-6 * minSpacing);
    if (path.size() < 2)
    {
      throw std::invalid_argument(
        "Colon centerline: the smoothed path collapsed to a point; give end points "
        "farther apart or a smaller smoothing sigma.");
    }
    path = ResampleUniform(path, options.SampleSpacing);
    progress.Report(0.85);

    const ScalarSampler<T> sampler(grid, scalars);
    const double rayStep = 0.5 * minSpacing;
    const double rayMax = 3.0 * dMax + 4.0 * maxSpacing;
    // The final smoothing of each recentring pass. Local quadratic regression leaves circular
    // arcs unbiased to (sigma^4 / 8 R_b^3: 0.01 mm for half an 11 mm radius on a 22 mm bend),
    // and a window of half a lumen radius keeps the line's curvature free of the kinks that
    // per-sample circle centres, a few tenths of a mm apart, put in a narrower one (with a
    // 1 mm window, the turn rate jumped to 1.5 times the true curvature at folds and polyps,
    // and where the bend radius drops below the lumen radius the normal planes of the line
    // cross inside the lumen, which folds a flattened sheet over).
    const double finalSigma = std::max({ options.SampleSpacing, maxSpacing, 0.5 * medianRadius });
    // Samples within one radius of an end take the axis fitted in 3-D over the last two radii.
    const double endWindow = 2.0 * medianRadius;
    // One recentring pass: fits a circle in each sample's normal plane (samples whose rays
    // cover less than minCoverage of the circle keep none), then an axis at each end.
    auto recentre = [&](double minCoverage, double progressLo, double progressHi)
    {
      constexpr int rays = 72;
      // Planes from a strongly smoothed path: a plane tilted by e on a fold's flank moves the
      // fitted centre by about r e times the flank's slope (up to ~1.5), which tilts the next
      // tangent further. Tangents over a window wider than a fold break that feedback; a
      // local quadratic fit over a symmetric window still gives exact tangent directions on
      // circular bends, however tight.
      const std::vector<Eigen::Vector3d> tangents =
        PolylineTangents(SmoothPath(path, tangentSigma));
      std::vector<Eigen::Vector3d> moved = path;
      std::vector<double> weight(path.size(), 0.0);
      std::vector<Eigen::Vector2d> wall;
      wall.reserve(rays);
      int count = 0;
      for (std::size_t i = 0; i < path.size(); ++i)
      {
        if (i % 32 == 0)
        {
          progress.Report(
            progressLo + (progressHi - progressLo) * static_cast<double>(i) / path.size());
        }
        double value;
        if (!sampler.Sample(path[i], value) || !(value < options.Isovalue))
        {
          continue;
        }
        const Eigen::Vector3d e1 = Perpendicular(tangents[i]);
        const Eigen::Vector3d e2 = tangents[i].cross(e1);
        wall.clear();
        double largestGap = 0.0, firstAngle = -1.0, lastAngle = 0.0;
        for (int k = 0; k < rays; ++k)
        {
          const double a = 2.0 * M_PI * k / rays;
          const Eigen::Vector3d u = std::cos(a) * e1 + std::sin(a) * e2;
          const double t = sampler.WallDistance(path[i], u, options.Isovalue, 0.0, rayMax, rayStep);
          if (std::isfinite(t))
          {
            wall.emplace_back(t * std::cos(a), t * std::sin(a));
            if (firstAngle < 0.0)
            {
              firstAngle = a;
            }
            else
            {
              largestGap = std::max(largestGap, a - lastAngle);
            }
            lastAngle = a;
          }
        }
        largestGap = std::max(largestGap, firstAngle + 2.0 * M_PI - lastAngle);
        // Near the volume's faces some rays leave it; a circle fitted to part of the wall
        // cannot tell a fold's flank from the wall, so only (nearly) full circles count.
        if (wall.size() < minCoverage * rays || largestGap > M_PI)
        {
          continue;
        }
        const CircleFit fit = RobustCircleFit(wall, 0.1 * minSpacing);
        if (!fit.Ok || fit.Inliers < 0.25 * rays || fit.Inliers < 0.5 * wall.size() ||
          fit.Centre.norm() > 0.5 * fit.Radius)
        {
          continue;
        }
        moved[i] = path[i] + fit.Centre.x() * e1 + fit.Centre.y() * e2;
        weight[i] = 1.0;
        ++count;
      }
      // Ends: near an end the tangent (so the planes' tilt) is least certain and, where the
      // lumen leaves the volume, the circles are cut off; the axis fitted in 3-D over the
      // last two radii replaces the circles of the samples within one radius of the end.
      const std::vector<double> arc = CumulativeArcLength(path);
      const double window = std::min(endWindow, 0.5 * arc.back());
      for (const bool atStart : { true, false })
      {
        const EndAxis axis = FitEndAxis(
          sampler, path, tangents, atStart, window, options.Isovalue, rayMax, rayStep, minSpacing);
        if (!axis.Ok)
        {
          continue;
        }
        for (std::size_t k = 0; k < path.size(); ++k)
        {
          const std::size_t i = atStart ? k : path.size() - 1 - k;
          if ((atStart ? arc[i] : arc.back() - arc[i]) > 0.5 * window)
          {
            break;
          }
          count += weight[i] > 0.0 ? 0 : 1;
          moved[i] = axis.Nearest(path[i]);
          weight[i] = 1.0;
        }
      }
      if (count < 4)
      {
        return 0; // nothing to trust: keep the smoothed minimal path
      }
      moved = CarryDisplacement(path, moved, weight, arc, finalSigma);
      path = SmoothPath(moved, arc, std::vector<double>(moved.size(), 1.0), finalSigma);
      path = RemoveDuplicates(path, 1e-6 * minSpacing);
      if (path.size() < 2)
      {
        throw std::invalid_argument(
          "Colon centerline: the recentred path collapsed to a point; turn recentring off.");
      }
      path = ResampleUniform(path, options.SampleSpacing);
      return count;
    };
    // Face ends: the most interior voxel of an oblique crossing sits off the axis; continue
    // the path along its end tangent onto the face instead.
    auto extendToFaces = [&]()
    {
      if (result.EndPointMethod != "faces" && result.EndPointMethod != "faces+farthest")
      {
        return;
      }
      const double reach = std::max(2.0 * maxSpacing, 0.5 * medianRadius);
      const std::size_t before = path.size();
      ExtendToFace(path, true, grid, reach);
      if (result.EndPointMethod == "faces")
      {
        ExtendToFace(path, false, grid, reach);
      }
      if (path.size() != before)
      {
        path = RemoveDuplicates(path, 1e-6 * minSpacing);
        path = ResampleUniform(path, options.SampleSpacing);
      }
    };

    if (options.Recenter && path.size() >= 3)
    {
      // Up to three passes, each with the tangents of the previous pass's path (a tilted
      // plane also cuts a fold's flank asymmetrically), until the path moves less than a
      // tenth of a voxel.
      for (int pass = 0; pass < 3; ++pass)
      {
        const std::vector<Eigen::Vector3d> before = path;
        result.RecenteredSamples = recentre(0.9, 0.85 + 0.026 * pass, 0.876 + 0.026 * pass);
        extendToFaces();
        if (result.RecenteredSamples == 0 || LargestDeviation(path, before) < 0.1 * minSpacing)
        {
          break;
        }
      }
    }
    extendToFaces();
    progress.Report(0.93);

    // Radius: nearest wall point in 3-D. The march may start just short of the distance the
    // EDT guarantees is free of tissue.
    const std::vector<Eigen::Vector3d> directions = FibonacciDirections(256);
    const double cellDiagonal = std::sqrt(grid.Spacing[0] * grid.Spacing[0] +
      grid.Spacing[1] * grid.Spacing[1] + grid.Spacing[2] * grid.Spacing[2]);
    result.Radius.resize(path.size());
    for (std::size_t i = 0; i < path.size(); ++i)
    {
      double tStart = 0.0;
      std::array<int, 3> v;
      bool inside = true;
      for (int a = 0; a < 3; ++a)
      {
        const double u = (path[i][a] - grid.Origin[a]) / grid.Spacing[a];
        v[a] = static_cast<int>(std::lround(u));
        inside = inside && v[a] >= 0 && v[a] < grid.Dimensions[a];
      }
      if (inside)
      {
        const std::int32_t node = g.NodeAt(v[0], v[1], v[2]);
        if (node >= 0)
        {
          const double offset = (path[i] - nodeWorld(node)).norm();
          tStart = std::max(0.0, g.D[node] - offset - cellDiagonal);
        }
      }
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& u : directions)
      {
        nearest = std::min(nearest,
          sampler.WallDistance(
            path[i], u, options.Isovalue, tStart, std::min(rayMax, nearest), rayStep));
      }
      result.Radius[i] = std::isfinite(nearest) ? nearest : 0.0;
    }

    result.Points = path;
    result.ArcLength = CumulativeArcLength(path);
    result.Frames = RotationMinimizingFrames(path, options.InitialNormal);
    result.StageSeconds[3] = SecondsSince(start);
    progress.Report(1.0);
  }
  catch (const AbortRequested&)
  {
    CenterlineResult aborted;
    aborted.Aborted = true;
    return aborted;
  }
  return result;
}

template CenterlineResult ComputeCenterline<float>(
  const VolumeGrid&, const float*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<double>(
  const VolumeGrid&, const double*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<std::int16_t>(
  const VolumeGrid&, const std::int16_t*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<std::uint16_t>(
  const VolumeGrid&, const std::uint16_t*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<std::int32_t>(
  const VolumeGrid&, const std::int32_t*, const CenterlineOptions&);

} // namespace foldremoval
