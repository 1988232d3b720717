#include "FoldGrowth.h"

#include "FeatureMetrics.h"
#include "SheetHeightField.h"
#include "SurfaceCurvature.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace foldremoval
{
namespace
{
using namespace sheet;

/// Nodes of the polyps the curvature finds (caps by their shape index, Fold Metrics'
/// automatic detection): each detected cap's sphere, and every point of the sheet within it
/// (its rim included), marked at its node and the node's neighbours.
std::vector<char> CurvatureCapNodes(const TriangleMesh& mesh, const PointMatrix& sac,
  const HeightGrid& grid, const FoldGrowthOptions& o)
{
  std::vector<char> marked(grid.Values.size(), 0);
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(mesh, SurfaceCurvatureOptions());
  const DetectedFeatures detected = DetectFeatures(mesh, curvature, FeatureDetectionOptions());
  std::vector<std::vector<Eigen::Vector3d>> capPoints(
    detected.NumberOfFolds + detected.NumberOfPolyps + 1);
  for (Eigen::Index p = 0; p < mesh.NumberOfPoints(); ++p)
  {
    if (detected.FeatureType[p] == static_cast<int>(FeatureKind::Polyp))
    {
      capPoints[detected.FeatureId[p]].push_back(mesh.Points.row(p).transpose());
    }
  }
  MarkSpheres(mesh, sac, grid, MergedCapSpheres(capPoints, o.MaximumPolypDiameter), marked);
  return marked;
}

/// The fold part with a soft cut: 0 below half the minimum fold height, whole above it.
double SoftCut(double f, double minimumHeight)
{
  if (!(minimumHeight > 0.0))
  {
    return std::max(0.0, f);
  }
  const double w = std::clamp((f - 0.5 * minimumHeight) / (0.5 * minimumHeight), 0.0, 1.0);
  return std::max(0.0, f) * w * w * (3.0 - 2.0 * w);
}
/// The rigid motion (R, t) that best maps the points X onto Y (least squares, Kabsch).
void FitRigidMotion(const std::vector<Eigen::Vector3d>& X, const std::vector<Eigen::Vector3d>& Y,
  Eigen::Matrix3d& R, Eigen::Vector3d& t)
{
  Eigen::Vector3d cx = Eigen::Vector3d::Zero(), cy = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < X.size(); ++k)
  {
    cx += X[k];
    cy += Y[k];
  }
  cx /= static_cast<double>(X.size());
  cy /= static_cast<double>(Y.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < X.size(); ++k)
  {
    H += (X[k] - cx) * (Y[k] - cy).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  R = svd.matrixV() * D * svd.matrixU().transpose();
  t = cy - R * cx;
}

/// Each polyp region's rigid motion: the one that best takes its ring (the foot of the polyp
/// and the band around it, ringPoint) where the growth takes the ring's points.
void FitPolypMotions(const TriangleMesh& mesh, const FoldGrowthField& field,
  const std::vector<char>& ringPoint, std::vector<Eigen::Matrix3d>& rotation,
  std::vector<Eigen::Vector3d>& translation)
{
  const int count = field.NumberOfPolypRegions;
  std::vector<std::vector<Eigen::Vector3d>> from(count + 1), to(count + 1);
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    if (field.PolypRegion[i] > 0 && ringPoint[i])
    {
      const Eigen::Vector3d X = mesh.Points.row(i).transpose();
      from[field.PolypRegion[i]].push_back(X);
      to[field.PolypRegion[i]].push_back(X + field.GrowthDisplacement.row(i).transpose());
    }
  }
  rotation.assign(count + 1, Eigen::Matrix3d::Identity());
  translation.assign(count + 1, Eigen::Vector3d::Zero());
  for (int r = 1; r <= count; ++r)
  {
    if (from[r].size() >= 3)
    {
      FitRigidMotion(from[r], to[r], rotation[r], translation[r]);
    }
  }
}

/// The polyp regions on the grid and the fold part with them filled in.
struct PolypRegions
{
  std::vector<int> Region;      ///< per node: 0, or the 1-based region (its margin included)
  std::vector<double> Distance; ///< per node: mm from its region's polyp (0 on it)
  HeightGrid FoldPart;
};

/// The polyps (caps by curvature, compact bumps, domes), the fold part under them (filled in
/// across the axis), and the regions that stand high enough above it.
PolypRegions FindPolypRegions(
  const TriangleMesh& mesh, const SheetGrids& g, const FoldGrowthOptions& o, int& count)
{
  PolypRegions p;
  std::vector<char> caps = CurvatureCapNodes(mesh, g.Sac, g.Height, o);
  MarkCompactBumps(g.Above, o.MaximumPolypDiameter, o.MinimumPolypHeight, caps);
  MarkDomes(g.Above, o.MaximumPolypDiameter, o.MinimumPolypHeight, caps);
  p.Region = LabelComponents(
    g.Height, caps, [](const std::vector<std::size_t>&) { return true; }, count);
  p.FoldPart = FillAcrossAxis(g.Above, caps);
  HeightGrid cap = g.Above;
  for (std::size_t k = 0; k < cap.Values.size(); ++k)
  {
    cap.Values[k] = g.Above.Values[k] - p.FoldPart.Values[k];
  }
  DropLowRegions(cap, o.MinimumPolypHeight, p.Region, count);
  NearestCap(g.Height, p.Region, p.Distance, o.PolypMargin);
  return p;
}

/// Per point: the fold part (softly cut, never below the base: a point under an overhang, a
/// polyp's underside, keeps its height), the height above it and the polyp region.
void SampleAtPoints(
  const SheetGrids& g, const PolypRegions& p, const FoldGrowthOptions& o, FoldGrowthField& field)
{
  const Eigen::Index n = g.Sac.rows();
  field.FoldHeight.setZero(n);
  field.CapHeight.setZero(n);
  field.PolypRegion.assign(n, 0);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const double s = g.Sac(i, 0), v = g.Sac(i, 1);
    const double f = Sample(p.FoldPart, s, v), b = Sample(g.Base, s, v);
    const double overBase = std::isnan(b) ? 0.0 : std::max(0.0, g.Sac(i, 2) - b);
    field.FoldHeight[i] = std::isnan(f) ? 0.0 : std::min(overBase, SoftCut(f, o.MinimumFoldHeight));
    field.CapHeight[i] = std::isnan(b) ? 0.0 : g.Sac(i, 2) - b - field.FoldHeight[i];
    field.PolypRegion[i] = p.Region[NearestNode(g.Height, s, v)];
    field.LargestFoldHeight = std::max(field.LargestFoldHeight, field.FoldHeight[i]);
  }
}

