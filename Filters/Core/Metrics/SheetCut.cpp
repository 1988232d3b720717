#include "SheetCut.h"

#include "SurfaceCurvature.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>

namespace foldremoval
{

CutPairs FindCutPairs(const TriangleMesh& sheet, const PointMatrix& originalCoordinates)
{
  const Eigen::Index n = sheet.NumberOfPoints();
  if (originalCoordinates.rows() != n)
  {
    std::ostringstream msg;
    msg << "Sheet cut: the original coordinates have " << originalCoordinates.rows() << " rows for "
        << n << " points; pass one row per point of the sheet.";
    throw std::invalid_argument(msg.str());
  }
  const VertexAdjacency adjacency = BuildVertexAdjacency(sheet);
  const std::vector<char> onBoundary = BoundaryVertices(sheet, adjacency);
  std::map<std::array<double, 3>, std::vector<int>> copies;
  for (Eigen::Index p = 0; p < n; ++p)
  {
    if (onBoundary[p])
    {
      const auto row = originalCoordinates.row(p);
      copies[{ row[0], row[1], row[2] }].push_back(static_cast<int>(p));
    }
  }
  CutPairs pairs;
  for (const auto& entry : copies)
  {
    if (entry.second.size() == 2)
    {
      pairs.push_back({ entry.second[0], entry.second[1] });
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
} // FindCutPairs

std::string ValidateCutPairs(const CutPairs& pairs, Eigen::Index numberOfPoints)
{
  std::vector<char> used(static_cast<size_t>(std::max<Eigen::Index>(numberOfPoints, 0)), 0);
  for (const std::array<int, 2>& pair : pairs)
  {
    for (const int p : pair)
    {
      if (p < 0 || p >= numberOfPoints)
      {
        std::ostringstream msg;
        msg << "cut pair point " << p << " is not a point of the surface (0 to "
            << numberOfPoints - 1 << "); take the pairs from this surface.";
        return msg.str();
      }
    }
    if (pair[0] == pair[1])
    {
      return "a cut pair names point " + std::to_string(pair[0]) +
        " twice; a pair is the two copies of one cut vertex.";
    }
    for (const int p : pair)
    {
      if (used[p])
      {
        return "point " + std::to_string(p) +
          " is in two cut pairs; each cut vertex has exactly two copies.";
      }
      used[p] = 1;
    }
  }
  return std::string();
} // ValidateCutPairs

CutPairs OrientCutPairs(const TriangleMesh& sheet, const CutPairs& pairs)
{
  CutPairs oriented = pairs;
  if (pairs.empty())
  {
    return oriented;
  }
  const Eigen::Vector3d first =
    (sheet.Points.row(pairs[0][1]) - sheet.Points.row(pairs[0][0])).transpose();
  for (std::array<int, 2>& pair : oriented)
  {
    const Eigen::Vector3d offset =
      (sheet.Points.row(pair[1]) - sheet.Points.row(pair[0])).transpose();
    if (offset.dot(first) < 0.0)
    {
      std::swap(pair[0], pair[1]);
    }
  }
  return oriented;
} // OrientCutPairs

std::vector<char> CutSides(const TriangleMesh& sheet, const CutPairs& oriented)
{
  const VertexAdjacency adjacency = BuildVertexAdjacency(sheet);
  std::vector<char> side(static_cast<size_t>(sheet.NumberOfPoints()), 0);
  std::vector<int> queue;
  for (const int copy : { 0, 1 })
  {
    for (const std::array<int, 2>& pair : oriented)
    {
      side[pair[copy]] = static_cast<char>(copy + 1);
      queue.push_back(pair[copy]);
    }
  }
  for (size_t head = 0; head < queue.size(); ++head)
  {
    const int a = queue[head];
    for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
    {
      const int b = adjacency.Neighbours[k];
      if (side[b] == 0)
      {
        side[b] = side[a];
        queue.push_back(b);
      }
    }
  }
  return side;
} // CutSides

TriangleMesh RollAcrossCut(
  const TriangleMesh& sheet, const CutPairs& oriented, const std::vector<char>& sides)
{
  TriangleMesh rolled;
  rolled.Points = sheet.Points;
  if (oriented.empty())
  {
    rolled.Triangles = sheet.Triangles;
    return rolled;
  }
  // One translation, the mean offset of the pairs (second copy minus first): a translation that
  // varied from pair to pair would bend the whole moved side by the pairs' drift.
  Eigen::Vector3d period = Eigen::Vector3d::Zero();
  for (const std::array<int, 2>& pair : oriented)
  {
    period += (sheet.Points.row(pair[1]) - sheet.Points.row(pair[0])).transpose();
  }
  period /= static_cast<double>(oriented.size());
  for (Eigen::Index p = 0; p < sheet.NumberOfPoints(); ++p)
  {
    if (sides[p] == 1)
    {
      rolled.Points.row(p) += period.transpose();
    }
  }
  std::vector<int> replacement(static_cast<size_t>(sheet.NumberOfPoints()));
  for (size_t p = 0; p < replacement.size(); ++p)
  {
    replacement[p] = static_cast<int>(p);
  }
  for (const std::array<int, 2>& pair : oriented)
  {
    rolled.Points.row(pair[0]) = sheet.Points.row(pair[1]);
    replacement[pair[0]] = pair[1];
  }
  std::vector<Eigen::Index> kept;
  kept.reserve(static_cast<size_t>(sheet.NumberOfTriangles()));
  for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
  {
    const char side = sides[sheet.Triangles(t, 0)];
    if (sides[sheet.Triangles(t, 1)] == side && sides[sheet.Triangles(t, 2)] == side)
    {
      kept.push_back(t);
    }
  }
  rolled.Triangles.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t i = 0; i < kept.size(); ++i)
  {
    for (int c = 0; c < 3; ++c)
    {
      rolled.Triangles(static_cast<Eigen::Index>(i), c) = replacement[sheet.Triangles(kept[i], c)];
    }
  }
  return rolled;
} // RollAcrossCut

int CountPieces(const TriangleMesh& mesh, const std::vector<int>& points)
{
  const VertexAdjacency adjacency = BuildVertexAdjacency(mesh);
  std::vector<char> member(static_cast<size_t>(mesh.NumberOfPoints()), 0);
  for (const int p : points)
  {
    member[p] = 1;
  }
  int pieces = 0;
  std::vector<int> queue;
  for (const int start : points)
  {
    if (member[start] != 1 || adjacency.Offsets[start] == adjacency.Offsets[start + 1])
    {
      continue;
    }
    ++pieces;
    member[start] = 2;
    queue.assign(1, start);
    for (size_t head = 0; head < queue.size(); ++head)
    {
      const int a = queue[head];
      for (int k = adjacency.Offsets[a]; k < adjacency.Offsets[a + 1]; ++k)
      {
        const int b = adjacency.Neighbours[k];
        if (member[b] == 1)
        {
          member[b] = 2;
          queue.push_back(b);
        }
      }
    }
  }
  return pieces;
} // CountPieces

} // namespace foldremoval
