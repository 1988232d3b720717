#include "MembraneEnergy.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace foldremoval
{

namespace
{
constexpr double Infinity = std::numeric_limits<double>::infinity();

/// eta - log1p(eta) without losing digits when eta is small (it is O(eta^2)).
double EtaMinusLog1p(double eta)
{
  if (std::abs(eta) < 1e-2)
  {
    // Alternating series eta^2/2 - eta^3/3 + ...; 10 terms reach round-off for |eta| < 1e-2.
    double term = eta * eta;
    double sum = 0.0;
    double sign = 1.0;
    for (int k = 2; k < 12; ++k)
    {
      sum += sign * term / k;
      term *= eta;
      sign = -sign;
    }
    return sum;
  }
  return eta - std::log1p(eta);
}

/// Eigen-decomposition of a symmetric 2x2 matrix: values (descending) and a rotation whose
/// columns are the eigenvectors.
void SymmetricEigen2(const Eigen::Matrix2d& A, Eigen::Vector2d& values, Eigen::Matrix2d& vectors)
{
  const double p = A(0, 0), r = A(1, 1), q = 0.5 * (A(0, 1) + A(1, 0));
  const double mean = 0.5 * (p + r);
  const double radius = std::hypot(0.5 * (p - r), q);
  const double det = p * r - q * q;
  // Form the eigenvalue of larger magnitude directly and the other from the determinant,
  // which avoids the cancellation in mean - radius.
  if (mean >= 0.0)
  {
    values[0] = mean + radius;
    values[1] = values[0] != 0.0 ? det / values[0] : 0.0;
  }
  else
  {
    values[1] = mean - radius;
    values[0] = det / values[1];
  }
  const double angle = 0.5 * std::atan2(2.0 * q, p - r);
  const double c = std::cos(angle), s = std::sin(angle);
  vectors << c, -s, s, c;
}

/// The six eigenmodes of d2psi/dF2: Q (3x2, unit Frobenius norm) and eigenvalue.
struct DensityModes
{
  Matrix32d Mode[6];
  double Value[6];
};

struct DensityState
{
  double Energy = Infinity;
  Eigen::Vector2d Eta; ///< eigenvalues of C - I
  Eigen::Matrix2d V;   ///< right singular vectors
  double LogJ = 0.0;
};

DensityState EvaluateInvariants(const Eigen::Matrix2d& CminusI, const MembraneMaterial& material)
{
  DensityState state;
  SymmetricEigen2(CminusI, state.Eta, state.V);
  const double detC = (1.0 + state.Eta[0]) * (1.0 + state.Eta[1]);
  if (!(detC > MembraneCollapsedDetC) || !(1.0 + state.Eta[1] > 0.0))
  {
    state.Energy = Infinity;
    return state;
  }
  state.LogJ = 0.5 * (std::log1p(state.Eta[0]) + std::log1p(state.Eta[1]));
  state.Energy = 0.5 * material.Mu * (EtaMinusLog1p(state.Eta[0]) + EtaMinusLog1p(state.Eta[1])) +
    0.5 * material.Lambda * state.LogJ * state.LogJ;
  return state;
}

Matrix32d FirstPiolaStress(
  const Matrix32d& F, const DensityState& state, const MembraneMaterial& material)
{
  // P = sum_i dpsi/ds_i u_i v_i^T = F V diag((mu eta_i + lambda ln J) / (1 + eta_i)) V^T.
  Eigen::Vector2d tau;
  for (int i = 0; i < 2; ++i)
  {
    tau[i] = (material.Mu * state.Eta[i] + material.Lambda * state.LogJ) / (1.0 + state.Eta[i]);
  }
  return F * (state.V * tau.asDiagonal() * state.V.transpose());
}

DensityModes HessianModes(
  const Matrix32d& F, const DensityState& state, const MembraneMaterial& material)
{
  const double mu = material.Mu, lambda = material.Lambda, logJ = state.LogJ;
  const double s1 = std::sqrt(1.0 + state.Eta[0]), s2 = std::sqrt(1.0 + state.Eta[1]);
  const double J = s1 * s2;
  const Eigen::Vector2d v1 = state.V.col(0), v2 = state.V.col(1);
  const Eigen::Vector3d u1 = F * v1 / s1;
  const Eigen::Vector3d normal = F.col(0).cross(F.col(1)).normalized();
  const Eigen::Vector3d u2 = normal.cross(u1); // = F v2 / s2, orthogonal to u1 by construction

  DensityModes modes;
  // Scaling modes: the 2x2 Hessian of psi(s1, s2).
  Eigen::Matrix2d scaling;
  scaling(0, 0) = mu * (1.0 + 1.0 / (s1 * s1)) + lambda * (1.0 - logJ) / (s1 * s1);
  scaling(1, 1) = mu * (1.0 + 1.0 / (s2 * s2)) + lambda * (1.0 - logJ) / (s2 * s2);
  scaling(0, 1) = scaling(1, 0) = lambda / J;
  Eigen::Vector2d scalingValues;
  Eigen::Matrix2d scalingVectors;
  SymmetricEigen2(scaling, scalingValues, scalingVectors);
  for (int k = 0; k < 2; ++k)
  {
    modes.Mode[k] =
      scalingVectors(0, k) * u1 * v1.transpose() + scalingVectors(1, k) * u2 * v2.transpose();
    modes.Value[k] = scalingValues[k];
  }
  // In-plane rotation ("twist") and reflection ("flip") modes; closed forms of
  // (psi_1 + psi_2)/(s1 + s2) and (psi_1 - psi_2)/(s1 - s2) that stay exact at s1 = s2.
  const double jMinusOne = std::expm1(logJ);
  modes.Mode[2] = (u1 * v2.transpose() - u2 * v1.transpose()) * M_SQRT1_2;
  modes.Value[2] = (mu * jMinusOne + lambda * logJ) / J;
  modes.Mode[3] = (u1 * v2.transpose() + u2 * v1.transpose()) * M_SQRT1_2;
  modes.Value[3] = (mu * (J + 1.0) - lambda * logJ) / J;
  // Out-of-plane modes: eigenvalue dpsi/ds_i / s_i, zero at rest (a flat membrane has no
  // out-of-plane stiffness) and negative under compression.
  modes.Mode[4] = normal * v1.transpose();
  modes.Value[4] = (mu * state.Eta[0] + lambda * logJ) / (1.0 + state.Eta[0]);
  modes.Mode[5] = normal * v2.transpose();
  modes.Value[5] = (mu * state.Eta[1] + lambda * logJ) / (1.0 + state.Eta[1]);
  return modes;
}

/// Deformation gradient and C - I of the element from displacements (accurate at small strain).
void ElementKinematics(
  const MembraneElement& element, const Eigen::Matrix3d& u, Matrix32d& F, Eigen::Matrix2d& CminusI)
{
  Matrix32d dU;
  dU.col(0) = u.col(1) - u.col(0);
  dU.col(1) = u.col(2) - u.col(0);
  const Eigen::Matrix2d M = element.RestEdges.transpose() * dU;
  const Eigen::Matrix2d S = M + M.transpose() + dU.transpose() * dU;
  const Eigen::Matrix2d& B = element.RestFrameInverse;
  CminusI = element.RestStrain + B.transpose() * S * B;
  F = (element.RestEdges + dU) * B;
}

/// Rows c_a (a = vertex) of dF/dx: F = sum_a x_a c_a^T.
Matrix32d ShapeGradients(const MembraneElement& element)
{
  Eigen::Matrix<double, 3, 2> G;
  G.row(1) = element.RestFrameInverse.row(0);
  G.row(2) = element.RestFrameInverse.row(1);
  G.row(0) = -(G.row(1) + G.row(2));
  return G;
}
} // namespace

MembraneMaterial MembraneMaterial::FromYoungPoisson(
  double youngModulus, double poissonRatio, double thickness)
{
  MembraneMaterial material;
  material.Mu = youngModulus / (2.0 * (1.0 + poissonRatio));
  material.Lambda = youngModulus * poissonRatio / (1.0 - poissonRatio * poissonRatio);
  material.Thickness = thickness;
  return material;
}

MembraneElement MakeMembraneElement(
  const Eigen::Vector3d& X0, const Eigen::Vector3d& X1, const Eigen::Vector3d& X2)
{
  MembraneElement element;
  const Eigen::Vector3d d1 = X1 - X0, d2 = X2 - X0;
  const Eigen::Vector3d n = d1.cross(d2);
  const double area = 0.5 * n.norm();
  element.RestEdges.col(0) = d1;
  element.RestEdges.col(1) = d2;
  if (!(area > 0.0) || !std::isfinite(area))
  {
    return element;
  }
  const Eigen::Vector3d e1 = d1.normalized();
  const Eigen::Vector3d e2 = n.normalized().cross(e1);
  Eigen::Matrix2d restFrame;
  restFrame << d1.dot(e1), d2.dot(e1), 0.0, d2.dot(e2);
  element.RestFrameInverse = restFrame.inverse();
  element.RestArea = area;
  return element;
}

MembraneElement MakeGrownMembraneElement(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1,
  const Eigen::Vector3d& X2, const Eigen::Vector3d& T0, const Eigen::Vector3d& T1,
  const Eigen::Vector3d& T2)
{
  MembraneElement element = MakeMembraneElement(T0, T1, T2);
  element.RestEdges.col(0) = X1 - X0;
  element.RestEdges.col(1) = X2 - X0;
  if (element.RestArea > 0.0)
  {
    const Eigen::Matrix2d& B = element.RestFrameInverse;
    element.RestStrain = B.transpose() * (element.RestEdges.transpose() * element.RestEdges) * B -
      Eigen::Matrix2d::Identity();
  }
  return element;
}

Eigen::Vector2d MembranePrincipalStretches(const MembraneElement& element, const Eigen::Matrix3d& u)
{
  Matrix32d F;
  Eigen::Matrix2d CminusI;
  ElementKinematics(element, u, F, CminusI);
  Eigen::Vector2d eta;
  Eigen::Matrix2d V;
  SymmetricEigen2(CminusI, eta, V);
  return Eigen::Vector2d(
    std::sqrt(std::max(0.0, 1.0 + eta[0])), std::sqrt(std::max(0.0, 1.0 + eta[1])));
}

double MembraneEnergy(
  const MembraneElement& element, const MembraneMaterial& material, const Eigen::Matrix3d& u)
{
  Matrix32d F;
  Eigen::Matrix2d CminusI;
  ElementKinematics(element, u, F, CminusI);
  const DensityState state = EvaluateInvariants(CminusI, material);
  return material.Thickness * element.RestArea * state.Energy;
}

double NeoHookeanMembraneDensity(const Matrix32d& F, const Eigen::Matrix2d& CminusI,
  const MembraneMaterial& material, Matrix32d* stress, Matrix6d* hessian, HessianMode mode)
{
  const DensityState state = EvaluateInvariants(CminusI, material);
  if (!std::isfinite(state.Energy))
  {
    return state.Energy;
  }
  if (stress)
  {
    *stress = FirstPiolaStress(F, state, material);
  }
  if (hessian)
  {
    const DensityModes modes = HessianModes(F, state, material);
    hessian->setZero();
    for (int k = 0; k < 6; ++k)
    {
      const double value =
        mode == HessianMode::Projected ? std::max(0.0, modes.Value[k]) : modes.Value[k];
      if (value != 0.0)
      {
        const Eigen::Map<const Eigen::Matrix<double, 6, 1>> q(modes.Mode[k].data());
        hessian->noalias() += value * q * q.transpose();
      }
    }
  }
  return state.Energy;
}

double MembraneEnergyDerivatives(const MembraneElement& element, const MembraneMaterial& material,
  const Eigen::Matrix3d& u, Vector9d* gradient, Matrix9d* hessian, HessianMode mode)
{
  Matrix32d F;
  Eigen::Matrix2d CminusI;
  ElementKinematics(element, u, F, CminusI);
  const DensityState state = EvaluateInvariants(CminusI, material);
  if (!std::isfinite(state.Energy))
  {
    return Infinity;
  }
  const double scale = material.Thickness * element.RestArea;
  const Matrix32d G = ShapeGradients(element);
  if (gradient)
  {
    const Eigen::Matrix3d perVertex = scale * FirstPiolaStress(F, state, material) * G.transpose();
    *gradient = Eigen::Map<const Vector9d>(perVertex.data());
  }
  if (hessian)
  {
    // K = scale * sum_k value_k w_k w_k^T with w_k = D^T vec(Q_k), i.e. vertex a gets Q_k c_a.
    const DensityModes modes = HessianModes(F, state, material);
    hessian->setZero();
    for (int k = 0; k < 6; ++k)
    {
      const double value =
        mode == HessianMode::Projected ? std::max(0.0, modes.Value[k]) : modes.Value[k];
      if (value != 0.0)
      {
        const Eigen::Matrix3d w = modes.Mode[k] * G.transpose();
        const Eigen::Map<const Vector9d> wv(w.data());
        hessian->noalias() += (scale * value) * wv * wv.transpose();
      }
    }
  }
  return scale * state.Energy;
}

Eigen::MatrixXd ProjectToPositiveSemiDefinite(const Eigen::MatrixXd& A)
{
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(A);
  const Eigen::VectorXd clamped = solver.eigenvalues().cwiseMax(0.0);
  return solver.eigenvectors() * clamped.asDiagonal() * solver.eigenvectors().transpose();
}

} // namespace foldremoval
