#include "FlattenTrim.h"

#include "FlattenMesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace foldremoval
{
namespace
{

/// Per point, whether it lies on an edge used by one triangle only.
std::vector<char> OnBoundary(const TriangleMesh& sheet)
{
  std::unordered_map<std::int64_t, int> uses;
  uses.reserve(3 * sheet.NumberOfTriangles());
  for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
  {
    for (int e = 0; e < 3; ++e)
    {
      ++uses[flatten::EdgeKey(sheet.Triangles(t, e), sheet.Triangles(t, (e + 1) % 3))];
    }
  }
  std::vector<char> boundary(sheet.NumberOfPoints(), 0);
  for (const auto& edge : uses)
  {
    if (edge.second == 1)
    {
      boundary[static_cast<int>(edge.first & 0xffffffff)] = 1;
      boundary[static_cast<int>(edge.first >> 32)] = 1;
    }
  }
  return boundary;
} // OnBoundary

/// The x of the sheet's open-end points: its boundary points off the long edges y = 0 and
/// y = width (the largest y).
std::vector<double> OpenEndAbscissae(const TriangleMesh& sheet)
{
  const std::vector<char> boundary = OnBoundary(sheet);
  const double width = sheet.Points.col(1).maxCoeff();
  const double tolerance = 1e-6 * std::max(width, 1.0);
  std::vector<double> x;
  for (Eigen::Index v = 0; v < sheet.NumberOfPoints(); ++v)
  {
    const double y = sheet.Points(v, 1);
    if (boundary[v] && y > tolerance && y < width - tolerance)
    {
      x.push_back(sheet.Points(v, 0));
    }
  }
  return x;
} // OpenEndAbscissae

void ValidateTrimOptions(const TriangleMesh& sheet, const SheetTrimOptions& options)
{
  if (sheet.NumberOfTriangles() == 0)
  {
    throw std::invalid_argument("Colon flatten: the sheet to trim has no triangles.");
  }
  if (!(options.Margin >= 0.0) || !std::isfinite(options.Margin))
  {
    throw std::invalid_argument(
      "Colon flatten: Trim Margin must be a finite length of 0 mm or more.");
  }
}

} // namespace

SheetTrimRange FullCircumferenceRange(const TriangleMesh& sheet, const SheetTrimOptions& options)
{
  ValidateTrimOptions(sheet, options);
  const std::vector<double> ends = OpenEndAbscissae(sheet);
  if (ends.size() < 2)
  {
    throw std::invalid_argument(
      "Colon flatten: the sheet has no open ends (no boundary across its width: is the "
      "lumen closed?), so its ends cannot be trimmed straight; turn Trim Ends off.");
  }
  const auto range = std::minmax_element(ends.begin(), ends.end());
  const double middle = 0.5 * (*range.first + *range.second);
  double firstEnd = -HUGE_VAL, lastEnd = HUGE_VAL; // the first end's largest x, the last's least
  for (double x : ends)
  {
    if (x < middle)
    {
      firstEnd = std::max(firstEnd, x);
    }
    else
    {
      lastEnd = std::min(lastEnd, x);
    }
  }
  if (firstEnd == -HUGE_VAL || lastEnd == HUGE_VAL)
  {
    std::ostringstream msg;
    msg << "Colon flatten: the sheet has only one open end (all its end points at x = "
        << *range.first << " mm), so its ends cannot be trimmed straight; turn Trim Ends off.";
    throw std::invalid_argument(msg.str());
  }
  const SheetTrimRange kept{ firstEnd + options.Margin, lastEnd - options.Margin };
  if (kept.End - kept.Start < options.MinimumLength)
  {
    std::ostringstream msg;
    msg << "Colon flatten: less than " << options.MinimumLength
        << " mm of the colon has its full circumference (" << std::fixed << std::setprecision(1)
        << kept.End - kept.Start << " mm between the ragged ends once a Trim Margin of "
        << std::defaultfloat << std::setprecision(6) << options.Margin
        << " mm is cut off each); the surface holds too "
        << "little colon. Give a longer colon segment, a smaller Trim Margin, or turn Trim Ends "
        << "off.";
    throw std::invalid_argument(msg.str());
  }
  return kept;
}

SheetSubset TrianglesWithin(const TriangleMesh& sheet, const SheetTrimRange& range)
{
  SheetSubset subset;
  std::vector<char> used(sheet.NumberOfPoints(), 0);
  const auto inside = [&](int v)
  { return sheet.Points(v, 0) >= range.Start && sheet.Points(v, 0) <= range.End; };
  std::vector<int> within;
  for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
  {
    const int a = sheet.Triangles(t, 0), b = sheet.Triangles(t, 1), c = sheet.Triangles(t, 2);
    if (inside(a) && inside(b) && inside(c))
    {
      within.push_back(static_cast<int>(t));
    }
  }
  // Of those, the piece connected through shared points with the most triangles: a ragged
  // end (a closed end opened deep in a collapse's narrowing) can leave a few triangles at a
  // corner of the range that reach the rest only through triangles outside it.
  std::vector<std::int64_t> offsets(1, 0), connectivity;
  for (const int t : within)
  {
    for (int k = 0; k < 3; ++k)
    {
      connectivity.push_back(sheet.Triangles(t, k));
    }
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
  }
  const std::vector<char> largest = LargestConnectedPiece(
    sheet.NumberOfPoints(), offsets, connectivity, std::vector<char>(within.size(), 1));
  for (std::size_t i = 0; i < within.size(); ++i)
  {
    if (largest[i])
    {
      const int t = within[i];
      subset.Triangles.push_back(t);
      used[sheet.Triangles(t, 0)] = used[sheet.Triangles(t, 1)] = used[sheet.Triangles(t, 2)] = 1;
    }
  }
  for (Eigen::Index v = 0; v < sheet.NumberOfPoints(); ++v)
  {
    if (used[v])
    {
      subset.Points.push_back(static_cast<int>(v));
    }
  }
  return subset;
}

namespace
{
template <typename T>
std::vector<T> Picked(const std::vector<T>& values, const std::vector<int>& indices)
{
  std::vector<T> picked;
  picked.reserve(indices.size());
  for (int i : indices)
  {
    picked.push_back(values[i]);
  }
  return picked;
}

PointMatrix PickedRows(const PointMatrix& rows, const std::vector<int>& indices)
{
  PointMatrix picked(static_cast<Eigen::Index>(indices.size()), 3);
  for (std::size_t i = 0; i < indices.size(); ++i)
  {
    picked.row(i) = rows.row(indices[i]);
  }
  return picked;
}
} // namespace

void KeepSubset(const SheetSubset& subset, FlattenResult& result)
{
  std::vector<int> newIndex(result.Sheet.NumberOfPoints(), -1);
  for (std::size_t i = 0; i < subset.Points.size(); ++i)
  {
    newIndex[subset.Points[i]] = static_cast<int>(i);
  }
  TriangleMatrix triangles(static_cast<Eigen::Index>(subset.Triangles.size()), 3);
  for (std::size_t i = 0; i < subset.Triangles.size(); ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      triangles(i, k) = newIndex[result.Sheet.Triangles(subset.Triangles[i], k)];
    }
  }
  result.Sheet.Triangles = std::move(triangles);
  result.Sheet.Points = PickedRows(result.Sheet.Points, subset.Points);
  result.OriginalCoordinates = PickedRows(result.OriginalCoordinates, subset.Points);
  result.Sources = Picked(result.Sources, subset.Points);
  result.ArcLength = Picked(result.ArcLength, subset.Points);
  result.Angle = Picked(result.Angle, subset.Points);
  result.Radius = Picked(result.Radius, subset.Points);
  result.AxialStretch = Picked(result.AxialStretch, subset.Points);
  result.CircumferentialStretch = Picked(result.CircumferentialStretch, subset.Points);
  result.FrameOffset = Picked(result.FrameOffset, subset.Points);
  result.TriangleFlags = Picked(result.TriangleFlags, subset.Triangles);
}

SheetTrimRange TrimSheetEnds(FlattenResult& result, const SheetTrimOptions& options)
{
  const SheetTrimRange range = FullCircumferenceRange(result.Sheet, options);
  const SheetSubset subset = TrianglesWithin(result.Sheet, range);
  if (subset.Triangles.empty())
  {
    std::ostringstream msg;
    msg << "Colon flatten: no triangle of the sheet lies wholly between x = " << range.Start
        << " and " << range.End << " mm, the range with the full circumference (the surface's "
        << "triangles are longer than it); refine the surface or turn Trim Ends off.";
    throw std::invalid_argument(msg.str());
  }
  KeepSubset(subset, result);
  return range;
}

} // namespace foldremoval
