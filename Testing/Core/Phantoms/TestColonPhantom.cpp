#include "ColonPhantom.h"
#include "SanitizerBuild.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{

constexpr double Pi = 3.14159265358979323846;

struct Volume
{
  explicit Volume(const ColonPhantomSpec& spec)
    : Phantom(spec)
    , HU(Phantom.NumberOfVoxels())
    , Id(HU.size())
    , Type(HU.size())
  {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_TRUE(Phantom.GenerateVolume(HU.data(), Id.data(), Type.data()));
    Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  const ColonPhantomSpec& Spec() const { return this->Phantom.Spec(); }

  Eigen::Vector3d Position(int i, int j, int k) const
  {
    const auto& s = this->Spec();
    return { s.Origin[0] + i * s.Spacing[0], s.Origin[1] + j * s.Spacing[1],
      s.Origin[2] + k * s.Spacing[2] };
  }

  std::size_t Index(int i, int j, int k) const
  {
    const auto& d = this->Spec().Dimensions;
    return std::size_t(i) + std::size_t(d[0]) * (std::size_t(j) + std::size_t(d[1]) * k);
  }

  /// The voxel nearest to x.
  std::size_t Nearest(const Eigen::Vector3d& x) const
  {
    const auto& s = this->Spec();
    int ijk[3];
    for (int a = 0; a < 3; ++a)
    {
      ijk[a] = std::clamp(
        static_cast<int>(std::lround((x[a] - s.Origin[a]) / s.Spacing[a])), 0, s.Dimensions[a] - 1);
    }
    return this->Index(ijk[0], ijk[1], ijk[2]);
  }

  bool Inside(const Eigen::Vector3d& x) const
  {
    const auto& s = this->Spec();
    for (int a = 0; a < 3; ++a)
    {
      const double u = (x[a] - s.Origin[a]) / s.Spacing[a];
      if (u < 0.0 || u > s.Dimensions[a] - 1)
      {
        return false;
      }
    }
    return true;
  }

  /// Trilinear interpolation of HU at x (inside the volume).
  double Sample(const Eigen::Vector3d& x) const
  {
    const auto& s = this->Spec();
    int base[3];
    double f[3];
    for (int a = 0; a < 3; ++a)
    {
      const double u = (x[a] - s.Origin[a]) / s.Spacing[a];
      base[a] = std::clamp(static_cast<int>(std::floor(u)), 0, s.Dimensions[a] - 2);
      f[a] = u - base[a];
    }
    double value = 0.0;
    for (int c = 0; c < 8; ++c)
    {
      const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
      const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
      value += w * this->HU[this->Index(base[0] + di, base[1] + dj, base[2] + dk)];
    }
    return value;
  }

  /// Walks from origin along direction until HU first rises through level; returns false
  /// when the ray leaves the volume first.
  bool Crossing(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double level,
    Eigen::Vector3d* hit) const
  {
    const double step = 0.05;
    double previous = 0.0;
    for (double t = step; t < 40.0; t += step)
    {
      const Eigen::Vector3d x = origin + t * direction;
      if (!this->Inside(x))
      {
        return false;
      }
      if (this->Sample(x) >= level)
      {
        double lo = previous, hi = t;
        for (int it = 0; it < 40; ++it)
        {
          const double mid = 0.5 * (lo + hi);
          (this->Sample(origin + mid * direction) >= level ? hi : lo) = mid;
        }
        *hit = origin + 0.5 * (lo + hi) * direction;
        return true;
      }
      previous = t;
    }
    return false;
  }

  ColonPhantom Phantom;
  std::vector<float> HU;
  std::vector<int> Id, Type;
  double Seconds = 0.0;
};

ColonPhantomSpec NoiseFree(ColonPhantomSpec spec)
{
  spec.NoiseSigma = 0.0;
  return spec;
}

double MidValue(const ColonPhantomSpec& spec)
{
  return 0.5 * (spec.LumenAirHU + spec.TissueHU);
}

/// Whether s is at least margin away (in s) from every fold footprint and polyp.
bool ClearOfFeatures(const ColonPhantomSpec& spec, double s, double margin)
{
  for (const ColonFold& f : spec.Folds)
  {
    if (std::abs(s - f.ArcLength) < 0.5 * f.Width + margin)
    {
      return false;
    }
  }
  for (const ColonPolyp& p : spec.Polyps)
  {
    if (std::abs(s - p.ArcLength) < p.Radius + margin)
    {
      return false;
    }
  }
  return true;
}

struct Moments
{
  double Mean = 0, Std = 0, Skew = 0, ExcessKurtosis = 0, Within1 = 0, Within2 = 0;
  std::size_t Count = 0;
};

Moments Statistics(const std::vector<double>& v, double sigma)
{
  Moments m;
  m.Count = v.size();
  if (v.empty())
  {
    return m;
  }
  for (double x : v)
  {
    m.Mean += x;
  }
  m.Mean /= v.size();
  double m2 = 0, m3 = 0, m4 = 0;
  for (double x : v)
  {
    const double d = x - m.Mean;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
    m.Within1 += std::abs(d) <= sigma;
    m.Within2 += std::abs(d) <= 2 * sigma;
  }
  m2 /= v.size();
  m3 /= v.size();
  m4 /= v.size();
  m.Std = std::sqrt(m2);
  m.Skew = m3 / std::pow(m2, 1.5);
  m.ExcessKurtosis = m4 / (m2 * m2) - 3.0;
  m.Within1 /= v.size();
  m.Within2 /= v.size();
  return m;
}

} // namespace

TEST(ColonPhantom, DefaultAndPresetsMatchTheirDescription)
{
  const ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
  EXPECT_EQ(spec.Dimensions, (std::array<int, 3>{ { 80, 80, 100 } }));
  EXPECT_GE(spec.LumenRadius, 10.0);
  EXPECT_LE(spec.LumenRadius, 12.0);
  int full = 0, partial = 0;
  for (const ColonFold& f : spec.Folds)
  {
    EXPECT_GE(f.Height, 3.0);
    EXPECT_LE(f.Height, 6.0);
    (f.AngularExtent >= 1.0 ? full : partial)++;
    if (f.AngularExtent < 1.0)
    {
      EXPECT_NEAR(f.AngularExtent, 1.0 / 3.0, 1e-12);
    }
  }
  EXPECT_GE(full, 3);
  EXPECT_GE(partial, 1);
  int placements[3] = { 0, 0, 0 };
  for (const ColonPolyp& p : spec.Polyps)
  {
    EXPECT_GE(2 * p.Radius, 6.0);
    EXPECT_LE(2 * p.Radius, 10.0);
    placements[static_cast<int>(p.Placement)]++;
  }
  EXPECT_GE(placements[0], 1);
  EXPECT_GE(placements[1], 1);
  EXPECT_GE(placements[2], 1);

  // The colon enters through one face (z = 0) and leaves through another (z = max).
  const ColonPhantom phantom(spec);
  const ColonCenterline line = phantom.TrueCenterline();
  EXPECT_NEAR(line.Points.front().z(), 0.0, 1e-6);
  EXPECT_NEAR(line.Points.back().z(), 99.0, 1e-6);
  EXPECT_NEAR(line.ArcLength.back(), phantom.CenterlineLength(), 1e-9);
  EXPECT_GT(phantom.CenterlineLength(), 100.0); // curved, so longer than the 99 mm straight line

  const ColonPhantomSpec bench = ColonPhantomPresetSpec(ColonPhantomPreset::Benchmark);
  EXPECT_EQ(bench.Dimensions, (std::array<int, 3>{ { 512, 512, 400 } }));
  EXPECT_GE(bench.Folds.size(), 12u);
  EXPECT_GE(bench.Polyps.size(), 9u);
  EXPECT_NO_THROW(ColonPhantom{ bench });
}

