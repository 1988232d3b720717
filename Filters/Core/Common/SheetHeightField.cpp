#include "SheetHeightField.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

namespace foldremoval
{
namespace sheet
{

//------------------------------------------------------------------------------
std::string ValidateHeightFieldWindows(
  const Eigen::Vector3d& axis, double maximumFoldWidth, double maximumPolypDiameter)
{
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!axis.allFinite() || !(axis.norm() > 1e-12))
  {
    msg << "the stretch axis has zero length or is not finite: set a nonzero direction along "
           "the sheet, e.g. (1, 0, 0)";
  }
  else if (!positive(maximumFoldWidth))
  {
    msg << "the maximum fold width must be a positive number of mm (got " << maximumFoldWidth
        << "); 25 mm is the default, wider than haustral folds";
  }
  else if (!positive(maximumPolypDiameter))
  {
    msg << "the maximum polyp diameter must be a positive number of mm (got "
        << maximumPolypDiameter << "); 12 mm is the default";
  }
  return msg.str();
}
namespace
{
constexpr double Empty = std::numeric_limits<double>::quiet_NaN();
constexpr long long MaximumGridCells = 50000000;

/// Erosion (min) or dilation (max) along one grid direction over +-radius nodes, ignoring
/// empty nodes.
HeightGrid Morphology1D(const HeightGrid& in, bool alongS, int radius, bool erode)
{
  HeightGrid out = in;
  const int n = alongS ? in.Ns : in.Nv, lines = alongS ? in.Nv : in.Ns;
  for (int line = 0; line < lines; ++line)
  {
    for (int k = 0; k < n; ++k)
    {
      const double here = alongS ? in.At(k, line) : in.At(line, k);
      if (std::isnan(here))
      {
        continue;
      }
      double best = here;
      for (int m = std::max(0, k - radius); m <= std::min(n - 1, k + radius); ++m)
      {
        const double x = alongS ? in.At(m, line) : in.At(line, m);
        if (!std::isnan(x))
        {
          best = erode ? std::min(best, x) : std::max(best, x);
        }
      }
      (alongS ? out.At(k, line) : out.At(line, k)) = best;
    }
  }
  return out;
}

/// How far each node stands above the lower of the two lowest values within radius nodes on
/// either side along one grid direction (0 where a side leaves the sheet): the height of a
/// dome narrower than the window there, 0 on a ridge that runs along that direction.
HeightGrid DomeHeight(const HeightGrid& in, bool alongS, int radius)
{
  HeightGrid out = in;
  const int n = alongS ? in.Ns : in.Nv, lines = alongS ? in.Nv : in.Ns;
  auto value = [&](int line, int k) { return alongS ? in.At(k, line) : in.At(line, k); };
  for (int line = 0; line < lines; ++line)
  {
    for (int k = 0; k < n; ++k)
    {
      const double here = value(line, k);
      if (std::isnan(here))
      {
        continue;
      }
      double lowest[2] = { here, here };
      bool inside = k - radius >= 0 && k + radius < n;
      for (int side = 0; side < 2 && inside; ++side)
      {
        for (int d = 1; d <= radius; ++d)
        {
          const double x = value(line, side == 0 ? k - d : k + d);
          inside = inside && !std::isnan(x);
          lowest[side] = std::min(lowest[side], std::isnan(x) ? here : x);
        }
      }
      (alongS ? out.At(k, line) : out.At(line, k)) =
        inside ? here - std::max(lowest[0], lowest[1]) : 0.0;
    }
  }
  return out;
}
} // namespace

int Nodes(double mm, double spacing)
{
  return std::max(1, static_cast<int>(std::lround(0.5 * mm / spacing)));
}

std::string MakeFrame(const TriangleMesh& mesh, const Eigen::Vector3d& axis, SheetFrame& frame)
{
  frame.A = axis.normalized();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const Eigen::Vector3d p0 = mesh.Points.row(mesh.Triangles(t, 0));
    const Eigen::Vector3d cross =
      (Eigen::Vector3d(mesh.Points.row(mesh.Triangles(t, 1))) - p0)
        .cross(Eigen::Vector3d(mesh.Points.row(mesh.Triangles(t, 2))) - p0);
    normal += cross;
    area += cross.norm();
  }
  normal -= normal.dot(frame.A) * frame.A;
  if (!(normal.norm() > 0.2 * area))
  {
    return "the sheet has no common side across the stretch axis (its triangles' normals cancel "
           "out: a closed tube, or a sheet folded over): flatten the colon first (Colon Flatten), "
           "or use the paper's End Pull mechanism";
  }
  frame.N = normal.normalized();
  frame.C = frame.N.cross(frame.A);
  return std::string();
}

