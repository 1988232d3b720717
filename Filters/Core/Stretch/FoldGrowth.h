/**
 * @file FoldGrowth.h
 * @brief The fold-selective part of the stretch: finds the folds and the polyps of a sheet
 * without labels and gives the growth displacement that takes the folds' rest shape to their
 * flat footprint while every polyp keeps its own shape, VTK-free.
 *
 * The sheet is read as a height field over the plane of the stretch axis a and the
 * circumferential direction c = n x a (n: the sheet's area-weighted mean normal, pointing to
 * the side the folds rise to), on a grid in (a, c):
 *   - the base: a morphological opening of the height along a with a window of Maximum Fold
 *     Width, so the base follows the wall under anything narrower along the axis (folds,
 *     polyps) and follows the wall's own slow changes (the sheet's bow, the radius);
 *   - the polyps: the caps of the curvature (Fold Metrics' shape-index detection), each
 *     replaced by the sphere fitted to it (caps whose spheres overlap merged), the domes that
 *     stand above their surroundings along and across the axis within half the Maximum Polyp
 *     Diameter, and bumps at most that diameter across in both directions;
 *   - the fold part: the height above the base, filled in under each polyp across the axis
 *     (along a fold's crest, where a fold keeps its cross-section), softly cut below Minimum
 *     Fold Height and never below the base.
 * The growth displacement moves each point down by its fold part. Each polyp's dome takes
 * instead the rigid motion (Kabsch) that best follows where the growth takes its foot and a
 * band of Polyp Margin around it; the foot, the lowest PolypFootFraction of its height above
 * the fold, blends from one to the other. So a polyp's dome keeps its shape exactly.
 *
 * @sa QuasistaticSolver.h (QuasistaticStretchOptions::GrowthDisplacement),
 * Documentation/Design/Stretch.md ("Partial folds: growth of the folds' rest shape")
 */
#ifndef FoldRemoval_FoldGrowth_h
#define FoldRemoval_FoldGrowth_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace foldremoval
{

struct FoldGrowthOptions
{
  Eigen::Vector3d Axis = Eigen::Vector3d::UnitX(); ///< the stretch axis
  double MaximumFoldWidth = 25.0;     ///< mm, along the axis (window of the base's opening)
  double MaximumPolypDiameter = 12.0; ///< mm, across the axis (window of the folds' opening)
  double MinimumFoldHeight = 0.5;     ///< mm: lower fold parts are softly left (wall relief)
  double MinimumPolypHeight = 1.5;    ///< mm: lower caps are not protected as polyps
  double PolypMargin = 2.0;           ///< mm: the band around a polyp its rigid motion is fitted to
  double PolypFootFraction = 0.1;     ///< of a polyp's height: its foot follows the wall, in [0, 1)
  double GridSpacing = 0.0;           ///< mm; 0: half the mean edge length, at least 0.2 mm
};

struct FoldGrowthField
{
  std::string Error;              ///< empty, or the problem and its fix
  PointMatrix GrowthDisplacement; ///< per point, mm (rows, the mesh's frame)
  Eigen::VectorXd FoldHeight;     ///< per point: the fold part removed, mm
  Eigen::VectorXd CapHeight;      ///< per point: the height above the fold part, mm
  std::vector<int> PolypRegion;   ///< per point: 0, or the 1-based polyp region
  int NumberOfPolypRegions = 0;
  double LargestFoldHeight = 0.0;                    ///< mm
  Eigen::Vector3d Normal = Eigen::Vector3d::UnitZ(); ///< the side the heights are measured to
};

/// The reason the options cannot be used, or an empty string.
std::string ValidateFoldGrowthOptions(const FoldGrowthOptions& options);

/// The growth field of the sheet (see the file's description).
FoldGrowthField ComputeFoldGrowth(const TriangleMesh& mesh, const FoldGrowthOptions& options);

} // namespace foldremoval

#endif
