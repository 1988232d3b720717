/**
 * @class   vtkQuasistaticStretch
 * @brief   Pulls a triangulated surface apart at both ends along an axis, as a neo-Hookean
 *          membrane in quasistatic equilibrium, so that its folds flatten while polyps keep
 *          their shape (paper sections 2.1-2.3).
 *
 * The input is a triangulated vtkPolyData (the Fold Phantom's Surface, or the output of
 * Colon Flatten), lengths in mm. The points within EndBandWidth of either end of the surface
 * along StretchAxis form the two end bands, which are pulled apart in load steps
 * (foldremoval::RunQuasistaticStretch in Filters/Core/Stretch; Documentation/Design/Stretch.md
 * describes the model, the solver and the stop rule):
 * - END_FORCES (default, the paper): each band is a rigid clamp sliding along the axis, pulled
 *   with EndForce newtons (0 = automatic: the force that would stretch a flat strip of the
 *   same mean cross-section by 2 (StopStretch - 1)); the force/E ratio sets the strain.
 * - PRESCRIBED_STRETCH: the bands are translated apart until their separation is StretchRatio
 *   times the rest one; Young's modulus then scales out of the equilibrium (only the energy
 *   density and the reaction force depend on it).
 * With AutomaticStop (default on) the run stops after the first load step at which the
 * area-weighted StopPercentile (50 %) of the triangles' largest principal stretch reaches
 * StopStretch (1.005): the folds' slack is used up and the wall itself starts to stretch.
 *
 * Output: the input's points moved, in the same order, with the same cells and all input
 * point, cell and field arrays (FeatureId, OriginalCoordinates, ... travel on), plus the point
 * arrays Displacement (mm, output minus input points), MaxPrincipalStretch and
 * MinPrincipalStretch (in-plane principal stretches of the triangles, averaged to the points
 * with area weights, 1 = unstretched) and StrainEnergyDensity (membrane energy per rest
 * volume, J/m^3 = Pa, area-weighted point average). Field data: the per-attempt log
 * (LoadStep, MeshLevel (0 this mesh, 1, 2, ... the coarser simulation meshes of the multilevel
 * solve), LoadFraction, Load (N: applied end force, or reaction force under prescribed
 * stretch), SeparationRatio, StretchPercentile, Iterations, Residual (relative force residual),
 * Energy (N mm), Converged, Accepted (0 for attempts that were refined or re-solved),
 * KrylovIterations (conjugate-gradient iterations), ProjectedIterations (Newton iterations with
 * projected stiffness), FactorizationFailures (failed factorizations or multilevel solves),
 * TruncatedSolves (multilevel solves on the exact stiffness that took their iterate at negative
 * curvature or at the iteration limit), TimeValue (the time step of an accepted attempt, NaN
 * otherwise), Seconds (the attempt's wall time)) and the scalars BendingLength (mm),
 * BendingRigidity (N mm), TotalEndForce (N), StoppedAutomatically, SolverCapFlips (see
 * SolverMaximumTriangleAngle), Status (string: ok / unconverged step / aborted) and
 * StatusMessage.
 *
 * Time: every converged load step is a time step. For the rest state k = 0 and the accepted
 * steps k = 1..K (K the final, e.g. stopped, step) the filter publishes TIME_STEPS
 * t = k - K, so t = 0 is the final state, t = -K the rest state and t = -1 the step before
 * the last. A request without a time, or one at t >= 0, gives the final state (what a view
 * opened at time 0 shows); other times snap down to the step at or before them. The solve
 * runs once per change of the input or a property (in RequestInformation, which needs the
 * number of steps, so it brings the input up to date first; in ParaView that already happens
 * when the proxy is created, and Apply with unchanged defaults reuses that solve); a time
 * request only picks a cached step. A re-executed input with the same points and triangles
 * is not solved again. Progress is reported and abort is honoured within and between Newton
 * iterations; an aborted run is not cached.
 *
 * In a parallel run the first process gathers the input's pieces (see FoldRemovalParallel.h),
 * solves once and outputs the whole stretched surface; the other processes' outputs are
 * empty, and every process publishes the first one's time steps.
 *
 * @warning Errors (vtkErrorMacro naming the problem and its fix, empty output): no input or an
 * empty one, polygons that are not triangles or triangle strips (refused: apply Triangulate
 * first; vertex and line cells are passed through, not simulated), NaN coordinates, zero-area
 * or duplicate triangles, a non-manifold mesh, an end band with fewer than 3 points, a
 * stretch axis of zero length, a load so large that elements would invert or collapse, out
 * of range properties. An unconverged load step (even after halving the increment) gives a
 * vtkWarningMacro naming the step and its residual, and the last converged state as output.
 *
 * @sa vtkFoldPhantomSource vtkFoldMetrics
 */
