#include "QuasistaticSolver.h"

#include "FoldPhantom.h"
#include "MembraneEnergy.h"

#include "StructuredSheet.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace foldremoval;

namespace
{
using testmesh::StructuredSheet;

QuasistaticStretchOptions FixedLoad(StretchLoadMode mode)
{
  QuasistaticStretchOptions o;
  o.LoadMode = mode;
  o.AutomaticStop = false;
  o.EndBandWidth = 0.5; // the end columns only (spacing 1)
  return o;
}

void ExpectOk(const QuasistaticStretchResult& r)
{
  ASSERT_EQ(r.Status, StretchStatus::Ok) << r.Message;
}

double Mu(const QuasistaticStretchOptions& o)
{
  return 1e-6 * o.YoungModulus / (2.0 * (1.0 + o.PoissonRatio)); // N/mm^2
}

/// Expects the stretch to refuse the input with a message containing words, and no output.
void ExpectError(
  const TriangleMesh& mesh, const QuasistaticStretchOptions& o, const std::string& words)
{
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  EXPECT_EQ(r.Status, StretchStatus::Error) << words;
  EXPECT_NE(r.Message.find(words), std::string::npos) << "message: " << r.Message;
  EXPECT_EQ(r.Points.rows(), 0);
  EXPECT_EQ(CheckStretchInput(mesh, o), r.Message) << "the check without the solve says the same";
}

/// Options out of their ranges: how to spoil the options, and words of the message.
std::vector<std::pair<std::function<void(QuasistaticStretchOptions&)>, std::string>>
OutOfRangeOptions()
{
  return {
    { [](QuasistaticStretchOptions& b) { b.YoungModulus = std::nan(""); }, "Young" },
    { [](QuasistaticStretchOptions& b) { b.Thickness = 0.0; }, "thickness" },
    { [](QuasistaticStretchOptions& b) { b.BendingLength = -0.1; }, "bending length" },
    { [](QuasistaticStretchOptions& b) { b.Axis = Eigen::Vector3d(std::nan(""), 0.0, 0.0); },
      "not finite" },
    { [](QuasistaticStretchOptions& b) { b.EndForce = -1.0; }, "end force" },
    { [](QuasistaticStretchOptions& b) { b.NumberOfLoadSteps = 0; }, "number of load steps" },
    { [](QuasistaticStretchOptions& b)
      {
        b.AutomaticStop = true;
        b.StopStretch = 1.0;
      },
      "stop stretch" },
    { [](QuasistaticStretchOptions& b)
      {
        b.AutomaticStop = true;
        b.StopPercentile = 0.0;
      },
      "stop percentile" },
    { [](QuasistaticStretchOptions& b) { b.Tolerance = 0.0; }, "tolerance" },
    { [](QuasistaticStretchOptions& b) { b.MaximumNewtonIterations = 0; }, "Newton iterations" },
    { [](QuasistaticStretchOptions& b) { b.DampingFloor = 1.0; }, "damping floor" },
    { [](QuasistaticStretchOptions& b) { b.MaximumStepRefinements = 31; }, "step refinements" },
    { [](QuasistaticStretchOptions& b) { b.SolverMaximumTriangleAngle = 60.0; },
      "maximum triangle angle" },
    { [](QuasistaticStretchOptions& b) { b.SolverMaximumTriangleAngle = 180.0; },
      "maximum triangle angle" },
    { [](QuasistaticStretchOptions& b)
      {
        b.Inertial = true;
        b.Density = 0.0;
      },
      "inertial mode" },
    { [](QuasistaticStretchOptions& b)
      {
        b.Inertial = true;
        b.Duration = -1.0;
      },
      "inertial mode" },
  };
}
}

TEST(QuasistaticSolver, PatchTestGivesUniformStrain)
{
  // Irregular interior (points moved randomly in the plane), ends straight: a uniform stretch
  // must be reproduced exactly by constant-strain triangles.
  TriangleMesh mesh = StructuredSheet(10.0, 5.0, 1.0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const double x = mesh.Points(i, 0), y = mesh.Points(i, 1);
    if (x > 1.5 && x < 8.5)
    {
      mesh.Points(i, 0) += jitter(rng);
      if (y > 0.5 && y < 4.5)
      {
        mesh.Points(i, 1) += jitter(rng);
      }
    }
  }
  for (StretchLoadMode mode : { StretchLoadMode::PrescribedStretch, StretchLoadMode::EndForces })
  {
    QuasistaticStretchOptions o = FixedLoad(mode);
    o.PoissonRatio = 0.0;
    o.NumberOfLoadSteps = 2;
    const double s = 1.2;
    o.StretchRatio = s;
    o.EndForce = o.Thickness * 5.0 * Mu(o) * (s - 1.0 / s);
    const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
    ExpectOk(r);
    const double maxDeviation = std::max((r.TriangleStretches.col(0).array() - s).abs().maxCoeff(),
      (r.TriangleStretches.col(1).array() - 1.0).abs().maxCoeff());
    std::cout << (mode == StretchLoadMode::EndForces ? "end forces" : "prescribed")
              << ": patch test, largest deviation of a principal stretch from (1.2, 1) "
              << maxDeviation << "\n";
    EXPECT_LT(maxDeviation, 1e-10);
    EXPECT_LT((r.PointStretches.col(0).array() - s).abs().maxCoeff(), 1e-10);
    EXPECT_LT(r.Displacement.col(2).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(r.StepPoints.size(), 3u);
  }
}

TEST(QuasistaticSolver, UniaxialStripForceAndWidth)
{
  // nu = 0 (lambda = 0): psi = mu/2 (s1^2 + s2^2 - 2 - 2 ln s1 s2); the lateral stress
  // mu (s2 - 1/s2) vanishes at s2 = 1, so the width stays; the axial first Piola stress is
  // mu (s - 1/s), so the end force is F = t W mu (s - 1/s).
  const double W = 4.0;
  const TriangleMesh mesh = StructuredSheet(20.0, W, 1.0);
  double worstForce = 0.0, worstWidth = 0.0, worstStretch = 0.0;
  for (double s : { 1.05, 1.2, 1.5, 2.0 })
  {
    QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::PrescribedStretch);
    o.PoissonRatio = 0.0;
    o.StretchRatio = s;
    o.NumberOfLoadSteps = 4;
    const double expected = o.Thickness * W * Mu(o) * (s - 1.0 / s);
    const QuasistaticStretchResult prescribed = RunQuasistaticStretch(mesh, o);
    ExpectOk(prescribed);
    const double width = prescribed.Points.col(1).maxCoeff() - prescribed.Points.col(1).minCoeff();
    worstForce = std::max(worstForce, std::abs(prescribed.AppliedEndForce / expected - 1.0));
    worstWidth = std::max(worstWidth, std::abs(width / W - 1.0));

    // The same through the force: the strip must reach the stretch s.
    o.LoadMode = StretchLoadMode::EndForces;
    o.EndForce = expected;
    const QuasistaticStretchResult forced = RunQuasistaticStretch(mesh, o);
    ExpectOk(forced);
    worstStretch = std::max(worstStretch, std::abs(forced.Log.back().SeparationRatio / s - 1.0));
    worstStretch =
      std::max(worstStretch, (forced.TriangleStretches.col(0).array() / s - 1.0).abs().maxCoeff());
    const double forcedWidth = forced.Points.col(1).maxCoeff() - forced.Points.col(1).minCoeff();
    worstWidth = std::max(worstWidth, std::abs(forcedWidth / W - 1.0));
  }
  std::cout << "uniaxial strip: worst relative error of the end force " << worstForce
            << ", of the stretch under "
            << "force " << worstStretch << ", of the width " << worstWidth << "\n";
  EXPECT_LT(worstForce, 1e-6);
  EXPECT_LT(worstStretch, 1e-6);
  EXPECT_LT(worstWidth, 1e-6);
}

