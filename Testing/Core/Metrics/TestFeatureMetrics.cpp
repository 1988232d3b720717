#include "FeatureMetrics.h"
#include "FoldPhantom.h"

#include "CurvatureTestMeshes.h"
#include "TestHelpers.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>

using namespace foldremoval;
using namespace foldremoval::testmeshes;
using namespace foldremoval::testhelpers;

namespace
{

constexpr int FoldType = static_cast<int>(FeatureKind::Fold);
constexpr int PolypType = static_cast<int>(FeatureKind::Polyp);

/// A labelled test surface.
struct Labelled
{
  TriangleMesh Mesh;
  Eigen::VectorXi Ids;
  Eigen::VectorXi Types;
};

/// The fold sheet (CurvatureTestMeshes.h) labelled: the fold is the points with x in
/// [x0, x0 + w].

Labelled LabelledFoldSheet()
{
  Labelled s;
  s.Mesh = FoldSheet();
  s.Ids.setZero(s.Mesh.NumberOfPoints());
  for (Eigen::Index i = 0; i < s.Ids.size(); ++i)
  {
    const double x = s.Mesh.Points(i, 0);
    s.Ids[i] = (x >= FoldSheetStart - 1e-9 && x <= FoldSheetStart + FoldSheetWidth + 1e-9) ? 1 : 0;
  }
  s.Types = s.Ids * FoldType;
  return s;
}

/// Hemisphere of radius 4 mm on a disc of radius 10 mm, spacing 0.2 mm; the polyp is id 1.
constexpr double PolypRadius = 4.0, PolypSpacing = 0.2;

Labelled PolypDisc()
{
  Labelled s;
  std::vector<int> onPolyp;
  s.Mesh = HemisphereOnDisc(PolypRadius, 10.0, PolypSpacing, &onPolyp);
  s.Ids =
    Eigen::Map<const Eigen::VectorXi>(onPolyp.data(), static_cast<Eigen::Index>(onPolyp.size()));
  s.Types = s.Ids * PolypType;
  return s;
}

FeatureMetricsOptions Options(
  double curvatureRadius, const Eigen::Vector3d& axis = Eigen::Vector3d::UnitX())
{
  FeatureMetricsOptions options;
  options.Curvature.Radius = curvatureRadius;
  options.StretchAxis = axis;
  return options;
}

FeatureMetricsResult Measure(
  const Labelled& s, const FeatureMetricsOptions& options, const TriangleMesh* reference = nullptr)
{
  return ComputeFeatureMetrics(s.Mesh, reference, s.Ids, s.Types, options);
}

double RelativeDifference(double a, double b)
{
  return std::abs(a - b) / std::max(std::abs(a), std::abs(b));
}

double WorstShapeDifference(const FeatureShape& a, const FeatureShape& b)
{
  return std::max({ RelativeDifference(a.Height, b.Height),
    RelativeDifference(a.MaximumCurvature, b.MaximumCurvature),
    RelativeDifference(a.WidthAlongAxis, b.WidthAlongAxis),
    RelativeDifference(a.WidthAcrossAxis, b.WidthAcrossAxis),
    RelativeDifference(a.Diameter, b.Diameter) });
}

/// The polyps' intrinsic measures (FeatureShape), with a name each.
struct IntrinsicMeasure
{
  const char* Name;
  double FeatureShape::*Value;
};
const IntrinsicMeasure IntrinsicMeasures[] = { { "rim-plane width", &FeatureShape::RimPlaneWidth },
  { "rim diameter", &FeatureShape::RimDiameter },
  { "rim-plane height", &FeatureShape::RimPlaneHeight },
  { "geodesic diameter", &FeatureShape::GeodesicDiameter },
  { "surface area", &FeatureShape::SurfaceArea } };

/// Largest relative difference of an intrinsic measure; 0 where both are NaN (folds), 1 where
/// only one is.
double WorstIntrinsicDifference(const FeatureShape& a, const FeatureShape& b)
{
  double worst = 0.0;
  for (const IntrinsicMeasure& m : IntrinsicMeasures)
  {
    const double x = a.*m.Value, y = b.*m.Value;
    if (std::isnan(x) != std::isnan(y))
    {
      return 1.0;
    }
    if (!std::isnan(x))
    {
      worst = std::max(worst, x == y ? 0.0 : RelativeDifference(x, y));
    }
  }
  return worst;
}

/// The hemispherical polyp with the wall around it tilted, the polyp's own points where they
/// are: z = slope x (1 - exp(-(rho - r) / 1 mm)) on the wall (rho the distance from the polyp's
/// axis), so the wall leaves the rim as a plane of that slope within a few mm.
Labelled PolypOnTiltedBase(double slope)
{
  Labelled s = PolypDisc();
  for (Eigen::Index i = 0; i < s.Mesh.NumberOfPoints(); ++i)
  {
    if (s.Ids[i] == 0)
    {
      const double x = s.Mesh.Points(i, 0), rho = std::hypot(x, s.Mesh.Points(i, 1));
      s.Mesh.Points(i, 2) = slope * x * (1.0 - std::exp(-(rho - PolypRadius)));
    }
  }
  return s;
}

/// The intrinsic measures of a phantom polyp's exact surface, the part of its sphere above the
/// wall: the rim (sphere meets wall) by bisection along 3600 meridians, uniform in azimuth
/// about z as the phantom's rim vertices are, and the cap integrated over them.
FeatureShape ExactPolypMeasures(const FoldPhantomSpec& spec, const PolypSpec& polyp)
{
  const double r = polyp.Radius;
  const Eigen::Vector3d centre(
    polyp.CenterX, polyp.CenterY, FoldPhantomHeight(spec, polyp.CenterX, polyp.CenterY));
  auto onSphere = [&](double theta, double phi)
  {
    return Eigen::Vector3d(centre +
      r *
        Eigen::Vector3d(
          std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
  };
  auto aboveWall = [&](const Eigen::Vector3d& p)
  { return p.z() > FoldPhantomHeight(spec, p.x(), p.y()); };
  const int meridians = 3600;
  std::vector<double> rimTheta(meridians);
  std::vector<Eigen::Vector3d> rim(meridians);
  for (int m = 0; m < meridians; ++m)
  {
    const double phi = 2.0 * Pi * m / meridians;
    double lo = 0.0, hi = Pi; // the apex is above the wall, the sphere's bottom below
    for (int k = 0; k < 60; ++k)
    {
      const double mid = 0.5 * (lo + hi);
      (aboveWall(onSphere(mid, phi)) ? lo : hi) = mid;
    }
    rimTheta[m] = lo;
    rim[m] = onSphere(lo, phi);
  }
  Eigen::Vector3d rimCentre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : rim)
  {
    rimCentre += p / meridians;
  }
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : rim)
  {
    covariance += (p - rimCentre) * (p - rimCentre).transpose();
  }
  Eigen::Vector3d normal =
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors().col(0);
  normal *= normal.z() < 0.0 ? -1.0 : 1.0;
  FeatureShape exact;
  exact.RimPlaneHeight = r + (centre - rimCentre).dot(normal);
  double squared = 0.0, angles = 0.0, area = 0.0;
  for (int m = 0; m < meridians; ++m)
  {
    const Eigen::Vector3d d = rim[m] - rimCentre;
    squared += (d - d.dot(normal) * normal).squaredNorm() / meridians;
    angles += std::acos(std::clamp((rim[m] - centre).dot(normal) / r, -1.0, 1.0)) / meridians;
    area += r * r * (1.0 - std::cos(rimTheta[m])) * 2.0 * Pi / meridians;
  }
  exact.RimDiameter = 2.0 * std::sqrt(squared);
  exact.GeodesicDiameter = 2.0 * r * angles;
  exact.SurfaceArea = area;
  // Width: the cap's extent along the x axis projected into the rim plane, over the cap's
  // points on 400 polar steps of each meridian.
  const Eigen::Vector3d along = (Eigen::Vector3d::UnitX() - normal.x() * normal).normalized();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int m = 0; m < meridians; ++m)
  {
    for (int k = 0; k <= 400; ++k)
    {
      const double t = onSphere(rimTheta[m] * k / 400.0, 2.0 * Pi * m / meridians).dot(along);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  exact.RimPlaneWidth = hi - lo;
  return exact;
}

FoldPhantom Phantom(const FoldPhantomSpec& spec, Labelled& labelled)
{
  FoldPhantom p = GenerateFoldPhantom(spec);
  labelled.Mesh = p.Mesh;
  labelled.Ids = Eigen::Map<const Eigen::VectorXi>(
    p.FeatureId.data(), static_cast<Eigen::Index>(p.FeatureId.size()));
  labelled.Types = Eigen::Map<const Eigen::VectorXi>(
    p.FeatureType.data(), static_cast<Eigen::Index>(p.FeatureType.size()));
  return p;
}

} // namespace

TEST(FeatureMetrics, HalfSineFoldHeightCurvatureAndWidths)
{
  const Labelled sheet = LabelledFoldSheet();
  const FeatureMetricsResult r = Measure(sheet, Options(1.5));
  ASSERT_EQ(r.Features.size(), 1u);
  const FeatureMeasurement& fold = r.Features[0];
  const double crest = FoldSheetHeight * Pi * Pi / (FoldSheetWidth * FoldSheetWidth);
  Report("fold height rel. error", std::abs(fold.After.Height / FoldSheetHeight - 1.0));
  Report("fold maximum (crest) curvature rel. error",
    std::abs(fold.After.MaximumCurvature / crest - 1.0));
  EXPECT_EQ(fold.Id, 1);
  EXPECT_EQ(fold.Type, FoldType);
  EXPECT_FALSE(fold.HasReference);
  EXPECT_NEAR(fold.After.Height, FoldSheetHeight, 0.01 * FoldSheetHeight);
  EXPECT_NEAR(fold.After.MaximumCurvature, crest, 0.03 * crest);
  EXPECT_TRUE(fold.After.CurvatureFromInterior);
  // The ring is two strips beside the full-width fold: it cannot pin a quadric down.
  EXPECT_EQ(fold.After.Base, BaseFit::LocalAlongFeature);
  EXPECT_NEAR(fold.After.WidthAlongAxis, FoldSheetWidth, 1e-9);
  EXPECT_NEAR(fold.After.WidthAcrossAxis, 20.0, 1e-9);
  EXPECT_NEAR(fold.After.Diameter, std::hypot(FoldSheetWidth, 20.0), 1e-9);
  // Point heights: the fold's own height above the flat wall, 0 on the wall.
  for (Eigen::Index i = 0; i < sheet.Mesh.NumberOfPoints(); ++i)
  {
    ASSERT_NEAR(r.PointHeight[i], sheet.Ids[i] == 1 ? sheet.Mesh.Points(i, 2) : 0.0, 1e-9);
  }
  ASSERT_EQ(r.Curvature.MaxPrincipalCurvature.size(), sheet.Mesh.NumberOfPoints());
}

TEST(FeatureMetrics, HemisphericalPolypDiameterHeightAndCurvature)
{
  const Labelled disc = PolypDisc();
  const FeatureMetricsResult r = Measure(disc, Options(1.0));
  ASSERT_EQ(r.Features.size(), 1u);
  const FeatureShape& polyp = r.Features[0].After;
  Report("polyp diameter error, mm (spacing 0.2)", polyp.Diameter - 2.0 * PolypRadius);
  Report("polyp height error, mm", polyp.Height - PolypRadius);
  Report("polyp maximum (cap) curvature rel. error",
    std::abs(polyp.MaximumCurvature * PolypRadius - 1.0));
  EXPECT_EQ(r.Features[0].Type, PolypType);
  EXPECT_NEAR(polyp.Diameter, 2.0 * PolypRadius, PolypSpacing);
  EXPECT_NEAR(polyp.WidthAlongAxis, 2.0 * PolypRadius, PolypSpacing);
  EXPECT_NEAR(polyp.WidthAcrossAxis, 2.0 * PolypRadius, PolypSpacing);
  EXPECT_NEAR(polyp.Height, PolypRadius, 1e-9);
  EXPECT_NEAR(polyp.MaximumCurvature, 1.0 / PolypRadius, 0.03 / PolypRadius);
  EXPECT_TRUE(polyp.CurvatureFromInterior);
  EXPECT_NEAR(r.PointHeight[0], PolypRadius, 1e-9) << "the apex";
}

TEST(FeatureMetrics, SupportedMaximumCurvatureIsNotOnePointsValue)
{
  // The hemispherical polyp, its curvature given: one interior point's convex curvature set to
  // three times the cap's moves the maximum, not the supported maximum; the same value on two
  // points joined by an edge (a ridge or a crease spans more than one point) moves both.
  const Labelled disc = PolypDisc();
  const FeatureMetricsOptions options = Options(1.0);
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(disc.Mesh, options.Curvature);
  const FeatureShape plain =
    ComputeFeatureMetrics(disc.Mesh, nullptr, disc.Ids, disc.Types, options, &curvature)
      .Features[0]
      .After;
  Report("cap: maximum, supported maximum (1/mm)", plain.MaximumCurvature);
  Report("", plain.SupportedMaximumCurvature);
  EXPECT_NEAR(plain.SupportedMaximumCurvature, 1.0 / PolypRadius, 0.03 / PolypRadius);
  EXPECT_LE(plain.SupportedMaximumCurvature, plain.MaximumCurvature);

  // Point 0 is the apex (PointHeight above); one of its neighbours, within the cap.
  const VertexAdjacency adjacency = BuildVertexAdjacency(disc.Mesh);
  const int apex = 0, neighbour = adjacency.Neighbours[adjacency.Offsets[apex]];
  ASSERT_EQ(disc.Ids[neighbour], 1);
  const double spike = 3.0 / PolypRadius;
  SurfaceCurvatureResult one = curvature;
  one.MaxPrincipalCurvature[apex] = spike;
  const FeatureShape onePoint =
    ComputeFeatureMetrics(disc.Mesh, nullptr, disc.Ids, disc.Types, options, &one)
      .Features[0]
      .After;
  EXPECT_NEAR(onePoint.MaximumCurvature, spike, 1e-12);
  EXPECT_NEAR(onePoint.SupportedMaximumCurvature, plain.SupportedMaximumCurvature,
    0.02 * plain.SupportedMaximumCurvature)
    << "one point alone does not decide it";

  SurfaceCurvatureResult two = one;
  two.MaxPrincipalCurvature[neighbour] = 0.8 * spike;
  const FeatureShape twoPoints =
    ComputeFeatureMetrics(disc.Mesh, nullptr, disc.Ids, disc.Types, options, &two)
      .Features[0]
      .After;
  EXPECT_NEAR(twoPoints.MaximumCurvature, spike, 1e-12);
  EXPECT_NEAR(twoPoints.SupportedMaximumCurvature, 0.8 * spike, 1e-12)
    << "the smaller of two neighbours' values";

  // With a reference: the change in percent of both measures.
  const FeatureMeasurement changed = ComputeFeatureMetrics(
    disc.Mesh, &disc.Mesh, disc.Ids, disc.Types, options, &one, nullptr, &curvature)
                                       .Features[0];
  EXPECT_NEAR(
    changed.ChangePercent.MaximumCurvature, 100.0 * (spike / plain.MaximumCurvature - 1.0), 1e-9);
  EXPECT_LT(std::abs(changed.ChangePercent.SupportedMaximumCurvature), 2.0);
}

TEST(FeatureMetrics, ThePolypsApexIsItsOwnTipWhenItLeansOverTheWall)
{
  // The polyp's points turned by 30 degrees about the y axis through its rim's centre, the
  // wall left flat: the highest point above the wall is no longer the pole, but the point
  // farthest from the polyp's own rim plane still is.
  Labelled leaning = PolypDisc();
  const Eigen::Matrix3d turn =
    Eigen::AngleAxisd(30.0 * Pi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (Eigen::Index i = 0; i < leaning.Mesh.NumberOfPoints(); ++i)
  {
    if (leaning.Ids[i] == 1)
    {
      leaning.Mesh.Points.row(i) = (turn * leaning.Mesh.Points.row(i).transpose()).transpose();
    }
  }
  const FeatureMetricsResult r = Measure(leaning, Options(1.0));
  ASSERT_EQ(r.Features.size(), 1u);
  Eigen::Index highest = 0;
  for (Eigen::Index i = 0; i < leaning.Mesh.NumberOfPoints(); ++i)
  {
    if (leaning.Ids[i] == 1 && r.PointHeight[i] > r.PointHeight[highest])
    {
      highest = i;
    }
  }
  EXPECT_NE(highest, 0) << "the highest point above the wall";
  EXPECT_EQ(r.Features[0].After.ApexPoint, 0) << "the pole, the polyp's own tip";
  EXPECT_NEAR(r.Features[0].After.RimPlaneHeight, PolypRadius, 1e-9);
}

TEST(FeatureMetrics, HemisphericalPolypIntrinsicMeasures)
{
  const Labelled disc = PolypDisc();
  const FeatureShape polyp = Measure(disc, Options(1.0)).Features[0].After;
  const double r = PolypRadius;
  Report("hemisphere: rim-plane width error, mm (spacing 0.2)", polyp.RimPlaneWidth - 2.0 * r);
  Report("hemisphere: rim diameter error, mm", polyp.RimDiameter - 2.0 * r);
  Report("hemisphere: rim-plane height error, mm", polyp.RimPlaneHeight - r);
  Report("hemisphere: geodesic diameter / (pi r) - 1", polyp.GeodesicDiameter / (Pi * r) - 1.0);
  Report("hemisphere: surface area / (2 pi r^2) - 1", polyp.SurfaceArea / (2.0 * Pi * r * r) - 1.0);
  Report("hemisphere: rim points", static_cast<double>(polyp.NumberOfRimPoints));
  // The rim is the sphere's last ring, at rho = r in the plane z = 0.
  EXPECT_EQ(
    polyp.NumberOfRimPoints, static_cast<Eigen::Index>(std::lround(2.0 * Pi * r / PolypSpacing)));
  EXPECT_NEAR(polyp.RimPlaneWidth, 2.0 * r, PolypSpacing);
  EXPECT_NEAR(polyp.RimDiameter, 2.0 * r, 1e-9);
  EXPECT_NEAR(polyp.RimPlaneHeight, r, 1e-9);
  EXPECT_NEAR(polyp.GeodesicDiameter, Pi * r, 0.005 * Pi * r);
  EXPECT_NEAR(polyp.SurfaceArea, 2.0 * Pi * r * r, 0.005 * 2.0 * Pi * r * r);
  EXPECT_LT(polyp.SurfaceArea, 2.0 * Pi * r * r) << "an inscribed polyhedron";
  EXPECT_EQ(polyp.ApexPoint, 0) << "the pole";

  // Folds have none of them.
  const FeatureShape fold = Measure(LabelledFoldSheet(), Options(1.5)).Features[0].After;
  for (const IntrinsicMeasure& m : IntrinsicMeasures)
  {
    EXPECT_TRUE(std::isnan(fold.*m.Value)) << m.Name << " of a fold";
  }
  EXPECT_EQ(fold.NumberOfRimPoints, 0);
}

TEST(FeatureMetrics, PolypOnTiltedBaseKeepsItsRimPlaneMeasures)
{
  // The wall around the polyp tilted by atan(0.5) = 26.6 degrees a few mm from its rim, the
  // polyp itself unchanged: its base (fitted to the wall around it) tilts, and the base-plane
  // width and height change, while the measures on the polyp itself stay exactly the same.
  const Labelled flat = PolypDisc();
  const Labelled tilted = PolypOnTiltedBase(0.5);
  const FeatureMeasurement m = Measure(tilted, Options(1.0), &flat.Mesh).Features[0];
  Report("polyp on a tilted base: base-plane width-along change %", m.ChangePercent.WidthAlongAxis);
  Report("polyp on a tilted base: base-plane height change %", m.ChangePercent.Height);
  for (const IntrinsicMeasure& i : IntrinsicMeasures)
  {
    Report(
      std::string("polyp on a tilted base: ") + i.Name + " change %", m.ChangePercent.*i.Value);
    EXPECT_EQ(m.After.*i.Value, m.Before.*i.Value) << i.Name;
    EXPECT_EQ(m.ChangePercent.*i.Value, 0.0) << i.Name;
  }
  EXPECT_LT(m.ChangePercent.WidthAlongAxis, -1.0);
}

TEST(FeatureMetrics, PaperPhantomPolypsIntrinsicMeasures)
{
  // The polyps on the flat wall, on the fold's crest (Fig. 2a) and on its side (Fig. 2d)
  // against their exact surfaces: a sphere centred on the wall shows more than its upper half
  // where the wall curves away from it, so the crest and side polyps stand higher than r above
  // their rims.
  for (const FoldPhantomSpec& spec : { PaperFig2aSpec(), PaperFig2dSpec() })
  {
    Labelled s;
    const FoldPhantom phantom = Phantom(spec, s);
    const FeatureMetricsResult r = Measure(s, Options(1.0));
    for (const FeatureMeasurement& m : r.Features)
    {
      if (m.Type != PolypType)
      {
        EXPECT_TRUE(std::isnan(m.After.GeodesicDiameter));
        continue;
      }
      const PolypSpec& polyp = spec.Polyps[m.Id - 2];
      const FeatureShape exact = ExactPolypMeasures(spec, polyp);
      const std::string name = "phantom polyp at x = " + std::to_string(polyp.CenterX) + ": ";
      for (const IntrinsicMeasure& i : IntrinsicMeasures)
      {
        const double error = m.After.*i.Value / exact.*i.Value - 1.0;
        Report(name + i.Name + " exact", exact.*i.Value);
        Report(name + i.Name + " rel. error", error);
        EXPECT_LT(std::abs(error), 0.01) << name << i.Name;
      }
    }
  }
}

TEST(FeatureMetrics, PaperPhantomsFoldAndPolyps)
{
  for (const FoldPhantomSpec& spec : { PaperFig2aSpec(), PaperFig2dSpec() })
  {
    Labelled s;
    const FoldPhantom phantom = Phantom(spec, s);
    const FeatureMetricsResult r = Measure(s, Options(1.0)); // 2.5 spacings of 0.4 mm
    ASSERT_EQ(r.Features.size(), 3u);
    for (const FeatureMeasurement& m : r.Features)
    {
      const auto& nominal = phantom.Features[m.Id];
      ASSERT_EQ(m.Type, nominal.Type);
      const double heightError = m.After.Height / nominal.Height - 1.0;
      const double curvatureError = m.After.MaximumCurvature / nominal.CrestCurvature - 1.0;
      Report("phantom feature " + std::to_string(m.Id) + " height rel. error", heightError);
      Report(
        "phantom feature " + std::to_string(m.Id) + " max curvature rel. error", curvatureError);
      EXPECT_NEAR(m.After.MaximumCurvature, nominal.CrestCurvature, 0.03 * nominal.CrestCurvature);
      if (m.Type == FoldType)
      {
        EXPECT_NEAR(m.After.Height, nominal.Height, 0.01 * nominal.Height);
        EXPECT_NEAR(m.After.WidthAcrossAxis, spec.WidthY, 1e-9);
        EXPECT_NEAR(m.After.WidthAlongAxis, nominal.Width, 2.0 * spec.Spacing);
      }
      else
      {
        Report("phantom polyp " + std::to_string(m.Id) + " diameter error, mm",
          m.After.Diameter - nominal.Width);
        EXPECT_NEAR(m.After.Diameter, nominal.Width, spec.Spacing);
        EXPECT_NEAR(m.After.WidthAlongAxis, nominal.Width, spec.Spacing);
        // On the flat wall and on the crest the sphere's apex is r above its base; on the
        // side of a fold the tilted base leaves it within a few percent.
        EXPECT_NEAR(m.After.Height, nominal.Height, 0.02 * nominal.Height);
      }
    }
  }
}

TEST(FeatureMetrics, RigidMotionLeavesEveryNumberUnchanged)
{
  const Eigen::Isometry3d motion = SkewRigidMotion();
  const Eigen::Vector3d axis(1.0, 0.0, 0.0);
  Labelled phantom;
  Phantom(PaperFig2aSpec(), phantom);
  for (const Labelled& s : { LabelledFoldSheet(), PolypDisc(), phantom })
  {
    Labelled moved = s;
    moved.Mesh = Moved(s.Mesh, motion);
    const FeatureMetricsResult a = Measure(s, Options(1.2, axis));
    const FeatureMetricsResult b = Measure(moved, Options(1.2, motion.linear() * axis));
    ASSERT_EQ(a.Features.size(), b.Features.size());
    double worst = 0.0;
    for (size_t f = 0; f < a.Features.size(); ++f)
    {
      worst = std::max(worst, WorstShapeDifference(a.Features[f].After, b.Features[f].After));
      worst = std::max(worst, WorstIntrinsicDifference(a.Features[f].After, b.Features[f].After));
      EXPECT_EQ(a.Features[f].After.NumberOfRimPoints, b.Features[f].After.NumberOfRimPoints);
      EXPECT_EQ(a.Features[f].After.NumberOfBasePoints, b.Features[f].After.NumberOfBasePoints);
      EXPECT_EQ(
        a.Features[f].After.NumberOfCurvaturePoints, b.Features[f].After.NumberOfCurvaturePoints);
    }
    const double heights =
      (a.PointHeight - b.PointHeight).cwiseAbs().maxCoeff() / a.PointHeight.cwiseAbs().maxCoeff();
    Report("rigid motion: worst rel. change of a feature measure", worst);
    Report("rigid motion: worst change of point height / largest height", heights);
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(heights, 1e-9);
  }
}

TEST(FeatureMetrics, OrientationOfTheTrianglesDoesNotMatter)
{
  for (const Labelled& s : { LabelledFoldSheet(), PolypDisc() })
  {
    Labelled flipped = s;
    flipped.Mesh = FlipTriangles(s.Mesh);
    const FeatureMetricsResult a = Measure(s, Options(1.2));
    const FeatureMetricsResult b = Measure(flipped, Options(1.2));
    EXPECT_LT(WorstShapeDifference(a.Features[0].After, b.Features[0].After), 1e-9);
    EXPECT_LT(WorstIntrinsicDifference(a.Features[0].After, b.Features[0].After), 1e-9);
    EXPECT_LT((a.PointHeight - b.PointHeight).cwiseAbs().maxCoeff(), 1e-9);
    // ...while the curvature arrays change sign.
    EXPECT_NEAR(a.Curvature.MeanCurvature[0], -b.Curvature.MeanCurvature[0], 1e-9);
  }
}

TEST(FeatureMetrics, TiltedSheetMeasuresTheFoldFromItsOwnSurroundings)
{
  // The whole sheet tilted by 0.3 rad about y and bent gently: the fold keeps its height.
  const Labelled flat = LabelledFoldSheet();
  Labelled tilted = flat;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (Eigen::Index i = 0; i < tilted.Mesh.NumberOfPoints(); ++i)
  {
    tilted.Mesh.Points.row(i) = (tilt * flat.Mesh.Points.row(i).transpose()).transpose();
  }
  const FeatureMetricsResult r = Measure(tilted, Options(1.5, tilt * Eigen::Vector3d::UnitX()));
  Report("tilted sheet: fold height rel. error",
    std::abs(r.Features[0].After.Height / FoldSheetHeight - 1.0));
  EXPECT_NEAR(r.Features[0].After.Height, FoldSheetHeight, 1e-9);
  EXPECT_NEAR(r.Features[0].After.WidthAlongAxis, FoldSheetWidth, 1e-9);
}

TEST(FeatureMetrics, FullWidthFoldIsMeasuredFromItsStripsAlongTheFold)
{
  // A full-width fold's ring is two strips across the sheet; bent a little along the axis (a
  // sag across the strips), they let a quadric's curvature across the gap run away under the
  // fold. The default base (linear along the axis under each point) must give the plane's
  // height on a stretched and tilted sheet.
  Labelled sheet = LabelledFoldSheet();
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (Eigen::Index i = 0; i < sheet.Mesh.NumberOfPoints(); ++i)
  {
    Eigen::Vector3d p = sheet.Mesh.Points.row(i).transpose();
    p.x() *= 1.2;
    p.z() = 0.3 * p.z() - 0.002 * std::pow(std::abs(p.x()) - 11.0, 2) * (sheet.Ids[i] == 0);
    sheet.Mesh.Points.row(i) = (tilt * p).transpose();
  }
  FeatureMetricsOptions plane = Options(1.5, tilt * Eigen::Vector3d::UnitX());
  plane.BaseModel = BaseSurfaceModel::Plane;
  const FeatureShape byDefault =
    Measure(sheet, Options(1.5, tilt * Eigen::Vector3d::UnitX())).Features[0].After;
  const FeatureShape byPlane = Measure(sheet, plane).Features[0].After;
  Report("full-width fold, sagging strips: default-base height, mm", byDefault.Height);
  Report("full-width fold, sagging strips: plane-base height, mm", byPlane.Height);
  EXPECT_EQ(byDefault.Base, BaseFit::LocalAlongFeature);
  EXPECT_EQ(byPlane.Base, BaseFit::Plane);
  EXPECT_NEAR(byDefault.Height, 0.3 * FoldSheetHeight, 0.05 * 0.3 * FoldSheetHeight);
  EXPECT_NEAR(byPlane.Height, 0.3 * FoldSheetHeight, 0.05 * 0.3 * FoldSheetHeight);
  // A polyp's ring surrounds it: the quadric stays.
  EXPECT_EQ(Measure(PolypDisc(), Options(1.0)).Features[0].After.Base, BaseFit::Quadric);

  // The whole sheet bowed across its width, fold and wall alike (2 mm from the middle to the
  // edges; a stretched CT sheet bows so): the fold is still 4 mm above the wall beside it
  // everywhere. A plane fitted to the whole ring puts the base at the ring's mean height and
  // the fold's ends 1.3 mm higher than they are; the local base follows the bow.
  Labelled bowed = LabelledFoldSheet();
  for (Eigen::Index i = 0; i < bowed.Mesh.NumberOfPoints(); ++i)
  {
    bowed.Mesh.Points(i, 2) += 2.0 * (1.0 - std::cos(Pi * bowed.Mesh.Points(i, 1) / 20.0));
  }
  FeatureMetricsOptions bowedPlane = Options(1.5);
  bowedPlane.BaseModel = BaseSurfaceModel::Plane;
  const FeatureMetricsResult local = Measure(bowed, Options(1.5));
  const FeatureShape bowedByPlane = Measure(bowed, bowedPlane).Features[0].After;
  Report("full-width fold, bowed sheet: default-base height, mm", local.Features[0].After.Height);
  Report("full-width fold, bowed sheet: plane-base height, mm", bowedByPlane.Height);
  EXPECT_EQ(local.Features[0].After.Base, BaseFit::LocalAlongFeature);
  EXPECT_NEAR(local.Features[0].After.Height, FoldSheetHeight, 0.01 * FoldSheetHeight);
  EXPECT_GT(bowedByPlane.Height, 1.2 * FoldSheetHeight);
  // Every crest point, at any y, stands the fold's height above the base under it (along the
  // base's normal there, so by the cosine of the bow's slope less at the edges).
  for (Eigen::Index i = 0; i < bowed.Mesh.NumberOfPoints(); ++i)
  {
    if (std::abs(bowed.Mesh.Points(i, 0) - (FoldSheetStart + 0.5 * FoldSheetWidth)) < 1e-9)
    {
      const double slope = 2.0 * Pi / 20.0 * std::sin(Pi * bowed.Mesh.Points(i, 1) / 20.0);
      ASSERT_NEAR(local.PointHeight[i], FoldSheetHeight / std::sqrt(1.0 + slope * slope),
        0.02 * FoldSheetHeight)
        << "crest point at y = " << bowed.Mesh.Points(i, 1);
    }
  }
}

TEST(FeatureMetrics, FoldCarryingAPolypKeepsItsCrestCurvatureWhenStretched)
{
  // Fig. 2a (a polyp on the fold's crest), flattened to 30 % and stretched by 1.25 along x
  // only over the fold, so that edges lengthen there, with a sharp crease along the fold's
  // foot two spacings (0.8 mm) inside it, where a real stretch creases the sheet: that
  // point is within the curvature radius (1 mm) of the wall before the stretch but not after
  // it in distance, only in edge hops. The fold's maximum curvature must stay its crest
  // curvature h (pi / w)^2, not the foot's crease nor the polyp's rim.
  Labelled before;
  const FoldPhantom phantom = Phantom(PaperFig2aSpec(), before);
  const FeatureRecord& fold = phantom.Features[1];
  const double x0 = fold.X - 0.5 * fold.Width, x1 = fold.X + 0.5 * fold.Width, stretch = 1.25;
  Labelled after = before;
  for (Eigen::Index i = 0; i < after.Mesh.NumberOfPoints(); ++i)
  {
    const double x = before.Mesh.Points(i, 0);
    after.Mesh.Points(i, 0) = x + (stretch - 1.0) * (std::clamp(x, x0, x1) - x0);
    after.Mesh.Points(i, 2) *= 0.3;
    after.Mesh.Points(i, 2) += 0.01 * std::exp(-std::pow((x - (x0 + 0.8)) / 0.2, 2));
  }
  for (const Labelled* s : { &before, &after })
  {
    const double scale = s == &before ? 1.0 : 0.3 / (stretch * stretch);
    const FeatureMetricsResult r = Measure(*s, Options(1.0));
    ASSERT_EQ(r.Features.size(), 3u);
    const FeatureShape& measured = r.Features[0].After;
    Report(std::string(s == &before ? "rest" : "stretched") +
        " fold carrying a polyp: max curvature / crest",
      measured.MaximumCurvature / (scale * fold.CrestCurvature));
    EXPECT_TRUE(measured.CurvatureFromInterior);
    EXPECT_NEAR(
      measured.MaximumCurvature, scale * fold.CrestCurvature, 0.03 * scale * fold.CrestCurvature);
  }
}

TEST(FeatureMetrics, FoldHeightIsItsCrestNotThePolypsBoundaryAtTheSheetsEdge)
{
  // A full-width fold (4 mm, 40 mm long across the axis) carrying a polyp (r = 3 mm) at the
  // sheet's free edge y = 20, as Colon Flatten's cut leaves Benchmark fold 16's side polyp.
  // The stretch flattens the fold to 30 %, the polyp stays rigid and, as a membrane next to a
  // rigid body at a free edge does, the fold's points within 1 mm of the polyp and of the
  // edge stay at 90 % of their height (3.0 mm). The fold's height must be its crest along the
  // fold (1.2 mm, -70 %), not the height of those few points at the polyp's boundary.
  constexpr double r = 3.0;
  auto polypCap = [&](double x, double y)
  {
    const double d = std::hypot(x, y - 20.0);
    return d <= r ? std::sqrt(r * r - d * d) : -1.0;
  };
  Labelled before;
  before.Mesh = HeightField(-20, 20, -20, 20, 161, 161,
    [&](double x, double y)
    {
      return HalfSineFold(x, FoldSheetStart, FoldSheetWidth, FoldSheetHeight) +
        std::max(0.0, polypCap(x, y));
    });
  const Eigen::Index n = before.Mesh.NumberOfPoints();
  before.Ids.setZero(n);
  before.Types.setZero(n);
  Labelled after = before;
  Eigen::Index raised = 0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const double x = before.Mesh.Points(i, 0), y = before.Mesh.Points(i, 1);
    const bool onFold = x >= FoldSheetStart - 1e-9 && x <= FoldSheetStart + FoldSheetWidth + 1e-9;
    const bool onPolyp = polypCap(x, y) >= 0.0;
    before.Ids[i] = onPolyp ? 2 : (onFold ? 1 : 0);
    before.Types[i] = onPolyp ? PolypType : (onFold ? FoldType : 0);
    const bool staysUp = onFold && !onPolyp && std::hypot(x, y - 20.0) < r + 1.0 && y > 19.0;
    raised += staysUp ? 1 : 0;
    after.Mesh.Points(i, 2) *= onPolyp ? 1.0 : (staysUp ? 0.9 : 0.3);
  }
  after.Ids = before.Ids;
  after.Types = before.Types;
  ASSERT_GT(raised, 0);

  const FeatureMetricsResult robust = Measure(after, Options(1.5), &before.Mesh);
  FeatureMetricsOptions highest = Options(1.5);
  highest.FoldHeightPercentile = 100.0; // the fold's highest point, as before
  const FeatureMetricsResult byHighest = Measure(after, highest, &before.Mesh);
  ASSERT_EQ(robust.Features.size(), 2u);
  const FeatureMeasurement& fold = robust.Features[0];
  Report("fold with a polyp at the sheet's edge: height before, mm", fold.Before.Height);
  Report("fold with a polyp at the sheet's edge: height after, mm", fold.After.Height);
  Report("fold with a polyp at the sheet's edge: height change % (expected -70)",
    fold.ChangePercent.Height);
  Report("the same by its highest point: height after, mm", byHighest.Features[0].After.Height);
  Report(
    "the same by its highest point: height change %", byHighest.Features[0].ChangePercent.Height);
  EXPECT_NEAR(fold.Before.Height, FoldSheetHeight, 1e-3 * FoldSheetHeight);
  EXPECT_NEAR(fold.After.Height, 0.3 * FoldSheetHeight, 1e-3 * FoldSheetHeight);
  EXPECT_NEAR(fold.ChangePercent.Height, -70.0, 0.5);
  // The highest point stands at the polyp's boundary: -25 %, not the fold's -70 %.
  EXPECT_GT(byHighest.Features[0].After.Height, 0.6 * FoldSheetHeight);
  EXPECT_GT(byHighest.Features[0].ChangePercent.Height, -30.0);
  // A polyp keeps its highest point: the percentile is a fold's.
  EXPECT_EQ(robust.Features[1].After.Height, byHighest.Features[1].After.Height);
  EXPECT_EQ(robust.Features[1].Before.Height, byHighest.Features[1].Before.Height);
  EXPECT_TRUE(robust.Features[1].FoldColumns.empty());
  ASSERT_EQ(fold.FoldColumns.size(), static_cast<size_t>(fold.NumberOfPoints));

  // Measured on its own, each surface with the reference's columns (as Fold Metrics does),
  // the fold gives the same numbers.
  const FeatureMetricsResult alone = Measure(before, Options(1.5));
  const FeatureMetricsResult afterAlone = ComputeFeatureMetrics(
    after.Mesh, nullptr, after.Ids, after.Types, Options(1.5), nullptr, &alone);
  EXPECT_NEAR(alone.Features[0].After.Height, fold.Before.Height, 1e-12);
  EXPECT_NEAR(afterAlone.Features[0].After.Height, fold.After.Height, 1e-12);
  EXPECT_EQ(afterAlone.Features[0].FoldColumns, fold.FoldColumns);
}

TEST(FeatureMetrics, BeforeAfterChangePercent)
{
  // After: the fold flattened to 30 % of its height and the sheet stretched by 1.2 along x.
  const Labelled before = LabelledFoldSheet();
  Labelled after = before;
  after.Mesh.Points.col(0) *= 1.2;
  after.Mesh.Points.col(2) *= 0.3;
  const FeatureMetricsResult r = Measure(after, Options(1.5), &before.Mesh);
  ASSERT_EQ(r.Features.size(), 1u);
  const FeatureMeasurement& fold = r.Features[0];
  ASSERT_TRUE(fold.HasReference);
  const double expectedCurvatureChange = 100.0 * (0.3 / (1.2 * 1.2) - 1.0); // h (pi / w)^2
  Report("fold height change % (expected -70)", fold.ChangePercent.Height);
  Report("fold curvature change % (expected -79.17)", fold.ChangePercent.MaximumCurvature);
  EXPECT_NEAR(fold.Before.Height, FoldSheetHeight, 1e-9);
  EXPECT_NEAR(fold.After.Height, 0.3 * FoldSheetHeight, 1e-9);
  EXPECT_NEAR(fold.ChangePercent.Height, -70.0, 1e-6);
  EXPECT_NEAR(fold.ChangePercent.MaximumCurvature, expectedCurvatureChange, 0.5);
  EXPECT_NEAR(fold.ChangePercent.WidthAlongAxis, 20.0, 1e-6);
  EXPECT_NEAR(fold.ChangePercent.WidthAcrossAxis, 0.0, 1e-6);
  EXPECT_NEAR(fold.ChangePercent.Diameter,
    100.0 * (std::hypot(1.2 * FoldSheetWidth, 20.0) / std::hypot(FoldSheetWidth, 20.0) - 1.0),
    1e-6);
  EXPECT_NEAR(fold.ChangePercent.MaximumCurvature,
    100.0 * (fold.After.MaximumCurvature - fold.Before.MaximumCurvature) /
      fold.Before.MaximumCurvature,
    1e-9);

  // A polyp stretched by 16 % along the axis: its width grows 16 %, nothing else.
  const Labelled polypBefore = PolypDisc();
  Labelled polypAfter = polypBefore;
  polypAfter.Mesh.Points.col(0) *= 1.16;
  const FeatureMeasurement polyp = Measure(polypAfter, Options(1.0), &polypBefore.Mesh).Features[0];
  Report("polyp width-along change % (expected 16)", polyp.ChangePercent.WidthAlongAxis);
  Report("polyp curvature change %", polyp.ChangePercent.MaximumCurvature);
  EXPECT_NEAR(polyp.ChangePercent.WidthAlongAxis, 16.0, 1e-6);
  EXPECT_NEAR(polyp.ChangePercent.WidthAcrossAxis, 0.0, 1e-6);
  EXPECT_NEAR(polyp.ChangePercent.Height, 0.0, 1e-6);
  EXPECT_NEAR(polyp.ChangePercent.Diameter, 16.0, 0.1);
  // In its rim plane (z = 0, unchanged) too; the round rim's mean diameter grows by
  // sqrt((1.16^2 + 1) / 2).
  Report("polyp rim diameter change % (expected 8.30)", polyp.ChangePercent.RimDiameter);
  Report("polyp geodesic diameter change %", polyp.ChangePercent.GeodesicDiameter);
  Report("polyp area change %", polyp.ChangePercent.SurfaceArea);
  EXPECT_NEAR(polyp.ChangePercent.RimPlaneWidth, 16.0, 1e-6);
  EXPECT_NEAR(
    polyp.ChangePercent.RimDiameter, 100.0 * (std::sqrt((1.16 * 1.16 + 1.0) / 2.0) - 1.0), 1e-6);
  EXPECT_NEAR(polyp.ChangePercent.RimPlaneHeight, 0.0, 1e-6);
  EXPECT_GT(polyp.ChangePercent.GeodesicDiameter, 0.0);
  EXPECT_LT(polyp.ChangePercent.GeodesicDiameter, 16.0);
  EXPECT_GT(polyp.ChangePercent.SurfaceArea, 0.0);
  EXPECT_LT(polyp.ChangePercent.SurfaceArea, 16.0);

  EXPECT_NEAR(PercentChange(4.0, 1.2), -70.0, 1e-12);
  EXPECT_NEAR(PercentChange(-2.0, -1.0), 50.0, 1e-12);
  EXPECT_TRUE(std::isnan(PercentChange(0.0, 1.0)));

  FeatureShape was, now;
  was.Height = 4.0, was.MaximumCurvature = 0.5, was.WidthAlongAxis = 10.0;
  was.WidthAcrossAxis = 8.0, was.Diameter = 0.0;
  now.Height = 1.2, now.MaximumCurvature = 0.25, now.WidthAlongAxis = 11.0;
  now.WidthAcrossAxis = 8.0, now.Diameter = 3.0;
  const FeatureShape change = PercentChanges(was, now);
  EXPECT_NEAR(change.Height, -70.0, 1e-12);
  EXPECT_NEAR(change.MaximumCurvature, -50.0, 1e-12);
  EXPECT_NEAR(change.WidthAlongAxis, 10.0, 1e-12);
  EXPECT_NEAR(change.WidthAcrossAxis, 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(change.Diameter));
  EXPECT_TRUE(std::isnan(change.GeodesicDiameter)) << "a fold's (NaN before and after)";
  was.RimPlaneWidth = 8.0, was.RimDiameter = 8.0, was.RimPlaneHeight = 4.0;
  was.GeodesicDiameter = 12.0, was.SurfaceArea = 100.0;
  now.RimPlaneWidth = 8.8, now.RimDiameter = 6.0, now.RimPlaneHeight = 4.0;
  now.GeodesicDiameter = 15.0, now.SurfaceArea = 90.0;
  const FeatureShape polypChange = PercentChanges(was, now);
  EXPECT_NEAR(polypChange.RimPlaneWidth, 10.0, 1e-12);
  EXPECT_NEAR(polypChange.RimDiameter, -25.0, 1e-12);
  EXPECT_NEAR(polypChange.RimPlaneHeight, 0.0, 1e-12);
  EXPECT_NEAR(polypChange.GeodesicDiameter, 25.0, 1e-12);
  EXPECT_NEAR(polypChange.SurfaceArea, -10.0, 1e-12);
}

TEST(FeatureMetrics, DetectorFindsSyntheticFoldAndPolyp)
{
  // Half-sine fold at x in [-8, 8] and a spherical-cap polyp (r = 3, 1.5 mm high, base radius
  // 2.6 mm) on the flat wall at (20, 0).
  const double capRadius = 3.0, capDepth = 1.5, capX = 20.0;
  const double capBase = std::sqrt(capRadius * capRadius - capDepth * capDepth);
  const TriangleMesh mesh = HeightField(-20, 30, -10, 10, 201, 81,
    [&](double x, double y)
    {
      const double rho2 = (x - capX) * (x - capX) + y * y;
      const double cap =
        rho2 < capBase * capBase ? std::sqrt(capRadius * capRadius - rho2) - capDepth : 0.0;
      return HalfSineFold(x, FoldSheetStart, FoldSheetWidth, FoldSheetHeight) + cap;
    });
  SurfaceCurvatureOptions curvatureOptions;
  curvatureOptions.Radius = 1.0;
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(mesh, curvatureOptions);
  const DetectedFeatures found = DetectFeatures(mesh, curvature, FeatureDetectionOptions());
  ASSERT_EQ(found.NumberOfFolds, 1);
  ASSERT_EQ(found.NumberOfPolyps, 1);
  Eigen::Index crestPoints = 0, crestFound = 0, foldFound = 0, polypFound = 0;
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const double x = mesh.Points(i, 0), y = mesh.Points(i, 1);
    const double rho = std::hypot(x - capX, y);
    if (found.FeatureId[i] == 1)
    {
      ASSERT_EQ(found.FeatureType[i], FoldType);
      ASSERT_TRUE(x > FoldSheetStart && x < FoldSheetStart + FoldSheetWidth)
        << "fold point off the fold at x = " << x;
      ++foldFound;
    }
    else if (found.FeatureId[i] == 2)
    {
      ASSERT_EQ(found.FeatureType[i], PolypType);
      ASSERT_LT(rho, capBase) << "polyp point off the polyp";
      ++polypFound;
    }
    else
    {
      ASSERT_EQ(found.FeatureId[i], 0);
      ASSERT_EQ(found.FeatureType[i], 0);
    }
    if (std::abs(x) < 1e-9)
    {
      ++crestPoints;
      crestFound += found.FeatureId[i] == 1;
    }
    if (rho < 1e-9)
    {
      EXPECT_EQ(found.FeatureId[i], 2) << "the apex";
    }
  }
  Report("detector: fraction of crest points in the fold",
    static_cast<double>(crestFound) / crestPoints);
  Report("detector: fold points", static_cast<double>(foldFound));
  Report("detector: polyp points", static_cast<double>(polypFound));
  EXPECT_EQ(crestFound, crestPoints);

