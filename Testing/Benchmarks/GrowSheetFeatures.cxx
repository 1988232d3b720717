// The grown shape of a labelled sheet, feature by feature: reads a flattened sheet (a main
// job's DIR/sheet.vtp, with its FeatureId, FeatureType and OriginalCoordinates point arrays),
// computes Fold Growth's growth field with the default options (ComputeFoldGrowth, as
// Quasistatic Stretch's Mechanism "Fold Growth + End Pull" does before it stretches) and
// measures every labelled feature on the grown sheet (the sheet plus its growth
// displacement) against the sheet, as the main job's Fold Metrics does (ComputeFeatureMetrics;
// its cut edges not joined). A few seconds a sheet: the cheap check of a change
// to the finding or the polyps' motion before the stretch.
//
// Usage: GrowSheetFeatures SHEET.vtp [--end-band MM] [--curvature-radius MM] [--join-cut]
//                          [--save OUT.vtp]
//   --end-band: the stretch's End Band Width (default 2 mm, the main job's)
//   --curvature-radius: Fold Metrics' Curvature Radius (default 1.5 mm, the main job's)
//   --join-cut: measures on the sheet rolled across its cut (Fold Metrics' Join Cut Edges; the
//   cut's pairs from OriginalCoordinates)
//   --save: writes the grown sheet with the point arrays FoldGrowthHeight, CapHeight,
//   PolypRegion and GrowthDisplacement (binary, readable here)
// Per feature it prints the points, those in a polyp region (polyps), the largest sink of a
// polyp's points along the sheet's normal, and the change in % of the height, the rim-plane
// height, the rim-plane width, the geodesic diameter, the surface area and the maximum
// curvature (folds: the height); and the grown triangles' shares of their rest area, and how many
// are crushed (below 10 %) or turned over.
#include "FeatureMetrics.h"
#include "FoldGrowth.h"
#include "SheetCut.h"
#include "TriangleMesh.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

using namespace foldremoval;

namespace
{

bool ReadSheet(const char* path, TriangleMesh& mesh, Eigen::VectorXi& ids, Eigen::VectorXi& types,
  PointMatrix& original)
{
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path);
  reader->Update();
  vtkPolyData* sheet = reader->GetOutput();
  const vtkIdType n = sheet->GetNumberOfPoints();
  vtkDataArray* id = sheet->GetPointData()->GetArray("FeatureId");
  vtkDataArray* type = sheet->GetPointData()->GetArray("FeatureType");
  vtkDataArray* coordinates = sheet->GetPointData()->GetArray("OriginalCoordinates");
  if (n == 0 || !id || !type)
  {
    std::fprintf(stderr, "%s: no points, or no FeatureId / FeatureType point arrays\n", path);
    return false;
  }
  mesh.Points.resize(n, 3);
  ids.resize(n);
  types.resize(n);
  original.resize(coordinates ? n : 0, 3);
  for (vtkIdType i = 0; i < n; ++i)
  {
    double p[3];
    sheet->GetPoint(i, p);
    mesh.Points.row(i) << p[0], p[1], p[2];
    ids[i] = static_cast<int>(id->GetTuple1(i));
    types[i] = static_cast<int>(type->GetTuple1(i));
    if (coordinates)
    {
      const double* c = coordinates->GetTuple3(i);
      original.row(i) << c[0], c[1], c[2];
    }
  }
  std::vector<std::array<int, 3>> triangles;
  vtkCellArray* polys = sheet->GetPolys();
  vtkIdType count = 0;
  const vtkIdType* cell = nullptr;
  for (polys->InitTraversal(); polys->GetNextCell(count, cell);)
  {
    if (count == 3)
    {
      triangles.push_back(
        { static_cast<int>(cell[0]), static_cast<int>(cell[1]), static_cast<int>(cell[2]) });
    }
  }
  mesh.Triangles.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t)
  {
    mesh.Triangles.row(static_cast<Eigen::Index>(t)) << triangles[t][0], triangles[t][1],
      triangles[t][2];
  }
  return true;
}

