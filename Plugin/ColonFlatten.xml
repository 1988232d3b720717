<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="ColonFlatten" class="vtkColonFlatten" label="Colon Flatten">
      <Documentation
        short_help="Cuts the colon's lumen surface open along its centerline and lays it out as a sheet: x = arc length, y = around the circumference, z = height towards the lumen's centre."
        long_help="Unrolls the lumen surface around its centerline into a sheet in 3-D: x = arc length along the centerline (mm), y = angle from the cut times the reference radius (mm), z = reference radius minus the distance from the centerline (mm), so folds and polyps stand up from the sheet. Triangles across the cut are split, every vertex maps once, every input point array is carried, and ArcLength, Angle, Radius and OriginalCoordinates map the sheet back to the colon.">
        Inputs: Input, the lumen surface (vtkPolyData of triangles, open where the colon
        segment ends, e.g. Colon Lumen Surface); Centerline, one polyline along the lumen's
        centre in the same coordinates (e.g. Colon Centerline). The centerline's ArcLength
        (mm) and frame Tangent, Normal, Binormal are used when present; without a frame a
        rotation-minimizing frame is computed, without ArcLength the chord length.
        Each vertex P gets tube coordinates: s, the arc length of the centerline point whose
        normal plane holds P (frames interpolated along the segments, so s varies
        continuously), rho, its distance from that point, and theta, its angle from Normal
        towards Binormal. The sheet: x = s, y = phi R_ref, z = R_ref - rho, with
        phi = theta - Cut Angle in [0, 2 pi) and R_ref the reference radius: the sheet is
        2 pi R_ref wide, the plain wall lies near z = 0 and folds and polyps stand up (+z).
        The x axis is the stretch axis of the next stage. Triangles across the cut are split
        at it (new vertices stored at y = 0 and at y = 2 pi R_ref), so the sheet has two
        clean long edges and no triangle spans its width; every input vertex appears exactly
        once (twice only if it lies exactly on the cut), the input's vertices first and in
        order, then the cut vertices - until Trim Ends (on by default) cuts off the ragged
        ends.
        Trim Ends: where the surface's open ends cross the centerline's normal planes
        obliquely (a colon leaving the CT volume through its faces), part of the
        circumference is missing near the sheet's ends, which a stretch would pull at one
        corner only. The trim keeps the arc-length range over which the full circumference
        is present (from the first end's farthest point to the last end's nearest one, the
        ends being the sheet's boundary off its two long edges), less Trim Margin at each end:
        the triangles whose three corners lie in it and the points they use, in order, with
        all their point and cell arrays (as a Threshold on ArcLength with All Scalars on,
        then Extract Surface). The field data TrimStart and TrimEnd (mm) give the range
        kept.
        Bends: two normal planes of the centerline a segment apart meet at a distance of
        |segment| / |change of the unit tangent| from it; where the surface reaches that far
        the map is not one-to-one and the sheet folds over (the under- and over-sampling at
        sharp bends). The sweep ratio rho_max |change of tangent| / |segment| of every
        segment (rho_max the surface's largest distance there) is measured; where it exceeds
        0.8 (a kink in a computed centerline, or a bend tighter than the lumen is wide) the
        tangents around it are averaged with their neighbours, which leaves circular arcs and
        straight stretches unchanged, until it does not: those planes tilt by a few degrees
        and the sheet stays one-to-one. The centerline's points and ArcLength are kept.
        Point arrays: every point array of the surface - floating-point ones interpolated
        on the cut edges, integer ones (labels such as FeatureId, FeatureType) copied from
        the nearer end, never interpolated; the input's Normals travel as an ordinary array
        (3-D normals) - plus ArcLength (s, mm), Angle (phi, radians from the cut, 0 to
        2 pi), Radius (rho, mm), OriginalCoordinates (the vertex's 3-D position on the
        colon, mm), AxialStretch and CircumferentialStretch (unitless, see below) and
        LumenPointId (the id of the surface point the vertex came from, the nearer end of a
        cut edge: it relates a selection on the sheet to the Lumen Surface, see Map To
        Colon), which replace input arrays of the same names. Input cell arrays are not carried; the sheet
        has the cell arrays FoldedOver and Overhang (0 or 1, see below).
        Distortion: a tube bent along its axis is curved in two directions and cannot be laid
        flat without stretching. With x = arc length, a length along the centerline's
        direction on the colon appears in the sheet multiplied by AxialStretch =
        1 / (1 - kappa rho cos(angle from the bend's centre)) for centerline curvature kappa:
        above 1 on the inner side of a bend, below 1 on its outer side, 1 on a straight colon.
        Lengths around it are multiplied by CircumferentialStretch = R_ref / rho. A polyp's
        size along x in the sheet is therefore its true size times AxialStretch there;
        dividing x offsets about the polyp by AxialStretch recovers it (within 2.5 % on the
        Colon CT Phantom's presets).
        Fold-over and overhang are different things, both counted. A sheet triangle is FOLDED
        OVER when the map reverses it: its normal in the sheet points against the surface's
        normal carried into the sheet through the map's Jacobian (J^-T n), or the normal planes
        of the centerline between its corners cross before they reach it. That is a
        non-injective map (at sharp bends or kinks, or where the centerline leaves the lumen);
        it should be zero. A triangle OVERHANGS when it is a faithful image but the sheet is not
        a height field over (x, y) there (its (x, y) orientation is opposite to the plain
        wall's): a polyp, a ball centred on the wall, has flanks at right angles to the wall
        that curve back over their base as seen along the wall's normals, which converge
        inside the lumen, so polyp rims overhang in any radial mapping. An INVERTED SLIVER is a
        needle triangle (as isosurfacing makes a few) that turns over between the straight
        chords of its curved image, thinner than the map's bending over it; it is not a
        fold-over of the map and is counted apart.
        Field data: FoldedTriangles, OverhangingTriangles, InvertedSlivers,
        DegenerateTriangles (zero sheet area), RegularisedCenterlineSamples (planes tilted),
        MaximumPlaneTilt (deg), SweepRatio and SweepRatioUsed (largest, of the given and of
        the tilted planes; the map folds at 1), CutTriangles, CutVertices,
        DuplicatedVertices, BoundaryLoops, ReferenceRadius (mm), SheetWidth (mm), AreaRatio
        and EdgeLengthRatio (sheet / 3-D, with Mean, StandardDeviation, Minimum, Maximum,
        Median, Percentile5, Percentile95): these describe the whole map, before the trim.
        Errors (with an empty output): an empty surface or centerline, cells that are not
        triangles (apply Triangulate first), a centerline with fewer than two points,
        repeated points or several separate polylines, a closed surface (a sphere, capped
        ends), a surface that is not a tube around the centerline (a flat sheet, or a
        centerline far from or outside the surface); with Trim Ends, less than 10 mm of
        full circumference between the sheet's ends (after Trim Margin) or not two open ends
        (lower Trim Margin or turn Trim Ends off).
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): the pieces of the
        surface and of the centerline are gathered on the first process (a point shared by
        pieces kept once: by global point id when the pieces have them, else by identical
        coordinates), which flattens the whole surface; the other processes' outputs are empty.
      </Documentation>

      <InputProperty name="Input" port_index="0" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          The colon's lumen surface: vtkPolyData of triangles (e.g. Colon Lumen Surface), open
          at both ends of the segment.
        </Documentation>
      </InputProperty>

      <InputProperty name="Centerline" port_index="1" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>
          The lumen's centerline: one polyline (vtkPolyData, e.g. Colon Centerline applied to
          the CT volume) in the surface's coordinates, with ArcLength (mm) and optionally the
          frame Tangent, Normal, Binormal.
        </Documentation>
      </InputProperty>

      <DoubleVectorProperty name="CutAngle" label="Cut Angle" command="SetCutAngle"
        number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="-360" max="360" />
        <Documentation>
          Where the tube is cut open: the angle around the centerline, from the centerline
          frame's Normal towards its Binormal, in degrees (default 0). The cut becomes the
          sheet's two long edges (y = 0 and y = width); put it away from the features of
          interest.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="UseReferenceRadius" label="Use Reference Radius"
        command="SetUseReferenceRadius" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Off (default): the reference radius is automatic, the median distance of the
          surface's vertices from the centerline (the typical lumen radius). On: Reference
          Radius.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="ReferenceRadius" label="Reference Radius"
        command="SetReferenceRadius" number_of_elements="1" default_values="10">
        <DoubleRangeDomain name="range" min="0.01" max="10000" />
        <Documentation>
          The radius, mm (default 10), at which the circumference is laid out without
          stretching (the sheet is 2 pi times it wide) and where z = 0; used with Use
          Reference Radius.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="UseReferenceRadius" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="CircumferentialMap" label="Circumferential Map"
        command="SetCircumferentialMap" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Radial" />
          <Entry value="1" text="Local Frame" />
        </EnumerationDomain>
        <Documentation>
          How the circumference is laid out across the sheet. Radial (default) or Local Frame.
          Local Frame: on and
          around each cap (a polyp-like bump, found without labels: a highest point that drops
          by at least 1 mm in every direction within Frame Radius), the position across the
          sheet is the arc length at the point's own distance from the centerline, measured
          from the cap's apex, so a polyp keeps its 3-D width also where it stands high on a
          fold. Everywhere else, and on the plain wall and full-ring folds, it is Radial. Radial
          (the paper's, default): y = angle times the reference radius; it widens everything above the
          wall by the reference radius over its distance from the centerline, so a polyp high
          on a fold comes out as a mushroom whose rim overhangs. Heights are the same in both,
          and so are the sheet's width and length. Field data LocalFrameCaps: the caps found;
          point array FrameOffset: angle minus reference angle, rad.
          Documentation/Design/Flatten.md.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="FrameRadius" label="Frame Radius" command="SetFrameRadius"
        number_of_elements="1" default_values="6" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.1" max="1000" />
        <Documentation>
          Local Frame only: the radius, mm (default 6, about a polyp's diameter), of the cap
          test around an apex; the apex's angle holds within 1.4 times it and is blended out
          to 2 times it. It must be positive and at most 1000 mm.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="CircumferentialMap" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="TrimEnds" label="Trim Ends" command="SetTrimEnds"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          On (default): the sheet's ragged ends are cut off, so that it keeps only the
          arc-length range over which the full circumference is present, less Trim Margin at
          each end (whole triangles, every point with all its arrays; field data TrimStart
          and TrimEnd, mm). This is what Quasistatic Stretch needs: its end bands then clamp
          the whole width. Off: the whole sheet, every input vertex included.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="TrimMargin" label="Trim Margin" command="SetTrimMargin"
        number_of_elements="1" default_values="1" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1000" />
        <Documentation>
          Extra length, mm (default 1), cut off each end beyond where the full circumference
          begins, with Trim Ends; the kept range must stay at least 10 mm long.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="TrimEnds" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="Segment" label="Segment" command="SetSegment"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1" />
        <Documentation>
          For inputs with colon segments (the cell array SegmentId, from Colon Lumen Surface
          and Colon Centerline with Segments All colon segments): -1 (default) flattens every
          segment on its own and lays the sheets one after the other along x, each at its
          segment's start along the colon (the centerline's SegmentStart), with the point and
          cell array SegmentId; k flattens segment k alone (x its own arc length), the input
          Quasistatic Stretch needs, since it clamps the two ends of one sheet. A segment's
          end that closes over its line (a collapse) is opened where the lumen's radius is a
          tenth of its typical one, else a quarter, else half, as deep as the tube can then be
          cut (field data ClosedEndFraction; with -1, SegmentClosedEndFraction; 0: no end was
          closed). LumenPointId refers to the whole input surface. Inputs without SegmentId
          are one tube (Segment must then be -1).
        </Documentation>
      </IntVectorProperty>

      <PropertyGroup label="Cut">
        <Property name="CutAngle" />
      </PropertyGroup>
      <PropertyGroup label="Reference Radius">
        <Property name="UseReferenceRadius" />
        <Property name="ReferenceRadius" />
      </PropertyGroup>
      <PropertyGroup label="Circumferential Map">
        <Property name="CircumferentialMap" />
        <Property name="FrameRadius" />
      </PropertyGroup>
      <PropertyGroup label="Trim Ends">
        <Property name="TrimEnds" />
        <Property name="TrimMargin" />
      </PropertyGroup>
      <PropertyGroup label="Colon Segments">
        <Property name="Segment" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
