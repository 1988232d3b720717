/**
 * @file CenterlineWallFit.h
 * @brief Robust fits to the lumen's wall points: a circle in a cross-section plane, and a
 * surface of revolution around a curved axis near an end of the path.
 *
 * Internal to the Centerline stage (step 7 of Documentation/Design/Centerline.md). Both fits
 * reject partial folds and polyps, which indent only part of the circumference, as outliers
 * (Tukey biweight).
 *
 * @sa Centerline.h
 */
#ifndef FoldRemoval_CenterlineWallFit_h
#define FoldRemoval_CenterlineWallFit_h

#include <Eigen/Core>

#include <vector>

namespace foldremoval
{
namespace centerline
{

/// Tukey's biweight of a residual for a residual scale (tuning constant 4.685).
double TukeyBiweight(double residual, double scale);

struct CircleFit
{
  bool Ok = false;
  Eigen::Vector2d Centre = Eigen::Vector2d::Zero();
  double Radius = 0.0;
  int Inliers = 0;
};

/**
 * Robust geometric circle fit to wall points found along rays (in ray order):
 * 1. Least median of squares over circles through ray triples spanning 60 to 120 degrees:
 *    some triples miss a partial fold or polyp entirely, and the median residual picks one.
 * 2. Tukey-biweight reweighted Gauss-Newton from there, residual scale from step 1 (floored
 *    at minScale for noise-free data), so inliers all count and the fold's rays weigh zero.
 * Needs at least 8 points (else Ok is false).
 */
CircleFit RobustCircleFit(const std::vector<Eigen::Vector2d>& q, double minScale);

/**
 * The lumen's axis near an end of the path: X(h) = A + h a + h^2 k / 2, h along the axis
 * from the end's plane, k normal to a. See FitEndAxis for the fit, and the design note for
 * why it replaces the circles near the ends.
 */
struct EndAxis
{
  bool Ok = false;
  Eigen::Vector3d A = Eigen::Vector3d::Zero(); ///< axis point in the end's plane
  Eigen::Vector3d Direction =
    Eigen::Vector3d::UnitZ();                     ///< a, unit, pointing into the lumen from the end
  Eigen::Vector3d Bend = Eigen::Vector3d::Zero(); ///< k, normal to a, 1/mm
  int Points = 0, Inliers = 0;
  Eigen::Vector3d At(double h) const
  {
    return this->A + h * this->Direction + 0.5 * h * h * this->Bend;
  }
  /// The axis point nearest to p (h by projection on the tangent line, refined once).
  Eigen::Vector3d Nearest(const Eigen::Vector3d& p) const
  {
    double h = (p - this->A).dot(this->Direction);
    const Eigen::Vector3d tangent = (this->Direction + h * this->Bend).normalized();
    h += (p - this->At(h)).dot(tangent);
    return this->At(h);
  }
};

/**
 * Fits an EndAxis to wall points: a surface of revolution around the curved axis with a
 * free radius profile r(h) (piecewise linear, knots every 1.5 mm or 2 voxels), by
 * Gauss-Newton on the axis and weighted least squares on the profile, Tukey-biweight
 * reweighted. The axis starts at endPoint along the unit vector a0. Ok is false when the fit
 * fails or ends implausibly (fewer than half the points inliers, the axis moved by more than
 * half the median radius or turned by more than 30 degrees, or bent tighter than the radius).
 */
EndAxis FitEndAxis(const std::vector<Eigen::Vector3d>& wall, const Eigen::Vector3d& endPoint,
  const Eigen::Vector3d& a0, double minSpacing);

} // namespace centerline
} // namespace foldremoval

#endif
