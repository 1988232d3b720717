#include "Centerline.h"

#include "CenterlineGraph.h"
#include "CenterlinePath.h"
#include "CenterlineSampler.h"
#include "CenterlineWallFit.h"
#include "ParallelFor.h"
#include "ProgressReporter.h"
#include "Statistics.h"
#include "VoxelComponents.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace foldremoval
{
namespace
{

using centerline::CarryDisplacement;
using centerline::CircleFit;
using centerline::EndAxis;
using centerline::ExtendToFace;
using centerline::kInfinity;
using centerline::LargestDeviation;
using centerline::LumenGraph;
using centerline::RemoveDuplicates;
using centerline::ResampleUniform;
using centerline::ScalarSampler;
using centerline::SmoothPath;

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string FormatPoint(const Eigen::Vector3d& p)
{
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

// ---------------------------------------------------------------------------------------
// Input.

/// Throws std::invalid_argument naming the first problem with the volume or the options.
void ValidateInput(const VolumeGrid& grid, const void* scalars, const CenterlineOptions& options)
{
  for (int a = 0; a < 3; ++a)
  {
    if (grid.Dimensions[a] < 3)
    {
      std::ostringstream msg;
      msg << "Colon centerline: the volume is too small (" << grid.Dimensions[0] << " x "
          << grid.Dimensions[1] << " x " << grid.Dimensions[2]
          << " voxels); it needs at least 3 voxels along every axis. "
          << "Give a 3-D CT volume that contains the colon segment.";
      throw std::invalid_argument(msg.str());
    }
    if (!(grid.Spacing[a] > 0.0) || !std::isfinite(grid.Spacing[a]) ||
      !std::isfinite(grid.Origin[a]))
    {
      throw std::invalid_argument(
        "Colon centerline: the volume's spacing must be positive and finite and "
        "its origin finite; fix the image's spacing/origin.");
    }
  }
  if (scalars == nullptr)
  {
    throw std::invalid_argument(
      "Colon centerline: the volume has no scalar values; select the CT array (HU).");
  }
  if (!(options.SampleSpacing > 0.0) || !std::isfinite(options.SampleSpacing))
  {
    throw std::invalid_argument(
      "Colon centerline: the sample spacing must be a positive number of mm.");
  }
  if (!(options.CostExponent > 0.0) || !(options.CostEpsilon > 0.0))
  {
    throw std::invalid_argument(
      "Colon centerline: the cost exponent and epsilon must be positive.");
  }
  if (options.StartPoint.has_value() != options.EndPoint.has_value())
  {
    throw std::invalid_argument(
      "Colon centerline: give both end points (start and end) or neither.");
  }
  if (!std::isfinite(options.Isovalue))
  {
    throw std::invalid_argument("Colon centerline: the isovalue must be a finite number (HU).");
  }
} // ValidateInput

/// The voxel nearest to a world point; throws, naming the point as `what`, when it lies
/// outside the volume.
std::array<int, 3> WorldToVoxel(const VolumeGrid& grid, const Eigen::Vector3d& p, const char* what)
{
  std::array<int, 3> v;
  for (int a = 0; a < 3; ++a)
  {
    const double u = (p[a] - grid.Origin[a]) / grid.Spacing[a];
    if (!std::isfinite(u) || u < -0.5 || u > grid.Dimensions[a] - 0.5)
    {
      std::ostringstream msg;
      Eigen::Vector3d lo, hi;
      for (int b = 0; b < 3; ++b)
      {
        lo[b] = grid.Origin[b];
        hi[b] = grid.Origin[b] + (grid.Dimensions[b] - 1) * grid.Spacing[b];
      }
      msg << "Colon centerline: the " << what << " " << FormatPoint(p)
          << " lies outside the volume, whose "
          << "voxel centres span " << FormatPoint(lo) << " to " << FormatPoint(hi)
          << " mm. Place it inside the lumen, in the volume's world coordinates.";
      throw std::invalid_argument(msg.str());
    }
    v[a] = std::min(grid.Dimensions[a] - 1, std::max(0, static_cast<int>(std::lround(u))));
  }
  return v;
} // WorldToVoxel

template <typename T>
double VoxelValue(const VolumeGrid& grid, const T* scalars, const std::array<int, 3>& v)
{
  return static_cast<double>(scalars[v[0] +
    static_cast<std::int64_t>(grid.Dimensions[0]) *
      (v[1] + static_cast<std::int64_t>(grid.Dimensions[1]) * v[2])]);
}

/// World position (mm) of a node's voxel centre.
Eigen::Vector3d NodeWorld(const LumenGraph& g, const VolumeGrid& grid, std::int32_t node)
{
  const auto v = g.VolumeIndex(node);
  return Eigen::Vector3d(grid.Origin[0] + v[0] * grid.Spacing[0],
    grid.Origin[1] + v[1] * grid.Spacing[1], grid.Origin[2] + v[2] * grid.Spacing[2]);
}

// ---------------------------------------------------------------------------------------
// Steps 1 and 2: the air and its lumen component.

/// Labels the voxels below the isovalue into 6-connected components. Throws when there is
/// no air or no wall; reports progress up to 0.2.
template <typename T>
void LabelAir(const VolumeGrid& grid, const T* scalars, const CenterlineOptions& options,
  int threads, VoxelComponents& air)
{
  const std::int64_t totalVoxels =
    static_cast<std::int64_t>(grid.Dimensions[0]) * grid.Dimensions[1] * grid.Dimensions[2];
  air.SetNumberOfThreads(threads);
  const bool labelled = air.LabelBelow(scalars, grid.Dimensions, options.Isovalue,
    [&options](double fraction) { return !options.Progress || options.Progress(0.2 * fraction); });
  if (!labelled)
  {
    throw AbortRequested();
  }
  if (air.NumberOfVoxelsBelow() == 0)
  {
    std::ostringstream msg;
    msg << "Colon centerline: no voxel is below the isovalue " << options.Isovalue
        << " HU, so there is no air (lumen) in the volume. Check that the selected array is in "
           "Hounsfield units and that the isovalue lies between air (about -1000 HU) and tissue.";
    throw std::invalid_argument(msg.str());
  }
  if (air.NumberOfVoxelsBelow() == totalVoxels)
  {
    std::ostringstream msg;
    msg << "Colon centerline: every voxel is below the isovalue " << options.Isovalue
        << " HU, so there is no wall. Check the isovalue and that the array is in Hounsfield "
           "units.";
    throw std::invalid_argument(msg.str());
  }
} // LabelAir

/// The lumen component, by the rule shared with the lumen-surface filter
/// (SelectLumenComponent, VoxelComponents.h); a user point (the seed, else the start point)
/// stands for the air voxel nearest to it within two voxels. Throws when there is none or
/// it is too small for a centerline.
template <typename T>
int SelectLumen(const VolumeGrid& grid, const T* scalars, const CenterlineOptions& options,
  const VoxelComponents& air)
{
  const Eigen::Vector3d* userPoint = options.Seed ? &*options.Seed
    : options.StartPoint                          ? &*options.StartPoint
                                                  : nullptr;
  const char* userPointName = options.Seed ? "seed point" : "start point";
  std::optional<LumenSeed> seed;
  if (userPoint)
  {
    seed = LumenSeed{ WorldToVoxel(grid, *userPoint, userPointName), 2, grid.Spacing };
  }
  std::string whyNot;
  const int lumen = SelectLumenComponent(air, seed, &whyNot);
  if (lumen < 0)
  {
    std::ostringstream msg;
    msg << "Colon centerline: ";
    if (seed)
    {
      msg << "the " << userPointName << " " << FormatPoint(*userPoint)
          << " mm picks the lumen component; its voxel holds "
          << VoxelValue(grid, scalars, seed->Voxel) << " HU (isovalue " << options.Isovalue
          << " HU): ";
    }
    msg << whyNot;
    throw std::invalid_argument(msg.str());
  }
  const std::int64_t voxels = air.Size(lumen);
  if (voxels < 27)
  {
    std::ostringstream msg;
    msg << "Colon centerline: the lumen component has only " << voxels
        << " voxels, too few for a centerline. Check the isovalue and the seed point.";
    throw std::invalid_argument(msg.str());
  }
  return lumen;
} // SelectLumen

// ---------------------------------------------------------------------------------------
// Steps 4 and 5: end points and the minimal path.

/// Per-node costs: plain length (for the geodesic sweeps that find caps) and the central
/// cost c = 1 / (eps + (D / Dmax)^p), which grows steeply towards the wall.
struct NodeCosts
{
  std::vector<float> Geodesic, Central;
};

NodeCosts NodeCostsOf(const LumenGraph& g, const CenterlineOptions& options)
{
  const std::int64_t nodes = g.Nodes();
  NodeCosts costs;
  costs.Geodesic.assign(nodes, 1.0f);
  costs.Central.resize(nodes);
  const double dMax = std::max(1e-9, static_cast<double>(g.DMax));
  for (std::int64_t i = 0; i < nodes; ++i)
  {
    costs.Central[i] = static_cast<float>(
      1.0 / (options.CostEpsilon + std::pow(g.D[i] / dMax, options.CostExponent)));
  }
  return costs;
} // NodeCostsOf

/// The component's node nearest to a user end point, within two voxels of its voxel;
/// throws, naming the point as `what`, when there is none.
template <typename T>
std::int32_t SnapToLumen(const LumenGraph& g, const VolumeGrid& grid, const T* scalars,
  const CenterlineOptions& options, const Eigen::Vector3d& p, const char* what)
{
  const auto v = WorldToVoxel(grid, p, what);
  std::int32_t best = -1;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (int dz = -2; dz <= 2; ++dz)
  {
    for (int dy = -2; dy <= 2; ++dy)
    {
      for (int dx = -2; dx <= 2; ++dx)
      {
        const std::int32_t node = g.NodeAt(v[0] + dx, v[1] + dy, v[2] + dz);
        const double d =
          std::hypot(dx * grid.Spacing[0], dy * grid.Spacing[1], dz * grid.Spacing[2]);
        if (node >= 0 && d < bestDistance)
        {
          bestDistance = d;
          best = node;
        }
      }
    }
  }
  if (best < 0)
  {
    std::ostringstream msg;
    msg << "Colon centerline: the " << what << " " << FormatPoint(p)
        << (VoxelValue(grid, scalars, v) < options.Isovalue
               ? " lies in air that is not connected to the lumen"
               : " lies in tissue (not below the isovalue)")
        << "; the path cannot reach it. Place both end points inside the same air-filled lumen"
        << (options.Seed ? " as the seed point." : ".");
    throw std::invalid_argument(msg.str());
  }
  return best;
} // SnapToLumen

struct EndNodes
{
  std::int32_t Start = -1;
  std::int32_t End = -1;
};

/// The end points' nodes and how they were found (method): the user's points; else the two
/// largest crossings of the volume's faces; else a face crossing and the cap farthest from
/// it; else the two caps of a closed lumen (two geodesic sweeps from its widest voxel).
/// Reports progress from 0.5 to 0.6 during the sweeps.
template <typename T>
EndNodes FindEndNodes(const LumenGraph& g, const VolumeGrid& grid, const T* scalars,
  const CenterlineOptions& options, const std::vector<float>& geodesicCost,
  const ProgressReporter& progress, std::string& method)
{
  const float minSpacing =
    static_cast<float>(std::min({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] }));
  EndNodes ends;
  std::vector<float> dist;
  std::vector<std::int32_t> parent;
  if (options.StartPoint)
  {
    ends.Start = SnapToLumen(g, grid, scalars, options, *options.StartPoint, "start point");
    ends.End = SnapToLumen(g, grid, scalars, options, *options.EndPoint, "end point");
    method = "user";
  }
  else
  {
    const auto patches = centerline::FacePatches(g, grid);
    if (patches.size() >= 2)
    {
      ends.Start = patches[0].second;
      ends.End = patches[1].second;
      method = "faces";
    }
    else if (patches.size() == 1)
    {
      ends.Start = patches[0].second;
      centerline::ShortestPaths(g, ends.Start, -1, geodesicCost, dist, parent, progress, 0.5, 0.6);
      ends.End = centerline::CapCentre(g, dist, minSpacing);
      method = "faces+farthest";
    }
    else
    {
      const std::int32_t centre =
        static_cast<std::int32_t>(std::max_element(g.D.begin(), g.D.end()) - g.D.begin());
      centerline::ShortestPaths(g, centre, -1, geodesicCost, dist, parent, progress, 0.5, 0.55);
      ends.Start = centerline::CapCentre(g, dist, minSpacing);
      centerline::ShortestPaths(g, ends.Start, -1, geodesicCost, dist, parent, progress, 0.55, 0.6);
      ends.End = centerline::CapCentre(g, dist, minSpacing);
      method = "farthest";
    }
  }
  if (ends.Start == ends.End)
  {
    throw std::invalid_argument(
      "Colon centerline: the two end points fall on the same voxel; give end points "
      "at the two ends of the colon segment.");
  }
  return ends;
} // FindEndNodes

/// The minimal path's nodes from the start to the end (Dijkstra with the central cost);
/// throws when the end is not reached. Reports progress from 0.6 to 0.8.
std::vector<std::int32_t> MinimalPath(const LumenGraph& g, const EndNodes& ends,
  const std::vector<float>& centralCost, const ProgressReporter& progress)
{
  std::vector<float> dist;
  std::vector<std::int32_t> parent;
  centerline::ShortestPaths(g, ends.Start, ends.End, centralCost, dist, parent, progress, 0.6, 0.8);
  if (!(dist[ends.End] < kInfinity))
  {
    throw std::invalid_argument(
      "Colon centerline: no path through the lumen connects the end points; place "
      "them in the same air-filled lumen.");
  }
  return centerline::TracePath(parent, ends.Start, ends.End);
} // MinimalPath

/// The path's voxel centres (world mm); throws when it is too short for two samples.
std::vector<Eigen::Vector3d> PathPoints(const LumenGraph& g, const VolumeGrid& grid,
  const std::vector<std::int32_t>& pathNodes, double sampleSpacing)
{
  std::vector<Eigen::Vector3d> points;
  points.reserve(pathNodes.size());
  for (std::int32_t node : pathNodes)
  {
    points.push_back(NodeWorld(g, grid, node));
  }
  const double rawLength = CumulativeArcLength(points).back();
  if (points.size() < 2 || rawLength < 2.0 * sampleSpacing)
  {
    std::ostringstream msg;
    msg << "Colon centerline: the path between the end points is only " << rawLength
        << " mm long, too short for samples every " << sampleSpacing
        << " mm. Give end points farther apart or a smaller sample spacing.";
    throw std::invalid_argument(msg.str());
  }
  return points;
} // PathPoints

// ---------------------------------------------------------------------------------------
// Steps 6 to 8: smoothing, recentring, radius.

/// The lengths (mm) that steps 6 to 8 scale with, from the lumen's median radius along the
/// minimal path.
struct PathScales
{
  double MinSpacing = 0.0, MaxSpacing = 0.0; ///< of the voxels
  double SampleSpacing = 0.0;                ///< of the output
  double MedianRadius = 0.0;                 ///< median distance to the wall along the path
  double Sigma = 0.0;                        ///< smoothing of the minimal path
  double TangentSigma = 0.0;                 ///< smoothing of the path the planes follow
  double FinalSigma = 0.0;                   ///< smoothing of each recentred path
  double EndWindow = 0.0;                    ///< stretch of path the end axes are fitted over
  double RayStep = 0.0, RayMax = 0.0;        ///< march to the wall
};

PathScales PathScalesOf(const LumenGraph& g, const std::vector<std::int32_t>& pathNodes,
  const VolumeGrid& grid, const CenterlineOptions& options)
{
  PathScales scales;
  scales.MinSpacing = std::min({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
  scales.MaxSpacing = std::max({ grid.Spacing[0], grid.Spacing[1], grid.Spacing[2] });
  scales.SampleSpacing = options.SampleSpacing;
  std::vector<double> pathRadii;
  pathRadii.reserve(pathNodes.size());
  for (std::int32_t node : pathNodes)
  {
    pathRadii.push_back(g.D[node]);
  }
  scales.MedianRadius = Median(pathRadii);
  scales.Sigma = options.SmoothingSigma > 0.0
    ? options.SmoothingSigma
    : std::max(2.0 * scales.MaxSpacing, 0.25 * scales.MedianRadius);
  // Tangents over a window wider than a fold, so that a plane tilted on a fold's flank does
  // not tilt the next pass's planes further.
  scales.TangentSigma = std::max(scales.Sigma, 0.75 * scales.MedianRadius);
  // Half a lumen radius: circular arcs stay unbiased and the line's curvature free of kinks
  // between neighbouring circle centres (Documentation/Design/Centerline.md).
  scales.FinalSigma =
    std::max({ options.SampleSpacing, scales.MaxSpacing, 0.5 * scales.MedianRadius });
  scales.EndWindow = 2.0 * scales.MedianRadius;
  scales.RayStep = 0.5 * scales.MinSpacing;
  const double dMax = std::max(1e-9, static_cast<double>(g.DMax));
  scales.RayMax = 3.0 * dMax + 4.0 * scales.MaxSpacing;
  return scales;
} // PathScalesOf

/// Step 6: the minimal path smoothed by local quadratic regression, resampled uniformly.
std::vector<Eigen::Vector3d> SmoothMinimalPath(
  const std::vector<Eigen::Vector3d>& rawPath, const PathScales& scales)
{
  std::vector<Eigen::Vector3d> path = SmoothPath(rawPath, scales.Sigma);
  path = RemoveDuplicates(path, 1e-6 * scales.MinSpacing);
  if (path.size() < 2)
  {
    throw std::invalid_argument(
      "Colon centerline: the smoothed path collapsed to a point; give end points "
      "farther apart or a smaller smoothing sigma.");
  }
  return ResampleUniform(path, scales.SampleSpacing);
} // SmoothMinimalPath

/**
 * Step 7: moves the path's samples to the lumen's centre. Each pass fits a robust circle to
 * the wall in every sample's normal plane, an axis in 3-D at each end, carries the fitted
 * samples' displacement to the others and smooths the result. Ends on the volume's faces
 * are continued onto the face.
 */
template <typename T>
class PathRecentring
{
public:
  PathRecentring(const ScalarSampler<T>& sampler, const VolumeGrid& grid, double isovalue,
    const PathScales& scales, const std::string& endPointMethod, const ProgressReporter& progress)
    : Sampler(sampler)
    , Grid(grid)
    , Isovalue(isovalue)
    , Scales(scales)
    , EndPointMethod(endPointMethod)
    , Progress(progress)
  {
  }

  /// Up to three passes, each with the tangents of the previous pass's path, until the path
  /// moves less than a tenth of a voxel. Returns the samples fitted in the last pass.
  int Recentre(std::vector<Eigen::Vector3d>& path) const
  {
    int fitted = 0;
    for (int pass = 0; pass < 3; ++pass)
    {
      const std::vector<Eigen::Vector3d> before = path;
      fitted = this->Pass(path, 0.9, 0.85 + 0.026 * pass, 0.876 + 0.026 * pass);
      this->ExtendToFaces(path);
      if (fitted == 0 || LargestDeviation(path, before) < 0.1 * this->Scales.MinSpacing)
      {
        break;
      }
    }
    return fitted;
  }

  /// Face ends: the most interior voxel of an oblique crossing sits off the axis; the path
  /// continues along its end tangent onto the face instead.
  void ExtendToFaces(std::vector<Eigen::Vector3d>& path) const
  {
    if (this->EndPointMethod != "faces" && this->EndPointMethod != "faces+farthest")
    {
      return;
    }
    const double reach = std::max(2.0 * this->Scales.MaxSpacing, 0.5 * this->Scales.MedianRadius);
    const std::size_t before = path.size();
    ExtendToFace(path, true, this->Grid, reach);
    if (this->EndPointMethod == "faces")
    {
      ExtendToFace(path, false, this->Grid, reach);
    }
    if (path.size() != before)
    {
      path = RemoveDuplicates(path, 1e-6 * this->Scales.MinSpacing);
      path = ResampleUniform(path, this->Scales.SampleSpacing);
    }
  }

private:
  static constexpr int PlaneRays = 72;
  static constexpr int EndRays = 48;

  /// One pass; samples whose rays cover less than minCoverage of the circle keep no circle.
  /// Returns the number of samples fitted, 0 (path unchanged) when fewer than four are.
  int Pass(std::vector<Eigen::Vector3d>& path, double minCoverage, double progressLo,
    double progressHi) const
  {
    const std::vector<Eigen::Vector3d> tangents =
      PolylineTangents(SmoothPath(path, this->Scales.TangentSigma));
    std::vector<Eigen::Vector3d> moved = path;
    std::vector<double> weight(path.size(), 0.0);
    int count =
      this->FitCircles(path, tangents, minCoverage, progressLo, progressHi, moved, weight);
    const std::vector<double> arc = CumulativeArcLength(path);
    count += this->FitEnds(path, tangents, arc, moved, weight);
    if (count < 4)
    {
      return 0; // nothing to trust: keep the smoothed minimal path
    }
    moved = CarryDisplacement(path, moved, weight, arc, this->Scales.FinalSigma);
    path = SmoothPath(moved, arc, std::vector<double>(moved.size(), 1.0), this->Scales.FinalSigma);
    path = RemoveDuplicates(path, 1e-6 * this->Scales.MinSpacing);
    if (path.size() < 2)
    {
      throw std::invalid_argument(
        "Colon centerline: the recentred path collapsed to a point; turn recentring off.");
    }
    path = ResampleUniform(path, this->Scales.SampleSpacing);
    return count;
  }

  /// Moves each sample in the lumen whose plane holds a trustworthy circle to its centre
  /// (moved, weight 1). Returns how many moved.
  int FitCircles(const std::vector<Eigen::Vector3d>& path,
    const std::vector<Eigen::Vector3d>& tangents, double minCoverage, double progressLo,
    double progressHi, std::vector<Eigen::Vector3d>& moved, std::vector<double>& weight) const
  {
    std::vector<Eigen::Vector2d> wall;
    wall.reserve(PlaneRays);
    int count = 0;
    for (std::size_t i = 0; i < path.size(); ++i)
    {
      if (i % 32 == 0)
      {
        this->Progress.Report(
          progressLo + (progressHi - progressLo) * static_cast<double>(i) / path.size());
      }
      double value;
      if (!this->Sampler.Sample(path[i], value) || !(value < this->Isovalue))
      {
        continue;
      }
      const Eigen::Vector3d e1 = AnyPerpendicular(tangents[i]);
      const Eigen::Vector3d e2 = tangents[i].cross(e1);
      const double largestGap = this->WallInPlane(path[i], e1, e2, wall);
      // Near the volume's faces some rays leave it; a circle fitted to part of the wall
      // cannot tell a fold's flank from the wall, so only (nearly) full circles count.
      if (wall.size() < minCoverage * PlaneRays || largestGap > M_PI)
      {
        continue;
      }
      const CircleFit fit = centerline::RobustCircleFit(wall, 0.1 * this->Scales.MinSpacing);
      if (!fit.Ok || fit.Inliers < 0.25 * PlaneRays || fit.Inliers < 0.5 * wall.size() ||
        fit.Centre.norm() > 0.5 * fit.Radius)
      {
        continue;
      }
      moved[i] = path[i] + fit.Centre.x() * e1 + fit.Centre.y() * e2;
      weight[i] = 1.0;
      ++count;
    }
    return count;
  }

  /// The wall points along PlaneRays rays from p in the plane (e1, e2), in plane
  /// coordinates. Returns the largest angle between consecutive rays that met the wall.
  double WallInPlane(const Eigen::Vector3d& p, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
    std::vector<Eigen::Vector2d>& wall) const
  {
    wall.clear();
    double largestGap = 0.0, firstAngle = -1.0, lastAngle = 0.0;
    for (int k = 0; k < PlaneRays; ++k)
    {
      const double a = 2.0 * M_PI * k / PlaneRays;
      const Eigen::Vector3d u = std::cos(a) * e1 + std::sin(a) * e2;
      const double t = this->Sampler.WallDistance(
        p, u, this->Isovalue, 0.0, this->Scales.RayMax, this->Scales.RayStep);
      if (std::isfinite(t))
      {
        wall.emplace_back(t * std::cos(a), t * std::sin(a));
        if (firstAngle < 0.0)
        {
          firstAngle = a;
        }
        else
        {
          largestGap = std::max(largestGap, a - lastAngle);
        }
        lastAngle = a;
      }
    }
    return std::max(largestGap, firstAngle + 2.0 * M_PI - lastAngle);
  }

  /// Ends: the samples within half the window of each end take the nearest point of the
  /// axis fitted over the window, in place of their circles. Returns how many samples
  /// without a circle that adds.
  int FitEnds(const std::vector<Eigen::Vector3d>& path,
    const std::vector<Eigen::Vector3d>& tangents, const std::vector<double>& arc,
    std::vector<Eigen::Vector3d>& moved, std::vector<double>& weight) const
  {
    const double window = std::min(this->Scales.EndWindow, 0.5 * arc.back());
    int added = 0;
    for (const bool atStart : { true, false })
    {
      const EndAxis axis = this->AxisNearEnd(path, tangents, arc, atStart, window);
      if (!axis.Ok)
      {
        continue;
      }
      for (std::size_t k = 0; k < path.size(); ++k)
      {
        const std::size_t i = atStart ? k : path.size() - 1 - k;
        if ((atStart ? arc[i] : arc.back() - arc[i]) > 0.5 * window)
        {
          break;
        }
        added += weight[i] > 0.0 ? 0 : 1;
        moved[i] = axis.Nearest(path[i]);
        weight[i] = 1.0;
      }
    }
    return added;
  }

  /// The lumen's axis fitted to the wall points found along EndRays rays in the normal
  /// planes of the samples within `window` of an end (centerline::FitEndAxis). Not Ok when
  /// there are fewer than six samples or six samples' worth of wall points.
  EndAxis AxisNearEnd(const std::vector<Eigen::Vector3d>& path,
    const std::vector<Eigen::Vector3d>& tangents, const std::vector<double>& arc, bool atStart,
    double window) const
  {
    const std::size_t n = path.size();
    std::vector<std::size_t> samples;
    for (std::size_t k = 0; k < n; ++k)
    {
      const std::size_t i = atStart ? k : n - 1 - k;
      const double fromEnd = atStart ? arc[i] : arc.back() - arc[i];
      if (fromEnd > window)
      {
        break;
      }
      samples.push_back(i);
    }
    if (samples.size() < 6)
    {
      return EndAxis();
    }
    std::vector<Eigen::Vector3d> wall;
    wall.reserve(EndRays * samples.size());
    for (const std::size_t i : samples)
    {
      const Eigen::Vector3d u1 = AnyPerpendicular(tangents[i]), u2 = tangents[i].cross(u1);
      for (int r = 0; r < EndRays; ++r)
      {
        const double angle = 2.0 * M_PI * r / EndRays;
        const Eigen::Vector3d u = std::cos(angle) * u1 + std::sin(angle) * u2;
        const double t = this->Sampler.WallDistance(
          path[i], u, this->Isovalue, 0.0, this->Scales.RayMax, this->Scales.RayStep);
        if (std::isfinite(t))
        {
          wall.push_back(path[i] + t * u);
        }
      }
    }
    if (wall.size() < 6 * EndRays)
    {
      return EndAxis();
    }
    const Eigen::Vector3d endPoint = path[samples.front()];
    const Eigen::Vector3d a0 = (path[samples.back()] - endPoint).normalized();
    return centerline::FitEndAxis(wall, endPoint, a0, this->Scales.MinSpacing);
  }

  const ScalarSampler<T>& Sampler;
  const VolumeGrid& Grid;
  const double Isovalue;
  const PathScales& Scales;
  const std::string& EndPointMethod;
  const ProgressReporter& Progress;
};

/// count directions spread evenly over the unit sphere (Fibonacci lattice).
std::vector<Eigen::Vector3d> FibonacciDirections(int count)
{
  std::vector<Eigen::Vector3d> dirs(count);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k)
  {
    const double z = 1.0 - 2.0 * (k + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs[k] = Eigen::Vector3d(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  return dirs;
} // FibonacciDirections

/// Step 8: per point, the distance to the nearest wall point in 3-D (isovalue crossing
/// along 256 directions; 0 where none meets the wall). The march may start just short of
/// the distance the distance transform guarantees is free of tissue.
template <typename T>
std::vector<double> WallRadii(const std::vector<Eigen::Vector3d>& path, const LumenGraph& g,
  const VolumeGrid& grid, const ScalarSampler<T>& sampler, double isovalue,
  const PathScales& scales)
{
  const std::vector<Eigen::Vector3d> directions = FibonacciDirections(256);
  const double cellDiagonal = std::sqrt(grid.Spacing[0] * grid.Spacing[0] +
    grid.Spacing[1] * grid.Spacing[1] + grid.Spacing[2] * grid.Spacing[2]);
  std::vector<double> radius(path.size());
  for (std::size_t i = 0; i < path.size(); ++i)
  {
    double tStart = 0.0;
    std::array<int, 3> v;
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      const double u = (path[i][a] - grid.Origin[a]) / grid.Spacing[a];
      v[a] = static_cast<int>(std::lround(u));
      inside = inside && v[a] >= 0 && v[a] < grid.Dimensions[a];
    }
    if (inside)
    {
      const std::int32_t node = g.NodeAt(v[0], v[1], v[2]);
      if (node >= 0)
      {
        const double offset = (path[i] - NodeWorld(g, grid, node)).norm();
        tStart = std::max(0.0, g.D[node] - offset - cellDiagonal);
      }
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& u : directions)
    {
      nearest = std::min(nearest,
        sampler.WallDistance(
          path[i], u, isovalue, tStart, std::min(scales.RayMax, nearest), scales.RayStep));
    }
    radius[i] = std::isfinite(nearest) ? nearest : 0.0;
  }
  return radius;
} // WallRadii

} // namespace

// -----------------------------------------------------------------------------------------

template <typename T>
CenterlineResult ComputeCenterline(
  const VolumeGrid& grid, const T* scalars, const CenterlineOptions& options)
{
  ValidateInput(grid, scalars, options);
  CenterlineResult result;
  const ProgressReporter progress(options.Progress);
  const int threads = ThreadCount(options.NumberOfThreads);
  try
  {
    // Steps 1 and 2: mask, components and the lumen component.
    auto start = Clock::now();
    progress.Report(0.0);
    VoxelComponents air;
    LabelAir(grid, scalars, options, threads, air);
    result.NumberOfAirComponents = air.NumberOfComponents();
    const int lumen = SelectLumen(grid, scalars, options, air);
    result.LumenVoxels = air.Size(lumen);
    result.StageSeconds[0] = SecondsSince(start);

    // Step 3: distance transform and graph.
    start = Clock::now();
    const LumenGraph g = centerline::BuildLumenGraph(air, lumen, grid, threads, progress);
    result.StageSeconds[1] = SecondsSince(start);

    // Steps 4 and 5: end points and minimal path.
    start = Clock::now();
    const NodeCosts costs = NodeCostsOf(g, options);
    const EndNodes ends =
      FindEndNodes(g, grid, scalars, options, costs.Geodesic, progress, result.EndPointMethod);
    const std::vector<std::int32_t> pathNodes = MinimalPath(g, ends, costs.Central, progress);
    result.RawPath = PathPoints(g, grid, pathNodes, options.SampleSpacing);
    result.StageSeconds[2] = SecondsSince(start);
    progress.Report(0.8);

    // Steps 6 to 8: smoothing, recentring, resampling, radius, frames.
    start = Clock::now();
    const PathScales scales = PathScalesOf(g, pathNodes, grid, options);
    std::vector<Eigen::Vector3d> path = SmoothMinimalPath(result.RawPath, scales);
    progress.Report(0.85);
    const ScalarSampler<T> sampler(grid, scalars);
    const PathRecentring<T> recentring(
      sampler, grid, options.Isovalue, scales, result.EndPointMethod, progress);
    if (options.Recenter && path.size() >= 3)
    {
      result.RecenteredSamples = recentring.Recentre(path);
    }
    recentring.ExtendToFaces(path);
    progress.Report(0.93);
    result.Radius = WallRadii(path, g, grid, sampler, options.Isovalue, scales);
    result.Points = path;
    result.ArcLength = CumulativeArcLength(path);
    result.Frames = RotationMinimizingFrames(path, options.InitialNormal);
    result.StageSeconds[3] = SecondsSince(start);
    progress.Report(1.0);
  }
  catch (const AbortRequested&)
  {
    CenterlineResult aborted;
    aborted.Aborted = true;
    return aborted;
  }
  return result;
}

template CenterlineResult ComputeCenterline<float>(
  const VolumeGrid&, const float*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<double>(
  const VolumeGrid&, const double*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<std::int16_t>(
  const VolumeGrid&, const std::int16_t*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<std::uint16_t>(
  const VolumeGrid&, const std::uint16_t*, const CenterlineOptions&);
template CenterlineResult ComputeCenterline<std::int32_t>(
  const VolumeGrid&, const std::int32_t*, const CenterlineOptions&);

} // namespace foldremoval