TEST(ColonPhantom, WallPointsHaveZeroImplicitValueAndConsistentCoordinates)
{
  const ColonPhantom phantom(ColonPhantomPresetSpec(ColonPhantomPreset::Test));
  const ColonPhantomSpec& spec = phantom.Spec();
  const std::vector<ColonFeature> features = phantom.Features();
  double worstImplicit = 0.0, worstS = 0.0, worstPhi = 0.0;
  int checked = 0;
  for (double s = 2.0; s < phantom.CenterlineLength() - 2.0; s += 0.37)
  {
    for (int m = 0; m < 24; ++m)
    {
      const double phi = -Pi + (m + 0.5) * 2.0 * Pi / 24;
      const Eigen::Vector3d x = phantom.WallPoint(s, phi);
      bool inPolyp = false;
      for (const ColonFeature& f : features)
      {
        inPolyp = inPolyp || (f.Type == 2 && (x - f.Center).norm() < f.Radius + 0.1);
      }
      if (inPolyp)
      {
        continue;
      }
      const ColonWallQuery q = phantom.Query(x);
      worstImplicit = std::max(worstImplicit, std::abs(q.ImplicitValue));
      worstS = std::max(worstS, std::abs(q.ArcLength - s));
      worstPhi = std::max(worstPhi, std::abs(std::remainder(q.Angle - phi, 2 * Pi)));
      EXPECT_NEAR(q.WallRadius, phantom.WallRadius(s, phi), 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_LT(worstImplicit, 1e-6);
  EXPECT_LT(worstS, 1e-6);
  EXPECT_LT(worstPhi, 1e-6);

  // The fold crest is h in from the wall; a polyp's centre is on the wall.
  for (const ColonFold& f : spec.Folds)
  {
    EXPECT_NEAR(phantom.WallRadius(f.ArcLength, f.Angle), spec.LumenRadius - f.Height, 1e-12);
    EXPECT_NEAR(phantom.WallRadius(f.ArcLength - 0.5 * f.Width, f.Angle), spec.LumenRadius, 1e-12);
  }
  for (const ColonFeature& f : features)
  {
    if (f.Type == 2)
    {
      const ColonWallQuery q = phantom.Query(f.Center);
      EXPECT_NEAR(q.RadialDistance, q.WallRadius, 1e-6);
      EXPECT_NEAR(q.ImplicitValue, f.Radius, 1e-6); // the ball term: r - 0
    }
  }
}

TEST(ColonPhantom, FoldProfilesKeepHeightAndWidth)
{
  // Both profiles: crest s_k = s0 + w / 2 is h in from the wall, the fold spans [s0, s0 + w];
  // at s0 + w / 4 the raised cosine is h / 2 high, the half-sine h / sqrt(2). The raised
  // cosine leaves the wall with zero slope; the half-sine at pi h / w.
  for (ColonFoldProfile profile : { ColonFoldProfile::RaisedCosine, ColonFoldProfile::HalfSine })
  {
    ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
    spec.FoldProfile = profile;
    const ColonPhantom phantom(spec);
    const bool raised = profile == ColonFoldProfile::RaisedCosine;
    SCOPED_TRACE(raised ? "raised cosine" : "half-sine");
    const double r0 = spec.LumenRadius;
    int checked = 0;
    for (const ColonFold& f : spec.Folds)
    {
      const double h = f.Height, w = f.Width, s0 = f.ArcLength - 0.5 * w, phi = f.Angle;
      const double quarter = raised ? 0.5 * h : h / std::sqrt(2.0);
      EXPECT_NEAR(phantom.WallRadius(s0, phi), r0, 1e-12);
      EXPECT_NEAR(phantom.WallRadius(s0 + w, phi), r0, 1e-12);
      EXPECT_NEAR(phantom.WallRadius(s0 + 0.5 * w, phi), r0 - h, 1e-12);
      EXPECT_NEAR(phantom.WallRadius(s0 + 0.25 * w, phi), r0 - quarter, 1e-12);
      EXPECT_NEAR(phantom.WallRadius(s0 + 0.75 * w, phi), r0 - quarter, 1e-12);
      // One-sided slopes dR/ds at both bases (finite differences over 1e-5 mm).
      const double e = 1e-5;
      const double inside = (phantom.WallRadius(s0 + e, phi) - phantom.WallRadius(s0, phi)) / e;
      const double insideEnd =
        (phantom.WallRadius(s0 + w, phi) - phantom.WallRadius(s0 + w - e, phi)) / e;
      const double outside = (phantom.WallRadius(s0, phi) - phantom.WallRadius(s0 - e, phi)) / e;
      EXPECT_NEAR(outside, 0.0, 1e-9);
      if (raised)
      {
        EXPECT_NEAR(inside, 0.0, 1e-3);
        EXPECT_NEAR(insideEnd, 0.0, 1e-3);
      }
      else
      {
        EXPECT_NEAR(inside, -Pi * h / w, 1e-3);
        EXPECT_NEAR(insideEnd, Pi * h / w, 1e-3);
      }
      // The profile is monotonic from base to crest.
      double previous = r0;
      for (int m = 1; m <= 50; ++m)
      {
        const double radius = phantom.WallRadius(s0 + 0.5 * w * m / 50, phi);
        EXPECT_LT(radius, previous);
        previous = radius;
      }
      ++checked;
    }
    EXPECT_EQ(checked, 4);
    // The feature table's nominal geometry is the same for both profiles.
    for (const ColonFeature& f : phantom.Features())
    {
      if (f.Type == 1)
      {
        const ColonFold& fold = spec.Folds[f.Id - 1];
        EXPECT_EQ(f.Height, fold.Height);
        EXPECT_EQ(f.Width, fold.Width);
        EXPECT_NEAR(
          (f.Center - phantom.CenterlinePoint(fold.ArcLength)).norm(), r0 - fold.Height, 1e-9);
      }
    }
  }
}

TEST(ColonPhantom, ExactSignedDistanceMatchesBruteForce)
{
  // Points 0.02 to 0.5 mm either side of the wall along radial rays (up to 2 mm from the
  // boundary inside polyps), around the fold bases and the polyps (creases). Checked
  // against: DistanceToWall (a global search) for lumen points; for all points, boundary
  // points that the distance may not beat and should attain to 3e-3 mm: dense wall points
  // outside the polyps (0.04 mm over 1.2 mm around the point's own (s, phi), then 0.002 mm
  // around the best), each polyp sphere's nearest point where it bounds the lumen, and the
  // spheres' points inside the lumen every degree (every 0.004 mm around the nearest).
  for (ColonFoldProfile profile : { ColonFoldProfile::RaisedCosine, ColonFoldProfile::HalfSine })
  {
    ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
    spec.FoldProfile = profile;
    const ColonPhantom phantom(spec);
    SCOPED_TRACE(profile == ColonFoldProfile::RaisedCosine ? "raised cosine" : "half-sine");
    const std::vector<ColonFeature> features = phantom.Features();
    std::vector<Eigen::Vector3d> spherePoints;
    for (const ColonFeature& f : features)
    {
      if (f.Type != 2)
      {
        continue;
      }
      for (int i = 0; i <= 180; ++i)
      {
        const double theta = Pi * i / 180;
        const int around = std::max(1, static_cast<int>(std::lround(360 * std::sin(theta))));
        for (int j = 0; j < around; ++j)
        {
          const double psi = 2 * Pi * j / around;
          const Eigen::Vector3d p = f.Center +
            f.Radius *
              Eigen::Vector3d(
                std::sin(theta) * std::cos(psi), std::sin(theta) * std::sin(psi), std::cos(theta));
          if (phantom.Query(p).ImplicitValue <= 1e-9)
          {
            spherePoints.push_back(p);
          }
        }
      }
    }
    ASSERT_GT(spherePoints.size(), 10000u);
    const auto outsidePolyps = [&](const Eigen::Vector3d& p)
    {
      for (const ColonFeature& f : features)
      {
        if (f.Type == 2 && (p - f.Center).norm() < f.Radius)
        {
          return false;
        }
      }
      return true;
    };
    std::vector<double> positions;
    for (const ColonFold& f : spec.Folds)
    {
      for (double d : { -0.3, 0.2 })
      {
        positions.push_back(f.ArcLength - 0.5 * f.Width + d);
        positions.push_back(f.ArcLength + 0.5 * f.Width - d);
      }
    }
    for (const ColonPolyp& p : spec.Polyps)
    {
      for (double d : { -4.1, -3.2, 0.0, 3.7 })
      {
        positions.push_back(p.ArcLength + d);
      }
    }
    double worstLumen = 0.0, worstAttained = 0.0, slowest = 0.0;
    int lumenPoints = 0, points = 0, tissuePoints = 0;
    for (double s : positions)
    {
      const Frame frame = phantom.FrameAt(s);
      for (int m = 0; m < 8; ++m)
      {
        const double phi = -Pi + (m + 0.4) * 2.0 * Pi / 8;
        const Eigen::Vector3d e = std::cos(phi) * frame.Normal + std::sin(phi) * frame.Binormal;
        for (double t : { -0.5, -0.2, -0.02, 0.1, 0.3 })
        {
          SCOPED_TRACE("s = " + std::to_string(s) + ", phi = " + std::to_string(phi) +
            ", t = " + std::to_string(t));
          const Eigen::Vector3d x =
            phantom.CenterlinePoint(s) + (phantom.WallRadius(s, phi) + t) * e;
          const auto start = std::chrono::steady_clock::now();
          const double exact = phantom.ExactSignedDistance(x);
          slowest = std::max(slowest,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
          const bool tissue = phantom.ImplicitValue(x) > 0.0;
          EXPECT_EQ(exact > 0.0, tissue);
          const ColonWallQuery q = phantom.Query(x);
          double attained2 = 1e30, bestS = q.ArcLength, bestPhi = q.Angle;
          const auto wall = [&](double ss, double pp)
          {
            const Eigen::Vector3d w = phantom.WallPoint(ss, pp);
            const double d2 = (w - x).squaredNorm();
            if (d2 < attained2 && outsidePolyps(w))
            {
              attained2 = d2;
              bestS = ss;
              bestPhi = pp;
            }
          };
          for (int a = -30; a <= 30; ++a)
          {
            for (int b = -30; b <= 30; ++b)
            {
              wall(q.ArcLength + a * 0.04, q.Angle + b * 0.04 / 8.0);
            }
          }
          const double coarseS = bestS, coarsePhi = bestPhi;
          for (int a = -40; a <= 40; ++a)
          {
            for (int b = -40; b <= 40; ++b)
            {
              wall(coarseS + a * 0.002, coarsePhi + b * 0.002 / 8.0);
            }
          }
          for (const ColonFeature& f : features)
          {
            const Eigen::Vector3d foot = f.Center + f.Radius * (x - f.Center).normalized();
            if (f.Type == 2 && phantom.Query(foot).ImplicitValue <= 1e-9)
            {
              attained2 = std::min(attained2, (foot - x).squaredNorm());
            }
          }
          double sampled2 = 1e30;
          Eigen::Vector3d nearestSample = Eigen::Vector3d::Zero();
          for (const Eigen::Vector3d& p : spherePoints)
          {
            const double d2 = (p - x).squaredNorm();
            if (d2 < sampled2)
            {
              sampled2 = d2;
              nearestSample = p;
            }
          }
          const double coarseSampled2 = sampled2;
          if (sampled2 < attained2)
          {
            // Nearest on a sphere, off its foot: on a crease. Sample the sphere every 0.004 mm
            // around the nearest sample (they are 0.07 mm apart).
            for (const ColonFeature& f : features)
            {
              if (f.Type != 2 || std::abs((nearestSample - f.Center).norm() - f.Radius) > 1e-9)
              {
                continue;
              }
              const Eigen::Vector3d normal = (nearestSample - f.Center).normalized();
              const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
              for (int a = -25; a <= 25; ++a)
              {
                for (int b = -25; b <= 25; ++b)
                {
                  const Eigen::Vector3d p = f.Center +
                    f.Radius * (nearestSample - f.Center + 0.004 * (a * u + b * v)).normalized();
                  const double d2 = (p - x).squaredNorm();
                  if (d2 < sampled2 && phantom.Query(p).ImplicitValue <= 1e-9)
                  {
                    sampled2 = d2;
                  }
                }
              }
            }
          }
          const double attained = std::sqrt(std::min(attained2, sampled2));
          SCOPED_TRACE("exact " + std::to_string(exact) + ", attained " + std::to_string(attained) +
            ", sphere samples " + std::to_string(std::sqrt(sampled2)));
          EXPECT_LE(std::abs(exact), attained + 1e-6);
          EXPECT_LE(std::abs(exact), std::sqrt(coarseSampled2) + 1e-6);
          // The brute force's own resolution: its distance is V-shaped across a kink.
          EXPECT_GE(std::abs(exact), attained - 3e-3);
          worstAttained = std::max(worstAttained, attained - std::abs(exact));
          ++points;
          tissuePoints += tissue;
          if (!tissue)
          {
            // DistanceToWall's coarse grid (0.5 mm x 4 degrees) can miss the narrow second
            // basin beside a half-sine's kink: it may only be longer.
            const double global = phantom.DistanceToWall(x);
            EXPECT_LE(-exact, global + 1e-6);
            EXPECT_NEAR(-exact, global, profile == ColonFoldProfile::HalfSine ? 0.02 : 1e-4);
            worstLumen = std::max(worstLumen, std::abs(-exact - global));
            ++lumenPoints;
          }
        }
      }
    }
    std::printf("%s: %d points (%d in tissue): exact distance at most %.2e mm shorter than the "
                "brute force, off DistanceToWall by at most %.2e mm (%d lumen points); slowest "
                "call %.2e s\n",
      profile == ColonFoldProfile::RaisedCosine ? "raised cosine" : "half-sine", points,
      tissuePoints, worstAttained, worstLumen, lumenPoints, slowest);
    EXPECT_GT(points, 1000);
    EXPECT_GT(tissuePoints, 300);
    EXPECT_GT(lumenPoints, 500);
  }
}

TEST(ColonPhantom, SignedDistanceApproximatesTheDistanceToTheWall)
{
  // Lumen points at depths 0.3 to 1.2 mm below the wall along the radius, compared with the
  // true distance to the wall (ExactSignedDistance, checked against brute force above). The
  // estimate is first order: it sees the local wall only.
  // Points within 2 mm of a polyp are left out (there it exceeds the true distance), and for
  // the half-sine those within 2 mm of a fold's base too (it meets the wall at an angle);
  // the raised cosine is smooth there, so its bases are checked, as a class of their own.
  for (ColonFoldProfile profile : { ColonFoldProfile::HalfSine, ColonFoldProfile::RaisedCosine })
  {
    ColonPhantomSpec profiled = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
    profiled.FoldProfile = profile;
    const bool raised = profile == ColonFoldProfile::RaisedCosine;
    SCOPED_TRACE(raised ? "raised cosine" : "half-sine");
    const ColonPhantom phantom(profiled);
    const ColonPhantomSpec& spec = phantom.Spec();
    const std::vector<ColonFeature> features = phantom.Features();
    double worst = 0.0, worstFlat = 0.0, worstBase = 0.0;
    int checked = 0, bases = 0;
    for (double s = 3.0; s < phantom.CenterlineLength() - 3.0; s += 0.9)
    {
      bool nearBase = false, inFold = false;
      for (const ColonFold& f : spec.Folds)
      {
        const double fromBase = std::abs(s - f.ArcLength) - 0.5 * f.Width;
        nearBase = nearBase || std::abs(fromBase) < 2.0;
        inFold = inFold || fromBase < 0.0;
      }
      if (nearBase && !raised)
      {
        continue;
      }
      for (int m = 0; m < 12; ++m)
      {
        const double phi = -Pi + (m + 0.25) * 2.0 * Pi / 12;
        const Frame f = phantom.FrameAt(s);
        const Eigen::Vector3d e = std::cos(phi) * f.Normal + std::sin(phi) * f.Binormal;
        for (double depth : { 0.3, 0.6, 1.2 })
        {
          const Eigen::Vector3d x =
            phantom.CenterlinePoint(s) + (phantom.WallRadius(s, phi) - depth) * e;
          bool nearPolyp = false;
          for (const ColonFeature& feature : features)
          {
            nearPolyp = nearPolyp ||
              (feature.Type == 2 && (x - feature.Center).norm() < feature.Radius + 2.0);
          }
          if (nearPolyp)
          {
            continue;
          }
          const double truth = -phantom.ExactSignedDistance(x);
          const double error = std::abs(-phantom.SignedDistance(x) - truth) / truth;
          if (nearBase)
          {
            worstBase = std::max(worstBase, error);
            ++bases;
            continue;
          }
          worst = std::max(worst, error);
          if (!inFold)
          {
            worstFlat = std::max(worstFlat, error);
          }
          ++checked;
        }
      }
    }
    std::printf("%s: %d points: relative error of the signed distance at most %.4f (%.5f off "
                "folds); %d points within 2 mm of a fold's base: at most %.4f\n",
      raised ? "raised cosine" : "half-sine", checked, worst, worstFlat, bases, worstBase);
    EXPECT_GT(checked, 1000);
    EXPECT_LT(worstFlat, 0.002); // a cylinder: exact up to the centerline's curvature
    if (raised)
    {
      // Its flanks are steepest half-way up and its crest twice as curved as the half-sine's.
      EXPECT_LT(worst, 0.21);
      EXPECT_GT(bases, 300);
      EXPECT_LT(worstBase, 0.4);
    }
    else
    {
      EXPECT_LT(worst, 0.15);
    }
  }
}

TEST(ColonPhantom, HUStatisticsMatchTheSettings)
{
  const Volume v(ColonPhantomPresetSpec(ColonPhantomPreset::Test));
  const ColonPhantomSpec& spec = v.Spec();
  const double deep = 5.0 * spec.BlurSigma;
  std::vector<double> lumen, tissue, outside;
  const auto& d = spec.Dimensions;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        const Eigen::Vector3d x = v.Position(i, j, k);
        const ColonWallQuery q = v.Phantom.Query(x);
        const double hu = v.HU[v.Index(i, j, k)];
        if (q.BodyDistance < -deep)
        {
          outside.push_back(hu);
        }
        else if (q.BodyDistance > deep && q.SignedDistance < -deep)
        {
          lumen.push_back(hu);
        }
        else if (q.BodyDistance > deep && q.SignedDistance > deep)
        {
          tissue.push_back(hu);
        }
      }
    }
  }
  const double sigma = spec.NoiseSigma;
  const struct
  {
    const char* Name;
    const std::vector<double>& Values;
    double Expected;
  } regions[] = { { "lumen", lumen, spec.LumenAirHU }, { "tissue", tissue, spec.TissueHU },
    { "outside air", outside, spec.OutsideAirHU } };
  for (const auto& region : regions)
  {
    const Moments m = Statistics(region.Values, sigma);
    SCOPED_TRACE(region.Name);
    ASSERT_GT(m.Count, 10000u);
    EXPECT_NEAR(m.Mean, region.Expected, 3.0 * sigma / std::sqrt(double(m.Count)));
    EXPECT_NEAR(m.Std, sigma, 0.02 * sigma);
    // Gaussian shape: 68.3 % within one sigma, 95.4 % within two, no skew or heavy tails.
    EXPECT_NEAR(m.Within1, 0.6827, 0.01);
    EXPECT_NEAR(m.Within2, 0.9545, 0.005);
    EXPECT_LT(std::abs(m.Skew), 0.05);
    EXPECT_LT(std::abs(m.ExcessKurtosis), 0.1);
    std::printf("%-12s n = %7zu  mean %9.3f HU (expected %g +- %.3f)  std %.3f HU\n", region.Name,
      m.Count, m.Mean, region.Expected, 3.0 * sigma / std::sqrt(double(m.Count)), m.Std);
  }
  std::printf("default volume (%d x %d x %d) generated in %.3f s\n", d[0], d[1], d[2], v.Seconds);
#ifndef FOLDREMOVAL_SANITIZED // SanitizerBuild.h: sanitizer builds run several times slower
  EXPECT_LT(v.Seconds, 1.0);
#endif
}

TEST(ColonPhantom, MidValueCrossingLiesOnTheAnalyticWall)
{
  // Rays from the true centerline in its normal planes, through the trilinearly interpolated
  // noise-free volume: where HU crosses (air + tissue) / 2, the analytic wall must be (its
  // exact distance is the error). Three classes: the plain wall (1.5 mm clear of fold
  // footprints and polyps), the folds' interior, and everything, which includes the fold
  // bases and the creases where a polyp meets the wall: the interpolated image rounds those
  // off, by up to ~0.25 mm at a half-sine's C0 kink. The raised cosine is smooth at its
  // base, but its crest is twice as curved (h (2 pi / w)^2 / 2 = 1.2 / mm for 4 x 8 mm), and
  // the voxels round it off by up to ~0.22 mm.
  for (ColonFoldProfile profile : { ColonFoldProfile::HalfSine, ColonFoldProfile::RaisedCosine })
  {
    const bool raised = profile == ColonFoldProfile::RaisedCosine;
    for (ColonPhantomPreset preset : { ColonPhantomPreset::Test, ColonPhantomPreset::SharpBend })
    {
      ColonPhantomSpec profiled = NoiseFree(ColonPhantomPresetSpec(preset));
      profiled.FoldProfile = profile;
      const Volume v(profiled);
      const ColonPhantomSpec& spec = v.Spec();
      const std::vector<ColonFeature> features = v.Phantom.Features();
      const double level = MidValue(spec);
      double sum[3] = { 0, 0, 0 }, worst[3] = { 0, 0, 0 };
      int hits[3] = { 0, 0, 0 };
      for (double s = 1.0; s < v.Phantom.CenterlineLength() - 1.0; s += 0.7)
      {
        const Frame f = v.Phantom.FrameAt(s);
        const Eigen::Vector3d c = v.Phantom.CenterlinePoint(s);
        for (int m = 0; m < 16; ++m)
        {
          const double phi = -Pi + (m + 0.3) * 2.0 * Pi / 16;
          Eigen::Vector3d hit;
          if (!v.Crossing(c, std::cos(phi) * f.Normal + std::sin(phi) * f.Binormal, level, &hit))
          {
            continue; // leaves through an open end
          }
          const ColonWallQuery q = v.Phantom.Query(hit);
          bool nearKink = false, inFold = false;
          for (const ColonFold& fold : spec.Folds)
          {
            const double fromBase = std::abs(q.ArcLength - fold.ArcLength) - 0.5 * fold.Width;
            nearKink = nearKink || std::abs(fromBase) < 1.5;
            inFold = inFold || fromBase < 0.0;
          }
          for (const ColonFeature& feature : features)
          {
            nearKink = nearKink ||
              (feature.Type == 2 && (hit - feature.Center).norm() < feature.Radius + 1.5);
          }
          const double error = std::abs(v.Phantom.ExactSignedDistance(hit));
          const int cls[2] = { nearKink ? 2 : (inFold ? 1 : 0), 2 };
          for (int c2 = cls[0] == 2 ? 1 : 0; c2 < 2; ++c2)
          {
            sum[cls[c2]] += error;
            worst[cls[c2]] = std::max(worst[cls[c2]], error);
            ++hits[cls[c2]];
          }
        }
      }
      const char* names[3] = { "plain wall", "folds", "all" };
      for (int c2 = 0; c2 < 3; ++c2)
      {
        std::printf("%s, preset %d, %-10s: %4d crossings, distance to the analytic wall mean "
                    "%.4f max %.4f mm\n",
          raised ? "raised cosine" : "half-sine", static_cast<int>(preset), names[c2], hits[c2],
          sum[c2] / hits[c2], worst[c2]);
      }
      EXPECT_GT(hits[0], 500);
      EXPECT_GT(hits[1], 200);
      EXPECT_GT(hits[2], 1500);
      EXPECT_LT(sum[0] / hits[0], 0.02);
      EXPECT_LT(worst[0], 0.06);
      EXPECT_LT(sum[1] / hits[1], 0.05);
      EXPECT_LT(sum[2] / hits[2], 0.03);
      if (raised)
      {
        EXPECT_LT(worst[1], 0.25);
        EXPECT_LT(worst[2], 0.25);
      }
      else
      {
        EXPECT_LT(worst[1], 0.15);
        EXPECT_LT(worst[2], 0.3); // 0.35 when measured with the (overestimating) SignedDistance
      }
    }
  }
}

TEST(ColonPhantom, TrueCenterlineIsOnTheLumensAxis)
{
  for (ColonPhantomPreset preset : { ColonPhantomPreset::Test, ColonPhantomPreset::SharpBend })
  {
    const Volume v(NoiseFree(ColonPhantomPresetSpec(preset)));
    const ColonPhantomSpec& spec = v.Spec();
    const double level = MidValue(spec);
    const ColonCenterline line = v.Phantom.TrueCenterline();
    int sections = 0;
    double worstSpread = 0.0, worstMean = 0.0;
    for (std::size_t n = 0; n < line.Points.size(); ++n)
    {
      const double s = line.ArcLength[n];
      // Away from the open ends, folds and polyps the lumen is round with radius R0.
      if (s < 2.0 * spec.LumenRadius || s > v.Phantom.CenterlineLength() - 2.0 * spec.LumenRadius ||
        !ClearOfFeatures(spec, s, 2.0))
      {
        continue;
      }
      const Frame& f = line.Frames[n];
      double lo = 1e9, hi = -1e9, mean = 0.0;
      for (int m = 0; m < 8; ++m)
      {
        const double phi = m * Pi / 4;
        Eigen::Vector3d hit;
        ASSERT_TRUE(v.Crossing(
          line.Points[n], std::cos(phi) * f.Normal + std::sin(phi) * f.Binormal, level, &hit));
        const double r = (hit - line.Points[n]).norm();
        lo = std::min(lo, r);
        hi = std::max(hi, r);
        mean += r / 8;
      }
      worstSpread = std::max(worstSpread, hi - lo);
      worstMean = std::max(worstMean, std::abs(mean - spec.LumenRadius));
      ++sections;
    }
    std::printf("preset %d: %d cross-sections, wall distances spread at most %.4f mm, mean off "
                "R0 by at most %.4f mm\n",
      static_cast<int>(preset), sections, worstSpread, worstMean);
    EXPECT_GT(sections, 10);
    EXPECT_LT(worstSpread, 0.1);
    EXPECT_LT(worstMean, 0.05);
  }
}

TEST(ColonPhantom, TrueCenterlineSamplesAndRadius)
{
  const ColonPhantom phantom(ColonPhantomPresetSpec(ColonPhantomPreset::Test));
  const ColonPhantomSpec& spec = phantom.Spec();
  const ColonCenterline line = phantom.TrueCenterline();
  ASSERT_GT(line.Points.size(), 100u);
  for (std::size_t n = 1; n < line.Points.size(); ++n)
  {
    const double ds = line.ArcLength[n] - line.ArcLength[n - 1];
    EXPECT_GT(ds, 0.0);
    EXPECT_LE(ds, spec.CenterlineStep + 1e-9);
    // Chords match arc length to well under a micrometre at this curvature.
    EXPECT_NEAR((line.Points[n] - line.Points[n - 1]).norm(), ds, 1e-4);
    EXPECT_NEAR(line.Frames[n].Tangent.dot(line.Frames[n].Normal), 0.0, 1e-9);
  }
  // The radius is the distance to the nearest wall point: compare with a brute-force minimum
  // over a dense grid of wall points (0.1 mm x 1 degree) and the polyps' spheres.
  const std::vector<ColonFeature> features = phantom.Features();
  for (std::size_t n = 0; n < line.Points.size(); n += 11)
  {
    const Eigen::Vector3d& c = line.Points[n];
    double brute = 1e30;
    for (const ColonFeature& f : features)
    {
      if (f.Type == 2)
      {
        brute = std::min(brute, (c - f.Center).norm() - f.Radius);
      }
    }
    for (double s = line.ArcLength[n] - 18.0; s <= line.ArcLength[n] + 18.0; s += 0.1)
    {
      for (int m = 0; m < 360; ++m)
      {
        brute = std::min(brute, (c - phantom.WallPoint(s, m * Pi / 180)).norm());
      }
    }
    EXPECT_NEAR(line.Radius[n], brute, 0.01) << "at s = " << line.ArcLength[n];
    EXPECT_LE(line.Radius[n], spec.LumenRadius + 1e-9);
  }
  // R0 - h at a full fold's crest, and R - r where a polyp sits on the crest.
  for (const ColonFeature& f : phantom.Features())
  {
    const std::size_t n = static_cast<std::size_t>(std::lround(f.ArcLength / spec.CenterlineStep));
    if (f.Type == 1 && f.AngularExtent >= 1.0)
    {
      bool polypHere = false;
      for (const ColonPolyp& p : spec.Polyps)
      {
        polypHere = polypHere || std::abs(p.ArcLength - f.ArcLength) < f.Width;
      }
      if (!polypHere)
      {
        EXPECT_NEAR(line.Radius[n], spec.LumenRadius - f.Height, 0.02);
      }
    }
    if (f.Type == 2 && f.Placement == static_cast<int>(PolypPlacement::FoldCrest))
    {
      EXPECT_NEAR(line.Radius[n], phantom.WallRadius(f.ArcLength, f.Angle) - f.Radius, 0.02);
    }
  }
}

TEST(ColonPhantom, SameSeedSameVolumeDifferentSeedDifferentVolume)
{
  ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
  spec.NumberOfThreads = 2;
  const Volume a(spec);
  spec.NumberOfThreads = 1;
  const Volume b(spec); // same seed, other thread count
  EXPECT_EQ(std::memcmp(a.HU.data(), b.HU.data(), a.HU.size() * sizeof(float)), 0);
  EXPECT_EQ(a.Id, b.Id);
  EXPECT_EQ(a.Type, b.Type);

  spec.RandomSeed = 2;
  const Volume c(spec);
  std::size_t differ = 0;
  for (std::size_t n = 0; n < a.HU.size(); ++n)
  {
    differ += a.HU[n] != c.HU[n];
  }
  EXPECT_GT(double(differ) / a.HU.size(), 0.99);
  EXPECT_EQ(a.Id, c.Id); // labels do not depend on the noise
}

TEST(ColonPhantom, LabelsAtKnownPositions)
{
  const Volume v(ColonPhantomPresetSpec(ColonPhantomPreset::Test));
  const ColonPhantomSpec& spec = v.Spec();
  const std::vector<ColonFeature> features = v.Phantom.Features();
  const int folds = static_cast<int>(spec.Folds.size());
  ASSERT_EQ(features.size(), 1 + spec.Folds.size() + spec.Polyps.size());

  for (const ColonFeature& f : features)
  {
    SCOPED_TRACE(f.Description);
    if (f.Type == 2)
    {
      // The polyp's centre and its apex (r in from the wall, towards the centerline).
      const std::size_t centre = v.Nearest(f.Center);
      EXPECT_EQ(v.Id[centre], f.Id);
      EXPECT_EQ(v.Type[centre], 2);
      const Eigen::Vector3d axis = v.Phantom.Query(f.Center).CenterlinePoint;
      const Eigen::Vector3d apex = f.Center + 0.9 * f.Radius * (axis - f.Center).normalized();
      EXPECT_EQ(v.Id[v.Nearest(apex)], f.Id);
    }
    if (f.Type == 1)
    {
      // Half-way up the flank (away from polyps), at the fold's angular centre or opposite
      // polyps on full rings.
      double phi = f.Angle;
      if (f.AngularExtent >= 1.0)
      {
        phi = f.Angle + Pi / 4;
      }
      const Eigen::Vector3d flank = v.Phantom.WallPoint(f.ArcLength + 0.25 * f.Width, phi);
      EXPECT_EQ(v.Id[v.Nearest(flank)], f.Id);
      EXPECT_EQ(v.Type[v.Nearest(flank)], 1);
      if (f.AngularExtent < 1.0)
      {
        // Opposite a partial fold the wall is plain wall.
        const Eigen::Vector3d across = v.Phantom.WallPoint(f.ArcLength, f.Angle + Pi);
        EXPECT_EQ(v.Id[v.Nearest(across)], 0);
        EXPECT_NEAR(v.Phantom.WallRadius(f.ArcLength, f.Angle + Pi), spec.LumenRadius, 1e-12);
      }
    }
  }
  // Between folds 1 and 2, opposite the wall polyp: wall.
  const double between = 0.5 * (spec.Folds[0].ArcLength + spec.Folds[1].ArcLength);
  EXPECT_EQ(v.Id[v.Nearest(v.Phantom.WallPoint(between, -Pi / 2))], 0);
  // The centerline and tissue far from the wall: 0.
  EXPECT_EQ(v.Id[v.Nearest(v.Phantom.CenterlinePoint(spec.Folds[0].ArcLength))], 0);

  // Every voxel's label agrees with its position: polyp labels within r + 1 voxel of the
  // centre, fold labels within the fold's s-range; every voxel within r of a polyp centre is
  // labelled with it.
  const double voxel = std::max({ spec.Spacing[0], spec.Spacing[1], spec.Spacing[2] });
  std::vector<std::size_t> count(features.size(), 0);
  const auto& d = spec.Dimensions;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        const std::size_t n = v.Index(i, j, k);
        const int id = v.Id[n];
        ASSERT_GE(id, 0);
        ASSERT_LT(id, static_cast<int>(features.size()));
        ASSERT_EQ(v.Type[n], features[id].Type);
        ++count[id];
        const Eigen::Vector3d x = v.Position(i, j, k);
        for (const ColonFeature& f : features)
        {
          if (f.Type == 2 && (x - f.Center).norm() <= f.Radius)
          {
            ASSERT_EQ(id, f.Id);
          }
        }
        if (id > 0 && id <= folds)
        {
          const ColonWallQuery q = v.Phantom.Query(x);
          ASSERT_LE(std::abs(q.ArcLength - spec.Folds[id - 1].ArcLength),
            0.5 * spec.Folds[id - 1].Width + 1e-9);
          ASSERT_LE(std::abs(q.SignedDistance), spec.LabelBand + 1e-9);
        }
        if (id > folds)
        {
          ASSERT_LE((x - features[id].Center).norm(), features[id].Radius + voxel + 1e-9);
        }
      }
    }
  }
  for (const ColonFeature& f : features)
  {
    EXPECT_GT(count[f.Id], 100u) << f.Description;
  }
}

