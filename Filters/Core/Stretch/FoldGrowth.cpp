#include "FoldGrowth.h"

#include "FeatureMetrics.h"
#include "SheetFeatureDetection.h"
#include "SheetHeightField.h"
#include "SurfaceCurvature.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace foldremoval
{
namespace
{
using namespace sheet;

/// Nodes of the polyps the curvature finds (caps by their shape index, Fold Metrics'
/// automatic detection): each detected cap's sphere, and every point of the sheet within it
/// (its rim included), marked at its node and the node's neighbours.
std::vector<char> CurvatureCapNodes(const TriangleMesh& mesh,
  const SurfaceCurvatureResult& curvature, const PointMatrix& sac, const HeightGrid& grid,
  const FoldGrowthOptions& o)
{
  std::vector<char> marked(grid.Values.size(), 0);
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

/// The largest extent, along or across the axis, of a compact bump that is a polyp, as a
/// multiple of Maximum Polyp Diameter (MarkWrappedCompactBumps): Colon Flatten widens a polyp
/// that reaches towards the centerline across the axis, so a 10 mm polyp can be 14 mm across on
/// the sheet (16 mm at the default 12 mm).
constexpr double WideBumpFactor = 4.0 / 3.0;

/// The largest ratio of the two extents of a compact bump wider than Maximum Polyp Diameter in
/// either direction: a partial fold is long across the axis (a third of the circumference and
/// more) or, as the Fold Phantom's, long along it and narrower across; a polyp is neither.
constexpr double WideBumpAspect = 1.6;

/// The least ratio of a wide bump's extent across the axis at half its height to its whole
/// extent across it: a polyp's flanks fall to its rim (a hemisphere 0.87, a low spherical cap
/// 0.71), a partial fold tapers off along its crest over as long as it is wide (the Fold
/// Phantom's raised-cosine ends: about 0.6 over the raised part of a fold spanning 20 mm).
constexpr double WideBumpFullness = 0.65;

/// The share of the nodes of the sheet's first and last rows whose heights must agree for the
/// sheet to be read as closed around its cut (ClosedAroundTheCut): less than the sheet
/// detection's nine tenths, since the last row of nodes can lie up to half a grid spacing
/// inside the cut edge, where the steep flanks of a polyp the cut goes through stand higher
/// than at the edge (a 5 x 5.5 mm polyp 3 mm high on the cut: 114 of 130 nodes agree).
constexpr double CutRowsShare = 0.75;

/// A grid read as the tube the sheet was cut from (ContinuedAcrossTheCut): Pad rows of nodes
/// on either side of the grid's rows continued across the cut, each padded row's source row in
/// the sheet (Source, -1 where the sheet does not continue).
struct CutContinuedGrid
{
  HeightGrid Grid;
  std::vector<int> Source;
  int Pad = 0;
  /// The sheet's node of padded node m (valid when Source of its row is not -1).
  std::size_t SheetNode(std::size_t m, int ns) const
  {
    return static_cast<std::size_t>(this->Source[m / this->Grid.Ns]) * ns + m % this->Grid.Ns;
  }
};

/// The field read on the grid continued across the cut by reachMm on either side when the sheet
/// is closed around its cut (ClosedAroundTheCut with CutRowsShare); the field itself, no row
/// added, otherwise.
CutContinuedGrid ContinuedAcrossTheCut(const SheetGrids& g, const HeightGrid& field, double reachMm)
{
  CutContinuedGrid out;
  int firstRow = 0, lastRow = 0;
  const bool closed = ClosedAroundTheCut(g.Height, firstRow, lastRow, CutRowsShare);
  const int pad =
    closed && reachMm > 0.0 ? static_cast<int>(std::ceil(reachMm / field.Spacing)) + 1 : 0;
  const int period = lastRow - firstRow; // rows firstRow and lastRow are the same line
  HeightGrid& padded = out.Grid;
  padded = field;
  padded.Nv = field.Nv + 2 * pad;
  padded.V0 = field.V0 - pad * field.Spacing;
  padded.Values.assign(
    static_cast<std::size_t>(padded.Nv) * padded.Ns, std::numeric_limits<double>::quiet_NaN());
  out.Pad = pad;
  out.Source.assign(padded.Nv, -1);
  for (int jp = 0; jp < padded.Nv; ++jp)
  {
    int j = jp - pad;
    if (pad > 0 && j < firstRow)
    {
      j += period;
    }
    else if (pad > 0 && j > lastRow)
    {
      j -= period;
    }
    if (j < 0 || j >= field.Nv)
    {
      continue;
    }
    out.Source[jp] = j;
    for (int i = 0; i < field.Ns; ++i)
    {
      padded.At(i, jp) = field.At(i, j);
    }
  }
  if (pad > 0)
  {
    // The row of nodes beyond the sheet's last whole one holds only the nodes its edge points
    // were rasterized to: its holes are no edge of the tube.
    const HeightGrid rows = padded;
    for (int jp = 1; jp + 1 < padded.Nv; ++jp)
    {
      for (int i = 0; i < padded.Ns; ++i)
      {
        if (std::isnan(rows.At(i, jp)) && !std::isnan(rows.At(i, jp - 1)) &&
          !std::isnan(rows.At(i, jp + 1)))
        {
          padded.At(i, jp) = 0.5 * (rows.At(i, jp - 1) + rows.At(i, jp + 1));
        }
      }
    }
  }
  return out;
}

/// Whether a component of nodes of a grid continued across the cut touches the sheet's edge:
/// the padded grid's edge (OnSheetEdge) or a row the sheet does not continue into.
bool AtCutContinuedEdge(
  const CutContinuedGrid& c, const NodeComponentExtent& e, const std::vector<std::size_t>& nodes)
{
  bool atEdge = e.AtEdge;
  for (std::size_t m : nodes)
  {
    atEdge = atEdge || c.Source[m / c.Grid.Ns] < 0;
  }
  return atEdge;
}

/// Marks the bumps above the base that are compact, as MarkCompactBumps does (at most Maximum
/// Polyp Diameter along and across the axis, at least Minimum Polyp Height high, off the sheet's
/// edge), and also those up to WideBumpFactor of that diameter in either direction whose two
/// extents differ by at most WideBumpAspect and which stand full across the axis
/// (WideBumpFullness). On a sheet closed around its cut (ClosedAroundTheCut) it reads the grid
/// as the tube it was cut from, each grid column continued across the cut: a bump the cut goes
/// through or passes near is whole there (on the sheet's edge MarkCompactBumps leaves it, since
/// it could be a fold's piece) and a fold's piece at the cut is as long as the fold. A bump is
/// marked whole, down to a quarter of Minimum Polyp Height above the base, its rim: the fill
/// under it is then the wall beside it, where marks that end on its flanks (a dome's disc, a
/// cap's sphere) would leave them to be grown as fold.
void MarkWrappedCompactBumps(
  const SheetGrids& g, const FoldGrowthOptions& o, std::vector<char>& marked)
{
  const double widest = WideBumpFactor * o.MaximumPolypDiameter;
  const CutContinuedGrid wrapped = ContinuedAcrossTheCut(g, g.Above, widest);
  const HeightGrid& padded = wrapped.Grid;
  int count = 0;
  LabelComponents(
    padded, RaisedNodes(padded, o.MinimumPolypHeight),
    [&](const std::vector<std::size_t>& nodes)
    {
      const NodeComponentExtent e = MeasureNodeComponent(padded, nodes);
      const double along = e.Along, across = e.Across, highest = e.Highest;
      const bool atEdge = AtCutContinuedEdge(wrapped, e, nodes);
      const bool small = along <= o.MaximumPolypDiameter && across <= o.MaximumPolypDiameter;
      bool wide = along <= widest && across <= widest && across <= WideBumpAspect * along &&
        along <= WideBumpAspect * across;
      if (wide && !small)
      {
        // Its extent across the axis at half its height against its whole extent across it.
        int k0 = padded.Nv, k1 = -1;
        for (std::size_t m : nodes)
        {
          if (padded.Values[m] >= 0.5 * highest)
          {
            k0 = std::min(k0, static_cast<int>(m / padded.Ns));
            k1 = std::max(k1, static_cast<int>(m / padded.Ns));
          }
        }
        wide = (k1 - k0) * padded.Spacing >= WideBumpFullness * across;
      }
      if ((small || wide) && !atEdge && highest >= o.MinimumPolypHeight)
      {
        for (std::size_t m : nodes)
        {
          marked[wrapped.SheetNode(m, g.Above.Ns)] = 1;
        }
      }
      return false;
    },
    count);
}

/// The share of a row's run of raised nodes (see MarkFoldBumps) whose fraction cut by the
/// opening is below the fraction taken off the whole run: its lower quartile, the fold's own
/// (a polyp on the fold covers less than three quarters of the fold's width along the axis).
constexpr double FoldBumpQuantile = 0.25;

/// The least height of a bump on a fold above the fold's profile (MarkFoldBumps), as a share of
/// Minimum Polyp Height, for it to be measured again above the chord of its rims across the axis
/// (MarkBumpOnTaper).
constexpr double FoldBumpTaperShare = 0.5;

/// mm: how far down a bump's flank across the axis its rim is looked for (MarkBumpOnTaper).
constexpr double FoldBumpRimReach = 4.0;

/// The least fall of the height, per mm, of a polyp's flank (ExtendMarksDownFlanks); in
/// MarkBumpOnTaper, the rise per mm beyond which a walk down a flank is climbing again.
constexpr double MinimumFlankSlope = 0.2;

/// The first and last row of the marked nodes in grid column i, or -1 and -1.
std::pair<int, int> MarkedRowsOfColumn(
  const HeightGrid& grid, const std::vector<char>& marks, int i)
{
  int a = -1, b = -1;
  for (int j = 0; j < grid.Nv; ++j)
  {
    if (marks[static_cast<std::size_t>(j) * grid.Ns + i])
    {
      a = a < 0 ? j : a;
      b = j;
    }
  }
  return { a, b };
}

/// Marks a bump on a fold that stands too little above the fold's profile (MarkFoldBumps) when it
/// stands Minimum Polyp Height above the chord between its rims across the axis. A small polyp
/// on a partial fold's taper near the fold's top stands less than that above the profile: the
/// opening across the axis bridges from the polyp's top to the fold's top beside it uphill, so
/// the bump's set ends high on the polyp's flanks, whereas its rim downhill lies on the taper,
/// far lower. In each grid column the bump's nodes (on the grid continued across the cut) are
/// walked down either flank to its rim within FoldBumpRimReach: where the fall over two nodes
/// drops below half the steepest met (the flank's foot on the fold's gentler taper) or the
/// height climbs again (a dip before the fold's top); a column whose flank meets no rim keeps
/// its bump nodes only. When the walked set is at most Maximum Polyp Diameter across and stands
/// Minimum Polyp Height above the chord between its ends in some column, its nodes standing a
/// quarter of Minimum Polyp Height above that chord are marked (lower, the walk is on the fold's
/// taper, which must grow, and so is the fold's own top that the bump's set can take in).
void MarkBumpOnTaper(const CutContinuedGrid& wrapped, int sheetNs,
  const std::vector<std::size_t>& nodes, const FoldGrowthOptions& o, std::vector<char>& marked)
{
  const HeightGrid& above = wrapped.Grid;
  std::vector<char> top(above.Values.size(), 0);
  int i0 = above.Ns, i1 = -1; // the bump's columns: the walks and the chords stay in them
  for (std::size_t m : nodes)
  {
    top[m] = 1;
    const int i = static_cast<int>(m % static_cast<std::size_t>(above.Ns));
    i0 = std::min(i0, i);
    i1 = std::max(i1, i);
  }
  std::vector<char> bump = top;
  const int reach = static_cast<int>(std::lround(FoldBumpRimReach / above.Spacing));
  const double tolerance = MinimumFlankSlope * above.Spacing;
  for (int i = i0; i <= i1; ++i)
  {
    const auto [a, b] = MarkedRowsOfColumn(above, top, i);
    for (const int step : { -1, 1 })
    {
      const int from = step < 0 ? a : b;
      double steepest = 0.0;
      bool rim = false;
      int m = from;
      for (int n = 0; a >= 0 && n < reach && !rim; ++n)
      {
        const int next = m + step, far = m + 2 * step;
        if (far < 0 || far >= above.Nv || std::isnan(above.At(i, next)) ||
          std::isnan(above.At(i, far)))
        {
          break; // the walk leaves the sheet: no rim
        }
        const double drop = above.At(i, m) - above.At(i, far);
        rim = drop < -tolerance || drop < 0.5 * steepest;
        if (!rim)
        {
          steepest = std::max(steepest, drop);
          m = next;
        }
      }
      for (int k = from + step; rim && k != m + step; k += step)
      {
        bump[static_cast<std::size_t>(k) * above.Ns + i] = 1;
      }
    }
  }
  // The chord of each column between its walked set's ends.
  std::vector<double> chord(above.Values.size(), std::numeric_limits<double>::infinity());
  int j0 = above.Nv, j1 = -1;
  double highest = 0.0;
  for (int i = i0; i <= i1; ++i)
  {
    const auto [a, b] = MarkedRowsOfColumn(above, bump, i);
    if (a < 0)
    {
      continue;
    }
    j0 = std::min(j0, a);
    j1 = std::max(j1, b);
    const double ha = above.At(i, a), hb = above.At(i, b);
    for (int j = a; j <= b; ++j)
    {
      const std::size_t m = static_cast<std::size_t>(j) * above.Ns + i;
      chord[m] = b > a ? ha + (hb - ha) * (j - a) / static_cast<double>(b - a) : ha;
      highest = std::max(highest, above.Values[m] - chord[m]);
    }
  }
  if (highest < o.MinimumPolypHeight || (j1 - j0) * above.Spacing > o.MaximumPolypDiameter)
  {
    return;
  }
  for (int j = j0; j <= j1; ++j)
  {
    for (int i = i0; i <= i1; ++i)
    {
      const std::size_t m = static_cast<std::size_t>(j) * above.Ns + i;
      if (wrapped.Source[j] >= 0 && above.Values[m] - chord[m] >= 0.25 * o.MinimumPolypHeight)
      {
        marked[wrapped.SheetNode(m, sheetNs)] = 1;
      }
    }
  }
}

/// Marks the bumps on the folds measured above the fold's own smooth profile across the axis:
/// the height above the base opened across the axis (along c) over Maximum Polyp Diameter,
/// which follows a fold's crest and its taper wherever it is wider around the circumference
/// than that window (a fold keeps its cross-section across the axis, a partial fold's taper
/// falls monotonically) and takes off a polyp narrower than it. A fold whose top is shorter
/// around the circumference than the window (a partial fold's peak) is cut too, but by one
/// fraction of its height at every node along the axis, since its profile along the axis is its
/// cross-section's: per row (one place around the circumference), each run of nodes at least
/// the minimum fold height high (a fold's cross-section with what stands on it) has that
/// fraction (the run's lower quartile, FoldBumpQuantile) taken off. A connected set of nodes
/// then standing a quarter of Minimum Polyp Height above the profile is a polyp on a fold when
/// it is at most Maximum Polyp Diameter along and across the axis, off the sheet's edge, at
/// least Minimum Polyp Height high somewhere and standing there on a fold (the profile under
/// its top at least the minimum fold height: a wall polyp is left to the other finders). It is
/// marked whole, down to its rim on the fold: a small polyp on a fold stands less than a dome's
/// Minimum Polyp Height above the fold's flank uphill of it, and the marks of a dome or a
/// detector's region on its top end on its flanks, where the fill across the axis would then
/// start and take the polyp for fold. One standing at least FoldBumpTaperShare of that height
/// above the profile is measured again above the chord of its rims (MarkBumpOnTaper). On a
/// sheet closed around its cut the bumps are read on the grid continued across it
/// (ContinuedAcrossTheCut), so a bump the cut goes through or passes near is whole and its
/// opening sees both sides; of the two copies of such a bump only the one whose top lies on the
/// sheet's own rows is taken.
void MarkFoldBumps(const SheetGrids& g, const FoldGrowthOptions& o, std::vector<char>& marked)
{
  const double reach = 1.5 * o.MaximumPolypDiameter;
  const CutContinuedGrid wrapped = ContinuedAcrossTheCut(g, g.Above, reach);
  const HeightGrid& above = wrapped.Grid;
  const HeightGrid opened = Opening1D(above, false, Nodes(o.MaximumPolypDiameter, above.Spacing));
  const double foot = std::max(o.MinimumFoldHeight, 0.25 * o.MinimumPolypHeight);
  std::vector<double> bump(above.Values.size(), 0.0), fraction;
  for (int j = 0; j < above.Nv; ++j)
  {
    auto up = [&](int i)
    {
      const double h = above.At(i, j);
      return !std::isnan(h) && !std::isnan(opened.At(i, j)) && h >= foot;
    };
    int i = 0;
    while (i < above.Ns)
    {
      if (!up(i))
      {
        ++i;
        continue;
      }
      int i1 = i;
      while (i1 + 1 < above.Ns && up(i1 + 1))
      {
        ++i1;
      }
      fraction.clear();
      for (int a = i; a <= i1; ++a)
      {
        fraction.push_back(std::max(0.0, above.At(a, j) - opened.At(a, j)) / above.At(a, j));
      }
      const std::size_t q = static_cast<std::size_t>(FoldBumpQuantile * fraction.size());
      std::nth_element(fraction.begin(), fraction.begin() + q, fraction.end());
      for (int a = i; a <= i1; ++a)
      {
        bump[static_cast<std::size_t>(j) * above.Ns + a] =
          above.At(a, j) - opened.At(a, j) - fraction[q] * above.At(a, j);
      }
      i = i1 + 1;
    }
  }
  std::vector<char> raised(bump.size(), 0);
  for (std::size_t k = 0; k < bump.size(); ++k)
  {
    raised[k] = bump[k] >= 0.25 * o.MinimumPolypHeight ? 1 : 0;
  }
  int count = 0;
  LabelComponents(
    above, raised,
    [&](const std::vector<std::size_t>& nodes)
    {
      const NodeComponentExtent e = MeasureNodeComponent(above, nodes);
      std::size_t peak = nodes.front();
      for (std::size_t m : nodes)
      {
        peak = bump[m] > bump[peak] ? m : peak;
      }
      const bool compact = e.Along <= o.MaximumPolypDiameter && e.Across <= o.MaximumPolypDiameter;
      // Each bump near the cut is read twice, once beyond it: the copy whose top lies on the
      // sheet's own rows is read with its whole neighbourhood, the other one's opening is cut
      // off by the padded grid's edge.
      const int peakRow = static_cast<int>(peak / above.Ns) - wrapped.Pad;
      if (!compact || peakRow < 0 || peakRow >= g.Above.Nv ||
        AtCutContinuedEdge(wrapped, e, nodes) || opened.Values[peak] < o.MinimumFoldHeight)
      {
        return false;
      }
      if (bump[peak] >= o.MinimumPolypHeight)
      {
        for (std::size_t m : nodes)
        {
          marked[wrapped.SheetNode(m, g.Above.Ns)] = 1;
        }
        return false;
      }
      if (bump[peak] >= FoldBumpTaperShare * o.MinimumPolypHeight)
      {
        MarkBumpOnTaper(wrapped, g.Above.Ns, nodes, o, marked);
      }
      return false;
    },
    count);
}

/// The largest share of a bump on a fold (MarkFoldBumps) that the regions the other finders
/// keep may hold for it to be added as a polyp of its own: one they hold (most of it in a kept
/// region) is theirs, and marks added to it would only widen their region onto the fold.
constexpr double FoldBumpHeldShare = 0.5;

/// Adds to the marks the bumps on folds (MarkFoldBumps) that the regions kept so far (region,
/// whose cap reaches the minimum polyp height) hold by at most FoldBumpHeldShare of their nodes.
/// True when it added any.
bool AddFoldBumpsNoRegionHolds(const SheetGrids& g, const FoldGrowthOptions& o,
  const HeightGrid& cap, std::vector<int> region, int count, std::vector<char>& marks)
{
  DropLowRegions(cap, o.MinimumPolypHeight, region, count);
  std::vector<char> bumps(marks.size(), 0);
  MarkFoldBumps(g, o, bumps);
  int pieces = 0;
  const std::vector<int> piece = LabelComponents(
    g.Height, bumps, [](const std::vector<std::size_t>&) { return true; }, pieces);
  std::vector<int> size(pieces + 1, 0), held(pieces + 1, 0);
  for (std::size_t k = 0; k < marks.size(); ++k)
  {
    ++size[piece[k]];
    held[piece[k]] += region[k] > 0 ? 1 : 0;
  }
  bool added = false;
  for (std::size_t k = 0; k < marks.size(); ++k)
  {
    if (piece[k] > 0 && held[piece[k]] <= FoldBumpHeldShare * size[piece[k]] && !marks[k])
    {
      marks[k] = 1;
      added = true;
    }
  }
  return added;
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

/// The width of the ring of wall around a polyp's footprint whose growth sets the polyp's
/// rigid motion (mm): at least two grid nodes.
double PolypRingWidth(double gridSpacing)
{
  return std::max(1.0, 2.0 * gridSpacing);
}

/// The share of the ring's largest height above its grown place by which the polyp sinks
/// further: a rigid polyp on a curved fold cannot put its whole rim on the flat wall, and this
/// splits the misfit between the rim's high side (which would hold the fold beside it up) and
/// its low side (which the wall, a floor, stops).
constexpr double RimSinkShare = 0.6;

/// How far that sink may take a point of the polyp's core below the wall (mm). The wall is a
/// floor for the whole polyp region, and a core pushed further into it would be flattened
/// there (the underside of a polyp that overhangs its fold on a CT sheet).
constexpr double MaximumCoreSink = 1.0;

/// The plane that best fits the points (least squares): their centroid and its unit normal,
/// on the side of up; false when the points do not span a plane.
bool FitPlane(const std::vector<Eigen::Vector3d>& X, const Eigen::Vector3d& up,
  Eigen::Vector3d& centroid, Eigen::Vector3d& normal)
{
  centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : X)
  {
    centroid += x;
  }
  centroid /= static_cast<double>(X.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& x : X)
  {
    scatter += (x - centroid) * (x - centroid).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  normal = eigen.eigenvectors().col(0);
  if (normal.dot(up) < 0.0)
  {
    normal = -normal;
  }
  return eigen.eigenvalues()[1] > 1e-6 * eigen.eigenvalues()[2];
}

/// The height of P above the sheet's base (0 off the grid).
double HeightAboveBase(const SheetGrids& g, const Eigen::Vector3d& P)
{
  const double b = Sample(g.Base, g.Frame.A.dot(P), g.Frame.C.dot(P));
  return std::isnan(b) ? 0.0 : g.Frame.N.dot(P) - b;
}

/// The rigid motion that takes the ring X around a polyp onto its grown place Y: the least
/// rotation that tilts X's plane onto Y's, X's centroid onto Y's, and then down along the
/// sheet's normal by RimSinkShare of the largest height of the moved ring above Y, but never
/// so far that a point of the polyp's core goes more than MaximumCoreSink below the wall.
/// False when either ring spans no plane.
bool FitRingMotion(const std::vector<Eigen::Vector3d>& X, const std::vector<Eigen::Vector3d>& Y,
  const std::vector<Eigen::Vector3d>& core, const SheetGrids& g, Eigen::Matrix3d& R,
  Eigen::Vector3d& t)
{
  const Eigen::Vector3d& up = g.Frame.N;
  Eigen::Vector3d cx, nx, cy, ny;
  if (!FitPlane(X, up, cx, nx) || !FitPlane(Y, up, cy, ny))
  {
    return false;
  }
  R = Eigen::Quaterniond::FromTwoVectors(nx, ny).toRotationMatrix();
  t = cy - R * cx;
  double highest = 0.0;
  for (std::size_t k = 0; k < X.size(); ++k)
  {
    highest = std::max(highest, up.dot(R * X[k] + t - Y[k]));
  }
  double lowestCore = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& x : core)
  {
    lowestCore = std::min(lowestCore, HeightAboveBase(g, R * x + t));
  }
  t -= std::min(RimSinkShare * highest, std::max(0.0, lowestCore + MaximumCoreSink)) * up;
  return true;
}

/// Where each polyp's rigid motion is fitted: per point, the region whose ring it lies in (0:
/// none) and the region it lies in (the fallback fit), with their targets.
struct PolypFitPoints
{
  std::vector<int> Ring;
  std::vector<char> Core;
  PointMatrix Target;     ///< the grown place of the ring's points (their growth)
  PointMatrix CoreTarget; ///< the core over the fold part filled in under it
};

/// How much more than the fold part under its core a point that a wall polyp's motion is fitted
/// to may grow (mm): the wall's own growth is 0 and the soft cut leaves it there.
constexpr double WallPolypGrowthTolerance = 0.01;

/// The largest share of a polyp's core points that may stand on a fold (a fold part of at least
/// the minimum fold height under them) for it to be a wall polyp: one whose base overlaps a
/// fold's foot by a millimetre or two stands on the wall all the same.
constexpr double WallPolypFoldShare = 0.2;

/// Keeps of a wall polyp's fit points (from, to: a point and its grown place) those that grow
/// along the normal no more than the fold part under its core's points off the fold does (plus
/// WallPolypGrowthTolerance).
void KeepPointsGrowingLess(const Eigen::Vector3d& up, double coreGrowth,
  std::vector<Eigen::Vector3d>& from, std::vector<Eigen::Vector3d>& to)
{
  std::size_t kept = 0;
  for (std::size_t k = 0; k < from.size(); ++k)
  {
    if (up.dot(from[k] - to[k]) <= coreGrowth + WallPolypGrowthTolerance)
    {
      from[kept] = from[k];
      to[kept] = to[k];
      ++kept;
    }
  }
  from.resize(kept);
  to.resize(kept);
}

/// Each polyp region's rigid motion: the one that takes the ring of wall around its footprint
/// onto the ring's grown place (FitRingMotion), or, when that ring spans no plane (a polyp
/// against the sheet's edge), the one that best takes the region where the growth of its
/// margin and the fold part under its core say (Kabsch). A wall polyp, one with no fold under
/// its core (the fold part there below minimumFoldHeight, but at a share of WallPolypFoldShare
/// of its points), is fitted only to the points of its ring and region that grow no more than
/// its core's points off the fold: the sphere of a polyp near a fold's foot
/// can take in the fold's flank beside it, and the ring around that footprint then lies on
/// the fold, which comes down while the wall under the polyp does not (the polyp would tilt and
/// sink with the fold, and the floor flatten its low side). On the wall those points do not
/// grow, and the polyp stays where it is.
void FitPolypMotions(const TriangleMesh& mesh, const FoldGrowthField& field,
  const PolypFitPoints& fit, const std::vector<int>& fittedWith, const SheetGrids& g,
  double minimumFoldHeight, std::vector<Eigen::Matrix3d>& rotation,
  std::vector<Eigen::Vector3d>& translation)
{
  const int count = field.NumberOfPolypRegions;
  const Eigen::Vector3d& up = g.Frame.N;
  std::vector<std::vector<Eigen::Vector3d>> ringFrom(count + 1), ringTo(count + 1), core(count + 1);
  std::vector<std::vector<Eigen::Vector3d>> from(count + 1), to(count + 1);
  // Per region: its core's points, those on a fold, and the largest fold part under the others.
  std::vector<int> corePoints(count + 1, 0), onFold(count + 1, 0);
  std::vector<double> coreGrowth(count + 1, 0.0);
  // A region's own points, and those of the wall polyps split off it (fittedWith).
  auto regionsOf = [&](int r) { return std::make_pair(r, r > 0 ? fittedWith[r] : 0); };
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const auto [ringOwn, ringAlso] = regionsOf(fit.Ring[i]);
    for (const int r : { ringOwn, ringAlso })
    {
      if (r > 0)
      {
        ringFrom[r].push_back(mesh.Points.row(i).transpose());
        ringTo[r].push_back(fit.Target.row(i).transpose());
      }
    }
    const auto [own, also] = regionsOf(field.PolypRegion[i]);
    for (const int r : { own, also })
    {
      if (r > 0 && fit.Core[i])
      {
        core[r].push_back(mesh.Points.row(i).transpose());
        const double growth = up.dot((mesh.Points.row(i) - fit.CoreTarget.row(i)).transpose());
        ++corePoints[r];
        if (growth >= minimumFoldHeight)
        {
          ++onFold[r];
        }
        else
        {
          coreGrowth[r] = std::max(coreGrowth[r], growth);
        }
      }
      if (r > 0)
      {
        from[r].push_back(mesh.Points.row(i).transpose());
        to[r].push_back((fit.Core[i] ? fit.CoreTarget : fit.Target).row(i).transpose());
      }
    }
  }
  rotation.assign(count + 1, Eigen::Matrix3d::Identity());
  translation.assign(count + 1, Eigen::Vector3d::Zero());
  for (int r = 1; r <= count; ++r)
  {
    if (onFold[r] <= WallPolypFoldShare * corePoints[r])
    {
      KeepPointsGrowingLess(up, coreGrowth[r], ringFrom[r], ringTo[r]);
      KeepPointsGrowingLess(up, coreGrowth[r], from[r], to[r]);
    }
    if (ringFrom[r].size() >= 3 &&
      FitRingMotion(ringFrom[r], ringTo[r], core[r], g, rotation[r], translation[r]))
    {
      continue;
    }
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

/// Per node: 1 where labels gives it a region (a label above 0), else 0.
std::vector<char> LabelledNodes(const std::vector<int>& labels)
{
  std::vector<char> nodes(labels.size(), 0);
  for (std::size_t k = 0; k < labels.size(); ++k)
  {
    nodes[k] = labels[k] > 0 ? 1 : 0;
  }
  return nodes;
}

/// Splits off each region's wall polyps: one region's marks can join a polyp near a fold's foot
/// to one on the fold (over the fold's flank, where the cap drops to the fold part), and a
/// region moves as one, with the polyp on the fold, so the wall polyp would sink with the fold.
/// The region's core (KeepPolypCores) falls apart there into pieces. A piece that stands the
/// minimum polyp height above the fold part on the wall (at most WallPolypFoldShare of its
/// nodes over a fold part of at least minimumFoldHeight) becomes a region of its own when its
/// region also holds such a piece on a fold; the other pieces stay together, and their motion
/// is still fitted to the whole region (fittedWith, per region: the region a split-off one was
/// part of), so the polyp on the fold moves as it did. Two wall polyps joined by the closing
/// stay one region. Each footprint node (footprint: the regions before their cores were kept)
/// goes with the nearest core of its region.
void SplitOffWallPolyps(const HeightGrid& grid, const HeightGrid& cap, const HeightGrid& foldPart,
  double minimumHeight, double minimumFoldHeight, const std::vector<char>& coreNodes,
  std::vector<int>& core, std::vector<int>& footprint, std::vector<int>& fittedWith, int& count)
{
  fittedWith.assign(count + 1, 0);
  int pieces = 0;
  const std::vector<int> piece = LabelComponents(
    grid, coreNodes, [](const std::vector<std::size_t>&) { return true; }, pieces);
  std::vector<double> highest(pieces + 1, -std::numeric_limits<double>::infinity());
  std::vector<int> regionOf(pieces + 1, 0), size(pieces + 1, 0), onFold(pieces + 1, 0);
  for (std::size_t k = 0; k < piece.size(); ++k)
  {
    const int q = piece[k];
    if (q == 0)
    {
      continue;
    }
    regionOf[q] = core[k];
    ++size[q];
    onFold[q] += foldPart.Values[k] >= minimumFoldHeight ? 1 : 0;
    if (!std::isnan(cap.Values[k]))
    {
      highest[q] = std::max(highest[q], cap.Values[k]);
    }
  }
  // The pieces split off get new labels; the rest of each region keeps one of its own.
  std::vector<char> wall(pieces + 1, 0), holdsFoldPolyp(count + 1, 0);
  std::vector<int> restLabel(count + 1, 0), label(pieces + 1, 0), originalOf(1, 0);
  for (int q = 1; q <= pieces; ++q)
  {
    wall[q] = highest[q] >= minimumHeight && onFold[q] <= WallPolypFoldShare * size[q] ? 1 : 0;
    holdsFoldPolyp[regionOf[q]] |= highest[q] >= minimumHeight && !wall[q] ? 1 : 0;
  }
  bool split = false;
  for (int q = 1; q <= pieces; ++q)
  {
    wall[q] = wall[q] && holdsFoldPolyp[regionOf[q]] ? 1 : 0;
    split = split || wall[q];
  }
  if (!split)
  {
    return;
  }
  int n = 0;
  for (int q = 1; q <= pieces; ++q)
  {
    const int r = regionOf[q];
    if (wall[q])
    {
      label[q] = ++n;
      originalOf.push_back(r);
    }
    else
    {
      if (restLabel[r] == 0)
      {
        restLabel[r] = ++n;
        originalOf.push_back(r);
      }
      label[q] = restLabel[r];
    }
  }
  std::vector<int> nearest(core.size(), 0);
  for (std::size_t k = 0; k < core.size(); ++k)
  {
    core[k] = piece[k] > 0 ? label[piece[k]] : 0;
    nearest[k] = core[k];
  }
  std::vector<double> distance;
  NearestCap(grid, nearest, distance, std::numeric_limits<double>::infinity());
  std::vector<int> anyLabel(count + 1, 0); // a region's footprint node nearest to no core of it
  for (int m = 1; m <= n; ++m)
  {
    anyLabel[originalOf[m]] = anyLabel[originalOf[m]] > 0 ? anyLabel[originalOf[m]] : m;
  }
  for (std::size_t k = 0; k < footprint.size(); ++k)
  {
    const int r = footprint[k];
    footprint[k] = r == 0                             ? 0
      : nearest[k] > 0 && originalOf[nearest[k]] == r ? nearest[k]
                                                      : anyLabel[r];
  }
  fittedWith.assign(n + 1, 0);
  for (int q = 1; q <= pieces; ++q)
  {
    if (wall[q])
    {
      fittedWith[label[q]] = restLabel[regionOf[q]];
    }
  }
  count = n;
}

/// How far beyond a run of polyp nodes against the sheet's edge the fill looks for the wall
/// (mm): a quarter of the largest polyp, the closing's radius.
double EdgeFillReach(const FoldGrowthOptions& o)
{
  return 0.25 * o.MaximumPolypDiameter;
}

/// The field with the marked nodes filled in across the axis (along c). In each grid column,
/// each run of marked nodes takes the cubic between the nodes on either side that continues
/// the field's slope beside them (from 0.5 to 1.5 mm away): under a polyp on a partial fold,
/// the fold's taper across the axis goes on rising towards the fold's middle, where a straight
/// line between the run's ends would cut the fold down. A fold that keeps its cross-section
/// along its crest has no slope along c there, and the cubic is close to the straight line
/// between the ends; where no slope can be read it is that line. The slopes are taken only
/// where both ends stand on a fold (at least minimumFoldHeight), so a polyp on the wall is
/// filled in flat. The fill stays between the lower end's value and the lowest of the field
/// itself and the highest unmarked node around the run; at the sheet's edge it takes the one
/// side's value. With lowestBeyondEachEnd every run's end takes the lowest of the field within
/// edgeReachMm beyond it, as at the sheet's edge (HoldWallPolypsOverTheirFoot).
HeightGrid FillAcrossAxisSmoothly(const HeightGrid& in, const std::vector<char>& marked,
  double minimumFoldHeight, double edgeReachMm, bool lowestBeyondEachEnd = false)
{
  HeightGrid out = in;
  // The slope is read from 0.5 mm to 1.5 mm beside the run: the node next to it can still be
  // on the flank of a polyp's foot.
  const int gap = static_cast<int>(std::lround(0.5 / in.Spacing));
  const int reach = std::max(1, static_cast<int>(std::lround(1.0 / in.Spacing)));
  const int window = static_cast<int>(std::lround(2.0 / in.Spacing));
  const int edgeReach = static_cast<int>(std::lround(edgeReachMm / in.Spacing));
  auto isMarked = [&](int i, int j) { return marked[static_cast<std::size_t>(j) * in.Ns + i]; };
  auto usable = [&](int i, int j)
  { return j >= 0 && j < in.Nv && !isMarked(i, j) && !std::isnan(in.At(i, j)); };
  for (int i = 0; i < in.Ns; ++i)
  {
    int j = 0;
    while (j < in.Nv)
    {
      if (!isMarked(i, j) || std::isnan(in.At(i, j)))
      {
        ++j;
        continue;
      }
      int j1 = j;
      while (j1 + 1 < in.Nv && isMarked(i, j1 + 1) && !std::isnan(in.At(i, j1 + 1)))
      {
        ++j1;
      }
      const bool hasLow = j > 0 && !std::isnan(in.At(i, j - 1));
      const bool hasHigh = j1 + 1 < in.Nv && !std::isnan(in.At(i, j1 + 1));
      // A run against the sheet's edge (a polyp the cut went through) takes the lowest of the
      // field within edgeReach beyond its one end: the node next to it can stand on the polyp's
      // own flank, which would otherwise be read as a fold under the polyp and grown flat.
      auto lowestBeyond = [&](int from, int step)
      {
        double lowest = in.At(i, from);
        for (int m = from, n = 0; n <= edgeReach && usable(i, m); m += step, ++n)
        {
          lowest = std::min(lowest, in.At(i, m));
        }
        return lowest;
      };
      const bool both = hasHigh && !lowestBeyondEachEnd;
      const double low = hasLow ? (both ? in.At(i, j - 1) : lowestBeyond(j - 1, -1))
                                : (hasHigh ? lowestBeyond(j1 + 1, 1) : 0.0);
      const double high =
        hasHigh ? (lowestBeyondEachEnd ? lowestBeyond(j1 + 1, 1) : in.At(i, j1 + 1)) : low;
      const double length = j1 - j + 2; // nodes from the low end to the high end
      double slopeLow = (high - low) / length, slopeHigh = slopeLow; // per node: the chord's
      if (hasLow && hasHigh && std::min(low, high) >= minimumFoldHeight)
      {
        int a = 0, b = 0;
        while (a < gap + reach && usable(i, j - 2 - a))
        {
          ++a;
        }
        while (b < gap + reach && usable(i, j1 + 2 + b))
        {
          ++b;
        }
        if (a > gap)
        {
          slopeLow = (in.At(i, j - 1 - gap) - in.At(i, j - 1 - a)) / (a - gap);
        }
        if (b > gap)
        {
          slopeHigh = (in.At(i, j1 + 1 + b) - in.At(i, j1 + 1 + gap)) / (b - gap);
        }
      }
      const double lower = std::min(low, high);
      // Never above the highest unmarked node around the run (2 mm along the axis, the slope's
      // reach across it): the fold under a polyp is no higher than the fold beside it.
      double highest = std::max(low, high);
      for (int a = std::max(0, i - window); a <= std::min(in.Ns - 1, i + window); ++a)
      {
        for (int b = std::max(0, j - gap - reach); b <= std::min(in.Nv - 1, j1 + gap + reach); ++b)
        {
          if (!isMarked(a, b) && !std::isnan(in.At(a, b)))
          {
            highest = std::max(highest, in.At(a, b));
          }
        }
      }
      for (int m = j; m <= j1; ++m)
      {
        const double t = static_cast<double>(m - j + 1) / length;
        const double t2 = t * t, t3 = t2 * t;
        const double cubic = (2.0 * t3 - 3.0 * t2 + 1.0) * low +
          (t3 - 2.0 * t2 + t) * length * slopeLow + (3.0 * t2 - 2.0 * t3) * high +
          (t3 - t2) * length * slopeHigh;
        out.At(i, m) = std::max(lower, std::min({ cubic, in.At(i, m), highest }));
      }
      j = j1 + 1;
    }
  }
  return out;
}

/// How far beyond the end of a run of marked nodes (across the axis) a polyp's flank is looked
/// for (mm), the length after it that must be flat (mm) and how flat (mm).
constexpr double PolypFlankReach = 2.5;
constexpr double PolypFlankFlatLength = 1.0;
constexpr double PolypFlankFootTolerance = 0.25;
/// mm: the shortest extent along the axis of a cliff that is marked (its nodes joined across
/// the columns, the columns' width counted). A cliff in a single column of a grid finer than
/// this marks a strip one node wide: that column's fill starts at the foot, its neighbours'
/// on the flank, and the foot's points there grow a few tenths of a millimetre more than the
/// points a fraction of an edge beside them, a growth the stretch's Newton iteration on the
/// input mesh pays for (Documentation/Performance.md, "Fold Growth's flank cliffs and the CT
/// sheet's stretch"). On coarser grids one column is wide enough and is kept: the Benchmark
/// preset's 0.41 mm grid is finer, the 0.447-0.45 mm grids of the Realistic and Test presets'
/// sheets are not (with 0.45 mm their one-column cliffs were left, and Realistic seed 4's crest
/// polyp 6 was grown with its fold: maximum curvature +186 %; PartialFolds.md, "Ninth round").
constexpr double PolypFlankLength = 0.44;

/// Marks the nodes of a polyp's flank across the axis that the marks stop short of. In each
/// grid column, beyond each end of a run of marked nodes, the field may drop as a cliff to a
/// foot: by at least the minimum polyp height within a millimetre (steeper than a fold's
/// raised-cosine taper), reaching within PolypFlankFootTolerance of its lowest within
/// PolypFlankReach, and staying that low for PolypFlankFlatLength beyond (a taper still
/// falls). When that foot stands on a fold (at least twice the minimum fold height), the
/// cliff's nodes that stand at least the minimum polyp height (and PolypFootFraction of the
/// drop) above the foot are the polyp's own flank (the lower ones are its foot): left unmarked, the
/// fill under the run would start on them, read the polyp's height as fold, and the flank would be
/// grown down with the fold while the polyp's top beside it moves rigidly (a crease on the polyp
/// itself). A cliff down to the wall is left: there the run's end can be a partial fold's end under
/// a crest polyp, whose fold the fill must still take.
void MarkFlankCliffs(const HeightGrid& above, const FoldGrowthOptions& o, std::vector<char>& marked)
{
  const double h = above.Spacing;
  const int reach = std::max(1, static_cast<int>(std::lround(PolypFlankReach / h)));
  const int flat = std::max(1, static_cast<int>(std::lround(PolypFlankFlatLength / h)));
  const int steep = std::max(1, static_cast<int>(std::lround(1.0 / h)));
  const std::vector<char> original = marked;
  std::vector<char> cliffNodes(marked.size(), 0);
  auto usable = [&](int i, int j)
  {
    return j >= 0 && j < above.Nv && !original[static_cast<std::size_t>(j) * above.Ns + i] &&
      !std::isnan(above.At(i, j));
  };
  for (int i = 0; i < above.Ns; ++i)
  {
    for (int j = 0; j < above.Nv; ++j)
    {
      if (!original[static_cast<std::size_t>(j) * above.Ns + i] || std::isnan(above.At(i, j)))
      {
        continue;
      }
      for (const int step : { -1, 1 })
      {
        auto at = [&](int m) { return above.At(i, j + step * m); }; // m nodes beyond the end
        if (!usable(i, j + step))
        {
          continue; // not a run's end on this side
        }
        int count = 0;
        double lowest = at(0);
        while (count < reach + flat && usable(i, j + step * (count + 1)))
        {
          ++count;
          lowest = std::min(lowest, at(count));
        }
        if (count < reach + flat || at(0) - lowest < o.MinimumPolypHeight ||
          lowest < 2.0 * o.MinimumFoldHeight)
        {
          continue;
        }
        int foot = 1;
        while (at(foot) > lowest + PolypFlankFootTolerance)
        {
          ++foot;
        }
        bool cliff = foot <= reach;
        for (int m = foot; cliff && m <= foot + flat; ++m)
        {
          cliff = at(m) <= lowest + PolypFlankFootTolerance;
        }
        bool steepEnough = false;
        for (int m1 = 0; cliff && !steepEnough && m1 < foot; ++m1)
        {
          for (int m2 = m1 + 1; m2 <= std::min(foot, m1 + steep); ++m2)
          {
            steepEnough = steepEnough || at(m1) - at(m2) >= o.MinimumPolypHeight;
          }
        }
        if (!steepEnough)
        {
          continue;
        }
        const double flank = std::max(o.MinimumPolypHeight, o.PolypFootFraction * (at(0) - lowest));
        for (int m = 1; m < foot && at(m) - lowest >= flank; ++m)
        {
          cliffNodes[static_cast<std::size_t>(j + step * m) * above.Ns + i] = 1;
        }
      }
    }
  }
  // A cliff narrower along the axis than PolypFlankLength is left unmarked (see there).
  int pieces = 0;
  const std::vector<int> piece = LabelComponents(
    above, cliffNodes,
    [&](const std::vector<std::size_t>& nodes)
    { return MeasureNodeComponent(above, nodes).Along + h >= PolypFlankLength; },
    pieces);
  for (std::size_t k = 0; k < marked.size(); ++k)
  {
    marked[k] = marked[k] || piece[k] > 0;
  }
}

/// Nodes of the polyps Fold Metrics' sheet detection finds (SheetFeatureDetection.h: also
/// polyps under tagged fluid and across the sheet's cut, which the caps, domes and bumps can
/// miss), each trimmed to the polyp above the fold under it. The detector's region of a polyp
/// is its fitted sphere plus a band, which on a fold's crest or side takes in the fold around
/// the polyp; kept as a polyp, that fold tissue would hold the fold up. So the fold part is
/// filled in across the axis under the regions (and the nodes the other finders marked,
/// found), and of each region only these nodes are kept:
///   - a polyp none of whose nodes the other finders marked (missed): its nodes off a fold
///     (fill below the minimum fold height: the band there lies on the wall, which does not
///     grow) and its nodes on a fold that stand at least PolypFootFraction of its highest cap
///     above the fill;
///   - a polyp they found too: only its nodes at least DetectedPolypTopFraction of its highest
///     cap above the fill (its top, the overhanging lip the caps can miss), everywhere, so its
///     region gains no fold tissue and no wall around its foot.
/// A region whose cap stays under the minimum polyp height is dropped. The result also gives
/// the nodes of the detector's folds and of its polyps' whole regions, and the polyps that the
/// finders (the other finders' marks and the trimmed regions together) hold only in part.
struct DetectedPolypNodes
{
  std::vector<char> Kept;       ///< the nodes the detector adds to the other finders' marks
  std::vector<char> FoldNodes;  ///< the detector's folds
  std::vector<char> PolypNodes; ///< the detector's polyps' whole regions (closed)
  /// The regions of the polyps whose body (the nodes at least PolypFootFraction of its height
  /// above the fill under its region) the other finders' marks and Kept cover by less than
  /// HeldPolypShare.
  std::vector<char> HeldInPart;
};

/// The share of a detected polyp's body that the finders must hold for it to count as held
/// whole (the figures on the CT sheets are in Documentation/PartialFolds.md, "Sixth round").
constexpr double HeldPolypShare = 0.95;

/// Closes the marks of the detector's regions over this many grid nodes: each point of the
/// sheet marks its node and the node's neighbours, and where Colon Flatten spreads a polyp's
/// points (its top widened across the axis) they leave holes inside the region, whose nodes
/// the fill under the region would read as the fold beside it.
constexpr double DetectedRegionClosingNodes = 2.0;

DetectedPolypNodes SheetDetectionPolypNodes(const TriangleMesh& mesh,
  const SurfaceCurvatureResult& curvature, const SheetGrids& g, const std::vector<char>& found,
  const FoldGrowthOptions& o)
{
  const HeightGrid& grid = g.Height;
  DetectedPolypNodes out;
  out.Kept.assign(grid.Values.size(), 0);
  out.FoldNodes.assign(grid.Values.size(), 0);
  out.PolypNodes.assign(grid.Values.size(), 0);
  out.HeldInPart.assign(grid.Values.size(), 0);
  std::vector<char>& kept = out.Kept;
  std::vector<char>& foldNodes = out.FoldNodes;
  std::vector<char>& polypNodes = out.PolypNodes;
  SheetDetectionOptions d;
  d.Axis = o.Axis;
  d.MaximumFoldWidth = o.MaximumFoldWidth;
  d.MaximumPolypDiameter = o.MaximumPolypDiameter;
  d.MinimumPolypHeight = o.MinimumPolypHeight;
  if (!ValidateSheetDetectionOptions(d).empty() || !IsDetectableSheet(mesh, o.Axis))
  {
    return out;
  }
  const SheetFeatures detected = DetectSheetFeatures(mesh, curvature, d);
  if (!detected.IsSheet || detected.Labels.NumberOfPolyps == 0)
  {
    return out;
  }
  std::vector<int> id(grid.Values.size(), 0);
  for (Eigen::Index p = 0; p < mesh.NumberOfPoints(); ++p)
  {
    const bool fold = detected.Labels.FeatureType[p] == static_cast<int>(FeatureKind::Fold);
    if (!fold && detected.Labels.FeatureType[p] != static_cast<int>(FeatureKind::Polyp))
    {
      continue;
    }
    // The point's node and its neighbours: the grid is finer than the mesh.
    const std::size_t node = NearestNode(grid, g.Sac(p, 0), g.Sac(p, 1));
    const int i0 = static_cast<int>(node % grid.Ns), j0 = static_cast<int>(node / grid.Ns);
    for (int j = std::max(0, j0 - 1); j <= std::min(grid.Nv - 1, j0 + 1); ++j)
    {
      for (int i = std::max(0, i0 - 1); i <= std::min(grid.Ns - 1, i0 + 1); ++i)
      {
        const std::size_t k = static_cast<std::size_t>(j) * grid.Ns + i;
        if (fold)
        {
          foldNodes[k] = 1;
        }
        else
        {
          id[k] = detected.Labels.FeatureId[p];
        }
      }
    }
  }
  // Each connected piece on the grid on its own: the two pieces of a polyp the cut went
  // through, one of which the other finders may have found and the other not.
  std::vector<char> marked = LabelledNodes(id);
  CloseMarks(grid, marked, DetectedRegionClosingNodes * grid.Spacing);
  polypNodes = marked;
  int pieces = 0;
  id = LabelComponents(
    grid, marked, [](const std::vector<std::size_t>&) { return true; }, pieces);
  std::vector<char> foundToo(pieces + 1, 0), atTheCut(pieces + 1, 0);
  for (std::size_t k = 0; k < id.size(); ++k)
  {
    foundToo[id[k]] = foundToo[id[k]] || (id[k] > 0 && found[k]);
    marked[k] = id[k] > 0 || found[k] ? 1 : 0;
  }
  // A piece on the cut, the sheet's edge across the axis: the caps' curvature there is
  // one-sided and the sphere fitted to such a cap lies off the polyp, so what the other
  // finders hold of it says little about the rest.
  for (std::size_t k = 0; k < id.size(); ++k)
  {
    const int r = id[k];
    if (r > 0 && OnSheetCut(grid, static_cast<int>(k % grid.Ns), static_cast<int>(k / grid.Ns)))
    {
      atTheCut[r] = 1;
    }
  }
  const HeightGrid fill =
    FillAcrossAxisSmoothly(g.Above, marked, o.MinimumFoldHeight, EdgeFillReach(o));
  std::vector<double> cap(id.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> highest(pieces + 1, 0.0);
  for (std::size_t k = 0; k < id.size(); ++k)
  {
    if (id[k] > 0 && !std::isnan(g.Above.Values[k]) && !std::isnan(fill.Values[k]))
    {
      cap[k] = g.Above.Values[k] - fill.Values[k];
      highest[id[k]] = std::max(highest[id[k]], cap[k]);
    }
  }
  for (std::size_t k = 0; k < id.size(); ++k)
  {
    const int r = id[k];
    if (r == 0 || std::isnan(cap[k]) || !(highest[r] >= o.MinimumPolypHeight))
    {
      continue;
    }
    const bool onFold = fill.Values[k] >= o.MinimumFoldHeight;
    kept[k] = foundToo[r] && !atTheCut[r] ? cap[k] >= o.DetectedPolypTopFraction * highest[r]
                                          : !onFold || cap[k] >= o.PolypFootFraction * highest[r];
  }
  // How much of each polyp's body (above its foot over the fill) the finders hold.
  std::vector<int> body(pieces + 1, 0), held(pieces + 1, 0);
  for (std::size_t k = 0; k < id.size(); ++k)
  {
    const int r = id[k];
    if (r > 0 && !std::isnan(cap[k]) && highest[r] >= o.MinimumPolypHeight &&
      cap[k] >= o.PolypFootFraction * highest[r])
    {
      ++body[r];
      held[r] += found[k] || kept[k] ? 1 : 0;
    }
  }
  for (std::size_t k = 0; k < id.size(); ++k)
  {
    const int r = id[k];
    out.HeldInPart[k] = r > 0 && body[r] > 0 && held[r] < HeldPolypShare * body[r] ? 1 : 0;
  }
  return out;
}

/// Extends the marks across the axis down the flanks of the polyps held in part, to their rim:
/// in each grid column, from either end of a run of marked nodes outward through the unmarked
/// nodes of heldInPart, while the height does not rise (by more than the fall below) and until
/// the rim, where the fall over two nodes drops below MinimumFlankSlope and below half the
/// steepest fall met. A walk that leaves the region, meets no rim or climbs again is not kept:
/// the flank then runs onto a fold beside the polyp (the crest polyp on a partial fold as wide
/// as it), which is not the polyp's.
void ExtendMarksDownFlanks(
  const HeightGrid& above, const std::vector<char>& heldInPart, std::vector<char>& marks)
{
  const std::vector<char> before = marks;
  auto at = [&](int i, int j) { return static_cast<std::size_t>(j) * above.Ns + i; };
  const double fall = MinimumFlankSlope * 2.0 * above.Spacing; // over two nodes
  std::vector<std::size_t> walked;
  for (int i = 0; i < above.Ns; ++i)
  {
    for (int j = 0; j < above.Nv; ++j)
    {
      if (!before[at(i, j)] || std::isnan(above.At(i, j)))
      {
        continue;
      }
      for (int step : { -1, 1 })
      {
        const int next = j + step;
        if (next < 0 || next >= above.Nv || before[at(i, next)] || !heldInPart[at(i, next)])
        {
          continue; // not a run's end on this side, or no polyp held in part beyond it
        }
        walked.clear();
        bool rim = false;
        double steepest = 0.0;
        for (int m = next; m >= 0 && m < above.Nv; m += step)
        {
          const int far = m + step;
          if (!heldInPart[at(i, m)] || before[at(i, m)] || std::isnan(above.At(i, m)) || far < 0 ||
            far >= above.Nv || std::isnan(above.At(i, far)))
          {
            break; // out of the region before a rim
          }
          const double drop = above.At(i, m - step) - above.At(i, far);
          if (drop < -fall)
          {
            break; // climbing again: not the polyp's flank
          }
          if (drop < fall && drop < 0.5 * steepest)
          {
            rim = true;
            break;
          }
          steepest = std::max(steepest, drop);
          walked.push_back(at(i, m));
        }
        if (rim)
        {
          for (std::size_t k : walked)
          {
            marks[k] = 1;
          }
        }
      }
    }
  }
}

/// Closes the marks over this many grid nodes after the walks down the flanks of the polyps
/// held in part (ExtendMarksDownFlanks).
constexpr double HeldPolypClosingNodes = 4.0;

/// Closes the marks (a closing over the given number of grid nodes) and adds the nodes it fills in
/// within the region only. The walks down the flanks of a polyp held in part start from the
/// ends of the runs of marks in each grid column, so a column the marks missed stays open
/// inside the polyp; the fill under the polyp would read it as fold and grow it flat, and the
/// highest unmarked node of such a hole lifts the fill of the columns beside it too.
void CloseMarksWithin(
  const HeightGrid& grid, const std::vector<char>& region, double nodes, std::vector<char>& marks)
{
  std::vector<char> closed = marks;
  CloseMarks(grid, closed, nodes * grid.Spacing);
  for (std::size_t k = 0; k < marks.size(); ++k)
  {
    marks[k] = marks[k] || (closed[k] && region[k]);
  }
}

/// Unmarks the pieces of the other finders' marks that are a fold's piece at the sheet's cut:
/// a connected piece that touches the sheet's edge, holds no node of a polyp of the sheet
/// detection and lies mostly (at least half its nodes) on a fold the sheet detection found. The
/// cut divides a partial fold that crosses it into two short ridges on the two edges, whose
/// curvature reads as caps; the sheet detection reads the sheet as the tube it was cut from and
/// sees the fold whole.
void DropFoldPiecesAtTheCut(const HeightGrid& grid, const std::vector<char>& foldNodes,
  const std::vector<char>& polypNodes, std::vector<char>& marks)
{
  int count = 0;
  const std::vector<int> piece = LabelComponents(
    grid, marks, [](const std::vector<std::size_t>&) { return true; }, count);
  std::vector<int> size(count + 1, 0), onFold(count + 1, 0);
  std::vector<char> atEdge(count + 1, 0), polyp(count + 1, 0);
  for (std::size_t k = 0; k < piece.size(); ++k)
  {
    const int r = piece[k];
    if (r == 0)
    {
      continue;
    }
    ++size[r];
    onFold[r] += foldNodes[k] ? 1 : 0;
    polyp[r] = polyp[r] || polypNodes[k];
    atEdge[r] =
      atEdge[r] || OnSheetEdge(grid, static_cast<int>(k % grid.Ns), static_cast<int>(k / grid.Ns));
  }
  for (std::size_t k = 0; k < piece.size(); ++k)
  {
    const int r = piece[k];
    if (r > 0 && atEdge[r] && !polyp[r] && 2 * onFold[r] >= size[r])
    {
      marks[k] = 0;
    }
  }
}

/// The polyp regions on the grid and the fold part with them filled in.
struct PolypRegions
{
  std::vector<int> Region;      ///< per node: 0, or the 1-based region (its margin included)
  std::vector<double> Distance; ///< per node: mm from its region's polyp (0 on it)
  std::vector<int> Ring;        ///< per node: the polyp whose footprint is nearest, within the ring
  std::vector<double> RingDistance; ///< per node: mm from that footprint (0 on it)
  /// Per region: 0, or the region whose motion its points are fitted to as well (a wall polyp
  /// split off it, SplitOffWallPolyps: that region moves as it did with the wall polyp).
  std::vector<int> FittedWith;
  HeightGrid FoldPart;
};

/// The marks' connected sets as polyp regions (p.Region, count), the fold part filled in under
/// them across the axis (p.FoldPart), and the cap: the height above that fold part.
HeightGrid RegionsOverTheirFold(const SheetGrids& g, const FoldGrowthOptions& o,
  const std::vector<char>& caps, PolypRegions& p, int& count)
{
  p.Region = LabelComponents(
    g.Height, caps, [](const std::vector<std::size_t>&) { return true; }, count);
  p.FoldPart = FillAcrossAxisSmoothly(g.Above, caps, o.MinimumFoldHeight, EdgeFillReach(o));
  HeightGrid cap = g.Above;
  for (std::size_t k = 0; k < cap.Values.size(); ++k)
  {
    cap.Values[k] = g.Above.Values[k] - p.FoldPart.Values[k];
  }
  return cap;
}

/// mm: how far beyond each end of a run of a polyp's core nodes (across the axis) the wall under
/// a polyp near a fold's foot is looked for (HoldWallPolypsOverTheirFoot): a polyp's flank
/// that its marks stop short of falls to the wall within a node or two, a fold's raised-cosine
/// taper beyond a crest polyp at a partial fold's end does not (with 2.5 mm, EdgeFillReach, the
/// crest polyps there were held and their folds stayed up).
constexpr double WallPolypFootReach = 1.5;

/// A polyp near a fold's foot whose marks stop short of its own foot across the axis: the fill
/// under its core (FillAcrossAxisSmoothly) starts on its own flank and reads its height as
/// fold, more than WallPolypFoldShare of its core then stands on a fold and the polyp is grown
/// down with the fold beside it. Read again with the lowest of the field within
/// WallPolypFootReach beyond each end of each run (as at the sheet's edge), a region whose core
/// stands on the wall by that reading (at most WallPolypFoldShare of its nodes over a fold part
/// of minimumFoldHeight) takes that reading under its core: it is a wall polyp, held in place
/// (FitPolypMotions). Left as they are: the rest of a region a wall polyp was split off
/// (fittedWith; SplitOffWallPolyps found a polyp on a fold in it) and a region whose core
/// reaches the sheet's edge across the axis (the fill there already reads the wall beyond the
/// one end, and the polyp's other piece lies beyond the cut).
void HoldWallPolypsOverTheirFoot(const SheetGrids& g, const FoldGrowthOptions& o,
  const std::vector<char>& coreNodes, const std::vector<int>& core,
  const std::vector<int>& fittedWith, int count, HeightGrid& foldPart)
{
  std::vector<char> left(count + 1, 0);
  for (std::size_t r = 1; r < fittedWith.size(); ++r)
  {
    if (fittedWith[r] > 0 && fittedWith[r] <= count)
    {
      left[fittedWith[r]] = 1;
    }
  }
  const HeightGrid& above = g.Above;
  for (int i = 0; i < above.Ns; ++i)
  {
    for (const int j : { 0, above.Nv - 1 })
    {
      const int r = core[static_cast<std::size_t>(j) * above.Ns + i];
      if (r > 0)
      {
        left[r] = 1;
      }
    }
  }
  const HeightGrid wall =
    FillAcrossAxisSmoothly(above, coreNodes, o.MinimumFoldHeight, WallPolypFootReach, true);
  std::vector<int> size(count + 1, 0), onFold(count + 1, 0), onFoldByWall(count + 1, 0);
  for (std::size_t k = 0; k < core.size(); ++k)
  {
    const int r = core[k];
    if (r > 0)
    {
      ++size[r];
      onFold[r] += foldPart.Values[k] >= o.MinimumFoldHeight ? 1 : 0;
      onFoldByWall[r] += wall.Values[k] >= o.MinimumFoldHeight ? 1 : 0;
    }
  }
  for (std::size_t k = 0; k < core.size(); ++k)
  {
    const int r = core[k];
    if (r > 0 && !left[r] && onFold[r] > WallPolypFoldShare * size[r] &&
      onFoldByWall[r] <= WallPolypFoldShare * size[r])
    {
      foldPart.Values[k] = std::min(foldPart.Values[k], wall.Values[k]);
    }
  }
}

/// The polyps (caps by curvature, compact bumps, domes), the fold part under them (filled in
/// across the axis), and the regions that stand high enough above it.
PolypRegions FindPolypRegions(
  const TriangleMesh& mesh, const SheetGrids& g, const FoldGrowthOptions& o, int& count)
{
  PolypRegions p;
  SurfaceCurvatureOptions curvatureOptions;
  curvatureOptions.CoarseCopyEdgeLength = o.CurvatureCopyEdgeLength;
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(mesh, curvatureOptions);
  std::vector<char> caps = CurvatureCapNodes(mesh, curvature, g.Sac, g.Height, o);
  MarkCompactBumps(g.Above, o.MaximumPolypDiameter, o.MinimumPolypHeight, caps);
  // Added after the trim of the cut's fold pieces, which would take a polyp on the cut whole.
  std::vector<char> bumps(caps.size(), 0);
  MarkWrappedCompactBumps(g, o, bumps);
  MarkDomes(g.Above, o.MaximumPolypDiameter, o.MinimumPolypHeight, caps);
  CloseMarks(g.Height, caps, PolypClosingRadius(o));
  if (o.SheetDetectionPolyps)
  {
    const DetectedPolypNodes detected = SheetDetectionPolypNodes(mesh, curvature, g, caps, o);
    bool heldInPart = false;
    DropFoldPiecesAtTheCut(g.Height, detected.FoldNodes, detected.PolypNodes, caps);
    for (std::size_t k = 0; k < caps.size(); ++k)
    {
      caps[k] = caps[k] || detected.Kept[k] || bumps[k];
      heldInPart = heldInPart || detected.HeldInPart[k];
    }
    if (heldInPart)
    {
      ExtendMarksDownFlanks(g.Above, detected.HeldInPart, caps);
      CloseMarksWithin(g.Height, detected.HeldInPart, HeldPolypClosingNodes, caps);
    }
  }
  else
  {
    for (std::size_t k = 0; k < caps.size(); ++k)
    {
      caps[k] = caps[k] || bumps[k];
    }
  }
  MarkFlankCliffs(g.Above, o, caps);
  HeightGrid cap = RegionsOverTheirFold(g, o, caps, p, count);
  if (AddFoldBumpsNoRegionHolds(g, o, cap, p.Region, count, caps))
  {
    cap = RegionsOverTheirFold(g, o, caps, p, count);
  }
  DropLowRegions(cap, o.MinimumPolypHeight, p.Region, count);
  std::vector<int> footprint = p.Region; // each polyp's footprint, its foot included
  KeepPolypCores(cap, o.PolypFootFraction, p.Region, count);
  // The fold part filled in under the cores kept (a dropped cap or a polyp's foot is fold).
  // (Splitting off wall polyps relabels the cores, not which nodes they hold.)
  const std::vector<char> kept = LabelledNodes(p.Region);
  p.FoldPart = FillAcrossAxisSmoothly(g.Above, kept, o.MinimumFoldHeight, EdgeFillReach(o));
  SplitOffWallPolyps(g.Height, cap, p.FoldPart, o.MinimumPolypHeight, o.MinimumFoldHeight, kept,
    p.Region, footprint, p.FittedWith, count);
  HoldWallPolypsOverTheirFoot(g, o, kept, p.Region, p.FittedWith, count, p.FoldPart);
  p.Ring = footprint;
  NearestCap(g.Height, p.Ring, p.RingDistance, PolypRingWidth(g.Height.Spacing));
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

/// How each point of a polyp region moves (its rigid weight, 1: with the polyp's rigid
/// motion, 0: with the growth) and where that motion is fitted.
struct PolypMotionWeights
{
  std::vector<double> RigidWeight;
  PolypFitPoints Fit;
};

/// A polyp's core (its footprint above its foot, the overhang's underside with it) moves
/// rigidly; its foot and margin blend from that motion to the growth with the distance from the
/// core. The motion is fitted to the ring of wall around the polyp's footprint, which takes its
/// growth: so the polyp tilts and sinks with the fold under and beside it.
PolypMotionWeights WeighPolypFootprints(const TriangleMesh& mesh, const SheetGrids& g,
  const PolypRegions& p, const FoldGrowthField& field, const FoldGrowthOptions& o)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  PolypMotionWeights m;
  m.RigidWeight.assign(n, 0.0);
  m.Fit.Ring.assign(n, 0);
  m.Fit.Core.assign(n, 0);
  m.Fit.Target = mesh.Points + field.GrowthDisplacement;
  m.Fit.CoreTarget = m.Fit.Target;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const double s = g.Sac(i, 0), v = g.Sac(i, 1);
    const std::size_t node = NearestNode(g.Height, s, v);
    if (p.Ring[node] > 0 && p.RingDistance[node] > 0.0)
    {
      m.Fit.Ring[i] = p.Ring[node];
    }
    if (field.PolypRegion[i] == 0)
    {
      continue;
    }
    const double d = p.Distance[node];
    const double w = o.PolypMargin > 0.0 ? std::clamp(1.0 - d / o.PolypMargin, 0.0, 1.0) : 1.0;
    m.RigidWeight[i] = w * w * (3.0 - 2.0 * w);
    if (d <= 0.0)
    {
      const double f = Sample(p.FoldPart, s, v);
      m.Fit.Core[i] = 1;
      m.Fit.CoreTarget.row(i) = mesh.Points.row(i) -
        (std::isnan(f) ? 0.0 : SoftCut(f, o.MinimumFoldHeight)) * g.Frame.N.transpose();
    }
  }
  return m;
}

/// Of a polyp region point's own height above the fold part (its cap): the least height above
/// the wall it keeps where the growth sinks it below. A polyp sunk by d keeps the band of its
/// foot up to 1.11 d squeezed to a tenth of its height on the wall: laid flat on it, a steep
/// foot's triangles would be crushed, and the stretch's Newton steps turn crushed triangles
/// over. A larger share bends the foot of a polyp on a fold's side (Performance.md, "A sunk
/// polyp's foot squeezed onto the wall").
constexpr double FloorCapShare = 0.1;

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
  FitPolypMotions(mesh, field, m.Fit, p.FittedWith, g, o.MinimumFoldHeight, rotation, translation);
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
      // foot, which the rigid motion of a polyp on a crest would sink, stop on it, and the foot
      // of a polyp sunk below it is squeezed onto it (FloorCapShare).
      const Eigen::Vector3d P = X + field.GrowthDisplacement.row(i).transpose();
      const double base = Sample(g.Base, frame.A.dot(P), frame.C.dot(P));
      if (!std::isnan(base))
      {
        const double height = frame.N.dot(P) - base;
        const double floor = FloorCapShare * std::max(0.0, field.CapHeight[i]);
        field.GrowthDisplacement.row(i) += std::max(0.0, floor - height) * frame.N.transpose();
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
  else if (!(o.DetectedPolypTopFraction >= 0.0 && o.DetectedPolypTopFraction < 1.0))
  {
    msg << "the detected polyp top fraction must lie in [0, 1) (got " << o.DetectedPolypTopFraction
        << "); 0.6 is the default";
  }
  else if (!(o.GridSpacing >= 0.0) || !std::isfinite(o.GridSpacing))
  {
    msg << "the fold grid spacing must be >= 0 mm (got " << o.GridSpacing
        << "); 0 chooses half the mean edge length";
  }
  else if (!(o.CurvatureCopyEdgeLength >= 0.0) || !std::isfinite(o.CurvatureCopyEdgeLength))
  {
    msg << "the curvature copy's edge length must be >= 0 mm (got " << o.CurvatureCopyEdgeLength
        << "); 0 computes the curvature on the sheet itself";
  }
  else if (!(o.EndBandWidth >= 0.0) || !std::isfinite(o.EndBandWidth))
  {
    msg << "the end band width must be >= 0 mm (got " << o.EndBandWidth
        << "); pass the stretch's End Band Width, or 0 for no band";
  }
  return msg.str();
}

//------------------------------------------------------------------------------
FoldGrowthField ComputeFoldGrowth(const TriangleMesh& mesh, const FoldGrowthOptions& o)
{
  FoldGrowthField field;
  field.Error = ValidateFoldGrowthOptions(o);
  SheetGrids grids;
  if (field.Error.empty() && mesh.NumberOfTriangles() == 0)
  {
    field.Error = "the sheet has no triangles";
  }
  if (field.Error.empty())
  {
    // The curvature and the grids index the points: bad indices or coordinates are refused here.
    field.Error = ValidateTriangleMesh(mesh).Problem;
  }
  if (field.Error.empty())
  {
    field.Error = MakeSheetGrids(mesh, o.Axis, o.MaximumFoldWidth, o.GridSpacing, grids);
  }
  if (!field.Error.empty())
  {
    return field;
  }
  field.Normal = grids.Frame.N;
  const PolypRegions polyps = FindPolypRegions(mesh, grids, o, field.NumberOfPolypRegions);
  SampleAtPoints(grids, polyps, o, field);
  ComposeGrowth(mesh, grids, polyps, o, field);
  HoldGrowthAtEndBands(mesh, o.Axis.normalized(), o.EndBandWidth, field);
  return field;
}

//------------------------------------------------------------------------------
void HoldGrowthAtEndBands(
  const TriangleMesh& mesh, const Eigen::Vector3d& axis, double bandWidth, FoldGrowthField& field)
{
  const Eigen::Index n = mesh.NumberOfPoints();
  if (!(bandWidth > 0.0) || n == 0 || field.GrowthDisplacement.rows() != n)
  {
    return;
  }
  // The bands are the stretch's: measured from the extremes of the points the triangles use.
  const std::vector<char> used = PointsUsedByTriangles(mesh);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    if (used[i])
    {
      const double x = mesh.Points.row(i).dot(axis);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  field.LargestFoldHeight = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const double x = mesh.Points.row(i).dot(axis);
    const double d = std::min(x - lo, hi - x) - bandWidth; // beyond the nearer band's edge
    const double w = std::clamp(d / bandWidth, 0.0, 1.0);
    const double weight = w * w * (3.0 - 2.0 * w);
    field.GrowthDisplacement.row(i) *= weight;
    field.FoldHeight[i] *= weight;
    field.LargestFoldHeight = std::max(field.LargestFoldHeight, field.FoldHeight[i]);
  }
}

} // namespace foldremoval
