#include "MembraneEnergy.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <iostream>
#include <random>

using namespace foldremoval;

namespace
{
struct Triangle
{
  Eigen::Vector3d X[3];
};

// A generic (non-axis-aligned, non-equilateral) triangle in 3-D, in mm.
Triangle RestTriangle()
{
  Triangle t;
  t.X[0] = Eigen::Vector3d(0.3, -0.2, 1.1);
  t.X[1] = Eigen::Vector3d(1.4, 0.1, 0.7);
  t.X[2] = Eigen::Vector3d(0.5, 1.2, 1.6);
  return t;
}

MembraneMaterial Material(double nu = 0.3)
{
  // E = 50 kPa = 0.05 N/mm^2, the paper's modulus.
  return MembraneMaterial::FromYoungPoisson(0.05, nu, 1.2);
}

Eigen::Matrix3d RandomDisplacement(std::mt19937& rng, double amplitude)
{
  std::uniform_real_distribution<double> dist(-amplitude, amplitude);
  Eigen::Matrix3d u;
  for (int i = 0; i < 9; ++i)
  {
    u.data()[i] = dist(rng);
  }
  return u;
}

Vector9d Gradient(const MembraneElement& e, const MembraneMaterial& m, const Eigen::Matrix3d& u)
{
  Vector9d g;
  MembraneEnergyDerivatives(e, m, u, &g, nullptr);
  return g;
}

double MinEigenvalue(const Eigen::MatrixXd& A)
{
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A).eigenvalues().minCoeff();
}
}

TEST(MembraneEnergy, ZeroEnergyAndGradientAtRestAndUnderRigidMotion)
{
  const Triangle t = RestTriangle();
  const MembraneElement e = MakeMembraneElement(t.X[0], t.X[1], t.X[2]);
  const MembraneMaterial m = Material();
  ASSERT_NEAR(e.RestArea, 0.5 * (t.X[1] - t.X[0]).cross(t.X[2] - t.X[0]).norm(), 1e-14);

  Vector9d g;
  EXPECT_EQ(MembraneEnergyDerivatives(e, m, Eigen::Matrix3d::Zero(), &g, nullptr), 0.0);
  EXPECT_EQ(g.norm(), 0.0);

  // Rotation by 0.7 rad about a skew axis plus a translation: no strain.
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  Eigen::Matrix3d u;
  for (int a = 0; a < 3; ++a)
  {
    u.col(a) = R * t.X[a] + Eigen::Vector3d(3, -1, 2) - t.X[a];
  }
  const double energy = MembraneEnergyDerivatives(e, m, u, &g, nullptr);
  EXPECT_LT(std::abs(energy), 1e-17);
  EXPECT_LT(g.norm(), 1e-15);
  const Eigen::Vector2d s = MembranePrincipalStretches(e, u);
  EXPECT_NEAR(s[0], 1.0, 1e-14);
  EXPECT_NEAR(s[1], 1.0, 1e-14);
}

TEST(MembraneEnergy, GradientMatchesFiniteDifferences)
{
  const Triangle t = RestTriangle();
  const MembraneElement e = MakeMembraneElement(t.X[0], t.X[1], t.X[2]);
  std::mt19937 rng(7);
  double worst = 0.0;
  for (double nu : { 0.0, 0.3, 0.45 })
  {
    const MembraneMaterial m = Material(nu);
    for (int trial = 0; trial < 20; ++trial)
    {
      const Eigen::Matrix3d u = RandomDisplacement(rng, 0.4);
      const Vector9d g = Gradient(e, m, u);
      Vector9d fd;
      const double h = 1e-6;
      for (int j = 0; j < 9; ++j)
      {
        Eigen::Matrix3d up = u, um = u;
        up.data()[j] += h;
        um.data()[j] -= h;
        fd[j] = (MembraneEnergy(e, m, up) - MembraneEnergy(e, m, um)) / (2 * h);
      }
      worst = std::max(worst, (fd - g).norm() / g.norm());
    }
  }
  std::cout << "membrane gradient: worst relative FD error " << worst << "\n";
  EXPECT_LT(worst, 1e-6);
}

