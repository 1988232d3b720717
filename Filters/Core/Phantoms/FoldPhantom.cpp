#include "FoldPhantom.h"

#include "ProgressReporter.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace foldremoval
{
namespace
{
constexpr double Pi = 3.14159265358979323846;
constexpr double TwoPi = 2.0 * Pi;

/// Largest mesh the source builds; beyond that the spacing is almost surely a typo.
constexpr double MaxVertices = 20e6;

/// The rectangle of grid cells cut out around a polyp reaches this many spacings beyond the
/// sphere's largest footprint, so the transition rings have room.
constexpr double PatchMarginSpacings = 2.0;
/// Where there is room, the rectangle reaches this fraction of the radius beyond the rim, so
/// that the band between the round rim and the square boundary is of nearly even width (the
/// diagonal width sqrt(2) 1.5 r - r is about twice the straight one, 0.5 r).
constexpr double PreferredMargin = 0.5;

/// Features must span at least this many mesh edges.
constexpr double MinEdgesPerFeature = 4.0;
// The progress fractions where the building steps begin (the grid's rows dominate the time).
constexpr double GridVerticesStart = 0.0;
constexpr double GridTrianglesStart = 0.6;
constexpr double PolypPatchesStart = 0.8;
constexpr double StoreStart = 0.95;

/// Angular sampling used to measure ring lengths and to check a polyp's rim.
constexpr int RimSampleCount = 720;
/// Polar-angle steps of the scan that brackets a rim before the bisection.
constexpr int RimScanSteps = 256;

[[noreturn]] void Fail(const std::string& message)
{
  throw std::invalid_argument(message);
}

std::string Mm(double value)
{
  std::ostringstream s;
  s.precision(6);
  s << value << " mm";
  return s.str();
}

bool Finite(double v)
{
  return std::isfinite(v);
}

/// A fold with its span in y resolved.
struct Fold
{
  double X0, Width, Height;
  double YLow, YHigh;
  double Taper; ///< length of the raised-cosine ramp at each end of the span; 0 = full width
};

/// The fold with its span in y: the full sheet width, or Extent of it around CenterY.
Fold ResolveFold(const FoldPhantomSpec& spec, const FoldSpec& f)
{
  Fold fold{ f.Position, f.Width, f.Height, 0.0, spec.WidthY, 0.0 };
  if (f.Extent < 1.0)
  {
    const double center = f.CenterY < 0 ? 0.5 * spec.WidthY : f.CenterY;
    const double span = f.Extent * spec.WidthY;
    fold.YLow = center - 0.5 * span;
    fold.YHigh = center + 0.5 * span;
    fold.Taper = std::min(f.Width, 0.5 * span);
  }
  return fold;
}

/// The analytic wall without polyps: height, gradient and which fold a point belongs to.
class Wall
{
public:
  explicit Wall(const FoldPhantomSpec& spec)
  {
    for (const FoldSpec& f : spec.Folds)
    {
      this->Folds.push_back(ResolveFold(spec, f));
    }
  }

  /// T(y) of the header, and its derivative.
  static double Taper(const Fold& f, double y, double* derivative = nullptr)
  {
    if (derivative)
    {
      *derivative = 0.0;
    }
    if (f.Taper <= 0.0)
    {
      return 1.0;
    }
    const double fromLow = y - f.YLow;
    const double fromHigh = f.YHigh - y;
    const double d = std::min(fromLow, fromHigh);
    if (d <= 0.0)
    {
      return 0.0;
    }
    if (d >= f.Taper)
    {
      return 1.0;
    }
    const double a = Pi * d / f.Taper;
    if (derivative)
    {
      *derivative = 0.5 * Pi / f.Taper * std::sin(a) * (fromLow < fromHigh ? 1.0 : -1.0);
    }
    return 0.5 * (1.0 - std::cos(a));
  }

  double Height(double x, double y) const
  {
    double z = 0.0;
    for (const Fold& f : this->Folds)
    {
      // Strict: sin(pi) is not exactly 0 in floating point, the feet of a fold must be.
      if (x > f.X0 && x < f.X0 + f.Width)
      {
        z += f.Height * std::sin(Pi * (x - f.X0) / f.Width) * Taper(f, y);
      }
    }
    return z;
  }

  /// Normal towards the lumen. On a fold's foot line the slope jumps; there the normal is
  /// that of the mean slope of both sides.
  Eigen::Vector3d Normal(double x, double y) const
  {
    double gx = 0.0, gy = 0.0;
    for (const Fold& f : this->Folds)
    {
      if (x < f.X0 || x > f.X0 + f.Width)
      {
        continue;
      }
      const double oneSided = (x == f.X0 || x == f.X0 + f.Width) ? 0.5 : 1.0;
      const double a = Pi * (x - f.X0) / f.Width;
      double dT = 0.0;
      const double t = Taper(f, y, &dT);
      gx += oneSided * f.Height * Pi / f.Width * std::cos(a) * t;
      gy += f.Height * std::sin(a) * dT;
    }
    return Eigen::Vector3d(-gx, -gy, 1.0).normalized();
  }

  /// Index of the fold whose ridge (height > 0) contains (x, y), or -1 for the flat wall.
  int FoldAt(double x, double y) const
  {
    for (std::size_t k = 0; k < this->Folds.size(); ++k)
    {
      const Fold& f = this->Folds[k];
      if (x > f.X0 && x < f.X0 + f.Width && Taper(f, y) > 0.0)
      {
        return static_cast<int>(k);
      }
    }
    return -1;
  }

  std::vector<Fold> Folds;
};

/// Fails with "<what> must be a positive, finite length (got v): <fix>" unless v is one.
void RequirePositiveLength(double v, const std::string& what, const std::string& fix)
{
  if (!Finite(v) || v <= 0.0)
  {
    std::ostringstream s;
    s << what << " must be a positive, finite length (got " << v << "): " << fix;
    Fail(s.str());
  }
} // RequirePositiveLength

/// The sheet: positive sizes, a spacing that resolves it and a vertex count below MaxVertices.
void ValidateSheet(const FoldPhantomSpec& spec)
{
  RequirePositiveLength(spec.LengthX, "The sheet length (x)", "set it to e.g. 80 mm.");
  RequirePositiveLength(spec.WidthY, "The sheet width (y)", "set it to e.g. 40 mm.");
  RequirePositiveLength(spec.Spacing, "The mesh spacing", "set it to e.g. 0.4 mm.");
  const double h = spec.Spacing;
  if (spec.LengthX < MinEdgesPerFeature * h || spec.WidthY < MinEdgesPerFeature * h)
  {
    Fail("The mesh spacing " + Mm(h) + " is larger than a quarter of the sheet (" +
      Mm(spec.LengthX) + " x " + Mm(spec.WidthY) + "): make the spacing smaller.");
  }
  const double vertices = (spec.LengthX / h + 2.0) * (spec.WidthY / h + 2.0);
  if (vertices > MaxVertices)
  {
    std::ostringstream s;
    s << "The mesh spacing " << Mm(h) << " would give about " << vertices / 1e6
      << " million vertices (at most 20 million are allowed): make the spacing larger or the "
         "sheet smaller.";
    Fail(s.str());
  }
} // ValidateSheet

/// Fold k on its own: finite and positive sizes, inside the sheet (to tol), resolved by the
/// spacing. Returns it with its span in y.
Fold ValidateFold(const FoldPhantomSpec& spec, std::size_t k, double tol)
{
  const double h = spec.Spacing;
  const FoldSpec& f = spec.Folds[k];
  const std::string name = "Fold " + std::to_string(k + 1);
  if (!Finite(f.Position))
  {
    Fail(name + " has a non-finite position: give x0 in mm, within the sheet.");
  }
  RequirePositiveLength(f.Width, name + "'s width", "give the ridge's extent in x, e.g. 20 mm.");
  RequirePositiveLength(f.Height, name + "'s height", "give the crest's height, e.g. 5 mm.");
  if (f.Width > spec.LengthX)
  {
    Fail(name + " is wider (" + Mm(f.Width) + ") than the sheet is long (" + Mm(spec.LengthX) +
      "): make the fold narrower or the sheet longer.");
  }
  if (f.Position < -tol || f.Position + f.Width > spec.LengthX + tol)
  {
    Fail(name + " spans x = " + Mm(f.Position) + " to " + Mm(f.Position + f.Width) +
      ", outside the sheet (0 to " + Mm(spec.LengthX) +
      "): move it (0 <= x0 <= length - width) or make the sheet longer.");
  }
  if (f.Width < MinEdgesPerFeature * h)
  {
    Fail("The mesh spacing " + Mm(h) + " is too coarse for " + name + " (width " + Mm(f.Width) +
      "): make the spacing at most a quarter of the fold's width.");
  }
  if (!Finite(f.Extent) || f.Extent <= 0.0 || f.Extent > 1.0)
  {
    std::ostringstream s;
    s << name << "'s extent must be a fraction of the sheet width in (0, 1] (got " << f.Extent
      << "): use 1 for a fold across the whole sheet, about 0.33 for a partial fold.";
    Fail(s.str());
  }
  if (!Finite(f.CenterY))
  {
    Fail(name + "'s centre in y is not finite: give it in mm, or -1 for the sheet's centre.");
  }
  const Fold resolved = ResolveFold(spec, f);
  if (resolved.YLow < -tol || resolved.YHigh > spec.WidthY + tol)
  {
    Fail(name + " spans y = " + Mm(resolved.YLow) + " to " + Mm(resolved.YHigh) +
      ", outside the sheet (0 to " + Mm(spec.WidthY) +
      "): move its centre in y or reduce its extent.");
  }
  if (resolved.YHigh - resolved.YLow < MinEdgesPerFeature * h)
  {
    Fail("The mesh spacing " + Mm(h) + " is too coarse for " + name + "'s span in y (" +
      Mm(resolved.YHigh - resolved.YLow) + "): make the spacing smaller or the extent larger.");
  }
  return resolved;
} // ValidateFold

/// Every fold (ValidateFold), none overlapping an earlier one.
void ValidateFolds(const FoldPhantomSpec& spec, double tol)
{
  std::vector<Fold> folds; // the valid ones so far
  for (std::size_t k = 0; k < spec.Folds.size(); ++k)
  {
    const Fold resolved = ValidateFold(spec, k, tol);
    for (std::size_t l = 0; l < folds.size(); ++l)
    {
      const Fold& g = folds[l];
      const bool xOverlap =
        resolved.X0 < g.X0 + g.Width - tol && g.X0 < resolved.X0 + resolved.Width - tol;
      const bool yOverlap = resolved.YLow < g.YHigh - tol && g.YLow < resolved.YHigh - tol;
      if (xOverlap && yOverlap)
      {
        Fail("Folds " + std::to_string(l + 1) + " and " + std::to_string(k + 1) +
          " overlap: move them apart in x (or, for partial folds, in y).");
      }
    }
    folds.push_back(resolved);
  }
} // ValidateFolds

/// Every polyp: a finite centre, a diameter of at least MinEdgesPerFeature spacings, and its
/// mesh (the rim plus PatchMarginSpacings) inside the sheet, to tol.
void ValidatePolyps(const FoldPhantomSpec& spec, double tol)
{
  const double h = spec.Spacing;
  for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
  {
    const PolypSpec& p = spec.Polyps[k];
    const std::string name = "Polyp " + std::to_string(k + 1);
    if (!Finite(p.CenterX) || !Finite(p.CenterY))
    {
      Fail(name + " has a non-finite centre: give (x, y) in mm, within the sheet.");
    }
    RequirePositiveLength(
      p.Radius, name + "'s radius", "give it in mm, e.g. 4 mm (an 8 mm polyp).");
    if (2.0 * p.Radius < MinEdgesPerFeature * h)
    {
      Fail("The mesh spacing " + Mm(h) + " is too coarse for " + name + " (diameter " +
        Mm(2.0 * p.Radius) +
        "): make the spacing at most a quarter of the diameter, better a "
        "twentieth.");
    }
    const double reach = p.Radius + PatchMarginSpacings * h;
    if (p.CenterX - reach < -tol || p.CenterX + reach > spec.LengthX + tol ||
      p.CenterY - reach < -tol || p.CenterY + reach > spec.WidthY + tol)
    {
      Fail(name + " at (" + Mm(p.CenterX) + ", " + Mm(p.CenterY) + ") with radius " + Mm(p.Radius) +
        " reaches outside the sheet (0 to " + Mm(spec.LengthX) + " in x, 0 to " + Mm(spec.WidthY) +
        " in y; its mesh needs " + Mm(PatchMarginSpacings * h) +
        " beyond the rim): move it inwards, make it smaller or the sheet larger.");
    }
  }
} // ValidatePolyps

/// Checks the whole spec; the first problem found throws.
void ValidateSpec(const FoldPhantomSpec& spec)
{
  ValidateSheet(spec);
  const double tol = 1e-9 * std::max(spec.LengthX, spec.WidthY);
  ValidateFolds(spec, tol);
  ValidatePolyps(spec, tol);
} // ValidateSpec

/// Grid lines on [0, length] through every break (merged when closer than half a spacing),
/// with uniform intervals of about `spacing` between consecutive breaks.
std::vector<double> GridLines(double length, std::vector<double> breaks, double spacing)
{
  breaks.push_back(0.0);
  breaks.push_back(length);
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> kept{ 0.0 };
  for (double b : breaks)
  {
    if (b <= 0.0 || b >= length)
    {
      continue;
    }
    if (b - kept.back() >= 0.5 * spacing && length - b >= 0.5 * spacing)
    {
      kept.push_back(b);
    }
  }
  kept.push_back(length);

  std::vector<double> lines{ 0.0 };
  for (std::size_t k = 0; k + 1 < kept.size(); ++k)
  {
    const double a = kept[k], b = kept[k + 1];
    const int n = std::max(1, static_cast<int>(std::lround((b - a) / spacing)));
    for (int i = 1; i < n; ++i)
    {
      lines.push_back(a + (b - a) * i / n);
    }
    lines.push_back(b);
  }
  return lines;
}

/// The grid index range [low, high] of the smallest grid-aligned interval containing
/// [from, to]; the lines must include values at or beyond both ends.
std::pair<int, int> EnclosingLines(const std::vector<double>& lines, double from, double to)
{
  const double tol = 1e-9 * (lines.back() - lines.front());
  int low = 0;
  while (low + 1 < static_cast<int>(lines.size()) && lines[low + 1] <= from + tol)
  {
    ++low;
  }
  int high = static_cast<int>(lines.size()) - 1;
  while (high - 1 >= 0 && lines[high - 1] >= to - tol)
  {
    --high;
  }
  return { low, high };
}

/// A closed ring of vertices around a polyp's axis, in increasing azimuth.
struct Ring
{
  std::vector<int> Vertices;
  std::vector<double> Azimuths; ///< in [0, 2 pi), increasing
};

/// Azimuth wrapped into [0, 2 pi).
double WrapAzimuth(double phi)
{
  phi = std::fmod(phi, TwoPi);
  return phi < 0.0 ? phi + TwoPi : phi;
}

/// The mesh under construction: vertices with labels and normals, and triangles.
struct MeshBuilder
{
  std::vector<Eigen::Vector3d> Points;
  std::vector<Eigen::Vector3d> Normals;
  std::vector<int> FeatureId, FeatureType;
  std::vector<Eigen::Vector3i> Triangles;

  int Add(const Eigen::Vector3d& p, const Eigen::Vector3d& n, int id, int type)
  {
    this->Points.push_back(p);
    this->Normals.push_back(n);
    this->FeatureId.push_back(id);
    this->FeatureType.push_back(type);
    return static_cast<int>(this->Points.size()) - 1;
  }
};

/// Whether triangle (a, b, c) faces the same way as its vertices' normals (else it folds over).
bool FacesOutward(const MeshBuilder& mesh, int a, int b, int c)
{
  const Eigen::Vector3d& pa = mesh.Points[a];
  const Eigen::Vector3d normal = (mesh.Points[b] - pa).cross(mesh.Points[c] - pa);
  return normal.dot(mesh.Normals[a] + mesh.Normals[b] + mesh.Normals[c]) > 0.0;
}

/// Smallest angle of triangle (a, b, c), radians.
double MinAngle(const MeshBuilder& mesh, int a, int b, int c)
{
  const Eigen::Vector3d& pa = mesh.Points[a];
  const Eigen::Vector3d& pb = mesh.Points[b];
  const Eigen::Vector3d& pc = mesh.Points[c];
  const auto angle = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v)
  { return std::atan2(u.cross(v).norm(), u.dot(v)); };
  return std::min({ angle(pb - pa, pc - pa), angle(pc - pb, pa - pb), angle(pa - pc, pb - pc) });
}

/// Triangulates the band between two rings around the same axis (inner ring first) with
/// triangles counter-clockwise seen from outside. Walks both rings at once; at each step it
/// closes a triangle on the current inner-outer edge with the next vertex of one ring: the
/// one giving the shorter new edge among those that do not fold over, else the ring whose
/// next vertex comes first in azimuth. Handles any two vertex counts.
void Zip(const Ring& inner, const Ring& outer, MeshBuilder& mesh)
{
  const int na = static_cast<int>(inner.Vertices.size());
  const int nb = static_cast<int>(outer.Vertices.size());
  const auto azimuth = [](const Ring& ring, int n, int k)
  { return ring.Azimuths[k % n] + TwoPi * (k / n); };
  int i = 0, j = 0;
  while (i < na || j < nb)
  {
    const int a = inner.Vertices[i % na];
    const int b = outer.Vertices[j % nb];
    bool advanceInner;
    if (i == na || j == nb)
    {
      advanceInner = j == nb;
    }
    else
    {
      const int nextInner = inner.Vertices[(i + 1) % na];
      const int nextOuter = outer.Vertices[(j + 1) % nb];
      const bool innerOk = FacesOutward(mesh, a, b, nextInner);
      const bool outerOk = FacesOutward(mesh, a, b, nextOuter);
      if (innerOk && outerOk)
      {
        // The shorter new diagonal keeps both rings in step and the triangles compact; the
        // other choice is taken only when it makes a much better-shaped triangle.
        advanceInner = (mesh.Points[nextInner] - mesh.Points[b]).squaredNorm() <
          (mesh.Points[nextOuter] - mesh.Points[a]).squaredNorm();
        const double viaInner = MinAngle(mesh, a, b, nextInner);
        const double viaOuter = MinAngle(mesh, a, b, nextOuter);
        if (advanceInner ? viaInner < 0.5 * viaOuter : viaOuter < 0.5 * viaInner)
        {
          advanceInner = !advanceInner;
        }
      }
      else if (innerOk || outerOk)
      {
        advanceInner = innerOk;
      }
      else
      {
        advanceInner = azimuth(inner, na, i + 1) < azimuth(outer, nb, j + 1);
      }
    }
    if (advanceInner)
    {
      mesh.Triangles.emplace_back(a, b, inner.Vertices[(i + 1) % na]);
      ++i;
    }
    else
    {
      mesh.Triangles.emplace_back(a, b, outer.Vertices[(j + 1) % nb]);
      ++j;
    }
  }
}

/// The ring of a polyp's rectangle: its boundary vertices ordered by azimuth about the
/// polyp's centre c.
Ring BoundaryRing(
  const MeshBuilder& mesh, const std::vector<int>& boundary, const Eigen::Vector3d& c)
{
  Ring box;
  std::vector<std::pair<double, int>> byAzimuth;
  for (int v : boundary)
  {
    const Eigen::Vector3d& p = mesh.Points[v];
    byAzimuth.emplace_back(WrapAzimuth(std::atan2(p.y() - c.y(), p.x() - c.x())), v);
  }
  std::sort(byAzimuth.begin(), byAzimuth.end());
  for (const auto& entry : byAzimuth)
  {
    box.Azimuths.push_back(entry.first);
    box.Vertices.push_back(entry.second);
  }
  return box;
} // BoundaryRing

/// A sphere resting on the wall and the rectangle of grid cells its mesh replaces.
class Polyp
{
public:
  Polyp(const Wall& wall, const PolypSpec& spec, int featureId, int number)
    : TheWall(wall)
    , Radius(spec.Radius)
    , FeatureId(featureId)
  {
    this->Center =
      Eigen::Vector3d(spec.CenterX, spec.CenterY, wall.Height(spec.CenterX, spec.CenterY));
    this->CheckRim(number);
  }

  Eigen::Vector3d OnSphere(double theta, double phi) const
  {
    const double s = std::sin(theta);
    return this->Center +
      this->Radius * Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), std::cos(theta));
  }

  /// Height of the sphere point above the wall below it.
  double AboveWall(double theta, double phi) const
  {
    const Eigen::Vector3d p = this->OnSphere(theta, phi);
    return p.z() - this->TheWall.Height(p.x(), p.y());
  }

  /// Polar angle where the meridian of azimuth phi first meets the wall (bisection).
  double RimPolarAngle(double phi) const
  {
    const double step = Pi / RimScanSteps;
    double low = 0.0, high = step;
    while (high<Pi&& this->AboveWall(high, phi)> 0.0)
    {
      low = high;
      high += step;
    }
    high = std::min(high, Pi); // AboveWall(pi) = -r < 0
    for (int iteration = 0; iteration < 200 && high - low > 1e-15; ++iteration)
    {
      const double mid = 0.5 * (low + high);
      (this->AboveWall(mid, phi) > 0.0 ? low : high) = mid;
    }
    return 0.5 * (low + high);
  }

  /// Builds the polar patch into `mesh`: the sphere's rings, the wall's rings and the
  /// rectangle's boundary ring of grid vertices (`boundary`, already in the mesh,
  /// counter-clockwise; `rectangle` is its x min, x max, y min, y max), zipped in turn.
  void Mesh(MeshBuilder& mesh, const std::vector<int>& boundary, const double rectangle[4],
    double spacing) const
  {
    std::vector<Ring> rings = this->SphereRings(mesh, spacing);
    this->AddWallRings(mesh, rectangle, spacing, rings);
    rings.push_back(BoundaryRing(mesh, boundary, this->Center));
    for (std::size_t k = 0; k + 1 < rings.size(); ++k)
    {
      Zip(rings[k], rings[k + 1], mesh);
    }
  } // Mesh

  /// Bounding box of the rim's footprint on the wall: x min, x max, y min, y max.
  std::array<double, 4> Footprint() const
  {
    std::array<double, 4> box{ 1e300, -1e300, 1e300, -1e300 };
    for (std::size_t m = 0; m < this->RimThetas.size(); ++m)
    {
      const double phi = TwoPi * m / this->RimThetas.size();
      const double rho = this->Radius * std::sin(this->RimThetas[m]);
      const double x = this->Center.x() + rho * std::cos(phi);
      const double y = this->Center.y() + rho * std::sin(phi);
      box = { std::min(box[0], x), std::max(box[1], x), std::min(box[2], y), std::max(box[3], y) };
    }
    return box;
  }

  double GetRadius() const { return this->Radius; }

  Eigen::Vector3d Center;
  std::vector<double> RimThetas; ///< theta_rim at RimSampleCount uniform azimuths

