#include "ColonPhantom.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace foldremoval
{

namespace
{

constexpr double Pi = 3.14159265358979323846;
constexpr double SampleStep = 0.1;             // mm between centerline polyline samples
constexpr int CoarseStrideSamples = 10;        // 1 mm between the samples rasterised per slice
constexpr double WallMargin = 3.0;             // mm of tissue kept between lumen and body surface
constexpr std::int64_t MaxVoxels = 1000000000; // 1e9 voxels already need ~12 GB of arrays
constexpr int MinDimension = 8;

[[noreturn]] void Fail(const std::string& message)
{
  throw std::invalid_argument("Colon CT Phantom: " + message);
}

std::string Num(double value)
{
  std::ostringstream s;
  s.precision(4);
  s << value;
  return s.str();
}

std::string Mm(double value)
{
  return Num(value) + " mm";
}

bool Finite(double v)
{
  return std::isfinite(v);
}

double WrapAngle(double a)
{
  a = std::fmod(a + Pi, 2.0 * Pi);
  if (a <= 0.0)
  {
    a += 2.0 * Pi;
  }
  return a - Pi;
}

/// Standard normal CDF.
double Phi(double z)
{
  if (z > 9.0)
  {
    return 1.0;
  }
  if (z < -9.0)
  {
    return 0.0;
  }
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

/// Angular taper of a fold and its derivative with respect to phi.
void Taper(const ColonFold& fold, double phi, double* a, double* dadphi)
{
  if (fold.AngularExtent >= 1.0)
  {
    *a = 1.0;
    *dadphi = 0.0;
    return;
  }
  const double signedDelta = WrapAngle(phi - fold.Angle);
  const double delta = std::abs(signedDelta);
  const double halfRange = Pi * fold.AngularExtent;
  const double plateau = 0.5 * halfRange;
  if (delta <= plateau)
  {
    *a = 1.0;
    *dadphi = 0.0;
  }
  else if (delta >= halfRange)
  {
    *a = 0.0;
    *dadphi = 0.0;
  }
  else
  {
    const double u = (delta - plateau) / (halfRange - plateau);
    *a = 0.5 * (1.0 + std::cos(Pi * u));
    const double dadDelta = -0.5 * Pi * std::sin(Pi * u) / (halfRange - plateau);
    *dadphi = signedDelta >= 0.0 ? dadDelta : -dadDelta;
  }
}

/// A fold's profile across its width, 1 at the crest and 0 at the base, and its derivative
/// with respect to s; offset = s - crest, |offset| <= width / 2.
double FoldProfileValue(ColonFoldProfile profile, double offset, double width, double* slope)
{
  if (profile == ColonFoldProfile::HalfSine)
  {
    const double arg = Pi * offset / width;
    *slope = -Pi / width * std::sin(arg);
    return std::cos(arg);
  }
  // Raised cosine: (1 + cos) / 2 of twice the angle, so that the slope vanishes at the base.
  const double arg = 2.0 * Pi * offset / width;
  *slope = -Pi / width * std::sin(arg);
  return 0.5 * (1.0 + std::cos(arg));
}

bool InFoldRange(const ColonFold& fold, double s, double phi)
{
  if (std::abs(s - fold.ArcLength) > 0.5 * fold.Width)
  {
    return false;
  }
  return fold.AngularExtent >= 1.0 ||
    std::abs(WrapAngle(phi - fold.Angle)) < Pi * fold.AngularExtent;
}

std::uint64_t SplitMix64(std::uint64_t x)
{
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/**
 * Standard normal deviates by Marsaglia and Tsang's ziggurat (J. Stat. Softw. 5(8), 2000),
 * 128 layers, driven by std::mt19937_64: faster than std::normal_distribution, and the same on
 * every platform (see the design note). The layer index and the value come from different
 * bits of one 64-bit draw.
 */
class ZigguratNormal
{
public:
  explicit ZigguratNormal(std::uint64_t seed)
    : Generator(seed)
  {
  }

  double operator()()
  {
    const Tables& t = GetTables();
    for (;;)
    {
      const std::uint64_t bits = this->Generator();
      const int layer = static_cast<int>(bits & 127u);
      const std::int32_t h = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits >> 32));
      const double x = h * t.W[layer];
      if (static_cast<std::uint32_t>(std::abs(static_cast<std::int64_t>(h))) < t.K[layer])
      {
        return x; // inside the layer's rectangle: about 99 % of draws
      }
      if (layer == 0)
      {
        // The tail beyond R, by Marsaglia's exponential rejection.
        double a, b;
        do
        {
          a = -std::log(this->Uniform()) / R;
          b = -std::log(this->Uniform());
        } while (b + b < a * a);
        return h > 0 ? R + a : -R - a;
      }
      if (t.F[layer] + this->Uniform() * (t.F[layer - 1] - t.F[layer]) < std::exp(-0.5 * x * x))
      {
        return x;
      }
    }
  }

private:
  static constexpr double R = 3.442619855899;
  struct Tables
  {
    std::uint32_t K[128];
    double W[128], F[128];
  };

  static const Tables& GetTables()
  {
    static const Tables tables = []
    {
      Tables t;
      const double m = 2147483648.0, v = 9.91256303526217e-3;
      double d = R, previous = R;
      const double q = v / std::exp(-0.5 * d * d);
      t.K[0] = static_cast<std::uint32_t>((d / q) * m);
      t.K[1] = 0;
      t.W[0] = q / m;
      t.W[127] = d / m;
      t.F[0] = 1.0;
      t.F[127] = std::exp(-0.5 * d * d);
      for (int i = 126; i >= 1; --i)
      {
        d = std::sqrt(-2.0 * std::log(v / d + std::exp(-0.5 * d * d)));
        t.K[i + 1] = static_cast<std::uint32_t>((d / previous) * m);
        previous = d;
        t.F[i] = std::exp(-0.5 * d * d);
        t.W[i] = d / m;
      }
      return t;
    }();
    return tables;
  }

  double Uniform() { return (double(this->Generator() >> 11) + 0.5) * 0x1.0p-53; }

  std::mt19937_64 Generator;
};

double MaxSpacing(const ColonPhantomSpec& spec)
{
  return std::max({ spec.Spacing[0], spec.Spacing[1], spec.Spacing[2] });
}

/// R0(s) of the spec (LumenRadius, or RadiusProfile's smoothsteps) and, if asked, dR0/ds.
double BaseRadiusOf(const ColonPhantomSpec& spec, double s, double* slope)
{
  const std::vector<ColonRadiusKnot>& knots = spec.RadiusProfile;
  if (slope)
  {
    *slope = 0.0;
  }
  if (knots.empty())
  {
    return spec.LumenRadius;
  }
  if (s <= knots.front().ArcLength)
  {
    return knots.front().Radius;
  }
  if (s >= knots.back().ArcLength)
  {
    return knots.back().Radius;
  }
  std::size_t k = 1;
  while (knots[k].ArcLength < s)
  {
    ++k;
  }
  const ColonRadiusKnot& a = knots[k - 1];
  const ColonRadiusKnot& b = knots[k];
  const double span = b.ArcLength - a.ArcLength;
  const double u = (s - a.ArcLength) / span;
  if (slope)
  {
    *slope = (b.Radius - a.Radius) * 6.0 * u * (1.0 - u) / span;
  }
  return a.Radius + (b.Radius - a.Radius) * u * u * (3.0 - 2.0 * u);
}

/// The smallest and the largest R0 along the colon.
double MinLumenRadius(const ColonPhantomSpec& spec)
{
  double r = spec.RadiusProfile.empty() ? spec.LumenRadius : spec.RadiusProfile.front().Radius;
  for (const ColonRadiusKnot& k : spec.RadiusProfile)
  {
    r = std::min(r, k.Radius);
  }
  return r;
}

double MaxLumenRadius(const ColonPhantomSpec& spec)
{
  double r = spec.RadiusProfile.empty() ? spec.LumenRadius : spec.RadiusProfile.front().Radius;
  for (const ColonRadiusKnot& k : spec.RadiusProfile)
  {
    r = std::max(r, k.Radius);
  }
  return r;
}

/// The grid: dimensions, spacing and origin, and the number of voxels.
void ValidateGrid(const ColonPhantomSpec& spec)
{
  for (int a = 0; a < 3; ++a)
  {
    if (spec.Dimensions[a] <= 0)
    {
      Fail("zero-size volume: Dimensions must be positive (got " +
        std::to_string(spec.Dimensions[0]) + " x " + std::to_string(spec.Dimensions[1]) + " x " +
        std::to_string(spec.Dimensions[2]) + "); give at least " + std::to_string(MinDimension) +
        " voxels per axis, e.g. 80 x 80 x 100.");
    }
    if (spec.Dimensions[a] < MinDimension)
    {
      Fail("Dimensions " + std::to_string(spec.Dimensions[0]) + " x " +
        std::to_string(spec.Dimensions[1]) + " x " + std::to_string(spec.Dimensions[2]) +
        " are too small to hold a colon: give at least " + std::to_string(MinDimension) +
        " voxels per axis, e.g. 80 x 80 x 100.");
    }
    if (!Finite(spec.Spacing[a]) || spec.Spacing[a] <= 0.0)
    {
      Fail("Spacing must be positive and finite in every axis (got " + Num(spec.Spacing[0]) + ", " +
        Num(spec.Spacing[1]) + ", " + Num(spec.Spacing[2]) +
        " mm); typical CT spacing is 0.5 to 1 mm, e.g. 0.8, 0.8, 1.0.");
    }
    if (!Finite(spec.Origin[a]))
    {
      Fail("Origin must be finite; give it in mm, e.g. 0, 0, 0.");
    }
  }
  const std::int64_t voxels =
    std::int64_t(spec.Dimensions[0]) * spec.Dimensions[1] * spec.Dimensions[2];
  if (voxels > MaxVoxels)
  {
    Fail("Dimensions give " + std::to_string(voxels) + " voxels, more than the limit of " +
      std::to_string(MaxVoxels) +
      " (about 12 bytes each): reduce Dimensions; 512 x 512 x 400 "
      "is a full abdominal CT.");
  }
} // ValidateGrid

/// The wall's and the image's scalars: lumen radius, HU values, blur, noise, label band,
/// centerline step, threads and fold profile.
void ValidateImageParameters(const ColonPhantomSpec& spec)
{
  if (!Finite(spec.LumenRadius) || spec.LumenRadius <= 0.0)
  {
    Fail("LumenRadius must be positive and finite (got " + Num(spec.LumenRadius) +
      "); an insufflated colon has a radius of about 10 to 25 mm.");
  }
  for (std::size_t k = 0; k < spec.RadiusProfile.size(); ++k)
  {
    const ColonRadiusKnot& knot = spec.RadiusProfile[k];
    if (!Finite(knot.ArcLength) || !Finite(knot.Radius) || knot.Radius <= 0.0)
    {
      Fail("RadiusProfile knot " + std::to_string(k + 1) +
        " needs a finite arc length and a positive finite radius (mm); an insufflated colon "
        "has a radius of about 10 to 25 mm.");
    }
    if (k > 0 && !(knot.ArcLength > spec.RadiusProfile[k - 1].ArcLength))
    {
      Fail("RadiusProfile's arc lengths must increase (knot " + std::to_string(k + 1) + " at " +
        Mm(knot.ArcLength) + " follows " + Mm(spec.RadiusProfile[k - 1].ArcLength) +
        "): sort the knots along the colon.");
    }
  }
  const double r0 = MinLumenRadius(spec);
  if (!Finite(spec.LumenAirHU) || !Finite(spec.TissueHU) || !Finite(spec.OutsideAirHU))
  {
    Fail("the HU values must be finite: use about -1000 for air and +40 for soft tissue.");
  }
  if (!Finite(spec.BlurSigma) || spec.BlurSigma < 0.0 || spec.BlurSigma > 0.25 * r0)
  {
    Fail("BlurSigma must be finite, at least 0 and at most a quarter of the lumen radius (got " +
      Mm(spec.BlurSigma) + "); a CT scanner's blur is about 0.4 to 0.8 mm.");
  }
  if (!Finite(spec.NoiseSigma) || spec.NoiseSigma < 0.0)
  {
    Fail("NoiseSigma must be finite and at least 0 (got " + Num(spec.NoiseSigma) +
      " HU); low-dose CT colonography has about 20 to 50 HU.");
  }
  if (!Finite(spec.LabelBand) || spec.LabelBand <= 0.0 || spec.LabelBand >= r0)
  {
    Fail("LabelBand must be positive and smaller than the lumen radius (got " + Mm(spec.LabelBand) +
      "); about 3 mm labels every surface extracted near the wall.");
  }
  if (!Finite(spec.CenterlineStep) || spec.CenterlineStep <= 0.0)
  {
    Fail("CenterlineStep must be positive and finite (got " + Mm(spec.CenterlineStep) +
      "), e.g. 0.5 mm.");
  }
  if (spec.NumberOfThreads < 0)
  {
    Fail("NumberOfThreads must be 0 (all hardware threads) or positive.");
  }
  if (spec.FoldProfile != ColonFoldProfile::RaisedCosine &&
    spec.FoldProfile != ColonFoldProfile::HalfSine)
  {
    Fail("unknown fold profile " + std::to_string(static_cast<int>(spec.FoldProfile)) +
      ": use RaisedCosine (0, smooth at the base) or HalfSine (1).");
  }
} // ValidateImageParameters

/// Each fold's own parameters (its place along the path is checked once the path exists).
void ValidateFoldParameters(const ColonPhantomSpec& spec)
{
  const double voxel = MaxSpacing(spec);
  for (std::size_t k = 0; k < spec.Folds.size(); ++k)
  {
    const ColonFold& f = spec.Folds[k];
    const std::string name = "fold " + std::to_string(k + 1);
    if (!Finite(f.ArcLength) || !Finite(f.Width) || !Finite(f.Height) || !Finite(f.AngularExtent) ||
      !Finite(f.Angle))
    {
      Fail(name +
        " has a non-finite value: give its position, width and height in mm, its "
        "angle in rad.");
    }
    if (f.Width <= 0.0)
    {
      Fail(name + "'s width must be positive (got " + Mm(f.Width) +
        "); haustral folds are about 5 to 10 mm wide.");
    }
    if (f.Height <= 0.0)
    {
      Fail(name + "'s height must be positive (got " + Mm(f.Height) +
        "); haustral folds are about 3 to 6 mm high.");
    }
    const double r0 = BaseRadiusOf(spec, f.ArcLength, nullptr);
    if (f.Height >= r0)
    {
      Fail(name + "'s height " + Mm(f.Height) +
        " is not below LumenRadius (the lumen radius there) " + Mm(r0) +
        ": the fold would close the lumen; make it lower (3 to 6 mm) "
        "or the lumen wider.");
    }
    if (f.AngularExtent <= 0.0 || f.AngularExtent > 1.0)
    {
      Fail(name + "'s angular extent must be a fraction of the circumference in (0, 1] (got " +
        Num(f.AngularExtent) + "): 1 for a full ring, about 0.33 for a partial fold.");
    }
    if (voxel > f.Height || voxel > 0.5 * f.Width)
    {
      Fail("the voxel spacing " + Mm(voxel) + " is coarser than " + name + " (height " +
        Mm(f.Height) + ", width " + Mm(f.Width) +
        "): reduce Spacing to at most the height and half the width.");
    }
  }
} // ValidateFoldParameters

/// Each polyp's own parameters (its place along the path is checked once the path exists).
void ValidatePolypParameters(const ColonPhantomSpec& spec)
{
  const double voxel = MaxSpacing(spec);
  for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
  {
    const ColonPolyp& p = spec.Polyps[k];
    const std::string name = "polyp " + std::to_string(k + 1);
    if (!Finite(p.ArcLength) || !Finite(p.Angle) || !Finite(p.Radius))
    {
      Fail(name +
        " has a non-finite value: give its position and radius in mm, its angle in "
        "rad.");
    }
    if (p.Radius <= 0.0)
    {
      Fail(name + "'s radius must be positive (got " + Mm(p.Radius) +
        "); clinically relevant polyps are 3 to 5 mm in radius (6 to 10 mm across).");
    }
    const double r0 = BaseRadiusOf(spec, p.ArcLength, nullptr);
    if (p.Radius >= 0.5 * r0)
    {
      Fail(name + "'s radius " + Mm(p.Radius) +
        " is not below half of LumenRadius (the radius there) " + Mm(r0) +
        ": make the polyp smaller or the lumen wider.");
    }
    if (voxel > p.Radius)
    {
      Fail("the voxel spacing " + Mm(voxel) + " is coarser than " + name + "'s radius " +
        Mm(p.Radius) + ": reduce Spacing or enlarge the polyp.");
    }
    const int placement = static_cast<int>(p.Placement);
    if (placement < 0 || placement > 2)
    {
      Fail(name + " has an unknown placement: use wall, fold crest or fold side.");
    }
  }
} // ValidatePolypParameters

/// Checks what does not need the path: sizes, finiteness, feature parameters.
/// The tagged fluid's, collapse's, small bowel's and catheter's own numbers.
void ValidateRealismParameters(const ColonPhantomSpec& spec)
{
  const ColonTaggedFluid& fluid = spec.Fluid;
  if (fluid.Enabled)
  {
    const Eigen::Vector3d g(fluid.Gravity[0], fluid.Gravity[1], fluid.Gravity[2]);
    if (!Finite(fluid.HU) || !Finite(fluid.Level) || !g.allFinite() || !(g.norm() > 1e-9))
    {
      Fail("the tagged fluid needs a finite HU (about 450 to 950), a finite Level and a nonzero "
           "Gravity direction (e.g. 0 1 0, posterior for a supine patient).");
    }
  }
  const ColonCollapse& collapse = spec.Collapse;
  if (collapse.Enabled &&
    (!Finite(collapse.ArcLength) || !Finite(collapse.Width) || !Finite(collapse.Depth) ||
      collapse.Width <= 0.0 || collapse.Depth <= 0.0))
  {
    Fail("the collapse needs a finite ArcLength and a positive Width and Depth (a Depth above "
         "LumenRadius closes the lumen).");
  }
  const ColonSmallBowel& bowel = spec.SmallBowel;
  if (bowel.Enabled)
  {
    bool finite = Finite(bowel.Radius);
    for (int a = 0; a < 3; ++a)
    {
      finite = finite && Finite(bowel.Start[a]) && Finite(bowel.End[a]);
    }
    if (!finite || bowel.Radius <= 0.0)
    {
      Fail("the small bowel needs finite Start and End points and a positive Radius.");
    }
  }
  const ColonCatheter& catheter = spec.Catheter;
  if (catheter.Enabled &&
    (!Finite(catheter.TipArcLength) || !Finite(catheter.HU) || !Finite(catheter.InnerRadius) ||
      !Finite(catheter.OuterRadius) || catheter.InnerRadius <= 0.0 ||
      catheter.OuterRadius <= catheter.InnerRadius || catheter.TipArcLength <= 0.0))
  {
    Fail("the catheter needs a positive TipArcLength, 0 < InnerRadius < OuterRadius and a finite "
         "HU (plastic, about 0 to +100).");
  }
} // ValidateRealismParameters

void ValidateScalars(const ColonPhantomSpec& spec)
{
  ValidateGrid(spec);
  ValidateImageParameters(spec);
  ValidateFoldParameters(spec);
  ValidatePolypParameters(spec);
  ValidateRealismParameters(spec);
} // ValidateScalars

/// A centerline as a function of a parameter u in [U0, U1].
struct PathCurve
{
  std::function<Eigen::Vector3d(double)> At;
  double U0 = 0.0, U1 = 1.0;
};

/// The corners of the whole colon's course, mm from the box's centre for a box of
/// WholeColonNominalExtent (x towards the patient's left, y posterior, z superior), and the
/// radius of the bend at each corner. The first and last corners lie below the low z face.
struct WholeColonCorner
{
  double X, Y, Z, BendRadius;
};
constexpr double WholeColonNominalExtent[3] = { 357.7, 357.7, 599.0 };
constexpr WholeColonCorner WholeColonCorners[] = {
  { 0.0, 45.0, -420.0, 0.0 },     // below the face: the rectum enters through the low z face
  { 0.0, 50.0, -195.0, 40.0 },    // rectosigmoid junction
  { -50.0, 5.0, -145.0, 40.0 },   // the sigmoid loop: towards the right, anterior
  { -30.0, -70.0, -80.0, 40.0 },  // its apex, anterior
  { 50.0, -70.0, -100.0, 40.0 },  // back to the left
  { 100.0, 0.0, -140.0, 40.0 },   // sigmoid-descending junction, low on the left
  { 118.0, 40.0, -70.0, 45.0 },   // the descending colon up the left flank
  { 118.0, 35.0, 95.0, 32.0 },    // splenic flexure (sharp)
  { 95.0, -30.0, 150.0, 32.0 },   // ... turning down and forward
  { 40.0, -100.0, 40.0, 60.0 },   // the transverse colon, anterior, sagging
  { -40.0, -100.0, 40.0, 60.0 },  //
  { -95.0, -30.0, 150.0, 32.0 },  // hepatic flexure (sharp)
  { -118.0, 25.0, 70.0, 45.0 },   // the ascending colon down the right flank
  { -112.0, 15.0, -170.0, 45.0 }, // caecum
  { -112.0, 15.0, -420.0, 0.0 }
}; // below the face: the caecum leaves through the low z face

/// The whole colon's course placed in the box [low, high] around its centre c (the corners
/// scaled with the box, the bend radii with its smallest scale), from `beyond` mm below the
/// low z face back to it: straight runs joined by circular arcs tangent to both.
PathCurve WholeColonPath(
  const Eigen::Vector3d& low, const Eigen::Vector3d& high, const Eigen::Vector3d& c, double beyond)
{
  const Eigen::Vector3d scale((high.x() - low.x()) / WholeColonNominalExtent[0],
    (high.y() - low.y()) / WholeColonNominalExtent[1],
    (high.z() - low.z()) / WholeColonNominalExtent[2]);
  const int n = static_cast<int>(sizeof(WholeColonCorners) / sizeof(WholeColonCorners[0]));
  std::vector<Eigen::Vector3d> corner(n);
  std::vector<double> radius(n);
  for (int i = 0; i < n; ++i)
  {
    const WholeColonCorner& k = WholeColonCorners[i];
    corner[i] = c + Eigen::Vector3d(k.X, k.Y, k.Z).cwiseProduct(scale);
    radius[i] = k.BendRadius * scale.minCoeff();
  }
  corner.front().z() = low.z() - beyond;
  corner.back().z() = low.z() - beyond;
  // Pieces: a line from A along D for Length, or an arc of Length about Centre from A, with U
  // the unit vector from the centre to A and D the tangent at A.
  struct Piece
  {
    Eigen::Vector3d A, D, Centre, U;
    double Radius, Length;
  };
  auto pieces = std::make_shared<std::vector<Piece>>();
  Eigen::Vector3d from = corner[0];
  for (int i = 1; i < n; ++i)
  {
    const Eigen::Vector3d d1 = (corner[i] - corner[i - 1]).normalized();
    if (i == n - 1)
    {
      pieces->push_back({ from, d1, from, d1, 0.0, (corner[i] - from).norm() });
      break;
    }
    const Eigen::Vector3d d2 = (corner[i + 1] - corner[i]).normalized();
    const double turn = std::acos(std::clamp(d1.dot(d2), -1.0, 1.0));
    const double cut = radius[i] * std::tan(0.5 * turn);
    const Eigen::Vector3d p1 = corner[i] - cut * d1, p2 = corner[i] + cut * d2;
    if (cut > 0.5 * (corner[i] - corner[i - 1]).norm() ||
      cut > 0.5 * (corner[i + 1] - corner[i]).norm())
    {
      Fail("the whole colon's bend " + std::to_string(i) +
        " does not fit between its neighbours: enlarge the volume.");
    }
    pieces->push_back({ from, d1, from, d1, 0.0, (p1 - from).norm() });
    const Eigen::Vector3d inward = (d2 - d2.dot(d1) * d1).normalized();
    const Eigen::Vector3d centre = p1 + radius[i] * inward;
    pieces->push_back({ p1, d1, centre, -inward, radius[i], radius[i] * turn });
    from = p2;
  }
  PathCurve path;
  path.U0 = 0.0;
  path.U1 = 0.0;
  for (const Piece& p : *pieces)
  {
    path.U1 += p.Length;
  }
  path.At = [pieces](double t)
  {
    for (const Piece& p : *pieces)
    {
      if (t <= p.Length || &p == &pieces->back())
      {
        if (p.Radius == 0.0)
        {
          return Eigen::Vector3d(p.A + t * p.D);
        }
        const double a = t / p.Radius;
        return Eigen::Vector3d(p.Centre + p.Radius * (std::cos(a) * p.U + std::sin(a) * p.D));
      }
      t -= p.Length;
    }
    return pieces->back().A;
  };
  return path;
} // WholeColonPath

/// The path of the spec's shape, placed in the box [low, high] around its centre c and run
/// `beyond` mm past the faces it crosses. Fails when a sharp bend does not fit the box.
PathCurve MakePathCurve(const ColonPhantomSpec& spec, const Eigen::Vector3d& low,
  const Eigen::Vector3d& high, const Eigen::Vector3d& c, double beyond)
{
  const Eigen::Vector3d extent = high - low;
  const double r0 = spec.LumenRadius;
  PathCurve path;
  switch (spec.Shape)
  {
    case ColonPathShape::Straight:
      path.At = [c](double u) { return Eigen::Vector3d(c.x(), c.y(), u); };
      path.U0 = low.z() - beyond;
      path.U1 = high.z() + beyond;
      break;
    case ColonPathShape::SCurve:
    {
      const double ax = 0.12 * extent.x(), ay = 0.16 * extent.y();
      const double z0 = low.z(), ez = extent.z();
      path.At = [=](double u)
      {
        const double v = (u - z0) / ez;
        return Eigen::Vector3d(
          c.x() + ax * std::sin(2.0 * Pi * v), c.y() + ay * (std::sin(Pi * v) - 0.5), u);
      };
      path.U0 = low.z() - beyond;
      path.U1 = high.z() + beyond;
      break;
    }
    case ColonPathShape::SharpBend:
    {
      const double rb = 2.0 * r0;
      const double zBend = c.z() - rb;
      if (zBend <= low.z() || c.x() + rb >= high.x())
      {
        Fail("the sharp bend (radius 2 x LumenRadius = " + Mm(rb) + ") does not fit the volume (" +
          Mm(extent.x()) + " x " + Mm(extent.z()) +
          " in x and z): enlarge Dimensions or Spacing, or reduce LumenRadius.");
      }
      const Eigen::Vector3d start(c.x(), c.y(), low.z() - beyond);
      const Eigen::Vector3d centre(c.x() + rb, c.y(), zBend);
      const double la = zBend - start.z(), lb = 0.5 * Pi * rb;
      path.At = [=](double t)
      {
        if (t < la)
        {
          return Eigen::Vector3d(start.x(), start.y(), start.z() + t);
        }
        if (t < la + lb)
        {
          const double theta = (t - la) / rb;
          return Eigen::Vector3d(
            centre.x() - rb * std::cos(theta), centre.y(), centre.z() + rb * std::sin(theta));
        }
        return Eigen::Vector3d(centre.x() + (t - la - lb), centre.y(), c.z());
      };
      path.U0 = 0.0;
      path.U1 = la + lb + (high.x() + beyond - centre.x());
      break;
    }
    case ColonPathShape::WholeColon:
      path = WholeColonPath(low, high, c, beyond);
      break;
    default:
      Fail("unknown path shape: use Straight, SCurve, SharpBend or WholeColon.");
  }
  return path;
} // MakePathCurve

/// Samples the path every SampleStep mm of arc length: tabulates length against u finely,
/// then inverts the table.
std::vector<Eigen::Vector3d> ResampleByArcLength(const PathCurve& path)
{
  const auto& curve = path.At;
  const double u0 = path.U0, u1 = path.U1;
  const int probe = 4001;
  double roughLength = 0.0;
  for (int i = 1; i < probe; ++i)
  {
    roughLength +=
      (curve(u0 + (u1 - u0) * i / (probe - 1)) - curve(u0 + (u1 - u0) * (i - 1) / (probe - 1)))
        .norm();
  }
  const int samples = static_cast<int>(std::ceil(roughLength / SampleStep)) + 1;
  const int table = 16 * (samples - 1) + 1;
  std::vector<double> tableU(table), tableLength(table, 0.0);
  Eigen::Vector3d previous = curve(u0);
  for (int i = 0; i < table; ++i)
  {
    tableU[i] = u0 + (u1 - u0) * i / (table - 1);
    const Eigen::Vector3d p = curve(tableU[i]);
    tableLength[i] = i == 0 ? 0.0 : tableLength[i - 1] + (p - previous).norm();
    previous = p;
  }
  std::vector<Eigen::Vector3d> points(samples);
  int cursor = 0;
  for (int k = 0; k < samples; ++k)
  {
    const double target = tableLength.back() * k / (samples - 1);
    while (cursor + 2 < table && tableLength[cursor + 1] < target)
    {
      ++cursor;
    }
    const double span = tableLength[cursor + 1] - tableLength[cursor];
    const double f = span > 0.0 ? std::clamp((target - tableLength[cursor]) / span, 0.0, 1.0) : 0.0;
    points[k] = curve(tableU[cursor] + f * (tableU[cursor + 1] - tableU[cursor]));
  }
  return points;
} // ResampleByArcLength

/// The segments where the polyline enters and leaves the box [low, high] (voxel centres).
/// Fails unless it crosses the box exactly once, from face to face.
void FindBoxCrossings(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& low,
  const Eigen::Vector3d& high, int* entrySegment, int* exitSegment)
{
  const auto inside = [&](const Eigen::Vector3d& p)
  {
    for (int a = 0; a < 3; ++a)
    {
      if (p[a] < low[a] || p[a] > high[a])
      {
        return false;
      }
    }
    return true;
  };
  int transitions = 0;
  *entrySegment = -1;
  *exitSegment = -1;
  for (std::size_t j = 0; j + 1 < points.size(); ++j)
  {
    const bool a = inside(points[j]), b = inside(points[j + 1]);
    if (a != b)
    {
      ++transitions;
      *(b ? entrySegment : exitSegment) = static_cast<int>(j);
    }
  }
  if (transitions != 2 || *entrySegment < 0 || *exitSegment < *entrySegment ||
    inside(points.front()) || inside(points.back()))
  {
    Fail("the colon's path does not cross the volume once from face to face; use another "
         "path shape or a less elongated volume.");
  }
} // FindBoxCrossings

/// Where segment j of the polyline crosses the box's boundary, as a fraction of the segment,
/// and through which face (axis, side: 0 low, 1 high). Entering: the last plane crossed going
/// in; leaving: the first plane crossed going out.
double FaceCrossing(const std::vector<Eigen::Vector3d>& points, int j, bool entering,
  const Eigen::Vector3d& low, const Eigen::Vector3d& high, int face[2])
{
  const Eigen::Vector3d& a = points[j];
  const Eigen::Vector3d d = points[j + 1] - a;
  double best = entering ? -1.0 : 2.0;
  for (int axis = 0; axis < 3; ++axis)
  {
    if (d[axis] == 0.0)
    {
      continue;
    }
    for (int side = 0; side < 2; ++side)
    {
      const double plane = side == 0 ? low[axis] : high[axis];
      const double t = (plane - a[axis]) / d[axis];
      if (t < 0.0 || t > 1.0)
      {
        continue;
      }
      const bool goingIn = (side == 0) == (d[axis] > 0.0);
      if (entering && goingIn && t > best)
      {
        best = t;
        face[0] = axis;
        face[1] = side;
      }
      if (!entering && !goingIn && t < best)
      {
        best = t;
        face[0] = axis;
        face[1] = side;
      }
    }
  }
  return std::clamp(best, 0.0, 1.0);
} // FaceCrossing

/// Smallest radius of curvature of the polyline between arc lengths 0 and length (central
/// differences of the tangent), infinite for a straight path.
double SmallestBendRadius(
  const std::vector<double>& s, const std::vector<Frame>& frames, double length)
{
  double maxCurvature = 0.0;
  for (std::size_t j = 1; j + 1 < s.size(); ++j)
  {
    if (s[j] < 0.0 || s[j] > length)
    {
      continue;
    }
    const double k = (frames[j + 1].Tangent - frames[j - 1].Tangent).norm() / (s[j + 1] - s[j - 1]);
    maxCurvature = std::max(maxCurvature, k);
  }
  return maxCurvature > 0.0 ? 1.0 / maxCurvature : std::numeric_limits<double>::infinity();
} // SmallestBendRadius

/// Each fold within the colon inside the volume (arc lengths 0 to length) and apart from the
/// earlier ones, along the colon or, for partial folds, around it.
void ValidateFoldPlacement(const ColonPhantomSpec& spec, double length)
{
  for (std::size_t k = 0; k < spec.Folds.size(); ++k)
  {
    const ColonFold& f = spec.Folds[k];
    const std::string name = "fold " + std::to_string(k + 1);
    if (f.ArcLength - 0.5 * f.Width < 0.0 || f.ArcLength + 0.5 * f.Width > length)
    {
      Fail(name + " spans s = " + Mm(f.ArcLength - 0.5 * f.Width) + " to " +
        Mm(f.ArcLength + 0.5 * f.Width) + ", outside the colon inside the volume (s = 0 to " +
        Mm(length) + "): move it or make it narrower.");
    }
    for (std::size_t l = 0; l < k; ++l)
    {
      const ColonFold& g = spec.Folds[l];
      const bool sOverlap = std::abs(f.ArcLength - g.ArcLength) < 0.5 * (f.Width + g.Width);
      const bool angleOverlap = f.AngularExtent >= 1.0 || g.AngularExtent >= 1.0 ||
        std::abs(WrapAngle(f.Angle - g.Angle)) < Pi * (f.AngularExtent + g.AngularExtent);
      if (sOverlap && angleOverlap)
      {
        Fail("folds " + std::to_string(l + 1) + " and " + std::to_string(k + 1) +
          " overlap: move them apart along the colon (or, for partial folds, around it).");
      }
    }
  }
} // ValidateFoldPlacement

/// Polyp k lies where its placement says: on the wall outside every fold's range, within a
/// fifth of a fold's width from its crest, or on a fold's flank.
void CheckPolypPlacement(const ColonPhantomSpec& spec, std::size_t k)
{
  const ColonPolyp& p = spec.Polyps[k];
  const std::string name = "polyp " + std::to_string(k + 1);
  int crest = -1, side = -1, on = -1;
  for (std::size_t f = 0; f < spec.Folds.size(); ++f)
  {
    const ColonFold& fold = spec.Folds[f];
    if (!InFoldRange(fold, p.ArcLength, p.Angle))
    {
      continue;
    }
    on = static_cast<int>(f);
    double a, da;
    Taper(fold, p.Angle, &a, &da);
    const double offset = std::abs(p.ArcLength - fold.ArcLength);
    if (offset <= 0.2 * fold.Width && a >= 0.5)
    {
      crest = static_cast<int>(f);
    }
    else if (offset > 0.2 * fold.Width && a > 0.0)
    {
      side = static_cast<int>(f);
    }
  }
  const std::string where = " s = " + Mm(p.ArcLength) + ", phi = " + Num(p.Angle) + " rad";
  switch (p.Placement)
  {
    case PolypPlacement::Wall:
      if (on >= 0)
      {
        Fail(name + " is declared on the wall but its centre (" + where + ") lies on fold " +
          std::to_string(on + 1) + ": move it between folds or set its placement to the fold.");
      }
      break;
    case PolypPlacement::FoldCrest:
      if (crest < 0)
      {
        Fail(name + " is declared on a fold's crest but no crest is at" + where +
          ": move it within a fifth of a fold's width from its crest, or change its placement.");
      }
      break;
    case PolypPlacement::FoldSide:
      if (side < 0)
      {
        Fail(name + " is declared on a fold's side but no fold's flank is at" + where +
          ": move it between a fifth and a half of a fold's width from its crest, or change "
          "its placement.");
      }
      break;
  }
} // CheckPolypPlacement

/// No two polyps (centred at centers) closer than their radii plus two voxels.
void CheckPolypsApart(const ColonPhantomSpec& spec, const std::vector<Eigen::Vector3d>& centers)
{
  const double voxel = MaxSpacing(spec);
  for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
  {
    for (std::size_t l = 0; l < k; ++l)
    {
      const double gap = (centers[k] - centers[l]).norm();
      if (gap < spec.Polyps[k].Radius + spec.Polyps[l].Radius + 2.0 * voxel)
      {
        Fail("polyps " + std::to_string(l + 1) + " and " + std::to_string(k + 1) +
          " overlap (centres " + Mm(gap) + " apart): move them apart or make them smaller.");
      }
    }
  }
} // CheckPolypsApart

} // namespace

ColonPhantom::ColonPhantom(const ColonPhantomSpec& spec)
  : Specification(spec)
{
  ValidateScalars(this->Specification);
  this->BuildPath();
  this->Validate();
  this->ValidateFeatures();
  this->ValidateRealism();
}

std::int64_t ColonPhantom::NumberOfVoxels() const
{
  const auto& d = this->Specification.Dimensions;
  return std::int64_t(d[0]) * d[1] * d[2];
}

void ColonPhantom::BuildPath()
{
  const ColonPhantomSpec& spec = this->Specification;
  Eigen::Vector3d extent;
  for (int a = 0; a < 3; ++a)
  {
    this->BoxLow[a] = spec.Origin[a];
    this->BoxHigh[a] = spec.Origin[a] + (spec.Dimensions[a] - 1) * spec.Spacing[a];
    extent[a] = this->BoxHigh[a] - this->BoxLow[a];
  }
  this->BoxCenter = 0.5 * (this->BoxLow + this->BoxHigh);
  const double r0 = MaxLumenRadius(spec);
  const double voxel = MaxSpacing(spec);

  double maxPolyp = 0.0;
  for (const ColonPolyp& p : spec.Polyps)
  {
    maxPolyp = std::max(maxPolyp, p.Radius);
  }
  // Beyond NearRadius from the centerline a voxel is plain tissue: no air fraction, no label.
  this->NearRadius =
    r0 + std::max({ spec.LabelBand, maxPolyp + voxel, 6.0 * spec.BlurSigma }) + voxel;
  if (spec.Fluid.Enabled)
  {
    this->Gravity =
      Eigen::Vector3d(spec.Fluid.Gravity[0], spec.Fluid.Gravity[1], spec.Fluid.Gravity[2])
        .normalized();
  }
  if (spec.SmallBowel.Enabled)
  {
    const double reach = spec.SmallBowel.Radius + 6.0 * spec.BlurSigma + voxel;
    for (int a = 0; a < 3; ++a)
    {
      this->BowelLow[a] = std::min(spec.SmallBowel.Start[a], spec.SmallBowel.End[a]) - reach;
      this->BowelHigh[a] = std::max(spec.SmallBowel.Start[a], spec.SmallBowel.End[a]) + reach;
    }
  }
  // The polyline runs this far beyond the faces so that voxels at the faces never see its ends.
  const double beyond = 4.0 * (this->NearRadius + 2.0);

  this->Points =
    ResampleByArcLength(MakePathCurve(spec, this->BoxLow, this->BoxHigh, this->BoxCenter, beyond));
  const int samples = static_cast<int>(this->Points.size());
  this->Frames = RotationMinimizingFrames(this->Points, Eigen::Vector3d(1.0, 0.0, 0.0));
  this->S = CumulativeArcLength(this->Points);

  // Arc length 0 where the centerline enters the box, ExitArcLength where it leaves.
  int entrySegment, exitSegment;
  FindBoxCrossings(this->Points, this->BoxLow, this->BoxHigh, &entrySegment, &exitSegment);
  const double tIn =
    FaceCrossing(this->Points, entrySegment, true, this->BoxLow, this->BoxHigh, this->EntryFace);
  const double tOut =
    FaceCrossing(this->Points, exitSegment, false, this->BoxLow, this->BoxHigh, this->ExitFace);
  const double sIn =
    this->S[entrySegment] + tIn * (this->S[entrySegment + 1] - this->S[entrySegment]);
  const double sOut =
    this->S[exitSegment] + tOut * (this->S[exitSegment + 1] - this->S[exitSegment]);
  for (double& s : this->S)
  {
    s -= sIn;
  }
  this->ExitArcLength = sOut - sIn;

  this->CoarseStride = CoarseStrideSamples;
  this->CoarseVertices.clear();
  for (int j = 0; j < samples; j += this->CoarseStride)
  {
    this->CoarseVertices.push_back(j);
  }
  if (this->CoarseVertices.back() != samples - 1)
  {
    this->CoarseVertices.push_back(samples - 1);
  }
  this->MinBendRadius = SmallestBendRadius(this->S, this->Frames, this->ExitArcLength);

  if (spec.Shape == ColonPathShape::SharpBend)
  {
    this->BodyAxis = 1;
    this->BodySemiAxes[0] = 1.25 * 0.5 * extent.x();
    this->BodySemiAxes[1] = 1.25 * 0.5 * extent.z();
  }
  else
  {
    this->BodyAxis = 2;
    this->BodySemiAxes[0] = 0.94 * 0.5 * extent.x();
    this->BodySemiAxes[1] = 0.94 * 0.5 * extent.y();
  }
} // ColonPhantom::BuildPath

double ColonPhantom::BodySignedDistance(const Eigen::Vector3d& x) const
{
  const int a0 = this->BodyAxis == 0 ? 1 : 0;
  const int a1 = this->BodyAxis == 2 ? 1 : 2;
  const double A = this->BodySemiAxes[0], B = this->BodySemiAxes[1];
  const double u = (x[a0] - this->BoxCenter[a0]) / A;
  const double v = (x[a1] - this->BoxCenter[a1]) / B;
  const double q = std::sqrt(u * u + v * v);
  if (q < 1e-12)
  {
    return std::min(A, B);
  }
  // (1 - q) / |grad q|: exact on the ellipse, first order near it.
  const double gradient = std::sqrt(u * u / (A * A) + v * v / (B * B)) / q;
  return (1.0 - q) / gradient;
}

void ColonPhantom::Validate() const
{
  const ColonPhantomSpec& spec = this->Specification;
  const double length = this->ExitArcLength;
  const double tissue = std::max(WallMargin, 4.0 * spec.BlurSigma);
  for (std::size_t j = 0; j < this->Points.size(); j += 5)
  {
    const double s = this->S[j];
    if (s < 0.0 || s > length)
    {
      continue;
    }
    const double ring = this->LumenRadiusAt(s) + tissue;
    const Frame& f = this->Frames[j];
    for (int m = 0; m < 32; ++m)
    {
      const double phi = 2.0 * Pi * m / 32;
      const Eigen::Vector3d p =
        this->Points[j] + ring * (std::cos(phi) * f.Normal + std::sin(phi) * f.Binormal);
      bool ok = true;
      bool inBox = true;
      for (int a = 0; a < 3; ++a)
      {
        for (int side = 0; side < 2; ++side)
        {
          const bool out = side == 0 ? p[a] < this->BoxLow[a] : p[a] > this->BoxHigh[a];
          if (!out)
          {
            continue;
          }
          inBox = false;
          const bool nearEntry =
            a == this->EntryFace[0] && side == this->EntryFace[1] && s < 3.0 * ring;
          const bool nearExit =
            a == this->ExitFace[0] && side == this->ExitFace[1] && length - s < 3.0 * ring;
          ok = ok && (nearEntry || nearExit);
        }
      }
      if (inBox && this->BodySignedDistance(p) < 0.0)
      {
        ok = false;
      }
      if (!ok)
      {
        Fail("LumenRadius " + Mm(ring - tissue) +
          " is too big for the volume: the colon "
          "wall (lumen plus " +
          Mm(tissue) +
          " of tissue) would leave the "
          "body of soft tissue or the volume's sides at s = " +
          Mm(s) + "; reduce LumenRadius or enlarge Dimensions or Spacing.");
      }
    }
  }
  // A path that comes back to itself first: a hairpin's message is that, not its bend.
  this->ValidateNoSelfContact();
  if (this->MinBendRadius <= this->NearRadius + 1.0)
  {
    Fail("the colon's path bends with a radius of " + Mm(this->MinBendRadius) +
      ", too tight for LumenRadius " + Mm(MaxLumenRadius(spec)) +
      " plus the label band, blur and "
      "polyps (" +
      Mm(this->NearRadius + 1.0) +
      " needed): enlarge the volume, or reduce "
      "LumenRadius, LabelBand or the polyps.");
  }
  ValidateFoldPlacement(spec, length);
} // ColonPhantom::Validate

ColonSelfContact FindColonSelfContact(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& arcLength, const std::vector<double>& reach)
{
  ColonSelfContact contact;
  for (std::size_t a = 0; a < points.size(); ++a)
  {
    for (std::size_t b = a + 1; b < points.size(); ++b)
    {
      const double both = reach[a] + reach[b];
      if (std::abs(arcLength[b] - arcLength[a]) < 0.5 * Pi * both)
      {
        continue;
      }
      const double gap = (points[a] - points[b]).norm();
      if (gap < both && (!contact.Found || gap - both < contact.Gap - contact.Needed))
      {
        contact = { true, arcLength[a], arcLength[b], gap, both };
      }
    }
  }
  return contact;
}

void ColonPhantom::ValidateNoSelfContact() const
{
  // Every 1 mm of the path that voxels in or near the volume see, each with its NearRadius
  // (scaled by the local R0).
  const double length = this->ExitArcLength;
  const double extra = this->NearRadius - MaxLumenRadius(this->Specification);
  std::vector<Eigen::Vector3d> points;
  std::vector<double> s, reach;
  for (int j : this->CoarseVertices)
  {
    if (this->S[j] >= -this->NearRadius && this->S[j] <= length + this->NearRadius)
    {
      points.push_back(this->Points[j]);
      s.push_back(this->S[j]);
      reach.push_back(this->LumenRadiusAt(this->S[j]) + extra);
    }
  }
  const ColonSelfContact contact = FindColonSelfContact(points, s, reach);
  if (contact.Found)
  {
    Fail("the colon's path comes back to itself: its centerline at s = " + Mm(contact.ArcLength1) +
      " and s = " + Mm(contact.ArcLength2) + " is " + Mm(contact.Gap) + " apart, less than the " +
      Mm(contact.Needed) +
      " that the two tubes with their tissue need; enlarge the volume or reduce LumenRadius.");
  }
} // ColonPhantom::ValidateNoSelfContact

void ColonPhantom::ValidateFeatures()
{
  const ColonPhantomSpec& spec = this->Specification;
  const double length = this->ExitArcLength;
  this->PolypCenters.clear();
  for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
  {
    const ColonPolyp& p = spec.Polyps[k];
    const std::string name = "polyp " + std::to_string(k + 1);
    if (p.ArcLength - p.Radius < 0.0 || p.ArcLength + p.Radius > length)
    {
      Fail(name + " at s = " + Mm(p.ArcLength) + " with radius " + Mm(p.Radius) +
        " lies outside the colon inside the volume (s = 0 to " + Mm(length) +
        "): move it inwards.");
    }
    CheckPolypPlacement(spec, k);
    const double wall = this->WallRadius(p.ArcLength, p.Angle);
    if (wall - p.Radius < 1.0)
    {
      Fail(name + " (radius " + Mm(p.Radius) + ") sits where the wall is " + Mm(wall) +
        " from the centerline and would block the lumen: make it smaller or its fold lower.");
    }
    this->PolypCenters.push_back(this->WallPoint(p.ArcLength, p.Angle));
  }
  CheckPolypsApart(spec, this->PolypCenters);
} // ColonPhantom::ValidateFeatures

void ColonPhantom::ValidateRealism() const
{
  const ColonPhantomSpec& spec = this->Specification;
  const double length = this->ExitArcLength;
  const ColonCollapse& collapse = spec.Collapse;
  if (collapse.Enabled)
  {
    const double low = collapse.ArcLength - 0.5 * collapse.Width;
    const double high = collapse.ArcLength + 0.5 * collapse.Width;
    if (low < 0.0 || high > length)
    {
      Fail("the collapse spans s = " + Mm(low) + " to " + Mm(high) +
        ", outside the colon inside the volume (s = 0 to " + Mm(length) +
        "): move it inwards or make it narrower.");
    }
    for (std::size_t k = 0; k < spec.Folds.size(); ++k)
    {
      const ColonFold& f = spec.Folds[k];
      if (std::abs(f.ArcLength - collapse.ArcLength) < 0.5 * (f.Width + collapse.Width))
      {
        Fail("the collapse overlaps fold " + std::to_string(k + 1) +
          ": move it between two folds or make it narrower.");
      }
    }
    for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
    {
      if (std::abs(spec.Polyps[k].ArcLength - collapse.ArcLength) <
        0.5 * collapse.Width + spec.Polyps[k].Radius)
      {
        Fail("the collapse overlaps polyp " + std::to_string(k + 1) + ": move it.");
      }
    }
  }
  const ColonCatheter& catheter = spec.Catheter;
  if (catheter.Enabled)
  {
    if (catheter.TipArcLength >= length)
    {
      Fail("the catheter's tip at s = " + Mm(catheter.TipArcLength) +
        " lies beyond the colon inside the volume (s = 0 to " + Mm(length) + "): shorten it.");
    }
    for (double s = 0.0; s <= catheter.TipArcLength + 2.0; s += 0.5)
    {
      for (int m = 0; m < 36; ++m)
      {
        const double phi = 2.0 * Pi * m / 36;
        if (this->WallRadius(s, phi) - catheter.OuterRadius < 2.0)
        {
          Fail("the catheter (outer radius " + Mm(catheter.OuterRadius) +
            ") comes within 2 mm of the wall at s = " + Mm(s) +
            ": make it thinner or shorter, or the folds lower.");
        }
      }
      const Eigen::Vector3d c = this->CenterlinePoint(s);
      for (std::size_t k = 0; k < this->PolypCenters.size(); ++k)
      {
        if ((this->PolypCenters[k] - c).norm() - spec.Polyps[k].Radius - catheter.OuterRadius < 1.5)
        {
          Fail("the catheter comes within 1.5 mm of polyp " + std::to_string(k + 1) +
            ": make it shorter or thinner.");
        }
      }
    }
  }
  const ColonSmallBowel& bowel = spec.SmallBowel;
  if (bowel.Enabled)
  {
    const Eigen::Vector3d a(bowel.Start[0], bowel.Start[1], bowel.Start[2]);
    const Eigen::Vector3d e(bowel.End[0], bowel.End[1], bowel.End[2]);
    for (int k = 0; k <= 40; ++k)
    {
      const Eigen::Vector3d p = a + (k / 40.0) * (e - a);
      // The bowel's surface point facing the colon, and its exact distance to the wall.
      const ColonWallQuery q = this->Query(p);
      const Eigen::Vector3d facing = p + bowel.Radius * (q.CenterlinePoint - p).normalized();
      const double gap =
        std::min(this->ExactSignedDistance(facing), q.RadialDistance - bowel.Radius);
      if (gap < 2.0)
      {
        Fail("the small bowel comes within 2 mm of the colon's wall (at " + Mm(gap) +
          "): move it away.");
      }
      bool inBox = true;
      for (int axis = 0; axis < 3; ++axis)
      {
        inBox = inBox && p[axis] - bowel.Radius - 1.0 >= this->BoxLow[axis] &&
          p[axis] + bowel.Radius + 1.0 <= this->BoxHigh[axis];
      }
      if (!inBox || q.BodyDistance - bowel.Radius < WallMargin)
      {
        Fail("the small bowel leaves the body of soft tissue or the volume (it needs " +
          Mm(WallMargin) + " of tissue): move it inwards or make it smaller.");
      }
    }
  }
} // ColonPhantom::ValidateRealism

int ColonPhantom::Locate(double s) const
{
  const auto it = std::upper_bound(this->S.begin(), this->S.end(), s);
  const int j = static_cast<int>(it - this->S.begin()) - 1;
  return std::clamp(j, 0, static_cast<int>(this->S.size()) - 2);
}

ColonPhantom::CurvePoint ColonPhantom::AtArcLength(double s) const
{
  const int j = this->Locate(s);
  const double t = (s - this->S[j]) / (this->S[j + 1] - this->S[j]);
  return { j, std::clamp(t, 0.0, 1.0) };
}

namespace
{
struct Hermite
{
  Eigen::Vector3d H, D1, D2;
};

Hermite EvaluateHermite(const Eigen::Vector3d& p0, const Eigen::Vector3d& m0,
  const Eigen::Vector3d& p1, const Eigen::Vector3d& m1, double t)
{
  const double t2 = t * t, t3 = t2 * t;
  Hermite h;
  h.H =
    (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1;
  h.D1 = (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * p1 +
    (3 * t2 - 2 * t) * m1;
  h.D2 = (12 * t - 6) * p0 + (6 * t - 4) * m0 + (-12 * t + 6) * p1 + (6 * t - 2) * m1;
  return h;
}
} // namespace

ColonPhantom::CurveGeometry ColonPhantom::Geometry(const CurvePoint& p) const
{
  const int j = p.Segment;
  const double t = p.T;
  const double ds = this->S[j + 1] - this->S[j];
  const Frame& f0 = this->Frames[j];
  const Frame& f1 = this->Frames[j + 1];
  const Hermite h =
    EvaluateHermite(this->Points[j], ds * f0.Tangent, this->Points[j + 1], ds * f1.Tangent, t);
  CurveGeometry g;
  g.Point = h.H;
  const double speed = h.D1.norm();
  const Eigen::Vector3d tangent = h.D1 / speed;
  Eigen::Vector3d normal = (1.0 - t) * f0.Normal + t * f1.Normal;
  normal -= normal.dot(tangent) * tangent;
  normal.normalize();
  g.Axes = { tangent, normal, tangent.cross(normal) };
  g.Curvature = (h.D2 - h.D2.dot(tangent) * tangent) / (speed * speed);
  g.ArcLength = this->S[j] + t * ds;
  return g;
}

ColonPhantom::CurvePoint ColonPhantom::Project(const Eigen::Vector3d& x, int first, int last) const
{
  const int segments = static_cast<int>(this->Points.size()) - 1;
  first = std::max(first, 0);
  last = std::min(last, segments);
  int bestJ = first;
  double bestT = 0.0, best = std::numeric_limits<double>::infinity();
  for (int j = first; j < last; ++j)
  {
    const Eigen::Vector3d& a = this->Points[j];
    const Eigen::Vector3d ab = this->Points[j + 1] - a;
    const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d2 = (a + t * ab - x).squaredNorm();
    if (d2 < best)
    {
      best = d2;
      bestJ = j;
      bestT = t;
    }
  }
  // Newton on the C1 Hermite curve: its foot point makes (s, phi, rho) smooth, unlike the
  // polyline's, whose tube coordinates jump slightly on the inner side of a bend.
  int j = bestJ;
  double t = bestT;
  for (int iteration = 0; iteration < 12; ++iteration)
  {
    const double ds = this->S[j + 1] - this->S[j];
    const Hermite h = EvaluateHermite(this->Points[j], ds * this->Frames[j].Tangent,
      this->Points[j + 1], ds * this->Frames[j + 1].Tangent, t);
    const Eigen::Vector3d r = h.H - x;
    const double f = r.dot(h.D1);
    const double fp = h.D1.squaredNorm() + r.dot(h.D2);
    if (fp <= 0.05 * h.D1.squaredNorm())
    {
      break; // beyond the centre of curvature: keep the polyline's foot
    }
    const double step = std::clamp(-f / fp, -0.5, 0.5);
    t += step;
    if (t < 0.0)
    {
      if (j > 0)
      {
        --j;
        t += 1.0;
      }
      else
      {
        t = 0.0;
      }
    }
    else if (t > 1.0)
    {
      if (j + 1 < segments)
      {
        ++j;
        t -= 1.0;
      }
      else
      {
        t = 1.0;
      }
    }
    if (std::abs(step) < 1e-10)
    {
      break;
    }
  }
  return { j, t };
}

ColonPhantom::CurvePoint ColonPhantom::ProjectGlobal(const Eigen::Vector3d& x) const
{
  int nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int v : this->CoarseVertices)
  {
    const double d2 = (this->Points[v] - x).squaredNorm();
    if (d2 < best)
    {
      best = d2;
      nearest = v;
    }
  }
  const int window = this->CoarseStride + this->CoarseStride / 2;
  return this->Project(x, nearest - window, nearest + window);
}

double ColonPhantom::WallRadiusAndDerivatives(
  double s, double phi, double* dRds, double* dRdphi) const
{
  double rs = 0.0, rphi = 0.0;
  double r = BaseRadiusOf(this->Specification, s, &rs);
  for (const ColonFold& f : this->Specification.Folds)
  {
    const double offset = s - f.ArcLength;
    if (std::abs(offset) > 0.5 * f.Width)
    {
      continue;
    }
    double a, da;
    Taper(f, phi, &a, &da);
    if (a == 0.0)
    {
      continue;
    }
    double slope;
    const double profile =
      FoldProfileValue(this->Specification.FoldProfile, offset, f.Width, &slope);
    r -= f.Height * profile * a;
    rs -= f.Height * slope * a;
    rphi -= f.Height * profile * da;
  }
  const ColonCollapse& collapse = this->Specification.Collapse;
  if (collapse.Enabled && std::abs(s - collapse.ArcLength) <= 0.5 * collapse.Width)
  {
    const double u = 2.0 * Pi * (s - collapse.ArcLength) / collapse.Width;
    r -= collapse.Depth * 0.5 * (1.0 + std::cos(u));
    rs += collapse.Depth * 0.5 * std::sin(u) * 2.0 * Pi / collapse.Width;
  }
  if (dRds)
  {
    *dRds = rs;
  }
  if (dRdphi)
  {
    *dRdphi = rphi;
  }
  return r;
}

double ColonPhantom::LumenRadiusAt(double s) const
{
  return BaseRadiusOf(this->Specification, s, nullptr);
}

double ColonPhantom::BaseRadius(double s, double* dR0ds) const
{
  return BaseRadiusOf(this->Specification, s, dR0ds);
}

double ColonPhantom::WallRadius(double s, double phi) const
{
  return this->WallRadiusAndDerivatives(s, phi, nullptr, nullptr);
}

Eigen::Vector3d ColonPhantom::CenterlinePoint(double s) const
{
  return this->Geometry(this->AtArcLength(s)).Point;
}

Frame ColonPhantom::FrameAt(double s) const
{
  return this->Geometry(this->AtArcLength(s)).Axes;
}

Eigen::Vector3d ColonPhantom::WallPoint(double s, double phi) const
{
  const CurveGeometry g = this->Geometry(this->AtArcLength(s));
  // Where a collapse closes the lumen (R < 0) the wall degenerates to the centerline.
  return g.Point +
    std::max(this->WallRadius(s, phi), 0.0) *
    (std::cos(phi) * g.Axes.Normal + std::sin(phi) * g.Axes.Binormal);
}

void ColonPhantom::Label(
  const Eigen::Vector3d& x, double s, double phi, double signedDistance, int* id, int* type) const
{
  const ColonPhantomSpec& spec = this->Specification;
  const double voxel = MaxSpacing(spec);
  const int folds = static_cast<int>(spec.Folds.size());
  for (std::size_t p = 0; p < this->PolypCenters.size(); ++p)
  {
    const double reach = spec.Polyps[p].Radius + voxel;
    if ((x - this->PolypCenters[p]).squaredNorm() <= reach * reach)
    {
      *id = folds + 1 + static_cast<int>(p);
      *type = 2;
      return;
    }
  }
  if (std::abs(signedDistance) <= spec.LabelBand)
  {
    for (int f = 0; f < folds; ++f)
    {
      if (InFoldRange(spec.Folds[f], s, phi))
      {
        *id = f + 1;
        *type = 1;
        return;
      }
    }
  }
  *id = 0;
  *type = 0;
}

ColonWallQuery ColonPhantom::Evaluate(const Eigen::Vector3d& x, const CurvePoint& p) const
{
  const CurveGeometry g = this->Geometry(p);
  const Eigen::Vector3d r = x - g.Point;
  ColonWallQuery q;
  q.ArcLength = g.ArcLength;
  q.CenterlinePoint = g.Point;
  q.RadialDistance = r.norm();
  q.Angle = q.RadialDistance > 0.0 ? std::atan2(r.dot(g.Axes.Binormal), r.dot(g.Axes.Normal)) : 0.0;
  double rs, rphi;
  q.WallRadius = this->WallRadiusAndDerivatives(q.ArcLength, q.Angle, &rs, &rphi);
  const double tube = q.RadialDistance - q.WallRadius;
  // |grad (rho - R)| = sqrt(1 + (R_s / (1 - rho k))^2 + (R_phi / rho)^2), k the curvature
  // towards x. Taken at the wall for lumen points, so that the deep lumen is not drawn
  // towards the wall where R changes quickly with phi.
  const double rhoG = std::max({ q.RadialDistance, q.WallRadius, 1e-9 });
  const Eigen::Vector3d radial =
    q.RadialDistance > 0.0 ? Eigen::Vector3d(r / q.RadialDistance) : g.Axes.Normal;
  const double stretch = std::max(1.0 - rhoG * g.Curvature.dot(radial), 0.1);
  const double gradient =
    std::sqrt(1.0 + (rs / stretch) * (rs / stretch) + (rphi / rhoG) * (rphi / rhoG));
  q.ImplicitValue = tube;
  q.SignedDistance = tube / gradient;
  for (std::size_t k = 0; k < this->PolypCenters.size(); ++k)
  {
    const double ball = this->Specification.Polyps[k].Radius - (x - this->PolypCenters[k]).norm();
    q.ImplicitValue = std::max(q.ImplicitValue, ball);
    q.SignedDistance = std::max(q.SignedDistance, ball);
  }
  q.BodyDistance = this->BodySignedDistance(x);
  this->Label(x, q.ArcLength, q.Angle, q.SignedDistance, &q.FeatureId, &q.FeatureType);
  return q;
}

ColonWallQuery ColonPhantom::Query(const Eigen::Vector3d& x) const
{
  return this->Evaluate(x, this->ProjectGlobal(x));
}

double ColonPhantom::HU(double signedDistance, double bodyDistance, double lumenValue) const
{
  const ColonPhantomSpec& spec = this->Specification;
  double airFraction, outsideFraction;
  if (spec.BlurSigma > 0.0)
  {
    airFraction = Phi(-signedDistance / spec.BlurSigma);
    outsideFraction = Phi(-bodyDistance / spec.BlurSigma);
  }
  else
  {
    airFraction = signedDistance < 0.0 ? 1.0 : (signedDistance > 0.0 ? 0.0 : 0.5);
    outsideFraction = bodyDistance < 0.0 ? 1.0 : (bodyDistance > 0.0 ? 0.0 : 0.5);
  }
  return spec.TissueHU + (lumenValue - spec.TissueHU) * airFraction +
    (spec.OutsideAirHU - spec.TissueHU) * outsideFraction;
}

double ColonPhantom::CatheterDistance(double s, double rho) const
{
  const ColonCatheter& c = this->Specification.Catheter;
  // The annulus [InnerRadius, OuterRadius] x (-inf, TipArcLength] of the (rho, s) half-plane.
  const double radial =
    std::abs(rho - 0.5 * (c.InnerRadius + c.OuterRadius)) - 0.5 * (c.OuterRadius - c.InnerRadius);
  const double along = s - c.TipArcLength;
  if (along <= 0.0)
  {
    return radial;
  }
  return radial <= 0.0 ? along : std::hypot(radial, along);
}

double ColonPhantom::LumenValue(const Eigen::Vector3d& x, double s, double rho) const
{
  const ColonPhantomSpec& spec = this->Specification;
  const double sigma = spec.BlurSigma;
  const auto fraction = [sigma](double d) // share of the side where d < 0
  { return sigma > 0.0 ? Phi(-d / sigma) : (d < 0.0 ? 1.0 : (d > 0.0 ? 0.0 : 0.5)); };
  double value = spec.LumenAirHU;
  if (spec.Fluid.Enabled)
  {
    value += (spec.Fluid.HU - spec.LumenAirHU) * fraction(spec.Fluid.Level - this->Gravity.dot(x));
  }
  if (spec.Catheter.Enabled)
  {
    value += (spec.Catheter.HU - value) * fraction(this->CatheterDistance(s, rho));
  }
  return value;
}

double ColonPhantom::AddSmallBowel(const Eigen::Vector3d& x, double value) const
{
  const ColonPhantomSpec& spec = this->Specification;
  if (!spec.SmallBowel.Enabled)
  {
    return value;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (x[a] < this->BowelLow[a] || x[a] > this->BowelHigh[a])
    {
      return value;
    }
  }
  const double d = this->SmallBowelSignedDistance(x);
  const double air = spec.BlurSigma > 0.0 ? Phi(-d / spec.BlurSigma) : (d < 0.0 ? 1.0 : 0.0);
  return value + (spec.LumenAirHU - spec.TissueHU) * air;
}

bool ColonPhantom::BelowFluidLevel(const Eigen::Vector3d& x) const
{
  return this->Specification.Fluid.Enabled &&
    this->Gravity.dot(x) > this->Specification.Fluid.Level;
}

double ColonPhantom::SmallBowelSignedDistance(const Eigen::Vector3d& x) const
{
  const ColonSmallBowel& b = this->Specification.SmallBowel;
  if (!b.Enabled)
  {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::Vector3d a(b.Start[0], b.Start[1], b.Start[2]);
  const Eigen::Vector3d axis = Eigen::Vector3d(b.End[0], b.End[1], b.End[2]) - a;
  const double length2 = axis.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((x - a).dot(axis) / length2, 0.0, 1.0) : 0.0;
  return (x - (a + t * axis)).norm() - b.Radius;
}

double ColonPhantom::CatheterSignedDistance(const Eigen::Vector3d& x) const
{
  if (!this->Specification.Catheter.Enabled)
  {
    return std::numeric_limits<double>::infinity();
  }
  const ColonWallQuery q = this->Query(x);
  return this->CatheterDistance(q.ArcLength, q.RadialDistance);
}

std::array<double, 2> ColonPhantom::CollapsedInterval() const
{
  const ColonPhantomSpec& spec = this->Specification;
  const ColonCollapse& c = spec.Collapse;
  const double r0 = this->LumenRadiusAt(c.ArcLength);
  if (!c.Enabled || c.Depth <= r0)
  {
    return { { 1.0, 0.0 } };
  }
  // Closed where Depth (1 + cos u) / 2 > R0 (folds, which stay clear of the collapse, aside;
  // R0 taken as constant over the collapse).
  const double u = std::acos(2.0 * r0 / c.Depth - 1.0);
  const double half = u * c.Width / (2.0 * Pi);
  return { { c.ArcLength - half, c.ArcLength + half } };
}

double ColonPhantom::CleanHU(const Eigen::Vector3d& x) const
{
  const ColonWallQuery q = this->Query(x);
  const bool near = q.RadialDistance <= this->NearRadius;
  const double d = near ? q.SignedDistance : std::numeric_limits<double>::infinity();
  const double lumen =
    near ? this->LumenValue(x, q.ArcLength, q.RadialDistance) : this->Specification.LumenAirHU;
  return this->AddSmallBowel(x, this->HU(d, q.BodyDistance, lumen));
}

double ColonPhantom::DistanceToWall(const Eigen::Vector3d& x) const
{
  const ColonPhantomSpec& spec = this->Specification;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < this->PolypCenters.size(); ++k)
  {
    best = std::min(best, (x - this->PolypCenters[k]).norm() - spec.Polyps[k].Radius);
  }
  // The wall: a grid over (s, phi) around the point's own s, then zooming in on the best.
  const double s0 = this->Query(x).ArcLength;
  const double window = 1.5 * MaxLumenRadius(spec) + 2.0;
  double stepS = 0.5, stepPhi = 2.0 * Pi / 90;
  double bestWall = std::numeric_limits<double>::infinity(), bestS = s0, bestPhi = 0.0;
  const auto distance = [&](double s, double phi) { return (x - this->WallPoint(s, phi)).norm(); };
  for (double s = std::max(s0 - window, this->S.front());
       s <= std::min(s0 + window, this->S.back()); s += stepS)
  {
    for (int m = 0; m < 90; ++m)
    {
      const double phi = -Pi + m * stepPhi;
      const double d = distance(s, phi);
      if (d < bestWall)
      {
        bestWall = d;
        bestS = s;
        bestPhi = phi;
      }
    }
  }
  for (int level = 0; level < 5; ++level)
  {
    const double centreS = bestS, centrePhi = bestPhi;
    for (int a = -4; a <= 4; ++a)
    {
      for (int b = -4; b <= 4; ++b)
      {
        const double s = centreS + a * stepS / 4, phi = centrePhi + b * stepPhi / 4;
        const double d = distance(s, phi);
        if (d < bestWall)
        {
          bestWall = d;
          bestS = s;
          bestPhi = phi;
        }
      }
    }
    stepS /= 4;
    stepPhi /= 4;
  }
  return std::min(best, bestWall);
}

namespace
{
/// What the searches of ColonPhantom::ExactSignedDistance share: the point x, its tube
/// coordinates q, the polyps and the wall. The lumen's boundary is the wall outside the
/// polyps, the polyps' spheres inside the lumen and the creases where they meet.
struct BoundarySearch
{
  const ColonPhantom& Phantom;
  const std::vector<ColonPolyp>& Polyps;
  const std::vector<Eigen::Vector3d>& Centers; ///< of the polyps
  double SLow, SHigh;                          ///< arc-length range of the polyline
  Eigen::Vector3d X;
  ColonWallQuery Q;

  bool OutsidePolyps(const Eigen::Vector3d& p) const
  {
    for (std::size_t k = 0; k < this->Centers.size(); ++k)
    {
      const double r = this->Polyps[k].Radius;
      if ((p - this->Centers[k]).squaredNorm() < r * r)
      {
        return false;
      }
    }
    return true;
  }

  Eigen::Vector3d ClampedWallPoint(double s, double phi) const
  {
    return this->Phantom.WallPoint(std::clamp(s, this->SLow, this->SHigh), phi);
  }
};

/// The distance to the nearest sphere foot that bounds the lumen (lies outside the wall and
/// the other polyps); infinite when there is none. A sphere whose foot is not on the boundary
/// has its nearest boundary point on the crease, which the wall and crease searches find.
double NearestSphereFoot(const BoundarySearch& search)
{
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < search.Centers.size(); ++k)
  {
    const Eigen::Vector3d offset = search.X - search.Centers[k];
    const double norm = offset.norm();
    const double r = search.Polyps[k].Radius;
    if (norm == 0.0 || std::abs(norm - r) >= best)
    {
      continue;
    }
    const Eigen::Vector3d foot = search.Centers[k] + (r / norm) * offset;
    if (search.Phantom.Query(foot).ImplicitValue <= 1e-9)
    {
      best = std::abs(norm - r);
    }
  }
  return best;
} // NearestSphereFoot

/// An upper bound on the distance from any boundary point, at most `best`: the wall point at
/// x's own tube coordinates (when outside the polyps), or where the ray from the centerline
/// through x crosses the boundary (bisection between a lumen and a tissue point on it,
/// inwards from a tissue point, outwards from a lumen point). 4 mm when neither is found.
double BoundaryDistanceBound(const BoundarySearch& search, double best)
{
  const ColonWallQuery& q = search.Q;
  const Eigen::Vector3d& x = search.X;
  const bool inTissue = q.ImplicitValue > 0.0;
  double bound = best;
  const double radial = std::abs(q.RadialDistance - q.WallRadius);
  if (radial < bound && search.OutsidePolyps(search.Phantom.WallPoint(q.ArcLength, q.Angle)))
  {
    bound = radial;
  }
  if (q.RadialDistance > 0.0)
  {
    const Eigen::Vector3d direction = (x - q.CenterlinePoint) / q.RadialDistance;
    double lumenT = 0.0, tissueT = 0.0; // along the ray from x
    bool bracketed = false;
    for (double t = 0.25; t <= 4.0 && t < bound; t += 0.25)
    {
      const double tt = inTissue ? -std::min(t, q.RadialDistance) : t;
      const bool tissue = search.Phantom.ImplicitValue(x + tt * direction) > 0.0;
      if (tissue != inTissue)
      {
        (inTissue ? lumenT : tissueT) = tt;
        bracketed = true;
        break;
      }
      (inTissue ? tissueT : lumenT) = tt;
    }
    if (bracketed)
    {
      for (int iteration = 0; iteration < 40; ++iteration)
      {
        const double mid = 0.5 * (lumenT + tissueT);
        (search.Phantom.ImplicitValue(x + mid * direction) > 0.0 ? tissueT : lumenT) = mid;
      }
      bound = std::min(bound, std::abs(0.5 * (lumenT + tissueT)));
    }
  }
  if (!std::isfinite(bound))
  {
    bound = 4.0; // no boundary point found: search 4 mm around
  }
  return bound;
} // BoundaryDistanceBound

/// The wall's grid of squared distances around x, (2 n + 1)^2 points over (s, phi) with steps
/// gridS and gridPhi centred on x's tube coordinates, and its local minima, nearest first (as
/// squared distance and grid index a * (2 n + 1) + b).
constexpr int WallGridHalf = 8;
constexpr int WallGridSide = 2 * WallGridHalf + 1;
std::vector<std::pair<double, int>> WallGridMinima(
  const BoundarySearch& search, double gridS, double gridPhi)
{
  constexpr int n = WallGridHalf, side = WallGridSide;
  const ColonWallQuery& q = search.Q;
  std::array<double, side * side> grid;
  for (int a = 0; a < side; ++a)
  {
    for (int b = 0; b < side; ++b)
    {
      grid[a * side + b] =
        (search.ClampedWallPoint(q.ArcLength + (a - n) * gridS, q.Angle + (b - n) * gridPhi) -
          search.X)
          .squaredNorm();
    }
  }
  std::vector<std::pair<double, int>> minima;
  for (int a = 0; a < side; ++a)
  {
    for (int b = 0; b < side; ++b)
    {
      const double value = grid[a * side + b];
      bool minimum = true;
      for (int da = -1; da <= 1 && minimum; ++da)
      {
        for (int db = -1; db <= 1 && minimum; ++db)
        {
          const int aa = a + da, bb = b + db;
          if ((da || db) && aa >= 0 && aa < side && bb >= 0 && bb < side)
          {
            minimum = grid[aa * side + bb] >= value;
          }
        }
      }
      if (minimum)
      {
        minima.emplace_back(value, a * side + b);
      }
    }
  }
  std::sort(minima.begin(), minima.end());
  return minima;
} // WallGridMinima

/// The wall's local minima of the distance to x: a grid over a window of about 2 bound around
/// x's tube coordinates sees every basin (projecting onto the curved centerline stretches
/// lengths by 1 / (1 - rho kappa), 2 on the inner side of the sharp bend; near a half-sine's
/// base there are two basins), and zooming in on the grid's (up to 4) best minima finds them.
/// Lowers *best to a minimum outside the polyps; returns the nearest minimum's squared
/// distance, polyps or not.
double NearestWallMinimum(const BoundarySearch& search, double bound, double* best)
{
  constexpr int n = WallGridHalf, side = WallGridSide;
  const ColonWallQuery& q = search.Q;
  const double reach = 2.5 * bound + 0.05;
  const double angularRadius = std::max(std::min(q.RadialDistance, q.WallRadius) - bound, 1.0);
  const double gridS = reach / n, gridPhi = std::min(reach / angularRadius, Pi) / n;
  const std::vector<std::pair<double, int>> minima = WallGridMinima(search, gridS, gridPhi);
  double nearestWall2 = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < minima.size() && m < 4; ++m)
  {
    double value = minima[m].first, stepS = gridS, stepPhi = gridPhi;
    double bestS = q.ArcLength + (minima[m].second / side - n) * gridS;
    double bestPhi = q.Angle + (minima[m].second % side - n) * gridPhi;
    while (stepS > 1e-6)
    {
      stepS *= 0.5;
      stepPhi *= 0.5;
      const double centreS = bestS, centrePhi = bestPhi;
      for (int a = -2; a <= 2; ++a)
      {
        for (int b = -2; b <= 2; ++b)
        {
          if (a || b)
          {
            const double d2 =
              (search.ClampedWallPoint(centreS + a * stepS, centrePhi + b * stepPhi) - search.X)
                .squaredNorm();
            if (d2 < value)
            {
              value = d2;
              bestS = centreS + a * stepS;
              bestPhi = centrePhi + b * stepPhi;
            }
          }
        }
      }
    }
    nearestWall2 = std::min(nearestWall2, value);
    if (value < *best * *best && search.OutsidePolyps(search.ClampedWallPoint(bestS, bestPhi)))
    {
      *best = std::sqrt(value);
    }
  }
  return nearestWall2;
} // NearestWallMinimum

/// The squared distance from x to polyp k's crease in direction psi around it: the wall point
/// at distance r from the centre (bisection along the wall; rp is the wall radius at the polyp),
/// infinite when there is none or it lies inside another polyp.
double CreaseDistance2(const BoundarySearch& search, std::size_t k, double rp, double psi)
{
  const ColonPolyp& polyp = search.Polyps[k];
  const Eigen::Vector3d& centre = search.Centers[k];
  const double r = polyp.Radius;
  const double ds = std::cos(psi), dphi = std::sin(psi) / rp;
  const auto at = [&](double rho)
  { return search.ClampedWallPoint(polyp.ArcLength + rho * ds, polyp.Angle + rho * dphi); };
  double lo = 0.0, hi = 2.0 * r;
  if ((at(hi) - centre).norm() <= r)
  {
    return std::numeric_limits<double>::infinity();
  }
  for (int iteration = 0; iteration < 34; ++iteration)
  {
    const double mid = 0.5 * (lo + hi);
    ((at(mid) - centre).norm() < r ? lo : hi) = mid;
  }
  const Eigen::Vector3d c = at(0.5 * (lo + hi));
  return search.OutsidePolyps(c + 1e-9 * (c - centre)) ? (c - search.X).squaredNorm()
                                                       : std::numeric_limits<double>::infinity();
} // CreaseDistance2

/// Lowers *best to the nearest crease point of the polyps that could beat it: per polyp, the
/// crease in 72 directions around it, each local minimum that might win refined by zooming.
/// A crease point is on the wall and on the sphere, so it is no nearer than either.
void NearestCrease(const BoundarySearch& search, double nearestWall2, double* best)
{
  for (std::size_t k = 0; k < search.Centers.size(); ++k)
  {
    const ColonPolyp& polyp = search.Polyps[k];
    const double r = polyp.Radius;
    if (std::max(std::sqrt(nearestWall2), std::abs((search.X - search.Centers[k]).norm() - r)) >=
      *best)
    {
      continue;
    }
    const double rp = search.Phantom.WallRadius(polyp.ArcLength, polyp.Angle);
    constexpr int directions = 72;
    const double gridPsi = 2.0 * Pi / directions;
    std::array<double, directions> ring;
    for (int m = 0; m < directions; ++m)
    {
      ring[m] = CreaseDistance2(search, k, rp, m * gridPsi);
    }
    for (int m = 0; m < directions; ++m)
    {
      const double value = ring[m];
      // A local minimum that might beat the best after refining (by at most r gridPsi).
      if (!(value <= ring[(m + 1) % directions] &&
            value <= ring[(m + directions - 1) % directions]) ||
        std::sqrt(value) - r * gridPsi >= *best)
      {
        continue;
      }
      double bestValue = value, bestPsi = m * gridPsi, step = gridPsi;
      while (step > 1e-7)
      {
        step *= 0.5;
        const double centrePsi = bestPsi;
        for (int a : { -2, -1, 1, 2 })
        {
          const double d2 = CreaseDistance2(search, k, rp, centrePsi + a * step);
          if (d2 < bestValue)
          {
            bestValue = d2;
            bestPsi = centrePsi + a * step;
          }
        }
      }
      *best = std::min(*best, std::sqrt(bestValue));
    }
  }
} // NearestCrease
} // namespace

