/**
 * @file QuasistaticSolver.h
 * @brief The quasistatic stretch of paper sections 2.2-2.3: a neo-Hookean membrane surface
 * pulled at both ends along an axis, force equilibrium f(x) = 0 solved by Newton-Raphson at
 * every load step, VTK-free.
 *
 * Each load step minimises the total potential (membrane triangles, discrete-shell hinges with
 * their rest angles as a regularisation, the work of the end loads): Newton-Raphson with exact
 * element stiffnesses (projected to positive semi-definite only when the matrix is not
 * positive definite), adaptive Levenberg-Marquardt damping and an Armijo line search. The load
 * grows in uniform steps, refined where a step does not converge, until the automatic stop
 * (the median principal stretch reaching StopStretch) or the full load. On large meshes the
 * load path is traced on coarser simulation meshes and only the final state is solved on the
 * input mesh, by conjugate gradients with a multilevel preconditioner.
 *
 * Units: lengths mm, E in Pa (N/m^2, paper: 50,000), forces N, energies N mm (mJ), energy
 * density J/m^3 (Pa), density kg/m^3, time s.
 *
 * @sa Documentation/Design/Stretch.md (the method, its design choices and their reasons),
 * MembraneEnergy.h, BendingEnergy.h, MeshCoarsening.h, vtkQuasistaticStretch
 */
#ifndef FoldRemoval_QuasistaticSolver_h
#define FoldRemoval_QuasistaticSolver_h

#include "BlockSymmetricMatrix.h"
#include "TriangleMesh.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <functional>
#include <string>
#include <vector>

namespace foldremoval
{

enum class StretchLoadMode
{
  EndForces = 0, ///< equal and opposite axial forces on the end bands, each a clamp (the paper)
  PrescribedStretch = 1 ///< end bands translated apart (Dirichlet)
};

struct QuasistaticStretchOptions
{
  ///@{ Material (defaults from the paper where it gives them)
  double YoungModulus = 50000.0; ///< Pa
  double PoissonRatio = 1e-10;   ///< [0, 0.5)
  double Thickness = 1.0;        ///< mm
  double BendingLength = 0.1;    ///< mm; bending rigidity B = mu t L_b^2 (0 = pure membrane)
  ///@}

  ///@{ Load
  Eigen::Vector3d Axis = Eigen::Vector3d::UnitX(); ///< stretch axis (normalised internally)
  double EndBandWidth = 2.0; ///< mm: points this close to either axial end form its band
  StretchLoadMode LoadMode = StretchLoadMode::EndForces;
  double EndForce = 0.0; ///< N per end (EndForces); 0 = automatic (see Stretch.md)
  double StretchRatio =
    1.5; ///< final / rest separation of the band centroids (PrescribedStretch), in (1, 10]
  int NumberOfLoadSteps = 20; ///< uniform increments (time steps in the inertial mode)
  ///@}

  ///@{ Growth of the folds' rest shape (the fold-selective mechanism; see FoldGrowth.h)
  /// Optional per-point displacement (rows, input frame) into the grown rest shape: a triangle
  /// or hinge touching a displaced point takes, at growth fraction g, the rest shape of its
  /// points moved by g times their displacement. The first GrowthShare of the load path grows
  /// (g from 0 to 1, no end load), the rest pulls the ends as without growth. Empty: no growth.
  PointMatrix GrowthDisplacement;
  double GrowthShare = 0.3; ///< share of the load path that grows, in (0, 1)
  ///@}

  ///@{ Selective stiffness
  /// Optional per-point stiffness factor (>= 1, finite), e.g. larger on polyps so that they keep
  /// their shape: a triangle or hinge takes the smallest factor of its points, and its Young's
  /// modulus (membrane) and bending rigidity are multiplied by it. Coarser simulation levels
  /// take the factors of the fine points they keep. Empty: 1 everywhere.
  std::vector<double> PointStiffnessFactor;
  ///@}

  ///@{ Automatic stop
  bool AutomaticStop = true;
  double StopPercentile = 50.0; ///< area-weighted percentile of the largest principal stretch
  double StopStretch = 1.005;   ///< stop when that percentile reaches this stretch
  ///@}

  ///@{ Newton-Raphson
  double Tolerance = 1e-8; ///< relative force residual
  int MaximumNewtonIterations = 50;
  double DampingFloor = 1e-12; ///< smallest relative Levenberg-Marquardt damping (>= 0)
  int MaximumStepRefinements = 6;
  /// Degrees (0, or above 90 and below 180): the stretch is solved on a copy of the mesh in
  /// which the long edge of every triangle with a larger angle is flipped where FlipCapEdges'
  /// rule allows it (no point moves); positions are the input's points and the field outputs
  /// are measured on the input's triangles. A sheet flattened from CT has sliver caps (three
  /// nearly collinear points) whose hinges snap under small steps and cut the line search's
  /// steps. 0: solve on the input's triangles.
  double SolverMaximumTriangleAngle = 160.0;
  bool ReuseFactorization =
    true; ///< precondition CG with an earlier factorization before refactorizing
  ///@}

