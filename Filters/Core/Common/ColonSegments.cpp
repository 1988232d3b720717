#include "ColonSegments.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace foldremoval
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

/// One occupied block of the coarse grid: its key and the sum of its voxels' positions.
struct Block
{
  std::int64_t Key;
  std::int64_t Count;
  double Sum[3];
};

/// Blocks per axis and the key of block (a, b, c).
struct BlockGrid
{
  std::array<std::int64_t, 3> Size;
  std::int64_t Key(std::int64_t a, std::int64_t b, std::int64_t c) const
  {
    return (c * this->Size[1] + b) * this->Size[0] + a;
  }
};

void ValidateRules(const ColonSegmentRules& rules)
{
  const double values[] = { rules.MinimumVolume, rules.MinimumLength, rules.MinimumRadius,
    rules.MaximumRadius };
  for (const double v : values)
  {
    if (!std::isfinite(v) || v < 0.0)
    {
      throw std::invalid_argument("colon segment rules: the minimum volume, minimum length and "
                                  "minimum and maximum radius must be finite and 0 or more.");
    }
  }
  if (rules.MaximumRadius < rules.MinimumRadius)
  {
    std::ostringstream msg;
    msg << "colon segment rules: the maximum radius " << rules.MaximumRadius
        << " mm is below the minimum radius " << rules.MinimumRadius << " mm; raise it.";
    throw std::invalid_argument(msg.str());
  }
  const double up = std::hypot(rules.Up[0], rules.Up[1], rules.Up[2]);
  if (!std::isfinite(up) || up == 0.0 || !std::isfinite(rules.BlockSize))
  {
    throw std::invalid_argument(
      "colon segment rules: Up must be a finite, non-zero direction and BlockSize finite.");
  }
}

/// Voxel counts and index bounds of every component, in one pass over the runs.
void CountAndBound(const VoxelComponents& components, std::vector<AirComponentShape>& shapes)
{
  const std::array<int, 3>& dims = components.Dimensions();
  for (int c = 0; c < components.NumberOfComponents(); ++c)
  {
    AirComponentShape& s = shapes[c];
    s.Component = c;
    s.Voxels = components.Size(c);
    s.Extent = { { dims[0], -1, dims[1], -1, dims[2], -1 } };
  }
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (std::int64_t r = components.RowBegin(j, k); r < components.RowEnd(j, k); ++r)
      {
        std::array<int, 6>& e = shapes[components.ComponentOfRun(r)].Extent;
        const VoxelRun& run = components.Run(r);
        e[0] = std::min(e[0], run.Begin);
        e[1] = std::max(e[1], run.End - 1);
        e[2] = std::min(e[2], j);
        e[3] = std::max(e[3], j);
        e[4] = std::min(e[4], k);
        e[5] = std::max(e[5], k);
      }
    }
  }
}

/// The occupied blocks of every component in `wanted` (by component), sorted by key.
std::vector<std::vector<Block>> BlocksOf(const VoxelComponents& components,
  const std::vector<bool>& wanted, const std::array<double, 3>& spacing, double blockSize,
  const BlockGrid& grid)
{
  const std::array<int, 3>& dims = components.Dimensions();
  std::vector<std::vector<Block>> blocks(wanted.size());
  const auto blockOf = [&](int index, int axis)
  { return static_cast<std::int64_t>(std::floor(index * spacing[axis] / blockSize)); };
  for (int k = 0; k < dims[2]; ++k)
  {
    const std::int64_t c = blockOf(k, 2);
    for (int j = 0; j < dims[1]; ++j)
    {
      const std::int64_t b = blockOf(j, 1);
      for (std::int64_t r = components.RowBegin(j, k); r < components.RowEnd(j, k); ++r)
      {
        const int component = components.ComponentOfRun(r);
        if (!wanted[component])
        {
          continue;
        }
        const VoxelRun& run = components.Run(r);
        int i = run.Begin;
        while (i < run.End)
        {
          const std::int64_t a = blockOf(i, 0);
          Block block{ grid.Key(a, b, c), 0, { 0.0, 0.0, 0.0 } };
          for (; i < run.End && blockOf(i, 0) == a; ++i)
          {
            ++block.Count;
            block.Sum[0] += i * spacing[0];
          }
          block.Sum[1] = block.Count * j * spacing[1];
          block.Sum[2] = block.Count * k * spacing[2];
          blocks[component].push_back(block);
        }
      }
    }
  }
  for (std::vector<Block>& list : blocks)
  {
    std::sort(
      list.begin(), list.end(), [](const Block& x, const Block& y) { return x.Key < y.Key; });
    std::size_t out = 0;
    for (std::size_t in = 0; in < list.size(); ++in)
    {
      if (out > 0 && list[out - 1].Key == list[in].Key)
      {
        list[out - 1].Count += list[in].Count;
        for (int a = 0; a < 3; ++a)
        {
          list[out - 1].Sum[a] += list[in].Sum[a];
        }
      }
      else
      {
        list[out++] = list[in];
      }
    }
    list.resize(out);
  }
  return blocks;
}

