<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="QuasistaticStretch" class="vtkQuasistaticStretch" label="Quasistatic Stretch">
      <Documentation
        short_help="Pulls a triangulated surface apart at both ends as a neo-Hookean membrane in quasistatic equilibrium, so folds flatten and polyps keep their shape; every load step is a time step."
        long_help="The physics-based fold removal of the paper (sections 2.1-2.3): the surface (mm) is a neo-Hookean membrane of constant-strain triangles with a small rest-shape bending energy; the points within End Band Width of both ends along the Stretch Axis are pulled apart in load steps, and each step solves force equilibrium by Newton-Raphson (inertia neglected). An automatic strain-based rule stops when the folds' slack is used up.">
        Input: a triangulated surface (vtkPolyData, lengths in mm), e.g. the Fold Phantom's
        Surface or the output of Colon Flatten. Polygons other than triangles and triangle
        strips are refused (apply Triangulate first); vertex and line cells are passed on.
        Loading: with "End Forces" (the paper) each end band is a rigid clamp sliding along the
        axis, pulled with End Force newtons (0 = automatic: the force that would stretch a flat
        strip of the same mean cross-section by 2 (Stop Stretch - 1)); with "Prescribed
        Stretch" the bands are moved apart to Stretch Ratio times their rest separation, and
        Young's modulus scales out of the result.
        Mechanism: "End Pull (paper)" (default) pulls the ends only; "Fold Growth + End
        Pull" first grows the folds it finds on the sheet flat (partial folds too), then pulls
        (see the Mechanism property).
        Stop rule (default on): stop after the load step at which the area-weighted Stop
        Percentile (50 %) of the triangles' largest principal stretch reaches Stop Stretch
        (1.005), i.e. the folds are gone and the wall itself starts to stretch; off, the whole
        load is applied.
        Output: the input's points moved (same order, same cells, all input arrays kept, e.g.
        FeatureId and OriginalCoordinates), with point arrays Displacement (mm), Max/Min
        Principal Stretch (1 = unstretched, area-weighted from the triangles) and Strain Energy
        Density (J/m^3 = Pa); field data with the per-attempt log (LoadStep, MeshLevel (0 this
        mesh, 1, 2, ... the coarser meshes of the Multilevel Solve), LoadFraction,
        GrowthFraction (Fold Growth: 0 to 1 over the first Growth Share), Load in N, SeparationRatio, StretchPercentile, Iterations, Residual, Energy in N mm,
        Converged, Accepted, KrylovIterations (conjugate-gradient iterations), ProjectedIterations (Newton
        iterations with projected stiffness), FactorizationFailures, TruncatedSolves, TimeValue, Seconds (the attempt's wall time in s)) and BendingLength (mm), BendingRigidity (N mm),
        TotalEndForce (N), StoppedAutomatically, Status and StatusMessage.
        Time: each converged load step k = 0 (rest) .. K (final, e.g. stopped) is the time
        step t = k - K, so t = 0 is the final state (shown by default; press Play or go to the
        first frame, t = -K, to watch the unfolding from the rest state).
        The solve runs once per change of the input or a property; changing the time only
        picks a stored step. An unconverged step is a warning and the output is the last
        converged step. Errors (empty output): non-triangle cells, NaN coordinates, zero-area
        or duplicate triangles, a non-manifold mesh, an end band with fewer than 3 points, a
        zero stretch axis, a load that would make elements invert or collapse.
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): the pieces of the
        input are gathered on the first process (a point shared by pieces kept once: by global
        point id when the pieces have them, else by identical coordinates), which solves once
        and outputs the whole stretched surface at every time step; the other processes'
        outputs are empty, and every process publishes the same time steps.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          The triangulated surface to stretch (vtkPolyData, lengths in mm).
        </Documentation>
      </InputProperty>

      <DoubleVectorProperty name="YoungsModulus" label="Young's Modulus" command="SetYoungsModulus"
        number_of_elements="1" default_values="50000">
        <DoubleRangeDomain name="range" min="1" max="1e9" />
        <Documentation>
          Young's modulus of the wall in Pa (N/m^2); default 50000, the paper's value. Under
          "End Forces" the ratio End Force / E sets the strain; under "Prescribed Stretch" E
          scales out of the deformation (only the energy density and the reaction force scale
          with it).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PoissonRatio" label="Poisson Ratio" command="SetPoissonRatio"
        number_of_elements="1" default_values="1e-10">
        <DoubleRangeDomain name="range" min="0" max="0.499" />
        <Documentation>
          Poisson's ratio (dimensionless, in [0, 0.5)); default 1e-10, the paper's value (the
          wall hardly narrows when pulled).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Thickness" command="SetThickness" number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="0.01" max="10" />
        <Documentation>
          Wall thickness in mm (default 1). The element energy is thickness x rest area x the
          energy density; with automatic End Force the result does not depend on it.
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="BendingLength" label="Bending Length" command="SetBendingLength"
        number_of_elements="1" default_values="0.1" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="5" />
        <Documentation>
          Bending length L in mm (default 0.1): the rest-shape (discrete-shell hinge) bending
          energy that regularises the membrane has rigidity B = mu x thickness x L^2 (N mm),
          so it only matters at scales near L. 0 = pure membrane, which has no stiffness
          against unfolding and usually fails to converge. The value used is reported in the
          field data (BendingLength, BendingRigidity).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="StretchAxis" label="Stretch Axis" command="SetStretchAxis"
        number_of_elements="3" default_values="1 0 0">
        <Documentation>
          Direction the surface is pulled along (need not be unit length, must not be zero;
          default 1 0 0, the phantoms' and Colon Flatten's axial direction).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="EndBandWidth" label="End Band Width" command="SetEndBandWidth"
        number_of_elements="1" default_values="2">
        <DoubleRangeDomain name="range" min="0.01" max="100" />
        <Documentation>
          Width in mm (default 2) of the two end bands: the points within this distance of
          either end of the surface along the Stretch Axis are clamped and pulled. Each band
          needs at least 3 points; the bands must not overlap.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Mechanism" label="Mechanism" command="SetMechanism"
        number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="End Pull (paper)" />
          <Entry value="1" text="Fold Growth + End Pull" />
        </EnumerationDomain>
        <Documentation>
          How the folds are removed. "End Pull (paper)": the ends are pulled apart, which
          flattens folds that span the whole circumference but leaves partial folds (about a
          third of the circumference, most real folds) almost as they were.
          "Fold Growth + End Pull" (default): the rest shape of the folds found on the sheet grows into
          their flat footprint over the first Growth Share of the load steps (no end load
          meanwhile), then the ends are pulled to the automatic stop. The sheet is read as a
          height field over the axis and the circumference; the base follows the wall under
          anything narrower than Maximum Fold Width along the axis; polyps are caps (shape
          index of a cap, Fold Metrics' detection), domes at most Maximum Polyp Diameter
          across in both directions, compact bumps (pieces of one polyp joined), or the
          polyps of Fold Metrics' sheet detection (also under tagged fluid and across the
          sheet's cut), trimmed to the polyp above the fold under it; each
          polyp above its foot only moves rigidly, sinking with the fold under it; its foot
          (the lowest tenth of its height) and a margin around it blend into the wall, which
          no point of a polyp is moved below. Nothing grows in the end bands, which the clamp
          holds where they are (a collapsed segment's narrowing at the sheet's closed end reads
          as fold); the growth comes in over the next End Band Width. No labels are used;
          Documentation/PartialFolds.md
          gives what it measured. Limits: a polyp the finders miss is flattened with the
          fold under it: on random synthetic sheets (BenchmarkFoldGrowth --polyps) 3 of 830
          polyps on folds lost more than half their height, all 2.5-3.4 mm high, and 1 of
          1534 wall polyps (by a fold's foot); End Pull flattens none but leaves partial folds
          up. The maximum curvature of a polyp on a fold can change by tens of percent. For a
          study where every small polyp on a fold matters, compare with "End Pull (paper)".
          The output's point arrays
          FoldGrowthHeight (mm, the fold height removed), PolypRegion (0, or the polyp
          region's number) and GrowthDisplacement (mm; the input warped by it is the grown
          rest shape the folds' elements take) show what was found. The input must be a flattened sheet with one
          side up (Colon Flatten's output, a Fold Phantom).
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="GrowthShare" label="Growth Share" command="SetGrowthShare"
        number_of_elements="1" default_values="0.3" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.01" max="0.99" />
        <Documentation>
          Share of the load steps in which the folds grow (default 0.3), in (0, 1); the end pull
          takes the rest. Fold Growth only.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Mechanism" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaximumFoldWidth" label="Maximum Fold Width"
        command="SetMaximumFoldWidth" number_of_elements="1" default_values="25"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="200" />
        <Documentation>
          Width along the stretch axis, in mm, below which a raised part of the wall counts as a
          fold or polyp (default 25; haustral folds are 5-20 mm wide): the base follows the
          wall under anything narrower. Fold Growth only.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Mechanism" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaximumPolypDiameter" label="Maximum Polyp Diameter"
        command="SetMaximumPolypDiameter" number_of_elements="1" default_values="12"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="100" />
        <Documentation>
          A bump at most this many mm across in both directions is protected as a polyp even
          when its curvature does not look like a cap (default 12; polyps of interest are 6-10
          mm). Fold Growth only.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Mechanism" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PolypMargin" label="Polyp Margin" command="SetPolypMargin"
        number_of_elements="1" default_values="1.5" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="20" />
        <Documentation>
          Width in mm of the band around each polyp over which its rigid motion blends into
          the fold's growth (default 1.5); the rigid motion is the one that best follows the fold
          under the polyp and where the growth takes that band. Fold Growth only.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Mechanism" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PolypStiffnessFactor" label="Polyp Stiffness Factor"
        command="SetPolypStiffnessFactor" number_of_elements="1" default_values="10"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="1000" />
        <Documentation>
          Factor (dimensionless, >= 1; 1 makes the polyps as stiff as the wall) on Young's
          modulus and the bending rigidity of the triangles and hinges whose points all lie in
          a polyp region that Fold Growth found (the PolypRegion point array), so that the
          polyps keep their shape while the folds around them are stretched flat. Fold Growth
          only. Larger factors keep a polyp on a fold's crest closer to its shape but can hold
          up a full fold that carries a polyp by a point or more.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="Mechanism" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="LoadMode" label="Load Mode" command="SetLoadMode" number_of_elements="1"
        default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="End Forces" />
          <Entry value="1" text="Prescribed Stretch" />
        </EnumerationDomain>
        <Documentation>
          "End Forces" (default, the paper): equal and opposite axial forces (End Force) on the
          two end bands, each a rigid clamp that slides along the axis. "Prescribed Stretch":
          the end bands are moved apart to Stretch Ratio times their rest separation.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="EndForce" label="End Force" command="SetEndForce" number_of_elements="1"
        default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1000" />
        <Documentation>
          Total force in N on each end band for "End Forces" (default 0 = automatic: the force
          that would stretch a flat strip of the surface's mean cross-section by
          2 (Stop Stretch - 1), so the automatic stop comes about half-way). A force that would
          stretch the sheet more than 10 times is refused (elements would degenerate).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="LoadMode" value="0" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="StretchRatio" label="Stretch Ratio" command="SetStretchRatio"
        number_of_elements="1" default_values="1.5">
        <DoubleRangeDomain name="range" min="1.001" max="10" />
        <Documentation>
          Final over rest separation of the end bands for "Prescribed Stretch" (dimensionless,
          in (1, 10]; default 1.5).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="LoadMode" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfLoadSteps" label="Number Of Load Steps" command="SetNumberOfLoadSteps"
        number_of_elements="1" default_values="20">
        <IntRangeDomain name="range" min="1" max="1000" />
        <Documentation>
          Number of uniform load increments (default 20). A step that does not converge is
          retried with half the increment (up to 6 times); with the automatic stop the run may
          end earlier. Each converged step is a time step.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="AutomaticStop" label="Automatic Stop" command="SetAutomaticStop"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Stop automatically (default on) once the Stop Percentile of the triangles' largest
          principal stretch reaches Stop Stretch: the folds' slack is used up and the wall
          starts to stretch. Off: apply the whole load.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="StopStretch" label="Stop Stretch" command="SetStopStretch"
        number_of_elements="1" default_values="1.005" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1.0001" max="2" />
        <Documentation>
          Principal stretch (dimensionless, &gt; 1; default 1.005, i.e. 0.5 % strain) at which
          the automatic stop ends the run. Larger: flatter folds but wider polyps.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state" property="AutomaticStop" value="1" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="StopPercentile" label="Stop Percentile" command="SetStopPercentile"
        number_of_elements="1" default_values="50" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.1" max="100" />
        <Documentation>
          Area-weighted percentile (in %, (0, 100]; default 50, the median) of the triangles'
          largest principal stretch that the stop rule compares with Stop Stretch. The median
          keeps strain concentrations at polyps and fold feet from stopping early.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state" property="AutomaticStop" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Tolerance" command="SetTolerance" number_of_elements="1" default_values="1e-08"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1e-14" max="0.1" />
        <Documentation>
          Newton convergence: relative force residual (dimensionless; default 1e-8 of the load
          scale, the larger of the end force and the nodal forces of a 0.1 % strain).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MaximumIterations" label="Maximum Iterations" command="SetMaximumIterations"
        number_of_elements="1" default_values="50" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="1000" />
        <Documentation>
          Newton-Raphson iterations allowed per load step (default 50) before the step is
          refined (halved).
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SolverMaximumTriangleAngle" label="Solver Maximum Triangle Angle"
        command="SetSolverMaximumTriangleAngle" number_of_elements="1" default_values="160"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="179.9" />
        <Documentation>
          Degrees, default 160; 0, or above 90 and below 180. The stretch is solved on a copy of
          the input in which the long edge of every sliver cap (a triangle with a larger angle:
          three nearly collinear points, as isosurfaces of CT have) is flipped where Colon Lumen
          Surface's cap-flip rule allows it. No point moves: the output has the input's points
          and triangles in the copy's equilibrium, and its stretch and strain-energy arrays are
          measured on the input's triangles. A cap's bending hinges snap under small displacements, so on a sheet
          flattened from CT they cut the Newton steps; the copy needs fewer Newton iterations.
          Fold Growth finds the folds and polyps on the input's triangles either way. Field data
          SolverCapFlips counts the flips. 0: solve on the input's triangles.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Multilevel" label="Multilevel Solve" command="SetMultilevel" number_of_elements="1"
        default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          Default on. On a mesh of at least 8000 points the load path (the load steps and the
          automatic stop) is traced on coarser simulation meshes (about 1/6 of the points per
          level; their points are points of this mesh; a coarser level is used only while it keeps
          the folds' slack, its area within a fifth of the stop strain, and resolves their bends)
          and only the final state is solved on this mesh, starting from the coarse state carried
          over, with conjugate gradients preconditioned by a V-cycle over the coarser levels
          instead of a sparse factorization. The final state is this mesh's own equilibrium to the Tolerance, the same
          as without this option at the same load. Approximated are only the earlier time steps,
          which are the coarse states carried over to this mesh, and the stop load, which the
          coarse path finds and this mesh adjusts (secant steps) until its own stop statistic
          meets the Stop Rule. Off: every load step is solved on this mesh (on a smooth 100k-point
          sheet about 8 times slower; on 1M points the factorization alone needs over 6 GB). On
          noisy CT sheets the coarser meshes fail those checks; they are still used when they
          keep nearly all of the area (relaxed levels, which trace the load path but leave the stop
          to this mesh), and a level of up to 400,000 points whose V-cycle needs more than 50
          conjugate-gradient iterations near the equilibrium solves its remaining iterations with
          sparse factorizations (Documentation/Design/Stretch.md, "Multilevel solve" and "Linear
          solves").
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Inertial" label="Inertial Mode" command="SetInertial" number_of_elements="1"
        default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          Dynamic (lumped mass 1000 kg/m^3, implicit Euler over 0.01 s) instead of quasistatic
          load steps; default off. Only to show the paper's Fig. 3 (with inertia, identical
          polyps at different positions distort differently); not for fold removal. Needs
          Mechanism "End Pull (paper)".
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="TimestepValues" repeatable="1" information_only="1">
        <TimeStepsInformationHelper />
        <Documentation>
          The converged load steps as times t = k - K (0 = the final state, -K = the rest state).
        </Documentation>
      </DoubleVectorProperty>

      <PropertyGroup label="Material">
        <Property name="YoungsModulus" />
        <Property name="PoissonRatio" />
        <Property name="Thickness" />
        <Property name="BendingLength" />
      </PropertyGroup>
      <PropertyGroup label="Mechanism">
        <Property name="Mechanism" />
        <Property name="GrowthShare" />
        <Property name="MaximumFoldWidth" />
        <Property name="MaximumPolypDiameter" />
        <Property name="PolypMargin" />
        <Property name="PolypStiffnessFactor" />
      </PropertyGroup>
      <PropertyGroup label="Loading">
        <Property name="StretchAxis" />
        <Property name="EndBandWidth" />
        <Property name="LoadMode" />
        <Property name="EndForce" />
        <Property name="StretchRatio" />
        <Property name="NumberOfLoadSteps" />
      </PropertyGroup>
      <PropertyGroup label="Stop Rule">
        <Property name="AutomaticStop" />
        <Property name="StopStretch" />
        <Property name="StopPercentile" />
      </PropertyGroup>
      <PropertyGroup label="Solver">
        <Property name="Tolerance" />
        <Property name="MaximumIterations" />
        <Property name="SolverMaximumTriangleAngle" />
        <Property name="Multilevel" />
        <Property name="Inertial" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