private:
  /// The apex and the sphere's rings j = 1..J at theta_j(phi) = (j / J) theta_rim(phi), about
  /// `spacing` apart, with the apex's fan of triangles. Ring J is the rim; its normals are the
  /// mean of sphere and wall normal.
  std::vector<Ring> SphereRings(MeshBuilder& mesh, double spacing) const
  {
    const double r = this->Radius;
    const Eigen::Vector3d& c = this->Center;
    double meanArc = 0.0;
    for (double theta : this->RimThetas)
    {
      meanArc += r * theta;
    }
    meanArc /= this->RimThetas.size();
    const int sphereRings = std::max(3, static_cast<int>(std::ceil(meanArc / spacing)));

    const int apex = mesh.Add(
      c + Eigen::Vector3d(0, 0, r), Eigen::Vector3d::UnitZ(), this->FeatureId, FeaturePolyp);
    std::vector<Ring> rings;
    for (int j = 1; j <= sphereRings; ++j)
    {
      const double fraction = static_cast<double>(j) / sphereRings;
      const bool rim = j == sphereRings;
      rings.push_back(this->MakeRing(
        mesh, spacing, j,
        [&](double phi, double thetaRim)
        {
          const Eigen::Vector3d p = this->OnSphere(fraction * thetaRim, phi);
          Eigen::Vector3d n = (p - c) / r;
          if (rim)
          {
            n = (n + this->TheWall.Normal(p.x(), p.y())).normalized();
          }
          return std::make_pair(p, n);
        },
        true));
    }
    for (std::size_t k = 0; k < rings[0].Vertices.size(); ++k)
    {
      mesh.Triangles.emplace_back(
        apex, rings[0].Vertices[k], rings[0].Vertices[(k + 1) % rings[0].Vertices.size()]);
    }
    return rings;
  } // SphereRings

  /// Distance in the plane from the polyp's axis to the rectangle's boundary in direction phi.
  double RectangleDistance(const double rectangle[4], double phi) const
  {
    const Eigen::Vector3d& c = this->Center;
    const double cx = std::cos(phi), cy = std::sin(phi);
    double t = 1e300;
    if (cx > 1e-15)
      t = std::min(t, (rectangle[1] - c.x()) / cx);
    if (cx < -1e-15)
      t = std::min(t, (rectangle[0] - c.x()) / cx);
    if (cy > 1e-15)
      t = std::min(t, (rectangle[3] - c.y()) / cy);
    if (cy < -1e-15)
      t = std::min(t, (rectangle[2] - c.y()) / cy);
    return t;
  } // RectangleDistance

  /// The wall point a fraction of the way from the rim (polar angle thetaRim) to the rectangle
  /// in direction phi, measured by length on the wall (not in the plane), so that steep wall
  /// gets as many rings.
  Eigen::Vector3d WallTowardsRectangle(
    const double rectangle[4], double phi, double thetaRim, double fraction) const
  {
    const Eigen::Vector3d& c = this->Center;
    const double rhoRim = this->Radius * std::sin(thetaRim);
    const double gap = this->RectangleDistance(rectangle, phi) - rhoRim;
    const double cx = std::cos(phi), cy = std::sin(phi);
    const auto at = [&](double rho)
    {
      const double x = c.x() + rho * cx, y = c.y() + rho * cy;
      return Eigen::Vector3d(x, y, this->TheWall.Height(x, y));
    };
    constexpr int steps = 24;
    std::array<double, steps + 1> length{};
    Eigen::Vector3d previous = at(rhoRim);
    for (int s = 1; s <= steps; ++s)
    {
      const Eigen::Vector3d p = at(rhoRim + gap * s / steps);
      length[s] = length[s - 1] + (p - previous).norm();
      previous = p;
    }
    const double target = fraction * length[steps];
    int s = 0;
    while (s + 1 < steps && length[s + 1] < target)
    {
      ++s;
    }
    const double t = std::clamp((target - length[s]) / (length[s + 1] - length[s]), 0.0, 1.0);
    return at(rhoRim + gap * (s + t) / steps);
  } // WallTowardsRectangle

  /// Rings on the wall between rim and rectangle, k = 1..K-1 of K bands, morphing the rim's
  /// footprint rho_rim(phi) = r sin(theta_rim) into the rectangle's boundary in polar
  /// coordinates about the polyp's axis. K balances the radial step between where the band is
  /// narrow and where it is wide: the geometric mean of its narrowest and widest length on the
  /// wall over the spacing. Appended to rings, which holds the sphere's.
  void AddWallRings(
    MeshBuilder& mesh, const double rectangle[4], double spacing, std::vector<Ring>& rings) const
  {
    const int sphereRings = static_cast<int>(rings.size());
    double narrowest = 1e300, widest = 0.0;
    for (std::size_t m = 0; m < this->RimThetas.size(); ++m)
    {
      const double phi = TwoPi * m / this->RimThetas.size();
      const int steps = 16;
      double length = 0.0;
      Eigen::Vector3d previous =
        this->WallTowardsRectangle(rectangle, phi, this->RimThetas[m], 0.0);
      for (int s = 1; s <= steps; ++s)
      {
        const Eigen::Vector3d p = this->WallTowardsRectangle(
          rectangle, phi, this->RimThetas[m], static_cast<double>(s) / steps);
        length += (p - previous).norm();
        previous = p;
      }
      narrowest = std::min(narrowest, length);
      widest = std::max(widest, length);
    }
    const int wallBands =
      std::max(1, static_cast<int>(std::lround(std::sqrt(narrowest * widest) / spacing)));
    for (int k = 1; k < wallBands; ++k)
    {
      const double fraction = static_cast<double>(k) / wallBands;
      rings.push_back(this->MakeRing(
        mesh, spacing, sphereRings + k,
        [&](double phi, double thetaRim)
        {
          const Eigen::Vector3d p = this->WallTowardsRectangle(rectangle, phi, thetaRim, fraction);
          return std::make_pair(p, this->TheWall.Normal(p.x(), p.y()));
        },
        false));
    }
  } // AddWallRings

  /// Checks that the sphere's visible part is one cap: along every meridian the sphere is
  /// above the wall up to the rim and below it after (else the wall curves too strongly).
  void CheckRim(int number)
  {
    this->RimThetas.resize(RimSampleCount);
    const double step = Pi / RimScanSteps;
    const double tol = 1e-9 * this->Radius;
    for (int m = 0; m < RimSampleCount; ++m)
    {
      const double phi = TwoPi * m / RimSampleCount;
      const double theta = this->RimPolarAngle(phi);
      this->RimThetas[m] = theta;
      for (double t = theta + 2.0 * step; t < Pi; t += step)
      {
        if (this->AboveWall(t, phi) > tol)
        {
          Fail("Polyp " + std::to_string(number) + " at (" + Mm(this->Center.x()) + ", " +
            Mm(this->Center.y()) +
            ") does not rest on the wall as one cap: the wall curves "
            "too strongly under it. Make the polyp smaller or move it off the fold's edge.");
        }
      }
    }
  }

  /// Places one ring's vertices evenly by arc length; place(phi, thetaRim) gives a point on
  /// the ring at azimuth phi and its normal.
  template <typename Place>
  Ring MakeRing(MeshBuilder& mesh, double spacing, int ringIndex, Place place, bool onSphere) const
  {
    const int samples = RimSampleCount;
    std::vector<double> arc(samples + 1, 0.0);
    Eigen::Vector3d previous = place(0.0, this->RimThetas[0]).first;
    for (int m = 1; m <= samples; ++m)
    {
      const Eigen::Vector3d p = place(TwoPi * m / samples, this->RimThetas[m % samples]).first;
      arc[m] = arc[m - 1] + (p - previous).norm();
      previous = p;
    }
    const double length = arc[samples];
    const int count = std::max(6, static_cast<int>(std::lround(length / spacing)));
    // Stagger every other ring by half a step, so that neighbouring rings form
    // near-equilateral triangles rather than split quads.
    const double offset = (ringIndex % 2) ? 0.5 : 0.0;

    Ring ring;
    int m = 0;
    for (int k = 0; k < count; ++k)
    {
      const double target = (k + offset) * length / count;
      while (m + 1 < samples && arc[m + 1] < target)
      {
        ++m;
      }
      const double t = (target - arc[m]) / std::max(arc[m + 1] - arc[m], 1e-300);
      const double phi = TwoPi * (m + std::clamp(t, 0.0, 1.0)) / samples;
      const auto [point, normal] = place(phi, this->RimPolarAngle(phi));
      const bool wallRing = !onSphere;
      int id = this->FeatureId, type = FeaturePolyp;
      if (wallRing)
      {
        const int fold = this->TheWall.FoldAt(point.x(), point.y());
        id = fold + 1;
        type = fold >= 0 ? FeatureFold : FeatureWall;
      }
      ring.Vertices.push_back(mesh.Add(point, normal, id, type));
      ring.Azimuths.push_back(phi);
    }
    return ring;
  }

  const Wall& TheWall;
  double Radius;
  int FeatureId;
};