  // The detected labels feed the metrics directly. The detected fold is its crest region, so
  // it is measured from a plane through its own flanks (two strips beside a full-width fold
  // allow no quadric), so it looks lower; dilated by a quarter of its width it is whole again.
  FeatureMetricsOptions options = Options(1.0);
  const FeatureMetricsResult r =
    ComputeFeatureMetrics(mesh, nullptr, found.FeatureId, found.FeatureType, options, &curvature);
  ASSERT_EQ(r.Features.size(), 2u);
  Report("detected fold height / h, undilated", r.Features[0].After.Height / FoldSheetHeight);
  EXPECT_LT(r.Features[0].After.Height, 0.8 * FoldSheetHeight);
  EXPECT_NEAR(r.Features[1].After.MaximumCurvature, 1.0 / capRadius, 0.03 / capRadius);
  FeatureDetectionOptions dilate;
  dilate.FoldDilation = 0.25 * FoldSheetWidth;
  const DetectedFeatures grown = DetectFeatures(mesh, curvature, dilate);
  ASSERT_EQ(grown.NumberOfFolds, 1);
  ASSERT_EQ(grown.NumberOfPolyps, 1);
  EXPECT_EQ((grown.FeatureId.array() == 2).count(), polypFound) << "polyps were not dilated";
  const FeatureMetricsResult whole =
    ComputeFeatureMetrics(mesh, nullptr, grown.FeatureId, grown.FeatureType, options, &curvature);
  Report(
    "detected fold height / h, dilated by w/4", whole.Features[0].After.Height / FoldSheetHeight);
  EXPECT_NEAR(whole.Features[0].After.Height, FoldSheetHeight, 0.01 * FoldSheetHeight);
  EXPECT_NEAR(whole.Features[0].After.MaximumCurvature,
    FoldSheetHeight * Pi * Pi / (FoldSheetWidth * FoldSheetWidth),
    0.03 * FoldSheetHeight * Pi * Pi / (FoldSheetWidth * FoldSheetWidth));