void SaveGrown(const char* path, const TriangleMesh& grown, const FoldGrowthField& field)
{
  vtkNew<vtkPolyData> out;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (Eigen::Index i = 0; i < grown.NumberOfPoints(); ++i)
  {
    points->InsertNextPoint(grown.Points(i, 0), grown.Points(i, 1), grown.Points(i, 2));
  }
  out->SetPoints(points);
  vtkNew<vtkCellArray> polys;
  for (Eigen::Index t = 0; t < grown.NumberOfTriangles(); ++t)
  {
    const vtkIdType cell[3] = { grown.Triangles(t, 0), grown.Triangles(t, 1),
      grown.Triangles(t, 2) };
    polys->InsertNextCell(3, cell);
  }
  out->SetPolys(polys);
  auto add = [&](const char* name, int components, auto value)
  {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfComponents(components);
    a->SetNumberOfTuples(grown.NumberOfPoints());
    for (Eigen::Index i = 0; i < grown.NumberOfPoints(); ++i)
    {
      for (int c = 0; c < components; ++c)
      {
        a->SetComponent(i, c, value(i, c));
      }
    }
    out->GetPointData()->AddArray(a);
  };
  add("FoldGrowthHeight", 1, [&](Eigen::Index i, int) { return field.FoldHeight[i]; });
  add("CapHeight", 1, [&](Eigen::Index i, int) { return field.CapHeight[i]; });
  add("PolypRegion", 1, [&](Eigen::Index i, int) { return double(field.PolypRegion[i]); });
  add(
    "GrowthDisplacement", 3, [&](Eigen::Index i, int c) { return field.GrowthDisplacement(i, c); });
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(path);
  writer->SetInputData(out);
  writer->SetDataModeToBinary(); // appended mode cannot be read back with this ParaView
  writer->Write();
}

/// The grown rest shape's triangles: those a point of which grows more than 0.05 mm, how many
/// keep less than a tenth of their rest area, the smallest share kept, how many are turned by
/// more than 90 degrees from their rest orientation, and how many face against the sheet's
/// normal, grown and at rest (an overhanging flank faces against it).
void PrintGrownTriangles(
  const TriangleMesh& mesh, const TriangleMesh& grown, const FoldGrowthField& field)
{
  long count = 0, crushed = 0, turned = 0, againstGrown = 0, againstRest = 0;
  double smallest = 1.0;
  for (Eigen::Index t = 0; t < mesh.NumberOfTriangles(); ++t)
  {
    bool grows = false;
    for (int k = 0; k < 3; ++k)
    {
      grows = grows || field.GrowthDisplacement.row(mesh.Triangles(t, k)).norm() > 0.05;
    }
    if (!grows)
    {
      continue;
    }
    const Eigen::Vector3d rest = TriangleNormalTimesTwiceArea(mesh, t);
    const Eigen::Vector3d now = TriangleNormalTimesTwiceArea(grown, t);
    const double share = now.norm() / rest.norm();
    ++count;
    crushed += share < 0.1 ? 1 : 0;
    smallest = std::min(smallest, share);
    turned += now.dot(rest) < 0.0 ? 1 : 0;
    againstGrown += now.dot(field.Normal) < 0.0 ? 1 : 0;
    againstRest += rest.dot(field.Normal) < 0.0 ? 1 : 0;
  }
  std::printf(
    "grown triangles %ld: below 10 %% of their rest area %ld (smallest %.4f), turned over "
    "%ld, facing against the normal %ld (at rest %ld)\n",
    count, crushed, smallest, turned, againstGrown, againstRest);
}

} // namespace