TEST(QuasistaticSolver, ArbitraryAxisGivesTheSameForce)
{
  // The strip rotated in space and stretched along its own (rotated) axis.
  const TriangleMesh flat = StructuredSheet(20.0, 4.0, 1.0);
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  TriangleMesh rotated = flat;
  rotated.Points = flat.Points * R.transpose();
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::PrescribedStretch);
  o.PoissonRatio = 0.3;
  o.StretchRatio = 1.3;
  o.NumberOfLoadSteps = 3;
  const QuasistaticStretchResult a = RunQuasistaticStretch(flat, o);
  o.Axis = R * Eigen::Vector3d::UnitX() * 2.5; // any length
  const QuasistaticStretchResult b = RunQuasistaticStretch(rotated, o);
  ExpectOk(a);
  ExpectOk(b);
  EXPECT_NEAR(b.AppliedEndForce / a.AppliedEndForce, 1.0, 1e-9);
  EXPECT_LT((b.Points - a.Points * R.transpose()).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(QuasistaticSolver, StretchFieldsOfAnyStateMatchTheFinalStatesOwn)
{
  // A folded strip pulled along a tilted axis (the solver works in a rotated frame): the fields
  // computed afterwards for the final positions equal the ones the stretch filled, and the
  // rest state has unit stretches and no energy.
  const TriangleMesh flat = StructuredSheet(20.0, 6.0, 1.0,
    [](double x, double)
    { return x > 8 && x < 12 ? std::sin(3.14159265358979 * (x - 8) / 4) : 0.0; });
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  TriangleMesh mesh = flat;
  mesh.Points = flat.Points * R.transpose();
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::PrescribedStretch);
  o.Axis = R * Eigen::Vector3d::UnitX();
  o.PoissonRatio = 0.3;
  o.StretchRatio = 1.2;
  o.NumberOfLoadSteps = 2;
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  const StretchFieldOutputs recomputed = ComputeStretchFields(mesh, o, r.Points);
  ASSERT_EQ(recomputed.PointStretches.rows(), mesh.NumberOfPoints());
  ASSERT_EQ(recomputed.TriangleEnergyDensity.size(), mesh.NumberOfTriangles());
  EXPECT_GT(r.PointStretches.col(0).maxCoeff(), 1.1);
  EXPECT_LT((recomputed.PointStretches - r.PointStretches).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((recomputed.TriangleStretches - r.TriangleStretches).cwiseAbs().maxCoeff(), 1e-9);
  const double density = r.PointEnergyDensity.cwiseAbs().maxCoeff();
  EXPECT_GT(density, 0.0);
  EXPECT_LT(
    (recomputed.PointEnergyDensity - r.PointEnergyDensity).cwiseAbs().maxCoeff(), 1e-9 * density);
  EXPECT_LT((recomputed.TriangleEnergyDensity - r.TriangleEnergyDensity).cwiseAbs().maxCoeff(),
    1e-9 * density);

  const StretchFieldOutputs rest = ComputeStretchFields(mesh, o, mesh.Points);
  EXPECT_LT((rest.PointStretches.array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_LT(rest.PointEnergyDensity.cwiseAbs().maxCoeff(), 1e-9 * density);
}

TEST(QuasistaticSolver, NewtonConvergesQuadratically)
{
  // Clamped ends with nu = 0.3 give a non-uniform state; one load step from rest.
  const TriangleMesh mesh = StructuredSheet(20.0, 4.0, 1.0);
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::PrescribedStretch);
  o.PoissonRatio = 0.3;
  o.StretchRatio = 1.3;
  o.NumberOfLoadSteps = 1;
  o.Tolerance = 1e-12;
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_EQ(r.Log.size(), 1u);
  const std::vector<double>& res = r.Log[0].ResidualHistory;
  std::cout << "Newton residuals:";
  for (double v : res)
  {
    std::cout << " " << v;
  }
  std::cout << "\n";
  // Quadratic: once in the basin (residual < 1e-2) and above round-off (1e-13), each residual
  // is at most the square of the previous one (log r_{k+1} / log r_k >= 1.8 as well).
  int checked = 0;
  for (std::size_t k = 0; k + 1 < res.size(); ++k)
  {
    if (res[k] < 1e-2 && res[k + 1] > 1e-13)
    {
      EXPECT_LE(res[k + 1], res[k] * res[k]) << "iteration " << k;
      EXPECT_GT(std::log(res[k + 1]) / std::log(res[k]), 1.8) << "iteration " << k;
      ++checked;
    }
  }
  EXPECT_GE(checked, 1);
  EXPECT_LT(res.back(), 1e-12);
}

TEST(QuasistaticSolver, StopRuleRefinesAnOvershootingStep)
{
  // A flat strip strains uniformly; with three load steps the second one jumps from a median
  // stretch of about 1.0033 to 1.0067, past the threshold 1.005 by more than 25 % of 0.005, so
  // it is re-solved at interpolated loads (regula falsi) and the run stops near the threshold.
  const TriangleMesh mesh = StructuredSheet(20.0, 4.0, 1.0);
  QuasistaticStretchOptions o;
  o.EndBandWidth = 0.5;
  o.NumberOfLoadSteps = 3;
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  EXPECT_TRUE(r.StoppedAutomatically);
  int overshoots = 0;
  for (const StretchStepLog& log : r.Log)
  {
    overshoots += log.Converged && !log.Accepted;
  }
  std::cout << "stop rule: " << r.Message << "\n";
  EXPECT_GE(overshoots, 1);
  EXPECT_GE(r.Log.back().StretchPercentile, o.StopStretch);
  EXPECT_LE(r.Log.back().StretchPercentile, o.StopStretch + 0.25 * (o.StopStretch - 1.0));
  EXPECT_NEAR(
    r.TriangleStretches.col(0).maxCoeff(), r.Log.back().StretchPercentile, 1e-9); // uniform
  // Rest, step 1, then the refined states (an undershoot may be kept on the way to the stop).
  EXPECT_GE(r.StepPoints.size(), 3u);
  EXPECT_LE(r.StepPoints.size(), 6u);
}

TEST(QuasistaticSolver, BadInputGivesAnErrorStatus)
{
  const TriangleMesh good = StructuredSheet(10.0, 4.0, 1.0);
  const QuasistaticStretchOptions defaults = FixedLoad(StretchLoadMode::EndForces);
  TriangleMesh nan = good;
  nan.Points(7, 1) = std::nan("");
  ExpectError(nan, defaults, "NaN");
  TriangleMesh zeroArea = good;
  zeroArea.Points.row(zeroArea.Triangles(3, 2)) = 0.5 *
    (zeroArea.Points.row(zeroArea.Triangles(3, 0)) + zeroArea.Points.row(zeroArea.Triangles(3, 1)));
  ExpectError(zeroArea, defaults, "zero area");
  TriangleMesh duplicate = good;
  duplicate.Triangles.conservativeResize(good.NumberOfTriangles() + 1, 3);
  duplicate.Triangles.row(good.NumberOfTriangles()) = good.Triangles.row(5).reverse();
  ExpectError(duplicate, defaults, "duplicate");
  TriangleMesh nonManifold = good;
  nonManifold.Points.conservativeResize(good.NumberOfPoints() + 1, 3);
  nonManifold.Points.row(good.NumberOfPoints()) << 5.3, 2.2, 1.0;
  nonManifold.Triangles.conservativeResize(good.NumberOfTriangles() + 1, 3);
  nonManifold.Triangles.row(good.NumberOfTriangles()) << good.Triangles(20, 0),
    good.Triangles(20, 1), static_cast<int>(good.NumberOfPoints());
  ExpectError(nonManifold, defaults, "non-manifold");
  TriangleMesh outOfRange = good;
  outOfRange.Triangles(2, 1) = 1000;
  ExpectError(outOfRange, defaults, "outside");
  ExpectError(TriangleMesh(), defaults, "no triangles");
  EXPECT_EQ(CheckStretchInput(good, defaults), "");

  QuasistaticStretchOptions o = defaults;
  o.Axis = Eigen::Vector3d::Zero();
  ExpectError(good, o, "zero length");
  o = defaults;
  o.Axis = Eigen::Vector3d(0.0, 0.0, 1.0); // along the flat sheet's normal: extent of round-off
  ExpectError(good, o, "perpendicular to the surface");
  o = defaults;
  o.EndBandWidth = 0.0;
  ExpectError(good, o, "end band width");
  o = defaults;
  o.EndBandWidth = 6.0;
  ExpectError(good, o, "overlap");
  // A diamond whose tips are single points: the tip band holds one point.
  TriangleMesh diamond;
  diamond.Points.resize(6, 3);
  diamond.Points << 0, 0, 0, 2, -1, 0, 2, 1, 0, 4, -1, 0, 4, 1, 0, 6, 0, 0;
  diamond.Triangles.resize(4, 3);
  diamond.Triangles << 0, 1, 2, 1, 3, 2, 2, 3, 4, 3, 5, 4;
  o = defaults;
  o.EndBandWidth = 1.0;
  ExpectError(diamond, o, "holds 1 point");
  o = defaults;
  o.EndForce = 1e6;
  ExpectError(good, o, "degenerate");
  o = FixedLoad(StretchLoadMode::PrescribedStretch);
  o.StretchRatio = 0.8;
  ExpectError(good, o, "compress");
  o.StretchRatio = 50.0;
  ExpectError(good, o, "too large");
  o = defaults;
  o.PoissonRatio = 0.7;
  ExpectError(good, o, "Poisson");
  o = defaults;
  o.YoungModulus = -1.0;
  ExpectError(good, o, "Young");
  // Every other option out of its range, each with its own message.
  for (const auto& [spoil, words] : OutOfRangeOptions())
  {
    o = defaults;
    spoil(o);
    ExpectError(good, o, words);
  }
  // Two pieces: a strip plus a separate patch that touches neither end.
  TriangleMesh pieces = good;
  const Eigen::Index np = good.NumberOfPoints(), ntri = good.NumberOfTriangles();
  pieces.Points.conservativeResize(np + 3, 3);
  pieces.Points.bottomRows(3) << 4, 6, 0, 5, 6, 0, 4.5, 7, 0;
  pieces.Triangles.conservativeResize(ntri + 1, 3);
  pieces.Triangles.row(ntri) << np, np + 1, np + 2;
  ExpectError(pieces, defaults, "separate pieces");
}

TEST(QuasistaticSolver, AbortAndUnconvergedStepKeepTheLastGoodState)
{
  const TriangleMesh mesh = StructuredSheet(20.0, 4.0, 1.0);
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::PrescribedStretch);
  o.StretchRatio = 1.3;
  o.NumberOfLoadSteps = 3;
  int calls = 0;
  const QuasistaticStretchResult aborted =
    RunQuasistaticStretch(mesh, o, [&calls](double) { return ++calls < 3; });
  EXPECT_EQ(aborted.Status, StretchStatus::Aborted);
  EXPECT_FALSE(aborted.Message.empty());
  EXPECT_EQ(aborted.Points.rows(), mesh.NumberOfPoints());
  EXPECT_TRUE(aborted.Points.allFinite());

  // One Newton iteration and no refinement cannot reach 1e-8 for a 2x stretch of a strip
  // with clamped ends and nu = 0.3 (not a uniform state the predictor could guess).
  o.PoissonRatio = 0.3;
  o.StretchRatio = 2.0;
  o.NumberOfLoadSteps = 1;
  o.MaximumNewtonIterations = 1;
  o.MaximumStepRefinements = 0;
  const QuasistaticStretchResult unconverged = RunQuasistaticStretch(mesh, o);
  EXPECT_EQ(unconverged.Status, StretchStatus::UnconvergedStep);
  EXPECT_NE(unconverged.Message.find("did not converge"), std::string::npos) << unconverged.Message;
  EXPECT_EQ((unconverged.Points - mesh.Points).cwiseAbs().maxCoeff(), 0.0); // the rest state
  ASSERT_EQ(unconverged.Log.size(), 1u);
  EXPECT_FALSE(unconverged.Log[0].Converged);
  EXPECT_GT(unconverged.Log[0].Residual, 1e-8);
  EXPECT_EQ(unconverged.Message.find("needle"), std::string::npos) << unconverged.Message;
  EXPECT_EQ(unconverged.Log[0].StepLengthHistory.size(), 1u);
  EXPECT_EQ(unconverged.Log[0].DampingHistory.size(), 1u);
  ASSERT_EQ(unconverged.Log[0].KrylovHistory.size(), 1u);
  ASSERT_EQ(unconverged.Log[0].ProjectedHistory.size(), 1u);
  ASSERT_EQ(unconverged.Log[0].IterationSecondsHistory.size(), 1u);
  EXPECT_EQ(unconverged.Log[0].ProjectedHistory[0], unconverged.Log[0].ProjectedIterations);
  EXPECT_GT(unconverged.Log[0].IterationSecondsHistory[0], 0.0);

  // The same with a needle triangle (a point moved to 1e-3 mm from its neighbour): the message
  // names it and the fix.
  TriangleMesh needled = mesh;
  needled.Points(27, 0) = needled.Points(28, 0) - 1e-3;
  const QuasistaticStretchResult withNeedles = RunQuasistaticStretch(needled, o);
  ASSERT_EQ(withNeedles.Status, StretchStatus::UnconvergedStep);
  EXPECT_NE(withNeedles.Message.find("needle triangle(s)"), std::string::npos)
    << withNeedles.Message;
  EXPECT_NE(withNeedles.Message.find("Minimum Edge Length"), std::string::npos)
    << withNeedles.Message;
}

TEST(QuasistaticSolver, SpatialInvarianceQuasistaticNotInertial)
{
  // Two identical hemispherical polyps on a flat sheet (Fold Phantom), 14 mm and 18 mm from
  // the pulled ends, pulled to a nominal 1 % strain.
  FoldPhantomSpec spec;
  spec.LengthX = 50.0;
  spec.WidthY = 16.0;
  spec.Spacing = 0.5;
  spec.Polyps = { { 14.0, 8.0, 2.0 }, { 32.0, 8.0, 2.0 } };
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  auto width = [&phantom](const PointMatrix& p, int id)
  {
    double lo = 1e300, hi = -1e300;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
    {
      if (phantom.FeatureId[i] == id)
      {
        lo = std::min(lo, p(i, 0));
        hi = std::max(hi, p(i, 0));
      }
    }
    return hi - lo;
  };
  const double w1 = width(phantom.Mesh.Points, 1), w2 = width(phantom.Mesh.Points, 2);
  ASSERT_NEAR(w1, w2, 1e-9);

  QuasistaticStretchOptions o;
  o.AutomaticStop = false;
  o.EndBandWidth = 1.0;
  o.NumberOfLoadSteps = 4;
  const double s = 1.01;
  o.EndForce = o.Thickness * spec.WidthY * Mu(o) * (s - 1.0 / s);
  const QuasistaticStretchResult quasi = RunQuasistaticStretch(phantom.Mesh, o);
  ExpectOk(quasi);
  const double dq1 = width(quasi.Points, 1) - w1, dq2 = width(quasi.Points, 2) - w2;

  o.Inertial = true;
  o.Duration = 0.003; // s; the stress wave (sqrt(E/rho) ~ 7 m/s) crosses the sheet in ~7 ms
  o.NumberOfLoadSteps = 12;
  const QuasistaticStretchResult dynamic = RunQuasistaticStretch(phantom.Mesh, o);
  ExpectOk(dynamic);
  const double dd1 = width(dynamic.Points, 1) - w1, dd2 = width(dynamic.Points, 2) - w2;
  const double gapQuasi = std::abs(dq1 - dq2) / std::abs(dq1);
  const double gapDynamic = std::abs(dd1 - dd2) / std::max(std::abs(dd1), std::abs(dd2));
  std::cout << "polyp width change (mm): quasistatic " << dq1 << " vs " << dq2 << " (gap "
            << 100 * gapQuasi << " %), inertial " << dd1 << " vs " << dd2 << " (gap "
            << 100 * gapDynamic << " %)\n";
  EXPECT_GT(std::abs(dq1), 0.02); // the polyps did widen
  EXPECT_LT(gapQuasi, 0.01);
  EXPECT_GT(gapDynamic, 0.2);
  EXPECT_GT(gapDynamic, 10.0 * gapQuasi);
}

TEST(QuasistaticSolver, FoldFlattensAtTheAutomaticStopWhileAFlatPolypKeepsItsWidth)
{
  // Fold Phantom: a full-width half-sine fold (x0 = 30, w = 12, h = 4 mm) and a hemispherical
  // polyp (r = 3 mm) on the flat wall, coarse mesh; default options (end forces, automatic
  // force and stop).
  FoldPhantomSpec spec;
  spec.LengthX = 60.0;
  spec.WidthY = 20.0;
  spec.Spacing = 0.75;
  spec.Folds = { { 30.0, 12.0, 4.0 } };
  spec.Polyps = { { 12.0, 10.0, 3.0 } };
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  const TriangleMesh& mesh = phantom.Mesh;
  const QuasistaticStretchOptions o;
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  EXPECT_TRUE(r.StoppedAutomatically) << r.Message;

  auto foldHeight = [&](const PointMatrix& p)
  {
    double top = -1e300, base = 0.0;
    int baseCount = 0;
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      if (phantom.FeatureId[i] == 1)
      {
        top = std::max(top, p(i, 2));
      }
      else if (phantom.FeatureId[i] == 0)
      {
        base += p(i, 2);
        ++baseCount;
      }
    }
    return top - base / baseCount;
  };
  auto polypWidth = [&](const PointMatrix& p)
  {
    double lo = 1e300, hi = -1e300;
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      if (phantom.FeatureId[i] == 2)
      {
        lo = std::min(lo, p(i, 0));
        hi = std::max(hi, p(i, 0));
      }
    }
    return hi - lo;
  };
  const double heightBefore = foldHeight(mesh.Points), heightAfter = foldHeight(r.Points);
  const double heightDrop = 1.0 - heightAfter / heightBefore;
  const double widthChange = polypWidth(r.Points) / polypWidth(mesh.Points) - 1.0;
  int iterations = 0;
  for (const StretchStepLog& log : r.Log)
  {
    iterations += log.Iterations;
    // The total potential never increases within a step (beyond round-off).
    for (std::size_t k = 1; k < log.EnergyHistory.size(); ++k)
    {
      EXPECT_LE(
        log.EnergyHistory[k], log.EnergyHistory[k - 1] + 1e-12 * std::abs(log.EnergyHistory[k - 1]))
        << "step " << log.Step << " iteration " << k;
    }
  }
  std::cout << "fold phantom (" << mesh.NumberOfPoints() << " points): stopped at load fraction "
            << r.Log.back().LoadFraction << " after " << r.Log.size() << " step attempts, "
            << iterations << " Newton iterations, " << r.TotalSeconds << " s; median stretch "
            << r.Log.back().StretchPercentile << "; fold height " << heightBefore << " -> "
            << heightAfter << " mm (-" << 100 * heightDrop << " %); flat polyp width change "
            << 100 * widthChange << " %\n";
  EXPECT_GE(heightDrop, 0.70);
  EXPECT_LT(std::abs(widthChange), 0.02);
  EXPECT_GE(r.Log.back().StretchPercentile, o.StopStretch);
  EXPECT_LE(r.Log.back().StretchPercentile, o.StopStretch + 0.25 * (o.StopStretch - 1.0));
  EXPECT_EQ(r.StepPoints.size(), r.StepLoadFractions.size());
  EXPECT_GT(r.BendingRigidity, 0.0);
}