TEST(ColonPhantom, PartialFoldsPresetIsTheTestVolumeWithThreePartialFolds)
{
  const ColonPhantomSpec test = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
  const ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::PartialFolds);
  EXPECT_EQ(spec.Dimensions, test.Dimensions);
  EXPECT_EQ(spec.Spacing, test.Spacing);
  EXPECT_EQ(spec.Shape, ColonPathShape::SCurve);
  EXPECT_EQ(spec.LumenRadius, 11.0);
  // Folds where the Test preset has them; the 1st a full ring, the others a third of the
  // circumference at 0, -90 and -150 degrees.
  ASSERT_EQ(spec.Folds.size(), 4u);
  const double extents[4] = { 1.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0 };
  const double angles[4] = { 0.0, 0.0, -0.5 * Pi, -5.0 * Pi / 6.0 };
  for (int k = 0; k < 4; ++k)
  {
    EXPECT_DOUBLE_EQ(spec.Folds[k].ArcLength, test.Folds[k].ArcLength);
    EXPECT_DOUBLE_EQ(spec.Folds[k].AngularExtent, extents[k]);
    EXPECT_NEAR(spec.Folds[k].Angle, angles[k], 1e-12);
  }
  // Polyps on the wall between folds 1 and 2 (at -90 degrees), on fold 3's crest and on fold
  // 4's side, at the partial folds' angular centres.
  ASSERT_EQ(spec.Polyps.size(), 3u);
  EXPECT_NEAR(spec.Polyps[0].Angle, -0.5 * Pi, 1e-12);
  EXPECT_EQ(spec.Polyps[0].Placement, PolypPlacement::Wall);
  EXPECT_EQ(spec.Polyps[1].Placement, PolypPlacement::FoldCrest);
  EXPECT_EQ(spec.Polyps[2].Placement, PolypPlacement::FoldSide);
  EXPECT_DOUBLE_EQ(spec.Polyps[1].ArcLength, spec.Folds[2].ArcLength);
  EXPECT_NEAR(spec.Polyps[1].Angle, angles[2], 1e-12);
  EXPECT_DOUBLE_EQ(spec.Polyps[2].ArcLength, spec.Folds[3].ArcLength - 0.25 * spec.Folds[3].Width);
  EXPECT_NEAR(spec.Polyps[2].Angle, angles[3], 1e-12);
  for (const ColonPolyp& p : spec.Polyps)
  {
    EXPECT_EQ(p.Radius, 4.0);
  }
}