double ColonPhantom::ExactSignedDistance(const Eigen::Vector3d& x) const
{
  const BoundarySearch search{ *this, this->Specification.Polyps, this->PolypCenters,
    this->S.front(), this->S.back(), x, this->Query(x) };
  double best = NearestSphereFoot(search);
  const double bound = BoundaryDistanceBound(search, best);
  const double nearestWall2 = NearestWallMinimum(search, bound, &best);
  NearestCrease(search, nearestWall2, &best);
  if (!std::isfinite(best))
  {
    return search.Q.SignedDistance; // nothing of the boundary within reach: the estimate
  }
  return search.Q.ImplicitValue > 0.0 ? best : -best;
} // ColonPhantom::ExactSignedDistance

ColonCenterline ColonPhantom::TrueCenterline() const
{
  const double length = this->ExitArcLength;
  const double step = this->Specification.CenterlineStep;
  std::vector<double> positions;
  const int n = static_cast<int>(std::floor(length / step + 1e-9));
  for (int k = 0; k <= n; ++k)
  {
    positions.push_back(k * step);
  }
  if (length - positions.back() > 1e-6 * step)
  {
    positions.push_back(length);
  }
  const std::size_t count = positions.size();
  ColonCenterline line;
  line.Points.resize(count);
  line.ArcLength = positions;
  line.Frames.resize(count);
  line.Radius.resize(count);
  // The radii (a brute-force search each) on the spec's threads, each taking every n-th point.
  const auto fill = [&](std::size_t first, std::size_t stride)
  {
    for (std::size_t k = first; k < count; k += stride)
    {
      const CurveGeometry g = this->Geometry(this->AtArcLength(positions[k]));
      line.Points[k] = g.Point;
      line.Frames[k] = g.Axes;
      // 0 where a collapse closes the lumen (the centerline point lies in tissue).
      line.Radius[k] =
        this->Query(g.Point).ImplicitValue >= 0.0 ? 0.0 : this->DistanceToWall(g.Point);
    }
  };
  const int hardware = static_cast<int>(std::thread::hardware_concurrency());
  const std::size_t threads = static_cast<std::size_t>(std::max(1,
    std::min(
      this->Specification.NumberOfThreads > 0 ? this->Specification.NumberOfThreads : hardware,
      static_cast<int>(count / 64) + 1)));
  std::vector<std::thread> workers;
  for (std::size_t w = 1; w < threads; ++w)
  {
    workers.emplace_back(fill, w, threads);
  }
  fill(0, threads);
  for (std::thread& w : workers)
  {
    w.join();
  }
  return line;
}

