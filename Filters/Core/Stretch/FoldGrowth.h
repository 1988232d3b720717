/**
 * @file FoldGrowth.h
 * @brief The fold-selective part of the stretch: finds the folds and the polyps of a sheet
 * without labels and gives the growth displacement that takes the folds' rest shape to their
 * flat footprint while every polyp keeps its own shape, VTK-free.
 *
 * The sheet is read as a height field over the plane of the stretch axis a and the
 * circumferential direction c = n x a (n: the sheet's area-weighted mean normal, pointing to
 * the side the folds rise to). On a grid in (a, c) it takes
 *   - the base: a morphological opening of the height along a with a window of Maximum Fold
 *     Width, so the base follows the wall under anything narrower along the axis (folds,
 *     polyps) and follows the wall's own slow changes (the sheet's bow, the radius);
 *   - the fold part: an opening of the height above the base along c with a window of Maximum
 *     Polyp Diameter. Folds are ridges across the axis, longer across than that window (a full
 *     ring, or a partial fold of a third of the circumference), so they survive; caps narrower
 *     than the window (polyps, also on a fold's crest or side) and wall noise do not;
 *   - the caps: what is left above the fold part; a cap at least Minimum Polyp Height high is a
 *     polyp region, widened by Polyp Margin.
 * The growth displacement moves each point down by its fold part (softly cut below Minimum
 * Fold Height); each polyp region, blended over its margin, takes instead the rigid motion that
 * best follows its surroundings (Kabsch), so a polyp's rest shape is never changed.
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
  double PolypFootFraction = 0.2;     ///< of a polyp's height: its foot follows the wall, in [0, 1)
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
