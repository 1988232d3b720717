/**
 * @file PolypStressSheets.h
 * @brief Random synthetic sheets for the polyp safety of Fold Growth (cases nobody tuned on):
 * a flat wall of a closed tube cut open along y = 0 = W, full and partial folds (the partial
 * ones anywhere around the circumference, across the cut too), and half-ellipsoid polyps of
 * random size and aspect on the wall (anywhere: across and near the cut, near a fold's foot)
 * and on the folds' crests and sides; and what the growth does to each polyp and fold.
 *
 * Shared by Testing/Benchmarks/BenchmarkFoldGrowth.cpp (--polyps) and TestFoldGrowth.cpp. The
 * random numbers come from std::mt19937_64 (defined by the standard), mapped by hand, so a
 * seed gives the same sheet with every compiler.
 */
#ifndef FoldRemoval_Testing_PolypStressSheets_h
#define FoldRemoval_Testing_PolypStressSheets_h

#include "StructuredSheet.h"
#include "TriangleMesh.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace foldremoval
{
namespace stress
{

/// A fold: a half-sine along x from X0 over Width, Height high; across the axis the whole
/// circumference (Span 0) or Span mm around CenterY (periodic in y), with raised-cosine ends of
/// min(Width, Span / 2) as the Fold Phantom's partial folds.
struct StressFold
{
  double X0 = 0.0, Width = 10.0, Height = 4.0, CenterY = 0.0, Span = 0.0;
};

enum PolypPlace
{
  OnWall = 0,    ///< anywhere on the flat wall
  NearCut = 1,   ///< on the wall, its middle within 6 mm of the cut (either side)
  NearFoot = 2,  ///< on the wall, within 3 mm of a fold's foot
  OnCrest = 3,   ///< on a fold's crest
  OnFoldSide = 4 ///< on a fold's flank
};

inline const char* PlaceName(int place)
{
  static const char* names[] = { "wall", "near cut", "near fold foot", "fold crest", "fold side" };
  return names[std::clamp(place, 0, 4)];
}

/// A half-ellipsoid polyp (semi-axes along x and across, height), periodic in y.
struct StressPolyp
{
  double X = 0.0, Y = 0.0, SemiAlong = 4.0, SemiAcross = 4.0, Height = 4.0;
  int Place = OnWall;
};

struct StressSheet
{
  double Length = 90.0, Width = 70.0, Spacing = 1.0;
  std::vector<StressFold> Folds;
  std::vector<StressPolyp> Polyps;

  /// The shortest distance from y0 to y around the circumference.
  double DY(double y, double y0) const
  {
    const double d = std::fmod(std::abs(y - y0), this->Width);
    return std::min(d, this->Width - d);
  }
  double FoldHeight(const StressFold& f, double x, double y) const
  {
    if (!(x > f.X0 && x < f.X0 + f.Width))
    {
      return 0.0;
    }
    double taper = 1.0;
    if (f.Span > 0.0)
    {
      const double d = 0.5 * f.Span - this->DY(y, f.CenterY); // inside the span's end
      const double ramp = std::min(f.Width, 0.5 * f.Span);
      taper = d <= 0.0 ? 0.0 : d >= ramp ? 1.0 : 0.5 * (1.0 - std::cos(M_PI * d / ramp));
    }
    return f.Height * taper * std::sin(M_PI * (x - f.X0) / f.Width);
  }
  /// The wall with its folds, without the polyps.
  double Under(double x, double y) const
  {
    double z = 0.0;
    for (const StressFold& f : this->Folds)
    {
      z += this->FoldHeight(f, x, y);
    }
    return z;
  }
  /// The normalized radius of (x, y) in polyp p's ellipse (1 on its rim).
  double Radius(const StressPolyp& p, double x, double y) const
  {
    const double a = (x - p.X) / p.SemiAlong, c = this->DY(y, p.Y) / p.SemiAcross;
    return std::sqrt(a * a + c * c);
  }
  double Own(const StressPolyp& p, double x, double y) const
  {
    const double r = this->Radius(p, x, y);
    return r < 1.0 ? p.Height * std::sqrt(1.0 - r * r) : 0.0;
  }
  double Z(double x, double y) const
  {
    double z = this->Under(x, y);
    for (const StressPolyp& p : this->Polyps)
    {
      z += this->Own(p, x, y);
    }
    return z;
  }
  TriangleMesh Mesh() const
  {
    return testmesh::StructuredSheet(this->Length, this->Width, this->Spacing,
      [this](double x, double y) { return this->Z(x, y); });
  }
};

/// Uniform numbers from std::mt19937_64, mapped by hand (the same on every compiler).
class Random
{
public:
  explicit Random(std::uint64_t seed)
    : Engine(seed)
  {
  }
  double Uniform(double lo, double hi)
  {
    return lo + (hi - lo) * static_cast<double>(this->Engine() >> 11) * 0x1.0p-53;
  }
  int Integer(int lo, int hi) // in [lo, hi]
  {
    return std::min(hi, lo + static_cast<int>(this->Uniform(0.0, 1.0) * (hi - lo + 1)));
  }

private:
  std::mt19937_64 Engine;
};

/// The random sheet of a seed: 80-110 x 55-90 mm at 0.8-1.2 mm, up to three folds (full or
/// partial: 8-16 mm along the axis, 3-6 mm high, partial ones over 0.3-0.5 of the
/// circumference), and up to eight polyps: on the wall (size 5-15 mm, the larger of its two
/// diameters, aspect across / along 0.7-1.5, 2-8 mm high but at most 0.75 of its size),
/// anywhere, near the cut or near a fold's foot; on folds (5-10 mm, 2-6 mm high) on a crest or
/// a side. Polyps keep 3 mm from each other; wall polyps keep off the folds.
inline StressSheet RandomStressSheet(std::uint64_t seed)
{
  Random rng(seed * 7919 + 17);
  StressSheet s;
  s.Length = rng.Uniform(80.0, 110.0);
  s.Width = rng.Uniform(55.0, 90.0);
  s.Spacing = rng.Uniform(0.8, 1.2);
  const int folds = rng.Integer(0, 3);
  double x = rng.Uniform(14.0, 24.0);
  for (int f = 0; f < folds; ++f)
  {
    StressFold fold;
    fold.Width = rng.Uniform(8.0, 16.0);
    fold.Height = rng.Uniform(3.0, 6.0);
    if (x + fold.Width > s.Length - 14.0)
    {
      break;
    }
    fold.X0 = x;
    if (rng.Uniform(0.0, 1.0) < 0.5)
    {
      fold.Span = rng.Uniform(0.3, 0.5) * s.Width;
      fold.CenterY = rng.Uniform(0.0, s.Width);
    }
    s.Folds.push_back(fold);
    x += fold.Width + rng.Uniform(12.0, 26.0);
  }
  auto overlaps = [&](const StressPolyp& p)
  {
    for (const StressPolyp& q : s.Polyps)
    {
      const double ra = std::max(p.SemiAlong, p.SemiAcross),
                   rb = std::max(q.SemiAlong, q.SemiAcross);
      const double dx = p.X - q.X, dy = s.DY(p.Y, q.Y);
      if (std::sqrt(dx * dx + dy * dy) < ra + rb + 3.0)
      {
        return true;
      }
    }
    return false;
  };
  // Off every fold: the ellipse's extent along x clear of each fold's footprint (a partial
  // fold's too: near its span it is a foot as well).
  auto clearOfFolds = [&](const StressPolyp& p, double gap)
  {
    for (const StressFold& f : s.Folds)
    {
      if (p.X + p.SemiAlong + gap > f.X0 && p.X - p.SemiAlong - gap < f.X0 + f.Width)
      {
        if (f.Span <= 0.0 || s.DY(p.Y, f.CenterY) < 0.5 * f.Span + p.SemiAcross + gap)
        {
          return false;
        }
      }
    }
    return true;
  };
  const int polyps = rng.Integer(4, 8);
  for (int n = 0, tries = 0; n < polyps && tries < 200; ++tries)
  {
    StressPolyp p;
    double pick = rng.Uniform(0.0, 1.0);
    if (s.Folds.empty() && pick >= 0.5)
    {
      pick = rng.Uniform(0.0, 0.5);
    }
    p.Place = pick < 0.3 ? OnWall
      : pick < 0.5       ? NearCut
      : pick < 0.6       ? NearFoot
      : pick < 0.8       ? OnCrest
                         : OnFoldSide;
    const bool onFold = p.Place == OnCrest || p.Place == OnFoldSide;
    const double size = onFold ? rng.Uniform(5.0, 10.0) : rng.Uniform(5.0, 15.0);
    const double aspect = rng.Uniform(0.7, 1.5); // across / along
    const double along = aspect >= 1.0 ? size / aspect : size;
    const double across = aspect >= 1.0 ? size : size * aspect;
    p.SemiAlong = 0.5 * along;
    p.SemiAcross = 0.5 * across;
    p.Height = onFold ? rng.Uniform(2.0, std::min(6.0, 0.75 * size))
                      : rng.Uniform(2.0, std::min(8.0, 0.75 * size));
    p.Y = rng.Uniform(0.0, s.Width);
    if (p.Place == NearCut)
    {
      const double inside = rng.Uniform(-6.0, 6.0);
      p.Y = inside >= 0.0 ? inside : s.Width + inside;
    }
    if (p.Place == OnWall || p.Place == NearCut)
    {
      p.X = rng.Uniform(12.0 + p.SemiAlong, s.Length - 12.0 - p.SemiAlong);
      if (!clearOfFolds(p, 3.0))
      {
        continue;
      }
    }
    else
    {
      const StressFold& f = s.Folds[rng.Integer(0, static_cast<int>(s.Folds.size()) - 1)];
      const int side = rng.Uniform(0.0, 1.0) < 0.5 ? -1 : 1;
      if (p.Place == NearFoot)
      {
        const double gap = rng.Uniform(0.0, 3.0);
        p.X = side < 0 ? f.X0 - p.SemiAlong - gap : f.X0 + f.Width + p.SemiAlong + gap;
      }
      else
      {
        p.X = f.X0 + 0.5 * f.Width +
          (p.Place == OnCrest ? rng.Uniform(-0.1, 0.1) * f.Width
                              : side * rng.Uniform(0.2, 0.3) * f.Width);
      }
      if (f.Span > 0.0)
      {
        p.Y = std::fmod(f.CenterY + rng.Uniform(-0.25, 0.25) * f.Span + s.Width, s.Width);
      }
      if (p.X - p.SemiAlong < 10.0 || p.X + p.SemiAlong > s.Length - 10.0)
      {
        continue;
      }
      if (p.Place == NearFoot && !clearOfFolds(p, 0.0))
      {
        continue;
      }
    }
    if (overlaps(p))
    {
      continue;
    }
    s.Polyps.push_back(p);
    ++n;
  }
  return s;
}

/// What the growth did to one polyp: its height and volume above the grown wall around it
/// (the mean grown height of the ring 0.5-2.5 mm outside its rim) against its own (above the
/// wall and folds under it), in %; its rim-plane height (its highest point above the plane
/// fitted to its rim, the points up to 1 mm outside it, along the plane's normal) after against
/// before, in %, which does not
/// tilt with the fold under a polyp on a fold's side as the base-plane height does; and the
/// share of its points (own height above a tenth of its height) in a polyp region.
struct PolypOutcome
{
  int Index = 0;
  double Height = 0.0, HeightLoss = 0.0, VolumeLoss = 0.0; ///< mm; % of its own
  double RimPlaneHeightLoss = 0.0;                         ///< % of its rim-plane height before
  int Points = 0, InRegion = 0;
};

/// The highest of the points inside above the plane fitted to the ring's points (least
/// squares; along the plane's normal on the side of +z), mm; 0 when the ring spans no plane.
inline double RimPlaneHeight(const PointMatrix& points, const std::vector<Eigen::Index>& ring,
  const std::vector<Eigen::Index>& inside)
{
  if (ring.size() < 3)
  {
    return 0.0;
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (Eigen::Index i : ring)
  {
    c += points.row(i).transpose();
  }
  c /= static_cast<double>(ring.size());
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (Eigen::Index i : ring)
  {
    const Eigen::Vector3d d = points.row(i).transpose() - c;
    m += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  n = n.z() < 0.0 ? Eigen::Vector3d(-n) : n;
  double top = 0.0;
  for (Eigen::Index i : inside)
  {
    top = std::max(top, (points.row(i).transpose() - c).dot(n));
  }
  return top;
}

/// What the growth did to one fold: its height (outside 3 mm around every polyp) before and
/// after, and the change in %.
struct FoldOutcome
{
  int Index = 0;
  double Before = 0.0, After = 0.0, ChangePercent = 0.0;
};

/// Each polyp's outcome on the grown points (mesh points + growth), polypRegion per point.
inline std::vector<PolypOutcome> MeasurePolyps(const StressSheet& s, const TriangleMesh& mesh,
  const PointMatrix& grown, const std::vector<int>& polypRegion)
{
  std::vector<PolypOutcome> out;
  for (std::size_t k = 0; k < s.Polyps.size(); ++k)
  {
    const StressPolyp& p = s.Polyps[k];
    const double shortest = std::min(p.SemiAlong, p.SemiAcross);
    double ring = 0.0, volumeBefore = 0.0;
    int ringCount = 0;
    PolypOutcome o;
    o.Index = static_cast<int>(k);
    std::vector<Eigen::Index> inside, ringPoints;
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      const double x = mesh.Points(i, 0), y = mesh.Points(i, 1);
      const double r = s.Radius(p, x, y);
      const double outside = (r - 1.0) * shortest; // mm outside the rim, about
      if (r < 1.0)
      {
        inside.push_back(i);
        const double own = s.Own(p, x, y);
        volumeBefore += own;
        o.Height = std::max(o.Height, own);
        if (own > 0.1 * p.Height)
        {
          ++o.Points;
          o.InRegion += polypRegion[i] > 0 ? 1 : 0;
        }
      }
      else if (outside <= 1.0)
      {
        ringPoints.push_back(i);
      }
      if (r >= 1.0 && outside >= 0.5 && outside <= 2.5)
      {
        ring += grown(i, 2);
        ++ringCount;
      }
    }
    ring = ringCount > 0 ? ring / ringCount : 0.0;
    double top = -1e300, volumeAfter = 0.0;
    for (Eigen::Index i : inside)
    {
      top = std::max(top, grown(i, 2) - ring);
      volumeAfter += std::max(0.0, grown(i, 2) - ring);
    }
    o.HeightLoss = o.Height > 0.0 ? 100.0 * (1.0 - std::max(0.0, top) / o.Height) : 0.0;
    o.VolumeLoss = volumeBefore > 0.0 ? 100.0 * (1.0 - volumeAfter / volumeBefore) : 0.0;
    const double rimBefore = RimPlaneHeight(mesh.Points, ringPoints, inside);
    o.RimPlaneHeightLoss =
      rimBefore > 0.0 ? 100.0 * (1.0 - RimPlaneHeight(grown, ringPoints, inside) / rimBefore) : 0.0;
    out.push_back(o);
  }
  return out;
}

/// Each fold's outcome: its highest point outside 3 mm around every polyp's rim before and
/// after the growth (the wall is z = 0).
inline std::vector<FoldOutcome> MeasureFolds(
  const StressSheet& s, const TriangleMesh& mesh, const PointMatrix& grown)
{
  std::vector<FoldOutcome> out;
  for (std::size_t f = 0; f < s.Folds.size(); ++f)
  {
    FoldOutcome o;
    o.Index = static_cast<int>(f);
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      const double x = mesh.Points(i, 0), y = mesh.Points(i, 1);
      const double h = s.FoldHeight(s.Folds[f], x, y);
      if (!(h > 0.0))
      {
        continue;
      }
      bool nearPolyp = false;
      for (const StressPolyp& p : s.Polyps)
      {
        nearPolyp =
          nearPolyp || (s.Radius(p, x, y) - 1.0) * std::min(p.SemiAlong, p.SemiAcross) < 3.0;
      }
      if (nearPolyp)
      {
        continue;
      }
      o.Before = std::max(o.Before, mesh.Points(i, 2));
      o.After = std::max(o.After, grown(i, 2));
    }
    o.ChangePercent = o.Before > 0.0 ? 100.0 * (o.After - o.Before) / o.Before : 0.0;
    out.push_back(o);
  }
  return out;
}

} // namespace stress
} // namespace foldremoval

#endif