TEST(QuasistaticSolver, PaperFig2aPresetAtTheAutomaticStop)
{
  // The paper's Fig. 2(a) phantom (one fold, a polyp on the flat wall, one on the fold's crest)
  // on a coarser mesh (1.25 mm instead of 0.4 mm) to keep the test fast; default options.
  FoldPhantomSpec spec = PaperFig2aSpec();
  spec.Spacing = 1.25;
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  const QuasistaticStretchResult r =
    RunQuasistaticStretch(phantom.Mesh, QuasistaticStretchOptions());
  ExpectOk(r);
  ASSERT_TRUE(r.StoppedAutomatically);
  auto extent = [&phantom](const PointMatrix& p, int id, int axis)
  {
    double lo = 1e300, hi = -1e300, wall = 0.0;
    int wallCount = 0;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
    {
      if (phantom.FeatureId[i] == id)
      {
        lo = std::min(lo, p(i, axis));
        hi = std::max(hi, p(i, axis));
      }
      else if (phantom.FeatureId[i] == 0)
      {
        wall += p(i, 2);
        ++wallCount;
      }
    }
    return axis == 2 ? hi - wall / wallCount : hi - lo; // height above the wall, or width
  };
  // Feature ids: 1 the fold, 2 the flat-wall polyp, 3 the polyp on the crest.
  const double foldDrop = 1.0 - extent(r.Points, 1, 2) / extent(phantom.Mesh.Points, 1, 2);
  const double flatWidth = extent(r.Points, 2, 0) / extent(phantom.Mesh.Points, 2, 0) - 1.0;
  const double flatHeight = extent(r.Points, 2, 2) / extent(phantom.Mesh.Points, 2, 2) - 1.0;
  const double crestWidth = extent(r.Points, 3, 0) / extent(phantom.Mesh.Points, 3, 0) - 1.0;
  std::cout << "Paper Fig. 2a (" << phantom.Mesh.NumberOfPoints() << " points, " << r.TotalSeconds
            << " s): fold height -" << 100 * foldDrop << " % (paper -70 %); flat polyp width "
            << 100 * flatWidth << " %, height " << 100 * flatHeight
            << " % (paper: unchanged); crest polyp width " << 100 * crestWidth
            << " % (paper +16 %)\n";
  EXPECT_GE(foldDrop, 0.70);
  EXPECT_LT(std::abs(flatWidth), 0.02);
  EXPECT_LT(std::abs(flatHeight), 0.05);
  EXPECT_GT(crestWidth, flatWidth); // the crest polyp is pulled along with the unfolding fold
}

