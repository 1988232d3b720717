#include "VoxelComponents.h"

#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace foldremoval
{

namespace
{
/// Union-find over run indices: union by size, path halving.
class DisjointSets
{
public:
  explicit DisjointSets(std::int64_t n)
    : Parent(n)
    , SetSize(n, 1)
  {
    std::iota(this->Parent.begin(), this->Parent.end(), std::int64_t(0));
  }

  std::int64_t Find(std::int64_t x)
  {
    while (this->Parent[x] != x)
    {
      this->Parent[x] = this->Parent[this->Parent[x]];
      x = this->Parent[x];
    }
    return x;
  }

  void Unite(std::int64_t a, std::int64_t b)
  {
    a = this->Find(a);
    b = this->Find(b);
    if (a == b)
    {
      return;
    }
    if (this->SetSize[a] < this->SetSize[b])
    {
      std::swap(a, b);
    }
    this->Parent[b] = a;
    this->SetSize[a] += this->SetSize[b];
  }

private:
  std::vector<std::int64_t> Parent;
  std::vector<std::int64_t> SetSize;
};

/// Unites the runs of two rows whose x intervals overlap (both rows sorted by x).
void JoinRows(const std::vector<VoxelRun>& runs, std::int64_t a, std::int64_t aEnd, std::int64_t b,
  std::int64_t bEnd, DisjointSets& sets)
{
  while (a < aEnd && b < bEnd)
  {
    if (runs[a].Begin < runs[b].End && runs[b].Begin < runs[a].End)
    {
      sets.Unite(a, b);
    }
    if (runs[a].End < runs[b].End)
    {
      ++a;
    }
    else
    {
      ++b;
    }
  }
}

/// Runs scanBlock(block) for blocks 0..threads-1, block 0 on the calling thread and each other
/// on a thread of its own. An exception sets stop (so the other blocks stop early); the first
/// one, in block order, is returned once every thread has joined.
std::exception_ptr RunBlocks(
  int threads, const std::function<void(int)>& scanBlock, std::atomic<bool>& stop)
{
  std::vector<std::exception_ptr> failures(threads);
  std::vector<std::thread> workers;
  workers.reserve(threads - 1);
  for (int block = 1; block < threads; ++block)
  {
    workers.emplace_back(
      [&, block]()
      {
        try
        {
          scanBlock(block);
        }
        catch (...)
        {
          failures[block] = std::current_exception();
          stop = true;
        }
      });
  }
  try
  {
    scanBlock(0);
  }
  catch (...)
  {
    failures[0] = std::current_exception();
    stop = true;
  }
  for (auto& worker : workers)
  {
    worker.join();
  }
  for (const auto& failure : failures)
  {
    if (failure)
    {
      return failure;
    }
  }
  return nullptr;
} // RunBlocks

/// Appends the runs of blocks 1..threads-1 (blockRuns[block - 1]) to runs, in row order, and
/// offsets their rows' counts in rowStart (counted within their block) to indices in runs.
void JoinBlocks(std::int64_t rows, int threads, std::vector<std::vector<VoxelRun>>& blockRuns,
  std::vector<VoxelRun>& runs, std::vector<std::int64_t>& rowStart)
{
  for (int block = 1; block < threads; ++block)
  {
    const std::int64_t first = rows * block / threads, last = rows * (block + 1) / threads;
    const std::int64_t offset = static_cast<std::int64_t>(runs.size());
    for (std::int64_t row = first; row < last; ++row)
    {
      rowStart[row + 1] += offset;
    }
    runs.insert(runs.end(), blockRuns[block - 1].begin(), blockRuns[block - 1].end());
    std::vector<VoxelRun>().swap(blockRuns[block - 1]);
  }
} // JoinBlocks

/// Numbers the sets of the runs in the order they are first met, then ranks them by size
/// (largest first, ties in that order): runComponent gets each run's rank, sizes each rank's
/// number of voxels.
void RankComponents(DisjointSets& sets, const std::vector<VoxelRun>& runs,
  std::vector<std::int32_t>& runComponent, std::vector<std::int64_t>& sizes)
{
  const std::int64_t nRuns = static_cast<std::int64_t>(runs.size());
  std::vector<std::int32_t> setOfRoot(nRuns, -1);
  std::vector<std::int64_t> firstOrderSizes;
  runComponent.resize(nRuns);
  for (std::int64_t r = 0; r < nRuns; ++r)
  {
    const std::int64_t root = sets.Find(r);
    if (setOfRoot[root] < 0)
    {
      setOfRoot[root] = static_cast<std::int32_t>(firstOrderSizes.size());
      firstOrderSizes.push_back(0);
    }
    const std::int32_t set = setOfRoot[root];
    runComponent[r] = set;
    firstOrderSizes[set] += runs[r].End - runs[r].Begin;
  }
  std::vector<std::int32_t> order(firstOrderSizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
    [&firstOrderSizes](std::int32_t a, std::int32_t b)
    { return firstOrderSizes[a] > firstOrderSizes[b]; });
  std::vector<std::int32_t> rank(order.size());
  sizes.resize(order.size());
  for (std::size_t c = 0; c < order.size(); ++c)
  {
    rank[order[c]] = static_cast<std::int32_t>(c);
    sizes[c] = firstOrderSizes[order[c]];
  }
  for (auto& component : runComponent)
  {
    component = rank[component];
  }
} // RankComponents
} // namespace

void VoxelComponents::Clear()
{
  this->Runs.clear();
  this->RowStart.assign(1, 0);
  this->RunComponent.clear();
  this->Sizes.clear();
  this->VoxelsBelow = 0;
}

void VoxelComponents::Start(const void* values, const std::array<int, 3>& dims)
{
  if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1)
  {
    throw std::invalid_argument(
      "VoxelComponents: every dimension must be at least 1 voxel; give a non-empty volume.");
  }
  if (!values)
  {
    throw std::invalid_argument("VoxelComponents: no voxel values given.");
  }
  this->Clear();
  this->Dims = dims;
  this->RowStart.assign(static_cast<std::size_t>(dims[1]) * dims[2] + 1, 0);
}

