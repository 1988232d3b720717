<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="FoldMetrics" class="vtkFoldMetrics" label="Fold Metrics">
      <Documentation
        short_help="Curvature of a surface, and the height, curvature, widths and diameter of its folds and polyps (and the polyps' rim-plane width and height, geodesic diameter and area) before and after stretching (mm)."
        long_help="Measures a triangulated surface (Input, e.g. after stretching) and optionally the same surface before it (Reference: same points in the same order) as in the paper's section 3: per-point curvature from local polynomial fits, and per feature (fold or polyp) its height above a base surface fitted around it, maximum curvature, widths along and across the stretch axis and diameter, and per polyp its width and height in its own rim plane, geodesic diameter and surface area, before, after and change in percent. Lengths in mm, areas in mm^2, curvatures in 1/mm.">
        Features come from the Feature Source: "Label and Type Arrays" (default; an integer
        point array with 0 on the wall and one positive id per feature, default FeatureId,
        and a type array with 1 for folds and 2 for polyps, default FeatureType, as the
        phantoms write them); "Label Array Only" (real data: any integer point array, every
        nonzero point belongs to a feature, each distinct value is one feature, all of the
        Default Feature Type); "Automatic Detection" (detected on the Reference when connected,
        else on the Input, and written as DetectedFeatureId / DetectedFeatureType: on a
        flattened or stretched sheet folds are ridges across the axis, one per fold, with
        their CircumferentialFraction and IsFullRing, and polyps are caps at least Minimum
        Polyp Height above the fold or wall, see Sheet Detection; on other surfaces folds are
        ridge-like and polyps cap-like by shape index and curvedness thresholds); "Curvature
        Only" (no features). A label or type array missing on the Input is read from the
        Reference.
        From a ParaView selection: select the feature's points (e.g. Select Points On or
        Interactive Select Points), apply Extract Selection with Preserve Topology on (its
        output is the same surface with the 0/1 point array vtkInsidedness), apply Fold
        Metrics to it with Feature Source "Label Array Only", Label Array vtkInsidedness and
        the Default Feature Type of what was selected. Other integer arrays work the same way
        (a Calculator makes one when its Result Array Type is Int).
        Output 0 (Surface): the Input with point arrays MeanCurvature, GaussianCurvature
        (1/mm^2), MaxPrincipalCurvature, MinPrincipalCurvature, Curvedness (1/mm), ShapeIndex
        (Koenderink, -1 cup, -0.5 rut, 0 saddle, +0.5 ridge, +1 cap) of the Input, curvature
        positive where the surface bulges towards its normals (the triangles' counter-clockwise
        side); and HeightAboveBase (mm): each feature point's distance from its feature's
        base surface, positive on the side the feature bulges to, 0 on the wall.
        Output 1 (Features): one row per feature, ascending id: FeatureId, FeatureType,
        NumberOfPoints; for each measure HeightBefore_mm, HeightAfter_mm,
        HeightChange_percent (a polyp's height is its highest point above its base, a fold's
        its crest height along the fold, see Fold Height Percentile), and likewise
        MaxCurvature..._per_mm (largest convex principal
        curvature over the feature's interior: a fold's crest h (pi/w)^2, a polyp's cap 1/r),
        SupportedMaxCurvature..._per_mm (the largest convex curvature that two of those points
        joined by a mesh edge both reach: one point's fit alone does not decide it, which
        matters when a fit holds only a few points, edges not much shorter than the Curvature
        Radius),
        WidthAlongAxis..._mm and WidthAcrossAxis..._mm (extent of the feature along the
        stretch axis projected into the base plane, and across it), Diameter..._mm (largest
        distance between two feature points in the base plane: a polyp's base diameter, a
        fold's length); change = 100 (after - before) / |before| (NaN when before is 0).
        Without a Reference only the After columns (the Input's measures) are present.
        Polyps' intrinsic measures, taken on the polyp itself and not from its base surface
        (so unchanged when the base tilts, e.g. as a fold unrolls under a polyp on its side;
        NaN for folds), each Before, After and Change like the others: the rim is the polyp's
        points next to a point outside it, the rim plane their least-squares plane;
        RimPlaneWidth..._mm (extent of the polyp along the stretch axis projected into the rim
        plane), RimDiameter..._mm (the rim's mean diameter, 2 sqrt(mean squared distance of
        the rim points from their centroid in the plane): 2r for a round rim),
        RimPlaneHeight..._mm (the apex's distance from the rim plane; r for a hemisphere),
        GeodesicDiameter..._mm (twice the mean geodesic distance over the polyp's surface from
        the apex to the rim points: pi r for a hemisphere), PolypArea..._mm2 (area of the
        polyp's triangles: 2 pi r^2 for a hemisphere), and ApexPointId (the Input's point id of
        that apex, the polyp's own tip whatever the tilt of the wall under it; -1 for folds).
        With Automatic Detection on a sheet the table also has CircumferentialFraction (a
        fold's share of the circumference, NaN for polyps) and IsFullRing (1 full ring, 0
        partial fold, -1 polyp); its field data Detector says where the features came from
        (labels, sheet or shape index). The sheet detector's rules and figures, and what it
        cannot do: Documentation/Design/Metrics.md, "Sheet detection" (on the Colon CT
        Phantom's presets without labels every fold was found once and full and partial told
        apart, every polyp of 6 mm or more was found, and each fold's height change was within
        4.3 points of the value with labels on all 32 cases measured).
        CurvatureFromInterior is 1 when the maximum curvature came from interior points: no
        point of the wall, another feature or the mesh border lies within the curvature radius
        of them, neither in distance nor in edge hops (radius / median edge length), on both the
        Reference and the Input, so the same points count before and after a stretch (0: the
        feature is narrower than two curvature radii). MeasuredAcrossCut is 1 when the feature was measured on the sheet
        rolled across its cut (see Join Cut Edges).
        Base surface: a least-squares quadric (or plane) fitted to the surrounding points
        within Base Ring Width along the mesh (for a fold the wall; for a polyp the wall and
        any fold around it), so a feature is measured from its own surroundings even when
        the sheet moves or tilts; every number is unchanged by rigid motion (rotate the
        Stretch Axis with the surface).
        The surface must be triangles (vertex and line cells are ignored): apply Triangulate
        to quads, polygons or strips first. Errors (with empty outputs): empty inputs,
        non-triangle cells, a Reference with another number of points, a missing, non-integer
        or multi-component label or type array, a feature with fewer than 3 points or without
        wall around it, a stretch axis zero or normal to the surface.
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): the pieces of Input
        and Reference are gathered on the first process (a point shared by pieces kept once:
        by global point id when the pieces have them, else by identical coordinates), which
        measures the whole surfaces; the other processes' surface and table outputs are empty.
      </Documentation>
      <OutputPort name="Surface" index="0" />
      <OutputPort name="Features" index="1" />

      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1" optional="1" />
        <Documentation>
          The triangulated surface to measure (vtkPolyData, mm), e.g. the surface after
          stretching. Its point arrays provide the labels.
        </Documentation>
      </InputProperty>

      <InputProperty name="Reference" command="SetInputConnection" port_index="1" null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          Optional: the surface before stretching, with the same points in the same order as
          the Input (the stretch filter's input). When connected, each feature is also
          measured on it, and the table gets the Before and Change columns.
        </Documentation>
        <Hints>
          <Optional />
        </Hints>
      </InputProperty>

      <IntVectorProperty name="FeatureSource" label="Feature Source" command="SetFeatureSource"
        number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Label and Type Arrays" />
          <Entry value="1" text="Label Array Only" />
          <Entry value="2" text="Automatic Detection" />
          <Entry value="3" text="Curvature Only" />
        </EnumerationDomain>
        <Documentation>
          Where the folds and polyps come from. "Label and Type Arrays" (default): Label Array
          (0 wall, one positive id per feature) and Type Array (1 fold, 2 polyp). "Label Array
          Only": any integer point array, nonzero = feature, each distinct value one feature,
          all of the Default Feature Type (for a selection's vtkInsidedness). "Automatic
          Detection": by shape index and curvedness (the Detection properties). "Curvature
          Only": curvature arrays only, an empty table. With the default Label Array
          (FeatureId) on an Input that has no such array (no labels: a patient's lumen
          surface, a Sphere), only the curvature is computed and a warning says so; a Label
          Array you name that the Input does not have is an error.
        </Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="LabelArray" label="Label Array" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" default_values_delimiter=";" default_values="0;0;0;0;FeatureId">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array"
          data_type="VTK_CHAR VTK_SIGNED_CHAR VTK_UNSIGNED_CHAR VTK_SHORT VTK_UNSIGNED_SHORT VTK_INT VTK_UNSIGNED_INT VTK_LONG VTK_LONG_LONG VTK_UNSIGNED_LONG_LONG VTK_ID_TYPE">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          Integer point array of feature ids (default FeatureId): 0 on the wall, a positive id
          per feature (with Label Array Only, any nonzero value; e.g. vtkInsidedness from
          Extract Selection with Preserve Topology).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" values="0 1" />
          <!-- Keep the documented default (FeatureId / FeatureType) even when the input has not
               been updated yet (scripts), instead of the first array the domain lists. -->
          <NoDefault />
        </Hints>
      </StringVectorProperty>

      <StringVectorProperty name="TypeArray" label="Type Array" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" default_values_delimiter=";" default_values="1;0;0;0;FeatureType">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array"
          data_type="VTK_CHAR VTK_SIGNED_CHAR VTK_UNSIGNED_CHAR VTK_SHORT VTK_UNSIGNED_SHORT VTK_INT VTK_UNSIGNED_INT VTK_LONG VTK_LONG_LONG VTK_UNSIGNED_LONG_LONG VTK_ID_TYPE">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          Integer point array of feature types (default FeatureType): 1 fold, 2 polyp, the same
          for all points of a feature (its value on the wall is ignored).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="0" />
          <!-- Keep the documented default (FeatureId / FeatureType) even when the input has not
               been updated yet (scripts), instead of the first array the domain lists. -->
          <NoDefault />
        </Hints>
      </StringVectorProperty>

      <IntVectorProperty name="DefaultFeatureType" label="Default Feature Type" command="SetDefaultFeatureType"
        number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="1" text="Fold" />
          <Entry value="2" text="Polyp" />
        </EnumerationDomain>
        <Documentation>
          The type of every feature with Label Array Only (default Polyp). A fold is measured
          from the wall (label 0) around it; a polyp from the wall and any fold around it.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="1" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="CurvatureRadius" label="Curvature Radius" command="SetCurvatureRadius"
        number_of_elements="1" default_values="1.5">
        <DoubleRangeDomain name="range" min="0.1" max="20" />
        <Documentation>
          Radius in mm of the neighbourhood each point's curvature is fitted over (default
          1.5): a few mesh spacings. Larger smooths noise but biases curvature: about
          +0.17 (radius / r)^2 on a sphere of radius r for fit degrees 2 and 3 (2.5 % for a
          4 mm polyp at 1.5 mm); a feature narrower than two radii has no point whose fit sees
          only the feature (CurvatureFromInterior 0 in the table).
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="FitDegree" label="Fit Degree" command="SetFitDegree"
        number_of_elements="1" default_values="3" panel_visibility="advanced">
        <IntRangeDomain name="range" min="2" max="4" />
        <Documentation>
          Degree of the height polynomial fitted around each point (default 3; 2 is a quadric,
          4 also absorbs the quartic bias of spheres and sines but overshoots next to creases).
          Points on the mesh boundary use degree 2. A cubic needs 13 effective points, a quartic
          19 (the weights fall to zero at the radius: about 5/9 of the points within it count),
          otherwise a lower degree is fitted; so at a radius of two or three mesh spacings the
          fits are quadrics.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="StretchAxis" label="Stretch Axis" command="SetStretchAxis"
        number_of_elements="3" default_values="1 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Direction the surface is stretched in (default 1 0 0, the phantoms' x; any length).
          Widths are measured along it and across it in each feature's base plane. It must not
          be normal to the surface.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="BaseRingWidth" label="Base Ring Width" command="SetBaseRingWidth"
        number_of_elements="1" default_values="2" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.1" max="50" />
        <Documentation>
          Width in mm, along the mesh, of the ring of surrounding points each feature's base
          surface is fitted to (default 2).
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="BaseSurface" label="Base Surface" command="SetBaseSurface"
        number_of_elements="1" default_values="1" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Plane" />
          <Entry value="1" text="Quadric" />
        </EnumerationDomain>
        <Documentation>
          Model of the base surface fitted to the ring (default Quadric: a least-squares
          quadric height function, so a polyp on a fold's crest or side is measured from the
          fold). The quadric is used only when the ring surrounds the feature: along the
          stretch axis, across it and both diagonals the ring must reach beyond the feature on
          both ends by a quarter of the Base Ring Width. Otherwise (the two strips beside a
          fold that spans the whole sheet, a feature along the border) the base is fitted under
          each point to the ring within 4 Base Ring Widths across the axis, linear along the
          axis and quadratic across it: two strips cannot pin down a curvature across the gap
          between them, but they follow a sheet that bows across its width, as a stretched CT
          sheet does. Plane: one plane through the ring, for every feature.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="JoinCutEdges" label="Join Cut Edges" command="SetJoinCutEdges"
        number_of_elements="1" default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          On a sheet that Colon Flatten cut open (default off): the point array
          OriginalCoordinates gives each point's place on the tube, and the two copies of each
          cut vertex (mesh-boundary points with the same OriginalCoordinates, read from the
          Reference when connected, else from the Input) are one point. A feature that the cut
          divides into pieces on the sheet's two long edges (a polyp or a partial fold across
          the cut) is then measured whole, every measure of it, on the sheet rolled across its
          cut: the side of one edge translated onto the other, the new cut halfway across
          (MeasuredAcrossCut 1 in the table). Otherwise each piece is measured at the edge,
          its curvature fitted on one side only. Off by default: the stretch treats the cut
          as two free edges, which drift apart on a long CT sheet (millimetres), and a
          stretched sheet rolled across its cut then has steps there that read as relief
          (Documentation/Design/Metrics.md, "Features across the cut"). Without that array,
          or off, every feature is measured on the sheet as it is.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="FoldHeightPercentile" label="Fold Height Percentile"
        command="SetFoldHeightPercentile" number_of_elements="1" default_values="90"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="100" />
        <Documentation>
          A fold's height (percentile, default 90): the fold's points fall into columns 1 mm
          wide across the stretch axis (along the fold: around the circumference on a
          flattened colon), each column's crest is its highest point above the base, and the
          fold's height is this percentile of the crests. 100 is the fold's highest point. At
          90 a few columns that stand up cannot decide it: on a stretched sheet the membrane
          beside a rigid polyp at the sheet's cut stays up (on the Colon CT Phantom's
          Benchmark preset a full ring then measured 1.74 mm by its highest point where the
          rest of its crest stood at about 0.9 mm: -57 % instead of -77 %). With a Reference
          the columns are the Reference's, so each holds the same points before and after.
          Polyps keep their highest point.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FoldMinimumShapeIndex" label="Fold Minimum Shape Index"
        command="SetFoldMinimumShapeIndex" number_of_elements="1" default_values="0.375"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-1" max="1" />
        <Documentation>Detection: lowest shape index of a fold point (default 0.375; a ridge is 0.5).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FoldMaximumShapeIndex" label="Fold Maximum Shape Index"
        command="SetFoldMaximumShapeIndex" number_of_elements="1" default_values="0.8"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-1" max="1" />
        <Documentation>Detection: fold points have a shape index below this (default 0.8); it must exceed the minimum.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PolypMinimumShapeIndex" label="Polyp Minimum Shape Index"
        command="SetPolypMinimumShapeIndex" number_of_elements="1" default_values="0.8"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="-1" max="1" />
        <Documentation>Detection: lowest shape index of a polyp point (default 0.8; a cap is 1).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FoldMinimumCurvedness" label="Fold Minimum Curvedness"
        command="SetFoldMinimumCurvedness" number_of_elements="1" default_values="0.05"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Detection: curvedness sqrt((k1^2 + k2^2) / 2) in 1/mm that a fold must reach
          somewhere (default 0.05; a 5 mm high, 20 mm wide half-sine crest has about 0.087).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PolypMinimumCurvedness" label="Polyp Minimum Curvedness"
        command="SetPolypMinimumCurvedness" number_of_elements="1" default_values="0.15"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Detection: curvedness in 1/mm that a polyp must reach somewhere (default 0.15; a cap
          of radius r has 1/r, so polyps up to about 13 mm in diameter).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="GrowFraction" label="Grow Fraction"
        command="SetGrowFraction" number_of_elements="1" default_values="0.5"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.01" max="1" />
        <Documentation>
          Detection hysteresis: a feature grows over connected like-shaped points whose
          curvedness is at least this fraction of its class's minimum (default 0.5).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FoldDilation" label="Fold Dilation"
        command="SetFoldDilation" number_of_elements="1" default_values="0"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="50" />
        <Documentation>
          Detection: distance in mm along the mesh each detected fold is grown into the wall
          (default 0). Curvature fades towards a fold's foot, so a detected fold is its crest
          region and its height is underestimated; about a quarter of the fold width (5 mm
          for a 20 mm wide fold) makes it whole.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="PolypDilation" label="Polyp Dilation"
        command="SetPolypDilation" number_of_elements="1" default_values="0"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="50" />
        <Documentation>
          Detection: distance in mm each detected polyp is grown into the wall (default 0;
          a polyp's rim is a concave crease, so little or none is needed).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="MinimumFoldPoints" label="Minimum Fold Points"
        command="SetMinimumFoldPoints" number_of_elements="1" default_values="50"
        panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="100000" />
        <Documentation>Detection: smaller fold-like regions are ignored (points; default 50).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="MinimumPolypPoints" label="Minimum Polyp Points"
        command="SetMinimumPolypPoints" number_of_elements="1" default_values="10"
        panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="100000" />
        <Documentation>Detection: smaller cap-like regions are ignored (points; default 10).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="FeaturesBulgeAgainstNormals" label="Features Bulge Against Normals"
        command="SetFeaturesBulgeAgainstNormals" number_of_elements="1" default_values="0"
        panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          Detection: on when the surface normals point away from the side folds and polyps
          protrude to (e.g. normals out of the lumen); it negates the shape index. Default off
          (normals into the lumen, as the phantoms and Colon Lumen Surface make them).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </IntVectorProperty>
      <IntVectorProperty name="SheetDetection" label="Sheet Detection"
        command="SetSheetDetection" number_of_elements="1" default_values="1"
        panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          Detection on a flattened or stretched sheet (default on): when the surface detected
          on (the Reference when connected) is a sheet, that is its normals share one side
          across the Stretch Axis and its height extent is under half its length and width,
          folds are found as ridges across the axis and polyps as caps on the sheet read as a
          height field (Documentation/Design/Metrics.md, "Sheet detection"), one detected fold
          per fold with its CircumferentialFraction and IsFullRing in the table. On any other
          surface (a lumen surface, a sphere) or with this off, the shape-index thresholds
          below label the features. The table's field data Detector says which ran.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaximumFoldWidth" label="Maximum Fold Width"
        command="SetMaximumFoldWidth" number_of_elements="1" default_values="25"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.1" max="500" />
        <Documentation>
          Sheet detection: the widest fold along the axis in mm (default 25): the base under
          the folds is the sheet's grey opening along the axis over this window. Must be
          positive.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MinimumFoldHeight" label="Minimum Fold Height"
        command="SetMinimumFoldHeight" number_of_elements="1" default_values="1.5"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.01" max="100" />
        <Documentation>
          Sheet detection: a ridge across the axis is a fold when its crest stands at least
          this many mm above the wall (default 1.5; its footprint is where it stands 0.5 mm
          or more). Must be positive.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FullRingFraction" label="Full Ring Fraction"
        command="SetFullRingFraction" number_of_elements="1" default_values="0.85"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.01" max="1" />
        <Documentation>
          Sheet detection: a fold that covers at least this share of the circumference is a
          full ring (IsFullRing 1), a shorter one partial (0); in (0, 1], default 0.85.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MinimumPolypHeight" label="Minimum Polyp Height"
        command="SetMinimumPolypHeight" number_of_elements="1" default_values="1.5"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.01" max="100" />
        <Documentation>
          Sheet detection: a cap is a polyp when it stands at least this many mm above the
          fold or wall under it (default 1.5). Must be positive.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaximumPolypDiameter" label="Maximum Polyp Diameter"
        command="SetMaximumPolypDiameter" number_of_elements="1" default_values="12"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.1" max="200" />
        <Documentation>
          Sheet detection: the largest polyp in mm (default 12): the window of the domes and
          compact bumps and of the opening around the circumference that finds polyps on a
          fold's flank, and the largest sphere fitted to a cap or to a polyp's region (0.75 of
          it as radius; a polyp's region reaches 1 mm beyond its sphere). Must be positive.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="FeatureSource" value="2" />
        </Hints>
      </DoubleVectorProperty>

      <PropertyGroup label="Features">
        <Property name="FeatureSource" />
        <Property name="LabelArray" />
        <Property name="TypeArray" />
        <Property name="DefaultFeatureType" />
      </PropertyGroup>
      <PropertyGroup label="Measurement">
        <Property name="CurvatureRadius" />
        <Property name="FitDegree" />
        <Property name="StretchAxis" />
        <Property name="BaseRingWidth" />
        <Property name="BaseSurface" />
        <Property name="FoldHeightPercentile" />
        <Property name="JoinCutEdges" />
      </PropertyGroup>
      <PropertyGroup label="Automatic Detection">
        <Property name="FoldMinimumShapeIndex" />
        <Property name="FoldMaximumShapeIndex" />
        <Property name="PolypMinimumShapeIndex" />
        <Property name="FoldMinimumCurvedness" />
        <Property name="PolypMinimumCurvedness" />
        <Property name="GrowFraction" />
        <Property name="FoldDilation" />
        <Property name="PolypDilation" />
        <Property name="MinimumFoldPoints" />
        <Property name="MinimumPolypPoints" />
        <Property name="FeaturesBulgeAgainstNormals" />
        <Property name="SheetDetection" />
        <Property name="MaximumFoldWidth" />
        <Property name="MinimumFoldHeight" />
        <Property name="FullRingFraction" />
        <Property name="MinimumPolypHeight" />
        <Property name="MaximumPolypDiameter" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
        <View type="SpreadSheetView" port="1" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
