#include "TaggedFluid.h"

#include "VoxelComponents.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace foldremoval
{

namespace
{

/// The median of the values counted in 1-HU bins from `low`.
double HistogramMedian(const std::vector<std::int64_t>& bins, double low)
{
  std::int64_t total = 0;
  for (std::int64_t c : bins)
  {
    total += c;
  }
  if (total == 0)
  {
    return low;
  }
  std::int64_t seen = 0;
  for (std::size_t b = 0; b < bins.size(); ++b)
  {
    seen += bins[b];
    if (2 * seen >= total)
    {
      return low + static_cast<double>(b) + 0.5;
    }
  }
  return low + static_cast<double>(bins.size());
}

struct Grid
{
  int N[3];
  std::int64_t Stride[3];

  explicit Grid(const std::array<int, 3>& dims)
    : N{ dims[0], dims[1], dims[2] }
    , Stride{ 1, std::int64_t(dims[0]), std::int64_t(dims[0]) * dims[1] }
  {
  }
  void Coordinates(std::int64_t v, int ijk[3]) const
  {
    ijk[0] = static_cast<int>(v % this->N[0]);
    ijk[1] = static_cast<int>((v / this->N[0]) % this->N[1]);
    ijk[2] = static_cast<int>(v / this->Stride[2]);
  }
};

/// Step 1: fluid voxels near the lumen's air, then everything face-connected to them.
void FloodConnectedFluid(const float* values, const Grid& grid, double threshold,
  std::vector<std::uint8_t>& mask, TaggedFluidSummary& summary)
{
  const std::int64_t n = grid.Stride[2] * grid.N[2];
  std::vector<std::int64_t> queue;
  int ijk[3];
  for (std::int64_t v = 0; v < n; ++v)
  {
    if (!(values[v] >= threshold) || mask[v] != OtherVoxel)
    {
      continue;
    }
    grid.Coordinates(v, ijk);
    bool seed = false;
    for (int a = 0; a < 3 && !seed; ++a)
    {
      for (int side = -1; side <= 1 && !seed; side += 2)
      {
        for (int d = 1; d <= FluidReachVoxels; ++d)
        {
          const int c = ijk[a] + side * d;
          if (c < 0 || c >= grid.N[a])
          {
            break;
          }
          if (mask[v + side * d * grid.Stride[a]] == LumenAirVoxel)
          {
            seed = true;
            break;
          }
        }
      }
    }
    if (seed)
    {
      mask[v] = LumenFluidVoxel;
      queue.push_back(v);
    }
  }
  while (!queue.empty())
  {
    const std::int64_t v = queue.back();
    queue.pop_back();
    ++summary.FluidVoxels;
    grid.Coordinates(v, ijk);
    for (int a = 0; a < 3; ++a)
    {
      summary.Extent[2 * a] = std::min(summary.Extent[2 * a], ijk[a]);
      summary.Extent[2 * a + 1] = std::max(summary.Extent[2 * a + 1], ijk[a]);
      for (int side = -1; side <= 1; side += 2)
      {
        const int c = ijk[a] + side;
        if (c < 0 || c >= grid.N[a])
        {
          continue;
        }
        const std::int64_t w = v + side * grid.Stride[a];
        if (mask[w] == OtherVoxel && values[w] >= threshold)
        {
          mask[w] = LumenFluidVoxel;
          queue.push_back(w);
        }
      }
    }
  }
} // FloodConnectedFluid

/// Step 2: the tissue value (median of [isoValue, threshold)) and the fluid's (median of the
/// connected fluid's interior, whose six face neighbours are fluid too, so that the
/// partial-volume voxels at its wall and level do not pull it down; of all of it when it has
/// no interior).
void EstimateValues(const float* values, const Grid& grid, double isoValue, double threshold,
  const std::vector<std::uint8_t>& mask, TaggedFluidSummary& summary)
{
  const std::int64_t n = grid.Stride[2] * grid.N[2];
  const double fluidLow = threshold;
  std::vector<std::int64_t> tissue(static_cast<std::size_t>(std::ceil(threshold - isoValue)) + 1);
  std::vector<std::int64_t> fluid(6000), interior(6000);
  int ijk[3];
  for (std::int64_t v = 0; v < n; ++v)
  {
    const double x = values[v];
    if (mask[v] == LumenFluidVoxel)
    {
      const std::size_t bin =
        std::min<std::size_t>(static_cast<std::size_t>(x - fluidLow), fluid.size() - 1);
      fluid[bin]++;
      grid.Coordinates(v, ijk);
      bool inside = true;
      for (int a = 0; a < 3 && inside; ++a)
      {
        inside = ijk[a] > 0 && ijk[a] < grid.N[a] - 1 &&
          mask[v - grid.Stride[a]] == LumenFluidVoxel &&
          mask[v + grid.Stride[a]] == LumenFluidVoxel;
      }
      interior[bin] += inside ? 1 : 0;
    }
    else if (x >= isoValue && x < threshold)
    {
      tissue[std::min<std::size_t>(static_cast<std::size_t>(x - isoValue), tissue.size() - 1)]++;
    }
  }
  summary.TissueHU = HistogramMedian(tissue, isoValue);
  std::int64_t interiorVoxels = 0;
  for (std::int64_t c : interior)
  {
    interiorVoxels += c;
  }
  summary.FluidHU = HistogramMedian(interiorVoxels > 0 ? interior : fluid, fluidLow);
} // EstimateValues

/// Step 3: the level band between the lumen's air and its fluid.
void MarkLevelBand(const float* values, const Grid& grid, double isoValue,
  std::vector<std::uint8_t>& mask, TaggedFluidSummary& summary)
{
  if (summary.FluidVoxels == 0)
  {
    return;
  }
  const double mid = 0.5 * (summary.TissueHU + summary.FluidHU);
  const double airish = 0.5 * (isoValue + summary.TissueHU);
  const auto deepFluid = [&](std::int64_t w)
  { return mask[w] == LumenFluidVoxel && values[w] > mid; };
  // Air, or a voxel more air than tissue next to it (where the level meets the wall, the
  // voxels above and below the band hold some of the wall too).
  const auto airSide = [&](std::int64_t w, const int at[3])
  {
    if (mask[w] == LumenAirVoxel || mask[w] == LevelBandVoxel)
    {
      return true;
    }
    if (!(values[w] >= isoValue && values[w] < airish))
    {
      return false;
    }
    for (int a = 0; a < 3; ++a)
    {
      for (int side = -1; side <= 1; side += 2)
      {
        const int c = at[a] + side;
        if (c >= 0 && c < grid.N[a] &&
          (mask[w + side * grid.Stride[a]] == LumenAirVoxel ||
            mask[w + side * grid.Stride[a]] == LevelBandVoxel))
        {
          return true;
        }
      }
    }
    return false;
  };
  // The nearest air (1) or deep fluid (2) voxel along one direction, and its distance.
  const auto nearest = [&](std::int64_t v, const int ijk[3], int a, int side, int* distance)
  {
    for (int d = 1; d <= LevelBandVoxels + 1; ++d)
    {
      const int c = ijk[a] + side * d;
      if (c < 0 || c >= grid.N[a])
      {
        return 0;
      }
      const std::int64_t w = v + side * d * grid.Stride[a];
      int at[3] = { ijk[0], ijk[1], ijk[2] };
      at[a] = c;
      if (airSide(w, at))
      {
        *distance = d;
        return 1;
      }
      if (mask[w] == LumenFluidVoxel)
      {
        *distance = d;
        return 2;
      }
    }
    return 0;
  };
  const std::array<int, 6> fluidExtent = summary.Extent;
  std::vector<std::int64_t> band;
  int ijk[3];

  for (int k = std::max(0, fluidExtent[4] - LevelBandVoxels);
       k <= std::min(grid.N[2] - 1, fluidExtent[5] + LevelBandVoxels); ++k)
  {
    for (int j = std::max(0, fluidExtent[2] - LevelBandVoxels);
         j <= std::min(grid.N[1] - 1, fluidExtent[3] + LevelBandVoxels); ++j)
    {
      for (int i = std::max(0, fluidExtent[0] - LevelBandVoxels);
           i <= std::min(grid.N[0] - 1, fluidExtent[1] + LevelBandVoxels); ++i)
      {
        const std::int64_t v = i + j * grid.Stride[1] + k * grid.Stride[2];
        if (mask[v] == LumenAirVoxel || mask[v] == LevelBandVoxel || deepFluid(v) ||
          !(values[v] >= isoValue))
        {
          continue;
        }
        ijk[0] = i;
        ijk[1] = j;
        ijk[2] = k;
        for (int a = 0; a < 3; ++a)
        {
          int d1 = 0, d2 = 0;
          const int before = nearest(v, ijk, a, -1, &d1);
          const int after = nearest(v, ijk, a, 1, &d2);
          if (before + after == 3 && d1 + d2 <= LevelBandVoxels + 1)
          {
            band.push_back(v);
            break;
          }
        }
      }
    }
  }
  for (std::int64_t v : band)
  {
    mask[v] = LevelBandVoxel;
    grid.Coordinates(v, ijk);
    for (int a = 0; a < 3; ++a)
    {
      summary.Extent[2 * a] = std::min(summary.Extent[2 * a], ijk[a]);
      summary.Extent[2 * a + 1] = std::max(summary.Extent[2 * a + 1], ijk[a]);
    }
  }
  summary.BandVoxels = static_cast<std::int64_t>(band.size());
} // MarkLevelBand

} // namespace

TaggedFluidSummary MarkTaggedFluid(const float* values, const std::array<int, 3>& dims,
  double isoValue, double threshold, std::vector<std::uint8_t>& mask)
{
  if (!(threshold > isoValue) || !std::isfinite(threshold) || !std::isfinite(isoValue))
  {
    throw std::invalid_argument("the tagged fluid threshold (" + std::to_string(threshold) +
      ") must be finite and above the isovalue (" + std::to_string(isoValue) +
      "): tagged fluid is about 450 to 950 HU, so about +200 HU separates it from tissue.");
  }
  const Grid grid(dims);
  const std::int64_t n = grid.Stride[2] * dims[2];
  if (static_cast<std::int64_t>(mask.size()) != n || !values)
  {
    throw std::invalid_argument("MarkTaggedFluid: the mask must have one entry per voxel.");
  }
  TaggedFluidSummary summary;
  summary.Extent = { { dims[0], -1, dims[1], -1, dims[2], -1 } };
  FloodConnectedFluid(values, grid, threshold, mask, summary);
  EstimateValues(values, grid, isoValue, threshold, mask, summary);
  MarkLevelBand(values, grid, isoValue, mask, summary);
  return summary;
}

std::int64_t FillLumenIslands(
  float* field, const std::array<int, 3>& dims, double isoValue, float airValue, int threads)
{
  const std::int64_t n = std::int64_t(dims[0]) * dims[1] * dims[2];
  std::vector<float> negated(static_cast<std::size_t>(n));
  for (std::int64_t v = 0; v < n; ++v)
  {
    negated[v] = -field[v];
  }
  VoxelComponents tissue;
  tissue.SetNumberOfThreads(threads);
  tissue.LabelBelow(negated.data(), dims, -isoValue);
  std::int64_t filled = 0;
  if (tissue.NumberOfComponents() < 2)
  {
    return 0;
  }
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      for (std::int64_t r = tissue.RowBegin(j, k); r < tissue.RowEnd(j, k); ++r)
      {
        if (tissue.ComponentOfRun(r) == 0) // the largest
        {
          continue;
        }
        const VoxelRun& run = tissue.Run(r);
        float* row = field + (std::int64_t(k) * dims[1] + j) * dims[0];
        for (int i = run.Begin; i < run.End; ++i)
        {
          row[i] = airValue;
        }
        filled += run.End - run.Begin;
      }
    }
  }
  return filled;
}

//------------------------------------------------------------------------------
TaggedFluidSummary TaggedFluidAsAir(std::vector<float>& values, const std::array<int, 3>& dims,
  double isoValue, double threshold, float airValue, bool fillIslands)
{
  std::vector<std::uint8_t> mask(values.size(), OtherVoxel);
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    mask[i] = values[i] < isoValue ? LumenAirVoxel : OtherVoxel;
  }
  const TaggedFluidSummary summary =
    MarkTaggedFluid(values.data(), dims, isoValue, threshold, mask);
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    if (mask[i] == LumenFluidVoxel || mask[i] == LevelBandVoxel)
    {
      values[i] = airValue;
    }
  }
  if (fillIslands)
  {
    FillLumenIslands(values.data(), dims, isoValue, airValue);
  }
  return summary;
}

} // namespace foldremoval
