/**
 * @file StretchProblem.h
 * @brief Internal to the stretch: the discrete problem one mesh level solves (elements, end
 * bands, constraints, loads, matrix pattern) in the solver frame, its set-up from a mesh and
 * the options, and the helpers that read or set its degrees of freedom, VTK-free.
 *
 * The solver frame has the stretch axis along +x. A state is a displacement vector u of three
 * entries (x y z) per point; the free dofs are numbered apart (FreeIndex), several dofs sharing
 * one free index where a clamp holds an end band (EndForces). See
 * Documentation/Design/Stretch.md, sections "Boundary conditions" and "Assembly".
 *
 * @sa QuasistaticSolver.h (the public interface), StretchAssembly.h, StretchNewton.h
 */
#ifndef FoldRemoval_StretchProblem_h
#define FoldRemoval_StretchProblem_h

#include "QuasistaticSolver.h"

#include "BendingEnergy.h"
#include "BlockSymmetricMatrix.h"
#include "MembraneEnergy.h"

#include <Eigen/SparseCore>

#include <array>
#include <chrono>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace foldremoval
{
namespace stretch
{
constexpr double Infinity = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;
using SparseMatrixType = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

inline double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Pa -> N/mm^2 (consistent with N, mm, s).
constexpr double PascalToNewtonPerSquareMillimetre = 1e-6;

/// Everything the Newton iterations need, in the solver frame (axis = +x).
struct Problem
{
  int NumberOfPoints = 0;
  PointMatrix Rest;
  TriangleMatrix Triangles;
  Eigen::Matrix3d Rotation; ///< solver frame = Rotation * input frame
  MembraneMaterial Material;
  double Rigidity = 0.0;
  StretchLoadMode Mode = StretchLoadMode::EndForces;

  std::vector<MembraneElement> Membranes;
  std::vector<Hinge> Hinges;
  std::vector<BendingElement> Bendings;
  Eigen::VectorXd LumpedArea;
  double MeanEdgeLength = 0.0;
  std::vector<int> MinusBand, PlusBand;
  double RestSeparation = 0.0; ///< rest distance of the band centroids along the axis
  double AxialExtent = 0.0;
  double CrossSectionWidth = 0.0;  ///< rest area / axial extent, mm
  double TotalArea = 0.0;          ///< rest area, mm^2
  double TotalEndForceValue = 0.0; ///< N per end at load fraction 1 (EndForces)
  double BandShift = 0.0; ///< mm each band moves outwards at load fraction 1 (PrescribedStretch)
  std::vector<int>
    PinOf; ///< per vertex: the vertex whose axial coordinate is pinned in its piece, or -1

  ///@{ Growth (options.GrowthDisplacement): the grown elements' rest shapes at GrowthApplied
  PointMatrix GrowthAtFull; ///< solver frame; empty: no growth
  double GrowthShare = 0.0; ///< load parameter at which the growth is complete (0: no growth)
  std::vector<int> GrownTriangles, GrownHinges;
  double GrowthApplied = 0.0;
  double GrowthForceScale = 0.0; ///< N: the grown rest state's force residual at full growth
  ///@}

  ///@{ Selective stiffness (options.PointStiffnessFactor): per element, the factor of its
  /// energy; both empty when every factor is 1
  std::vector<double> TriangleStiffness, HingeStiffness;
  ///@}

  LowerSymmetricProduct Product; ///< y = Matrix x (conjugate gradients)
  std::vector<int> FreeIndex;    ///< per dof: index among the free dofs, or -1
  int NumberOfFree = 0;
  Eigen::VectorXd PrescribedAtFullLoad; ///< constrained dofs' displacement at load fraction 1
  Eigen::VectorXd ForceAtFullLoad;      ///< external force at load fraction 1
  std::vector<char> IsReactionDof;      ///< constrained band dofs along the axis
  Eigen::VectorXd Mass;                 ///< per vertex (inertial mode)
  Eigen::VectorXd DampingDiagonal;      ///< per free dof, multiplied by eps
  double LoadScaleFloor = 0.0;

  SparseMatrixType Matrix;                        ///< lower triangle of the free dofs
  std::vector<std::array<int, 9>> BlockSlots;     ///< per vertex pair: encoded value slots
  std::vector<std::array<int, 6>> TriangleBlocks; ///< per triangle: its vertex pairs' blocks
  std::vector<std::array<int, 10>> HingeBlocks;   ///< per hinge: its vertex pairs' blocks
  std::vector<int> DiagonalSlot;                  ///< per free dof: its diagonal entry
};

/// The stiffness factor of triangle t (1 without selective stiffness).
inline double TriangleStiffnessOf(const Problem& P, Eigen::Index t)
{
  return P.TriangleStiffness.empty() ? 1.0 : P.TriangleStiffness[static_cast<std::size_t>(t)];
}

/// The stiffness factor of hinge h (1 without selective stiffness).
inline double HingeStiffnessOf(const Problem& P, std::size_t h)
{
  return P.HingeStiffness.empty() ? 1.0 : P.HingeStiffness[h];
}

/// The user-facing reason the options cannot be used, or an empty string.
std::string ValidateOptions(const QuasistaticStretchOptions& o);

/// Builds the problem (bandShift: the finest level's band shift, NaN on the finest level);
/// returns an empty string or the user-facing reason it cannot be built.
std::string BuildProblem(
  const TriangleMesh& mesh, const QuasistaticStretchOptions& o, double bandShift, Problem& P);

/// The end load's fraction at load parameter t: 0 while the rest shapes grow, then linear to 1.
double PullFraction(const Problem& P, double t);

/// The growth's fraction at load parameter t.
double GrowthFraction(const Problem& P, double t);

/// Sets the grown elements' rest shapes for load parameter t; returns PullFraction(P, t), the
/// load fraction of the end loads (SetConstrained, Assemble, EndForce, LoadScale).
double ApplyLoad(Problem& P, double t);

/// The free dofs' part of a full dof vector (a clamp's dofs add up).
Eigen::VectorXd FreePart(const Problem& P, const Eigen::VectorXd& full);

/// Puts u on the constraints: Dirichlet dofs at their values, each clamp's dofs at their mean.
void SetConstrained(const Problem& P, Eigen::VectorXd& u, double loadFraction);

/// Axial force carried through the + end: applied (EndForces) or reaction (Prescribed).
double EndForce(const Problem& P, const Eigen::VectorXd& gradient, double loadFraction);

/// The force scale the residual is measured against (see the design note, "Convergence").
double LoadScale(const Problem& P, const Eigen::VectorXd& gradient, double loadFraction);

/// Positions in the input frame (rows) of the state u.
PointMatrix InputFramePositions(const Problem& P, const Eigen::VectorXd& u);

/// Displacement rows in the input frame as the solver's dof vector.
Eigen::VectorXd SolverFrameDisplacement(const Problem& P, const PointMatrix& inputFrame);

/// The value at which the weights of valueWeight (value, weight), taken by increasing value,
/// first add up to target; the largest value when they never do (0 when there is none).
double WeightedPercentile(std::vector<std::pair<double, double>>& valueWeight, double target);

/// Triangles of quality 4 sqrt(3) area / (sum of squared edges) below this are needles, on
/// which Newton's iterations stall or diverge.
constexpr double NeedleQuality = 0.01;

struct NeedleCount
{
  int Count = 0;
  double SmallestArea = Infinity; ///< mm^2, of all triangles
};

/// The needle triangles of the rest mesh (for the message of a step that does not converge).
NeedleCount CountNeedleTriangles(const Problem& P);

} // namespace stretch
} // namespace foldremoval

#endif