  ///@{ Multilevel solve (see Documentation/Design/Stretch.md)
  bool Multilevel =
    true; ///< trace the load path on coarser meshes, solve the final state on this one
  int MultilevelMinimumPoints =
    8000; ///< meshes with fewer points are solved directly (each coarser level: ~1/6 of the points)
  /// Levels with at least this many points (and a coarser level) solve their linear systems by
  /// multilevel-preconditioned conjugate gradients instead of a sparse Cholesky factorization,
  /// whose memory grows faster than the mesh.
  int IterativeSolverMinimumPoints = 0;
  /// A level's multilevel-preconditioned solve on the exact stiffness that needed more
  /// conjugate-gradient iterations than this hands the level's later solves to Cholesky
  /// factorizations (0: never). On a sheet flattened from CT, whose coarse levels are relaxed
  /// ones, the V-cycle can reduce the residual by as little as 0.9 per iteration, where a
  /// factorization reused over a few Newton iterations needs about ten.
  int FactorizeAfterIterations = 50;
  /// Levels with more points than this never switch to factorizations: a Cholesky factor grows
  /// faster than the mesh (1M points: over 6 GB).
  int FactorizationMaximumPoints = 400000;
  /// Newton iterations allowed for a nested level's start from the coarser level's state (at
  /// most MaximumNewtonIterations; 0: that). A start that does not converge in them is retried
  /// one load step earlier (see Documentation/Design/Stretch.md, "Multilevel solve"). The CT
  /// sheets' starts that converge take 14-27; those that do not wander for all 50.
  int CarriedStartMaximumIterations = 30;
  ///@}

  ///@{ Inertial (dynamic) mode, for the paper's Fig. 3 comparison only
  bool Inertial = false;
  double Density = 1000.0; ///< kg/m^3
  double Duration = 0.01;  ///< s, time over which the load ramps up
  ///@}

  /// Optional start state (points x rows, input frame): an extra predictor of the first load step.
  PointMatrix InitialDisplacement;

  bool StoreStepPoints = true;   ///< keep the positions of every step (time steps)
  bool ExportLastMatrix = false; ///< keep the last assembled matrix (benchmarks)
};

enum class StretchStatus
{
  Ok,              ///< all requested steps converged (or the automatic stop was reached)
  UnconvergedStep, ///< a step did not converge even at the finest increment: last good state
  Aborted,         ///< the progress callback asked to stop: last good state
  Error            ///< bad input or a load the mesh cannot carry; Message says what to change
};

/// One load step (attempts that failed and were refined are logged too, Accepted = false).
struct StretchStepLog
{
  int Step = 0;  ///< index of the accepted step this attempt tried to reach (1-based)
  int Level = 0; ///< mesh level: 0 the input mesh, 1 its first coarser simulation mesh, ...
  double LoadFraction = 0.0;      ///< of the load path (growth, then end load)
  double GrowthFraction = 0.0;    ///< of the growth (0 without growth)
  double EndForce = 0.0;          ///< N: applied (EndForces) or reaction (PrescribedStretch)
  double SeparationRatio = 1.0;   ///< end-band separation over its rest value
  double StretchPercentile = 1.0; ///< the stop rule's statistic
  int Iterations = 0;
  double Residual = 0.0; ///< final relative force residual
  double Energy = 0.0;   ///< total potential, N mm
  bool Converged = false;
  /// Converged to the round-off of the forces: residual above Tolerance but within 100 times it,
  /// after a Newton step whose energy change was far below the energy's round-off.
  bool RoundOffLimited = false;
  bool Accepted = false;
  int Factorizations = 0; ///< numeric factorizations (including failed ones)
  int FactorizationFailures =
    0; ///< failed factorizations or multilevel solves (matrix not positive definite)
  int ReusedFactorizations =
    0; ///< iterations solved by CG preconditioned with an earlier factorization
  int CoarseFactorizations =
    0; ///< factorizations of the multilevel preconditioner's coarsest matrix
  int PreconditionerLevels =
    0; ///< smoothing levels of the multilevel preconditioner (0: Cholesky solves)
  int KrylovIterations = 0;
  /// multilevel solves on the exact stiffness that stopped at a direction of negative curvature
  /// or at the iteration limit and took their iterate so far as the Newton direction
  /// (truncated conjugate gradients)
  int TruncatedSolves = 0;
  int ProjectedIterations = 0;  ///< iterations that used projected (PSD) element stiffnesses
  int LineSearchBacktracks = 0; ///< step halvings of the Armijo line search

