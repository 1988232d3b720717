// Benchmark of Fold Growth's finding (ComputeFoldGrowth) on fine sheets: its time with the
// caps' curvature on a coarse copy of the sheet (the default, FoldGrowthOptions::
// CurvatureCopyEdgeLength) against the curvature on the sheet itself (0), and how far the two
// grown shapes lie apart.
//
// Usage: BenchmarkFoldGrowth [--sizes N1,N2,...] [--sheet fold|fig2d|partial] [--stretch]
//   --sheet: fold (default) is BenchmarkStretch's 80 x 40 mm sheet with three full folds and no
//   polyp; fig2d and partial are the Fold Phantom's Fig. 2(d) and Partial Fold presets (a fold,
//   a polyp on the flat wall and one on the fold's side) at the spacing that gives about N
//   points.
//   --stretch: also stretches each grown sheet to the automatic stop and prints each phantom
//   feature's height above the wall (the median height of the wall's points) before and after
//   (fig2d and partial only).
// Every line gives wall and CPU seconds (user + system, all threads) of that step alone.
#include "BenchmarkSheets.h"
#include "FoldGrowth.h"
#include "FoldPhantom.h"
#include "QuasistaticSolver.h"
#include "SurfaceCurvature.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace foldremoval;
using benchmark::CpuSeconds;
using benchmark::ParseList;

namespace
{

struct Timer
{
  std::chrono::steady_clock::time_point Start = std::chrono::steady_clock::now();
  double CpuStart = CpuSeconds();
  double Wall() const
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - this->Start).count();
  }
  double Cpu() const { return CpuSeconds() - this->CpuStart; }
};

/// Per phantom feature (record order): its highest point's height above the median height of
/// the wall's points, mm.
std::vector<double> FeatureHeights(const FoldPhantom& phantom, const PointMatrix& points)
{
  std::vector<double> wall;
  for (Eigen::Index i = 0; i < points.rows(); ++i)
  {
    if (phantom.FeatureType[i] == FeatureWall)
    {
      wall.push_back(points(i, 2));
    }
  }
  std::nth_element(wall.begin(), wall.begin() + wall.size() / 2, wall.end());
  const double base = wall[wall.size() / 2];
  std::vector<double> top(phantom.Features.size(), -1e300);
  for (Eigen::Index i = 0; i < points.rows(); ++i)
  {
    double& t = top[phantom.FeatureId[i]];
    t = std::max(t, points(i, 2) - base);
  }
  return top;
}

const char* TypeName(int type)
{
  return type == FeatureFold ? "fold" : type == FeaturePolyp ? "polyp" : "wall";
}

} // namespace

