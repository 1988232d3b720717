#include "ColonPhantom.h"
#include "TestHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

using namespace foldremoval;
using foldremoval::testhelpers::ExpectInvalidArgument;

namespace
{

constexpr double Pi = 3.14159265358979323846;

const ColonPhantomSpec& WholeColon()
{
  static const ColonPhantomSpec spec = ColonPhantomPresetSpec(ColonPhantomPreset::WholeColon);
  return spec;
}

/// The lumen point at (s, phi) a distance `in` inside the wall (towards the centerline), or
/// outside it for a negative `in`.
Eigen::Vector3d Inside(const ColonPhantom& p, double s, double phi, double in)
{
  const Eigen::Vector3d c = p.CenterlinePoint(s);
  const Eigen::Vector3d w = p.WallPoint(s, phi);
  return w + in * (c - w).normalized();
}

} // namespace

// The preset's size and features: about 1.5 m of colon in 512 x 512 x 600 voxels of 0.7 x 0.7
// x 1 mm, 60 or more folds, most of them partial (a third of the circumference), polyps on the
// wall and on folds' crests and sides, the caecum and ascending colon wider than the rest.
TEST(ColonPhantomWholeColon, PresetIsAWholeColonWithMostlyPartialFolds)
{
  const ColonPhantomSpec& spec = WholeColon();
  EXPECT_EQ(spec.Dimensions, (std::array<int, 3>{ { 512, 512, 600 } }));
  EXPECT_EQ(spec.Spacing, (std::array<double, 3>{ { 0.7, 0.7, 1.0 } }));
  const ColonPhantom phantom(spec);
  const double length = phantom.CenterlineLength();
  int partial = 0;
  for (const ColonFold& f : spec.Folds)
  {
    partial += f.AngularExtent < 1.0 ? 1 : 0;
    if (f.AngularExtent < 1.0)
    {
      EXPECT_NEAR(f.AngularExtent, 1.0 / 3.0, 1e-12);
    }
  }
  int placements[3] = { 0, 0, 0 };
  for (const ColonPolyp& p : spec.Polyps)
  {
    ++placements[static_cast<int>(p.Placement)];
  }
  std::printf("whole colon: centerline %.1f mm inside the volume, %zu folds (%d partial), %zu "
              "polyps (%d wall, %d crest, %d side), smallest bend radius %.1f mm\n",
    length, spec.Folds.size(), partial, spec.Polyps.size(), placements[0], placements[1],
    placements[2], phantom.MinimumBendRadius());
  EXPECT_GT(length, 1400.0);
  EXPECT_LT(length, 1600.0);
  EXPECT_GE(spec.Folds.size(), 60u);
  EXPECT_GT(partial, static_cast<int>(spec.Folds.size()) / 2);
  EXPECT_GE(placements[0], 3);
  EXPECT_GE(placements[1], 3);
  EXPECT_GE(placements[2], 3);
  // The flexures are sharp bends: a radius of curvature under three lumen radii.
  EXPECT_LT(phantom.MinimumBendRadius(), 3.0 * 12.0);
  // Wider at the caecum and ascending colon (the last fifth) than along the sigmoid.
  EXPECT_NEAR(phantom.LumenRadiusAt(length - 10.0), 22.0, 1e-9);
  EXPECT_NEAR(phantom.LumenRadiusAt(0.80 * length), 18.0, 1e-9);
  EXPECT_NEAR(phantom.LumenRadiusAt(0.20 * length), 12.0, 1e-9);
  EXPECT_NEAR(phantom.LumenRadiusAt(5.0), 16.0, 1e-9);
}