std::string MakeGrid(const PointMatrix& sac, double spacing, HeightGrid& grid)
{
  const Eigen::RowVector3d lo = sac.colwise().minCoeff(), hi = sac.colwise().maxCoeff();
  grid.Spacing = spacing;
  grid.S0 = lo[0];
  grid.V0 = lo[1];
  grid.Ns = static_cast<int>(std::ceil((hi[0] - lo[0]) / spacing)) + 1;
  grid.Nv = static_cast<int>(std::ceil((hi[1] - lo[1]) / spacing)) + 1;
  if (static_cast<long long>(grid.Ns) * grid.Nv > MaximumGridCells)
  {
    std::ostringstream msg;
    msg << "the fold detection grid would have " << static_cast<long long>(grid.Ns) * grid.Nv
        << " cells (sheet " << hi[0] - lo[0] << " x " << hi[1] - lo[1] << " mm at " << spacing
        << " mm): is the stretch axis along the sheet? Otherwise use a coarser Fold Grid Spacing";
    return msg.str();
  }
  grid.Values.assign(static_cast<std::size_t>(grid.Ns) * grid.Nv, Empty);
  return std::string();
}

void RasterizeHeights(const TriangleMesh& mesh, const PointMatrix& sac, HeightGrid& grid)
{
  const double h = grid.Spacing;
  for (Eigen::Index p = 0; p < sac.rows(); ++p)
  {
    const int i =
      std::clamp(static_cast<int>(std::lround((sac(p, 0) - grid.S0) / h)), 0, grid.Ns - 1);
    const int j =
      std::clamp(static_cast<int>(std::lround((sac(p, 1) - grid.V0) / h)), 0, grid.Nv - 1);
    double& cell = grid.At(i, j);
    cell = std::isnan(cell) ? sac(p, 2) : std::max(cell, sac(p, 2));
  }
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    const Eigen::Vector3d p[3] = { sac.row(mesh.Triangles(t, 0)), sac.row(mesh.Triangles(t, 1)),
      sac.row(mesh.Triangles(t, 2)) };
    const double det =
      (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
    if (std::abs(det) < 1e-14)
    {
      continue;
    }
    const int i0 =
      static_cast<int>(std::ceil((std::min({ p[0][0], p[1][0], p[2][0] }) - grid.S0) / h));
    const int i1 =
      static_cast<int>(std::floor((std::max({ p[0][0], p[1][0], p[2][0] }) - grid.S0) / h));
    const int j0 =
      static_cast<int>(std::ceil((std::min({ p[0][1], p[1][1], p[2][1] }) - grid.V0) / h));
    const int j1 =
      static_cast<int>(std::floor((std::max({ p[0][1], p[1][1], p[2][1] }) - grid.V0) / h));
    for (int j = std::max(0, j0); j <= std::min(grid.Nv - 1, j1); ++j)
    {
      for (int i = std::max(0, i0); i <= std::min(grid.Ns - 1, i1); ++i)
      {
        const double s = grid.S0 + i * h - p[0][0], v = grid.V0 + j * h - p[0][1];
        const double b1 = (s * (p[2][1] - p[0][1]) - v * (p[2][0] - p[0][0])) / det;
        const double b2 = (v * (p[1][0] - p[0][0]) - s * (p[1][1] - p[0][1])) / det;
        if (b1 < -1e-9 || b2 < -1e-9 || b1 + b2 > 1.0 + 1e-9)
        {
          continue;
        }
        const double z = (1.0 - b1 - b2) * p[0][2] + b1 * p[1][2] + b2 * p[2][2];
        double& cell = grid.At(i, j);
        cell = std::isnan(cell) ? z : std::max(cell, z);
      }
    }
  }
}

HeightGrid Opening1D(const HeightGrid& in, bool alongS, int radius)
{
  return Morphology1D(Morphology1D(in, alongS, radius, true), alongS, radius, false);
}

