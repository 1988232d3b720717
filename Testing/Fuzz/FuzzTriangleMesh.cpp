// libFuzzer target: ValidateTriangleMesh, the check every Core algorithm runs first, against an
// independent statement of what it promises (finite points of at most MaximumCoordinateMagnitude,
// indices in range, no repeated corner; with minArea, no smaller triangle; with
// requireManifold, no edge in 3+ triangles).
#include "FuzzMesh.h"
#include "TriangleMesh.h"

#include <map>
#include <utility>

using namespace foldremoval;
using namespace foldremoval::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  ByteReader in(data, size);
  double minArea = 0.0;
  bool manifold = false;
  DecodeTweaks(in,
    [&](std::uint8_t which, ByteReader& r)
    {
      if (which % 2 == 0)
      {
        minArea = r.Value();
      }
      else
      {
        manifold = !manifold;
      }
    });
  const MeshLimits limits{ 4096, 8192, 16 };
  TriangleMesh mesh = DecodeMesh(in, limits);
  Mutate(in, mesh, limits);

  const MeshCheck check = ValidateTriangleMesh(mesh, minArea, manifold);
  Report(mesh, check.Ok ? "accepted" : "rejected: " + check.Problem);
  FOLDREMOVAL_FUZZ_CHECK(check.Ok == check.Problem.empty(), "a problem text exactly when not ok");

  const Eigen::Index n = mesh.NumberOfPoints(), nt = mesh.NumberOfTriangles();
  bool expected = n > 0 && nt > 0 && mesh.Points.allFinite() &&
    mesh.Points.cwiseAbs().maxCoeff() <= MaximumCoordinateMagnitude;
  std::map<std::pair<int, int>, int> edgeUse;
  for (Eigen::Index t = 0; expected && t < nt; ++t)
  {
    const int a = mesh.Triangles(t, 0), b = mesh.Triangles(t, 1), c = mesh.Triangles(t, 2);
    expected = a >= 0 && b >= 0 && c >= 0 && a < n && b < n && c < n && a != b && b != c && a != c;
    if (expected && minArea > 0.0)
    {
      expected = TriangleArea(mesh, t) >= minArea;
    }
    if (expected && manifold)
    {
      const int v[3] = { a, b, c };
      for (int e = 0; e < 3 && expected; ++e)
      {
        expected = ++edgeUse[std::minmax(v[e], v[(e + 1) % 3])] <= 2;
      }
    }
  }
  FOLDREMOVAL_FUZZ_CHECK(check.Ok == expected, "the validation agrees with its documented rules");
  return 0;
}
