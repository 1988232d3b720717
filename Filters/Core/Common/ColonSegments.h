/**
 * @file ColonSegments.h
 * @brief Which air components of a CT volume are colon segments, and their order along the
 *        colon. VTK-free.
 *
 * A CT colonography volume holds several air components: the air outside the body, the lung
 * bases, the stomach, small bowel, and the colon, which a collapsed or under-distended segment
 * splits into several pieces. ClassifyColonSegments measures every component of a
 * VoxelComponents labelling and applies, in this order, the rules of ColonSegmentRules:
 *
 * 1. **Edge**: a component with a voxel on one of the 12 edges of the volume's box is air
 *    outside the body (it fills the box's corners); a colon segment only crosses faces.
 * 2. **Volume**: at least MinimumVolume ml (noise specks, bubbles and debris are smaller).
 * 3. **Length**: the component's length along its own axis, at least MinimumLength mm. It is
 *    measured on a coarse grid of cubic blocks of BlockSize mm (a block per occupied cube,
 *    placed at the centroid of the component's voxels in it, 26-neighbours joined by straight
 *    edges): a Dijkstra sweep from any block finds the farthest block A, a sweep from A gives
 *    every block's geodesic distance; the centroids of the distance bins (one block wide) are
 *    the axis (a level-set skeleton), without the bins within two radii of either end (caps
 *    around a rim point there), and the axis is extended along its direction at each end to
 *    the farthest block. Its two ends are the component's ends. For a tube, curved or not,
 *    the length is that of its axis to within a few mm.
 * 4. **Thin**: the radius of the cylinder of the same volume and length, sqrt(V / (pi L)), at
 *    least MinimumRadius mm: small bowel (at most about 12 mm in radius, often 5-8 mm with
 *    little air) and colon too narrow to be read are thinner than a distended colon.
 * 5. **Wide**: that radius at most MaximumRadius mm: lung bases and a gas-filled stomach are
 *    wider than the widest colon (the caecum, about 45 mm in radius).
 *
 * The first rule that fails names the exclusion (AirComponentShape::Exclusion). The kept
 * components are the colon segments, ordered along the colon by chaining their ends: the
 * first segment is the one with the lowest end along Up (the rectum, for an axial CT in
 * patient coordinates with z superior), which becomes its entry; each next segment is the one
 * with an end nearest to the exit (other end) of the previous one; that end is its entry and
 * the straight distance between them the gap.
 *
 * @sa VoxelComponents.h (SelectLumenComponent: the one-component rule), and
 *     Documentation/Design/LumenSurface.md
 */
#ifndef FoldRemoval_ColonSegments_h
#define FoldRemoval_ColonSegments_h

#include "VoxelComponents.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace foldremoval
{

/// The size and shape rules a colon segment passes (defaults as in the filters' properties).
struct ColonSegmentRules
{
  double MinimumVolume = 2.0;  ///< ml
  double MinimumLength = 20.0; ///< mm, along the component's own axis
  double MinimumRadius = 7.0;  ///< mm, of the cylinder of the same volume and length
  double MaximumRadius = 40.0; ///< mm, same radius
  double BlockSize = 0.0;      ///< mm, of the length's coarse grid; <= 0: max(2, 2 voxels)
  /// The colon order starts at the segment end lowest along Up (grid frame, any length).
  std::array<double, 3> Up{ { 0.0, 0.0, 1.0 } };
};

/// One air component as measured and judged.
struct AirComponentShape
{
  int Component = -1;                                ///< index in the VoxelComponents
  std::int64_t Voxels = 0;                           ///< size
  double Volume = 0.0;                               ///< ml
  std::array<int, 6> Extent{ { 0, 0, 0, 0, 0, 0 } }; ///< voxel index bounds, inclusive
  bool OnVolumeEdge = false;
  bool Measured = false;                           ///< Length, Radius and the ends are set
  double Length = 0.0;                             ///< mm (when Measured)
  double Radius = 0.0;                             ///< mm, sqrt(V / (pi Length)) (when Measured)
  std::array<double, 3> EndA{ { 0.0, 0.0, 0.0 } }; ///< world mm (grid frame)
  std::array<double, 3> EndB{ { 0.0, 0.0, 0.0 } };
  int Segment = -1;      ///< position along the colon, -1 when excluded
  std::string Exclusion; ///< the rule that excluded it (empty when kept), lower case
};

/// A kept component in colon order.
struct ColonSegment
{
  int Component = -1;
  std::array<double, 3> Entry{ { 0.0, 0.0, 0.0 } }; ///< the end met first along the colon
  std::array<double, 3> Exit{ { 0.0, 0.0, 0.0 } };
  double GapBefore = 0.0; ///< mm from the previous segment's exit to this entry (0 for the first)
};

struct ColonSegmentClassification
{
  /// Every component, in the order of the VoxelComponents (largest first).
  std::vector<AirComponentShape> Components;
  /// The colon segments in colon order.
  std::vector<ColonSegment> Segments;
  double BlockSize = 0.0; ///< mm, the one used

  /// The segment index (0.. in colon order) of a component, -1 when it is not a segment.
  int SegmentOfComponent(int component) const
  {
    return component >= 0 && component < static_cast<int>(this->Components.size())
      ? this->Components[component].Segment
      : -1;
  }
};

/**
 * Measures and judges every component (see the file comment). spacing and origin place the
 * grid (world = origin + index * spacing). Throws std::invalid_argument for rules that are
 * not finite, negative, a MaximumRadius below MinimumRadius or a zero Up.
 */
ColonSegmentClassification ClassifyColonSegments(const VoxelComponents& components,
  const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
  const ColonSegmentRules& rules = ColonSegmentRules());

/**
 * One line per component, largest first, at most maxListed lines (the rest summed up in a last
 * line): "#c: V ml, voxels i a..b j c..d k e..f, length L mm, radius r mm: kept as segment s"
 * or ": <exclusion>".
 */
std::string DescribeAirComponents(
  const ColonSegmentClassification& classification, int maxListed = 12);

/**
 * The user-facing message when no component is a colon segment, in lower case so that a
 * caller can put its context first: the list of the components and the rule that excluded
 * each (DescribeAirComponents), then the fixes (a seed point with the one-segment rule, the
 * rules' thresholds, the isovalue).
 */
std::string NoColonSegmentMessage(
  const ColonSegmentClassification& classification, const ColonSegmentRules& rules);

} // namespace foldremoval

#endif
