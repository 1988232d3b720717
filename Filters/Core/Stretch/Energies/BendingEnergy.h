/**
 * @file BendingEnergy.h
 * @brief Discrete-shell hinge bending energy with rest dihedral angles (analytic gradient and
 * stiffness), and the edge adjacency (hinges) of a TriangleMesh, VTK-free.
 *
 * Grinspun, Hirani, Desbrun, Schroder, "Discrete shells", SCA 2003; derivatives as in Tamstorf,
 * Grinspun, "Discrete bending forces and their Jacobians", Graphical Models 2013. A hinge is an
 * interior edge (x0, x1) with the opposite vertices x2 (triangle x0 x1 x2) and x3 (triangle
 * x1 x0 x3). Its energy is
 *
 *     E = B/2 * |e|^2 / (A_1 + A_2) * (theta - theta_rest)^2   (rest edge length and areas),
 *
 * with theta the signed angle between the two triangle normals (0 when flat) and B the bending
 * rigidity in N mm. The weight |e|^2/(A_1+A_2) is Grinspun's 3|e|/h_e divided by 3. With the
 * factor 1/2, cylindrical bending of curvature k of an equilateral mesh gives 1.125 (B/2) k^2
 * per unit area in every direction (each hinge angle is k_n times the height of a triangle),
 * i.e. the continuum plate energy to about 10 % (TestBendingEnergy checks it). As a
 * regularisation of the membrane the solver uses B = mu * thickness * L_b^2 with a bending
 * length L_b (about 0.1 mm): bending then competes with stretching only on length scales near
 * L_b, far below fold and polyp sizes.
 *
 * theta is evaluated as atan2(-|e| det[e, a, b], (e.a)(e.b) - |e|^2 (a.b)) with e = x1 - x0,
 * a = x2 - x0, b = x3 - x0 (both arguments equal |N_1||N_2| times sin/cos of the angle), which
 * makes the derivatives polynomial algebra. The stiffness of a hinge depends only on the nine
 * relative coordinates (e, a, b), so the projection to positive semi-definite is a 9x9 (not
 * 12x12) eigenvalue clamp, skipped when the angle is at its rest value (then the exact
 * stiffness is the rank-one 2 B w grad(theta) grad(theta)^T).
 */
#ifndef FoldRemoval_BendingEnergy_h
#define FoldRemoval_BendingEnergy_h

#include "MembraneEnergy.h" // HessianMode
#include "TriangleMesh.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace foldremoval
{

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Matrix34d = Eigen::Matrix<double, 3, 4>;

/// An interior edge and its two triangles.
struct Hinge
{
  std::array<int, 4> Vertices; ///< edge x0 x1 (as ordered in Triangles[0]), opposite x2, x3
  std::array<int, 2> Triangles;
};

/// Edges of a triangle mesh classified by how many triangles share them.
struct EdgeAdjacency
{
  std::vector<Hinge> Hinges;                        ///< edges with exactly two triangles
  std::vector<std::array<int, 2>> BoundaryEdges;    ///< edges with one triangle
  std::vector<std::array<int, 2>> NonManifoldEdges; ///< edges with three or more triangles
};

/// Builds the edge adjacency (O(n log n)); triangle indices must be in range.
EdgeAdjacency BuildEdgeAdjacency(const TriangleMesh& mesh);

/// Rest data of one hinge.
struct BendingElement
{
  double RestAngle = 0.0; ///< theta at rest, radians
  double Weight = 0.0;    ///< |e|^2 / (A_1 + A_2) at rest (dimensionless); 0 if degenerate
};

/// Signed dihedral angle of the hinge, radians in (-pi, pi]; x holds x0..x3 as columns.
double DihedralAngle(const Matrix34d& x);

/// Rest data from the rest positions of the four hinge vertices.
BendingElement MakeBendingElement(const Matrix34d& X);

/// theta - restAngle wrapped to (-pi, pi].
double WrappedAngleDifference(double theta, double restAngle);

/// Hinge energy (N mm) for the current positions x (columns x0..x3, mm) and rigidity B (N mm);
/// +infinity when a triangle of the hinge has collapsed (angle undefined).
double BendingEnergy(const BendingElement& element, double rigidity, const Matrix34d& x);

/// Energy and, when not null, gradient (x0x x0y x0z x1x ...) and 12x12 stiffness.
/// Returns +infinity (outputs untouched) when a triangle of the hinge has collapsed.
double BendingEnergyDerivatives(const BendingElement& element, double rigidity, const Matrix34d& x,
  Vector12d* gradient, Matrix12d* hessian, HessianMode mode = HessianMode::Projected);

/// The solver's regularisation rigidity B = mu * thickness * L_b^2 (N mm).
inline double BendingRigidityFromLength(double mu, double thickness, double bendingLength)
{
  return mu * thickness * bendingLength * bendingLength;
}

} // namespace foldremoval

#endif
