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
//
// Usage: BenchmarkFoldGrowth --polyps N [--first S] [--worst K] [--max-polyp-diameter D]
//                            [--all-folds]
//   The polyp safety benchmark: the random sheets of seeds S .. S + N - 1 (PolypStressSheets.h:
//   flat wall, full and partial folds, wall polyps 5-15 mm of aspect 0.7-1.5 anywhere, near and
//   across the cut and near the folds' feet, polyps on the folds' crests and sides), grown by
//   ComputeFoldGrowth with the default options (or Maximum Polyp Diameter D); prints the K
//   polyps (default 15) that lose most height, the count of polyps losing more than 5 % and more
//   than 50 % (grown flat) of their height by place, the same by their rim-plane height (above
//   the plane of their rim, which does not tilt with a fold under a polyp on its side), and the
//   folds that come down least; --all-folds also prints every fold's height before and after,
//   by seed (to compare two builds' folds line for line).
#include "BenchmarkSheets.h"
#include "FoldGrowth.h"
#include "FoldPhantom.h"
#include "PolypStressSheets.h"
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

/// The polyp safety benchmark (--polyps; see the usage above).
int RunPolypStress(int first, int count, int worst, double maximumPolypDiameter, bool allFolds)
{
  struct Row
  {
    int Seed;
    stress::StressPolyp Polyp;
    stress::PolypOutcome Outcome;
  };
  struct FoldRow
  {
    int Seed;
    stress::StressFold Fold;
    stress::FoldOutcome Outcome;
  };
  std::vector<Row> rows;
  std::vector<FoldRow> folds;
  Timer t;
  for (int seed = first; seed < first + count; ++seed)
  {
    const stress::StressSheet s = stress::RandomStressSheet(static_cast<std::uint64_t>(seed));
    const TriangleMesh mesh = s.Mesh();
    FoldGrowthOptions o;
    if (maximumPolypDiameter > 0.0)
    {
      o.MaximumPolypDiameter = maximumPolypDiameter;
    }
    const FoldGrowthField g = ComputeFoldGrowth(mesh, o);
    if (!g.Error.empty())
    {
      std::printf("seed %d: %s\n", seed, g.Error.c_str());
      return 1;
    }
    const PointMatrix grown = mesh.Points + g.GrowthDisplacement;
    for (const stress::PolypOutcome& p : stress::MeasurePolyps(s, mesh, grown, g.PolypRegion))
    {
      rows.push_back({ seed, s.Polyps[p.Index], p });
    }
    for (const stress::FoldOutcome& f : stress::MeasureFolds(s, mesh, grown))
    {
      folds.push_back({ seed, s.Folds[f.Index], f });
    }
  }
  std::printf("%d sheets (seeds %d-%d), %zu polyps, %zu folds: %.1f s wall, %.1f s CPU\n", count,
    first, first + count - 1, rows.size(), folds.size(), t.Wall(), t.Cpu());
  std::sort(rows.begin(), rows.end(),
    [](const Row& a, const Row& b) { return a.Outcome.HeightLoss > b.Outcome.HeightLoss; });
  std::printf("worst polyps (height and volume lost, %% of their own; points in a region):\n");
  for (int k = 0; k < std::min<int>(worst, static_cast<int>(rows.size())); ++k)
  {
    const Row& r = rows[k];
    std::printf("  seed %3d polyp %d, %-14s at (%5.1f, %5.1f) %4.1f x %4.1f mm, %3.1f mm high: "
                "height %+6.1f %% (rim plane %+6.1f %%), volume %+6.1f %%, %d of %d points\n",
      r.Seed, r.Outcome.Index, stress::PlaceName(r.Polyp.Place), r.Polyp.X, r.Polyp.Y,
      2.0 * r.Polyp.SemiAlong, 2.0 * r.Polyp.SemiAcross, r.Polyp.Height, -r.Outcome.HeightLoss,
      -r.Outcome.RimPlaneHeightLoss, -r.Outcome.VolumeLoss, r.Outcome.InRegion, r.Outcome.Points);
  }
  int total[5] = { 0 }, lost[5] = { 0 }, wide[2] = { 0 }, wideLost[2] = { 0 };
  int flattened[5] = { 0 }, rimLost[5] = { 0 }, rimFlattened[5] = { 0 };
  for (const Row& r : rows)
  {
    ++total[r.Polyp.Place];
    lost[r.Polyp.Place] += r.Outcome.HeightLoss > 5.0 ? 1 : 0;
    flattened[r.Polyp.Place] += r.Outcome.HeightLoss > 50.0 ? 1 : 0;
    rimLost[r.Polyp.Place] += r.Outcome.RimPlaneHeightLoss > 5.0 ? 1 : 0;
    rimFlattened[r.Polyp.Place] += r.Outcome.RimPlaneHeightLoss > 50.0 ? 1 : 0;
    if (r.Polyp.Place <= stress::NearFoot)
    {
      const int w = 2.0 * r.Polyp.SemiAcross > 12.0 ? 1 : 0;
      ++wide[w];
      wideLost[w] += r.Outcome.HeightLoss > 5.0 ? 1 : 0;
    }
  }
  int allLost = 0;
  std::printf("polyps losing more than 5 %% of their height:");
  for (int place = 0; place < 5; ++place)
  {
    allLost += lost[place];
    std::printf(" %s %d of %d;", stress::PlaceName(place), lost[place], total[place]);
  }
  std::printf(" all %d of %zu\n", allLost, rows.size());
  auto printCounts = [&](const char* what, const int* counts)
  {
    int all = 0;
    std::printf("%s:", what);
    for (int place = 0; place < 5; ++place)
    {
      all += counts[place];
      std::printf(" %s %d of %d;", stress::PlaceName(place), counts[place], total[place]);
    }
    std::printf(" all %d of %zu\n", all, rows.size());
  };
  printCounts("polyps losing more than 50 % of their height (grown flat)", flattened);
  printCounts("polyps losing more than 5 % of their rim-plane height", rimLost);
  printCounts("polyps losing more than 50 % of their rim-plane height", rimFlattened);
  std::printf("  wall polyps (wall, near cut, near foot) at most 12 mm across: %d of %d; wider: %d "
              "of %d\n",
    wideLost[0], wide[0], wideLost[1], wide[1]);
  std::sort(folds.begin(), folds.end(),
    [](const FoldRow& a, const FoldRow& b)
    { return a.Outcome.ChangePercent > b.Outcome.ChangePercent; });
  int fullUp = 0, partialUp = 0, fullCount = 0, partialCount = 0;
  for (const FoldRow& f : folds)
  {
    const bool partial = f.Fold.Span > 0.0;
    (partial ? partialCount : fullCount)++;
    (partial ? partialUp : fullUp) += f.Outcome.ChangePercent > (partial ? -75.0 : -90.0) ? 1 : 0;
  }
  std::printf("folds grown less than their target (full -90 %%, partial -75 %%): full %d of %d, "
              "partial %d of %d; those and the least grown:\n",
    fullUp, fullCount, partialUp, partialCount);
  for (int k = 0;
       k < std::min<int>(std::max(5, fullUp + partialUp), static_cast<int>(folds.size())); ++k)
  {
    const FoldRow& f = folds[k];
    std::printf("  seed %3d fold %d (%s, %4.1f mm along, %3.1f mm high%s): %.2f -> %.2f mm, "
                "%+.1f %%\n",
      f.Seed, f.Outcome.Index, f.Fold.Span > 0.0 ? "partial" : "full", f.Fold.Width, f.Fold.Height,
      f.Fold.Span > 0.0
        ? (", " + std::to_string(static_cast<int>(f.Fold.Span)) + " mm across").c_str()
        : "",
      f.Outcome.Before, f.Outcome.After, f.Outcome.ChangePercent);
  }
  if (allFolds)
  {
    std::sort(folds.begin(), folds.end(),
      [](const FoldRow& a, const FoldRow& b)
      { return a.Seed != b.Seed ? a.Seed < b.Seed : a.Outcome.Index < b.Outcome.Index; });
    std::printf("every fold:\n");
    for (const FoldRow& f : folds)
    {
      std::printf("  seed %3d fold %d: %.3f -> %.3f mm, %+.2f %%\n", f.Seed, f.Outcome.Index,
        f.Outcome.Before, f.Outcome.After, f.Outcome.ChangePercent);
    }
  }
  return 0;
}

} // namespace