TEST(ColonPhantom, PartialFoldsPresetFeaturesAndLabels)
{
  const Volume v(NoiseFree(ColonPhantomPresetSpec(ColonPhantomPreset::PartialFolds)));
  const std::vector<ColonFeature> features = v.Phantom.Features();
  ASSERT_EQ(features.size(), 8u);
  // The feature table: each polyp's placement and the fold it sits on.
  const int placement[3] = { 0, 1, 2 }, host[3] = { 0, 3, 4 };
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_EQ(features[5 + k].Placement, placement[k]);
    EXPECT_EQ(features[5 + k].HostId, host[k]);
  }
  EXPECT_EQ(features[6].Description, "polyp on the crest of fold 3");
  EXPECT_EQ(features[7].Description, "polyp on the side of fold 4");
  EXPECT_EQ(features[2].Description, "partial fold (0.3333 of the circumference)");
  // A partial fold labels the wall within its angular range (pi e on either side of its
  // centre) and not beyond; opposite it the wall is plain wall at R0.
  for (int id = 2; id <= 4; ++id)
  {
    const ColonFeature& f = features[id];
    SCOPED_TRACE(f.Description + " " + std::to_string(id));
    const double flank = f.ArcLength + 0.25 * f.Width, halfRange = Pi * f.AngularExtent;
    for (double side : { -1.0, 1.0 }) // on the taper, clear of the polyps at the centre
    {
      EXPECT_EQ(v.Id[v.Nearest(v.Phantom.WallPoint(flank, f.Angle + side * 0.8 * halfRange))], id);
      EXPECT_EQ(v.Id[v.Nearest(v.Phantom.WallPoint(flank, f.Angle + side * 1.2 * halfRange))], 0);
    }
    EXPECT_EQ(v.Id[v.Nearest(v.Phantom.WallPoint(f.ArcLength, f.Angle + Pi))], 0);
    EXPECT_DOUBLE_EQ(v.Phantom.WallRadius(f.ArcLength, f.Angle + Pi), 11.0);
    EXPECT_DOUBLE_EQ(v.Phantom.WallRadius(f.ArcLength, f.Angle), 7.0);
  }
  // The full ring labels the wall all around; each polyp labels its centre and its apex.
  for (double phi : { 0.0, 0.5 * Pi, Pi, 1.5 * Pi })
  {
    EXPECT_EQ(v.Id[v.Nearest(v.Phantom.WallPoint(features[1].ArcLength, phi))], 1);
  }
  for (int id = 5; id <= 7; ++id)
  {
    const ColonFeature& f = features[id];
    const Eigen::Vector3d axis = v.Phantom.Query(f.Center).CenterlinePoint;
    EXPECT_EQ(v.Id[v.Nearest(f.Center)], id);
    EXPECT_EQ(v.Id[v.Nearest(f.Center + 0.9 * f.Radius * (axis - f.Center).normalized())], id);
  }
}

