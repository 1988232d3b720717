/**
 * @file VoxelComponents.h
 * @brief Face-connected (6-connected) components of the voxels of a 3-D grid below a
 *        threshold, stored as runs along x, and the choice of the colon lumen among them.
 *        VTK-free.
 *
 * The one labelling of the air of a CT volume in this plugin: the Colon Lumen Surface filter
 * keeps one air component (the lumen) and the centerline (Centerline.h) works on it. The VTK
 * that ParaView 5.11 bundles on Debian 12 has no vtkImageConnectivityFilter (its
 * ImagingMorphological module is not built) and vtkmImageConnectivity is far too slow, so the
 * labelling lives in this small unit.
 *
 * A run is a maximal interval of consecutive voxels along x, in one row (j, k), whose values
 * are below the threshold. Two runs are connected when their rows are face neighbours
 * ((j - 1, k) or (j, k - 1)) and their x intervals overlap. One scan of the values finds the
 * runs (split over threads by rows); a union-find over the runs joins them. Memory is
 * proportional to the number of runs, not to the number of voxels: no per-voxel label image
 * is made.
 *
 * SelectLumenComponent holds the plugin's single rule for which component is the lumen.
 *
 * @sa Documentation/Design/LumenSurface.md
 */
#ifndef FoldRemoval_VoxelComponents_h
#define FoldRemoval_VoxelComponents_h

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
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
   * The scan of the values runs on NumberOfThreads() threads; the result does not depend on
   * their number.
   */
  template <typename T>
  bool LabelBelow(const T* values, const std::array<int, 3>& dims, double threshold,
    const VoxelProgressCallback& progress = VoxelProgressCallback());

  ///@{
  /// Threads for the scan of LabelBelow: default 1; 0 = all hardware threads.
  void SetNumberOfThreads(int threads) { this->Threads = std::max(0, threads); }
  int NumberOfThreads() const { return this->Threads; }
  ///@}

  const std::array<int, 3>& Dimensions() const { return this->Dims; }
  int NumberOfComponents() const { return static_cast<int>(this->Sizes.size()); }
  /// Number of voxels of a component.
  std::int64_t Size(int component) const { return this->Sizes.at(component); }
  /// Voxels below the threshold, all components together.
  std::int64_t NumberOfVoxelsBelow() const { return this->VoxelsBelow; }
  /// The component of voxel (i, j, k), or -1 when it is not below the threshold or outside.
  int ComponentAt(int i, int j, int k) const
  {
    return this->ComponentOfRunOrNone(this->RunAt(i, j, k));
  }
  /// The run holding voxel (i, j, k), or -1 when it is not below the threshold or outside.
  std::int64_t RunAt(int i, int j, int k) const;
  /**
   * The component of the voxel below the threshold nearest to `voxel` (distances in mm
   * with the given voxel spacing) among those at most `reach` voxels from it along each
   * axis; ties go to the first in (k, j, i) order of the offsets. -1 when there is none.
   * reach 0 is ComponentAt.
   */
  int NearestComponent(const std::array<int, 3>& voxel, int reach,
    const std::array<double, 3>& spacing = { { 1.0, 1.0, 1.0 } }) const;
  /// Index bounds imin, imax, jmin, jmax, kmin, kmax (inclusive) of a component's voxels.
  std::array<int, 6> Extent(int component) const;
  /**
   * For each component, whether one of its voxels lies on one of the 12 edges of the
   * volume's box, i.e. has two of its three indices at the first or last of their axis
   * (which includes the 8 corner voxels). Reads only the rows on the box's faces.
   */
  std::vector<bool> ComponentsOnVolumeEdges() const;

  ///@{
  /// The runs of row (j, k) are Run(r) for r in [RowBegin(j, k), RowEnd(j, k)), in x order.
  std::int64_t RowBegin(int j, int k) const { return this->RowStart[Row(j, k)]; }
  std::int64_t RowEnd(int j, int k) const { return this->RowStart[Row(j, k) + 1]; }
  const VoxelRun& Run(std::int64_t r) const { return this->Runs[r]; }
  int ComponentOfRun(std::int64_t r) const { return this->RunComponent[r]; }
  std::int64_t NumberOfRuns() const { return static_cast<std::int64_t>(this->Runs.size()); }
  ///@}

private:
  /// Appends the runs of row `row` (0 .. dims[1] * dims[2] - 1) to `runs`, in x order.
  using RowScanner = std::function<void(std::int64_t row, std::vector<VoxelRun>& runs)>;

  std::int64_t Row(int j, int k) const { return static_cast<std::int64_t>(k) * this->Dims[1] + j; }
  int ComponentOfRunOrNone(std::int64_t r) const { return r < 0 ? -1 : this->RunComponent[r]; }
  void Start(const void* values, const std::array<int, 3>& dims);
  void Clear();
  /// Finds the runs of every row (on NumberOfThreads() threads).
  bool Scan(const RowScanner& scanRow, const VoxelProgressCallback& progress);
  /// Joins overlapping runs of neighbouring rows and numbers the components by size.
  bool Connect(const VoxelProgressCallback& progress);

  int Threads = 1;
  std::array<int, 3> Dims{ { 0, 0, 0 } };
  std::vector<VoxelRun> Runs;
  std::vector<std::int64_t> RowStart; // rows + 1 entries
  std::vector<std::int32_t> RunComponent;
  std::vector<std::int64_t> Sizes;
  std::int64_t VoxelsBelow = 0;
};

template <typename T>
bool VoxelComponents::LabelBelow(const T* values, const std::array<int, 3>& dims, double threshold,
  const VoxelProgressCallback& progress)
{
  this->Start(values, dims);
  const int nx = dims[0];
  const auto scanRow = [values, nx, threshold](std::int64_t row, std::vector<VoxelRun>& runs)
  {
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
      runs.push_back(VoxelRun{ begin, i });
    }
  };
  return this->Scan(scanRow, progress) && this->Connect(progress);
}

/// A seed for SelectLumenComponent: the voxel nearest to a point the user placed in the lumen.
struct LumenSeed
{
  std::array<int, 3> Voxel{ { 0, 0, 0 } };
  /// When Voxel is not below the threshold, the nearest such voxel at most Reach voxels
  /// away along each axis stands in for it (a point placed on the wall may round to a tissue
  /// voxel). 0: Voxel itself must be below the threshold.
  int Reach = 0;
  /// Voxel size along each axis (mm), to measure "nearest".
  std::array<double, 3> Spacing{ { 1.0, 1.0, 1.0 } };
};

/**
 * The colon lumen among the air components: the plugin's one rule, used by the Colon Lumen
 * Surface filter and by the centerline.
 * - With a seed: the component of the seed voxel (see LumenSeed::Reach).
 * - Without (the default rule): the largest component that touches none of the 12 edges of
 *   the volume's box. Air outside the body fills the box's corners and reaches its edges; a
 *   colon segment only crosses the box's faces. This excludes every component holding one of
 *   the 8 corner voxels (a corner voxel lies on three edges); a colon segment that runs along
 *   an edge needs a seed.
 * Returns the component, or -1 with *whyNot (when whyNot is not null) set to a user-facing
 * message that names the problem and the fix and starts in lower case, so that a caller can
 * put its context before it: no component at all, the seed voxel outside the volume or not
 * below the threshold, or every component touching an edge.
 */
int SelectLumenComponent(const VoxelComponents& components, const std::optional<LumenSeed>& seed,
  std::string* whyNot = nullptr);

} // namespace foldremoval

#endif