namespace
{
/// A 40 x 16 mm sheet at 0.3 mm (7.2k points) with one full-width half-sine fold (x0 = 15,
/// w = 10, h = 3 mm), and options that make it multilevel (the default needs 8000 points).
TriangleMesh MultilevelSheet()
{
  return StructuredSheet(40.0, 16.0, 0.3,
    [](double x, double)
    { return x > 15.0 && x < 25.0 ? 3.0 * std::sin(M_PI * (x - 15.0) / 10.0) : 0.0; });
}

QuasistaticStretchOptions MultilevelOptions()
{
  QuasistaticStretchOptions o;
  o.MultilevelMinimumPoints = 4000;
  return o;
}

int LevelIterations(const QuasistaticStretchResult& r, int level)
{
  int iterations = 0;
  for (const StretchStepLog& log : r.Log)
  {
    iterations += log.Level == level ? log.Iterations : 0;
  }
  return iterations;
}

/// One time step per accepted log entry, at its load fraction, the last one the result.
void ExpectOneTimeStepPerAcceptedStep(const QuasistaticStretchResult& r)
{
  int accepted = 0;
  for (const StretchStepLog& log : r.Log)
  {
    if (log.Accepted)
    {
      ++accepted;
      EXPECT_EQ(log.Step, accepted);
      EXPECT_DOUBLE_EQ(r.StepLoadFractions[accepted], log.LoadFraction);
    }
  }
  EXPECT_EQ(r.StepPoints.size(), static_cast<std::size_t>(accepted) + 1);
  EXPECT_EQ(r.StepPoints.back(), r.Points);
}
}

