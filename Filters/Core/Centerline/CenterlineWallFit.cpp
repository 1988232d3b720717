#include "CenterlineWallFit.h"

#include "RotationMinimizingFrame.h"
#include "Statistics.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace foldremoval
{
namespace centerline
{
namespace
{

using Vector6d = Eigen::Matrix<double, 6, 1>;

int CountPositive(const std::vector<double>& weights)
{
  return static_cast<int>(
    std::count_if(weights.begin(), weights.end(), [](double w) { return w > 0.0; }));
}

/// Circle through three points; false when they are (nearly) collinear.
bool CircleThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
  Eigen::Vector2d& centre, double& radius)
{
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double det = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (!(std::abs(det) * std::abs(det) > 1e-6 * scale))
  {
    return false;
  }
  const Eigen::Vector2d offset((ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm()) / det,
    (ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm()) / det);
  centre = a + offset;
  radius = offset.norm();
  return std::isfinite(radius);
} // CircleThrough

/// Least median of squares over the circles through ray triples k, k + h, k + 2 h with h a
/// twelfth, an eighth and a sixth of the rays (triples spanning 60 to 120 degrees). Returns
/// the best median absolute residual (+inf when no triple gives a circle) and its circle.
double LeastMedianCircle(const std::vector<Eigen::Vector2d>& q, Eigen::Vector2d& c, double& r)
{
  const std::size_t n = q.size();
  std::vector<double> absResidual(n);
  double bestMedian = std::numeric_limits<double>::infinity();
  for (const std::size_t spread : { n / 6, n / 4, n / 3 })
  {
    const std::size_t half = std::max<std::size_t>(1, spread / 2);
    for (std::size_t k = 0; k < n; ++k)
    {
      Eigen::Vector2d centre;
      double radius;
      if (!CircleThrough(q[k], q[(k + half) % n], q[(k + 2 * half) % n], centre, radius))
      {
        continue;
      }
      for (std::size_t i = 0; i < n; ++i)
      {
        absResidual[i] = std::abs((q[i] - centre).norm() - radius);
      }
      const double median = Median(absResidual);
      if (median < bestMedian)
      {
        bestMedian = median;
        c = centre;
        r = radius;
      }
    }
  }
  return bestMedian;
} // LeastMedianCircle

/// Tukey-biweight reweighted Gauss-Newton on the circle (c, r), at most 10 rounds, with a
/// fixed residual scale. weights: the last round's.
void BiweightCircle(const std::vector<Eigen::Vector2d>& q, double scale, Eigen::Vector2d& c,
  double& r, std::vector<double>& weights)
{
  const std::size_t n = q.size();
  for (int round = 0; round < 10; ++round)
  {
    for (std::size_t k = 0; k < n; ++k)
    {
      weights[k] = TukeyBiweight((q[k] - c).norm() - r, scale);
    }
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k)
    {
      if (weights[k] <= 0.0)
      {
        continue;
      }
      const Eigen::Vector2d d = q[k] - c;
      const double len = d.norm();
      if (len < 1e-12)
      {
        continue;
      }
      const Eigen::Vector3d jac(-d.x() / len, -d.y() / len, -1.0);
      jtj.noalias() += weights[k] * jac * jac.transpose();
      jtr.noalias() += weights[k] * jac * (len - r);
    }
    Eigen::LDLT<Eigen::Matrix3d> ldlt(jtj);
    const Eigen::Vector3d delta = ldlt.solve(-jtr);
    if (ldlt.info() != Eigen::Success || !delta.allFinite())
    {
      break;
    }
    c += delta.head<2>();
    r += delta.z();
    if (delta.norm() < 1e-6 * scale)
    {
      break;
    }
  }
} // BiweightCircle

/// The end axis's six parameters p around a first guess (EndPoint, the unit direction A0,
/// E1 and E2 normal to it): A = EndPoint + p0 E1 + p1 E2, a = normalize(A0 + p2 E1 + p3 E2),
/// k = p4 E1 + p5 E2 made normal to a.
struct AxisModel
{
  Eigen::Vector3d EndPoint, A0, E1, E2;

  void Geometry(const Vector6d& p, Eigen::Vector3d& A, Eigen::Vector3d& a, Eigen::Vector3d& k) const
  {
    A = this->EndPoint + p[0] * this->E1 + p[1] * this->E2;
    a = (this->A0 + p[2] * this->E1 + p[3] * this->E2).normalized();
    k = p[4] * this->E1 + p[5] * this->E2;
    k -= k.dot(a) * a;
  }

  /// Each wall point's coordinate h along the axis (projection on the tangent line, refined
  /// once) and distance rho from the axis.
  void Coordinates(const Vector6d& p, const std::vector<Eigen::Vector3d>& wall,
    std::vector<double>& hOut, std::vector<double>& rhoOut) const
  {
    Eigen::Vector3d A, a, k;
    this->Geometry(p, A, a, k);
    for (std::size_t j = 0; j < wall.size(); ++j)
    {
      double hj = (wall[j] - A).dot(a);
      const Eigen::Vector3d tangent = (a + hj * k).normalized();
      const Eigen::Vector3d foot = A + hj * a + 0.5 * hj * hj * k;
      hj += (wall[j] - foot).dot(tangent);
      hOut[j] = hj;
      rhoOut[j] = (wall[j] - (A + hj * a + 0.5 * hj * hj * k)).norm();
    }
  }
};

/// The radius profile r(h): piecewise linear on Knots uniform knots from HLo, Step apart.
struct RadiusProfile
{
  double HLo = 0.0, Step = 1.0;
  int Knots = 2;
  Eigen::VectorXd Values;

  /// Knot k0 before h and the fraction f of the way to the next (clamped to the knots).
  void Hat(double hj, int& k0, double& f) const
  {
    const double u =
      std::min(std::max((hj - this->HLo) / this->Step, 0.0), this->Knots - 1.0 - 1e-9);
    k0 = static_cast<int>(u);
    f = u - k0;
  }

  double At(double hj) const
  {
    int k0;
    double f;
    this->Hat(hj, k0, f);
    return (1.0 - f) * this->Values[k0] + f * this->Values[k0 + 1];
  }

  /// Weighted least squares on the hat functions, with a light second-difference penalty so
  /// knots without points follow their neighbours. False when the solution is not finite.
  bool Fit(
    const std::vector<double>& h, const std::vector<double>& rho, const std::vector<double>& weight)
  {
    const int knots = this->Knots;
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(knots, knots);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(knots);
    for (std::size_t j = 0; j < h.size(); ++j)
    {
      int k0;
      double f;
      this->Hat(h[j], k0, f);
      const double w = weight[j];
      normal(k0, k0) += w * (1 - f) * (1 - f);
      normal(k0, k0 + 1) += w * (1 - f) * f;
      normal(k0 + 1, k0) += w * (1 - f) * f;
      normal(k0 + 1, k0 + 1) += w * f * f;
      rhs[k0] += w * (1 - f) * rho[j];
      rhs[k0 + 1] += w * f * rho[j];
    }
    const double penalty = 1e-3 * (normal.trace() / knots + 1e-12);
    for (int k = 1; k + 1 < knots; ++k)
    {
      const int idx[3] = { k - 1, k, k + 1 };
      const double c[3] = { 1.0, -2.0, 1.0 };
      for (int u = 0; u < 3; ++u)
      {
        for (int v = 0; v < 3; ++v)
        {
          normal(idx[u], idx[v]) += penalty * c[u] * c[v];
        }
      }
    }
    this->Values = normal.ldlt().solve(rhs);
    return this->Values.allFinite();
  }
};

/// The profile's knots over the wall points' range of h (every 1.5 mm or 2 voxels), all at
/// the median distance.
RadiusProfile InitialProfile(
  const std::vector<double>& h, const std::vector<double>& rho, double minSpacing)
{
  RadiusProfile profile;
  profile.HLo = *std::min_element(h.begin(), h.end()) - 1e-6;
  const double hHi = *std::max_element(h.begin(), h.end()) + 1e-6;
  const double knotSpacing = std::max(1.5, 2.0 * minSpacing);
  profile.Knots = std::max(2, static_cast<int>(std::ceil((hHi - profile.HLo) / knotSpacing)) + 1);
  profile.Step = (hHi - profile.HLo) / (profile.Knots - 1);
  profile.Values = Eigen::VectorXd::Constant(profile.Knots, Median(rho));
  return profile;
} // InitialProfile

/// One Gauss-Newton step on the axis parameters, the profile held fixed, with the Jacobian
/// of the residuals rho - r(h) by forward differences. Not finite when the step fails.
Vector6d AxisStep(const AxisModel& model, const RadiusProfile& profile,
  const std::vector<Eigen::Vector3d>& wall, const Vector6d& p, const std::vector<double>& residual,
  const std::vector<double>& weight)
{
  const std::size_t m = wall.size();
  Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
  Vector6d jtr = Vector6d::Zero();
  std::vector<Eigen::Matrix<double, 6, 1>> jac(m);
  std::vector<double> hd(m), rd(m);
  const double deltas[6] = { 1e-4, 1e-4, 1e-5, 1e-5, 1e-6, 1e-6 };
  for (int c = 0; c < 6; ++c)
  {
    Vector6d q = p;
    q[c] += deltas[c];
    model.Coordinates(q, wall, hd, rd);
    for (std::size_t j = 0; j < m; ++j)
    {
      jac[j][c] = ((rd[j] - profile.At(hd[j])) - residual[j]) / deltas[c];
    }
  }
  for (std::size_t j = 0; j < m; ++j)
  {
    if (weight[j] > 0.0)
    {
      jtj.noalias() += weight[j] * jac[j] * jac[j].transpose();
      jtr.noalias() += weight[j] * jac[j] * residual[j];
    }
  }
  jtj.diagonal() += Vector6d::Constant(1e-9 * (jtj.trace() / 6.0 + 1e-12));
  return jtj.ldlt().solve(-jtr);
} // AxisStep

} // namespace