std::vector<ColonFeature> ColonPhantom::Features() const
{
  const ColonPhantomSpec& spec = this->Specification;
  std::vector<ColonFeature> features;
  // The wall's radius: R0, or its mean along the colon inside the volume.
  double meanRadius = spec.LumenRadius;
  if (!spec.RadiusProfile.empty())
  {
    const int steps = std::max(1, static_cast<int>(this->ExitArcLength));
    meanRadius = 0.0;
    for (int k = 0; k < steps; ++k)
    {
      meanRadius += this->LumenRadiusAt((k + 0.5) * this->ExitArcLength / steps) / steps;
    }
  }
  features.push_back({ 0, 0, -1, -1, 0.0, 0.0, this->ExitArcLength, 0.0, 1.0, meanRadius,
    this->CenterlinePoint(0.5 * this->ExitArcLength), "wall" });
  const int folds = static_cast<int>(spec.Folds.size());
  for (int k = 0; k < folds; ++k)
  {
    const ColonFold& f = spec.Folds[k];
    std::ostringstream description;
    if (f.AngularExtent >= 1.0)
    {
      description << "full-ring fold";
    }
    else
    {
      description << "partial fold (" << Num(f.AngularExtent) << " of the circumference)";
    }
    features.push_back(
      { k + 1, 1, -1, -1, f.ArcLength, f.AngularExtent >= 1.0 ? 0.0 : f.Angle, f.Width, f.Height,
        f.AngularExtent, 0.0, this->WallPoint(f.ArcLength, f.Angle), description.str() });
  }
  for (std::size_t p = 0; p < spec.Polyps.size(); ++p)
  {
    const ColonPolyp& polyp = spec.Polyps[p];
    int host = 0;
    for (int k = 0; k < folds; ++k)
    {
      if (InFoldRange(spec.Folds[k], polyp.ArcLength, polyp.Angle))
      {
        host = k + 1;
      }
    }
    std::string description = "polyp on the wall";
    if (polyp.Placement == PolypPlacement::FoldCrest)
    {
      description = "polyp on the crest of fold " + std::to_string(host);
    }
    else if (polyp.Placement == PolypPlacement::FoldSide)
    {
      description = "polyp on the side of fold " + std::to_string(host);
    }
    features.push_back({ folds + 1 + static_cast<int>(p), 2, static_cast<int>(polyp.Placement),
      host, polyp.ArcLength, WrapAngle(polyp.Angle), 2.0 * polyp.Radius, polyp.Radius,
      2.0 * polyp.Radius / (2.0 * Pi * this->WallRadius(polyp.ArcLength, polyp.Angle)),
      polyp.Radius, this->PolypCenters[p], description });
  }
  return features;
}