int main(int argc, char** argv)
{
  std::vector<long> sizes = { 100000, 1000000 };
  std::string sheet = "fold";
  bool stretch = false;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--sizes") == 0 && i + 1 < argc)
    {
      sizes = ParseList(argv[++i]);
    }
    else if (std::strcmp(argv[i], "--sheet") == 0 && i + 1 < argc)
    {
      sheet = argv[++i];
    }
    else if (std::strcmp(argv[i], "--stretch") == 0)
    {
      stretch = true;
    }
    else
    {
      std::fprintf(stderr,
        "usage: %s [--sizes N1,N2,...] [--sheet fold|fig2d|partial] [--stretch]\n", argv[0]);
      return 2;
    }
  }
  if (sheet != "fold" && sheet != "fig2d" && sheet != "partial")
  {
    std::fprintf(stderr, "unknown sheet '%s': use fold, fig2d or partial\n", sheet.c_str());
    return 2;
  }
  for (const long n : sizes)
  {
    FoldPhantom phantom;
    if (sheet == "fold")
    {
      phantom.Mesh = benchmark::FoldSheet(n);
    }
    else
    {
      FoldPhantomSpec spec = sheet == "fig2d" ? PaperFig2dSpec() : PartialFoldSpec();
      spec.Spacing = std::sqrt(spec.LengthX * spec.WidthY / static_cast<double>(n));
      phantom = GenerateFoldPhantom(spec);
    }
    const TriangleMesh& mesh = phantom.Mesh;
    FoldGrowthOptions copyOptions, exactOptions;
    exactOptions.CurvatureCopyEdgeLength = 0.0;
    SurfaceCurvatureOptions curvature;
    curvature.CoarseCopyEdgeLength = copyOptions.CurvatureCopyEdgeLength;
    std::printf("%s sheet, %ld points, mean edge %.4f mm: the default curvature %s\n",
      sheet.c_str(), static_cast<long>(mesh.NumberOfPoints()), MeanEdgeLength(mesh),
      UsesCoarseCopy(mesh, curvature) ? "on a coarse copy" : "on the sheet itself");
    Timer t;
    const FoldGrowthField copy = ComputeFoldGrowth(mesh, copyOptions);
    std::printf("  finding, default (coarse copy %.4f mm): %.2f s wall, %.2f s CPU; %d polyp "
                "regions, largest fold part %.3f mm%s%s\n",
      copyOptions.CurvatureCopyEdgeLength, t.Wall(), t.Cpu(), copy.NumberOfPolypRegions,
      copy.LargestFoldHeight, copy.Error.empty() ? "" : "; ", copy.Error.c_str());
    t = Timer();
    const FoldGrowthField exact = ComputeFoldGrowth(mesh, exactOptions);
    std::printf("  finding, curvature on the sheet itself: %.2f s wall, %.2f s CPU; %d polyp "
                "regions, largest fold part %.3f mm%s%s\n",
      t.Wall(), t.Cpu(), exact.NumberOfPolypRegions, exact.LargestFoldHeight,
      exact.Error.empty() ? "" : "; ", exact.Error.c_str());
    if (!copy.Error.empty() || !exact.Error.empty())
    {
      continue;
    }
    const Eigen::VectorXd difference =
      (copy.GrowthDisplacement - exact.GrowthDisplacement).rowwise().norm();
    long moved = 0, regionChanged = 0;
    for (Eigen::Index i = 0; i < difference.size(); ++i)
    {
      moved += difference[i] > 0.01 ? 1 : 0;
      regionChanged += (copy.PolypRegion[i] > 0) != (exact.PolypRegion[i] > 0) ? 1 : 0;
    }
    std::printf("  growth displacement, default - exact: largest %.2e mm, mean %.2e mm, %ld "
                "points above 0.01 mm; %ld points in a polyp region in one only\n",
      difference.maxCoeff(), difference.mean(), moved, regionChanged);
    if (phantom.Features.empty())
    {
      continue;
    }
    const std::vector<double> before = FeatureHeights(phantom, mesh.Points);
    const std::vector<double> grownCopy =
      FeatureHeights(phantom, mesh.Points + copy.GrowthDisplacement);
    const std::vector<double> grownExact =
      FeatureHeights(phantom, mesh.Points + exact.GrowthDisplacement);
    std::vector<double> stretchedCopy, stretchedExact;
    if (stretch)
    {
      for (const FoldGrowthField* g : { &copy, &exact })
      {
        QuasistaticStretchOptions o;
        o.StoreStepPoints = false;
        o.GrowthDisplacement = g->GrowthDisplacement;
        t = Timer();
        const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
        std::printf("  stretch (%s): %.2f s wall, %.2f s CPU: %s\n",
          g == &copy ? "default" : "exact", t.Wall(), t.Cpu(), r.Message.c_str());
        (g == &copy ? stretchedCopy : stretchedExact) = FeatureHeights(phantom, r.Points);
      }
    }
    for (std::size_t f = 1; f < phantom.Features.size(); ++f)
    {
      auto change = [&](const std::vector<double>& h)
      { return 100.0 * (h[f] - before[f]) / before[f]; };
      std::printf("  %s %zu: height %.3f mm; grown %+.2f %% (exact %+.2f %%)",
        TypeName(phantom.Features[f].Type), f, before[f], change(grownCopy), change(grownExact));
      if (stretch)
      {
        std::printf(
          "; stretched %+.2f %% (exact %+.2f %%)", change(stretchedCopy), change(stretchedExact));
      }
      std::printf("\n");
    }
  }
  return 0;
}