int main(int argc, char** argv)
{
  const char* path = nullptr;
  const char* save = nullptr;
  double endBand = 2.0, radius = 1.5;
  bool joinCut = false;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--end-band") == 0 && i + 1 < argc)
    {
      endBand = std::atof(argv[++i]);
    }
    else if (std::strcmp(argv[i], "--curvature-radius") == 0 && i + 1 < argc)
    {
      radius = std::atof(argv[++i]);
    }
    else if (std::strcmp(argv[i], "--join-cut") == 0)
    {
      joinCut = true;
    }
    else if (std::strcmp(argv[i], "--save") == 0 && i + 1 < argc)
    {
      save = argv[++i];
    }
    else if (argv[i][0] != '-' && !path)
    {
      path = argv[i];
    }
    else
    {
      path = nullptr;
      break;
    }
  }
  if (!path)
  {
    std::fprintf(stderr,
      "usage: %s SHEET.vtp [--end-band MM] [--curvature-radius MM] [--join-cut] [--save OUT.vtp]\n",
      argv[0]);
    return 2;
  }
  TriangleMesh mesh;
  Eigen::VectorXi ids, types;
  PointMatrix original;
  if (!ReadSheet(path, mesh, ids, types, original))
  {
    return 1;
  }
  FoldGrowthOptions options;
  options.EndBandWidth = endBand;
  const auto start = std::chrono::steady_clock::now();
  const FoldGrowthField field = ComputeFoldGrowth(mesh, options);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!field.Error.empty())
  {
    std::fprintf(stderr, "Fold Growth: %s\n", field.Error.c_str());
    return 1;
  }
  TriangleMesh grown = mesh;
  grown.Points += field.GrowthDisplacement;
  FeatureMetricsOptions metrics;
  metrics.Curvature.Radius = radius;
  if (joinCut && original.rows() == mesh.NumberOfPoints())
  {
    metrics.Cut = FindCutPairs(mesh, original);
  }
  const FeatureMetricsResult result = ComputeFeatureMetrics(grown, &mesh, ids, types, metrics);
  std::map<int, long> inRegion;
  std::map<int, double> sink;
  std::map<int, std::map<int, long>> regions; // per feature: its points per polyp region
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    if (field.PolypRegion[i] > 0)
    {
      ++inRegion[ids[i]];
      ++regions[ids[i]][field.PolypRegion[i]];
    }
    const double down = -field.GrowthDisplacement.row(i).dot(field.Normal.transpose());
    sink[ids[i]] = std::max(sink[ids[i]], down);
  }
  std::printf("%s: %ld points, %d polyp regions, largest fold part %.2f mm, growth %.2f s\n", path,
    static_cast<long>(mesh.NumberOfPoints()), field.NumberOfPolypRegions, field.LargestFoldHeight,
    seconds);
  PrintGrownTriangles(mesh, grown, field);
  std::printf("feature type  points in-region sink(mm)  height  [rim h]  rim w   geod    area   "
              "curv  [supp]  regions (points)\n");
  for (const FeatureMeasurement& f : result.Features)
  {
    if (f.Type != static_cast<int>(FeatureKind::Polyp) &&
      f.Type != static_cast<int>(FeatureKind::Fold))
    {
      continue;
    }
    const FeatureShape& c = f.ChangePercent;
    if (f.Type == static_cast<int>(FeatureKind::Fold))
    {
      std::printf("%7d fold  %6ld %9s %8s %+7.1f\n", f.Id, static_cast<long>(f.NumberOfPoints), "",
        "", c.Height);
      continue;
    }
    std::printf("%7d polyp %6ld %9ld %8.2f %+7.1f [%+6.1f] %+6.1f %+6.1f %+7.1f %+7.1f [%+6.1f] ",
      f.Id, static_cast<long>(f.NumberOfPoints), inRegion[f.Id], sink[f.Id], c.Height,
      c.RimPlaneHeight, c.RimPlaneWidth, c.GeodesicDiameter, c.SurfaceArea, c.MaximumCurvature,
      c.SupportedMaximumCurvature);
    for (const auto& [region, points] : regions[f.Id])
    {
      std::printf(" %d (%ld)", region, points);
    }
    std::printf("\n");
  }
  if (save)
  {
    SaveGrown(save, grown, field);
  }
  return 0;
}