TEST(QuasistaticSolver, MultilevelSolveReachesThisMeshsEquilibrium)
{
  // The load path on the coarse mesh, the final state on this one: the same equilibrium as a
  // solve on this mesh alone at the same load, at a fraction of the Newton iterations here.
  const TriangleMesh mesh = MultilevelSheet();
  const QuasistaticStretchOptions o = MultilevelOptions();
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_GE(r.LevelPoints.size(), 2u);
  ASSERT_TRUE(r.StoppedAutomatically) << r.Message;
  const StretchStepLog& last = r.Log.back();
  EXPECT_EQ(last.Level, 0);
  EXPECT_TRUE(last.Converged && last.Accepted);
  EXPECT_LE(last.Residual, o.Tolerance);
  EXPECT_GE(last.StretchPercentile, o.StopStretch);
  EXPECT_LE(last.StretchPercentile, o.StopStretch + 0.25 * (o.StopStretch - 1.0));

  // Time steps: one per accepted log entry, load fractions increasing to the final one.
  ExpectOneTimeStepPerAcceptedStep(r);

  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  single.AutomaticStop = false;
  single.EndForce = r.TotalEndForce * last.LoadFraction;
  single.NumberOfLoadSteps = 5;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  ExpectOk(s);
  const double difference = (s.Points - r.Points).cwiseAbs().maxCoeff();
  std::cout << "multilevel (" << r.LevelPoints[0] << " over " << r.LevelPoints[1]
            << " points): " << r.Message << "\n  " << LevelIterations(r, 0)
            << " Newton iterations on this mesh against " << LevelIterations(s, 0)
            << " for the load path on it alone; largest point difference " << difference << " mm\n";
  EXPECT_LT(difference, 1e-6);
  EXPECT_LT(LevelIterations(r, 0), LevelIterations(s, 0) / 2);
}

TEST(QuasistaticSolver, MultilevelPrescribedStretchPullsEveryLevelAlike)
{
  const TriangleMesh mesh = MultilevelSheet();
  QuasistaticStretchOptions o = MultilevelOptions();
  o.LoadMode = StretchLoadMode::PrescribedStretch;
  o.StretchRatio = 1.08;
  o.AutomaticStop = false;
  o.NumberOfLoadSteps = 5;
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_GE(r.LevelPoints.size(), 2u);
  EXPECT_DOUBLE_EQ(r.Log.back().LoadFraction, 1.0);
  EXPECT_NEAR(r.Log.back().SeparationRatio, 1.08, 1e-12);
  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  ExpectOk(s);
  const double difference = (s.Points - r.Points).cwiseAbs().maxCoeff();
  std::cout
    << "prescribed stretch 1.08, multilevel against this mesh alone: largest point difference "
    << difference << " mm, end force " << r.AppliedEndForce << " vs " << s.AppliedEndForce
    << " N\n";
  EXPECT_LT(difference, 1e-6);
  EXPECT_NEAR(r.AppliedEndForce / s.AppliedEndForce, 1.0, 1e-6);
}

namespace
{
/// The fine level's linear systems by conjugate gradients with the multilevel preconditioner
/// (the default) against Cholesky factorizations (forced by a threshold above the mesh size):
/// the same equilibrium, and no factorization of the fine matrix.
void ExpectIterativeSolverMatchesDirect(
  const QuasistaticStretchOptions& iterative, std::size_t expectedLevels)
{
  const TriangleMesh mesh = MultilevelSheet();
  QuasistaticStretchOptions direct = iterative;
  direct.IterativeSolverMinimumPoints = 1000000;
  const QuasistaticStretchResult d = RunQuasistaticStretch(mesh, direct);
  const QuasistaticStretchResult i = RunQuasistaticStretch(mesh, iterative);
  ExpectOk(d);
  ExpectOk(i);
  ASSERT_EQ(i.LevelPoints.size(), expectedLevels);
  int levels = 0;
  auto fineLevel = [&levels](const QuasistaticStretchResult& r, int& factorizations,
                     int& coarseFactorizations, int& krylov)
  {
    factorizations = coarseFactorizations = krylov = levels = 0;
    for (const StretchStepLog& log : r.Log)
    {
      if (log.Level == 0)
      {
        levels = std::max(levels, log.PreconditionerLevels);
        factorizations += log.Factorizations;
        coarseFactorizations += log.CoarseFactorizations;
        krylov += log.KrylovIterations;
        // The per-iteration counts add up to the step's.
        int perIteration = 0;
        for (const int k : log.KrylovHistory)
        {
          perIteration += k;
        }
        EXPECT_EQ(perIteration, log.KrylovIterations);
      }
    }
  };
  int factorizations = 0, coarseFactorizations = 0, krylov = 0;
  fineLevel(d, factorizations, coarseFactorizations, krylov);
  EXPECT_GE(factorizations, 1);
  EXPECT_EQ(coarseFactorizations, 0);
  EXPECT_EQ(levels, 0);
  fineLevel(i, factorizations, coarseFactorizations, krylov);
  // One smoothing level per mesh level above the coarsest.
  EXPECT_EQ(levels, static_cast<int>(expectedLevels) - 1);
  const double difference = (d.Points - i.Points).cwiseAbs().maxCoeff();
  std::cout << expectedLevels << "-level iterative solver: " << LevelIterations(i, 0)
            << " Newton and " << krylov << " CG iterations, " << coarseFactorizations
            << " coarse factorizations; largest point difference to "
               "the direct solver "
            << difference << " mm\n";
  EXPECT_EQ(factorizations, 0);
  EXPECT_GE(coarseFactorizations, 1);
  // Within the Newton iterations' count of a direct solve: the preconditioner is good enough
  // that the inexact solves do not slow the Newton convergence down.
  EXPECT_LE(LevelIterations(i, 0), LevelIterations(d, 0) + 1);
  EXPECT_LE(i.Log.back().Residual, iterative.Tolerance);
  EXPECT_DOUBLE_EQ(i.Log.back().LoadFraction, d.Log.back().LoadFraction);
  EXPECT_LT(difference, 1e-6);
}
}

TEST(QuasistaticSolver, TwoLevelIterativeSolverGivesTheDirectSolversEquilibrium)
{
  // Two mesh levels: one smoothing level, the coarse level's Galerkin matrix factorized.
  ExpectIterativeSolverMatchesDirect(MultilevelOptions(), 2);
}

TEST(QuasistaticSolver, ThreeLevelIterativeSolverGivesTheDirectSolversEquilibrium)
{
  // Three mesh levels: a V-cycle over two smoothing levels (the middle one on the Galerkin
  // matrix), the coarsest Galerkin matrix factorized.
  QuasistaticStretchOptions o = MultilevelOptions();
  o.MultilevelMinimumPoints = 1000;
  ExpectIterativeSolverMatchesDirect(o, 3);
}

