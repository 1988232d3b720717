#include "CenterlineClosedEnds.h"

#include "CenterlineWallFit.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace foldremoval
{
namespace
{

constexpr double Pi = 3.14159265358979323846;

/// Whether a world point lies within a voxel of one of the volume's faces.
bool NearVolumeFace(const VolumeGrid& grid, const Eigen::Vector3d& p)
{
  for (int a = 0; a < 3; ++a)
  {
    const double u = (p[a] - grid.Origin[a]) / grid.Spacing[a];
    if (u < 1.0 || u > grid.Dimensions[a] - 2.0)
    {
      return true;
    }
  }
  return false;
}

/// Distance from p along unit u to where the value first reaches the isovalue (marched in
/// steps of h up to tMax, refined by bisection); +inf when none is met.
double WallDistance(const VolumeValueAt& value, const Eigen::Vector3d& p, const Eigen::Vector3d& u,
  double isovalue, double h, double tMax)
{
  double previous = 0.0;
  for (double t = h; t <= tMax; t += h)
  {
    if (value(p + t * u) >= isovalue)
    {
      double lo = previous, hi = t;
      for (int k = 0; k < 10; ++k)
      {
        const double mid = 0.5 * (lo + hi);
        (value(p + mid * u) >= isovalue ? hi : lo) = mid;
      }
      return 0.5 * (lo + hi);
    }
    previous = t;
  }
  return std::numeric_limits<double>::infinity();
}

/// Wall points along `rays` rays in the plane across unit t at each sample (samples in the
/// wall give none).
void WallAround(const VolumeValueAt& value, const Eigen::Vector3d& p, const Eigen::Vector3d& t,
  double isovalue, int rays, double h, double tMax, std::vector<Eigen::Vector3d>& wall)
{
  const Eigen::Vector3d e1 = t.unitOrthogonal(), e2 = t.cross(e1);
  for (int r = 0; r < rays; ++r)
  {
    const double a = 2.0 * Pi * r / rays;
    const Eigen::Vector3d u = std::cos(a) * e1 + std::sin(a) * e2;
    const double d = WallDistance(value, p, u, isovalue, h, tMax);
    if (std::isfinite(d))
    {
      wall.push_back(p + d * u);
    }
  }
}

/// The shortest wall distance from p along `rays` rays across unit t (0 when none is met).
double NearestWallAcross(const VolumeValueAt& value, const Eigen::Vector3d& p,
  const Eigen::Vector3d& t, double isovalue, int rays, double h, double tMax)
{
  std::vector<Eigen::Vector3d> wall;
  WallAround(value, p, t, isovalue, rays, h, tMax, wall);
  double nearest = wall.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& w : wall)
  {
    nearest = std::min(nearest, (w - p).norm());
  }
  return nearest;
}

/**
 * One step of the lumen-following continuation: the lumen's axis fitted (FitEndAxis, a
 * surface of revolution around a curved axis with a free radius profile, so folds and the
 * narrowing into a cap are part of the model) to the wall around the last `known` points of
 * the line and around points predicted straight on from its end along t, up to `ahead` mm
 * while they stay in the lumen. Returns the axis points at Step, 2 Step, ... up to half the
 * prediction beyond the end (none when the fit fails) and turns t to the axis's tangent there.
 */
std::vector<Eigen::Vector3d> FollowAxis(const VolumeValueAt& value,
  const std::vector<Eigen::Vector3d>& trail, Eigen::Vector3d& t, const ClosedEndOptions& options,
  std::size_t known, double ahead, double narrow, double h, double tMax, double minSpacing)
{
  const Eigen::Vector3d& end = trail.back();
  std::vector<Eigen::Vector3d> wall;
  const std::size_t first = trail.size() > known ? trail.size() - known : 0;
  for (std::size_t i = first; i < trail.size(); ++i)
  {
    const Eigen::Vector3d chord =
      trail[std::min(i + 1, trail.size() - 1)] - trail[i > first ? i - 1 : i];
    WallAround(value, trail[i], chord.norm() > 0.0 ? Eigen::Vector3d(chord.normalized()) : t,
      options.Isovalue, options.Rays, h, tMax, wall);
  }
  Eigen::Vector3d far = end;
  for (double d = options.Step; d <= ahead + 1e-9; d += options.Step)
  {
    const Eigen::Vector3d q = end + d * t;
    if (!(value(q) < options.Isovalue))
    {
      break;
    }
    std::vector<Eigen::Vector3d> around;
    WallAround(value, q, t, options.Isovalue, options.Rays, h, tMax, around);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& w : around)
    {
      nearest = std::min(nearest, (w - q).norm());
    }
    if (around.empty() || nearest < narrow)
    {
      break; // a cap's apex, or a fold's crest: the fit takes the wall before it
    }
    wall.insert(wall.end(), around.begin(), around.end());
    far = q;
  }
  std::vector<Eigen::Vector3d> steps;
  const double predicted = (far - end).norm();
  if (!(predicted >= options.Step) || wall.size() < 6 * static_cast<std::size_t>(options.Rays))
  {
    return steps;
  }
  // The fit's end is the farthest predicted point, its direction back into the known lumen.
  const centerline::EndAxis axis = centerline::FitEndAxis(wall, far, -t, minSpacing);
  if (!axis.Ok)
  {
    return steps;
  }
  const double hEnd = (end - axis.A).dot(axis.Direction); // the line's end, h > 0
  for (double d = options.Step; d <= 0.5 * predicted + 1e-9; d += options.Step)
  {
    steps.push_back(axis.At(hEnd - d));
  }
  if (!steps.empty())
  {
    const double hLast = hEnd - options.Step * static_cast<double>(steps.size());
    t = -(axis.Direction + hLast * axis.Bend).normalized();
  }
  return steps;
}

} // namespace