int main(int argc, char** argv)
{
  std::vector<long> sizes = { 100000, 1000000 };
  std::string sheet = "fold";
  bool stretch = false;
  int polyps = 0, first = 1, worst = 15;
  double maximumPolypDiameter = 0.0;
  bool allFolds = false;
  for (int i = 1; i < argc; ++i)
  {
    if (std::strcmp(argv[i], "--all-folds") == 0)
    {
      allFolds = true;
      continue;
    }
    if (std::strcmp(argv[i], "--polyps") == 0 && i + 1 < argc)
    {
      polyps = std::atoi(argv[++i]);
      continue;
    }
    if (std::strcmp(argv[i], "--first") == 0 && i + 1 < argc)
    {
      first = std::atoi(argv[++i]);
      continue;
    }
    if (std::strcmp(argv[i], "--worst") == 0 && i + 1 < argc)
    {
      worst = std::atoi(argv[++i]);
      continue;
    }
    if (std::strcmp(argv[i], "--max-polyp-diameter") == 0 && i + 1 < argc)
    {
      maximumPolypDiameter = std::atof(argv[++i]);
      continue;
    }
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
        "usage: %s [--sizes N1,N2,...] [--sheet fold|fig2d|partial] [--stretch]\n"
        "       %s --polyps N [--first S] [--worst K] [--max-polyp-diameter D] [--all-folds]\n",
        argv[0], argv[0]);
      return 2;
    }
  }
  if (polyps > 0)
  {
    return RunPolypStress(first, polyps, worst, maximumPolypDiameter, allFolds);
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