TEST(QuasistaticSolver, ExportsTheLastLinearSystemAndItsHierarchy)
{
  // BenchmarkStretch --compare-amg solves the input mesh's last Newton system again with other
  // preconditioners: the matrix, its right-hand side and the multilevel hierarchy must match.
  const TriangleMesh mesh = MultilevelSheet();
  QuasistaticStretchOptions o = MultilevelOptions();
  o.ExportLastMatrix = true;
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_GE(r.LevelPoints.size(), 2u);
  const Eigen::Index n = r.LastMatrix.rows();
  EXPECT_EQ(n, r.NumberOfFreeDofs);
  ASSERT_EQ(r.LastRightHandSide.size(), n);
  EXPECT_GT(r.LastRightHandSide.norm(), 0.0);
  ASSERT_EQ(r.LastProlongations.size(), r.LevelPoints.size() - 1);
  ASSERT_EQ(r.LastDofBlocks.size(), r.LastProlongations.size());
  Eigen::Index rows = n;
  for (std::size_t k = 0; k < r.LastProlongations.size(); ++k)
  {
    EXPECT_EQ(r.LastProlongations[k].rows(), rows);
    EXPECT_EQ(static_cast<Eigen::Index>(r.LastDofBlocks[k].Block.size()), rows);
    EXPECT_GT(r.LastProlongations[k].cols(), 0);
    EXPECT_LT(r.LastProlongations[k].cols(), rows);
    rows = r.LastProlongations[k].cols();
  }
  // The right-hand side is the last solve's: minus the gradient of the state before the last
  // Newton step, larger than the converged state's residual allows.
  EXPECT_GT(r.Log.back().KrylovIterations, 0);

  o.ExportLastMatrix = false;
  const QuasistaticStretchResult plain = RunQuasistaticStretch(mesh, o);
  EXPECT_EQ(plain.LastRightHandSide.size(), 0);
  EXPECT_TRUE(plain.LastProlongations.empty());
  EXPECT_EQ(plain.Points, r.Points); // exporting does not change the solve
}

namespace
{
/// MultilevelSheet with deterministic noise of the given amplitude (mm, peak to peak) on its
/// height, like an isosurface's: its own hinges turn by more than a simulation level's bound.
TriangleMesh NoisyMultilevelSheet(double amplitude)
{
  return StructuredSheet(40.0, 16.0, 0.3,
    [amplitude](double x, double y)
    {
      const double fold = x > 15.0 && x < 25.0 ? 3.0 * std::sin(M_PI * (x - 15.0) / 10.0) : 0.0;
      return fold +
        amplitude *
        (std::sin(2.1 * x + 1.3 * y) + std::sin(-1.7 * x + 2.4 * y + 1.0) +
          std::sin(3.1 * x - 0.9 * y + 2.0) + std::sin(0.6 * x + 3.3 * y + 3.0)) /
        4.0;
    });
}

/// The load fraction of the last accepted step on the input mesh.
double StopLoad(const QuasistaticStretchResult& r)
{
  double load = 0.0;
  for (const StretchStepLog& log : r.Log)
  {
    load = log.Accepted && log.Level == 0 ? log.LoadFraction : load;
  }
  return load;
}
} // namespace

namespace
{
/// Factorizations and conjugate-gradient iterations on the input mesh, and whether a V-cycle
/// solve came before its first factorization (in that attempt or an earlier one).
struct InputMeshSolves
{
  int Factorizations = 0;
  int Krylov = 0;
  bool VCycleFirst = false;
};

InputMeshSolves SolvesOnTheInputMesh(const QuasistaticStretchResult& r)
{
  InputMeshSolves s;
  bool factorized = false;
  for (const StretchStepLog& log : r.Log)
  {
    if (log.Level != 0)
    {
      continue;
    }
    s.Factorizations += log.Factorizations;
    s.Krylov += log.KrylovIterations;
    s.VCycleFirst = s.VCycleFirst || (!factorized && log.PreconditionerLevels > 0);
    factorized = factorized || log.Factorizations > 0;
  }
  return s;
}
} // namespace

TEST(QuasistaticSolver, SlowMultilevelSolvesHandTheLevelToFactorizations)
{
  // A noisy sheet's input mesh starts with the V-cycle; once a solve needs more CG iterations
  // than FactorizeAfterIterations, the level's later solves use Cholesky factorizations. The
  // equilibrium and the stop are the V-cycle's; above FactorizationMaximumPoints nothing
  // switches.
  const TriangleMesh mesh = NoisyMultilevelSheet(0.2);
  QuasistaticStretchOptions never = MultilevelOptions();
  never.FactorizeAfterIterations = 0;
  QuasistaticStretchOptions early = MultilevelOptions();
  early.FactorizeAfterIterations = 2;
  QuasistaticStretchOptions tooLarge = early;
  tooLarge.FactorizationMaximumPoints = static_cast<int>(mesh.NumberOfPoints()) - 1;
  const QuasistaticStretchResult n = RunQuasistaticStretch(mesh, never);
  const QuasistaticStretchResult e = RunQuasistaticStretch(mesh, early);
  const QuasistaticStretchResult t = RunQuasistaticStretch(mesh, tooLarge);
  ExpectOk(n);
  ExpectOk(e);
  ExpectOk(t);
  ASSERT_GE(n.LevelPoints.size(), 2u) << n.Message;
  const InputMeshSolves ns = SolvesOnTheInputMesh(n), es = SolvesOnTheInputMesh(e),
                        ts = SolvesOnTheInputMesh(t);
  std::cout << "input mesh: V-cycle only " << ns.Krylov
            << " CG iterations; switched: " << es.Factorizations << " factorizations, " << es.Krylov
            << " CG iterations\n";
  EXPECT_EQ(ns.Factorizations, 0);
  EXPECT_EQ(ts.Factorizations, 0);
  EXPECT_GE(es.Factorizations, 1);
  EXPECT_TRUE(es.VCycleFirst);
  EXPECT_LT(es.Krylov, ns.Krylov);
  EXPECT_DOUBLE_EQ(StopLoad(e), StopLoad(n));
  EXPECT_LE(e.Log.back().Residual, early.Tolerance);
  EXPECT_LT((e.Points - n.Points).cwiseAbs().maxCoeff(), 1e-6);
}

namespace
{
/// The stop, the time steps and the equilibrium of a nested solve against the load path on
/// the input mesh alone.
void ExpectTheSingleLevelStop(
  const TriangleMesh& mesh, const QuasistaticStretchOptions& o, std::size_t levels = 2)
{
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_EQ(r.LevelPoints.size(), levels) << r.Message; // the relaxed coarse levels accepted
  EXPECT_NE(r.Message.find("which decided the stop"), std::string::npos) << r.Message;
  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  ExpectOk(s);
  ASSERT_TRUE(r.StoppedAutomatically && s.StoppedAutomatically) << r.Message << "\n" << s.Message;
  EXPECT_DOUBLE_EQ(StopLoad(r), StopLoad(s));
  EXPECT_NEAR(r.Log.back().StretchPercentile, s.Log.back().StretchPercentile, 1e-7);
  const double difference = (s.Points - r.Points).cwiseAbs().maxCoeff();
  std::cout << "nested (" << r.LevelPoints[0] << " over " << r.LevelPoints[1]
            << " points): " << r.Message << "\n  " << LevelIterations(r, 0)
            << " Newton iterations on this mesh against " << LevelIterations(s, 0)
            << " for the load path on it alone, stop at " << StopLoad(r) << " against "
            << StopLoad(s) << "; largest point difference " << difference << " mm\n";
  EXPECT_LT(difference, 1e-6);
  EXPECT_LT(LevelIterations(r, 0), LevelIterations(s, 0) / 2);

  // The time steps: the coarse states carried over, then this mesh's own, one per accepted
  // step at the single-level path's loads.
  ExpectOneTimeStepPerAcceptedStep(r);
  EXPECT_EQ(r.StepLoadFractions, s.StepLoadFractions);
}
} // namespace

TEST(QuasistaticSolver, NoisySheetNestedIterationStopsWhereTheSingleLevelPathStops)
{
  // Its coarse meshes' hinges turn by more than a simulation level's bound but within 1.5
  // times its own: the load path on the coarse mesh, the stop decided on this one.
  ExpectTheSingleLevelStop(NoisyMultilevelSheet(0.2), MultilevelOptions());
}

TEST(QuasistaticSolver, NoisySheetNestedIterationRecurses)
{
  // The coarse level has a relaxed coarser level of its own, and is solved nested from it.
  QuasistaticStretchOptions o = MultilevelOptions();
  o.MultilevelMinimumPoints = 1000;
  ExpectTheSingleLevelStop(NoisyMultilevelSheet(0.15), o, 3);
}