#ifndef vtkQuasistaticStretch_h
#define vtkQuasistaticStretch_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <memory> // for std::unique_ptr

class FOLDREMOVALFILTERS_EXPORT vtkQuasistaticStretch : public vtkPolyDataAlgorithm
{
public:
  static vtkQuasistaticStretch* New();
  vtkTypeMacro(vtkQuasistaticStretch, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum LoadModeType
  {
    END_FORCES = 0,
    PRESCRIBED_STRETCH = 1
  };

  enum MechanismType
  {
    END_PULL = 0,   ///< the paper's: the ends pulled apart, nothing else
    FOLD_GROWTH = 1 ///< the folds found on the sheet grow flat, then the end pull
  };

  ///@{
  /**
   * How the folds are removed. END_PULL: the paper's end pull alone, which flattens folds that
   * span the whole circumference. FOLD_GROWTH (default): the folds found on the sheet without
   * labels (FoldGrowth.h: ridges across the axis above a base; polyps, as caps, domes, bumps
   * or the sheet detection's polyps trimmed to the part above the fold, are excluded and only
   * moved rigidly, sinking with the fold under them) grow into their flat
   * footprint over the first Growth Share of the load steps, then the ends are pulled to the
   * automatic stop; this also flattens partial folds. Nothing grows in the end bands (the clamp
   * holds them where they are; FoldGrowthOptions::EndBandWidth gets End Band Width). The point
   * arrays FoldGrowthHeight (mm), PolypRegion
   * and GrowthDisplacement (mm: the input warped by it is the grown rest shape) show what
   * was found. Maximum Fold Width (mm, along the axis), Maximum Polyp
   * Diameter (mm, across the axis) and Polyp Margin (mm) tune the detection. Polyp Stiffness
   * Factor (>= 1, default 10) multiplies Young's modulus and the bending rigidity of the
   * triangles and hinges whose points all lie in a polyp region (PolypRegion > 0), so that the
   * polyps keep their shape in the stretch; FOLD_GROWTH only (END_PULL finds no polyps).
   */
  vtkSetClampMacro(Mechanism, int, END_PULL, FOLD_GROWTH);
  vtkGetMacro(Mechanism, int);
  vtkSetMacro(GrowthShare, double);
  vtkGetMacro(GrowthShare, double);
  vtkSetMacro(MaximumFoldWidth, double);
  vtkGetMacro(MaximumFoldWidth, double);
  vtkSetMacro(MaximumPolypDiameter, double);
  vtkGetMacro(MaximumPolypDiameter, double);
  vtkSetMacro(PolypMargin, double);
  vtkGetMacro(PolypMargin, double);
  vtkSetMacro(PolypStiffnessFactor, double);
  vtkGetMacro(PolypStiffnessFactor, double);
  ///@}

  ///@{
  /**
   * Material: Young's modulus in Pa (default 50000, the paper's value), Poisson's ratio in
   * [0, 0.5) (default 1e-10, the paper's), wall thickness in mm (default 1) and the bending
   * length in mm (default 0.1; rigidity B = mu t L^2 of the rest-shape hinge energy that
   * regularises the membrane; 0 = pure membrane, which cannot unfold a fold reliably).
   */
  vtkSetMacro(YoungsModulus, double);
  vtkGetMacro(YoungsModulus, double);
  vtkSetMacro(PoissonRatio, double);
  vtkGetMacro(PoissonRatio, double);
  vtkSetMacro(Thickness, double);
  vtkGetMacro(Thickness, double);
  vtkSetMacro(BendingLength, double);
  vtkGetMacro(BendingLength, double);
  ///@}

  ///@{
  /**
   * Loading: the stretch axis (need not be unit length; default 1 0 0), the width in mm of
   * the end bands (default 2), END_FORCES or PRESCRIBED_STRETCH, the end force in N for
   * END_FORCES (0 = automatic, the default), the final over rest separation of the bands for
   * PRESCRIBED_STRETCH (default 1.5) and the number of uniform load steps (default 20; the
   * solver halves a step that does not converge).
   */
  vtkSetVector3Macro(StretchAxis, double);
  vtkGetVector3Macro(StretchAxis, double);
  vtkSetMacro(EndBandWidth, double);
  vtkGetMacro(EndBandWidth, double);
  vtkSetClampMacro(LoadMode, int, END_FORCES, PRESCRIBED_STRETCH);
  vtkGetMacro(LoadMode, int);
  vtkSetMacro(EndForce, double);
  vtkGetMacro(EndForce, double);
  vtkSetMacro(StretchRatio, double);
  vtkGetMacro(StretchRatio, double);
  vtkSetMacro(NumberOfLoadSteps, int);
  vtkGetMacro(NumberOfLoadSteps, int);
  ///@}

  ///@{
  /**
   * Stop rule: with AutomaticStop (default on) stop after the step at which the area-weighted
   * StopPercentile (default 50) of the triangles' largest principal stretch reaches
   * StopStretch (default 1.005); off: apply the whole load.
   */
  vtkSetMacro(AutomaticStop, vtkTypeBool);
  vtkGetMacro(AutomaticStop, vtkTypeBool);
  vtkBooleanMacro(AutomaticStop, vtkTypeBool);
  vtkSetMacro(StopStretch, double);
  vtkGetMacro(StopStretch, double);
  vtkSetMacro(StopPercentile, double);
  vtkGetMacro(StopPercentile, double);
  ///@}

  ///@{
  /**
   * Newton-Raphson: relative force residual to reach (default 1e-8 of the load scale) and
   * the iteration limit per load step (default 50).
   */
  vtkSetMacro(Tolerance, double);
  vtkGetMacro(Tolerance, double);
  vtkSetMacro(MaximumIterations, int);
  vtkGetMacro(MaximumIterations, int);
  ///@}

  ///@{
  /**
   * Degrees, default 160 (0, or above 90 and below 180): the stretch is solved on a copy of the
   * input whose sliver caps (triangles with a larger angle, three nearly collinear points) have
   * their long edge flipped, as Colon Lumen Surface's Maximum Triangle Angle does (no point
   * moves); the output keeps the input's triangles (in the copy's equilibrium), and its
   * stretch and energy arrays are measured on them. A cap's hinges snap under small steps and cut
   * the Newton steps of a sheet flattened from CT. 0: solve on the input's triangles. Field data
   * SolverCapFlips counts the flips.
   */
  vtkSetMacro(SolverMaximumTriangleAngle, double);
  vtkGetMacro(SolverMaximumTriangleAngle, double);
  ///@}

  ///@{
  /**
   * Multilevel solve, default on: on a mesh of at least 8000 points the load path (the load
   * steps and the automatic stop) is traced on coarser simulation meshes (about 1/6 of the
   * points per level, the points a subset of this mesh's; a level is used only while it keeps
   * the folds' slack and resolves their bends) and only the final state is solved on this
   * mesh, from the coarse state carried over. That final state is this mesh's own equilibrium
   * to the tolerance; approximated are the earlier time steps (the coarse states carried over)
   * and the stop load (found on the coarse path, then adjusted until this mesh's own statistic
   * meets the stop rule). Off: every load step is solved on this mesh.
   */
  vtkSetMacro(Multilevel, vtkTypeBool);
  vtkGetMacro(Multilevel, vtkTypeBool);
  vtkBooleanMacro(Multilevel, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Inertial (dynamic, lumped mass, implicit Euler) mode, default off: only to show the
   * paper's Fig. 3 (with inertia, identical polyps at different positions distort
   * differently). Not for fold removal.
   */
  vtkSetMacro(Inertial, vtkTypeBool);
  vtkGetMacro(Inertial, vtkTypeBool);
  vtkBooleanMacro(Inertial, vtkTypeBool);
  ///@}

protected:
  vtkQuasistaticStretch();
  ~vtkQuasistaticStretch() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  // Initialised from foldremoval::QuasistaticStretchOptions, so filter and Core agree.
  double YoungsModulus;
  double PoissonRatio;
  double Thickness;
  double BendingLength;
  double StretchAxis[3];
  double EndBandWidth;
  int LoadMode;
  double EndForce;
  double StretchRatio;
  int NumberOfLoadSteps;
  vtkTypeBool AutomaticStop;
  double StopStretch;
  double StopPercentile;
  double Tolerance;
  int MaximumIterations;
  double SolverMaximumTriangleAngle;
  vtkTypeBool Multilevel;
  vtkTypeBool Inertial;
  int Mechanism;
  double GrowthShare;
  double MaximumFoldWidth;
  double MaximumPolypDiameter;
  double PolypMargin;
  double PolypStiffnessFactor;

private:
  vtkQuasistaticStretch(const vtkQuasistaticStretch&) = delete;
  void operator=(const vtkQuasistaticStretch&) = delete;

  /// Solves for the input unless the cached solution is for this input and these properties;
  /// a problem is kept in the cache for RequestData to report.
  void UpdateSolution(vtkPolyData* input);

  struct Solution;
  /// The FOLD_GROWTH mechanism's growth field into the cache's options; false (the error in
  /// the cache) when the sheet's folds cannot be found.
  bool FindFolds(Solution& cache);

  std::unique_ptr<Solution> Cache;
};

#endif