// The tube never touches itself: wherever two parts of the colon lie farther apart along it
// than a quarter turn around both, their walls with 3 mm of tissue each stay apart; and the
// wall with that tissue stays inside the volume (but for the lower z face, where the rectum
// and the caecum pass through) with a margin. Sampled every 2 mm along and 10 degrees around.
TEST(ColonPhantomWholeColon, TubeNeverTouchesItselfAndStaysInsideTheBox)
{
  const ColonPhantom phantom(WholeColon());
  const double length = phantom.CenterlineLength();
  const ColonPhantomSpec& spec = phantom.Spec();
  std::vector<double> s;
  std::vector<Eigen::Vector3d> c;
  std::vector<double> r;
  for (double t = 0.0; t <= length; t += 2.0)
  {
    s.push_back(t);
    c.push_back(phantom.CenterlinePoint(t));
    r.push_back(phantom.LumenRadiusAt(t));
  }
  const double tissue = 3.0;
  double clearance = std::numeric_limits<double>::infinity(), atA = 0.0, atB = 0.0;
  for (std::size_t a = 0; a < s.size(); ++a)
  {
    for (std::size_t b = a + 1; b < s.size(); ++b)
    {
      const double both = r[a] + r[b] + 2.0 * tissue;
      if (s[b] - s[a] < 0.5 * Pi * both)
      {
        continue;
      }
      const double gap = (c[a] - c[b]).norm() - both;
      if (gap < clearance)
      {
        clearance = gap;
        atA = s[a];
        atB = s[b];
      }
    }
  }
  std::printf("whole colon: the closest approach of two parts of the tube (walls with %.0f mm of "
              "tissue each) leaves %.1f mm, at s = %.0f and %.0f mm\n",
    tissue, clearance, atA, atB);
  EXPECT_GT(clearance, 5.0);

  Eigen::Vector3d low, high;
  for (int a = 0; a < 3; ++a)
  {
    low[a] = spec.Origin[a];
    high[a] = spec.Origin[a] + (spec.Dimensions[a] - 1) * spec.Spacing[a];
  }
  double margin = std::numeric_limits<double>::infinity();
  for (double t = 0.0; t <= length; t += 2.0)
  {
    for (int m = 0; m < 36; ++m)
    {
      const double phi = 2.0 * Pi * m / 36;
      const Eigen::Vector3d p = Inside(phantom, t, phi, -tissue);
      margin = std::min({ margin, p.x() - low.x(), high.x() - p.x(), p.y() - low.y(),
        high.y() - p.y(), high.z() - p.z() });
      // The lower z face only where the colon enters and leaves.
      if (t > 40.0 && t < length - 40.0)
      {
        margin = std::min(margin, p.z() - low.z());
      }
    }
  }
  std::printf("whole colon: the wall with its tissue stays %.1f mm inside the volume\n", margin);
  EXPECT_GT(margin, 10.0);
}

// A few HU values at known points of the noise-free preset, from CleanHU and from generated
// slices through the flexures, which must agree: lumen air on the centerline of every part,
// the mid value (A + T) / 2 on the wall, tissue 5 mm outside it, polyps' centres on the wall.
TEST(ColonPhantomWholeColon, HUAtKnownPoints)
{
  ColonPhantomSpec spec = WholeColon();
  spec.NoiseSigma = 0.0;
  const ColonPhantom phantom(spec);
  const double length = phantom.CenterlineLength();
  const double air = spec.LumenAirHU, tissue = spec.TissueHU;
  for (double f = 0.02; f < 1.0; f += 0.04)
  {
    const double s = f * length;
    EXPECT_NEAR(phantom.CleanHU(phantom.CenterlinePoint(s)), air, 1.0) << "s = " << s;
    const double phi = 0.7;
    EXPECT_NEAR(phantom.CleanHU(phantom.WallPoint(s, phi)), 0.5 * (air + tissue), 30.0)
      << "s = " << s;
    EXPECT_NEAR(phantom.CleanHU(Inside(phantom, s, phi, -5.0)), tissue, 1.0) << "s = " << s;
  }
  // The slices through the splenic and hepatic flexures' height and through the rectum: the
  // generated voxels equal CleanHU at their centres, and hold the lumen air of two or more
  // parts of the colon.
  const int nx = spec.Dimensions[0], ny = spec.Dimensions[1];
  for (int k : { 60, 420, 440 })
  {
    std::vector<float> hu(static_cast<std::size_t>(nx) * ny);
    std::vector<int> id(hu.size());
    ASSERT_TRUE(phantom.GenerateSlices(k, 1, hu.data(), id.data(), nullptr));
    double worst = 0.0;
    long airVoxels = 0;
    for (int j = 0; j < ny; j += 7)
    {
      for (int i = 0; i < nx; i += 7)
      {
        const Eigen::Vector3d x(spec.Origin[0] + i * spec.Spacing[0],
          spec.Origin[1] + j * spec.Spacing[1], spec.Origin[2] + k * spec.Spacing[2]);
        worst = std::max(worst, std::abs(hu[i + nx * j] - phantom.CleanHU(x)));
      }
    }
    for (float v : hu)
    {
      airVoxels += v < -900.0f ? 1 : 0;
    }
    std::printf("whole colon: slice %d: %ld voxels of lumen air, generated - CleanHU at most %.3g "
                "HU\n",
      k, airVoxels, worst);
    EXPECT_LT(worst, 0.05);
    EXPECT_GT(airVoxels, 500);
  }
  // Each polyp's centre lies on the wall, where the HU is its mid value... inside a ball of
  // tissue: its centre is tissue.
  for (const ColonFeature& f : phantom.Features())
  {
    if (f.Type == 2)
    {
      EXPECT_NEAR(phantom.CleanHU(f.Center), tissue, 1.0) << f.Description;
    }
  }
}

