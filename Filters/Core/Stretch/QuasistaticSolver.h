/**
 * @file QuasistaticSolver.h
 * @brief The quasistatic stretch of paper sections 2.2-2.3: a neo-Hookean membrane surface
 * pulled at both ends along an axis, force equilibrium f(x) = 0 solved by Newton-Raphson at
 * every load step, VTK-free.
 *
 * Design (why these choices; issue "Quasistatic Stretch"):
 * - Energy. Each load step minimises the total potential
 *     Pi(u) = sum_triangles W_membrane + sum_hinges W_bending - f_ext . u  [+ inertia],
 *   so f = -grad Pi = 0 is the paper's equilibrium and the Newton matrix is its stiffness.
 *   A pure membrane is ill-posed here (flattening a ridge is an isometry; a flat or slack
 *   membrane has no out-of-plane stiffness; a compressed one is indefinite), so a discrete-shell
 *   hinge energy with the REST dihedral angles regularises it (BendingEnergy.h), rigidity
 *   B = mu t L_b^2 with the bending length L_b = 0.1 mm: it matters only at scales near L_b,
 *   leaves the equilibrium of mm-sized folds and polyps membrane-dominated, and is reported.
 * - Stiffness: exact first, projected on demand. Each iteration first assembles the EXACT
 *   element stiffnesses; only when CHOLMOD's LLT reports the assembled matrix not positive
 *   definite is it re-assembled with per-element projections to positive semi-definite (membrane:
 *   clamping the closed-form eigenvalues of d2psi/dF2; hinge: a 9x9 eigen-clamp of its
 *   translation-free block), and the step stays projected until the residual has dropped
 *   10-fold (100-fold cost the 1M-point sheet an iteration and a fifth of its CG work); while
 *   projected, each iteration first assembles the gradient alone, so that the rule reads the
 *   current state's residual (it had read the previous state's and kept an iteration projected
 *   at a residual 57 times below the failure's).
 *   Measured on a fold sheet (2.5k points): projecting every hinge made Newton linear
 *   (rate ~0.6, 380 iterations for the run, 10x the assembly time); projecting every membrane
 *   triangle (the near-zero out-of-plane and twist modes of a sheet under uniaxial tension)
 *   still left a linear tail (rate ~0.15); exact stiffness gave quadratic convergence and
 *   44 iterations, and the tensioned sheet with its hinges was positive definite throughout.
 *   Compressed or buckling states fall back to the projection, then to damping.
 * - Damping. Levenberg-Marquardt/proximal term eps * mu t/h^2 * (lumped area) on the diagonal,
 *   eps = max(floor, min(eps_adaptive, r^2)) with r the relative residual: eps_adaptive shrinks
 *   10x after a full step, grows 4x after a step cut below 1/8 and 10x after a failed
 *   factorization or line search. Tying it to r^2 (not r) matters: the fold's unfolding is a
 *   global soft mode whose stiffness is tiny against the summed damping of the many vertices it
 *   moves, so eps ~ r gave a linear rate of ~0.7. The residual is the undamped gradient, so the
 *   iteration converges to the true f = 0 whatever eps. A failed factorization is never
 *   ignored: it means projection, then more damping, and a new factorization.
 * - Linear solves. On a level solved alone (the coarsest, or Multilevel off): CHOLMOD
 *   supernodal LLT. Before refactorizing, conjugate gradients preconditioned by the last
 *   factorization (of an earlier matrix) are tried; after more than 15 CG iterations or a
 *   failure the next iteration refactorizes. On the fold sheets this cut the factorizations from
 *   one per iteration to about one per five, at unchanged iteration counts. On a level with a
 *   coarser one (see Multilevel): conjugate gradients with a multilevel preconditioner, a
 *   V-cycle over the coarser simulation levels (Chebyshev smoothing with 3x3 block Jacobi on
 *   each, Galerkin coarse matrices P^T K P, P the interpolation from the next coarser level, the
 *   coarsest one factorized by CHOLMOD; see MultilevelPreconditioner in the .cpp), no
 *   factorization of this level's matrix at all, and the memory stays linear in the mesh (1M
 *   points: under 5 GB, where a Cholesky factor alone needs over 6 GB). On 100k points: 61 CG
 *   iterations for the 5 Newton iterations, 8.7-8.9 s in all, against 10.7-11.2 s in the same
 *   session with the earlier two-level form (the 16.8k-point level's Galerkin matrix factorized,
 *   whose solves took a third of the CG time, smoothing products on scalar entries) and 13-15 s
 *   with one Cholesky factorization of the fine matrix. The smoothing products use the matrix in
 *   3x3 point blocks, single precision off the diagonal (BlockSymmetricMatrix.h), and all products
 *   run on two threads with a split that does not change the result: on 1M points 0.4 times the
 *   time of Eigen's double-precision symmetric product for the blocks, 0.7-0.9 for the double
 *   product that CG itself uses (both bound by memory bandwidth).
 *   A breakdown (matrix not positive definite) is handled as a failed factorization. The CG
 *   tolerance relative to the force residual r is max(min(c, r), 0.1 Tolerance / r): inexact
 *   Newton that stays quadratic, without asking the last solves for more than the tolerance
 *   needs; c = 0.1 with the multilevel preconditioner (far from equilibrium CG stopped early
 *   also keeps clear of the negative curvature that breaks the exact solve: on 1M points no
 *   projected iteration, 108 CG against 135) and 1e-2 with a reused factorization (0.1 cost the
 *   benchmark phantom's CT sheet 4 Newton iterations more).
 * - Line search. Armijo back-tracking on Pi, with Pi = +infinity for a collapsed triangle
 *   (det C <= 1e-16) and for a triangle whose normal turns by more than 90 degrees within one
 *   iteration (a flip); an energy rise below 4e-15 sqrt(max(1, terms / 10^4)) of the magnitude of
 *   the summed terms counts as round-off, so the last Newton steps are not refused for noise (the
 *   round-off of a sum grows like the square root of its number of terms; on 100k points the
 *   unscaled allowance stalled Newton at a residual of 3e-7 with 62 back-tracks). Pi never
 *   increases within a step beyond that round-off.
 * - Load stepping. Uniform load increments; each step starts from the best (lowest Pi) of three
 *   predictors: the previous state, its secant extrapolation, and the previous state scaled along
 *   the axis to the expected end separation. A step that fails (no convergence within the
 *   iteration limit, or damping beyond 1e8) is retried from the last converged state with half
 *   the increment, up to MaximumStepRefinements times, so steps become finer where a fold snaps
 *   flat; after that the run ends with the status UnconvergedStep and the last converged state.
 * - Boundary. The axis is rotated onto x internally. PrescribedStretch: the vertices of both end
 *   bands are Dirichlet in all three coordinates and translated rigidly outwards, the ends' total
 *   separation growing to StretchRatio times the rest one. EndForces: each band is a rigid clamp
 *   that slides along the axis (its vertices share one axial unknown and are held laterally),
 *   pulled by EndForce; so the load needs no distribution over band vertices (a per-vertex
 *   distribution on an irregular band gave a non-uniform strain in the patch test) and both modes
 *   reach the same state for matching loads. The remaining rigid translation along the axis is
 *   removed by pinning the axial coordinate of the non-band vertex nearest the axial middle, whose
 *   reaction is exactly zero at equilibrium because the applied forces balance (not pinned in the
 *   inertial mode, where the mass removes the null space).
 * - Convergence. ||f_free|| <= Tolerance * load scale, the load scale being the larger of the
 *   applied (EndForces) or reaction (PrescribedStretch) force norm and the norm of the nodal
 *   forces of a 0.1 % strain (1e-3 mu t h sqrt(n)), so a slack sheet is not asked for more
 *   digits than round-off allows.
 * - Stop rule (default on). After each converged step the area-weighted StopPercentile (default
 *   50 %) of the triangles' largest principal stretch is compared with StopStretch (default
 *   1.005). While the folds unfold the sheet hardly strains (the membrane is slack); once their
 *   slack is used up the whole sheet stretches, so the median stretch crossing 0.5 % marks
 *   "folds gone, tissue now strained". The threshold trades the two errors: the residual fold
 *   height goes like (pi L_b / w)^2 / strain (a bent strip with rest curvature under tension;
 *   about 7 % of a 12 mm wide fold at 0.5 %), while a hemispherical polyp, whose membrane has
 *   inextensional (ovalising) modes, widens like a hole in the sheet, about 3x the wall strain
 *   (measured +2.9 % at 1 %, +1.4 % at 0.5 %). The median rather than a high percentile keeps the
 *   strain concentrations at polyps and fold feet from stopping early. When a step overshoots the
 *   threshold by more than 25 % of (StopStretch - 1) it is re-solved at the interpolated load (up
 *   to 4 times), so the stop hardly depends on the step count. The force for EndForces is by
 *   default (EndForce = 0) the force that would stretch a flat strip of the same mean
 *   cross-section to 1 + 2 (StopStretch - 1), so the stop comes about half-way.
 * - Inertial mode (paper Fig. 3 only): implicit Euler with lumped mass rho t A_i; each load step
 *   is a time step of Duration / NumberOfLoadSteps; the incremental potential adds
 *   sum m_i/(2 dt^2) |u_i - u_i^n - dt v_i^n|^2.
 * - Multilevel (default on, meshes of at least MultilevelMinimumPoints). The load path is traced
 *   on a coarser simulation mesh (MeshCoarsening.h: about 1/6 of the points, a subset of this
 *   mesh's, recursively while a level has enough points) and only the final state is solved on
 *   this mesh, from the coarse state carried over: its equilibrium to the tolerance, the same as
 *   the load path on this mesh alone reaches at that load (the fold sheets and the paper's Fig.
 *   2a/2d phantoms: 1e-9 to 1e-13 mm apart), while the Newton iterations on the fine mesh drop
 *   from about 45 (10 load steps) to 4-7. The coarse levels use the finest level's end force (or
 *   band shift), so every level carries the same load. A coarse level is kept only if its area
 *   falls short of the finest mesh's by at most a fifth of the stop strain (chords of the folds'
 *   arcs lose slack) and its hinges turn by at most 0.17 rad (90th percentile): coarser ones made
 *   the next level need 16-17 Newton iterations. The automatic stop is found on the coarse path
 *   (aiming at the middle of the stop window) and checked on each finer level with its own
 *   statistic; outside the window the load is moved by secant steps (up to 4). Earlier time steps
 *   are the coarse accepted states carried over; if the carried state does not converge, this
 *   mesh runs the whole load path itself.
 * - Assembly. The CSC pattern (lower triangle) of the free DOFs is built once from the vertex
 *   adjacency of triangles and hinges; every element block has precomputed value slots, so
 *   assembly writes straight into the matrix (no triplets). Symbolic analysis once per run. On
 *   meshes of 20k triangles or more a second thread sums the first hinges' terms into arrays of
 *   its own (85 % of the hinges for exact stiffnesses, 53 % for projected ones, whose 9x9
 *   eigen-decompositions cost 13 times as much), the calling thread the membranes and the other
 *   hinges; the split depends only on the mesh and the mode, so the result does not depend on
 *   the threads.
 *
 * Units: lengths mm, E in Pa (N/m^2, paper: 50,000), forces N, energies N mm (mJ), energy
 * density J/m^3 (Pa), density kg/m^3, time s.
 */