/// The structured grid of the sheet: its lines in x and y and, per grid point, its vertex in
/// the mesh (-1 inside a polyp's rectangle).
struct SheetGrid
{
  std::vector<double> Xs, Ys;
  std::vector<int> Index;

  int NX() const { return static_cast<int>(this->Xs.size()); }
  int NY() const { return static_cast<int>(this->Ys.size()); }
  int& Vertex(int i, int j) { return this->Index[static_cast<std::size_t>(j) * this->NX() + i]; }
};

/// A grid rectangle of cells: i0, i1, j0, j1 (the lines bounding it).
using CellRectangle = std::array<int, 4>;

/// Grid lines through every fold's foot lines x0 and x0 + w (and a partial fold's span ends
/// in y), about `spacing` apart in between.
SheetGrid MakeSheetGrid(const FoldPhantomSpec& spec, const Wall& wall)
{
  std::vector<double> xBreaks, yBreaks;
  for (const Fold& f : wall.Folds)
  {
    xBreaks.push_back(f.X0);
    xBreaks.push_back(f.X0 + f.Width);
    if (f.Taper > 0.0)
    {
      yBreaks.push_back(f.YLow);
      yBreaks.push_back(f.YHigh);
    }
  }
  SheetGrid grid;
  grid.Xs = GridLines(spec.LengthX, xBreaks, spec.Spacing);
  grid.Ys = GridLines(spec.WidthY, yBreaks, spec.Spacing);
  grid.Index.assign(static_cast<std::size_t>(grid.NX()) * grid.NY(), -1);
  return grid;
} // MakeSheetGrid