// Bad radius profiles and a path that comes back to itself are refused with the fix.
TEST(ColonPhantomWholeColon, BadProfilesAndSelfContactAreRefused)
{
  ColonPhantomSpec spec = WholeColon();
  spec.Folds.clear();
  spec.Polyps.clear();
  ColonPhantomSpec unsorted = spec;
  std::swap(unsorted.RadiusProfile[1], unsorted.RadiusProfile[2]);
  ExpectInvalidArgument([&] { ColonPhantom p(unsorted); }, "arc lengths must increase");
  ColonPhantomSpec negative = spec;
  negative.RadiusProfile[3].Radius = -1.0;
  ExpectInvalidArgument([&] { ColonPhantom p(negative); }, "positive finite radius");

  ColonFeatureLayout layout = ColonPhantomPresetLayout(ColonPhantomPreset::WholeColon);
  layout.PolypGroupStride = 0;
  ExpectInvalidArgument([&] { LayOutColonFeatures(spec, layout); }, "PolypGroupStride");
}

// The self-contact search: a hairpin (two legs 30 mm apart, each reaching 20 mm) is found,
// the same legs 45 mm apart and a quarter circle of radius 25 mm are not.
TEST(ColonPhantomWholeColon, SelfContactIsFoundOnAHairpinOnly)
{
  const auto hairpin = [](
                         double apart, std::vector<Eigen::Vector3d>* points, std::vector<double>* s)
  {
    points->clear();
    s->clear();
    const double r = 0.5 * apart;
    for (double t = 0.0; t <= 100.0; t += 1.0) // down one leg
    {
      points->push_back(Eigen::Vector3d(0.0, 0.0, 100.0 - t));
    }
    for (int k = 1; k < 60; ++k) // half a circle
    {
      const double a = Pi * k / 60;
      points->push_back(Eigen::Vector3d(r - r * std::cos(a), 0.0, -r * std::sin(a)));
    }
    for (double t = 0.0; t <= 100.0; t += 1.0) // up the other
    {
      points->push_back(Eigen::Vector3d(apart, 0.0, t));
    }
    double length = 0.0;
    for (std::size_t j = 0; j < points->size(); ++j)
    {
      length += j ? ((*points)[j] - (*points)[j - 1]).norm() : 0.0;
      s->push_back(length);
    }
  };
  std::vector<Eigen::Vector3d> points;
  std::vector<double> s;
  hairpin(30.0, &points, &s);
  const ColonSelfContact tight =
    FindColonSelfContact(points, s, std::vector<double>(s.size(), 20.0));
  ASSERT_TRUE(tight.Found);
  EXPECT_NEAR(tight.Gap, 30.0, 0.5);
  EXPECT_NEAR(tight.Needed, 40.0, 1e-12);
  EXPECT_GT(std::abs(tight.ArcLength2 - tight.ArcLength1), 0.5 * Pi * 40.0);
  hairpin(45.0, &points, &s);
  EXPECT_FALSE(FindColonSelfContact(points, s, std::vector<double>(s.size(), 20.0)).Found);
  points.clear();
  s.clear();
  for (int k = 0; k <= 200; ++k) // a quarter circle of radius 25 mm, then straight on
  {
    const double a = 0.5 * Pi * std::min(k, 100) / 100;
    const double on = std::max(0, k - 100);
    points.push_back(Eigen::Vector3d(25.0 - 25.0 * std::cos(a) + on, 0.0, 25.0 * std::sin(a)));
    s.push_back(k <= 100 ? 25.0 * a : 12.5 * Pi + on);
  }
  EXPECT_FALSE(FindColonSelfContact(points, s, std::vector<double>(s.size(), 20.0)).Found);
}