double TukeyBiweight(double residual, double scale)
{
  const double u = residual / (4.685 * scale);
  return std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
}

CircleFit RobustCircleFit(const std::vector<Eigen::Vector2d>& q, double minScale)
{
  CircleFit fit;
  const std::size_t n = q.size();
  if (n < 8)
  {
    return fit;
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0.0;
  const double bestMedian = LeastMedianCircle(q, c, r);
  if (!std::isfinite(bestMedian))
  {
    return fit;
  }
  const double scale = std::max(minScale, 1.4826 * (1.0 + 5.0 / (n - 3.0)) * bestMedian);
  std::vector<double> weights(n, 0.0);
  BiweightCircle(q, scale, c, r, weights);
  fit.Inliers = CountPositive(weights);
  fit.Centre = c;
  fit.Radius = r;
  fit.Ok = std::isfinite(r) && r > 0.0 && c.allFinite();
  return fit;
}

EndAxis FitEndAxis(const std::vector<Eigen::Vector3d>& wall, const Eigen::Vector3d& endPoint,
  const Eigen::Vector3d& a0, double minSpacing)
{
  EndAxis axis;
  const std::size_t m = wall.size();
  AxisModel model;
  model.EndPoint = endPoint;
  model.A0 = a0;
  model.E1 = AnyPerpendicular(a0);
  model.E2 = a0.cross(model.E1);

  Vector6d p = Vector6d::Zero();
  std::vector<double> h(m), rho(m);
  model.Coordinates(p, wall, h, rho);
  RadiusProfile profile = InitialProfile(h, rho, minSpacing);
  std::vector<double> weight(m, 1.0), residual(m), absResidual(m);
  const double minScale = 0.1 * minSpacing;
  for (int iteration = 0; iteration < 25; ++iteration)
  {
    if (!profile.Fit(h, rho, weight))
    {
      return axis;
    }
    // Residuals, their scale, and the weights.
    for (std::size_t j = 0; j < m; ++j)
    {
      residual[j] = rho[j] - profile.At(h[j]);
      absResidual[j] = std::abs(residual[j]);
    }
    const double scale = std::max(minScale, 1.4826 * Median(absResidual));
    for (std::size_t j = 0; j < m; ++j)
    {
      weight[j] = TukeyBiweight(residual[j], scale);
    }
    const Vector6d delta = AxisStep(model, profile, wall, p, residual, weight);
    if (!delta.allFinite())
    {
      return axis;
    }
    p += delta;
    model.Coordinates(p, wall, h, rho);
    if (delta.head<2>().norm() < 1e-4 * minSpacing && delta.segment<2>(2).norm() < 1e-6 &&
      iteration >= 3)
    {
      break;
    }
  }
  model.Geometry(p, axis.A, axis.Direction, axis.Bend);
  axis.Points = static_cast<int>(m);
  axis.Inliers = CountPositive(weight);
  const double medianRadius = Median(rho);
  axis.Ok = p.allFinite() && axis.Inliers >= 0.5 * m && p.head<2>().norm() <= 0.5 * medianRadius &&
    axis.Direction.dot(a0) >= std::cos(M_PI / 6.0) && axis.Bend.norm() * medianRadius < 1.0;
  return axis;
}

} // namespace centerline
} // namespace foldremoval