namespace
{
/// Per voxel of the slice at height z, the nearest of the coarse centerline samples within
/// reach: best2 (in: +inf everywhere) gets its squared distance, bestVertex its index; voxels
/// out of reach keep +inf. Rasterises a disc around each sample that reaches the slice.
void NearestCoarseSamples(const std::vector<Eigen::Vector3d>& points,
  const std::vector<int>& coarseVertices, double reach, const ColonPhantomSpec& spec, double z,
  float* best2, int* bestVertex)
{
  const int nx = spec.Dimensions[0], ny = spec.Dimensions[1];
  const double sx = spec.Spacing[0], sy = spec.Spacing[1];
  const double ox = spec.Origin[0], oy = spec.Origin[1];
  const double reach2 = reach * reach;
  for (int v : coarseVertices)
  {
    const Eigen::Vector3d& p = points[v];
    const double dz = p.z() - z;
    if (std::abs(dz) > reach)
    {
      continue;
    }
    const double disc = std::sqrt(reach2 - dz * dz);
    const int i0 = std::max(0, static_cast<int>(std::ceil((p.x() - disc - ox) / sx)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::floor((p.x() + disc - ox) / sx)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((p.y() - disc - oy) / sy)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::floor((p.y() + disc - oy) / sy)));
    if (i0 > i1 || j0 > j1)
    {
      continue;
    }
    for (int j = j0; j <= j1; ++j)
    {
      const double dy = oy + j * sy - p.y();
      const double dyz2 = dy * dy + dz * dz;
      float* row = best2 + std::size_t(j) * nx;
      int* rowVertex = bestVertex + std::size_t(j) * nx;
      for (int i = i0; i <= i1; ++i)
      {
        const double dx = ox + i * sx - p.x();
        const float d2 = static_cast<float>(dx * dx + dyz2);
        if (d2 <= reach2 && d2 < row[i])
        {
          row[i] = d2;
          rowVertex[i] = v;
        }
      }
    }
  }
} // NearestCoarseSamples

/// Adds the noise of slice k, from a generator seeded per slice: independent of threading.
void AddSliceNoise(const ColonPhantomSpec& spec, int k, float* sliceHU)
{
  if (spec.NoiseSigma > 0.0)
  {
    ZigguratNormal normal(SplitMix64(spec.RandomSeed ^ SplitMix64(std::uint64_t(k))));
    const double sigma = spec.NoiseSigma;
    for (std::size_t cell = 0, n = std::size_t(spec.Dimensions[0]) * spec.Dimensions[1]; cell < n;
         ++cell)
    {
      sliceHU[cell] = static_cast<float>(sliceHU[cell] + sigma * normal());
    }
  }
} // AddSliceNoise
} // namespace