namespace
{
/// A growth displacement taking half of NoisyMultilevelSheet's fold down, plus a detail that
/// varies from point to point by up to detail mm (what a CT sheet's flattened noise gives).
PointMatrix HalfTheFoldGrown(const TriangleMesh& mesh, double detail)
{
  PointMatrix growth = PointMatrix::Zero(mesh.NumberOfPoints(), 3);
  for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
  {
    const double x = mesh.Points(i, 0);
    const double scatter = static_cast<double>((i * 7919) % 13) / 12.0 - 0.5;
    growth(i, 2) =
      x > 15.0 && x < 25.0 ? -1.5 * std::sin(M_PI * (x - 15.0) / 10.0) + detail * scatter : 0.0;
  }
  return growth;
}
} // namespace

TEST(QuasistaticSolver, NoisySheetNestedIterationWithFoldGrowth)
{
  // Fold Growth: the stop waits for the growth; the nested solve still stops where the
  // single-level path does.
  const TriangleMesh mesh = NoisyMultilevelSheet(0.2);
  QuasistaticStretchOptions o = MultilevelOptions();
  o.GrowthDisplacement = HalfTheFoldGrown(mesh, 0.0);
  ExpectTheSingleLevelStop(mesh, o);
}

TEST(QuasistaticSolver, NoisySheetCarriedStartHasTheGrowthBetweenCoarsePoints)
{
  // Fold Growth on a CT sheet flattens the fold's noise too: a growth displacement that varies
  // from point to point, which the coarse level's points sample but cannot interpolate. The
  // carried start must add that detail (the fine mesh's own grown shape), or it starts far
  // from equilibrium and fails.
  const TriangleMesh mesh = NoisyMultilevelSheet(0.2);
  QuasistaticStretchOptions o = MultilevelOptions();
  o.GrowthDisplacement = HalfTheFoldGrown(mesh, 1.5);
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_EQ(r.LevelPoints.size(), 2u) << r.Message;
  EXPECT_EQ(r.Message.find("did not converge"), std::string::npos) << r.Message;
  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  ExpectOk(s);
  EXPECT_DOUBLE_EQ(StopLoad(r), StopLoad(s));
  EXPECT_LT((s.Points - r.Points).cwiseAbs().maxCoeff(), 1e-5);
  // Without the detail the carried starts fail and this mesh walks its path again from rest.
  EXPECT_LT(LevelIterations(r, 0), LevelIterations(s, 0) / 2)
    << LevelIterations(r, 0) << " against " << LevelIterations(s, 0);
}

TEST(QuasistaticSolver, NoisySheetFailedCarriedStartIsRetriedOneStepEarlier)
{
  // The carried start at the uniform step before the coarse crossing (0.4) needs 6 Newton
  // iterations on this sheet; allowed 5, it fails, and this mesh starts from the coarse state
  // one uniform step earlier (5 iterations) instead of from rest, and stops where the load path
  // on this mesh alone stops.
  QuasistaticStretchOptions o = MultilevelOptions();
  o.CarriedStartMaximumIterations = 5;
  const TriangleMesh mesh = NoisyMultilevelSheet(0.35);
  ExpectTheSingleLevelStop(mesh, o);
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  EXPECT_NE(r.Message.find("did not converge on this mesh, so it started one load step earlier"),
    std::string::npos)
    << r.Message;
  EXPECT_EQ(r.Message.find("from rest"), std::string::npos) << r.Message;
  std::vector<const StretchStepLog*> fine;
  for (const StretchStepLog& log : r.Log)
  {
    if (log.Level == 0)
    {
      fine.push_back(&log);
    }
  }
  ASSERT_GE(fine.size(), 2u);
  EXPECT_FALSE(fine[0]->Converged || fine[0]->Accepted);
  EXPECT_EQ(fine[0]->Iterations, o.CarriedStartMaximumIterations);
  EXPECT_TRUE(fine[1]->Converged && fine[1]->Accepted);
  EXPECT_NEAR(fine[1]->LoadFraction, fine[0]->LoadFraction - 1.0 / o.NumberOfLoadSteps, 1e-12);
  // No load step from rest on this mesh: it starts at the retried carried state.
  EXPECT_GT(fine[1]->LoadFraction, 1.5 / o.NumberOfLoadSteps);
}

TEST(QuasistaticSolver, NoisySheetCarriedStartsThatAllFailStartFromRest)
{
  // Allowed 3 Newton iterations, the carried starts fail at 0.45, 0.4 and 0.35; this mesh then
  // runs its load path from rest (the coarse states as predictors) and still stops where the
  // load path on it alone stops.
  QuasistaticStretchOptions o = MultilevelOptions();
  o.CarriedStartMaximumIterations = 3;
  const TriangleMesh mesh = NoisyMultilevelSheet(0.2);
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  EXPECT_NE(r.Message.find("so it started from rest"), std::string::npos) << r.Message;
  int failedStarts = 0;
  for (const StretchStepLog& log : r.Log)
  {
    failedStarts += log.Level == 0 && !log.Converged ? 1 : 0;
  }
  EXPECT_EQ(failedStarts, 3);
  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  ExpectOk(s);
  ASSERT_TRUE(r.StoppedAutomatically && s.StoppedAutomatically) << r.Message;
  EXPECT_DOUBLE_EQ(StopLoad(r), StopLoad(s));
  EXPECT_LT((s.Points - r.Points).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(r.StepLoadFractions, s.StepLoadFractions);
}

TEST(QuasistaticSolver, CoarseLevelsOfNoisySheetsAreRelaxedOnlySoFar)
{
  // A smooth enough sheet keeps the simulation level (the final state solved from its); a
  // sheet whose coarse hinges turn by more than 1.5 times its own gets no coarse level.
  const QuasistaticStretchOptions o = MultilevelOptions();
  const QuasistaticStretchResult smooth = RunQuasistaticStretch(NoisyMultilevelSheet(0.1), o);
  ExpectOk(smooth);
  ASSERT_EQ(smooth.LevelPoints.size(), 2u);
  EXPECT_NE(smooth.Message.find("the final state on this mesh"), std::string::npos)
    << smooth.Message;

  const TriangleMesh rough = NoisyMultilevelSheet(0.4);
  const QuasistaticStretchResult r = RunQuasistaticStretch(rough, o);
  ExpectOk(r);
  EXPECT_EQ(r.LevelPoints.size(), 1u) << r.Message;
  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  EXPECT_EQ(RunQuasistaticStretch(rough, single).Points, r.Points);
}

TEST(QuasistaticSolver, NoisySheetIndefiniteExactSolveStopsBeforeItsProjectedReSolve)
{
  // The carried start of a noisy sheet with a detailed growth: the exact stiffness is
  // indefinite at one of its Newton iterations, and the V-cycle preconditioner built from it is
  // not positive definite along the first residual. Truncated conjugate gradients stop there
  // (r^T M^-1 r <= 0) and, as that iterate is no inexact Newton step, the iteration re-solves
  // with the projected stiffness at once: its CG iterations are the projected solve's alone,
  // where the untruncated loop first ran on the exact stiffness to its breakdown (a third more).
  // The stretch stops where the load path on this mesh alone stops.
  const TriangleMesh mesh = NoisyMultilevelSheet(0.2);
  QuasistaticStretchOptions o = MultilevelOptions();
  o.GrowthDisplacement = HalfTheFoldGrown(mesh, 1.5);
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  ExpectOk(r);
  ASSERT_EQ(r.LevelPoints.size(), 2u) << r.Message;
  int failures = 0, largestKrylov = 0, krylov = 0;
  for (const StretchStepLog& log : r.Log)
  {
    if (log.Level == 0)
    {
      failures += log.FactorizationFailures;
      krylov += log.KrylovIterations;
      for (const int k : log.KrylovHistory)
      {
        largestKrylov = std::max(largestKrylov, k);
      }
    }
  }
  std::cout << failures << " failed exact solves, " << LevelIterations(r, 0) << " Newton and "
            << krylov << " CG iterations on this mesh, at most " << largestKrylov
            << " in one Newton iteration\n";
  EXPECT_GE(failures, 1);
  EXPECT_LE(largestKrylov, 170);
  QuasistaticStretchOptions single = o;
  single.Multilevel = false;
  const QuasistaticStretchResult s = RunQuasistaticStretch(mesh, single);
  ExpectOk(s);
  EXPECT_DOUBLE_EQ(StopLoad(r), StopLoad(s));
  EXPECT_LT((s.Points - r.Points).cwiseAbs().maxCoeff(), 1e-5);
}

namespace
{
/// A hemispherical polyp (r = 3 mm) on a flat 40 x 16 mm sheet, pulled to 1.2 times its
/// length: the width along the axis of the polyp's cap (more than 1 mm above the wall) and the
/// polyp's height, relative to rest, with the polyp's
/// points (FeatureId 1) given the stiffness factor (1: none) on a one- or two-level solve.
std::pair<double, double> PolypChangeUnderPull(double factor, bool twoLevels)
{
  FoldPhantomSpec spec;
  spec.LengthX = 40.0;
  spec.WidthY = 16.0;
  spec.Spacing = 0.5;
  spec.Polyps = { { 20.0, 8.0, 3.0 } };
  const FoldPhantom phantom = GenerateFoldPhantom(spec);
  const TriangleMesh& mesh = phantom.Mesh;
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::PrescribedStretch);
  o.StretchRatio = 1.2;
  o.NumberOfLoadSteps = 4;
  o.Multilevel = twoLevels;
  o.MultilevelMinimumPoints = 1000;
  if (factor != 1.0)
  {
    o.PointStiffnessFactor.assign(static_cast<std::size_t>(mesh.NumberOfPoints()), 1.0);
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      if (phantom.FeatureId[i] == 1)
      {
        o.PointStiffnessFactor[static_cast<std::size_t>(i)] = factor;
      }
    }
  }
  const QuasistaticStretchResult r = RunQuasistaticStretch(mesh, o);
  EXPECT_EQ(r.Status, StretchStatus::Ok) << r.Message;
  EXPECT_EQ(r.LevelPoints.size() > 1, twoLevels);
  auto widthAndHeight = [&](const PointMatrix& p)
  {
    double lo = 1e300, hi = -1e300, top = -1e300;
    for (Eigen::Index i = 0; i < mesh.NumberOfPoints(); ++i)
    {
      if (phantom.FeatureId[i] == 1 && mesh.Points(i, 2) > 1.0) // the cap above its foot
      {
        lo = std::min(lo, p(i, 0));
        hi = std::max(hi, p(i, 0));
        top = std::max(top, p(i, 2));
      }
    }
    return std::make_pair(hi - lo, top);
  };
  const std::pair<double, double> before = widthAndHeight(mesh.Points);
  const std::pair<double, double> after = widthAndHeight(r.Points);
  return { after.first / before.first - 1.0, after.second / before.second - 1.0 };
}
}