TEST(ColonPhantom, SharpBendPresetBendsWithTwiceTheLumenRadius)
{
  const ColonPhantom phantom(ColonPhantomPresetSpec(ColonPhantomPreset::SharpBend));
  const double r0 = phantom.Spec().LumenRadius;
  EXPECT_NEAR(phantom.MinimumBendRadius(), 2.0 * r0, 0.02 * r0);
  // From the sampled centerline: radius of the circle through three consecutive samples.
  const ColonCenterline line = phantom.TrueCenterline();
  double smallest = 1e30;
  for (std::size_t n = 1; n + 1 < line.Points.size(); ++n)
  {
    const Eigen::Vector3d a = line.Points[n - 1], b = line.Points[n], c = line.Points[n + 1];
    const double area2 = (b - a).cross(c - a).norm();
    if (area2 > 1e-12)
    {
      smallest =
        std::min(smallest, (b - a).norm() * (c - b).norm() * (c - a).norm() / (2.0 * area2));
    }
  }
  EXPECT_NEAR(smallest, 2.0 * r0, 0.03 * r0);
  // In through z = low, out through x = high.
  const auto& s = phantom.Spec();
  EXPECT_NEAR(line.Points.front().z(), s.Origin[2], 1e-6);
  EXPECT_NEAR(line.Points.back().x(), s.Origin[0] + (s.Dimensions[0] - 1) * s.Spacing[0], 1e-6);
  // A full-ring fold lies inside the bend.
  bool foldInBend = false;
  for (const ColonFold& f : s.Folds)
  {
    const Eigen::Vector3d t0 = phantom.FrameAt(f.ArcLength - 0.5 * f.Width).Tangent;
    const Eigen::Vector3d t1 = phantom.FrameAt(f.ArcLength + 0.5 * f.Width).Tangent;
    foldInBend = foldInBend || (f.AngularExtent >= 1.0 && t0.dot(t1) < std::cos(0.3));
  }
  EXPECT_TRUE(foldInBend);
}