/// The rectangle of grid cells a polyp's patch replaces. It reaches PreferredMargin of the
/// radius beyond the rim's footprint (or the minimal margin when `tight`), which keeps the band
/// between round rim and square boundary of nearly even width, but stops at a fold's foot line
/// (so the kink stays a grid line) or the sheet's border.
CellRectangle PolypRectangle(const FoldPhantomSpec& spec, const Wall& wall, const SheetGrid& grid,
  const Polyp& polyp, bool tight)
{
  const double minMargin = PatchMarginSpacings * spec.Spacing;
  const std::array<double, 4> f = polyp.Footprint();
  const double margin =
    tight ? minMargin : std::max(minMargin, PreferredMargin * polyp.GetRadius());
  std::vector<double> kinks;
  for (const Fold& fold : wall.Folds)
  {
    if (fold.YLow < f[3] + margin && fold.YHigh > f[2] - margin)
    {
      kinks.push_back(fold.X0);
      kinks.push_back(fold.X0 + fold.Width);
    }
  }
  double low = std::max(f[0] - margin, 0.0), high = std::min(f[1] + margin, spec.LengthX);
  for (double kink : kinks)
  {
    if (kink > low && kink <= f[0] - minMargin)
      low = kink;
    if (kink < high && kink >= f[1] + minMargin)
      high = kink;
  }
  const auto [i0, i1] = EnclosingLines(grid.Xs, low, high);
  const auto [j0, j1] =
    EnclosingLines(grid.Ys, std::max(f[2] - margin, 0.0), std::min(f[3] + margin, spec.WidthY));
  return CellRectangle{ i0, i1, j0, j1 };
} // PolypRectangle