TEST(QuasistaticSolver, StiffPolypKeepsItsShapeUnderAPullThatStretchesItOtherwise)
{
  for (bool twoLevels : { false, true })
  {
    const std::pair<double, double> soft = PolypChangeUnderPull(1.0, twoLevels);
    const std::pair<double, double> stiff = PolypChangeUnderPull(100.0, twoLevels);
    std::cout << (twoLevels ? "two levels" : "one level") << ": polyp width / height change, "
              << "factor 1: " << 100 * soft.first << " / " << 100 * soft.second
              << " %, factor 100: " << 100 * stiff.first << " / " << 100 * stiff.second << " %\n";
    EXPECT_GT(soft.first, 0.1) << "the pull stretches a polyp as stiff as the wall";
    // (the cap's lower rim still ovalises a little: the shell bends, and its bending length
    // is short)
    EXPECT_LT(std::abs(stiff.first), 0.06) << "a stiff polyp keeps its width";
    EXPECT_LT(std::abs(stiff.second), 0.02) << "and its height";
  }
}

TEST(QuasistaticSolver, BadPointStiffnessFactorsGiveAnErrorStatus)
{
  const TriangleMesh good = StructuredSheet(10.0, 4.0, 1.0);
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::EndForces);
  o.PointStiffnessFactor.assign(static_cast<std::size_t>(good.NumberOfPoints()), 1.0);
  EXPECT_EQ(CheckStretchInput(good, o), "");
  o.PointStiffnessFactor[3] = 0.5;
  ExpectError(good, o, "stiffness factors must be finite and >= 1");
  o.PointStiffnessFactor[3] = std::nan("");
  ExpectError(good, o, "stiffness factors must be finite and >= 1");
  o.PointStiffnessFactor.assign(static_cast<std::size_t>(good.NumberOfPoints() - 1), 2.0);
  ExpectError(good, o, "one value per point");
}

namespace
{
/// A 30 x 10 sheet (spacing 1) with a cap at each of four interior points: the point moved to
/// 0.003 mm above the middle of the edge below it, which makes two slivers (largest angles
/// about 179.3 and 179.7 degrees), as an isosurface of CT has them.
TriangleMesh SheetWithCaps()
{
  TriangleMesh sheet = StructuredSheet(30.0, 10.0, 1.0);
  for (const auto& ij :
    { std::make_pair(8, 4), std::make_pair(12, 6), std::make_pair(17, 5), std::make_pair(22, 8) })
  {
    sheet.Points.row(ij.second * 31 + ij.first) << ij.first + 0.5, ij.second - 1 + 0.003, 0.0;
  }
  return sheet;
}
} // namespace

TEST(QuasistaticSolver, SolvesOnACopyWithoutSliverCapsAndMeasuresOnTheInputsTriangles)
{
  const TriangleMesh mesh = SheetWithCaps();
  QuasistaticStretchOptions o = FixedLoad(StretchLoadMode::EndForces);
  o.NumberOfLoadSteps = 4;
  const QuasistaticStretchResult flipped = RunQuasistaticStretch(mesh, o);
  ExpectOk(flipped);
  EXPECT_GE(flipped.SolverCapFlips, 4);
  ASSERT_EQ(flipped.Points.rows(), mesh.NumberOfPoints());
  ASSERT_EQ(flipped.TriangleStretches.rows(), mesh.NumberOfTriangles());
  const StretchFieldOutputs own = ComputeStretchFields(mesh, o, flipped.Points, 1.0);
  EXPECT_TRUE(flipped.TriangleStretches == own.TriangleStretches)
    << "the fields are measured on the input's triangles";
  EXPECT_TRUE(flipped.PointEnergyDensity == own.PointEnergyDensity);

  QuasistaticStretchOptions asGiven = o;
  asGiven.SolverMaximumTriangleAngle = 0.0;
  const QuasistaticStretchResult unflipped = RunQuasistaticStretch(mesh, asGiven);
  ExpectOk(unflipped);
  EXPECT_EQ(unflipped.SolverCapFlips, 0);
  // Two triangulations of the same sheet under the same end force: the same stretch, apart
  // from the slivers' own stiffness.
  const double separation = flipped.Log.back().SeparationRatio - 1.0;
  EXPECT_GT(separation, 1e-3);
  EXPECT_NEAR(unflipped.Log.back().SeparationRatio - 1.0, separation, 0.02 * separation);

  // A sheet without caps is solved on its own triangles: bit for bit the result without flips.
  const TriangleMesh plain = StructuredSheet(30.0, 10.0, 1.0);
  const QuasistaticStretchResult plainDefault = RunQuasistaticStretch(plain, o);
  const QuasistaticStretchResult plainAsGiven = RunQuasistaticStretch(plain, asGiven);
  EXPECT_EQ(plainDefault.SolverCapFlips, 0);
  EXPECT_TRUE(plainDefault.Points == plainAsGiven.Points);
}