bool VoxelComponents::Scan(const RowScanner& scanRow, const VoxelProgressCallback& progress)
{
  const std::int64_t rows = static_cast<std::int64_t>(this->Dims[1]) * this->Dims[2];
  int threads = this->Threads;
  if (threads == 0)
  {
    threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  threads = static_cast<int>(std::min<std::int64_t>(threads, rows));

  // Each thread scans a contiguous block of rows into its own list (the calling thread's
  // straight into Runs) and stores in RowStart[row + 1] the count so far within its block;
  // the lists are then concatenated in row order and the counts offset.
  std::vector<std::vector<VoxelRun>> blockRuns(threads - 1);
  std::atomic<bool> stop{ false };
  const auto scanBlock = [&](int block)
  {
    std::vector<VoxelRun>& out = block == 0 ? this->Runs : blockRuns[block - 1];
    const std::int64_t first = rows * block / threads, last = rows * (block + 1) / threads;
    // The scan reports the first half of the progress, the joining (Connect) the second.
    const std::int64_t reportEvery = std::max<std::int64_t>(1, (last - first) / 50);
    for (std::int64_t row = first; row < last; ++row)
    {
      if ((row - first) % reportEvery == 0)
      {
        if (block == 0 && progress && !progress(0.5 * (row - first) / (last - first)))
        {
          stop = true;
        }
        if (stop.load(std::memory_order_relaxed))
        {
          return;
        }
      }
      scanRow(row, out);
      this->RowStart[row + 1] = static_cast<std::int64_t>(out.size());
    }
  };
  const std::exception_ptr failure = RunBlocks(threads, scanBlock, stop);
  if (failure)
  {
    this->Clear();
    std::rethrow_exception(failure);
  }
  if (stop)
  {
    this->Clear();
    return false;
  }
  JoinBlocks(rows, threads, blockRuns, this->Runs, this->RowStart);
  return true;
} // VoxelComponents::Scan

bool VoxelComponents::Connect(const VoxelProgressCallback& progress)
{
  const int ny = this->Dims[1], nz = this->Dims[2];
  DisjointSets sets(this->NumberOfRuns());
  const int reportEvery = std::max(1, nz / 25);
  for (int k = 0; k < nz; ++k)
  {
    if (progress && k % reportEvery == 0 && !progress(0.5 + 0.4 * k / nz))
    {
      this->Clear();
      return false;
    }
    for (int j = 0; j < ny; ++j)
    {
      const std::int64_t a = this->RowBegin(j, k), aEnd = this->RowEnd(j, k);
      if (a == aEnd)
      {
        continue;
      }
      if (j > 0)
      {
        JoinRows(this->Runs, a, aEnd, this->RowBegin(j - 1, k), this->RowEnd(j - 1, k), sets);
      }
      if (k > 0)
      {
        JoinRows(this->Runs, a, aEnd, this->RowBegin(j, k - 1), this->RowEnd(j, k - 1), sets);
      }
    }
  }
  RankComponents(sets, this->Runs, this->RunComponent, this->Sizes);
  this->VoxelsBelow = std::accumulate(this->Sizes.begin(), this->Sizes.end(), std::int64_t(0));
  if (progress && !progress(1.0))
  {
    this->Clear();
    return false;
  }
  return true;
} // VoxelComponents::Connect

std::int64_t VoxelComponents::RunAt(int i, int j, int k) const
{
  if (i < 0 || j < 0 || k < 0 || i >= this->Dims[0] || j >= this->Dims[1] || k >= this->Dims[2] ||
    this->RowStart.size() < 2)
  {
    return -1;
  }
  const auto first = this->Runs.begin() + this->RowBegin(j, k);
  const auto last = this->Runs.begin() + this->RowEnd(j, k);
  // The first run that ends after i.
  const auto run = std::upper_bound(
    first, last, i, [](int x, const VoxelRun& candidate) { return x < candidate.End; });
  if (run == last || run->Begin > i)
  {
    return -1;
  }
  return run - this->Runs.begin();
}

int VoxelComponents::NearestComponent(
  const std::array<int, 3>& voxel, int reach, const std::array<double, 3>& spacing) const
{
  int best = -1;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (int dk = -reach; dk <= reach; ++dk)
  {
    for (int dj = -reach; dj <= reach; ++dj)
    {
      for (int di = -reach; di <= reach; ++di)
      {
        const std::int64_t run = this->RunAt(voxel[0] + di, voxel[1] + dj, voxel[2] + dk);
        if (run < 0)
        {
          continue;
        }
        const double distance = std::hypot(di * spacing[0], dj * spacing[1], dk * spacing[2]);
        if (distance < bestDistance)
        {
          bestDistance = distance;
          best = this->RunComponent[run];
        }
      }
    }
  }
  return best;
}

std::array<int, 6> VoxelComponents::Extent(int component) const
{
  std::array<int, 6> extent{ { this->Dims[0], -1, this->Dims[1], -1, this->Dims[2], -1 } };
  for (int k = 0; k < this->Dims[2]; ++k)
  {
    for (int j = 0; j < this->Dims[1]; ++j)
    {
      for (std::int64_t r = this->RowBegin(j, k); r < this->RowEnd(j, k); ++r)
      {
        if (this->RunComponent[r] != component)
        {
          continue;
        }
        extent[0] = std::min(extent[0], this->Runs[r].Begin);
        extent[1] = std::max(extent[1], this->Runs[r].End - 1);
        extent[2] = std::min(extent[2], j);
        extent[3] = std::max(extent[3], j);
        extent[4] = std::min(extent[4], k);
        extent[5] = std::max(extent[5], k);
      }
    }
  }
  return extent;
}

std::vector<bool> VoxelComponents::ComponentsOnVolumeEdges() const
{
  std::vector<bool> onEdge(this->Sizes.size(), false);
  if (this->RowStart.size() < 2)
  {
    return onEdge;
  }
  const int nx = this->Dims[0], ny = this->Dims[1], nz = this->Dims[2];
  // A row on two faces (j and k both first or last) lies along an x edge: all its voxels are
  // on an edge. A row on one face meets an edge only at i = 0 and i = nx - 1.
  auto markRow = [&](int j, int k)
  {
    const bool alongEdge = (j == 0 || j == ny - 1) && (k == 0 || k == nz - 1);
    for (std::int64_t r = this->RowBegin(j, k); r < this->RowEnd(j, k); ++r)
    {
      if (alongEdge || this->Runs[r].Begin == 0 || this->Runs[r].End == nx)
      {
        onEdge[this->RunComponent[r]] = true;
      }
    }
  };
  for (int k = 0; k < nz; ++k)
  {
    markRow(0, k);
    if (ny > 1)
    {
      markRow(ny - 1, k);
    }
  }
  for (int j = 1; j < ny - 1; ++j)
  {
    markRow(j, 0);
    if (nz > 1)
    {
      markRow(j, nz - 1);
    }
  }
  return onEdge;
}

int SelectLumenComponent(
  const VoxelComponents& components, const std::optional<LumenSeed>& seed, std::string* whyNot)
{
  std::ostringstream reason;
  int lumen = -1;
  const std::array<int, 3>& dims = components.Dimensions();
  if (components.NumberOfComponents() == 0)
  {
    reason << "there is no air component: no voxel is below the threshold. Check the threshold "
              "(isovalue) and that the values are in Hounsfield units.";
  }
  else if (seed)
  {
    const std::array<int, 3>& v = seed->Voxel;
    const bool inside =
      v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < dims[0] && v[1] < dims[1] && v[2] < dims[2];
    lumen = inside ? components.NearestComponent(v, std::max(0, seed->Reach), seed->Spacing) : -1;
    if (!inside)
    {
      reason << "the seed voxel (" << v[0] << ", " << v[1] << ", " << v[2]
             << ") lies outside the volume of " << dims[0] << " x " << dims[1] << " x " << dims[2]
             << " voxels. Place the seed inside the colon's air.";
    }
    else if (lumen < 0)
    {
      reason << "the seed lies in tissue: voxel (" << v[0] << ", " << v[1] << ", " << v[2]
             << ") is not below the threshold";
      if (seed->Reach > 0)
      {
        reason << ", nor is any voxel within " << seed->Reach << " voxel(s) of it";
      }
      reason << ". Place the seed in the colon's air-filled lumen, or check the isovalue.";
    }
  }
  else
  {
    // Components are ranked by size: the first that stays off the edges is the largest.
    const std::vector<bool> onEdge = components.ComponentsOnVolumeEdges();
    const auto first = std::find(onEdge.begin(), onEdge.end(), false);
    if (first != onEdge.end())
    {
      lumen = static_cast<int>(first - onEdge.begin());
    }
    else
    {
      reason << "no lumen component found: all " << components.NumberOfComponents()
             << " air component(s) reach an edge or corner of the volume's box, which is where "
                "the air outside the body lies (a colon segment only crosses the box's faces). "
                "Give a seed point inside the colon's air.";
    }
  }
  if (lumen < 0 && whyNot)
  {
    *whyNot = reason.str();
  }
  return lumen;
}

} // namespace foldremoval
