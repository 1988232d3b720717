/**
 * @file FlattenProjector.h
 * @brief Tube coordinates of points around a centerline with curvature-limited normal
 * planes: the projection onto the swept planes, the sheet map's Jacobian, and the tilting
 * of planes that would cross inside the surface.
 *
 * Internal to the Flatten stage (Documentation/Design/Flatten.md).
 *
 * @sa Flatten.h
 */
#ifndef FoldRemoval_FlattenProjector_h
#define FoldRemoval_FlattenProjector_h

#include "RotationMinimizingFrame.h"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace foldremoval
{
namespace flatten
{

/// Where a point projects on the centerline.
struct Projection
{
  int Segment = -2; ///< -1 start extension, 0..n-2 segments, n-1 end extension
  double T = 0.0;   ///< parameter on the segment (extensions: signed distance along the tangent)
  double S = 0.0;   ///< arc length
  double Distance = std::numeric_limits<double>::infinity(); ///< rho
  double Theta = 0.0;                                        ///< angle from Normal towards Binormal
  Eigen::Vector3d Offset = Eigen::Vector3d::Zero();          ///< P - C(s)
};

/// The normal planes of a centerline, their tangent and Normal interpolated linearly along
/// each segment, continued along the end tangents beyond the ends (Flatten.h).
class CenterlineProjector
{
public:
  CenterlineProjector(const std::vector<Eigen::Vector3d>& points, const std::vector<Frame>& frames,
    const std::vector<double>& arcLength);

  int Count() const { return static_cast<int>(this->C.size()); }
  double LongestSegment() const { return this->MaxSegment; }

  /**
   * Jacobian of the sheet map F(P) = (s, R phi, R - rho) at a point P with projection pr,
   * in world coordinates (row i: gradient of sheet coordinate i). Returns the sweep
   * denominator D = d . tau - (P - C) . e of the segment (the rate at which the normal
   * planes advance past P; D <= 0 where neighbouring planes cross, i.e. the map is not
   * injective there). Derivation: s solves (P - C(t)) . tau(t) = 0, so dt = tau . dP / D;
   * rho = |P - C|; phi turns with the offset in the plane and with the frame's rotation.
   * axialStretch: sheet x per mm along the tangent, L |tau| / D (1 / (1 - kappa rho cos) on
   * a circular arc, kappa rho cos the offset's component towards the bend's centre).
   */
  double Jacobian(
    const Projection& pr, double rRef, Eigen::Matrix3d& J, double& axialStretch) const;

  /**
   * Smallest sweep denominator D over centerline segment j (0 <= j <= n - 2) at point p:
   * D(t) = d . tau(t) - (p - C(t)) . e is linear in t, so the smaller of its values at the
   * segment's ends. <= 0: the segment's normal planes cross before they reach p, i.e. the map
   * is not injective in the slab of that segment at p's distance.
   */
  double SegmentSweep(int j, const Eigen::Vector3d& p) const;

  /// Best (nearest) projection among segments [first, last] (extensions included when in range).
  Projection Search(const Eigen::Vector3d& p, int first, int last) const;

  /// Projection using segments within `window` of arc length around s, the window widened
  /// up to 12 times (by 4) until one accepts p, else all segments.
  Projection SearchNear(const Eigen::Vector3d& p, double s, double window) const;

  /// Segment index containing arc length s (-1 before the start, n-1 after the end).
  int SegmentAt(double s) const;

private:
  /// Keeps the projection onto point c of segment j when it is nearer than best.
  void Accept(const Eigen::Vector3d& p, int j, double t, double s, const Eigen::Vector3d& c,
    const Eigen::Vector3d& tangent, const Eigen::Vector3d& normalGuess, Projection& best) const;

  /// The projections of p onto segment j (or an extension, j = -1 or n - 1): the parameters
  /// whose plane contains p, each offered to Accept.
  void Candidates(const Eigen::Vector3d& p, int j, Projection& best) const;

  std::vector<Eigen::Vector3d> C, T, N;
  std::vector<double> S;
  double MaxSegment = 0.0;
};

/// Sweep ratio of centerline segment j: rho |e_perp| / (d . tau), with d the segment, e the
/// change of the unit tangent along it (its part normal to the mean tangent tau) and rho the
/// surface's largest distance from the line there. The normal planes of the segment's ends
/// meet at distance (d . tau) / |e_perp| from the line, so the map folds over where the ratio
/// reaches 1 (for a circular arc of radius R_b it is rho / R_b).
double SweepRatio(const std::vector<Eigen::Vector3d>& points,
  const std::vector<Eigen::Vector3d>& tangents, const std::vector<double>& rho, std::size_t j);

struct PlaneRegularisation
{
  int ChangedSamples = 0;
  double MaximumTilt = 0.0;                   ///< deg, largest change of a tangent
  double WorstBefore = 0.0, WorstAfter = 0.0; ///< largest sweep ratio
};

/**
 * Curvature-limited normal planes. The tube coordinates use the plane through each
 * centerline point normal to its tangent; two planes a segment apart meet at distance
 * (d . tau) / |e_perp| from the line, and where the surface reaches that far (the sweep
 * ratio of SweepRatio reaches 1) the map from the surface to the sheet is not injective:
 * the sheet folds over (the under/over-sampling of the paper's section 1). A computed
 * centerline's tangent can kink locally at folds and polyps; a real bend can also be
 * tighter than the lumen is wide. Where the ratio exceeds `limit`, the tangents around the
 * segment are diffused, T_i <- normalize(T_(i-1) + 2 T_i + T_(i+1)), repeatedly: that leaves
 * circular arcs and straight stretches unchanged (the neighbours' mean is parallel to T_i)
 * and spreads a kink's turn over more samples, so the planes there tilt slightly away from
 * normal to the line and stop crossing within the surface. The points, and so the arc
 * length x, are kept; the frames' Normals are re-projected normal to the new tangents. The
 * end samples keep their tangents. Returns what changed.
 */
PlaneRegularisation RegulariseTangents(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& rho, double limit, std::vector<Frame>& frames);

} // namespace flatten
} // namespace foldremoval

#endif