/// A polyp's dome moves rigidly; its foot, the lowest PolypFootFraction of its height above
/// the fold, blends into the wall as the fold under it flattens. The ring its rigid motion is
/// fitted to is its foot and margin.
void WeighPolypDomes(const FoldGrowthField& field, const FoldGrowthOptions& o,
  std::vector<double>& rigidWeight, std::vector<char>& ringPoint)
{
  const std::size_t n = field.PolypRegion.size();
  std::vector<double> capMax(field.NumberOfPolypRegions + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    capMax[field.PolypRegion[i]] = std::max(capMax[field.PolypRegion[i]], field.CapHeight[i]);
  }
  rigidWeight.assign(n, 0.0);
  ringPoint.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    const int r = field.PolypRegion[i];
    if (r > 0)
    {
      const double w = o.PolypFootFraction > 0.0
        ? std::clamp(field.CapHeight[i] / (o.PolypFootFraction * capMax[r]), 0.0, 1.0)
        : 1.0;
      rigidWeight[i] = w * w * (3.0 - 2.0 * w);
      ringPoint[i] = w < 1.0;
    }
  }
}

/// The growth displacement: the fold part removed along the normal, each polyp's dome moved by
/// its region's rigid motion instead.
void ComposeGrowth(const TriangleMesh& mesh, const SheetFrame& frame,
  const std::vector<double>& rigidWeight, const std::vector<char>& ringPoint,
  FoldGrowthField& field)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  field.GrowthDisplacement.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    field.GrowthDisplacement.row(i) = -field.FoldHeight[i] * frame.N.transpose();
  }
  std::vector<Eigen::Matrix3d> rotation;
  std::vector<Eigen::Vector3d> translation;
  FitPolypMotions(mesh, field, ringPoint, rotation, translation);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const int r = field.PolypRegion[i];
    if (r > 0)
    {
      const Eigen::Vector3d X = mesh.Points.row(i).transpose();
      const Eigen::Vector3d rigid = rotation[r] * X + translation[r] - X;
      field.GrowthDisplacement.row(i) = (rigidWeight[i] * rigid.transpose()) +
        (1.0 - rigidWeight[i]) * field.GrowthDisplacement.row(i);
    }
  }
}
} // namespace

//------------------------------------------------------------------------------
std::string ValidateFoldGrowthOptions(const FoldGrowthOptions& o)
{
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  const std::string windows =
    sheet::ValidateHeightFieldWindows(o.Axis, o.MaximumFoldWidth, o.MaximumPolypDiameter);
  if (!windows.empty())
  {
    return windows;
  }
  if (!(o.MinimumFoldHeight >= 0.0) || !std::isfinite(o.MinimumFoldHeight))
  {
    msg << "the minimum fold height must be >= 0 mm (got " << o.MinimumFoldHeight << ")";
  }
  else if (!positive(o.MinimumPolypHeight))
  {
    msg << "the minimum polyp height must be a positive number of mm (got " << o.MinimumPolypHeight
        << "); 1.5 mm is the default";
  }
  else if (!(o.PolypMargin >= 0.0) || !std::isfinite(o.PolypMargin))
  {
    msg << "the polyp margin must be >= 0 mm (got " << o.PolypMargin << ")";
  }
  else if (!(o.PolypFootFraction >= 0.0 && o.PolypFootFraction < 1.0))
  {
    msg << "the polyp foot fraction must lie in [0, 1) (got " << o.PolypFootFraction
        << "); 0.1 is the default";
  }
  else if (!(o.GridSpacing >= 0.0) || !std::isfinite(o.GridSpacing))
  {
    msg << "the fold grid spacing must be >= 0 mm (got " << o.GridSpacing
        << "); 0 chooses half the mean edge length";
  }
  return msg.str();
}

//------------------------------------------------------------------------------
FoldGrowthField ComputeFoldGrowth(const TriangleMesh& mesh, const FoldGrowthOptions& o)
{
  FoldGrowthField field;
  field.Error = ValidateFoldGrowthOptions(o);
  SheetGrids grids;
  if (field.Error.empty())
  {
    field.Error = mesh.NumberOfTriangles() > 0
      ? MakeSheetGrids(mesh, o.Axis, o.MaximumFoldWidth, o.GridSpacing, grids)
      : "the sheet has no triangles";
  }
  if (!field.Error.empty())
  {
    return field;
  }
  field.Normal = grids.Frame.N;
  const PolypRegions polyps = FindPolypRegions(mesh, grids, o, field.NumberOfPolypRegions);
  SampleAtPoints(grids, polyps, o, field);
  std::vector<double> rigidWeight;
  std::vector<char> ringPoint;
  WeighPolypDomes(field, o, rigidWeight, ringPoint);
  ComposeGrowth(mesh, grids.Frame, rigidWeight, ringPoint, field);
  return field;
}

} // namespace foldremoval