  int DampingIncreases = 0; ///< damping raised after a failed factorization or line search
  double AssemblySeconds = 0.0, FactorizationSeconds = 0.0, SolveSeconds = 0.0,
         LineSearchSeconds = 0.0, TotalSeconds = 0.0;
  std::vector<double> ResidualHistory;   ///< relative residual before each iteration and at the end
  std::vector<double> EnergyHistory;     ///< Pi before each iteration and at the end
  std::vector<double> StepLengthHistory; ///< per iteration: the line search's accepted fraction of
                                         ///< the Newton step (0: none)
  std::vector<double> DampingHistory; ///< per iteration: the relative damping eps of the accepted
                                      ///< (or last tried) solve
  std::vector<int> KrylovHistory;     ///< per iteration: CG iterations of all its linear solves
  std::vector<char>
    ProjectedHistory; ///< per iteration: 1 when it ended with projected element stiffnesses
  std::vector<double>
    IterationSecondsHistory; ///< per iteration: seconds from its assembly to its accepted step
};

struct QuasistaticStretchResult
{
  StretchStatus Status = StretchStatus::Error;
  std::string Message; ///< the problem and its fix (Error), or what happened (warnings)

  PointMatrix Points;                  ///< final positions, same order as the input
  PointMatrix Displacement;            ///< Points - input points
  std::vector<PointMatrix> StepPoints; ///< rest state, then every accepted step
  std::vector<double> StepLoadFractions;

  Eigen::Matrix<double, Eigen::Dynamic, 2> TriangleStretches; ///< principal stretches (max, min)
  Eigen::VectorXd TriangleEnergyDensity; ///< membrane strain energy density, J/m^3
  Eigen::Matrix<double, Eigen::Dynamic, 2> PointStretches; ///< area-weighted vertex averages
  Eigen::VectorXd PointEnergyDensity;

  std::vector<StretchStepLog> Log;
  bool StoppedAutomatically = false;
  double BendingRigidity = 0.0; ///< N mm
  double AppliedEndForce = 0.0; ///< N at the final state (applied or reaction)
  double TotalEndForce = 0.0;   ///< N, the full load of EndForces mode (after the automatic choice)
  int NumberOfFreeDofs = 0;
  long long MatrixNonZeros = 0;       ///< lower triangle
  double AnalysisSeconds = 0.0;       ///< symbolic analysis (once per level)
  double CoarseningSeconds = 0.0;     ///< making the coarser meshes
  std::vector<long long> LevelPoints; ///< points of each mesh level used, [0] = the input mesh
  int SolverCapFlips = 0; ///< edges flipped in the solver's copy (SolverMaximumTriangleAngle)
  double TotalSeconds = 0.0;
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> LastMatrix; ///< with ExportLastMatrix
  std::vector<int>
    LastMatrixFreeIndex; ///< with ExportLastMatrix: per point dof (x y z), its row or -1
  /// With ExportLastMatrix: the right-hand side of the last linear solve on the input mesh (its
  /// matrix is LastMatrix) and, when that solve was multilevel-preconditioned, the preconditioner's
  /// prolongations and smoother blocks, finest level first (benchmarks compare linear solvers on
  /// this system).
  Eigen::VectorXd LastRightHandSide;
  std::vector<Eigen::SparseMatrix<double, Eigen::ColMajor, int>> LastProlongations;
  std::vector<DofBlocks> LastDofBlocks;
};

/// Called with the fraction of the load reached; return false to abort.
using StretchProgressCallback = std::function<bool(double fraction)>;

/// Why RunQuasistaticStretch would refuse this mesh with these options ("cannot stretch this
/// mesh: ..."), or "" when it would not: the same checks, without solving.
std::string CheckStretchInput(const TriangleMesh& mesh, const QuasistaticStretchOptions& o);

/// Runs the stretch. Never throws for bad input: returns Status Error with a message.
QuasistaticStretchResult RunQuasistaticStretch(const TriangleMesh& mesh,
  const QuasistaticStretchOptions& options,
  const StretchProgressCallback& progress = StretchProgressCallback());

/// Principal stretches and membrane strain-energy density of one state of the mesh, per
/// triangle and as area-weighted averages at the points.
struct StretchFieldOutputs
{
  Eigen::Matrix<double, Eigen::Dynamic, 2> TriangleStretches; ///< principal stretches (max, min)
  Eigen::VectorXd TriangleEnergyDensity;                      ///< J/m^3
  Eigen::Matrix<double, Eigen::Dynamic, 2> PointStretches;    ///< 1 at points of no triangle
  Eigen::VectorXd PointEnergyDensity;                         ///< J/m^3
};

/// The field outputs of QuasistaticStretchResult for any state of the mesh, e.g. a stored
/// step (StepPoints): positions has one row per point of mesh. The stretch fills the final
/// state's fields itself; the material comes from options (Young's modulus, Poisson's ratio,
/// thickness). The options and mesh must be ones the stretch accepted. With a growth
/// displacement, the strains are measured from the rest shapes grown by loadFraction's growth
/// (StepLoadFractions gives a stored step's).
StretchFieldOutputs ComputeStretchFields(const TriangleMesh& mesh,
  const QuasistaticStretchOptions& options, const PointMatrix& positions,
  double loadFraction = 1.0);

/// Short name of a status ("ok", "unconverged step", "aborted", "error").
const char* StretchStatusName(StretchStatus status);

} // namespace foldremoval

#endif