/// The block graph of one component: centroids (grid-relative mm) and 26-neighbour lists.
struct BlockGraph
{
  std::vector<std::array<double, 3>> Centroid;
  std::vector<std::vector<std::pair<int, double>>> Neighbours;
};

BlockGraph GraphOf(const std::vector<Block>& blocks, const BlockGrid& grid)
{
  BlockGraph g;
  const std::size_t n = blocks.size();
  g.Centroid.resize(n);
  g.Neighbours.resize(n);
  for (std::size_t b = 0; b < n; ++b)
  {
    for (int a = 0; a < 3; ++a)
    {
      g.Centroid[b][a] = blocks[b].Sum[a] / static_cast<double>(blocks[b].Count);
    }
  }
  for (std::size_t b = 0; b < n; ++b)
  {
    const std::int64_t key = blocks[b].Key;
    const std::int64_t x = key % grid.Size[0];
    const std::int64_t y = (key / grid.Size[0]) % grid.Size[1];
    const std::int64_t z = key / (grid.Size[0] * grid.Size[1]);
    for (int dz = -1; dz <= 1; ++dz)
    {
      for (int dy = -1; dy <= 1; ++dy)
      {
        for (int dx = -1; dx <= 1; ++dx)
        {
          const std::int64_t nx = x + dx, ny = y + dy, nz = z + dz;
          if ((dx == 0 && dy == 0 && dz == 0) || nx < 0 || ny < 0 || nz < 0 || nx >= grid.Size[0] ||
            ny >= grid.Size[1] || nz >= grid.Size[2])
          {
            continue;
          }
          const std::int64_t other = grid.Key(nx, ny, nz);
          const auto it = std::lower_bound(blocks.begin(), blocks.end(), other,
            [](const Block& blk, std::int64_t k) { return blk.Key < k; });
          if (it == blocks.end() || it->Key != other)
          {
            continue;
          }
          const std::size_t m = static_cast<std::size_t>(it - blocks.begin());
          const auto& p = g.Centroid[b];
          const auto& q = g.Centroid[m];
          g.Neighbours[b].emplace_back(
            static_cast<int>(m), std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
        }
      }
    }
  }
  return g;
}

/// Dijkstra from `source`: every block's geodesic distance (mm) through the blocks.
std::vector<double> Distances(const BlockGraph& g, int source)
{
  std::vector<double> distance(g.Centroid.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  distance[source] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty())
  {
    const auto [d, b] = queue.top();
    queue.pop();
    if (d > distance[b])
    {
      continue;
    }
    for (const auto& [m, w] : g.Neighbours[b])
    {
      if (d + w < distance[m])
      {
        distance[m] = d + w;
        queue.emplace(d + w, m);
      }
    }
  }
  return distance;
}

/// The reachable block of largest distance.
int FarthestBlock(const std::vector<double>& distance)
{
  int farthest = 0;
  for (std::size_t b = 0; b < distance.size(); ++b)
  {
    if (std::isfinite(distance[b]) && distance[b] > distance[farthest])
    {
      farthest = static_cast<int>(b);
    }
  }
  return farthest;
}

/// The voxel-weighted centroid of the blocks whose distance lies in [low, high).
std::array<double, 3> CentroidBetween(
  const std::vector<Block>& blocks, const std::vector<double>& distance, double low, double high)
{
  double sum[3] = { 0.0, 0.0, 0.0 };
  double count = 0.0;
  for (std::size_t b = 0; b < blocks.size(); ++b)
  {
    if (distance[b] >= low && distance[b] < high)
    {
      count += static_cast<double>(blocks[b].Count);
      for (int a = 0; a < 3; ++a)
      {
        sum[a] += blocks[b].Sum[a];
      }
    }
  }
  return { { sum[0] / count, sum[1] / count, sum[2] / count } };
}

using Eigen3 = std::array<double, 3>;

double Distance(const std::array<double, 3>& p, const std::array<double, 3>& q)
{
  return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
}

/**
 * The end of the axis beyond `last` (a skeleton end), `inner` the skeleton point a radius
 * further in: `last` moved outwards along their direction to the farthest block centroid.
 */
Eigen3 ExtendToEnd(const std::vector<Block>& blocks, const Eigen3& last, const Eigen3& inner)
{
  Eigen3 t{ { last[0] - inner[0], last[1] - inner[1], last[2] - inner[2] } };
  const double norm = std::hypot(t[0], t[1], t[2]);
  if (!(norm > 0.0))
  {
    return last;
  }
  double reach = 0.0;
  for (const Block& b : blocks)
  {
    double along = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      along += (b.Sum[a] / static_cast<double>(b.Count) - last[a]) * t[a] / norm;
    }
    reach = std::max(reach, along);
  }
  return { { last[0] + reach * t[0] / norm, last[1] + reach * t[1] / norm,
    last[2] + reach * t[2] / norm } };
}

