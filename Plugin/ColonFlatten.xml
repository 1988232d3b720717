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
        continuously and the sheet does not fold over inside sharp bends), rho, its distance
        from that point, and theta, its angle from Normal towards Binormal. The sheet:
        x = s, y = phi R_ref, z = R_ref - rho, with phi = theta - Cut Angle in [0, 2 pi) and
        R_ref the reference radius: the sheet is 2 pi R_ref wide, the plain wall lies near
        z = 0 and folds and polyps stand up (+z). The x axis is the stretch axis of the next
        stage. Triangles across the cut are split at it (new vertices stored at y = 0 and at
        y = 2 pi R_ref), so the sheet has two clean long edges and no triangle spans its
        width; every input vertex appears exactly once (twice only if it lies exactly on
        the cut), the input's vertices first and in order, then the cut vertices.
        Point arrays: every point array of the surface - floating-point ones interpolated
        on the cut edges, integer ones (labels such as FeatureId, FeatureType) copied from
        the nearer end, never interpolated; the input's Normals travel as an ordinary array
        (3-D normals) - plus ArcLength (s, mm), Angle (phi, radians from the cut, 0 to
        2 pi), Radius (rho, mm) and OriginalCoordinates (the vertex's 3-D position on the
        colon, mm), which replace input arrays of the same names. Cell arrays are not
        carried. Field data: FlippedTriangles, DegenerateTriangles, CutTriangles,
        CutVertices, DuplicatedVertices, BoundaryLoops, ReferenceRadius (mm), SheetWidth
        (mm), AreaRatio and EdgeLengthRatio (sheet / 3-D, with Mean, StandardDeviation,
        Minimum, Maximum, Median, Percentile5, Percentile95). A sheet triangle is flipped
        (folded over) where the wall overhangs as seen from the centerline - the flanks of
        a polyp, a ball on the wall, lean over the radial direction, so a polyp's rim gives
        a few - or where the centerline leaves the lumen; bends of the centerline give
        none, down to a bend radius of twice the lumen radius.
        Errors (with an empty output): an empty surface or centerline, cells that are not
        triangles (apply Triangulate first), a centerline with fewer than two points,
        repeated points or several separate polylines, a closed surface (a sphere, capped
        ends), a surface that is not a tube around the centerline (a flat sheet, or a
        centerline far from or outside the surface).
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

      <PropertyGroup label="Cut">
        <Property name="CutAngle" />
      </PropertyGroup>
      <PropertyGroup label="Reference Radius">
        <Property name="UseReferenceRadius" />
        <Property name="ReferenceRadius" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