TEST(ColonPhantom, AbortStopsGeneration)
{
  const ColonPhantom phantom(ColonPhantomPresetSpec(ColonPhantomPreset::Test));
  std::vector<float> hu(phantom.NumberOfVoxels());
  int calls = 0;
  EXPECT_FALSE(phantom.GenerateVolume(hu.data(), nullptr, nullptr,
    [&](double fraction)
    {
      EXPECT_GE(fraction, 0.0);
      EXPECT_LE(fraction, 1.0);
      return ++calls < 5;
    }));
  EXPECT_EQ(calls, 5);
  double last = 0.0;
  EXPECT_TRUE(phantom.GenerateVolume(hu.data(), nullptr, nullptr,
    [&](double fraction)
    {
      EXPECT_GE(fraction, last);
      last = fraction;
      return true;
    }));
  EXPECT_GT(last, 0.5);
}

// A parallel run generates one z-slab per process; joined, they must be the serial volume
// bit for bit (noise included), for both body axes (z: Test, y: Sharp bend).
TEST(ColonPhantom, SlabsJoinIntoTheVolume)
{
  for (const ColonPhantomPreset preset :
    { ColonPhantomPreset::Test, ColonPhantomPreset::SharpBend })
  {
    const ColonPhantom phantom(ColonPhantomPresetSpec(preset));
    const ColonPhantomSpec& spec = phantom.Spec();
    const int nz = spec.Dimensions[2];
    const std::size_t slice = std::size_t(spec.Dimensions[0]) * spec.Dimensions[1];
    std::vector<float> hu(phantom.NumberOfVoxels());
    std::vector<int> id(hu.size()), type(hu.size());
    ASSERT_TRUE(phantom.GenerateVolume(hu.data(), id.data(), type.data()));

    std::vector<float> slabHU(hu.size(), 0.0f);
    std::vector<int> slabId(hu.size(), -1), slabType(hu.size(), -1);
    const int first[] = { 0, 7, nz - 1 }, count[] = { 7, nz - 8, 1 };
    for (int s = 0; s < 3; ++s)
    {
      const std::size_t offset = std::size_t(first[s]) * slice;
      ASSERT_TRUE(phantom.GenerateSlices(first[s], count[s], slabHU.data() + offset,
        slabId.data() + offset, slabType.data() + offset));
    }
    EXPECT_EQ(0, std::memcmp(hu.data(), slabHU.data(), hu.size() * sizeof(float)));
    EXPECT_EQ(id, slabId);
    EXPECT_EQ(type, slabType);
    EXPECT_GT(std::count(id.begin(), id.end(), 0), 0);
    EXPECT_GT(
      *std::max_element(hu.begin(), hu.end()) - *std::min_element(hu.begin(), hu.end()), 500.0f);

    EXPECT_THROW(
      phantom.GenerateSlices(-1, 2, slabHU.data(), nullptr, nullptr), std::invalid_argument);
    EXPECT_THROW(
      phantom.GenerateSlices(nz - 4, 5, slabHU.data(), nullptr, nullptr), std::invalid_argument);
    EXPECT_THROW(
      phantom.GenerateSlices(0, 0, slabHU.data(), nullptr, nullptr), std::invalid_argument);
    EXPECT_THROW(phantom.GenerateSlices(0, 1, nullptr, nullptr, nullptr), std::invalid_argument);
  }
}