TEST(MembraneEnergy, ExactHessianMatchesFiniteDifferencesOfGradient)
{
  const Triangle t = RestTriangle();
  const MembraneElement e = MakeMembraneElement(t.X[0], t.X[1], t.X[2]);
  std::mt19937 rng(11);
  double worst = 0.0;
  int indefinite = 0;
  for (double nu : { 0.0, 0.3, 0.45 })
  {
    const MembraneMaterial m = Material(nu);
    for (int trial = 0; trial < 20; ++trial)
    {
      // Large displacements: compressed, sheared, stretched and out-of-plane states.
      const Eigen::Matrix3d u = RandomDisplacement(rng, 0.5);
      Vector9d g;
      Matrix9d H;
      ASSERT_TRUE(std::isfinite(MembraneEnergyDerivatives(e, m, u, &g, &H, HessianMode::Exact)));
      indefinite += MinEigenvalue(H) < -1e-10 * H.norm() ? 1 : 0;
      Matrix9d fd;
      const double h = 1e-6;
      for (int j = 0; j < 9; ++j)
      {
        Eigen::Matrix3d up = u, um = u;
        up.data()[j] += h;
        um.data()[j] -= h;
        fd.col(j) = (Gradient(e, m, up) - Gradient(e, m, um)) / (2 * h);
      }
      worst = std::max(worst, (fd - H).norm() / H.norm());
      EXPECT_LT((H - H.transpose()).norm(), 1e-14 * H.norm());
    }
  }
  std::cout << "membrane Hessian: worst relative FD error " << worst << " (" << indefinite
            << " of 60 states indefinite)\n";
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(indefinite, 0); // the test covers states where projection matters
}

TEST(MembraneEnergy, ProjectedHessianIsTheEigenClampedDensityHessian)
{
  const Triangle t = RestTriangle();
  const MembraneElement e = MakeMembraneElement(t.X[0], t.X[1], t.X[2]);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial)
  {
    const MembraneMaterial m = Material(trial % 2 ? 0.3 : 1e-10);
    const Eigen::Matrix3d u = RandomDisplacement(rng, 0.5);
    // Density level: the closed-form clamp equals the generic eigen-clamp of the 6x6.
    Matrix32d dU;
    dU.col(0) = u.col(1) - u.col(0);
    dU.col(1) = u.col(2) - u.col(0);
    const Matrix32d F = (e.RestEdges + dU) * e.RestFrameInverse;
    const Eigen::Matrix2d CminusI = F.transpose() * F - Eigen::Matrix2d::Identity();
    Matrix6d exact, projected;
    NeoHookeanMembraneDensity(F, CminusI, m, nullptr, &exact, HessianMode::Exact);
    NeoHookeanMembraneDensity(F, CminusI, m, nullptr, &projected, HessianMode::Projected);
    const Eigen::MatrixXd reference = ProjectToPositiveSemiDefinite(exact);
    EXPECT_LT((projected - reference).norm(), 1e-10 * exact.norm());
    // Element level: positive semi-definite.
    Matrix9d H;
    MembraneEnergyDerivatives(e, m, u, nullptr, &H, HessianMode::Projected);
    EXPECT_GT(MinEigenvalue(H), -1e-12 * H.norm());
  }
}

TEST(MembraneEnergy, ProjectionKeepsAPositiveDefiniteStiffness)
{
  // Equibiaxial stretch: all six density modes are positive, so nothing may be clamped.
  const Triangle t = RestTriangle();
  const MembraneElement e = MakeMembraneElement(t.X[0], t.X[1], t.X[2]);
  const MembraneMaterial m = Material();
  Eigen::Matrix3d u;
  const Eigen::Vector3d c = (t.X[0] + t.X[1] + t.X[2]) / 3.0;
  for (int a = 0; a < 3; ++a)
  {
    u.col(a) = 0.15 * (t.X[a] - c);
  }
  Matrix9d exact, projected;
  MembraneEnergyDerivatives(e, m, u, nullptr, &exact, HessianMode::Exact);
  MembraneEnergyDerivatives(e, m, u, nullptr, &projected, HessianMode::Projected);
  EXPECT_LT((exact - projected).norm(), 1e-14 * exact.norm());
}

TEST(MembraneEnergy, GenericProjectionClampsNegativeEigenvalues)
{
  Eigen::Matrix3d Q =
    Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Matrix3d A = Q * Eigen::Vector3d(2.0, -1.0, 0.5).asDiagonal() * Q.transpose();
  const Eigen::MatrixXd P = ProjectToPositiveSemiDefinite(A);
  const Eigen::Matrix3d expected = Q * Eigen::Vector3d(2.0, 0.0, 0.5).asDiagonal() * Q.transpose();
  EXPECT_LT((P - expected).norm(), 1e-14);
}

