/**
 * @file FoldedTubeWall.h
 * @brief The wall of the synthetic colon segments that the centerline's tests and its
 * benchmark draw: a tube's radius indented by haustral folds, full rings or partial ones.
 */
#ifndef FoldRemoval_FoldedTubeWall_h
#define FoldRemoval_FoldedTubeWall_h

#include <cmath>
#include <vector>

namespace foldremoval_testing
{

/// A fold: a half-cosine ridge across the tube, over part of the circumference when
/// Extent < 1 (tapered by a raised cosine around Angle).
struct Fold
{
  double S, Width, Height; ///< arc length of the crest, width along the tube, height (mm)
  double Extent = 1.0;     ///< fraction of the circumference
  double Angle = 0.0;      ///< centre of a partial fold (rad around the path)
};

/// The wall's distance from the path at arc length s and angle `angle` around it.
inline double FoldedWallRadius(
  double radius, const std::vector<Fold>& folds, double s, double angle)
{
  double r = radius;
  for (const Fold& f : folds)
  {
    const double ds = s - f.S;
    if (std::abs(ds) > 0.5 * f.Width)
    {
      continue;
    }
    double taper = 1.0;
    if (f.Extent < 1.0)
    {
      const double da = std::abs(std::remainder(angle - f.Angle, 2 * M_PI));
      const double inner = M_PI * f.Extent / 2, outer = M_PI * f.Extent;
      taper = da <= inner
        ? 1.0
        : (da >= outer ? 0.0 : 0.5 * (1 + std::cos(M_PI * (da - inner) / (outer - inner))));
    }
    r -= f.Height * std::cos(M_PI * ds / f.Width) * taper;
  }
  return r;
}

} // namespace foldremoval_testing

#endif