/**
 * Length, radius and ends of one component from its blocks. A tube's geodesic diameter runs
 * from rim to rim, so the length is that of the level-set skeleton instead: the distances
 * from the diameter's end A binned by block size, and the path through the bins' centroids.
 * Near A and B the level sets are caps around a rim point rather than cross-sections, so the
 * bins within about a radius of either end are left out and the skeleton's ends extended
 * along its direction there to the farthest block: the end of the axis.
 */
void MeasureShape(const std::vector<Block>& blocks, const BlockGrid& grid,
  const std::array<double, 3>& origin, double blockSize, AirComponentShape& shape)
{
  const BlockGraph g = GraphOf(blocks, grid);
  const int a = FarthestBlock(Distances(g, 0));
  std::vector<double> fromA = Distances(g, a);
  const double reach = fromA[FarthestBlock(fromA)];
  const int bins = static_cast<int>(std::floor(reach / blockSize)) + 1;
  std::vector<std::array<double, 4>> centroid(bins, { { 0.0, 0.0, 0.0, 0.0 } });
  for (std::size_t b = 0; b < blocks.size(); ++b)
  {
    if (!std::isfinite(fromA[b]))
    {
      continue;
    }
    std::array<double, 4>& c = centroid[static_cast<int>(std::floor(fromA[b] / blockSize))];
    for (int axis = 0; axis < 3; ++axis)
    {
      c[axis] += blocks[b].Sum[axis];
    }
    c[3] += static_cast<double>(blocks[b].Count);
  }
  // The skeleton: the bins' centroids, without the bins within endWidth of either end, whose
  // level sets are caps around the rim point A (or B) rather than cross-sections.
  const double radiusGuess = std::sqrt(shape.Volume * 1000.0 / (Pi * std::max(reach, blockSize)));
  const double endWidth = std::max(blockSize, std::min(2.0 * radiusGuess, 0.25 * reach));
  std::vector<Eigen3> skeleton;
  for (int bin = 0; bin < bins; ++bin)
  {
    const std::array<double, 4>& c = centroid[bin];
    const double middle = (bin + 0.5) * blockSize;
    if (c[3] > 0.0 && middle >= endWidth && middle <= reach - endWidth)
    {
      skeleton.push_back({ { c[0] / c[3], c[1] / c[3], c[2] / c[3] } });
    }
  }
  if (skeleton.size() < 2)
  {
    // Too short for an axis: the two end regions' centroids.
    skeleton = { CentroidBetween(blocks, fromA, 0.0, 0.5 * reach + 1e-9),
      CentroidBetween(blocks, fromA, 0.5 * reach + 1e-9, std::numeric_limits<double>::infinity()) };
  }
  const std::size_t k =
    std::min(skeleton.size() - 1, std::max<std::size_t>(1, std::lround(endWidth / blockSize)));
  const Eigen3 endA = ExtendToEnd(blocks, skeleton[0], skeleton[k]);
  const Eigen3 endB = ExtendToEnd(blocks, skeleton.back(), skeleton[skeleton.size() - 1 - k]);
  double length = Distance(endA, skeleton.front()) + Distance(endB, skeleton.back());
  for (std::size_t i = 1; i < skeleton.size(); ++i)
  {
    length += Distance(skeleton[i - 1], skeleton[i]);
  }
  shape.Measured = true;
  shape.Length = length;
  shape.Radius = length > 0.0 ? std::sqrt(shape.Volume * 1000.0 / (Pi * length))
                              : std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
  {
    shape.EndA[axis] = origin[axis] + endA[axis];
    shape.EndB[axis] = origin[axis] + endB[axis];
  }
}

