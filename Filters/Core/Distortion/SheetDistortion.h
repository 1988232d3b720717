/**
 * @file SheetDistortion.h
 * @brief How much a sheet (flattened or stretched) distorts the 3-D surface it was made from:
 *        per-triangle area ratio and angle distortion of the piecewise-linear map, their
 *        area-weighted per-point averages and a summary.
 *
 * The map sends each 3-D triangle (the lumen surface, a sheet point's OriginalCoordinates) to
 * the sheet triangle with the same corners. Both triangles are flat, so the map is affine on
 * each; written in an orthonormal basis of each triangle's own plane its Jacobian J is a 2x2
 * matrix with singular values s1 >= s2 >= 0:
 * - AreaRatio = s1 s2 = sheet area / 3-D area (1: area kept; < 1 compressed, > 1 expanded);
 * - AngleDistortion = s1 / s2 >= 1 (1: conformal, angles kept; the largest ratio of the
 *   lengths of two perpendicular directions after the map);
 * - ConformalEnergy = (s1 / s2 + s2 / s1) / 2 >= 1, the MIPS energy of Hormann and Greiner.
 * Both triangles' orientations are ignored (each is measured in its own plane), so a folded-
 * over sheet triangle has the same values as the same triangle unfolded (Colon Flatten's
 * FoldedOver flag tells them apart).
 *
 * Degenerate triangles (3-D area at most DegenerateAreaFraction of the mean 3-D area) have no
 * defined map; they are flagged, left out of the statistics and the point averages, and get
 * the mean of their corners' point averages (1 where no corner has another triangle), never
 * NaN. A sheet triangle of zero area (3-D area positive) has AreaRatio 0 and the
 * AngleDistortion MaximumAngleDistortion.
 */
#ifndef FoldRemoval_SheetDistortion_h
#define FoldRemoval_SheetDistortion_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <vector>

namespace foldremoval
{

struct SheetDistortionOptions
{
  /// A 3-D triangle whose area is at most this fraction of the mean 3-D area is degenerate.
  double DegenerateAreaFraction = 1e-10;
  /// AngleDistortion (and ConformalEnergy) of a triangle the sheet collapses to zero area; the
  /// cap of every triangle's value.
  double MaximumAngleDistortion = 1e6;
  /// Area ratios outside [LowerAreaRatio, UpperAreaRatio] count into
  /// AreaOutsideFraction; angle distortions above UpperAngleDistortion into
  /// AngleAboveFraction.
  double LowerAreaRatio = 0.8;
  double UpperAreaRatio = 1.25;
  double UpperAngleDistortion = 1.25;
};

/// Area-weighted statistics of one per-triangle measure; each triangle weighs its 3-D area,
/// so a quantile q is the value below which the fraction q of the 3-D surface lies.
struct DistortionSummary
{
  double Minimum = 1.0;
  double Percentile5 = 1.0;
  double Median = 1.0;
  double Percentile95 = 1.0;
  double Maximum = 1.0;
  double Mean = 1.0; ///< area-weighted mean
};

struct SheetDistortionResult
{
  Eigen::VectorXd AreaRatio;             ///< per triangle
  Eigen::VectorXd AngleDistortion;       ///< per triangle, >= 1
  Eigen::VectorXd ConformalEnergy;       ///< per triangle, >= 1
  std::vector<unsigned char> Degenerate; ///< per triangle, 1: degenerate in 3-D (see above)
  Eigen::VectorXd PointAreaRatio;        ///< per point: area-weighted mean over its triangles
  Eigen::VectorXd PointAngleDistortion;  ///< per point, likewise
  DistortionSummary AreaRatioSummary;
  DistortionSummary AngleDistortionSummary;
  double AreaOutsideFraction = 0.0; ///< fraction of the 3-D area with AreaRatio outside bounds
  double AngleAboveFraction = 0.0;  ///< fraction of the 3-D area with AngleDistortion above
  double SurfaceArea = 0.0;         ///< total 3-D area of the non-degenerate triangles, mm^2
  double SheetArea = 0.0;           ///< total sheet area of those triangles, mm^2
  int DegenerateTriangles = 0;
  int CollapsedTriangles = 0; ///< non-degenerate in 3-D, zero area on the sheet
};

/**
 * The 2x2 map's singular values s1 >= s2 >= 0 from the 3-D triangle (a, b, c) to the sheet
 * triangle (p, q, r); false when the 3-D triangle has zero area.
 */
bool TriangleMapSingularValues(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
  const Eigen::Vector3d& c, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
  const Eigen::Vector3d& r, double& s1, double& s2);

/**
 * The distortion of the map from `original` (the 3-D position of every sheet point) to
 * `sheet` (the sheet's points) over `triangles` (indices into both). Throws
 * std::invalid_argument, naming the problem and its fix, when the point counts differ, a
 * triangle index is out of range, a coordinate is not finite, there are no triangles or every
 * triangle is degenerate.
 */
SheetDistortionResult ComputeSheetDistortion(const PointMatrix& original, const PointMatrix& sheet,
  const TriangleMatrix& triangles, const SheetDistortionOptions& options = {});

/**
 * The DistortionSummary of values with weights (entries of weight <= 0 are left out; none
 * left gives the default summary, all 1). The quantile q is the smallest value v such that
 * the weights of the values <= v reach q of the total weight.
 */
DistortionSummary SummarizeWeighted(const Eigen::VectorXd& values, const Eigen::VectorXd& weights);

} // namespace foldremoval

#endif