/// Every polyp's rectangle (PolypRectangle); two that overlap both shrink to the minimal
/// margin, and if they still overlap the polyps are too close.
std::vector<CellRectangle> PolypRectangles(const FoldPhantomSpec& spec, const Wall& wall,
  const SheetGrid& grid, const std::vector<Polyp>& polyps)
{
  const auto overlap = [](const CellRectangle& a, const CellRectangle& b)
  { return a[0] < b[1] && b[0] < a[1] && a[2] < b[3] && b[2] < a[3]; };
  std::vector<CellRectangle> boxes;
  for (const Polyp& polyp : polyps)
  {
    boxes.push_back(PolypRectangle(spec, wall, grid, polyp, false));
  }
  for (std::size_t k = 0; k < boxes.size(); ++k)
  {
    for (std::size_t l = 0; l < k; ++l)
    {
      if (overlap(boxes[k], boxes[l]))
      {
        boxes[k] = PolypRectangle(spec, wall, grid, polyps[k], true);
        boxes[l] = PolypRectangle(spec, wall, grid, polyps[l], true);
      }
    }
  }
  const double minMargin = PatchMarginSpacings * spec.Spacing;
  for (std::size_t k = 0; k < boxes.size(); ++k)
  {
    for (std::size_t l = 0; l < k; ++l)
    {
      if (overlap(boxes[k], boxes[l]))
      {
        const double needed =
          spec.Polyps[k].Radius + spec.Polyps[l].Radius + 2.0 * (minMargin + spec.Spacing);
        Fail("Polyps " + std::to_string(l + 1) + " and " + std::to_string(k + 1) +
          " are too close: their meshes overlap. Move their centres at least " + Mm(needed) +
          " apart in x or in y, or make them smaller.");
      }
    }
  }
  return boxes;
} // PolypRectangles