TEST(MembraneEnergy, UniaxialStressWithZeroPoissonRatio)
{
  // Unit right triangle in the xy-plane stretched by s along x: psi = mu/2 (s^2 - 1 - 2 ln s),
  // first Piola stress P_xx = mu (s - 1/s), lateral stress zero when lambda = 0.
  const MembraneElement e = MakeMembraneElement(
    Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  const MembraneMaterial m = Material(0.0);
  for (double s : { 0.8, 1.05, 1.5, 3.0 })
  {
    Eigen::Matrix3d u = Eigen::Matrix3d::Zero();
    u(0, 1) = s - 1.0;
    Vector9d g;
    const double energy = MembraneEnergyDerivatives(e, m, u, &g, nullptr);
    EXPECT_NEAR(energy, m.Thickness * 0.5 * 0.5 * m.Mu * (s * s - 1 - 2 * std::log(s)), 1e-15);
    // Nodal force on vertex 1: t * A * P : dF/du1x = t * 0.5 * P_xx.
    EXPECT_NEAR(g[3], m.Thickness * 0.5 * m.Mu * (s - 1.0 / s), 1e-15);
    EXPECT_NEAR(g[7], 0.0, 1e-15); // lateral force on vertex 2
    const Eigen::Vector2d stretches = MembranePrincipalStretches(e, u);
    EXPECT_NEAR(stretches[0], std::max(s, 1.0), 1e-14);
    EXPECT_NEAR(stretches[1], std::min(s, 1.0), 1e-14);
  }
}

TEST(MembraneEnergy, CollapsedTriangleHasInfiniteEnergy)
{
  const MembraneElement e = MakeMembraneElement(
    Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  const MembraneMaterial m = Material();
  Eigen::Matrix3d u = Eigen::Matrix3d::Zero();
  u(1, 2) = -1.0; // vertex 2 onto the edge 0-1: zero area
  Vector9d g = Vector9d::Constant(42.0);
  EXPECT_TRUE(std::isinf(MembraneEnergyDerivatives(e, m, u, &g, nullptr)));
  EXPECT_EQ(g[0], 42.0); // untouched
  EXPECT_TRUE(std::isinf(MembraneEnergy(e, m, u)));
  u(1, 2) = -1.0 + 1e-9; // area ratio 1e-9 < 1e-8: still counts as collapsed
  EXPECT_TRUE(std::isinf(MembraneEnergy(e, m, u)));
  u(1, 2) = -0.9; // heavily compressed but valid: large finite energy
  EXPECT_TRUE(std::isfinite(MembraneEnergy(e, m, u)));
  // A degenerate rest triangle is flagged by a zero rest area.
  EXPECT_EQ(MakeMembraneElement(
              Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0))
              .RestArea,
    0.0);
}

TEST(MembraneEnergy, SmallStrainEnergyKeepsRelativePrecision)
{
  // At strain 1e-7 the textbook form tr C - 2 - ln det C loses all digits; the
  // displacement-based form must give the quadratic small-strain energy.
  const MembraneElement e = MakeMembraneElement(
    Eigen::Vector3d(10, 0, 0), Eigen::Vector3d(11, 0, 0), Eigen::Vector3d(10, 1, 0));
  const MembraneMaterial m = Material(0.0);
  const double eps = 1e-7;
  Eigen::Matrix3d u = Eigen::Matrix3d::Zero();
  u(0, 1) = eps;
  // s^2 - 1 - 2 ln s = 2 eps^2 - 2/3 eps^3 + O(eps^4) for s = 1 + eps.
  const double expected =
    m.Thickness * 0.5 * 0.5 * m.Mu * (2 * eps * eps - 2.0 / 3.0 * eps * eps * eps);
  EXPECT_NEAR(MembraneEnergy(e, m, u) / expected, 1.0, 1e-8);
}

TEST(MembraneEnergy, GrownElementMeasuresStrainFromItsGrownShape)
{
  // A triangle at rest at X whose rest shape has grown into T: its energy at X is that of a
  // triangle at rest at T moved onto X, and it is unstrained once moved onto a copy of T.
  const Eigen::Vector3d X0(0.0, 0.0, 0.0), X1(1.0, 0.1, 0.2), X2(0.2, 0.9, -0.1);
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d T0 = 1.3 * X0, T1 = 1.3 * X1 + Eigen::Vector3d(0.05, 0, 0), T2 = 1.3 * X2;
  const MembraneMaterial material = MembraneMaterial::FromYoungPoisson(0.05, 0.3, 1.0);
  const MembraneElement grown = MakeGrownMembraneElement(X0, X1, X2, T0, T1, T2);
  const MembraneElement atT = MakeMembraneElement(T0, T1, T2);
  Eigen::Matrix3d u, toX;
  toX << X0 - T0, X1 - T1, X2 - T2;
  EXPECT_NEAR(MembraneEnergy(grown, material, Eigen::Matrix3d::Zero()),
    MembraneEnergy(atT, material, toX), 1e-12);
  EXPECT_NEAR(grown.RestArea, atT.RestArea, 1e-15);
  u << R * T0 - X0, R * T1 - X1, R * T2 - X2; // onto a rotated copy of T
  EXPECT_NEAR(MembraneEnergy(grown, material, u), 0.0, 1e-14);
  const Eigen::Vector2d s = MembranePrincipalStretches(grown, u);
  EXPECT_NEAR(s[0], 1.0, 1e-12);
  EXPECT_NEAR(s[1], 1.0, 1e-12);
  // Ungrown (T = X): exactly the plain element.
  const MembraneElement same = MakeGrownMembraneElement(X0, X1, X2, X0, X1, X2);
  EXPECT_LT(same.RestStrain.norm(), 1e-15);
}