  // Orientation: with flipped triangles nothing bulges towards the normals until told so.
  const TriangleMesh flipped = FlipTriangles(mesh);
  const SurfaceCurvatureResult flippedCurvature =
    ComputeSurfaceCurvature(flipped, curvatureOptions);
  EXPECT_EQ(DetectFeatures(flipped, flippedCurvature, FeatureDetectionOptions()).NumberOfPolyps, 0);
  FeatureDetectionOptions against;
  against.FeaturesBulgeAgainstNormals = true;
  const DetectedFeatures flippedFound = DetectFeatures(flipped, flippedCurvature, against);
  EXPECT_EQ(flippedFound.NumberOfFolds, 1);
  EXPECT_EQ(flippedFound.NumberOfPolyps, 1);

  // Thresholds are tunable: a higher fold curvedness leaves no fold.
  FeatureDetectionOptions strict;
  strict.FoldMinimumCurvedness = 0.5;
  EXPECT_EQ(DetectFeatures(mesh, curvature, strict).NumberOfFolds, 0);
}

TEST(FeatureMetrics, DetectorOnThePaperPhantomFindsBothPolyps)
{
  Labelled s;
  const FoldPhantom phantom = Phantom(PaperFig2aSpec(), s);
  SurfaceCurvatureOptions curvatureOptions;
  curvatureOptions.Radius = 1.0;
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(s.Mesh, curvatureOptions);
  const DetectedFeatures found = DetectFeatures(s.Mesh, curvature, FeatureDetectionOptions());
  EXPECT_GE(found.NumberOfFolds, 1);
  EXPECT_EQ(found.NumberOfPolyps, 2);
  for (Eigen::Index i = 0; i < s.Mesh.NumberOfPoints(); ++i)
  {
    if (found.FeatureType[i] == PolypType)
    {
      ASSERT_EQ(s.Types[i], PolypType) << "detected polyp point " << i << " is not on a polyp";
    }
    if (found.FeatureType[i] == FoldType)
    {
      ASSERT_EQ(s.Types[i], FoldType) << "detected fold point " << i << " is not on the fold";
    }
  }
}