/// The grid's vertices on the wall, except those strictly inside a polyp's rectangle, and the
/// triangles of the cells outside the rectangles, each cell split along its shorter diagonal
/// (the better triangles on a fold's slope).
void AddGridMesh(const Wall& wall, const std::vector<CellRectangle>& boxes, SheetGrid& grid,
  MeshBuilder& mesh, const ProgressReporter& progress)
{
  const int nx = grid.NX(), ny = grid.NY();
  const auto inside = [&](int i, int j)
  {
    for (const auto& b : boxes)
    {
      if (i > b[0] && i < b[1] && j > b[2] && j < b[3])
      {
        return true;
      }
    }
    return false;
  };
  const auto cellRemoved = [&](int i, int j)
  {
    for (const auto& b : boxes)
    {
      if (i >= b[0] && i < b[1] && j >= b[2] && j < b[3])
      {
        return true;
      }
    }
    return false;
  };
  mesh.Points.reserve(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j)
  {
    progress.Report(GridVerticesStart + (GridTrianglesStart - GridVerticesStart) * j / ny);
    for (int i = 0; i < nx; ++i)
    {
      if (inside(i, j))
      {
        continue;
      }
      const double x = grid.Xs[i], y = grid.Ys[j];
      const int fold = wall.FoldAt(x, y);
      grid.Vertex(i, j) = mesh.Add(Eigen::Vector3d(x, y, wall.Height(x, y)), wall.Normal(x, y),
        fold + 1, fold >= 0 ? FeatureFold : FeatureWall);
    }
  }
  for (int j = 0; j + 1 < ny; ++j)
  {
    progress.Report(GridTrianglesStart + (PolypPatchesStart - GridTrianglesStart) * j / ny);
    for (int i = 0; i + 1 < nx; ++i)
    {
      if (cellRemoved(i, j))
      {
        continue;
      }
      const int v00 = grid.Vertex(i, j), v10 = grid.Vertex(i + 1, j),
                v11 = grid.Vertex(i + 1, j + 1), v01 = grid.Vertex(i, j + 1);
      if ((mesh.Points[v00] - mesh.Points[v11]).squaredNorm() <=
        (mesh.Points[v10] - mesh.Points[v01]).squaredNorm())
      {
        mesh.Triangles.emplace_back(v00, v10, v11);
        mesh.Triangles.emplace_back(v00, v11, v01);
      }
      else
      {
        mesh.Triangles.emplace_back(v00, v10, v01);
        mesh.Triangles.emplace_back(v10, v11, v01);
      }
    }
  }
} // AddGridMesh