HeightGrid BoxSmooth(const HeightGrid& in, int radius)
{
  HeightGrid out = in;
  for (int j = 0; j < in.Nv; ++j)
  {
    for (int i = 0; i < in.Ns; ++i)
    {
      if (std::isnan(in.At(i, j)))
      {
        continue;
      }
      double sum = 0.0;
      int count = 0;
      for (int jj = std::max(0, j - radius); jj <= std::min(in.Nv - 1, j + radius); ++jj)
      {
        for (int ii = std::max(0, i - radius); ii <= std::min(in.Ns - 1, i + radius); ++ii)
        {
          if (!std::isnan(in.At(ii, jj)))
          {
            sum += in.At(ii, jj);
            ++count;
          }
        }
      }
      out.At(i, j) = sum / count;
    }
  }
  return out;
}

std::size_t NearestNode(const HeightGrid& g, double s, double v)
{
  const int i = std::clamp(static_cast<int>(std::lround((s - g.S0) / g.Spacing)), 0, g.Ns - 1);
  const int j = std::clamp(static_cast<int>(std::lround((v - g.V0) / g.Spacing)), 0, g.Nv - 1);
  return static_cast<std::size_t>(j) * g.Ns + i;
}

double Sample(const HeightGrid& g, double s, double v)
{
  const double x = (s - g.S0) / g.Spacing, y = (v - g.V0) / g.Spacing;
  const int i = std::clamp(static_cast<int>(std::floor(x)), 0, g.Ns - 1);
  const int j = std::clamp(static_cast<int>(std::floor(y)), 0, g.Nv - 1);
  const double fx = std::clamp(x - i, 0.0, 1.0), fy = std::clamp(y - j, 0.0, 1.0);
  double sum = 0.0, weight = 0.0;
  for (int dj = 0; dj < 2; ++dj)
  {
    for (int di = 0; di < 2; ++di)
    {
      const int ii = std::min(i + di, g.Ns - 1), jj = std::min(j + dj, g.Nv - 1);
      const double w = (di ? fx : 1.0 - fx) * (dj ? fy : 1.0 - fy) + 1e-12;
      if (!std::isnan(g.At(ii, jj)))
      {
        sum += w * g.At(ii, jj);
        weight += w;
      }
    }
  }
  return weight > 0.0 ? sum / weight : Empty;
}

std::vector<int> LabelComponents(const HeightGrid& grid, const std::vector<char>& marked,
  const std::function<bool(const std::vector<std::size_t>&)>& keep, int& count)
{
  std::vector<int> label(marked.size(), 0);
  std::vector<char> seen(marked.size(), 0);
  count = 0;
  for (std::size_t start = 0; start < marked.size(); ++start)
  {
    if (seen[start] || !marked[start])
    {
      continue;
    }
    std::vector<std::size_t> members = { start };
    seen[start] = 1;
    for (std::size_t k = 0; k < members.size(); ++k)
    {
      const int i = static_cast<int>(members[k] % grid.Ns),
                j = static_cast<int>(members[k] / grid.Ns);
      const int di[4] = { 1, -1, 0, 0 }, dj[4] = { 0, 0, 1, -1 };
      for (int d = 0; d < 4; ++d)
      {
        const int ii = i + di[d], jj = j + dj[d];
        const std::size_t m = static_cast<std::size_t>(jj) * grid.Ns + ii;
        if (ii >= 0 && jj >= 0 && ii < grid.Ns && jj < grid.Nv && !seen[m] && marked[m])
        {
          seen[m] = 1;
          members.push_back(m);
        }
      }
    }
    if (keep(members))
    {
      ++count;
      for (std::size_t m : members)
      {
        label[m] = count;
      }
    }
  }
  return label;
}

void NearestCap(const HeightGrid& grid, std::vector<int>& label, std::vector<double>& distance,
  double maximumDistance)
{
  distance.assign(label.size(), std::numeric_limits<double>::infinity());
  std::deque<std::size_t> queue;
  for (std::size_t k = 0; k < label.size(); ++k)
  {
    if (label[k] > 0)
    {
      distance[k] = 0.0;
      queue.push_back(k);
    }
  }
  while (!queue.empty())
  {
    const std::size_t k = queue.front();
    queue.pop_front();
    const int i = static_cast<int>(k % grid.Ns), j = static_cast<int>(k / grid.Ns);
    for (int dj = -1; dj <= 1; ++dj)
    {
      for (int di = -1; di <= 1; ++di)
      {
        const int ii = i + di, jj = j + dj;
        if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= grid.Ns || jj >= grid.Nv)
        {
          continue;
        }
        const std::size_t m = static_cast<std::size_t>(jj) * grid.Ns + ii;
        const double d = distance[k] + grid.Spacing * ((di && dj) ? std::sqrt(2.0) : 1.0);
        if (d < distance[m] && d <= maximumDistance)
        {
          distance[m] = d;
          label[m] = label[k];
          queue.push_back(m);
        }
      }
    }
  }
}