std::string Judge(const AirComponentShape& s, const ColonSegmentRules& rules)
{
  std::ostringstream why;
  why.precision(3);
  if (s.OnVolumeEdge)
  {
    why << "touches an edge of the volume's box (air outside the body)";
  }
  else if (s.Volume < rules.MinimumVolume)
  {
    why << "too small: below the minimum volume of " << rules.MinimumVolume << " ml";
  }
  else if (s.Length < rules.MinimumLength)
  {
    why << "too short: " << s.Length << " mm along its axis, below the minimum length of "
        << rules.MinimumLength << " mm";
  }
  else if (s.Radius < rules.MinimumRadius)
  {
    why << "too thin (small bowel, or colon too narrow): radius " << s.Radius
        << " mm, below the minimum radius of " << rules.MinimumRadius << " mm";
  }
  else if (s.Radius > rules.MaximumRadius)
  {
    why << "too wide (lung, stomach): radius " << s.Radius << " mm, above the maximum radius of "
        << rules.MaximumRadius << " mm";
  }
  return why.str();
}

/// The kept components chained into colon order (see the file comment).
std::vector<ColonSegment> ChainSegments(
  std::vector<AirComponentShape>& shapes, const std::array<double, 3>& up)
{
  std::vector<int> kept;
  for (const AirComponentShape& s : shapes)
  {
    if (s.Exclusion.empty())
    {
      kept.push_back(s.Component);
    }
  }
  std::vector<ColonSegment> order;
  if (kept.empty())
  {
    return order;
  }
  const auto height = [&up](const std::array<double, 3>& p)
  { return p[0] * up[0] + p[1] * up[1] + p[2] * up[2]; };
  // The first: the lowest end of all (ties to the larger component, met first).
  int first = -1;
  bool firstFromA = true;
  double lowest = std::numeric_limits<double>::infinity();
  for (const int c : kept)
  {
    for (const bool fromA : { true, false })
    {
      const double h = height(fromA ? shapes[c].EndA : shapes[c].EndB);
      if (h < lowest)
      {
        lowest = h;
        first = c;
        firstFromA = fromA;
      }
    }
  }
  std::vector<bool> used(shapes.size(), false);
  int current = first;
  bool entryIsA = firstFromA;
  double gap = 0.0;
  while (current >= 0)
  {
    const AirComponentShape& s = shapes[current];
    ColonSegment segment;
    segment.Component = current;
    segment.Entry = entryIsA ? s.EndA : s.EndB;
    segment.Exit = entryIsA ? s.EndB : s.EndA;
    segment.GapBefore = gap;
    used[current] = true;
    shapes[current].Segment = static_cast<int>(order.size());
    order.push_back(segment);
    current = -1;
    double nearest = std::numeric_limits<double>::infinity();
    for (const int c : kept)
    {
      if (used[c])
      {
        continue;
      }
      for (const bool fromA : { true, false })
      {
        const double d = Distance(segment.Exit, fromA ? shapes[c].EndA : shapes[c].EndB);
        if (d < nearest)
        {
          nearest = d;
          current = c;
          entryIsA = fromA;
        }
      }
    }
    gap = nearest;
  }
  return order;
}
} // namespace

