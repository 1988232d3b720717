/**
 * @file StretchAssembly.h
 * @brief Internal to the stretch: the total potential of a state, and its gradient and
 * stiffness assembled straight into the problem's matrix, VTK-free.
 *
 * Pi(u) = sum_triangles W_membrane + sum_hinges W_bending - f_ext . u [+ inertia]. The
 * stiffness values are written through the block slots of StretchProblem.h (no triplets). On
 * large meshes a second thread sums the first hinges' bending terms into arrays of its own;
 * the split depends only on the mesh and the mode, so the result does not depend on the
 * threads. See Documentation/Design/Stretch.md, "Energy" and "Assembly".
 *
 * @sa StretchProblem.h, MembraneEnergy.h, BendingEnergy.h
 */
#ifndef FoldRemoval_StretchAssembly_h
#define FoldRemoval_StretchAssembly_h

#include "StretchProblem.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace foldremoval
{
namespace stretch
{

/// The inertial term of one time step (implicit Euler).
struct Inertia
{
  double TimeStep = 0.0;
  Eigen::VectorXd Target; ///< u^n + dt v^n
};

struct EnergyValue
{
  double Total = Infinity;
  double Magnitude = 0.0; ///< sum of the absolute values of the terms (round-off scale)
};

/// The share of an assembly that a second thread sums apart: the bending terms of the first
/// hinges (the membranes and the other hinges are summed on the calling thread). Reused from
/// one assembly to the next.
struct BendingAssembly
{
  Eigen::VectorXd Gradient;
  std::vector<double> Values;
  /// When set: an array of as many values as the assembled ones, which the second thread sums
  /// into instead of Values (its contents are lost). The Newton iterations lend the stiffness
  /// matrix's own values, which they overwrite before any solve: on 1M points Values would be
  /// another 385 MB at the peak.
  double* ValuesScratch = nullptr;
  double Energy = 0.0;
};

/// The displacements of triangle t's vertices (columns).
inline Eigen::Matrix3d TriangleDisplacements(
  const Problem& P, const Eigen::VectorXd& u, Eigen::Index t)
{
  Eigen::Matrix3d ue;
  for (int a = 0; a < 3; ++a)
  {
    ue.col(a) = u.segment<3>(3 * P.Triangles(t, a));
  }
  return ue;
}

/// The positions of a hinge's four vertices (columns).
inline Matrix34d HingePositions(const Problem& P, const Eigen::VectorXd& u, const Hinge& h)
{
  Matrix34d x;
  for (int k = 0; k < 4; ++k)
  {
    x.col(k) = P.Rest.row(h.Vertices[k]).transpose() + u.segment<3>(3 * h.Vertices[k]);
  }
  return x;
}

/// The (unnormalised) normal of triangle t at u.
inline Eigen::Vector3d TriangleNormal(const Problem& P, const Eigen::VectorXd& u, Eigen::Index t)
{
  const Eigen::Matrix3d ue = TriangleDisplacements(P, u, t);
  const Eigen::Vector3d d1 = P.Membranes[t].RestEdges.col(0) + ue.col(1) - ue.col(0);
  const Eigen::Vector3d d2 = P.Membranes[t].RestEdges.col(1) + ue.col(2) - ue.col(0);
  return d1.cross(d2);
}

/// Total potential at u; +infinity for a collapsed triangle or (with reference normals) a
/// triangle whose normal turned by more than 90 degrees.
EnergyValue EvaluatePotential(const Problem& P, const Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, const std::vector<Eigen::Vector3d>* referenceNormals);

/// Gradient (all dofs) and the undamped stiffness values of the free dofs at u; values ==
/// nullptr: the gradient only. Returns the potential (Total +infinity when a term is not
/// finite). bending is the second thread's work space.
EnergyValue Assemble(const Problem& P, const Eigen::VectorXd& u, double loadFraction,
  const Inertia* inertia, HessianMode mode, Eigen::VectorXd& gradient, std::vector<double>* values,
  BendingAssembly& bending);

} // namespace stretch
} // namespace foldremoval

#endif