#ifndef FoldRemoval_QuasistaticSolver_h
#define FoldRemoval_QuasistaticSolver_h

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
  double EndForce = 0.0; ///< N per end (EndForces); 0 = automatic (see the design note)
  double StretchRatio =
    1.5; ///< final / rest separation of the band centroids (PrescribedStretch), in (1, 10]
  int NumberOfLoadSteps = 20; ///< uniform increments (time steps in the inertial mode)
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
  bool ReuseFactorization =
    true; ///< precondition CG with an earlier factorization before refactorizing
  ///@}

  ///@{ Multilevel solve (see the design note)
  bool Multilevel =
    true; ///< trace the load path on coarser meshes, solve the final state on this one
  int MultilevelMinimumPoints =
    8000; ///< meshes with fewer points are solved directly (each coarser level: ~1/8 of the points)
  /// Levels with at least this many points (and a coarser level) solve their linear systems by
  /// multilevel-preconditioned conjugate gradients instead of a sparse Cholesky factorization,
  /// whose memory grows faster than the mesh.
  int IterativeSolverMinimumPoints = 0;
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
  double LoadFraction = 0.0;      ///< of the total load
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
  double TotalSeconds = 0.0;
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> LastMatrix; ///< with ExportLastMatrix
  std::vector<int>
    LastMatrixFreeIndex; ///< with ExportLastMatrix: per point dof (x y z), its row or -1
};

/// Called with the fraction of the load reached; return false to abort.
using StretchProgressCallback = std::function<bool(double fraction)>;

/// Runs the stretch. Never throws for bad input: returns Status Error with a message.
QuasistaticStretchResult RunQuasistaticStretch(const TriangleMesh& mesh,
  const QuasistaticStretchOptions& options,
  const StretchProgressCallback& progress = StretchProgressCallback());

/// Short name of a status ("ok", "unconverged step", "aborted", "error").
const char* StretchStatusName(StretchStatus status);

} // namespace foldremoval

#endif