ColonSegmentClassification ClassifyColonSegments(const VoxelComponents& components,
  const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
  const ColonSegmentRules& rules)
{
  ValidateRules(rules);
  ColonSegmentClassification result;
  const int n = components.NumberOfComponents();
  result.Components.resize(n);
  CountAndBound(components, result.Components);
  const double voxelMl = spacing[0] * spacing[1] * spacing[2] / 1000.0;
  const std::vector<bool> onEdge = components.ComponentsOnVolumeEdges();
  std::vector<bool> measure(n, false);
  for (int c = 0; c < n; ++c)
  {
    AirComponentShape& s = result.Components[c];
    s.Volume = static_cast<double>(s.Voxels) * voxelMl;
    s.OnVolumeEdge = onEdge[c];
    measure[c] = !s.OnVolumeEdge && s.Volume >= rules.MinimumVolume;
  }
  result.BlockSize = rules.BlockSize > 0.0
    ? rules.BlockSize
    : std::max(2.0, 2.0 * std::max({ spacing[0], spacing[1], spacing[2] }));
  const std::array<int, 3>& dims = components.Dimensions();
  BlockGrid grid;
  for (int a = 0; a < 3; ++a)
  {
    grid.Size[a] =
      static_cast<std::int64_t>(std::floor((dims[a] - 1) * spacing[a] / result.BlockSize)) + 1;
  }
  if (std::find(measure.begin(), measure.end(), true) != measure.end())
  {
    const std::vector<std::vector<Block>> blocks =
      BlocksOf(components, measure, spacing, result.BlockSize, grid);
    for (int c = 0; c < n; ++c)
    {
      if (measure[c])
      {
        MeasureShape(blocks[c], grid, origin, result.BlockSize, result.Components[c]);
      }
    }
  }
  for (AirComponentShape& s : result.Components)
  {
    s.Exclusion = Judge(s, rules);
  }
  const double upLength = std::hypot(rules.Up[0], rules.Up[1], rules.Up[2]);
  const std::array<double, 3> up{ { rules.Up[0] / upLength, rules.Up[1] / upLength,
    rules.Up[2] / upLength } };
  result.Segments = ChainSegments(result.Components, up);
  return result;
}

std::string DescribeAirComponents(const ColonSegmentClassification& classification, int maxListed)
{
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  const int n = static_cast<int>(classification.Components.size());
  const int listed = std::min(n, std::max(0, maxListed));
  for (int c = 0; c < listed; ++c)
  {
    const AirComponentShape& s = classification.Components[c];
    const std::array<int, 6>& e = s.Extent;
    out << "#" << c << ": " << s.Volume << " ml, voxels i " << e[0] << ".." << e[1] << " j " << e[2]
        << ".." << e[3] << " k " << e[4] << ".." << e[5];
    if (s.Measured)
    {
      out << ", length " << s.Length << " mm, radius " << s.Radius << " mm";
    }
    if (s.Exclusion.empty())
    {
      out << ": colon segment " << s.Segment;
    }
    else
    {
      out << ": " << s.Exclusion;
    }
    out << "\n";
  }
  if (listed < n)
  {
    double largest = 0.0;
    int kept = 0;
    for (int c = listed; c < n; ++c)
    {
      largest = std::max(largest, classification.Components[c].Volume);
      kept += classification.Components[c].Exclusion.empty() ? 1 : 0;
    }
    out.precision(3);
    out << "and " << (n - listed) << " smaller component(s) of at most " << largest << " ml";
    if (kept > 0)
    {
      out << ", " << kept << " of them colon segments";
    }
    out << "\n";
  }
  return out.str();
}

std::string NoColonSegmentMessage(
  const ColonSegmentClassification& classification, const ColonSegmentRules& rules)
{
  std::ostringstream out;
  if (classification.Components.empty())
  {
    out << "no air component at all: no voxel is below the isovalue. Check the isovalue and "
           "that the values are in Hounsfield units.";
    return out.str();
  }
  out << "no air component is a colon segment (the rules, in order: off the volume box's "
         "edges, at least "
      << rules.MinimumVolume << " ml, at least " << rules.MinimumLength
      << " mm long, radius between " << rules.MinimumRadius << " and " << rules.MaximumRadius
      << " mm). The " << classification.Components.size() << " air component(s), largest first:\n"
      << DescribeAirComponents(classification)
      << "To fix: place a seed point in the colon's air and process that one component (Segments "
         "Largest with Use Seed Point), or relax the rule that excluded the colon (Minimum "
         "Segment Volume, Minimum Segment Length, Minimum/Maximum Segment Radius), or check the "
         "isovalue (the colon's air must be below it and its wall above it).";
  return out.str();
}

} // namespace foldremoval
