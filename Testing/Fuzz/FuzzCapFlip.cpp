// libFuzzer target: FlipCapEdges (Colon Lumen Surface's sliver-cap removal). A bad angle or
// mesh must throw std::invalid_argument; an accepted one must give a valid mesh with the same
// points, as many triangles, the same number of edges with each number of triangles (a flip
// replaces an edge of two triangles by another), the same boundary edges, consistent counts,
// and no change at all at angle 0.
#include "CapFlip.h"
#include "FuzzMesh.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

using namespace foldremoval;
using namespace foldremoval::fuzz;

namespace
{
std::map<std::pair<int, int>, int> EdgeUse(const TriangleMesh& mesh)
{
  std::map<std::pair<int, int>, int> use;
  for (Eigen::Index f = 0; f < mesh.NumberOfTriangles(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int a = mesh.Triangles(f, k), b = mesh.Triangles(f, (k + 1) % 3);
      ++use[{ std::min(a, b), std::max(a, b) }];
    }
  }
  return use;
}

/// Per number of triangles, how many edges have it; and the edges of one triangle.
void Summarize(
  const TriangleMesh& mesh, std::map<int, long>& histogram, std::set<std::pair<int, int>>& boundary)
{
  for (const auto& e : EdgeUse(mesh))
  {
    ++histogram[e.second];
    if (e.second == 1)
    {
      boundary.insert(e.first);
    }
  }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  double maximumAngle = 150.0;
  DecodeTweaks(in, [&](std::uint8_t, ByteReader& r) { maximumAngle = r.Value(); });
  const MeshLimits limits{ 1500, 3000, 12 };
  TriangleMesh mesh = DecodeMesh(in, limits);
  Mutate(in, mesh, limits);

  CapFlipResult result;
  try
  {
    result = FlipCapEdges(mesh, maximumAngle);
  }
  catch (const std::invalid_argument& error)
  {
    Report(mesh, std::string("rejected: ") + error.what());
    FOLDREMOVAL_FUZZ_CHECK(error.what()[0] != '\0', "a rejection says why");
    return 0;
  }
  const TriangleMesh& out = result.Mesh;
  Report(mesh,
    std::to_string(result.CapsFound) + " caps, " + std::to_string(result.FlippedEdges) +
      " flips, " + std::to_string(result.CapsLeft) + " left");
  const MeshCheck check = ValidateTriangleMesh(out);
  FOLDREMOVAL_FUZZ_CHECK(check.Ok, "the output is a valid mesh");
  FOLDREMOVAL_FUZZ_CHECK(
    out.Points.rows() == mesh.Points.rows() && (out.Points.array() == mesh.Points.array()).all(),
    "no point moves");
  FOLDREMOVAL_FUZZ_CHECK(
    out.NumberOfTriangles() == mesh.NumberOfTriangles(), "as many triangles as before");
  std::map<int, long> histogramBefore, histogramAfter;
  std::set<std::pair<int, int>> boundaryBefore, boundaryAfter;
  Summarize(mesh, histogramBefore, boundaryBefore);
  Summarize(out, histogramAfter, boundaryAfter);
  FOLDREMOVAL_FUZZ_CHECK(histogramBefore == histogramAfter,
    "as many edges with each number of triangles (manifold kept, Euler characteristic kept)");
  FOLDREMOVAL_FUZZ_CHECK(boundaryBefore == boundaryAfter, "the same boundary edges");
  FOLDREMOVAL_FUZZ_CHECK(result.CapsFound >= 0 && result.FlippedEdges >= 0 &&
      result.CapsLeft >= 0 && result.CapsLeft <= out.NumberOfTriangles(),
    "counts in range");
  int above = 0;
  double largest = 0.0;
  for (Eigen::Index t = 0; t < out.NumberOfTriangles(); ++t)
  {
    const double angle = LargestTriangleAngle(out, t);
    largest = std::max(largest, angle);
    above += maximumAngle > 0.0 && angle > maximumAngle;
  }
  FOLDREMOVAL_FUZZ_CHECK(above == result.CapsLeft, "CapsLeft counts the triangles above the bound");
  FOLDREMOVAL_FUZZ_CHECK(largest == result.LargestAngleAfter, "LargestAngleAfter is the output's");
  if (maximumAngle == 0.0)
  {
    FOLDREMOVAL_FUZZ_CHECK(result.FlippedEdges == 0 && result.CapsFound == 0 &&
        (out.Triangles.array() == mesh.Triangles.array()).all(),
      "no flip at angle 0");
  }
  return 0;
}
