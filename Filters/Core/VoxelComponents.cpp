#include "VoxelComponents.h"

#include <numeric>
#include <stdexcept>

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
void JoinRows(const std::vector<VoxelRun>& runs, std::int64_t a, std::int64_t aEnd,
  std::int64_t b, std::int64_t bEnd, DisjointSets& sets)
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

bool VoxelComponents::Connect(const VoxelProgressCallback& progress)
{
  const int ny = this->Dims[1], nz = this->Dims[2];
  const std::int64_t nRuns = this->NumberOfRuns();
  DisjointSets sets(nRuns);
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

  // Number the sets in the order they are first met, then rank them by size.
  std::vector<std::int32_t> setOfRoot(nRuns, -1);
  std::vector<std::int64_t> firstOrderSizes;
  this->RunComponent.resize(nRuns);
  for (std::int64_t r = 0; r < nRuns; ++r)
  {
    const std::int64_t root = sets.Find(r);
    if (setOfRoot[root] < 0)
    {
      setOfRoot[root] = static_cast<std::int32_t>(firstOrderSizes.size());
      firstOrderSizes.push_back(0);
    }
    const std::int32_t set = setOfRoot[root];
    this->RunComponent[r] = set;
    firstOrderSizes[set] += this->Runs[r].End - this->Runs[r].Begin;
  }
  std::vector<std::int32_t> order(firstOrderSizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&firstOrderSizes](std::int32_t a, std::int32_t b) {
    return firstOrderSizes[a] > firstOrderSizes[b];
  });
  std::vector<std::int32_t> rank(order.size());
  this->Sizes.resize(order.size());
  for (std::size_t c = 0; c < order.size(); ++c)
  {
    rank[order[c]] = static_cast<std::int32_t>(c);
    this->Sizes[c] = firstOrderSizes[order[c]];
  }
  for (auto& component : this->RunComponent)
  {
    component = rank[component];
  }
  this->VoxelsBelow = std::accumulate(this->Sizes.begin(), this->Sizes.end(), std::int64_t(0));
  if (progress && !progress(1.0))
  {
    this->Clear();
    return false;
  }
  return true;
}

int VoxelComponents::ComponentAt(int i, int j, int k) const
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
  return this->RunComponent[run - this->Runs.begin()];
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

} // namespace foldremoval
