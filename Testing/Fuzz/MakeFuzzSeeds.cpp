// Writes the fuzz targets' seed inputs (FuzzMesh.h's byte layout) into <folder>/<Target>/:
// small Fold Phantoms (a fold and a polyp, a partial fold, a flat sheet), the same phantom
// wrapped into a tube around the z axis (for Colon Flatten), and the grid and tube mesh kinds.
// The seeds are valid input; libFuzzer's mutations and the decoder's mutation list make the
// bad ones. A few kB each; generated at build time, never committed.
#include "FoldPhantom.h"
#include "FuzzMesh.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

using namespace foldremoval;
using namespace foldremoval::fuzz;

namespace
{
FoldPhantom SmallPhantom(bool partialFold, bool polyp, double width)
{
  FoldPhantomSpec spec;
  spec.LengthX = 20.0;
  spec.WidthY = width;
  spec.Spacing = 1.0;
  FoldSpec fold{ 8.0, 6.0, 1.2 };
  if (partialFold)
  {
    fold.Extent = 0.6;
  }
  spec.Folds.push_back(fold);
  if (polyp)
  {
    spec.Polyps.push_back({ 4.0, 0.5 * width, 2.0 });
  }
  return GenerateFoldPhantom(spec);
}

/// The sheet rolled up around the z axis: x -> z, y -> angle, height -> towards the axis, the
/// seam's two columns of points merged. Returns an open tube whose two ends wind around z.
TriangleMesh RollIntoTube(const FoldPhantom& phantom, double width)
{
  const TriangleMesh& sheet = phantom.Mesh;
  const double radius = width / (2.0 * 3.14159265358979);
  TriangleMesh tube;
  std::vector<int> map(sheet.NumberOfPoints(), -1);
  std::map<long long, int> seam; // x in 1e-6 mm -> new index of the y = 0 point
  std::vector<Eigen::RowVector3d> points;
  for (int pass = 0; pass < 2; ++pass)
  {
    for (Eigen::Index i = 0; i < sheet.NumberOfPoints(); ++i)
    {
      const double x = sheet.Points(i, 0), y = sheet.Points(i, 1), z = sheet.Points(i, 2);
      const bool far = std::abs(y - width) < 1e-9;
      if ((pass == 0) == far)
      {
        continue; // the y = W column last, so it can be merged into y = 0
      }
      const long long key = std::llround(x * 1e6);
      if (far && seam.count(key))
      {
        map[i] = seam[key];
        continue;
      }
      const double angle = 2.0 * 3.14159265358979 * y / width, r = radius - z;
      map[i] = static_cast<int>(points.size());
      points.emplace_back(r * std::cos(angle), r * std::sin(angle), x);
      if (std::abs(y) < 1e-9)
      {
        seam[key] = map[i];
      }
    }
  }
  tube.Points.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    tube.Points.row(static_cast<Eigen::Index>(i)) = points[i];
  }
  tube.Triangles.resize(sheet.NumberOfTriangles(), 3);
  for (Eigen::Index t = 0; t < sheet.NumberOfTriangles(); ++t)
  {
    for (int c = 0; c < 3; ++c)
    {
      tube.Triangles(t, c) = map[sheet.Triangles(t, c)];
    }
  }
  return tube;
}

struct SeedWriter
{
  std::filesystem::path Folder;
  int Count = 0;
  void Write(const std::string& target, const std::string& name, const ByteWriter& bytes)
  {
    const std::filesystem::path dir = this->Folder / target;
    std::filesystem::create_directories(dir);
    std::ofstream out(dir / (name + ".bin"), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.Bytes.data()),
      static_cast<std::streamsize>(bytes.Bytes.size()));
    std::cout << target << "/" << name << ".bin: " << bytes.Bytes.size() << " bytes\n";
    ++this->Count;
  }
};

/// [no tweaks, or one: selector and value][raw mesh][no mutations]
ByteWriter Plain(const TriangleMesh& mesh, int selector = -1, double value = 0.0)
{
  ByteWriter w;
  w.U8(selector < 0 ? 0 : 1);
  if (selector >= 0)
  {
    w.U8(static_cast<std::uint8_t>(selector));
    w.ExactValue(value);
  }
  w.RawMesh(mesh);
  w.U8(0);
  return w;
}

ByteWriter GridKind()
{
  ByteWriter w;
  w.U8(0);
  w.U8(1);            // grid sheet
  w.U8(14), w.U8(8);  // 16 x 10 points
  w.U8(16);           // spacing 0.9 mm
  w.U8(30), w.U8(40); // fold 1.5 mm high, 5 mm wide
  w.U8(0);            // scale 1
  w.U8(0);            // no mutations
  return w;
}

ByteWriter TubeKind()
{
  ByteWriter w;
  w.U8(0);
  w.U8(2);            // tube
  w.U8(21), w.U8(12); // 24 around, 14 along
  w.U8(25), w.U8(10); // radius 3 mm, 0.6 mm apart
  w.U8(20), w.U8(5);  // a 40 % fold, slight twist
  w.U8(0);            // scale 1
  w.U8(0);            // no mutations
  return w;
}
} // namespace