/// Each polyp's patch inside its rectangle, joined to the grid vertices on the rectangle's
/// boundary (taken counter-clockwise).
void AddPolypPatches(const std::vector<Polyp>& polyps, const std::vector<CellRectangle>& boxes,
  double spacing, SheetGrid& grid, MeshBuilder& mesh, const ProgressReporter& progress)
{
  for (std::size_t k = 0; k < polyps.size(); ++k)
  {
    progress.Report(PolypPatchesStart +
      (StoreStart - PolypPatchesStart) * k / static_cast<double>(polyps.size()));
    const auto& b = boxes[k];
    std::vector<int> boundary;
    for (int i = b[0]; i < b[1]; ++i)
      boundary.push_back(grid.Vertex(i, b[2]));
    for (int j = b[2]; j < b[3]; ++j)
      boundary.push_back(grid.Vertex(b[1], j));
    for (int i = b[1]; i > b[0]; --i)
      boundary.push_back(grid.Vertex(i, b[3]));
    for (int j = b[3]; j > b[2]; --j)
      boundary.push_back(grid.Vertex(b[0], j));
    const double rectangle[4] = { grid.Xs[b[0]], grid.Xs[b[1]], grid.Ys[b[2]], grid.Ys[b[3]] };
    polyps[k].Mesh(mesh, boundary, rectangle, spacing);
  }
} // AddPolypPatches

