// libFuzzer target: CollapseShortEdges (Colon Lumen Surface's needle removal). A bad length or
// mesh must throw std::invalid_argument; an accepted one must give a valid mesh with one point
// fewer per collapse, a point map into it, no more triangles, no new non-manifold edge, and, on
// a manifold input, the same Euler characteristic, closed surfaces staying closed and open
// ones open.
#include "EdgeCollapse.h"
#include "FuzzMesh.h"

#include <map>
#include <stdexcept>
#include <utility>

using namespace foldremoval;
using namespace foldremoval::fuzz;

namespace
{
struct Topology
{
  long Vertices = 0, Edges = 0, Faces = 0;
  int MaximumEdgeUse = 0;
  std::map<std::pair<int, int>, int> EdgeUse;
  std::vector<char> Referenced; ///< per point: in a triangle
};

Topology Count(const TriangleMesh& mesh)
{
  Topology t;
  std::vector<char>& referenced = t.Referenced;
  referenced.assign(mesh.NumberOfPoints(), 0);
  for (Eigen::Index f = 0; f < mesh.NumberOfTriangles(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const int a = mesh.Triangles(f, k), b = mesh.Triangles(f, (k + 1) % 3);
      referenced[a] = 1;
      const int use = ++t.EdgeUse[{ std::min(a, b), std::max(a, b) }];
      t.MaximumEdgeUse = std::max(t.MaximumEdgeUse, use);
    }
  }
  for (char r : referenced)
  {
    t.Vertices += r;
  }
  t.Edges = static_cast<long>(t.EdgeUse.size());
  t.Faces = static_cast<long>(mesh.NumberOfTriangles());
  return t;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  double minimumLength = 0.3;
  DecodeTweaks(in, [&](std::uint8_t, ByteReader& r) { minimumLength = r.Value(); });
  const MeshLimits limits{ 1500, 3000, 12 };
  TriangleMesh mesh = DecodeMesh(in, limits);
  Mutate(in, mesh, limits);

  EdgeCollapseResult result;
  try
  {
    result = CollapseShortEdges(mesh, minimumLength);
  }
  catch (const std::invalid_argument& error)
  {
    Report(mesh, std::string("rejected: ") + error.what());
    FOLDREMOVAL_FUZZ_CHECK(error.what()[0] != '\0', "a rejection says why");
    return 0;
  }
  const TriangleMesh& out = result.Mesh;
  Report(mesh,
    std::to_string(result.CollapsedEdges) + " edges collapsed, " +
      std::to_string(result.SkippedEdges) + " kept");
  const MeshCheck check = ValidateTriangleMesh(out);
  FOLDREMOVAL_FUZZ_CHECK(check.Ok, "the output is a valid mesh");
  const Topology before = Count(mesh), after = Count(out);
  FOLDREMOVAL_FUZZ_CHECK(out.NumberOfPoints() == before.Vertices - result.CollapsedEdges,
    "one point fewer per collapse (unreferenced points dropped)");
  FOLDREMOVAL_FUZZ_CHECK(
    after.Vertices == out.NumberOfPoints(), "every output point in a triangle");
  FOLDREMOVAL_FUZZ_CHECK(out.NumberOfTriangles() <= mesh.NumberOfTriangles(), "no triangle added");
  FOLDREMOVAL_FUZZ_CHECK(
    result.CollapsedEdges >= 0 && result.SkippedEdges >= 0, "counts at least 0");
  FOLDREMOVAL_FUZZ_CHECK(static_cast<Eigen::Index>(result.PointMap.size()) == mesh.NumberOfPoints(),
    "a map entry per input point");
  for (std::size_t p = 0; p < result.PointMap.size(); ++p)
  {
    const int q = result.PointMap[p];
    FOLDREMOVAL_FUZZ_CHECK(before.Referenced[p] ? q >= 0 && q < out.NumberOfPoints() : q == -1,
      "the map points into the output, -1 for an unreferenced point");
  }
  if (minimumLength == 0.0)
  {
    FOLDREMOVAL_FUZZ_CHECK(result.CollapsedEdges == 0, "no collapse at length 0");
  }
  FOLDREMOVAL_FUZZ_CHECK(
    after.MaximumEdgeUse <= std::max(2, before.MaximumEdgeUse), "no new non-manifold edge");
  if (before.MaximumEdgeUse <= 2)
  {
    FOLDREMOVAL_FUZZ_CHECK(
      after.Vertices - after.Edges + after.Faces == before.Vertices - before.Edges + before.Faces,
      "the Euler characteristic is kept");
    long boundaryBefore = 0, boundaryAfter = 0;
    for (const auto& e : before.EdgeUse)
    {
      boundaryBefore += e.second == 1;
    }
    for (const auto& e : after.EdgeUse)
    {
      boundaryAfter += e.second == 1;
    }
    FOLDREMOVAL_FUZZ_CHECK((boundaryBefore == 0) == (boundaryAfter == 0),
      "a closed surface stays closed, an open one open");
  }
  return 0;
}