std::pair<Eigen::Vector3d, double> FitSphere(const std::vector<Eigen::Vector3d>& points)
{
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (const Eigen::Vector3d& p : points)
  {
    const Eigen::Vector4d row(2.0 * p[0], 2.0 * p[1], 2.0 * p[2], 1.0);
    normal += row * row.transpose();
    rhs += row * p.squaredNorm();
  }
  const Eigen::Vector4d x = normal.ldlt().solve(rhs);
  const Eigen::Vector3d centre = x.head<3>();
  const double r2 = x[3] + centre.squaredNorm();
  return { centre, points.size() >= 10 && std::isfinite(r2) && r2 > 0.0 ? std::sqrt(r2) : 0.0 };
}

std::vector<std::pair<Eigen::Vector3d, double>> MergedCapSpheres(
  std::vector<std::vector<Eigen::Vector3d>> caps, double maximumDiameter)
{
  auto plausible = [&](const std::pair<Eigen::Vector3d, double>& s)
  { return s.second > 0.5 && s.second <= 0.75 * maximumDiameter; };
  std::vector<std::pair<Eigen::Vector3d, double>> spheres;
  for (const std::vector<Eigen::Vector3d>& cap : caps)
  {
    spheres.push_back(
      cap.size() >= 10 ? FitSphere(cap) : std::make_pair(Eigen::Vector3d::Zero().eval(), 0.0));
  }
  bool merged = true;
  while (merged)
  {
    merged = false;
    for (std::size_t a = 0; a < caps.size() && !merged; ++a)
    {
      for (std::size_t b = a + 1; b < caps.size() && !merged; ++b)
      {
        if (!plausible(spheres[a]) || !plausible(spheres[b]) ||
          (spheres[a].first - spheres[b].first).norm() > spheres[a].second + spheres[b].second)
        {
          continue;
        }
        std::vector<Eigen::Vector3d> both = caps[a];
        both.insert(both.end(), caps[b].begin(), caps[b].end());
        const std::pair<Eigen::Vector3d, double> joined = FitSphere(both);
        if (plausible(joined))
        {
          caps[a].swap(both);
          spheres[a] = joined;
          caps.erase(caps.begin() + b);
          spheres.erase(spheres.begin() + b);
          merged = true;
        }
      }
    }
  }
  std::vector<std::pair<Eigen::Vector3d, double>> kept;
  for (const auto& sphere : spheres)
  {
    if (plausible(sphere))
    {
      kept.push_back(sphere);
    }
  }
  return kept;
}

void MarkSpheres(const TriangleMesh& mesh, const PointMatrix& sac, const HeightGrid& grid,
  const std::vector<std::pair<Eigen::Vector3d, double>>& spheres, std::vector<char>& marked)
{
  for (const std::pair<Eigen::Vector3d, double>& sphere : spheres)
  {
    const double reach = sphere.second + 0.5 * grid.Spacing;
    for (Eigen::Index p = 0; p < mesh.NumberOfPoints(); ++p)
    {
      if ((mesh.Points.row(p).transpose() - sphere.first).squaredNorm() > reach * reach)
      {
        continue;
      }
      const int ci = static_cast<int>(std::lround((sac(p, 0) - grid.S0) / grid.Spacing));
      const int cj = static_cast<int>(std::lround((sac(p, 1) - grid.V0) / grid.Spacing));
      for (int j = std::max(0, cj - 1); j <= std::min(grid.Nv - 1, cj + 1); ++j)
      {
        for (int i = std::max(0, ci - 1); i <= std::min(grid.Ns - 1, ci + 1); ++i)
        {
          marked[static_cast<std::size_t>(j) * grid.Ns + i] = 1;
        }
      }
    }
  }
}

