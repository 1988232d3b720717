/**
 * @file VoxelComponents.h
 * @brief Face-connected (6-connected) components of the voxels of a 3-D grid below a
 *        threshold, stored as runs along x. VTK-free.
 *
 * Used by the Colon Lumen Surface filter to keep one air component (the lumen) of a CT
 * volume. The VTK that ParaView 5.11 bundles on Debian 12 has no vtkImageConnectivityFilter
 * (its ImagingMorphological module is not built) and vtkmImageConnectivity took 50 s for
 * 128^3 voxels here, so the labelling lives in this small unit.
 *
 * A run is a maximal interval of consecutive voxels along x, in one row (j, k), whose values
 * are below the threshold. Two runs are connected when their rows are face neighbours
 * ((j - 1, k) or (j, k - 1)) and their x intervals overlap. One scan of the values finds the
 * runs; a union-find over the runs joins them. Memory is proportional to the number of runs,
 * not to the number of voxels: no per-voxel label image is made.
 */
#ifndef FoldRemoval_VoxelComponents_h
#define FoldRemoval_VoxelComponents_h

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace foldremoval
{

/// Called on the calling thread with the fraction done; return false to abort.
using VoxelProgressCallback = std::function<bool(double)>;

/// Voxels [Begin, End) along x of one row.
struct VoxelRun
{
  std::int32_t Begin;
  std::int32_t End;
};

class VoxelComponents
{
public:
  /**
   * Labels the voxels whose value is below threshold (NaN is not below anything).
   * values holds dims[0] * dims[1] * dims[2] values in VTK order (x fastest). Components are
   * numbered by size: 0 is the largest; ties keep the order in which they are first met in
   * VTK order. Returns false when progress asked to abort (the result is then empty).
   * Throws std::invalid_argument when a dimension is below 1 or values is null.
   */
  template <typename T>
  bool LabelBelow(const T* values, const std::array<int, 3>& dims, double threshold,
    const VoxelProgressCallback& progress = VoxelProgressCallback());

  const std::array<int, 3>& Dimensions() const { return this->Dims; }
  int NumberOfComponents() const { return static_cast<int>(this->Sizes.size()); }
  /// Number of voxels of a component.
  std::int64_t Size(int component) const { return this->Sizes.at(component); }
  /// Voxels below the threshold, all components together.
  std::int64_t NumberOfVoxelsBelow() const { return this->VoxelsBelow; }
  /// The component of voxel (i, j, k), or -1 when it is not below the threshold or outside.
  int ComponentAt(int i, int j, int k) const;
  /// Index bounds imin, imax, jmin, jmax, kmin, kmax (inclusive) of a component's voxels.
  std::array<int, 6> Extent(int component) const;

  ///@{
  /// The runs of row (j, k) are Run(r) for r in [RowBegin(j, k), RowEnd(j, k)), in x order.
  std::int64_t RowBegin(int j, int k) const { return this->RowStart[Row(j, k)]; }
  std::int64_t RowEnd(int j, int k) const { return this->RowStart[Row(j, k) + 1]; }
  const VoxelRun& Run(std::int64_t r) const { return this->Runs[r]; }
  int ComponentOfRun(std::int64_t r) const { return this->RunComponent[r]; }
  std::int64_t NumberOfRuns() const { return static_cast<std::int64_t>(this->Runs.size()); }
  ///@}

private:
  std::int64_t Row(int j, int k) const
  {
    return static_cast<std::int64_t>(k) * this->Dims[1] + j;
  }
  void Start(const void* values, const std::array<int, 3>& dims);
  void Clear();
  /// Joins overlapping runs of neighbouring rows and numbers the components by size.
  bool Connect(const VoxelProgressCallback& progress);

  std::array<int, 3> Dims{ { 0, 0, 0 } };
  std::vector<VoxelRun> Runs;
  std::vector<std::int64_t> RowStart; // rows + 1 entries
  std::vector<std::int32_t> RunComponent;
  std::vector<std::int64_t> Sizes;
  std::int64_t VoxelsBelow = 0;
};

template <typename T>
bool VoxelComponents::LabelBelow(const T* values, const std::array<int, 3>& dims,
  double threshold, const VoxelProgressCallback& progress)
{
  this->Start(values, dims);
  const std::int64_t rows = static_cast<std::int64_t>(dims[1]) * dims[2];
  const int nx = dims[0];
  // The scan and the joining take about equal time: the scan reports the first half.
  const std::int64_t reportEvery = std::max<std::int64_t>(1, rows / 50);
  for (std::int64_t row = 0; row < rows; ++row)
  {
    if (progress && row % reportEvery == 0 && !progress(0.5 * row / rows))
    {
      this->Clear();
      return false;
    }
    const T* line = values + row * nx;
    int i = 0;
    while (i < nx)
    {
      while (i < nx && !(static_cast<double>(line[i]) < threshold))
      {
        ++i;
      }
      if (i == nx)
      {
        break;
      }
      const int begin = i;
      while (i < nx && static_cast<double>(line[i]) < threshold)
      {
        ++i;
      }
      this->Runs.push_back(VoxelRun{ begin, i });
    }
    this->RowStart[row + 1] = static_cast<std::int64_t>(this->Runs.size());
  }
  return this->Connect(progress);
}

} // namespace foldremoval

#endif