int main(int argc, char** argv)
{
  if (argc != 2)
  {
    std::cerr << "usage: MakeFuzzSeeds <output folder>\n";
    return 2;
  }
  SeedWriter seeds{ argv[1] };
  const FoldPhantom foldAndPolyp = SmallPhantom(false, true, 10.0);
  const FoldPhantom partialFold = SmallPhantom(true, false, 10.0);
  const double tubeWidth = 20.0;
  const TriangleMesh tube = RollIntoTube(SmallPhantom(false, true, tubeWidth), tubeWidth);
  TriangleMesh flat;
  {
    FoldPhantomSpec spec{ 12.0, 6.0, 1.0, {}, {} };
    flat = GenerateFoldPhantom(spec).Mesh;
  }
  std::cout << "phantom " << foldAndPolyp.Mesh.NumberOfPoints() << " points, partial fold "
            << partialFold.Mesh.NumberOfPoints() << ", tube " << tube.NumberOfPoints() << ", flat "
            << flat.NumberOfPoints() << "\n";

  for (const char* target : { "TriangleMesh", "QuasistaticStretch" })
  {
    seeds.Write(target, "fold_and_polyp", Plain(foldAndPolyp.Mesh));
    seeds.Write(target, "partial_fold", Plain(partialFold.Mesh));
    seeds.Write(target, "flat", Plain(flat));
    seeds.Write(target, "grid_kind", GridKind());
  }
  seeds.Write("TriangleMesh", "tube", Plain(tube));
  // Edge collapse: edges below 0.6 mm (tweak 0) on the 1 mm phantoms; the tube and grid kinds.
  seeds.Write("EdgeCollapse", "fold_and_polyp", Plain(foldAndPolyp.Mesh, 0, 0.6));
  seeds.Write("EdgeCollapse", "partial_fold", Plain(partialFold.Mesh, 0, 0.6));
  seeds.Write("EdgeCollapse", "tube", Plain(tube, 0, 0.6));
  seeds.Write("EdgeCollapse", "grid_kind", GridKind());
  // Cap flip: triangles above 95 degrees (tweak 0) on the phantoms, whose right angles the
  // mutations open; the tube and grid kinds at the default 150 degrees.
  seeds.Write("CapFlip", "fold_and_polyp", Plain(foldAndPolyp.Mesh, 0, 95.0));
  seeds.Write("CapFlip", "partial_fold", Plain(partialFold.Mesh, 0, 95.0));
  seeds.Write("CapFlip", "tube", Plain(tube));
  seeds.Write("CapFlip", "grid_kind", GridKind());
  // Curvature: a 2.5 mm fit radius (tweak 0), since the seeds' spacing is 1 mm.
  seeds.Write("SurfaceCurvature", "fold_and_polyp", Plain(foldAndPolyp.Mesh, 0, 2.5));
  seeds.Write("SurfaceCurvature", "partial_fold", Plain(partialFold.Mesh, 0, 2.5));
  seeds.Write("SurfaceCurvature", "flat", Plain(flat, 0, 2.5));
  seeds.Write("SurfaceCurvature", "tube", Plain(tube, 0, 2.5));
  seeds.Write("SurfaceCurvature", "grid_kind", GridKind());
  {
    // Flatten: trailer = automatic centerline along z, 6 points, no frames or arc lengths.
    for (auto* entry : { &tube })
    {
      ByteWriter w = Plain(*entry);
      w.U8(0), w.U8(4), w.U8(10), w.U8(0), w.U8(0);
      seeds.Write("Flatten", "rolled_phantom", w);
    }
    ByteWriter w = TubeKind();
    w.U8(0), w.U8(4), w.U8(10), w.U8(0), w.U8(0);
    seeds.Write("Flatten", "tube_kind", w);
  }
  {
    // Fold Metrics: the phantom's labels, without and with a reference (stretched by 20 %).
    for (int referenceMode : { 0, 3 })
    {
      ByteWriter w = Plain(foldAndPolyp.Mesh, 1, 2.5); // curvature radius 2.5 mm
      w.U8(1);
      for (Eigen::Index i = 0; i < foldAndPolyp.Mesh.NumberOfPoints(); ++i)
      {
        w.U8(static_cast<std::uint8_t>(foldAndPolyp.FeatureId[i]));
        w.U8(static_cast<std::uint8_t>(foldAndPolyp.FeatureType[i]));
      }
      w.U8(static_cast<std::uint8_t>(referenceMode));
      if (referenceMode == 3)
      {
        w.U8(20);
      }
      seeds.Write("FeatureMetrics", referenceMode ? "labels_stretched" : "labels", w);
    }
    ByteWriter w = Plain(partialFold.Mesh, 1, 2.5);
    w.U8(0), w.U8(0), w.U8(0); // detected labels, default thresholds, no reference
    seeds.Write("FeatureMetrics", "detected", w);
  }
  std::cout << seeds.Count << " seeds written to " << argv[1] << "\n";
  return 0;
}