void MarkDomes(const HeightGrid& above, double maximumPolypDiameter, double minimumPolypHeight,
  std::vector<char>& marked)
{
  const int radius =
    std::max(1, static_cast<int>(std::lround(0.5 * maximumPolypDiameter / above.Spacing)));
  const HeightGrid alongS = DomeHeight(above, true, radius),
                   acrossS = DomeHeight(above, false, radius);
  std::vector<char> raised(above.Values.size(), 0);
  std::vector<double> dome(above.Values.size(), 0.0);
  for (std::size_t k = 0; k < raised.size(); ++k)
  {
    dome[k] = std::min(alongS.Values[k], acrossS.Values[k]);
    raised[k] = dome[k] >= 0.25 * minimumPolypHeight ? 1 : 0;
  }
  int count = 0;
  LabelComponents(
    above, raised,
    [&](const std::vector<std::size_t>& nodes)
    {
      std::size_t peak = nodes.front();
      for (std::size_t m : nodes)
      {
        peak = dome[m] > dome[peak] ? m : peak;
      }
      if (dome[peak] < minimumPolypHeight)
      {
        return false;
      }
      const int pi = static_cast<int>(peak % above.Ns), pj = static_cast<int>(peak / above.Ns);
      for (std::size_t m : nodes)
      {
        const int di = static_cast<int>(m % above.Ns) - pi,
                  dj = static_cast<int>(m / above.Ns) - pj;
        if (di * di + dj * dj <= radius * radius)
        {
          marked[m] = 1;
        }
      }
      return false;
    },
    count);
}

bool OnSheetCut(const HeightGrid& g, int i, int j)
{
  return j == 0 || j == g.Nv - 1 || std::isnan(g.At(i, j - 1)) || std::isnan(g.At(i, j + 1));
}

bool OnSheetEdge(const HeightGrid& g, int i, int j)
{
  return i == 0 || i == g.Ns - 1 || OnSheetCut(g, i, j) || std::isnan(g.At(i - 1, j)) ||
    std::isnan(g.At(i + 1, j));
}

std::vector<char> SheetRows(const HeightGrid& g)
{
  std::vector<char> rows(g.Nv, 0);
  for (int j = 0; j < g.Nv; ++j)
  {
    for (int i = 0; i < g.Ns && !rows[j]; ++i)
    {
      rows[j] = std::isnan(g.At(i, j)) ? 0 : 1;
    }
  }
  return rows;
}

bool ClosedAroundTheCut(const HeightGrid& h, int& firstRow, int& lastRow, double share)
{
  const std::vector<char> rows = SheetRows(h);
  firstRow = static_cast<int>(std::find(rows.begin(), rows.end(), 1) - rows.begin());
  lastRow = static_cast<int>(rows.rend() - std::find(rows.rbegin(), rows.rend(), 1)) - 1;
  if (lastRow - firstRow < 4)
  {
    return false;
  }
  int common = 0, close = 0;
  for (int i = 0; i < h.Ns; ++i)
  {
    const double a = h.At(i, firstRow), b = h.At(i, lastRow);
    if (!std::isnan(a) && !std::isnan(b))
    {
      ++common;
      close += std::abs(a - b) <= 0.25 ? 1 : 0;
    }
  }
  return common > 0 && close >= share * common;
}

std::vector<char> RaisedNodes(const HeightGrid& above, double minimumPolypHeight)
{
  std::vector<char> raised(above.Values.size(), 0);
  for (std::size_t k = 0; k < raised.size(); ++k)
  {
    raised[k] = above.Values[k] > 0.25 * minimumPolypHeight ? 1 : 0;
  }
  return raised;
}

NodeComponentExtent MeasureNodeComponent(
  const HeightGrid& grid, const std::vector<std::size_t>& nodes)
{
  int i0 = grid.Ns, i1 = -1, j0 = grid.Nv, j1 = -1;
  NodeComponentExtent e;
  for (std::size_t m : nodes)
  {
    const int i = static_cast<int>(m % grid.Ns), j = static_cast<int>(m / grid.Ns);
    e.AtEdge = e.AtEdge || OnSheetEdge(grid, i, j);
    i0 = std::min(i0, i);
    i1 = std::max(i1, i);
    j0 = std::min(j0, j);
    j1 = std::max(j1, j);
    e.Highest = std::max(e.Highest, grid.Values[m]);
  }
  e.Along = (i1 - i0) * grid.Spacing;
  e.Across = (j1 - j0) * grid.Spacing;
  return e;
}

