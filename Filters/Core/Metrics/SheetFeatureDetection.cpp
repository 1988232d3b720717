#include "SheetFeatureDetection.h"

#include "SheetHeightField.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace foldremoval
{
namespace
{
using namespace sheet;

constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

int Column(std::size_t node, const HeightGrid& g)
{
  return static_cast<int>(node % g.Ns);
}

int Row(std::size_t node, const HeightGrid& g)
{
  return static_cast<int>(node / g.Ns);
}

/// The median of the non-empty values.
double MedianValue(const HeightGrid& g)
{
  std::vector<double> values;
  for (double x : g.Values)
  {
    if (!std::isnan(x))
    {
      values.push_back(x);
    }
  }
  if (values.empty())
  {
    return 0.0;
  }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

/// One connected piece of a fold on the grid.
struct FoldPiece
{
  std::vector<std::size_t> Nodes;
  std::vector<char> Rows; ///< per grid row: covered
  int FirstRow = 0, LastRow = 0;
  double Crest = 0.0;      ///< height-weighted mean axial position of the per-row crests, mm
  double Width = 0.0;      ///< median axial width over its rows, mm
  double Height = 0.0;     ///< highest node above the wall, mm
  bool TouchesLow = false; ///< on the cut edge at the first sheet row
  bool TouchesHigh = false;
};

FoldPiece DescribePiece(
  const HeightGrid& fold, const std::vector<std::size_t>& nodes, int firstRow, int lastRow)
{
  FoldPiece piece;
  piece.Nodes = nodes;
  piece.Rows.assign(fold.Nv, 0);
  std::vector<double> crestValue(fold.Nv, -1.0), crestS(fold.Nv, 0.0);
  std::vector<int> lo(fold.Nv, fold.Ns), hi(fold.Nv, -1);
  for (std::size_t m : nodes)
  {
    const int i = Column(m, fold), j = Row(m, fold);
    piece.Rows[j] = 1;
    lo[j] = std::min(lo[j], i);
    hi[j] = std::max(hi[j], i);
    if (fold.Values[m] > crestValue[j])
    {
      crestValue[j] = fold.Values[m];
      crestS[j] = fold.S0 + i * fold.Spacing;
    }
    piece.Height = std::max(piece.Height, fold.Values[m]);
  }
  double weight = 0.0, sum = 0.0;
  std::vector<double> widths;
  piece.FirstRow = fold.Nv;
  piece.LastRow = -1;
  for (int j = 0; j < fold.Nv; ++j)
  {
    if (piece.Rows[j])
    {
      piece.FirstRow = std::min(piece.FirstRow, j);
      piece.LastRow = std::max(piece.LastRow, j);
      sum += crestValue[j] * crestS[j];
      weight += crestValue[j];
      widths.push_back((hi[j] - lo[j] + 1) * fold.Spacing);
    }
  }
  piece.Crest = weight > 0.0 ? sum / weight : 0.0;
  std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
  piece.Width = widths[widths.size() / 2];
  piece.TouchesLow = piece.FirstRow <= firstRow + 1;
  piece.TouchesHigh = piece.LastRow >= lastRow - 1;
  return piece;
}

/// Rows covered by a piece, counted.
int CoveredRows(const FoldPiece& p)
{
  return static_cast<int>(std::count(p.Rows.begin(), p.Rows.end(), 1));
}

/// The gap (in rows) between two pieces' row sets around the tube: the sheet's first and last
/// rows are neighbours (the cut). 0 when they overlap or touch.
int CircumferentialGap(const FoldPiece& a, const FoldPiece& b, int firstRow, int lastRow)
{
  const int n = lastRow - firstRow + 1;
  std::vector<char> both(n, 0);
  for (int j = firstRow; j <= lastRow; ++j)
  {
    both[j - firstRow] = static_cast<char>((a.Rows[j] ? 1 : 0) | (b.Rows[j] ? 2 : 0));
  }
  // The longest run of uncovered rows that has a on one side and b on the other, cyclically.
  int best = n;
  for (int start = 0; start < n; ++start)
  {
    if (both[start] == 0)
    {
      continue;
    }
    int k = 1;
    while (k < n && both[(start + k) % n] == 0)
    {
      ++k;
    }
    if (k < n)
    {
      const char from = both[start], to = both[(start + k) % n];
      if ((from | to) == 3 && (from != to || from == 3))
      {
        best = std::min(best, k - 1);
      }
    }
  }
  return best;
}

/// The folds on the grid: per node 0 or the fold's index (1-based, by crest position), with
/// their circumferential fractions and heights.
struct GridFolds
{
  std::vector<int> Label;
  std::vector<FoldPiece> Folds;
  std::vector<double> Fraction;
};

GridFolds FindFolds(const HeightGrid& foldPart, const SheetDetectionOptions& o)
{
  GridFolds result;
  // Above the wall's median level, smoothed over about 1 mm against noise.
  HeightGrid fold = BoxSmooth(foldPart, Nodes(1.0, foldPart.Spacing));
  const double wall = MedianValue(fold);
  for (double& x : fold.Values)
  {
    x -= wall;
  }
  const std::vector<char> rows = SheetRows(fold);
  int firstRow = fold.Nv, lastRow = -1;
  for (int j = 0; j < fold.Nv; ++j)
  {
    if (rows[j])
    {
      firstRow = std::min(firstRow, j);
      lastRow = std::max(lastRow, j);
    }
  }
  std::vector<char> raised(fold.Values.size(), 0);
  for (std::size_t k = 0; k < raised.size(); ++k)
  {
    raised[k] = fold.Values[k] >= o.FoldFootHeight ? 1 : 0;
  }
  std::vector<FoldPiece> pieces;
  int count = 0;
  LabelComponents(
    fold, raised,
    [&](const std::vector<std::size_t>& nodes)
    {
      double highest = -1.0;
      for (std::size_t m : nodes)
      {
        highest = std::max(highest, fold.Values[m]);
      }
      if (highest >= o.MinimumFoldHeight)
      {
        pieces.push_back(DescribePiece(fold, nodes, firstRow, lastRow));
      }
      return false;
    },
    count);
  // Pieces of one ridge: crests within half their width along the axis, and close around the
  // circumference.
  const int maximumGap = static_cast<int>(std::floor(o.MaximumFoldGap / fold.Spacing));
  bool merged = true;
  while (merged)
  {
    merged = false;
    for (std::size_t a = 0; a < pieces.size() && !merged; ++a)
    {
      for (std::size_t b = a + 1; b < pieces.size() && !merged; ++b)
      {
        const double reach = 0.5 * std::max(pieces[a].Width, pieces[b].Width);
        if (std::abs(pieces[a].Crest - pieces[b].Crest) > reach ||
          CircumferentialGap(pieces[a], pieces[b], firstRow, lastRow) > maximumGap)
        {
          continue;
        }
        std::vector<std::size_t> nodes = pieces[a].Nodes;
        nodes.insert(nodes.end(), pieces[b].Nodes.begin(), pieces[b].Nodes.end());
        pieces[a] = DescribePiece(fold, nodes, firstRow, lastRow);
        pieces.erase(pieces.begin() + b);
        merged = true;
      }
    }
  }
  const int sheetRows = std::max(1, static_cast<int>(std::count(rows.begin(), rows.end(), 1)));
  std::vector<FoldPiece> kept;
  for (FoldPiece& p : pieces)
  {
    if (CoveredRows(p) * fold.Spacing >= o.MinimumFoldExtent)
    {
      kept.push_back(std::move(p));
    }
  }
  std::sort(kept.begin(), kept.end(),
    [](const FoldPiece& a, const FoldPiece& b) { return a.Crest < b.Crest; });
  result.Label.assign(fold.Values.size(), 0);
  for (std::size_t f = 0; f < kept.size(); ++f)
  {
    for (std::size_t m : kept[f].Nodes)
    {
      result.Label[m] = static_cast<int>(f) + 1;
    }
    result.Fraction.push_back(static_cast<double>(CoveredRows(kept[f])) / sheetRows);
  }
  result.Folds = std::move(kept);
  return result;
}

/// The polyp regions and the fold part with them filled in, on the sheet's grid.
struct GridPolyps
{
  std::vector<int> Region;
  int Count = 0;
  HeightGrid FoldPart, Cap;
};

/// The sheet's grids with the circumference closed: when the first and last rows (the two
/// sides of the cut) carry the same heights, Rows rows of each side are copied beyond the
/// other, so that domes, bumps and fills see across the cut. Source maps a padded row to its
/// row on the sheet.
struct PaddedSheet
{
  HeightGrid Height, Above;
  int Rows = 0;
  std::vector<int> Source;
};

PaddedSheet PadAroundTheCut(const SheetGrids& g, int rows, double maximumFoldWidth)
{
  PaddedSheet p;
  int firstRow = 0, lastRow = 0;
  p.Rows = ClosedAroundTheCut(g.Height, firstRow, lastRow) ? rows : 0;
  const int period = lastRow - firstRow; // rows firstRow and lastRow are the same line
  p.Height = g.Height;
  p.Height.Nv = g.Height.Nv + 2 * p.Rows;
  p.Height.V0 = g.Height.V0 - p.Rows * g.Height.Spacing;
  p.Height.Values.assign(static_cast<std::size_t>(p.Height.Nv) * p.Height.Ns, NaN);
  p.Source.assign(p.Height.Nv, -1);
  for (int jp = 0; jp < p.Height.Nv; ++jp)
  {
    int j = jp - p.Rows;
    if (p.Rows > 0 && j < firstRow)
    {
      j += period;
    }
    else if (p.Rows > 0 && j > lastRow)
    {
      j -= period;
    }
    if (j < 0 || j >= g.Height.Nv)
    {
      continue;
    }
    p.Source[jp] = j;
    for (int i = 0; i < g.Height.Ns; ++i)
    {
      p.Height.At(i, jp) = g.Height.At(i, j);
    }
  }
  if (p.Rows == 0)
  {
    p.Above = g.Above;
    return p;
  }
  const HeightGrid base =
    BoxSmooth(Opening1D(p.Height, true, Nodes(maximumFoldWidth, p.Height.Spacing)),
      Nodes(2.0, p.Height.Spacing));
  p.Above = p.Height;
  for (std::size_t k = 0; k < p.Above.Values.size(); ++k)
  {
    p.Above.Values[k] = p.Height.Values[k] - base.Values[k];
  }
  return p;
}

/// Every copy of a marked node marked (the copies of one sheet row agree).
void MarkAllCopies(const PaddedSheet& p, std::vector<char>& marked)
{
  const HeightGrid& h = p.Height;
  std::vector<char> onSheet(static_cast<std::size_t>(h.Ns) * (h.Nv - 2 * p.Rows), 0);
  for (int jp = 0; jp < h.Nv; ++jp)
  {
    for (int i = 0; i < h.Ns && p.Source[jp] >= 0; ++i)
    {
      onSheet[static_cast<std::size_t>(p.Source[jp]) * h.Ns + i] |=
        marked[static_cast<std::size_t>(jp) * h.Ns + i];
    }
  }
  for (int jp = 0; jp < h.Nv; ++jp)
  {
    for (int i = 0; i < h.Ns && p.Source[jp] >= 0; ++i)
    {
      marked[static_cast<std::size_t>(jp) * h.Ns + i] =
        onSheet[static_cast<std::size_t>(p.Source[jp]) * h.Ns + i];
    }
  }
}

/// The marks of the polyps Fold Growth finds (spheres fitted to the curvature's caps, domes,
/// compact bumps), on the padded grid.
std::vector<char> PolypMarks(const TriangleMesh& mesh, const SurfaceCurvatureResult& curvature,
  const SheetGrids& g, const PaddedSheet& p, const SheetDetectionOptions& o)
{
  std::vector<char> marked(p.Height.Values.size(), 0);
  const DetectedFeatures detected = DetectFeatures(mesh, curvature, o.Caps);
  std::vector<std::vector<Eigen::Vector3d>> capPoints(
    detected.NumberOfFolds + detected.NumberOfPolyps + 1);
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    if (detected.FeatureType[i] == static_cast<int>(FeatureKind::Polyp))
    {
      capPoints[detected.FeatureId[i]].push_back(mesh.Points.row(i).transpose());
    }
  }
  MarkSpheres(mesh, g.Sac, p.Height, MergedCapSpheres(capPoints, o.MaximumPolypDiameter), marked);
  MarkCompactBumps(p.Above, o.MaximumPolypDiameter, o.MinimumPolypHeight, marked);
  MarkDomes(p.Above, o.MaximumPolypDiameter, o.MinimumPolypHeight, marked);
  MarkAllCopies(p, marked);
  return marked;
}

/// The regions of the marks at least MinimumPolypHeight above the fold part filled in under
/// them, brought back from the padded grid to the sheet's (a region across the cut is one).
GridPolyps PolypRegions(const SheetGrids& g, const PaddedSheet& p, const std::vector<char>& marked,
  const SheetDetectionOptions& o)
{
  int count = 0;
  std::vector<int> region = LabelComponents(
    p.Height, marked, [](const std::vector<std::size_t>&) { return true; }, count);
  const HeightGrid foldPart = FillAcrossAxis(p.Above, marked);
  HeightGrid cap = p.Above;
  for (std::size_t k = 0; k < cap.Values.size(); ++k)
  {
    cap.Values[k] = p.Above.Values[k] - foldPart.Values[k];
  }
  DropLowRegions(cap, o.MinimumPolypHeight, region, count);
  // Back to the sheet's rows: the main copy (row + Rows) first; labels of copies of one node
  // are one region.
  std::vector<int> parent(count + 1);
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<int(int)> root = [&](int r)
  { return parent[r] == r ? r : parent[r] = root(parent[r]); };
  GridPolyps out;
  out.FoldPart = g.Above;
  out.Cap = g.Above;
  out.Region.assign(g.Height.Values.size(), 0);
  const HeightGrid& h = p.Height;
  for (int jp = 0; jp < h.Nv; ++jp)
  {
    const int j = p.Source[jp];
    const bool main = jp - p.Rows == j;
    for (int i = 0; i < h.Ns && j >= 0; ++i)
    {
      const std::size_t kp = static_cast<std::size_t>(jp) * h.Ns + i,
                        k = static_cast<std::size_t>(j) * h.Ns + i;
      if (main)
      {
        out.FoldPart.Values[k] = foldPart.Values[kp];
        out.Cap.Values[k] = cap.Values[kp];
      }
      if (region[kp] == 0)
      {
        continue;
      }
      if (out.Region[k] == 0)
      {
        out.Region[k] = region[kp];
      }
      else
      {
        parent[root(region[kp])] = root(out.Region[k]);
      }
    }
  }
  std::vector<int> number(count + 1, 0);
  for (int r = 1; r <= count; ++r)
  {
    if (root(r) == r)
    {
      number[r] = ++out.Count;
    }
  }
  for (int& r : out.Region)
  {
    r = r > 0 ? number[root(r)] : 0;
  }
  return out;
}

/// Marks the polyps on fold crests that the caps, domes and bumps miss: a polyp on a crest
/// near the tube's axis spreads around the circumference when the tube is cut open, wider
/// than a dome. Along each fold's crest line (its highest node per row; around the cut too
/// for a full ring on a closed sheet), a row is a bump when it stands at least
/// MinimumPolypHeight above the higher of the lowest crests within twice MaximumPolypDiameter on
/// either side, both sides on the fold (a partial fold's ends are not a bump); the bump grows
/// over the connected rows a quarter of that high, and its nodes that stand a quarter of
/// MinimumPolypHeight above the fold filled in across the axis under it are marked.
void MarkCrestPolyps(const HeightGrid& foldPart, const GridFolds& folds, const PaddedSheet& p,
  const SheetDetectionOptions& o, std::vector<char>& marked)
{
  const int nv = foldPart.Nv, radius = Nodes(4.0 * o.MaximumPolypDiameter, foldPart.Spacing);
  std::vector<char> bump(foldPart.Values.size(), 0);
  bool any = false;
  for (std::size_t f = 0; f < folds.Folds.size(); ++f)
  {
    const FoldPiece& fold = folds.Folds[f];
    const bool cyclic = p.Rows > 0 && folds.Fraction[f] >= o.FullRingFraction;
    std::vector<double> crest(nv, NaN);
    for (std::size_t m : fold.Nodes)
    {
      const int j = Row(m, foldPart);
      crest[j] = std::isnan(crest[j]) ? foldPart.Values[m] : std::max(crest[j], foldPart.Values[m]);
    }
    auto at = [&](int j)
    {
      if (cyclic)
      {
        const int n = fold.LastRow - fold.FirstRow + 1;
        j = fold.FirstRow + ((j - fold.FirstRow) % n + n) % n;
      }
      return j >= 0 && j < nv ? crest[j] : NaN;
    };
    std::vector<double> dome(nv, 0.0);
    for (int j = 0; j < nv; ++j)
    {
      if (std::isnan(crest[j]))
      {
        continue;
      }
      double lowest[2] = { crest[j], crest[j] };
      bool inside = true;
      for (int side = 0; side < 2 && inside; ++side)
      {
        for (int d = 1; d <= radius && inside; ++d)
        {
          const double c = at(side == 0 ? j - d : j + d);
          inside = !std::isnan(c);
          lowest[side] = inside ? std::min(lowest[side], c) : lowest[side];
        }
      }
      dome[j] = inside ? crest[j] - std::max(lowest[0], lowest[1]) : 0.0;
    }
    // Rows of a bump: connected rows a quarter of the height up, holding a full-height row.
    for (int j = 0; j < nv;)
    {
      if (!(dome[j] >= 0.25 * o.MinimumPolypHeight))
      {
        ++j;
        continue;
      }
      int end = j;
      double top = 0.0;
      while (end < nv && dome[end] >= 0.25 * o.MinimumPolypHeight)
      {
        top = std::max(top, dome[end++]);
      }
      if (top >= o.MinimumPolypHeight)
      {
        for (std::size_t m : fold.Nodes)
        {
          const int row = Row(m, foldPart);
          bump[m] = row >= j && row < end ? 1 : bump[m];
        }
        any = true;
      }
      j = end;
    }
  }
  if (!any)
  {
    return;
  }
  const HeightGrid under = FillAcrossAxis(foldPart, bump);
  for (std::size_t m = 0; m < bump.size(); ++m)
  {
    if (bump[m] && foldPart.Values[m] - under.Values[m] >= 0.25 * o.MinimumPolypHeight)
    {
      const int i = Column(m, foldPart), j = Row(m, foldPart);
      marked[static_cast<std::size_t>(j + p.Rows) * foldPart.Ns + i] = 1;
    }
  }
  MarkAllCopies(p, marked);
}

/// Marks the polyps that stand on a fold's flank or crest: a fold is a ridge across the axis,
/// so along the circumference its height changes only slowly (a full ring keeps it, a partial
/// fold rises to it and falls off over its tapering ends), while a polyp is a bump there no
/// wider than MaximumPolypDiameter. In each grid column (fixed position along the axis) the
/// fold part is opened along the circumference over MaximumPolypDiameter (on the padded grid:
/// around the cut too). A fold keeps its cross-section along the axis, so where the opening
/// cuts a fold's own top it cuts a row's nodes by one fraction of their height; that fraction
/// (per row, the lower quartile over the fold's nodes) is taken off. A connected set of the
/// fold's nodes then standing a quarter of MinimumPolypHeight above the opening is marked when
/// somewhere it stands at least MinimumPolypHeight and more than the opening's own height
/// above it.
void MarkFoldPolyps(const HeightGrid& foldPart, const GridFolds& folds, const PaddedSheet& p,
  const SheetDetectionOptions& o, std::vector<char>& marked)
{
  HeightGrid padded = p.Height;
  std::vector<char> onFold(padded.Values.size(), 0);
  for (int jp = 0; jp < padded.Nv; ++jp)
  {
    const int j = p.Source[jp];
    for (int i = 0; i < padded.Ns; ++i)
    {
      const std::size_t kp = static_cast<std::size_t>(jp) * padded.Ns + i;
      padded.Values[kp] = j >= 0 ? foldPart.At(i, j) : NaN;
      // The sheet's own rows only (their windows lie inside the padded grid); MarkAllCopies
      // marks the copies.
      onFold[kp] =
        jp - p.Rows == j && folds.Label[static_cast<std::size_t>(j) * foldPart.Ns + i] > 0;
    }
  }
  const HeightGrid opened = Opening1D(padded, false, Nodes(o.MaximumPolypDiameter, padded.Spacing));
  std::vector<double> bump(padded.Values.size(), 0.0);
  std::vector<char> raised(padded.Values.size(), 0);
  for (std::size_t k = 0; k < bump.size(); ++k)
  {
    bump[k] =
      onFold[k] && !std::isnan(padded.Values[k]) ? padded.Values[k] - opened.Values[k] : 0.0;
  }
  // A fold keeps its cross-section along the axis, so the opening cuts every node of a row
  // of it (one position around the circumference) by about the same fraction of its height
  // (the top of a partial fold shorter around the circumference than the window); a polyp on
  // it is cut by more. Per row, that fraction (the lower quartile over the fold's nodes) is
  // taken off.
  for (int jp = 0; jp < padded.Nv; ++jp)
  {
    std::vector<double> fraction;
    for (int i = 0; i < padded.Ns; ++i)
    {
      const std::size_t k = static_cast<std::size_t>(jp) * padded.Ns + i;
      if (onFold[k] && padded.Values[k] >= o.FoldFootHeight)
      {
        fraction.push_back(std::max(0.0, bump[k]) / padded.Values[k]);
      }
    }
    if (fraction.empty())
    {
      continue;
    }
    std::nth_element(fraction.begin(), fraction.begin() + fraction.size() / 4, fraction.end());
    const double cut = fraction[fraction.size() / 4];
    for (int i = 0; i < padded.Ns; ++i)
    {
      const std::size_t k = static_cast<std::size_t>(jp) * padded.Ns + i;
      bump[k] = onFold[k] ? bump[k] - cut * padded.Values[k] : 0.0;
    }
  }
  for (std::size_t k = 0; k < bump.size(); ++k)
  {
    raised[k] = bump[k] >= 0.25 * o.MinimumPolypHeight ? 1 : 0;
  }
  int count = 0;
  LabelComponents(
    padded, raised,
    [&](const std::vector<std::size_t>& nodes)
    {
      // A polyp stands on the fold: somewhere it rises above the fold's level around it by
      // at least MinimumPolypHeight and by more than that level (the top of a partial fold
      // shorter around the circumference than the window is cut by only a fraction).
      bool polyp = false;
      for (std::size_t m : nodes)
      {
        polyp = polyp || (bump[m] >= o.MinimumPolypHeight && bump[m] >= opened.Values[m]);
      }
      if (polyp)
      {
        for (std::size_t m : nodes)
        {
          marked[m] = 1;
        }
      }
      return false;
    },
    count);
  MarkAllCopies(p, marked);
}

/// Per polyp region: its extent on the grid and whether it touches the sheet's cut edges
/// (first / last row) or its ends (first / last column).
struct RegionBox
{
  int I0 = std::numeric_limits<int>::max(), I1 = -1, J0 = std::numeric_limits<int>::max(), J1 = -1;
  bool Low = false, High = false, End = false;
  double Apex = 0.0, ApexS = 0.0;
};

/// Drops the polyp regions on the sheet's ends. On a sheet that is not closed around the cut
/// (see PadAroundTheCut), also those on one cut edge only, and joins a region on the first
/// row with one on the last row at the same axial position (one polyp the cut went through).
/// Renumbers by apex position along the axis.
void SortOutEdgeRegions(const HeightGrid& height, const HeightGrid& cap, bool closed, GridPolyps& p)
{
  const std::vector<char> rows = SheetRows(height);
  int firstRow = height.Nv, lastRow = -1;
  for (int j = 0; j < height.Nv; ++j)
  {
    if (rows[j])
    {
      firstRow = std::min(firstRow, j);
      lastRow = std::max(lastRow, j);
    }
  }
  // Each row's first and last node on the sheet: the sheet's ends.
  std::vector<int> rowStart(height.Nv, height.Ns), rowEnd(height.Nv, -1);
  for (int j = 0; j < height.Nv; ++j)
  {
    for (int i = 0; i < height.Ns; ++i)
    {
      if (!std::isnan(height.At(i, j)))
      {
        rowStart[j] = std::min(rowStart[j], i);
        rowEnd[j] = std::max(rowEnd[j], i);
      }
    }
  }
  std::vector<RegionBox> box(p.Count + 1);
  for (std::size_t k = 0; k < p.Region.size(); ++k)
  {
    const int r = p.Region[k];
    if (r == 0 || std::isnan(height.Values[k]))
    {
      continue;
    }
    const int i = Column(k, height), j = Row(k, height);
    RegionBox& b = box[r];
    b.I0 = std::min(b.I0, i);
    b.I1 = std::max(b.I1, i);
    b.J0 = std::min(b.J0, j);
    b.J1 = std::max(b.J1, j);
    b.Low = b.Low || j <= firstRow;
    b.High = b.High || j >= lastRow;
    b.End = b.End || i <= rowStart[j] + 1 || i >= rowEnd[j] - 1;
    if (!std::isnan(cap.Values[k]) && cap.Values[k] > b.Apex)
    {
      b.Apex = cap.Values[k];
      b.ApexS = height.S0 + i * height.Spacing;
    }
  }
  std::vector<int> target(p.Count + 1, 0);
  for (int r = 1; r <= p.Count; ++r)
  {
    target[r] = box[r].End ? 0 : r;
  }
  for (int r = 1; r <= p.Count; ++r)
  {
    if (closed || target[r] == 0 || box[r].Low == box[r].High)
    {
      continue; // off both cut edges (or across the whole width): kept as it is
    }
    int partner = 0;
    for (int q = 1; q <= p.Count && partner == 0; ++q)
    {
      const bool opposite = box[r].Low ? box[q].High && !box[q].Low : box[q].Low && !box[q].High;
      if (q != r && target[q] != 0 && opposite && box[q].I0 <= box[r].I1 && box[r].I0 <= box[q].I1)
      {
        partner = q;
      }
    }
    if (partner == 0)
    {
      target[r] = 0;
    }
    else if (target[partner] == partner)
    {
      target[r] = std::min(r, partner);
      target[partner] = std::min(r, partner);
    }
  }
  // Renumber the kept regions by apex position.
  std::vector<int> roots;
  for (int r = 1; r <= p.Count; ++r)
  {
    if (target[r] == r)
    {
      roots.push_back(r);
    }
  }
  std::sort(roots.begin(), roots.end(), [&](int a, int b) { return box[a].ApexS < box[b].ApexS; });
  std::vector<int> number(p.Count + 1, 0);
  for (std::size_t k = 0; k < roots.size(); ++k)
  {
    number[roots[k]] = static_cast<int>(k) + 1;
  }
  for (int& r : p.Region)
  {
    r = target[r] > 0 ? number[target[r]] : 0;
  }
  p.Count = static_cast<int>(roots.size());
}

/// The sheet's nodes as points of the tube it was cut from: on a sheet closed around the cut
/// (width W = 2 pi R, the heights those towards the tube's axis, as Colon Flatten lays it out:
/// y = phi R, z = R - rho with the median point at z = 0) and lower than R everywhere,
/// (s, rho cos phi, rho sin phi); on any other sheet its own coordinates.
struct TubeCoordinates
{
  bool Closed = false;
  double Radius = 0.0, V0 = 0.0, Level = 0.0;

  Eigen::Vector3d At(double s, double v, double height) const
  {
    if (!this->Closed)
    {
      return Eigen::Vector3d(s, v, height);
    }
    const double rho = this->Radius - (height - this->Level), phi = (v - this->V0) / this->Radius;
    return Eigen::Vector3d(s, rho * std::cos(phi), rho * std::sin(phi));
  }
};

TubeCoordinates MakeTubeCoordinates(const SheetGrids& g, bool closed)
{
  TubeCoordinates t;
  t.Closed = closed;
  const Eigen::VectorXd v = g.Sac.col(1);
  t.V0 = v.minCoeff();
  t.Radius = (v.maxCoeff() - v.minCoeff()) / (2.0 * 3.14159265358979323846);
  std::vector<double> h(g.Sac.rows());
  for (Eigen::Index i = 0; i < g.Sac.rows(); ++i)
  {
    h[i] = g.Sac(i, 2);
  }
  if (h.empty())
  {
    t.Closed = false;
    return t;
  }
  const double highest = *std::max_element(h.begin(), h.end());
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  t.Level = h[h.size() / 2];
  // A tube cut open has nothing at or beyond its axis: a closed sheet whose features reach
  // past R (a flat phantom sheet whose edges happen to agree) is read in its own coordinates.
  t.Closed = closed && t.Radius > 0.0 && highest - t.Level < t.Radius;
  return t;
}

/// Per polyp region: the sphere fitted (in tube coordinates) to the nodes of its upper half
/// (cap at least half the region's highest cap); radius 0 when it is not a polyp-sized sphere.
std::vector<std::pair<Eigen::Vector3d, double>> RegionSpheres(const HeightGrid& height,
  const HeightGrid& cap, const std::vector<int>& region, int count, const TubeCoordinates& tube,
  double maximumPolypDiameter)
{
  std::vector<double> apex(count + 1, 0.0);
  for (std::size_t k = 0; k < region.size(); ++k)
  {
    if (region[k] > 0 && !std::isnan(cap.Values[k]))
    {
      apex[region[k]] = std::max(apex[region[k]], cap.Values[k]);
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> upper(count + 1);
  for (std::size_t k = 0; k < region.size(); ++k)
  {
    const int r = region[k];
    if (r > 0 && !std::isnan(height.Values[k]) && cap.Values[k] >= 0.5 * apex[r])
    {
      upper[r].push_back(tube.At(height.S0 + Column(k, height) * height.Spacing,
        height.V0 + Row(k, height) * height.Spacing, height.Values[k]));
    }
  }
  std::vector<std::pair<Eigen::Vector3d, double>> spheres(
    count + 1, { Eigen::Vector3d::Zero(), 0.0 });
  for (int r = 1; r <= count; ++r)
  {
    const std::pair<Eigen::Vector3d, double> fit = FitSphere(upper[r]);
    if (fit.second > 0.5 && fit.second <= 0.75 * maximumPolypDiameter)
    {
      spheres[r] = fit;
    }
  }
  return spheres;
}

/// Grows the polyp regions to their rim, across the cut too on a closed sheet (on the padded
/// grid): where a polyp meets the wall or the fold belongs to it (a fold keeping it would
/// measure the polyp's foot). A region with a polyp-sized sphere (RegionSpheres) takes the
/// connected nodes within band mm of that sphere, in tube coordinates: its rim is where the
/// sphere meets the wall or the fold, wherever the fold around it lies. The others take the
/// nodes within distance mm. Regions that meet when grown are one polyp (a polyp found as two
/// caps, as one on a partial fold's crest can be); count is updated.
void GrowPolyps(const HeightGrid& g, const PaddedSheet& p, double distance,
  const std::vector<std::pair<Eigen::Vector3d, double>>& spheres, const TubeCoordinates& tube,
  double band, std::vector<int>& region, int& count)
{
  const HeightGrid& h = p.Height;
  std::vector<int> padded(h.Values.size(), 0);
  for (int jp = 0; jp < h.Nv; ++jp)
  {
    for (int i = 0; i < h.Ns && p.Source[jp] >= 0; ++i)
    {
      padded[static_cast<std::size_t>(jp) * h.Ns + i] =
        region[static_cast<std::size_t>(p.Source[jp]) * g.Ns + i];
    }
  }
  const auto hasSphere = [&](int r) { return r > 0 && spheres[r].second > 0.0; };
  std::vector<int> byDistance = padded;
  for (int& r : byDistance)
  {
    r = hasSphere(r) ? 0 : r;
  }
  if (distance > 0.0)
  {
    std::vector<double> reach;
    NearestCap(h, byDistance, reach, distance);
  }
  std::vector<std::size_t> queue;
  for (std::size_t k = 0; k < padded.size(); ++k)
  {
    if (hasSphere(padded[k]))
    {
      queue.push_back(k);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q)
  {
    const int r = padded[queue[q]];
    const int i = Column(queue[q], h), j = Row(queue[q], h);
    for (int dj = -1; dj <= 1; ++dj)
    {
      for (int di = -1; di <= 1; ++di)
      {
        const int ii = i + di, jj = j + dj;
        if (ii < 0 || jj < 0 || ii >= h.Ns || jj >= h.Nv)
        {
          continue;
        }
        const std::size_t m = static_cast<std::size_t>(jj) * h.Ns + ii;
        if (padded[m] != 0 || std::isnan(h.Values[m]))
        {
          continue;
        }
        const Eigen::Vector3d x =
          tube.At(h.S0 + ii * h.Spacing, h.V0 + jj * h.Spacing, h.Values[m]);
        if ((x - spheres[r].first).norm() <= spheres[r].second + band)
        {
          padded[m] = r;
          queue.push_back(m);
        }
      }
    }
  }
  for (std::size_t k = 0; k < padded.size(); ++k)
  {
    padded[k] = padded[k] == 0 ? byDistance[k] : padded[k];
  }
  std::vector<int> parent(count + 1);
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<int(int)> root = [&](int r)
  { return parent[r] == r ? r : parent[r] = root(parent[r]); };
  const auto join = [&](int a, int b)
  {
    if (a > 0 && b > 0 && root(a) != root(b))
    {
      parent[std::max(root(a), root(b))] = std::min(root(a), root(b));
    }
  };
  for (int jp = 0; jp < h.Nv; ++jp)
  {
    for (int i = 0; i < h.Ns && p.Source[jp] >= 0; ++i)
    {
      const int grown = padded[static_cast<std::size_t>(jp) * h.Ns + i];
      int& here = region[static_cast<std::size_t>(p.Source[jp]) * g.Ns + i];
      if (here == 0)
      {
        here = grown;
      }
      join(here, grown);
    }
  }
  for (std::size_t k = 0; k < region.size(); ++k)
  {
    region[k] = std::isnan(g.Values[k]) ? 0 : region[k];
  }
  for (int j = 0; j < g.Nv; ++j)
  {
    for (int i = 0; i < g.Ns; ++i)
    {
      const int here = region[static_cast<std::size_t>(j) * g.Ns + i];
      join(here, i + 1 < g.Ns ? region[static_cast<std::size_t>(j) * g.Ns + i + 1] : 0);
      join(here, j + 1 < g.Nv ? region[static_cast<std::size_t>(j + 1) * g.Ns + i] : 0);
    }
  }
  std::vector<int> number(count + 1, 0);
  int kept = 0;
  for (int r = 1; r <= count; ++r)
  {
    number[r] = root(r) == r ? ++kept : 0;
  }
  for (int& r : region)
  {
    r = r > 0 ? number[root(r)] : 0;
  }
  count = kept;
}

/// Grows the fold labels by distance mm over nodes that are neither fold nor polyp.
void DilateFolds(
  const HeightGrid& g, const std::vector<int>& polyp, double distance, std::vector<int>& fold)
{
  if (!(distance > 0.0))
  {
    return;
  }
  std::vector<int> grown = fold;
  std::vector<double> reach;
  NearestCap(g, grown, reach, distance);
  for (std::size_t k = 0; k < fold.size(); ++k)
  {
    if (fold[k] == 0 && polyp[k] == 0 && !std::isnan(g.Values[k]))
    {
      fold[k] = grown[k];
    }
  }
}

/// Unlabels the features with fewer points than minimumPoints (too small to measure) and
/// renumbers the others, keeping their order.
void DropSmallFeatures(Eigen::Index minimumPoints, SheetFeatures& result)
{
  const int total = result.Labels.NumberOfFolds + result.Labels.NumberOfPolyps;
  std::vector<Eigen::Index> points(total + 1, 0);
  for (Eigen::Index i = 0; i < result.Labels.FeatureId.size(); ++i)
  {
    ++points[result.Labels.FeatureId[i]];
  }
  std::vector<int> number(total + 1, 0);
  SheetFeatures kept;
  for (int f = 1; f <= total; ++f)
  {
    if (points[f] >= std::max<Eigen::Index>(1, minimumPoints))
    {
      number[f] = static_cast<int>(kept.FullRing.size()) + 1;
      kept.CircumferentialFraction.push_back(result.CircumferentialFraction[f - 1]);
      kept.FullRing.push_back(result.FullRing[f - 1]);
      kept.DetectedHeight.push_back(result.DetectedHeight[f - 1]);
      kept.AxialPosition.push_back(result.AxialPosition[f - 1]);
      (f <= result.Labels.NumberOfFolds ? kept.Labels.NumberOfFolds : kept.Labels.NumberOfPolyps)++;
    }
  }
  for (Eigen::Index i = 0; i < result.Labels.FeatureId.size(); ++i)
  {
    int& id = result.Labels.FeatureId[i];
    id = number[id];
    result.Labels.FeatureType[i] = id == 0 ? 0 : result.Labels.FeatureType[i];
  }
  result.Labels.NumberOfFolds = kept.Labels.NumberOfFolds;
  result.Labels.NumberOfPolyps = kept.Labels.NumberOfPolyps;
  result.CircumferentialFraction.swap(kept.CircumferentialFraction);
  result.FullRing.swap(kept.FullRing);
  result.DetectedHeight.swap(kept.DetectedHeight);
  result.AxialPosition.swap(kept.AxialPosition);
}
} // namespace

//------------------------------------------------------------------------------
std::string ValidateSheetDetectionOptions(const SheetDetectionOptions& o)
{
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto nonNegative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  const std::string windows =
    sheet::ValidateHeightFieldWindows(o.Axis, o.MaximumFoldWidth, o.MaximumPolypDiameter);
  if (!windows.empty())
  {
    return windows;
  }
  if (!positive(o.MinimumFoldHeight))
  {
    msg << "the minimum fold height must be a positive number of mm (got " << o.MinimumFoldHeight
        << "); 1.5 mm is the default";
  }
  else if (!positive(o.FoldFootHeight) || !(o.FoldFootHeight <= o.MinimumFoldHeight))
  {
    msg << "the fold foot height must be positive and at most the minimum fold height (got "
        << o.FoldFootHeight << " mm and " << o.MinimumFoldHeight << " mm); 0.5 mm is the default";
  }
  else if (!nonNegative(o.MinimumFoldExtent) || !nonNegative(o.MaximumFoldGap))
  {
    msg << "the minimum fold extent and the maximum fold gap must be >= 0 mm (got "
        << o.MinimumFoldExtent << " and " << o.MaximumFoldGap << ")";
  }
  else if (!(o.FullRingFraction > 0.0 && o.FullRingFraction <= 1.0))
  {
    msg << "the full ring fraction must lie in (0, 1] (got " << o.FullRingFraction
        << "); 0.85 is the default: a fold around at least 85 % of the circumference is a full "
           "ring";
  }
  else if (!positive(o.MinimumPolypHeight))
  {
    msg << "the minimum polyp height must be a positive number of mm (got " << o.MinimumPolypHeight
        << "); 1.5 mm is the default";
  }
  else if (!nonNegative(o.FoldDilation) || !nonNegative(o.PolypMargin) ||
    !nonNegative(o.PolypSphereBand))
  {
    msg << "the fold dilation, the polyp margin and the polyp sphere band must be >= 0 mm (got "
        << o.FoldDilation << ", " << o.PolypMargin << " and " << o.PolypSphereBand << ")";
  }
  else if (!nonNegative(o.GridSpacing))
  {
    msg << "the detection grid spacing must be >= 0 mm (got " << o.GridSpacing
        << "); 0 chooses half the mean edge length";
  }
  return msg.str();
}

//------------------------------------------------------------------------------
bool IsDetectableSheet(const TriangleMesh& mesh, const Eigen::Vector3d& axis, std::string* reason)
{
  auto fail = [&](const std::string& why)
  {
    if (reason)
    {
      *reason = why;
    }
    return false;
  };
  if (mesh.NumberOfTriangles() == 0 || !axis.allFinite() || !(axis.norm() > 1e-12))
  {
    return fail("the surface has no triangles or the stretch axis is zero");
  }
  SheetFrame frame;
  const std::string problem = MakeFrame(mesh, axis, frame);
  if (!problem.empty())
  {
    return fail("its triangles' normals cancel out across the stretch axis (a closed surface, "
                "a tube or a sheet folded over)");
  }
  const Eigen::VectorXd s = mesh.Points * frame.A, v = mesh.Points * frame.C,
                        h = mesh.Points * frame.N;
  const double along = s.maxCoeff() - s.minCoeff(), across = v.maxCoeff() - v.minCoeff(),
               high = h.maxCoeff() - h.minCoeff();
  if (!(high < 0.5 * std::min(along, across)))
  {
    std::ostringstream msg;
    msg << "it is not flat enough to be read as a height field (height extent " << high
        << " mm against " << along << " mm along and " << across << " mm across the axis)";
    return fail(msg.str());
  }
  return true;
}

//------------------------------------------------------------------------------
SheetFeatures DetectSheetFeatures(const TriangleMesh& input,
  const SurfaceCurvatureResult& curvature, const SheetDetectionOptions& o)
{
  const std::string problem = ValidateSheetDetectionOptions(o);
  if (!problem.empty())
  {
    throw std::invalid_argument("Sheet detection: " + problem + ".");
  }
  SheetFeatures result;
  const Eigen::Index n = input.NumberOfPoints();
  result.Labels.FeatureId = Eigen::VectorXi::Zero(n);
  result.Labels.FeatureType = Eigen::VectorXi::Zero(n);
  // Features that bulge against the normals: the same sheet with its triangles turned over.
  TriangleMesh turned;
  if (o.Caps.FeaturesBulgeAgainstNormals)
  {
    turned = input;
    turned.Triangles.col(1).swap(turned.Triangles.col(2));
  }
  const TriangleMesh& mesh = o.Caps.FeaturesBulgeAgainstNormals ? turned : input;
  if (!IsDetectableSheet(mesh, o.Axis, &result.NotASheet))
  {
    // Still check the curvature's size and the mesh as the shape-index detector does.
    DetectFeatures(input, curvature, o.Caps);
    return result;
  }
  SheetGrids g;
  result.NotASheet = MakeSheetGrids(mesh, o.Axis, o.MaximumFoldWidth, o.GridSpacing, g);
  if (!result.NotASheet.empty())
  {
    return result;
  }
  result.IsSheet = true;
  // Polyps as Fold Growth finds them, then the folds without them, then the polyps on the
  // folds' crests, then the folds again without all polyps.
  const PaddedSheet padded =
    PadAroundTheCut(g, Nodes(2.0 * o.MaximumPolypDiameter, g.Height.Spacing), o.MaximumFoldWidth);
  std::vector<char> marked = PolypMarks(input, curvature, g, padded, o);
  GridPolyps polyps = PolypRegions(g, padded, marked, o);
  {
    const GridFolds found = FindFolds(polyps.FoldPart, o);
    MarkCrestPolyps(polyps.FoldPart, found, padded, o, marked);
    MarkFoldPolyps(polyps.FoldPart, found, padded, o, marked);
  }
  polyps = PolypRegions(g, padded, marked, o);
  SortOutEdgeRegions(g.Height, polyps.Cap, padded.Rows > 0, polyps);
  {
    const TubeCoordinates tube = MakeTubeCoordinates(g, padded.Rows > 0);
    const std::vector<std::pair<Eigen::Vector3d, double>> spheres = RegionSpheres(
      g.Height, polyps.Cap, polyps.Region, polyps.Count, tube, o.MaximumPolypDiameter);
    GrowPolyps(g.Height, padded, o.PolypMargin, spheres, tube, o.PolypSphereBand, polyps.Region,
      polyps.Count);
  }
  GridFolds folds = FindFolds(polyps.FoldPart, o);
  DilateFolds(g.Height, polyps.Region, o.FoldDilation, folds.Label);

  const int nf = static_cast<int>(folds.Folds.size());
  result.Labels.NumberOfFolds = nf;
  result.Labels.NumberOfPolyps = polyps.Count;
  for (int f = 0; f < nf; ++f)
  {
    result.CircumferentialFraction.push_back(folds.Fraction[f]);
    result.FullRing.push_back(folds.Fraction[f] >= o.FullRingFraction ? 1 : 0);
    result.DetectedHeight.push_back(folds.Folds[f].Height);
    result.AxialPosition.push_back(folds.Folds[f].Crest);
  }
  std::vector<double> apex(polyps.Count + 1, 0.0), apexS(polyps.Count + 1, 0.0);
  for (std::size_t k = 0; k < polyps.Region.size(); ++k)
  {
    const int r = polyps.Region[k];
    if (r > 0 && !std::isnan(polyps.Cap.Values[k]) && polyps.Cap.Values[k] > apex[r])
    {
      apex[r] = polyps.Cap.Values[k];
      apexS[r] = g.Height.S0 + Column(k, g.Height) * g.Height.Spacing;
    }
  }
  for (int r = 1; r <= polyps.Count; ++r)
  {
    result.CircumferentialFraction.push_back(NaN);
    result.FullRing.push_back(-1);
    result.DetectedHeight.push_back(apex[r]);
    result.AxialPosition.push_back(apexS[r]);
  }
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const std::size_t node = NearestNode(g.Height, g.Sac(i, 0), g.Sac(i, 1));
    if (polyps.Region[node] > 0)
    {
      result.Labels.FeatureId[i] = nf + polyps.Region[node];
      result.Labels.FeatureType[i] = static_cast<int>(FeatureKind::Polyp);
    }
    else if (folds.Label[node] > 0)
    {
      result.Labels.FeatureId[i] = folds.Label[node];
      result.Labels.FeatureType[i] = static_cast<int>(FeatureKind::Fold);
    }
  }
  DropSmallFeatures(o.Caps.MinimumPolypPoints, result);
  return result;
}

} // namespace foldremoval