void ColonPhantom::GenerateSlice(int k, float* sliceHU, int* sliceFeatureId, int* sliceFeatureType,
  float* best2, int* bestVertex, float* background, const float* backgroundXY) const
{
  const ColonPhantomSpec& spec = this->Specification;
  const int nx = spec.Dimensions[0], ny = spec.Dimensions[1];
  const double sx = spec.Spacing[0], sy = spec.Spacing[1];
  const double ox = spec.Origin[0], oy = spec.Origin[1];
  const double z = spec.Origin[2] + k * spec.Spacing[2];

  // 1. Nearest coarse centerline sample per voxel of the slice, for voxels within reach.
  const double reach = this->NearRadius + this->CoarseStride * SampleStep;
  const double reach2 = reach * reach;
  NearestCoarseSamples(this->Points, this->CoarseVertices, reach, spec, z, best2, bestVertex);

  // 2. Values: tube coordinates near the tube, plain tissue or outside air elsewhere. The
  // body is a cylinder, so its values repeat: along z (precomputed) or along y (per row).
  if (!backgroundXY)
  {
    for (int i = 0; i < nx; ++i)
    {
      background[i] = static_cast<float>(this->HU(std::numeric_limits<double>::infinity(),
        this->BodySignedDistance(Eigen::Vector3d(ox + i * sx, oy, z)), spec.LumenAirHU));
    }
    for (int j = 1; j < ny; ++j)
    {
      std::copy(background, background + nx, background + std::size_t(j) * nx);
    }
    backgroundXY = background;
  }
  const int window = this->CoarseStride + this->CoarseStride / 2;
  const bool bowel = spec.SmallBowel.Enabled && z >= this->BowelLow.z() && z <= this->BowelHigh.z();
  const double near2 = this->NearRadius * this->NearRadius;
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const std::size_t cell = std::size_t(j) * nx + i;
      float value = backgroundXY[cell];
      int id = 0, type = 0;
      if (best2[cell] <= reach2)
      {
        const Eigen::Vector3d x(ox + i * sx, oy + j * sy, z);
        const int v = bestVertex[cell];
        const ColonWallQuery q = this->Evaluate(x, this->Project(x, v - window, v + window));
        if (q.RadialDistance * q.RadialDistance <= near2)
        {
          value = static_cast<float>(this->HU(
            q.SignedDistance, q.BodyDistance, this->LumenValue(x, q.ArcLength, q.RadialDistance)));
          id = q.FeatureId;
          type = q.FeatureType;
        }
        best2[cell] = std::numeric_limits<float>::infinity();
      }
      if (bowel)
      {
        value = static_cast<float>(
          this->AddSmallBowel(Eigen::Vector3d(ox + i * sx, oy + j * sy, z), value));
      }
      sliceHU[cell] = value;
      if (sliceFeatureId)
      {
        sliceFeatureId[cell] = id;
      }
      if (sliceFeatureType)
      {
        sliceFeatureType[cell] = type;
      }
    }
  }

  // 3. Noise.
  AddSliceNoise(spec, k, sliceHU);
} // ColonPhantom::GenerateSlice