int ExtendClosedEnds(CenterlineResult& line, const VolumeGrid& grid, const VolumeValueAt& value,
  const ClosedEndOptions& options, const Eigen::Vector3d& initialNormal)
{
  if (line.Points.size() < 3 || line.Radius.size() != line.Points.size() || !(options.Step > 0.0))
  {
    return 0;
  }
  const double largest = *std::max_element(line.Radius.begin(), line.Radius.end());
  const double maxExtension = options.MaximumRadii * largest;
  const double minSpacing = std::min({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
  const double h = 0.25 * minSpacing;
  const double tMax = 3.0 * largest + 4.0 * h;
  int added = 0;
  for (const bool atEnd : { false, true })
  {
    std::vector<Eigen::Vector3d>& pts = line.Points;
    const std::size_t n = pts.size();
    // The line from its far end towards this end (which is trail.back()).
    std::vector<Eigen::Vector3d> trail(pts.begin(), pts.end());
    if (!atEnd)
    {
      std::reverse(trail.begin(), trail.end());
    }
    if (NearVolumeFace(grid, trail.back()) || !((trail[n - 1] - trail[n - 3]).norm() > 0.0))
    {
      continue;
    }
    // The window of each fit: about half a lumen diameter known, as much predicted.
    const std::vector<double> radii(
      atEnd ? line.Radius.end() - std::min<std::size_t>(n, 10) : line.Radius.begin(),
      atEnd ? line.Radius.end() : line.Radius.begin() + std::min<std::size_t>(n, 10));
    std::vector<double> sorted = radii;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double typical = sorted[sorted.size() / 2];
    const double window = std::clamp(typical, 4.0, 12.0);
    const std::size_t known = static_cast<std::size_t>(std::ceil(window / options.Step)) + 1;
    Eigen::Vector3d t = (trail[n - 1] - trail[n - 3]).normalized();
    std::vector<Eigen::Vector3d> extension;
    double reached = 0.0;
    while (reached + options.Step <= maxExtension + 1e-9)
    {
      std::vector<Eigen::Vector3d> steps;
      Eigen::Vector3d next = t;
      if (options.FollowLumen)
      {
        steps = FollowAxis(
          value, trail, next, options, known, window, 0.5 * typical, h, tMax, minSpacing);
      }
      if (steps.empty())
      {
        steps.push_back(trail.back() + options.Step * t); // straight on
      }
      bool stop = false;
      for (std::size_t k = 0; k < steps.size() && !stop; ++k)
      {
        const Eigen::Vector3d along =
          k + 1 < steps.size() ? Eigen::Vector3d((steps[k + 1] - steps[k]).normalized()) : next;
        // Added while the point a step further still lies in the lumen.
        if (!(value(steps[k]) < options.Isovalue) ||
          !(value(steps[k] + options.Step * along) < options.Isovalue) ||
          reached + options.Step > maxExtension + 1e-9)
        {
          stop = true;
          break;
        }
        extension.push_back(steps[k]);
        trail.push_back(steps[k]);
        reached += options.Step;
      }
      if (stop)
      {
        break;
      }
      t = next;
    }
    std::vector<double> wallRadii;
    for (std::size_t k = 0; k < extension.size(); ++k)
    {
      const Eigen::Vector3d& previous = k > 0 ? extension[k - 1] : trail[n - 1];
      const Eigen::Vector3d across = (extension[k] - previous).normalized();
      wallRadii.push_back(
        NearestWallAcross(value, extension[k], across, options.Isovalue, 16, h, tMax));
    }
    added += static_cast<int>(extension.size());
    if (atEnd)
    {
      pts.insert(pts.end(), extension.begin(), extension.end());
      line.Radius.insert(line.Radius.end(), wallRadii.begin(), wallRadii.end());
    }
    else
    {
      pts.insert(pts.begin(), extension.rbegin(), extension.rend());
      line.Radius.insert(line.Radius.begin(), wallRadii.rbegin(), wallRadii.rend());
    }
  }
  if (added > 0)
  {
    line.ArcLength = CumulativeArcLength(line.Points);
    line.Frames = RotationMinimizingFrames(line.Points, initialNormal);
  }
  return added;
}

} // namespace foldremoval
