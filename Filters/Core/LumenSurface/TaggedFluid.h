/**
 * @file TaggedFluid.h
 * @brief The lumen of a CT colonography volume with tagged residual fluid: the fluid connected
 * to the lumen's air, the air-fluid level's partial-volume band between them, the remapping
 * of the fluid's values to air values so that one isosurface follows both the tissue/air and
 * the tissue/fluid wall, and the filling of tissue islands inside the lumen. VTK-free.
 *
 * @sa Documentation/Design/LumenSurface.md, "Tagged fluid".
 */
#ifndef FoldRemoval_TaggedFluid_h
#define FoldRemoval_TaggedFluid_h

#include <array>
#include <cstdint>
#include <vector>

namespace foldremoval
{

/// Per-voxel classes of the lumen mask.
enum LumenClass : std::uint8_t
{
  OtherVoxel = 0,      ///< tissue, or air of another component, or fluid not connected
  LumenAirVoxel = 1,   ///< the chosen air component
  LumenFluidVoxel = 2, ///< tagged fluid (value >= threshold) connected to the lumen's air
  LevelBandVoxel = 3   ///< between the air and the fluid at the air-fluid level
};

struct TaggedFluidSummary
{
  double TissueHU = 0.0; ///< median of the values in [isoValue, threshold): soft tissue
  double FluidHU = 0.0;  ///< median of the connected fluid's values
  std::int64_t FluidVoxels = 0;
  std::int64_t BandVoxels = 0;
  std::array<int, 6> Extent{ { 0, -1, 0, -1, 0, -1 } }; ///< of the fluid and band voxels
};

/// Lumen air within this many voxels along an axis makes a fluid voxel connected to it.
constexpr int FluidReachVoxels = 3;
/// The widest air-fluid band (voxels along an axis between air and fluid) that is cleared.
constexpr int LevelBandVoxels = 3;

/**
 * Marks, in mask (dims voxels in VTK order, LumenAirVoxel where the lumen's air is, else
 * OtherVoxel), the tagged fluid connected to the lumen: the face-connected components of the
 * voxels at or above threshold that have a lumen-air voxel within FluidReachVoxels along an
 * axis. Then estimates the tissue and fluid values, and marks the level band: every voxel at
 * or above isoValue that is not fluid beyond the tissue-fluid mid value and has, along an axis,
 * at most LevelBandVoxels voxels between, the air side on one side (lumen air, or a voxel
 * below the isovalue-tissue mid value next to lumen air: where the level meets the wall) and
 * connected fluid on the other.
 * Throws std::invalid_argument for a threshold not above isoValue or a mask of the wrong size.
 */
TaggedFluidSummary MarkTaggedFluid(const float* values, const std::array<int, 3>& dims,
  double isoValue, double threshold, std::vector<std::uint8_t>& mask);

/**
 * The remapping of values above the tissue value: tissue -> tissue, the tissue-fluid mid value
 * -> isoValue, fluid -> 2 isoValue - tissue, linear in between (values at or below tissue
 * unchanged). Through it the tissue/fluid wall becomes a wall of the isoValue surface.
 */
inline double RemapFluidValue(double value, double tissue, double fluid, double isoValue)
{
  if (!(value > tissue) || !(fluid > tissue))
  {
    return value;
  }
  return tissue - (value - tissue) * (tissue - isoValue) / (0.5 * (fluid - tissue));
}

/**
 * Fills the islands of tissue inside the lumen: in field (dims voxels, air below isoValue),
 * every face-connected component of the voxels at or above isoValue but the largest (the
 * body's tissue) gets airValue. A catheter or debris floating in the lumen is such an island.
 * Returns the number of voxels filled.
 */
std::int64_t FillLumenIslands(
  float* field, const std::array<int, 3>& dims, double isoValue, float airValue, int threads = 0);

/**
 * The lumen as a filter that takes the air below isoValue for the lumen sees it: in values
 * (dims voxels, VTK order), the tagged fluid connected to any air and the air-fluid level's
 * band between them (MarkTaggedFluid, every voxel below isoValue taken as lumen air) get
 * airValue; with fillIslands the tissue islands inside the air too (FillLumenIslands). Colon
 * Centerline centres its line in the air and fluid so. Returns the fluid's summary.
 */
TaggedFluidSummary TaggedFluidAsAir(std::vector<float>& values, const std::array<int, 3>& dims,
  double isoValue, double threshold, float airValue, bool fillIslands);

} // namespace foldremoval

#endif