/// The built mesh as the phantom's arrays.
void StoreMesh(MeshBuilder& mesh, FoldPhantom& phantom)
{
  const Eigen::Index np = static_cast<Eigen::Index>(mesh.Points.size());
  phantom.Mesh.Points.resize(np, 3);
  phantom.Normals.resize(np, 3);
  for (Eigen::Index v = 0; v < np; ++v)
  {
    phantom.Mesh.Points.row(v) = mesh.Points[v].transpose();
    phantom.Normals.row(v) = mesh.Normals[v].transpose();
  }
  phantom.Mesh.Triangles.resize(static_cast<Eigen::Index>(mesh.Triangles.size()), 3);
  for (std::size_t t = 0; t < mesh.Triangles.size(); ++t)
  {
    phantom.Mesh.Triangles.row(static_cast<Eigen::Index>(t)) = mesh.Triangles[t].transpose();
  }
  phantom.FeatureId = std::move(mesh.FeatureId);
  phantom.FeatureType = std::move(mesh.FeatureType);
} // StoreMesh

/// The nominal geometry of the wall, every fold and every polyp (FeatureRecord).
std::vector<FeatureRecord> FeatureRecords(const FoldPhantomSpec& spec, const Wall& wall)
{
  const int nf = static_cast<int>(spec.Folds.size());
  std::vector<FeatureRecord> features;
  features.push_back(FeatureRecord{
    0, FeatureWall, 0.5 * spec.LengthX, 0.5 * spec.WidthY, spec.LengthX, 1.0, 0.0, 0.0, 0.0 });
  for (int k = 0; k < nf; ++k)
  {
    const FoldSpec& f = spec.Folds[k];
    const Fold& g = wall.Folds[k];
    features.push_back(
      FeatureRecord{ k + 1, FeatureFold, f.Position + 0.5 * f.Width, 0.5 * (g.YLow + g.YHigh),
        f.Width, f.Extent, f.Height, 0.0, f.Height * Pi * Pi / (f.Width * f.Width) });
  }
  for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
  {
    const PolypSpec& p = spec.Polyps[k];
    features.push_back(
      FeatureRecord{ nf + 1 + static_cast<int>(k), FeaturePolyp, p.CenterX, p.CenterY,
        2.0 * p.Radius, 2.0 * p.Radius / spec.WidthY, p.Radius, p.Radius, 1.0 / p.Radius });
  }
  return features;
} // FeatureRecords

} // namespace

FoldPhantomSpec PaperFig2aSpec()
{
  FoldPhantomSpec spec{ 80.0, 40.0, 0.4, {}, {} };
  spec.Folds.push_back(FoldSpec{ 40.0, 20.0, 5.0, 1.0, -1.0 });
  spec.Polyps.push_back(PolypSpec{ 20.0, 20.0, 4.0 });
  spec.Polyps.push_back(PolypSpec{ 50.0, 20.0, 4.0 });
  return spec;
}

FoldPhantomSpec PaperFig2dSpec()
{
  FoldPhantomSpec spec = PaperFig2aSpec();
  spec.Polyps[1].CenterX = 40.0 + 20.0 / 4.0;
  return spec;
}

FoldPhantomSpec PartialFoldSpec()
{
  FoldPhantomSpec spec = PaperFig2dSpec();
  spec.Folds[0].Extent = 1.0 / 3.0;
  return spec;
}

double FoldPhantomHeight(const FoldPhantomSpec& spec, double x, double y)
{
  return Wall(spec).Height(x, y);
}

namespace
{
/// GenerateFoldPhantom, reporting its progress (AbortRequested when asked to stop).
FoldPhantom BuildFoldPhantom(const FoldPhantomSpec& spec, const ProgressReporter& progress)
{
  ValidateSpec(spec);
  const Wall wall(spec);
  const int nf = static_cast<int>(spec.Folds.size());
  progress.Report(0.0);
  SheetGrid grid = MakeSheetGrid(spec, wall);

  // Polyps: spheres (checked for a single cap) and the grid rectangles their patches replace.
  std::vector<Polyp> polyps;
  for (std::size_t k = 0; k < spec.Polyps.size(); ++k)
  {
    polyps.emplace_back(
      wall, spec.Polyps[k], nf + 1 + static_cast<int>(k), static_cast<int>(k) + 1);
  }
  const std::vector<CellRectangle> boxes = PolypRectangles(spec, wall, grid, polyps);

  MeshBuilder mesh;
  AddGridMesh(wall, boxes, grid, mesh, progress);
  AddPolypPatches(polyps, boxes, spec.Spacing, grid, mesh, progress);

  progress.Report(StoreStart);
  FoldPhantom phantom;
  StoreMesh(mesh, phantom);
  phantom.Features = FeatureRecords(spec, wall);
  progress.Report(1.0);
  return phantom;
} // BuildFoldPhantom
} // namespace

FoldPhantom GenerateFoldPhantom(const FoldPhantomSpec& spec, const FoldPhantomProgress& callback)
{
  const ProgressReporter progress(callback);
  try
  {
    return BuildFoldPhantom(spec, progress);
  }
  catch (const AbortRequested&)
  {
    return FoldPhantom();
  }
} // GenerateFoldPhantom

} // namespace foldremoval