TEST(FeatureMetrics, BadInputReportsProblemAndFix)
{
  const Labelled s = LabelledFoldSheet();
  const FeatureMetricsOptions options = Options(1.5);
  auto measure = [&](const TriangleMesh& mesh, const TriangleMesh* reference,
                   const Eigen::VectorXi& ids, const Eigen::VectorXi& types,
                   const FeatureMetricsOptions& o)
  { return ThrownMessage([&] { ComputeFeatureMetrics(mesh, reference, ids, types, o); }); };

  EXPECT_TRUE(Contains(
    measure(TriangleMesh(), nullptr, Eigen::VectorXi(), Eigen::VectorXi(), options), "empty"));

  TriangleMesh smaller = s.Mesh;
  smaller.Points.conservativeResize(smaller.NumberOfPoints() - 1, 3);
  smaller.Triangles.conservativeResize(10, 3);
  EXPECT_TRUE(
    Contains(measure(s.Mesh, &smaller, s.Ids, s.Types, options), "same points in the same order"));

  EXPECT_TRUE(Contains(
    measure(s.Mesh, nullptr, s.Ids.head(10), s.Types, options), "feature id array has 10 values"));
  EXPECT_TRUE(Contains(measure(s.Mesh, nullptr, s.Ids, s.Types.head(10), options),
    "feature type array has 10 values"));

  Eigen::VectorXi negative = s.Ids;
  negative[5] = -2;
  EXPECT_TRUE(
    Contains(measure(s.Mesh, nullptr, negative, s.Types, options), "negative feature id"));

  Eigen::VectorXi mixed = s.Types;
  mixed[80] = PolypType; // x = 0, y = -10: on the fold
  ASSERT_EQ(s.Ids[80], 1);
  EXPECT_TRUE(Contains(measure(s.Mesh, nullptr, s.Ids, mixed, options), "same type"));

  Eigen::VectorXi unknown = s.Types * 3;
  EXPECT_TRUE(
    Contains(measure(s.Mesh, nullptr, s.Ids, unknown, options), "type 1 (fold) or 2 (polyp)"));

  Eigen::VectorXi tiny = s.Ids;
  tiny[0] = 7; // a single-point feature in the corner
  const std::string tooFew = measure(s.Mesh, nullptr, tiny, tiny.cwiseMin(1) * FoldType, options);
  EXPECT_TRUE(Contains(tooFew, "feature 7 has only 1 point ")) << tooFew;

  const Eigen::VectorXi everything = Eigen::VectorXi::Ones(s.Mesh.NumberOfPoints());
  EXPECT_TRUE(
    Contains(measure(s.Mesh, nullptr, everything, everything, options), "surrounding points"));

  FeatureMetricsOptions zeroAxis = options;
  zeroAxis.StretchAxis.setZero();
  EXPECT_TRUE(Contains(measure(s.Mesh, nullptr, s.Ids, s.Types, zeroAxis), "stretch axis is zero"));
  FeatureMetricsOptions normalAxis = options;
  normalAxis.StretchAxis = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(
    Contains(measure(s.Mesh, nullptr, s.Ids, s.Types, normalAxis), "perpendicular to the surface"));
  FeatureMetricsOptions noRadius = options;
  noRadius.Curvature.Radius = 0.0;
  EXPECT_TRUE(Contains(measure(s.Mesh, nullptr, s.Ids, s.Types, noRadius), "curvature radius"));
  FeatureMetricsOptions noRing = options;
  noRing.BaseRingWidth = -1.0;
  EXPECT_TRUE(Contains(measure(s.Mesh, nullptr, s.Ids, s.Types, noRing), "base ring width"));
  FeatureMetricsOptions tinyRadius = options;
  tinyRadius.Curvature.Radius = 0.01;
  EXPECT_TRUE(Contains(
    measure(s.Mesh, nullptr, s.Ids, s.Types, tinyRadius), "increase the curvature radius"));

  TriangleMesh broken = s.Mesh;
  broken.Triangles(3, 1) = broken.Triangles(3, 0);
  EXPECT_TRUE(
    Contains(measure(s.Mesh, &broken, s.Ids, s.Types, options), "reference surface is invalid"));

  const SurfaceCurvatureResult otherCurvature =
    ComputeSurfaceCurvature(Icosphere(1.0, 1), SurfaceCurvatureOptions());
  EXPECT_TRUE(Contains(
    ThrownMessage(
      [&] { ComputeFeatureMetrics(s.Mesh, nullptr, s.Ids, s.Types, options, &otherCurvature); }),
    "another surface"));

  // Detector.
  EXPECT_TRUE(Contains(
    ThrownMessage([&] { DetectFeatures(s.Mesh, otherCurvature, FeatureDetectionOptions()); }),
    "another surface"));
  const SurfaceCurvatureResult curvature = ComputeSurfaceCurvature(s.Mesh, options.Curvature);
  FeatureDetectionOptions badIndex;
  badIndex.FoldMinimumShapeIndex = 0.9;
  EXPECT_TRUE(
    Contains(ThrownMessage([&] { DetectFeatures(s.Mesh, curvature, badIndex); }), "shape-index"));
  FeatureDetectionOptions badGrow;
  badGrow.GrowFraction = 0.0;
  EXPECT_TRUE(
    Contains(ThrownMessage([&] { DetectFeatures(s.Mesh, curvature, badGrow); }), "grow fraction"));
  FeatureDetectionOptions badDilation;
  badDilation.PolypDilation = -1.0;
  EXPECT_TRUE(
    Contains(ThrownMessage([&] { DetectFeatures(s.Mesh, curvature, badDilation); }), "dilation"));

  FeatureMetricsOptions badPercentile = options;
  badPercentile.FoldHeightPercentile = 101.0;
  EXPECT_TRUE(Contains(
    measure(s.Mesh, nullptr, s.Ids, s.Types, badPercentile), "fold height percentile is 101"));
  FeatureMetricsOptions badColumns = options;
  badColumns.FoldColumnWidth = 0.0;
  EXPECT_TRUE(
    Contains(measure(s.Mesh, nullptr, s.Ids, s.Types, badColumns), "fold column width is 0"));
  const FeatureMetricsResult unlabelled = ComputeFeatureMetrics(
    s.Mesh, nullptr, Eigen::VectorXi::Zero(s.Mesh.NumberOfPoints()), Eigen::VectorXi(), options);
  EXPECT_TRUE(Contains(
    ThrownMessage([&]
      { ComputeFeatureMetrics(s.Mesh, nullptr, s.Ids, s.Types, options, nullptr, &unlabelled); }),
    "measure the reference with the same labels"));

  // No features at all is not an error: an empty table.
  EXPECT_TRUE(ComputeFeatureMetrics(
    s.Mesh, nullptr, Eigen::VectorXi::Zero(s.Mesh.NumberOfPoints()), Eigen::VectorXi(), options)
                .Features.empty());
}