TEST(ColonPhantom, InvalidSpecsThrow)
{
  const ColonPhantomSpec good = ColonPhantomPresetSpec(ColonPhantomPreset::Test);
  ASSERT_NO_THROW(ColonPhantom{ good });
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  const struct
  {
    std::function<void(ColonPhantomSpec&)> Change;
    const char* Fragment;
  } cases[] = {
    { [](ColonPhantomSpec& s) { s.Dimensions[0] = 0; }, "zero-size volume" },
    { [](ColonPhantomSpec& s) { s.Dimensions[2] = -5; }, "zero-size volume" },
    { [](ColonPhantomSpec& s) {
       s.Dimensions = { { 4, 80, 100 } };
     },
      "too small" },
    { [](ColonPhantomSpec& s) { s.Spacing[1] = 0.0; }, "Spacing must be positive" },
    { [](ColonPhantomSpec& s) { s.Spacing[2] = -1.0; }, "Spacing must be positive" },
    { [=](ColonPhantomSpec& s) { s.Spacing[0] = nan; }, "Spacing must be positive" },
    { [=](ColonPhantomSpec& s) { s.Origin[1] = inf; }, "Origin must be finite" },
    { [](ColonPhantomSpec& s) {
       s.Dimensions = { { 2000, 2000, 1000 } };
     },
      "voxels, more than the limit" },
    { [](ColonPhantomSpec& s) { s.LumenRadius = 0.0; }, "LumenRadius must be positive" },
    { [](ColonPhantomSpec& s) { s.LumenRadius = 26.0; }, "too big for the volume" },
    { [](ColonPhantomSpec& s)
      {
        s.Dimensions = { { 30, 30, 100 } };
        s.Folds.clear();
        s.Polyps.clear();
      },
      "too big for the volume" },
    { [](ColonPhantomSpec& s) { s.Polyps[0].Radius = 0.0; }, "radius must be positive" },
    { [](ColonPhantomSpec& s) { s.Polyps[1].Radius = -2.0; }, "radius must be positive" },
    { [](ColonPhantomSpec& s) { s.Polyps[0].Radius = 6.0; }, "not below half of LumenRadius" },
    { [](ColonPhantomSpec& s) { s.Folds[0].Height = 11.0; }, "not below LumenRadius" },
    { [](ColonPhantomSpec& s) { s.Folds[0].Height = 0.0; }, "height must be positive" },
    { [](ColonPhantomSpec& s) { s.Folds[0].Width = -1.0; }, "width must be positive" },
    { [](ColonPhantomSpec& s) { s.Folds[1].AngularExtent = 1.5; }, "angular extent" },
    { [=](ColonPhantomSpec& s) { s.Folds[1].Angle = nan; }, "non-finite" },
    { [=](ColonPhantomSpec& s) { s.Polyps[2].ArcLength = inf; }, "non-finite" },
    { [=](ColonPhantomSpec& s) { s.TissueHU = nan; }, "HU values must be finite" },
    { [](ColonPhantomSpec& s) { s.NoiseSigma = -1.0; }, "NoiseSigma" },
    { [](ColonPhantomSpec& s) { s.BlurSigma = -0.1; }, "BlurSigma" },
    { [](ColonPhantomSpec& s)
      {
        s.Spacing = { { 4.5, 4.5, 4.5 } };
        s.Dimensions = { { 20, 20, 25 } };
      },
      "coarser than" },
    { [](ColonPhantomSpec& s) { s.Folds[0].ArcLength = 1.0; }, "outside the colon" },
    { [](ColonPhantomSpec& s)
      {
        s.Folds[1].ArcLength = s.Folds[0].ArcLength + 4.0;
        s.Folds[1].AngularExtent = 1.0;
      },
      "overlap" },
    { [](ColonPhantomSpec& s) { s.Polyps[0].ArcLength = -10.0; }, "outside the colon" },
    { [](ColonPhantomSpec& s) { s.Polyps[0].ArcLength = s.Folds[0].ArcLength; },
      "declared on the wall" },
    { [](ColonPhantomSpec& s) { s.Polyps[1].ArcLength += 3.5; }, "crest" },
    { [](ColonPhantomSpec& s) { s.Polyps[2].ArcLength = s.Folds[3].ArcLength; }, "side" },
    { [](ColonPhantomSpec& s)
      {
        s.Polyps[1].Angle = s.Polyps[2].Angle;
        s.Polyps[1].ArcLength = s.Folds[3].ArcLength;
      },
      "overlap" },
    { [](ColonPhantomSpec& s) { s.NumberOfThreads = -1; }, "NumberOfThreads" },
    { [](ColonPhantomSpec& s) { s.FoldProfile = static_cast<ColonFoldProfile>(2); },
      "unknown fold profile" },
  };
  for (const auto& c : cases)
  {
    ColonPhantomSpec spec = good;
    c.Change(spec);
    SCOPED_TRACE(c.Fragment);
    ExpectInvalidArgument([&] { ColonPhantom phantom(spec); }, c.Fragment);
  }

  // The layout rejects what does not fit.
  ColonPhantomSpec spec = good;
  ColonFeatureLayout layout;
  layout.NumberOfFolds = 20;
  EXPECT_THROW(LayOutColonFeatures(spec, layout), std::invalid_argument);
  layout = ColonFeatureLayout();
  layout.PolypRadius = -1.0;
  EXPECT_THROW(LayOutColonFeatures(spec, layout), std::invalid_argument);
  layout = ColonFeatureLayout();
  layout.PartialFoldIndices = { 1, 4 }; // 4 folds: 0 to 3
  ExpectInvalidArgument(
    [&] { LayOutColonFeatures(spec, layout); }, "PartialFoldIndices has fold 4");
  layout = ColonFeatureLayout();
  layout.NumberOfFolds = 0;
  ASSERT_NO_THROW(LayOutColonFeatures(spec, layout));
  EXPECT_TRUE(spec.Folds.empty());
  EXPECT_EQ(spec.Polyps.size(), 1u);
}