bool ColonPhantom::GenerateVolume(
  float* hu, int* featureId, int* featureType, const ColonProgressCallback& progress) const
{
  if (!hu)
  {
    throw std::invalid_argument("Colon CT Phantom: GenerateVolume needs an HU array.");
  }
  return this->GenerateSlices(
    0, this->Specification.Dimensions[2], hu, featureId, featureType, progress);
}

bool ColonPhantom::GenerateSlices(int firstSlice, int numberOfSlices, float* hu, int* featureId,
  int* featureType, const ColonProgressCallback& progress) const
{
  const ColonPhantomSpec& spec = this->Specification;
  if (!hu)
  {
    throw std::invalid_argument("Colon CT Phantom: GenerateSlices needs an HU array.");
  }
  if (firstSlice < 0 || numberOfSlices < 1 || numberOfSlices > spec.Dimensions[2] - firstSlice)
  {
    throw std::invalid_argument("Colon CT Phantom: slices " + std::to_string(firstSlice) + " to " +
      std::to_string(firstSlice + numberOfSlices - 1) + " are not all in the volume's 0 to " +
      std::to_string(spec.Dimensions[2] - 1) + ".");
  }
  const int nz = numberOfSlices;
  const std::size_t sliceSize = std::size_t(spec.Dimensions[0]) * spec.Dimensions[1];
  int threads = spec.NumberOfThreads > 0 ? spec.NumberOfThreads
                                         : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, nz);

  // Per-thread scratch: nearest coarse sample per voxel of a slice (reset after use).
  std::vector<std::vector<float>> best2(
    threads, std::vector<float>(sliceSize, std::numeric_limits<float>::infinity()));
  std::vector<std::vector<int>> bestVertex(threads, std::vector<int>(sliceSize, 0));
  std::vector<std::vector<float>> background(threads, std::vector<float>(sliceSize));
  std::vector<float> backgroundXY;
  if (this->BodyAxis == 2)
  {
    backgroundXY.resize(sliceSize);
    for (int j = 0; j < spec.Dimensions[1]; ++j)
    {
      for (int i = 0; i < spec.Dimensions[0]; ++i)
      {
        const Eigen::Vector3d x(
          spec.Origin[0] + i * spec.Spacing[0], spec.Origin[1] + j * spec.Spacing[1], 0.0);
        backgroundXY[std::size_t(j) * spec.Dimensions[0] + i] = static_cast<float>(this->HU(
          std::numeric_limits<double>::infinity(), this->BodySignedDistance(x), spec.LumenAirHU));
      }
    }
  }

  std::atomic<int> next(0), done(0);
  std::atomic<bool> abort(false);
  const auto work = [&](int thread, bool reports)
  {
    for (;;)
    {
      if (abort.load())
      {
        return;
      }
      const int slab = next.fetch_add(1); // the slice's index in the arrays
      if (slab >= nz)
      {
        return;
      }
      const std::size_t offset = std::size_t(slab) * sliceSize;
      this->GenerateSlice(firstSlice + slab, hu + offset, featureId ? featureId + offset : nullptr,
        featureType ? featureType + offset : nullptr, best2[thread].data(),
        bestVertex[thread].data(), background[thread].data(),
        backgroundXY.empty() ? nullptr : backgroundXY.data());
      const int finished = done.fetch_add(1) + 1;
      if (reports && progress && !progress(double(finished) / nz))
      {
        abort.store(true);
      }
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t)
  {
    workers.emplace_back(work, t, false);
  }
  work(0, true); // the calling thread works too and is the only one that reports progress
  for (std::thread& w : workers)
  {
    w.join();
  }
  return !abort.load();
}

