/**
 * @file MembraneEnergy.h
 * @brief Constant-strain neo-Hookean membrane triangle in 3-D: energy, analytic gradient and
 * stiffness (exact or projected to positive semi-definite), VTK-free.
 *
 * Paper section 2.1 / issue "Quasistatic Stretch". With F the 3x2 deformation gradient of a
 * triangle (deformed edges mapped from the triangle's own 2-D rest frame) and C = F^T F,
 *
 *     psi = mu/2 (tr C - 2 - ln det C) + lambda/2 (ln J)^2,   J = sqrt(det C),
 *     mu = E / (2 (1 + nu)),   lambda = E nu / (1 - nu^2)   (plane-stress Lame parameters),
 *     element energy = thickness * rest area * psi.
 *
 * psi depends on F only through its two singular values (principal stretches) s1, s2, so the
 * 6x6 Hessian d2psi/dF2 has a closed-form eigensystem (two scaling modes, a twist and a flip in
 * the plane of the triangle, two out-of-plane modes with eigenvalues dpsi/ds_i / s_i; Smith,
 * Goes, Kim, "Analytic eigensystems for isotropic distortion energies", ACM TOG 2019, extended
 * to a 3x2 F). The projected stiffness clamps those eigenvalues at zero, which costs a few
 * rank-one updates instead of an iterative eigen-solve per element, and is exactly the
 * unprojected stiffness whenever that one is already positive semi-definite.
 *
 * Accuracy: the state is a displacement u = x - X. The Green strain is formed from rest edges
 * and displacement differences (no cancellation of O(1) terms), and tr C - 2 - ln det C is
 * evaluated as sum(eta - log1p(eta)) over the eigenvalues eta of C - I, so energies of tiny
 * strains keep their relative precision (line searches compare such energies).
 *
 * Units: lengths in mm, mu and lambda in N/mm^2, thickness in mm, energy in N mm.
 */
#ifndef FoldRemoval_MembraneEnergy_h
#define FoldRemoval_MembraneEnergy_h

#include <Eigen/Core>

namespace foldremoval
{

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix32d = Eigen::Matrix<double, 3, 2>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Material of the membrane in consistent units (N, mm).
struct MembraneMaterial
{
  double Mu = 0.0;        ///< shear modulus, N/mm^2
  double Lambda = 0.0;    ///< plane-stress first Lame parameter, N/mm^2
  double Thickness = 1.0; ///< mm

  /// From Young's modulus (N/mm^2) and Poisson's ratio, plane stress.
  static MembraneMaterial FromYoungPoisson(
    double youngModulus, double poissonRatio, double thickness);
};

/// What a triangle needs from its rest shape.
struct MembraneElement
{
  Matrix32d RestEdges = Matrix32d::Zero(); ///< (X1 - X0, X2 - X0) in 3-D, mm
  Eigen::Matrix2d RestFrameInverse =
    Eigen::Matrix2d::Zero(); ///< inverse of the rest edges in the triangle's 2-D frame
  double RestArea = 0.0;     ///< mm^2
  /// C - I of the rest position measured against the element's own rest shape: zero unless
  /// the rest shape was grown (MakeGrownMembraneElement).
  Eigen::Matrix2d RestStrain = Eigen::Matrix2d::Zero();
};

/// Rest data of the triangle (X0, X1, X2). RestArea is 0 for a degenerate triangle (then the
/// element must not be used).
MembraneElement MakeMembraneElement(
  const Eigen::Vector3d& X0, const Eigen::Vector3d& X1, const Eigen::Vector3d& X2);

/// A triangle at rest at (X0, X1, X2) whose rest shape has grown into that of (T0, T1, T2):
/// the displacement stays measured from X, the strain from T's shape (C = I when the triangle
/// is moved onto a congruent copy of T). RestArea is T's area, 0 when T is degenerate.
MembraneElement MakeGrownMembraneElement(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1,
  const Eigen::Vector3d& X2, const Eigen::Vector3d& T0, const Eigen::Vector3d& T1,
  const Eigen::Vector3d& T2);

/// Below this det C (squared area ratio) a triangle counts as collapsed: energy +infinity.
constexpr double MembraneCollapsedDetC = 1e-16;

/// How a stiffness matrix is returned.
enum class HessianMode
{
  Exact,    ///< the true second derivative (indefinite under compression)
  Projected ///< eigenvalues clamped at zero (positive semi-definite)
};

/// Principal stretches (s1 >= s2) of the element for displacements u0, u1, u2 (columns of u).
Eigen::Vector2d MembranePrincipalStretches(
  const MembraneElement& element, const Eigen::Matrix3d& u);

/// Element energy (N mm) for vertex displacements u = [u0 u1 u2] (columns, mm);
/// +infinity when the triangle has collapsed (det C <= MembraneCollapsedDetC).
double MembraneEnergy(
  const MembraneElement& element, const MembraneMaterial& material, const Eigen::Matrix3d& u);

/// Energy and, when the pointers are not null, the gradient (dofs ordered u0x u0y u0z u1x ...)
/// and the 9x9 stiffness. Returns +infinity (and leaves gradient and Hessian untouched) when the
/// triangle has collapsed.
double MembraneEnergyDerivatives(const MembraneElement& element, const MembraneMaterial& material,
  const Eigen::Matrix3d& u, Vector9d* gradient, Matrix9d* hessian,
  HessianMode mode = HessianMode::Projected);

/// Energy density psi(F) (N/mm^2), first Piola-Kirchhoff stress dpsi/dF and the 6x6 Hessian
/// d2psi/dF2 (vec(F) column-major: F00 F10 F20 F01 F11 F21), for a 3x2 F given together with
/// its Green-type strain C - I (pass F^T F - I when no more accurate value is at hand).
double NeoHookeanMembraneDensity(const Matrix32d& F, const Eigen::Matrix2d& CminusI,
  const MembraneMaterial& material, Matrix32d* stress, Matrix6d* hessian,
  HessianMode mode = HessianMode::Projected);

/// Generic helper: the symmetric matrix with the eigenvalues of A below zero set to zero
/// (eigenvectors kept). A is assumed symmetric; only its lower triangle is read.
Eigen::MatrixXd ProjectToPositiveSemiDefinite(const Eigen::MatrixXd& A);

} // namespace foldremoval

#endif