void MarkCompactBumps(const HeightGrid& above, double maximumPolypDiameter,
  double minimumPolypHeight, std::vector<char>& marked)
{
  int count = 0;
  LabelComponents(
    above, RaisedNodes(above, minimumPolypHeight),
    [&](const std::vector<std::size_t>& nodes)
    {
      const NodeComponentExtent e = MeasureNodeComponent(above, nodes);
      const bool compact = e.Along <= maximumPolypDiameter && e.Across <= maximumPolypDiameter;
      if (compact && !e.AtEdge && e.Highest >= minimumPolypHeight)
      {
        for (std::size_t m : nodes)
        {
          marked[m] = 1;
        }
      }
      return false;
    },
    count);
}

HeightGrid FillAcrossAxis(const HeightGrid& in, const std::vector<char>& marked)
{
  HeightGrid out = in;
  for (int i = 0; i < in.Ns; ++i)
  {
    int j = 0;
    while (j < in.Nv)
    {
      const std::size_t k = static_cast<std::size_t>(j) * in.Ns + i;
      if (!marked[k] || std::isnan(in.Values[k]))
      {
        ++j;
        continue;
      }
      int j1 = j;
      while (j1 + 1 < in.Nv && marked[static_cast<std::size_t>(j1 + 1) * in.Ns + i] &&
        !std::isnan(in.At(i, j1 + 1)))
      {
        ++j1;
      }
      const bool hasLow = j > 0 && !std::isnan(in.At(i, j - 1));
      const bool hasHigh = j1 + 1 < in.Nv && !std::isnan(in.At(i, j1 + 1));
      const double low = hasLow ? in.At(i, j - 1) : (hasHigh ? in.At(i, j1 + 1) : 0.0);
      const double high = hasHigh ? in.At(i, j1 + 1) : low;
      for (int m = j; m <= j1; ++m)
      {
        const double t = static_cast<double>(m - j + 1) / (j1 - j + 2);
        out.At(i, m) = (1.0 - t) * low + t * high;
      }
      j = j1 + 1;
    }
  }
  return out;
}

void DropLowRegions(
  const HeightGrid& cap, double minimumHeight, std::vector<int>& region, int& count)
{
  std::vector<double> highest(count + 1, 0.0);
  for (std::size_t k = 0; k < region.size(); ++k)
  {
    if (region[k] > 0 && !std::isnan(cap.Values[k]))
    {
      highest[region[k]] = std::max(highest[region[k]], cap.Values[k]);
    }
  }
  std::vector<int> renumbered(count + 1, 0);
  int kept = 0;
  for (int r = 1; r <= count; ++r)
  {
    renumbered[r] = highest[r] >= minimumHeight ? ++kept : 0;
  }
  for (int& r : region)
  {
    r = renumbered[r];
  }
  count = kept;
}

std::string MakeSheetGrids(const TriangleMesh& mesh, const Eigen::Vector3d& axis,
  double maximumFoldWidth, double gridSpacing, SheetGrids& g)
{
  std::string problem = MakeFrame(mesh, axis, g.Frame);
  if (!problem.empty())
  {
    return problem;
  }
  g.Sac.resize(mesh.NumberOfPoints(), 3);
  g.Sac.col(0) = mesh.Points * g.Frame.A;
  g.Sac.col(1) = mesh.Points * g.Frame.C;
  g.Sac.col(2) = mesh.Points * g.Frame.N;
  const double spacing =
    gridSpacing > 0.0 ? gridSpacing : std::max(0.2, 0.5 * MeanEdgeLength(mesh));
  problem = MakeGrid(g.Sac, spacing, g.Height);
  if (!problem.empty())
  {
    return problem;
  }
  RasterizeHeights(mesh, g.Sac, g.Height);
  g.Base =
    BoxSmooth(Opening1D(g.Height, true, Nodes(maximumFoldWidth, spacing)), Nodes(2.0, spacing));
  g.Above = g.Height;
  for (std::size_t k = 0; k < g.Above.Values.size(); ++k)
  {
    g.Above.Values[k] = g.Height.Values[k] - g.Base.Values[k];
  }
  return std::string();
}

} // namespace sheet
} // namespace foldremoval