double ColonCenterlineLength(const ColonPhantomSpec& spec)
{
  ColonPhantomSpec geometry = spec;
  geometry.Folds.clear();
  geometry.Polyps.clear();
  return ColonPhantom(geometry).CenterlineLength();
}

namespace
{
/// The layout's own numbers: a fold count of 0 or more, finite sizes, a radius of 0 or more.
void ValidateLayout(const ColonFeatureLayout& layout)
{
  if (layout.NumberOfFolds < 0)
  {
    Fail("NumberOfFolds must be 0 or more (got " + std::to_string(layout.NumberOfFolds) + ").");
  }
  if (!Finite(layout.FoldHeight) || !Finite(layout.FoldWidth) || !Finite(layout.PolypRadius))
  {
    Fail("the fold height, fold width and polyp radius must be finite (mm).");
  }
  const std::vector<double>& angles = layout.PartialFoldAngles;
  if (!Finite(layout.PolypAngleOffset) ||
    !std::all_of(angles.begin(), angles.end(), [](double a) { return Finite(a); }))
  {
    Fail("the partial folds' angles and the polyps' angle offset must be finite (rad).");
  }
  if (layout.PolypRadius < 0.0)
  {
    Fail("PolypRadius must be positive (got " + Mm(layout.PolypRadius) +
      "), or 0 for no polyps; clinically relevant polyps are 3 to 5 mm in radius.");
  }
  if (layout.PolypGroupStride < 1)
  {
    Fail("PolypGroupStride must be 1 (polyps in every group of four folds) or more (got " +
      std::to_string(layout.PolypGroupStride) + ").");
  }
  for (int index : layout.PartialFoldIndices)
  {
    if (index < 0 || index >= layout.NumberOfFolds)
    {
      Fail("PartialFoldIndices has fold " + std::to_string(index) + ", but the folds are 0 to " +
        std::to_string(layout.NumberOfFolds - 1) + ": give indices of existing folds.");
    }
  }
} // ValidateLayout

/// Whether the layout makes fold i partial: one of PartialFoldIndices, or every third.
bool IsPartialFold(const ColonFeatureLayout& layout, int i)
{
  const std::vector<int>& chosen = layout.PartialFoldIndices;
  if (!chosen.empty())
  {
    return std::find(chosen.begin(), chosen.end(), i) != chosen.end();
  }
  return layout.PartialFolds && i % 3 == 1;
} // IsPartialFold

/// How far from the face at arc length s a fold must stay: half its width w plus how far an
/// oblique face cuts the tube, plus 1 mm.
double FaceMargin(const ColonPhantom& geometry, double s, double w, double lumenRadius)
{
  const Eigen::Vector3d t = geometry.FrameAt(s).Tangent.cwiseAbs();
  const double c = std::max(t.maxCoeff(), 0.45);
  const double tangentOfObliquity = std::sqrt(std::max(0.0, 1.0 - c * c)) / c;
  return 0.5 * std::max(w, 0.0) + lumenRadius * tangentOfObliquity + 1.0;
} // FaceMargin

/// Polyps in groups of four folds (see LayOutColonFeatures), with fewer folds one polyp of each
/// placement where there is a fold for it. pitch is the folds' spacing along s, end where the
/// last may reach, length the centerline's length in the volume.
void PlacePolyps(
  ColonPhantomSpec& spec, const ColonFeatureLayout& layout, double pitch, double end, double length)
{
  const int n = layout.NumberOfFolds;
  const double w = layout.FoldWidth;
  const double r = layout.PolypRadius;
  const double offset = layout.PolypAngleOffset;
  const auto fullAngle = [&](int fold, double angle)
  {
    const ColonFold& f = spec.Folds[fold];
    return f.AngularExtent >= 1.0 ? WrapAngle(angle + offset) : f.Angle;
  };
  const auto wallPolyp = [&](double s, double angle) {
    spec.Polyps.push_back({ s, WrapAngle(angle + offset), r, PolypPlacement::Wall });
  };
  const auto crestPolyp = [&](int fold, double angle)
  {
    spec.Polyps.push_back(
      { spec.Folds[fold].ArcLength, fullAngle(fold, angle), r, PolypPlacement::FoldCrest });
  };
  const auto sidePolyp = [&](int fold, double angle)
  {
    spec.Polyps.push_back({ spec.Folds[fold].ArcLength - 0.25 * w, fullAngle(fold, angle), r,
      PolypPlacement::FoldSide });
  };
  if (n >= 2 && pitch - w < 2.0 * r + 2.0)
  {
    Fail("PolypRadius " + Mm(r) + " leaves no room for a polyp on the wall between folds (" +
      Mm(pitch - w) + " between them): use fewer or narrower folds, or smaller polyps.");
  }
  if (n == 0)
  {
    wallPolyp(0.5 * length, 0.5 * Pi);
  }
  else if (n == 1)
  {
    wallPolyp(end, 0.5 * Pi);
    crestPolyp(0, Pi);
    sidePolyp(0, 0.0);
  }
  else if (n == 2)
  {
    wallPolyp(0.5 * (spec.Folds[0].ArcLength + spec.Folds[1].ArcLength), 0.5 * Pi);
    crestPolyp(0, Pi);
    sidePolyp(1, -0.5 * Pi);
  }
  else if (n == 3)
  {
    wallPolyp(0.5 * (spec.Folds[0].ArcLength + spec.Folds[1].ArcLength), 0.5 * Pi);
    crestPolyp(2, Pi);
    sidePolyp(2, 0.0);
  }
  else
  {
    for (int i = 0; i < n; ++i)
    {
      const double turn = 0.4 * Pi * (i / 4); // vary the angles from group to group
      if ((i / 4) % layout.PolypGroupStride != 0)
      {
        continue;
      }
      if (i % 4 == 0 && i + 1 < n)
      {
        wallPolyp(0.5 * (spec.Folds[i].ArcLength + spec.Folds[i + 1].ArcLength), 0.5 * Pi + turn);
      }
      else if (i % 4 == 2)
      {
        crestPolyp(i, Pi + turn);
      }
      else if (i % 4 == 3)
      {
        sidePolyp(i, -0.5 * Pi + turn);
      }
    }
  }
} // PlacePolyps
} // namespace

