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

/// Each polyp region's rigid motion: the one that best takes its fit points where target
/// says (least squares).
void FitPolypMotions(const TriangleMesh& mesh, const FoldGrowthField& field,
  const std::vector<char>& fitPoint, const PointMatrix& target,
  std::vector<Eigen::Matrix3d>& rotation, std::vector<Eigen::Vector3d>& translation)
{
  const int count = field.NumberOfPolypRegions;
  std::vector<std::vector<Eigen::Vector3d>> from(count + 1), to(count + 1);
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    if (field.PolypRegion[i] > 0 && fitPoint[i])
    {
      from[field.PolypRegion[i]].push_back(mesh.Points.row(i).transpose());
      to[field.PolypRegion[i]].push_back(target.row(i).transpose());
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

/// The radius of the closing that joins the pieces of one polyp (mm).
double PolypClosingRadius(const FoldGrowthOptions& o)
{
  return 0.25 * o.MaximumPolypDiameter;
}

/// Morphological closing of the marked nodes with a disc of the given radius (mm, chamfer
/// distance): the pieces one polyp's detections leave apart (Colon Flatten widens a polyp's
/// top across the axis, and its curvature then finds two caps on its flanks) become one, and
/// the gap between them is marked too.
void CloseMarks(const HeightGrid& grid, std::vector<char>& marked, double radius)
{
  if (!(radius > 0.0))
  {
    return;
  }
  std::vector<int> label(marked.size(), 0);
  for (std::size_t k = 0; k < marked.size(); ++k)
  {
    label[k] = marked[k] ? 1 : 0;
  }
  std::vector<double> distance;
  NearestCap(grid, label, distance, radius);
  std::vector<int> outside(marked.size(), 0);
  for (std::size_t k = 0; k < marked.size(); ++k)
  {
    outside[k] = label[k] > 0 ? 0 : 1; // the complement of the dilation
  }
  NearestCap(grid, outside, distance, radius);
  for (std::size_t k = 0; k < marked.size(); ++k)
  {
    marked[k] = outside[k] > 0 ? 0 : 1; // the dilation eroded again
  }
}

/// Keeps of each region its core: the nodes that stand at least fraction of its highest cap
/// above the fold part. That is the polyp above its foot, without the fold tissue its sphere or
/// the closing took in.
void KeepPolypCores(const HeightGrid& cap, double fraction, std::vector<int>& region, int count)
{
  std::vector<double> highest(count + 1, 0.0);
  for (std::size_t k = 0; k < region.size(); ++k)
  {
    if (region[k] > 0 && !std::isnan(cap.Values[k]))
    {
      highest[region[k]] = std::max(highest[region[k]], cap.Values[k]);
    }
  }
  for (std::size_t k = 0; k < region.size(); ++k)
  {
    if (region[k] > 0 && !(cap.Values[k] >= fraction * highest[region[k]]))
    {
      region[k] = 0;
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
  CloseMarks(g.Height, caps, PolypClosingRadius(o));
  p.Region = LabelComponents(
    g.Height, caps, [](const std::vector<std::size_t>&) { return true; }, count);
  p.FoldPart = FillAcrossAxis(g.Above, caps);
  HeightGrid cap = g.Above;
  for (std::size_t k = 0; k < cap.Values.size(); ++k)
  {
    cap.Values[k] = g.Above.Values[k] - p.FoldPart.Values[k];
  }
  DropLowRegions(cap, o.MinimumPolypHeight, p.Region, count);
  KeepPolypCores(cap, o.PolypFootFraction, p.Region, count);
  // The fold part filled in under the cores kept (a dropped cap or a polyp's foot is fold).
  std::vector<char> kept(p.Region.size(), 0);
  for (std::size_t k = 0; k < kept.size(); ++k)
  {
    kept[k] = p.Region[k] > 0 ? 1 : 0;
  }
  p.FoldPart = FillAcrossAxis(g.Above, kept);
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

/// How each point of a polyp region moves: its rigid weight (1: with the polyp's rigid
/// motion, 0: with the growth) and where the fit of that motion wants it (fitPoint, target).
struct PolypMotionWeights
{
  std::vector<double> RigidWeight;
  std::vector<char> FitPoint;
  PointMatrix Target;
};

/// A polyp's core (its footprint above its foot, the overhang's underside with it) moves
/// rigidly, sinking with the fold strip under it; its foot and margin blend from that motion to
/// the growth with the distance from the core. The rigid motion is fitted to where the fold
/// under the core (the fold part filled in under it) and the margin go.
PolypMotionWeights WeighPolypFootprints(const TriangleMesh& mesh, const SheetGrids& g,
  const PolypRegions& p, const FoldGrowthField& field, const FoldGrowthOptions& o)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  PolypMotionWeights m;
  m.RigidWeight.assign(n, 0.0);
  m.FitPoint.assign(n, 0);
  m.Target = mesh.Points + field.GrowthDisplacement;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    if (field.PolypRegion[i] == 0)
    {
      continue;
    }
    const double s = g.Sac(i, 0), v = g.Sac(i, 1);
    const double d = p.Distance[NearestNode(g.Height, s, v)];
    const double w = o.PolypMargin > 0.0 ? std::clamp(1.0 - d / o.PolypMargin, 0.0, 1.0) : 1.0;
    m.RigidWeight[i] = w * w * (3.0 - 2.0 * w);
    m.FitPoint[i] = 1;
    if (d <= 0.0)
    {
      const double f = Sample(p.FoldPart, s, v);
      m.Target.row(i) = mesh.Points.row(i) -
        (std::isnan(f) ? 0.0 : SoftCut(f, o.MinimumFoldHeight)) * g.Frame.N.transpose();
    }
  }
  return m;
}

/// The growth displacement: the fold part removed along the normal, each polyp moved by its
/// region's rigid motion instead, as its weights say.
void ComposeGrowth(const TriangleMesh& mesh, const SheetGrids& g, const PolypRegions& p,
  const FoldGrowthOptions& o, FoldGrowthField& field)
{
  const SheetFrame& frame = g.Frame;
  const Eigen::Index n = mesh.NumberOfPoints();
  field.GrowthDisplacement.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    field.GrowthDisplacement.row(i) = -field.FoldHeight[i] * frame.N.transpose();
  }
  const PolypMotionWeights m = WeighPolypFootprints(mesh, g, p, field, o);
  std::vector<Eigen::Matrix3d> rotation;
  std::vector<Eigen::Vector3d> translation;
  FitPolypMotions(mesh, field, m.FitPoint, m.Target, rotation, translation);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const int r = field.PolypRegion[i];
    if (r > 0)
    {
      const Eigen::Vector3d X = mesh.Points.row(i).transpose();
      const Eigen::Vector3d rigid = rotation[r] * X + translation[r] - X;
      field.GrowthDisplacement.row(i) = (m.RigidWeight[i] * rigid.transpose()) +
        (1.0 - m.RigidWeight[i]) * field.GrowthDisplacement.row(i);
      // The wall is a floor: the fold tissue under a polyp's overhang and the edges of its
      // foot, which the rigid motion of a polyp on a crest would sink, stop on it.
      const Eigen::Vector3d P = X + field.GrowthDisplacement.row(i).transpose();
      const double b = Sample(g.Base, g.Frame.A.dot(P), g.Frame.C.dot(P));
      const double below = std::isnan(b) ? 0.0 : b - g.Frame.N.dot(P);
      if (below > 0.0)
      {
        field.GrowthDisplacement.row(i) += below * g.Frame.N.transpose();
      }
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
  ComposeGrowth(mesh, grids, polyps, o, field);
  return field;
}

} // namespace foldremoval