void LayOutColonFeatures(ColonPhantomSpec& spec, const ColonFeatureLayout& layout)
{
  ValidateLayout(layout);
  ColonPhantomSpec geometrySpec = spec;
  geometrySpec.Folds.clear();
  geometrySpec.Polyps.clear();
  const ColonPhantom geometry(geometrySpec);
  const double length = geometry.CenterlineLength();
  const int n = layout.NumberOfFolds;
  const double w = layout.FoldWidth;

  // Folds evenly between the faces' margins, the chosen ones partial.
  const double start = FaceMargin(geometry, 0.0, w, geometry.LumenRadiusAt(0.0));
  const double end = length - FaceMargin(geometry, length, w, geometry.LumenRadiusAt(length));
  spec.Folds.clear();
  spec.Polyps.clear();
  const double pitch = n > 0 ? (end - start) / n : 0.0;
  if (n > 0 && !(pitch >= w))
  {
    Fail(std::to_string(n) + " folds of width " + Mm(w) + " do not fit along the " + Mm(length) +
      " of colon inside the volume: use fewer or narrower folds, or a longer volume.");
  }
  int partial = 0;
  for (int i = 0; i < n; ++i)
  {
    ColonFold fold{ start + (i + 0.5) * pitch, w, layout.FoldHeight, 1.0, 0.0 };
    if (IsPartialFold(layout, i))
    {
      const std::vector<double>& angles = layout.PartialFoldAngles;
      fold.AngularExtent = 1.0 / 3.0;
      fold.Angle = WrapAngle(angles.empty() ? 2.0 * Pi / 3.0 * (partial % 3)
                                            : angles[partial % static_cast<int>(angles.size())]);
      ++partial;
    }
    spec.Folds.push_back(fold);
  }
  if (layout.PolypRadius > 0.0)
  {
    PlacePolyps(spec, layout, pitch, end, length);
  }
  ColonPhantom check(spec); // validates the result
} // LayOutColonFeatures

void AddRealisticFeatures(ColonPhantomSpec& spec)
{
  const std::size_t folds = spec.Folds.size();
  if (folds < 2)
  {
    Fail("the realistic features need at least 2 folds (the collapse lies between the last "
         "two): lay out more folds.");
  }
  ColonPhantomSpec plain = spec;
  plain.Fluid = ColonTaggedFluid();
  plain.Collapse = ColonCollapse();
  plain.SmallBowel = ColonSmallBowel();
  plain.Catheter = ColonCatheter();
  const ColonPhantom geometry(plain);
  const double length = geometry.CenterlineLength();
  const double r0 = spec.LumenRadius;
  const Eigen::Vector3d down(0.0, 1.0, 0.0); // gravity: posterior for a supine patient

  // Tagged fluid half a lumen radius deep at the lowest point of the lumen.
  double lowest = -std::numeric_limits<double>::infinity();
  for (double s = 0.0; s <= length; s += 0.5)
  {
    const Eigen::Vector3d t = geometry.FrameAt(s).Tangent;
    const double across = std::sqrt(std::max(0.0, 1.0 - t.dot(down) * t.dot(down)));
    lowest = std::max(lowest, geometry.CenterlinePoint(s).dot(down) + r0 * across);
  }
  spec.Fluid.Enabled = true;
  spec.Fluid.HU = 700.0;
  spec.Fluid.Gravity = { { down.x(), down.y(), down.z() } };
  spec.Fluid.Level = lowest - 0.5 * r0;

  // The collapse between the last two folds, 2 mm clear of each.
  const ColonFold& before = spec.Folds[folds - 2];
  const ColonFold& after = spec.Folds[folds - 1];
  const double gapLow = before.ArcLength + 0.5 * before.Width;
  const double gapHigh = after.ArcLength - 0.5 * after.Width;
  const double width = std::min(20.0, gapHigh - gapLow - 4.0);
  if (width < 8.0)
  {
    Fail("the last two folds are too close for a collapse between them (" + Mm(gapHigh - gapLow) +
      " apart, 12 mm needed): use fewer folds or a longer volume.");
  }
  spec.Collapse = { true, 0.5 * (gapLow + gapHigh), width, r0 + 3.0 };

  // The catheter: up to 25 mm in, ending 3 mm before the second fold's base.
  spec.Catheter.Enabled = true;
  spec.Catheter.TipArcLength =
    std::min(25.0, spec.Folds[1].ArcLength - 0.5 * spec.Folds[1].Width - 3.0);

  // The small bowel half-way along, 4 mm from the wall on the side away from gravity, along
  // the colon's tangent there.
  const double sMid = 0.5 * length;
  const Frame frame = geometry.FrameAt(sMid);
  const Eigen::Vector3d up = (-down + down.dot(frame.Tangent) * frame.Tangent).normalized();
  const double radius = std::max(6.0, 0.5 * r0);
  const double bowelLength = 2.5 * r0;
  const Eigen::Vector3d centre = geometry.CenterlinePoint(sMid) + (r0 + 4.0 + radius) * up;
  const Eigen::Vector3d start = centre - 0.5 * bowelLength * frame.Tangent;
  const Eigen::Vector3d end = centre + 0.5 * bowelLength * frame.Tangent;
  spec.SmallBowel = { true, { { start.x(), start.y(), start.z() } },
    { { end.x(), end.y(), end.z() } }, radius };
  ColonPhantom check(spec); // validates the result
} // AddRealisticFeatures

namespace
{
/// The whole colon's volume, path and radius profile (no features yet). The radius changes
/// where the anatomy does, at fractions of the centerline's length inside the volume taken
/// from the path's corners: rectum 16 mm, sigmoid 12 mm, descending colon 13 mm, transverse
/// colon 15 mm, ascending colon 18 mm, caecum 22 mm, each change over about 4 % of the length.
ColonPhantomSpec WholeColonSpec()
{
  ColonPhantomSpec spec;
  spec.Dimensions = { { 512, 512, 600 } };
  spec.Spacing = { { 0.7, 0.7, 1.0 } };
  spec.Shape = ColonPathShape::WholeColon;
  spec.LumenRadius = 12.0;
  const double length = ColonCenterlineLength(spec);
  const double knots[][2] = { { 0.055, 16.0 }, { 0.095, 12.0 }, { 0.30, 12.0 }, { 0.34, 13.0 },
    { 0.44, 13.0 }, { 0.49, 15.0 }, { 0.70, 15.0 }, { 0.74, 18.0 }, { 0.87, 18.0 },
    { 0.92, 22.0 } };
  for (const auto& k : knots)
  {
    spec.RadiusProfile.push_back({ k[0] * length, k[1] });
  }
  return spec;
} // WholeColonSpec
} // namespace

ColonPhantomSpec ColonPhantomPresetSpec(ColonPhantomPreset preset)
{
  ColonPhantomSpec spec;
  switch (preset)
  {
    case ColonPhantomPreset::Test:
    case ColonPhantomPreset::PartialFolds:
      break;
    case ColonPhantomPreset::Realistic:
      spec.Dimensions = { { 80, 80, 120 } };
      break;
    case ColonPhantomPreset::Benchmark:
    case ColonPhantomPreset::RealisticBenchmark:
      spec.Dimensions = { { 512, 512, 400 } };
      spec.Spacing = { { 0.7, 0.7, 1.0 } };
      spec.LumenRadius = 12.0;
      break;
    case ColonPhantomPreset::SharpBend:
      spec.Dimensions = { { 128, 64, 112 } };
      spec.Spacing = { { 0.8, 0.8, 1.0 } };
      spec.Shape = ColonPathShape::SharpBend;
      break;
    case ColonPhantomPreset::WholeColon:
      spec = WholeColonSpec();
      break;
    default:
      Fail("unknown preset: use Test, Benchmark, SharpBend, PartialFolds, Realistic, "
           "RealisticBenchmark or WholeColon.");
  }
  LayOutColonFeatures(spec, ColonPhantomPresetLayout(preset));
  if (preset == ColonPhantomPreset::Realistic || preset == ColonPhantomPreset::RealisticBenchmark)
  {
    AddRealisticFeatures(spec);
  }
  return spec;
}

ColonFeatureLayout ColonPhantomPresetLayout(ColonPhantomPreset preset)
{
  ColonFeatureLayout layout;
  if (preset == ColonPhantomPreset::Benchmark || preset == ColonPhantomPreset::RealisticBenchmark)
  {
    layout.NumberOfFolds = 16;
  }
  if (preset == ColonPhantomPreset::WholeColon)
  {
    // Two folds in three partial (a third of the circumference each, at 0, 120 and 240
    // degrees in turn), polyps in every fourth group of four folds.
    layout.NumberOfFolds = 66;
    for (int i = 0; i < layout.NumberOfFolds; ++i)
    {
      if (i % 3 != 0)
      {
        layout.PartialFoldIndices.push_back(i);
      }
    }
    layout.PolypGroupStride = 4;
  }
  if (preset == ColonPhantomPreset::PartialFolds)
  {
    // Clear of the main job's default cut, at about 100 degrees here (Phantoms.md).
    layout.PartialFoldIndices = { 1, 2, 3 };
    layout.PartialFoldAngles = { 0.0, -0.5 * Pi, -5.0 * Pi / 6.0 };
    layout.PolypAngleOffset = Pi;
  }
  return layout;
}

} // namespace foldremoval
