<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="SheetDistortion" class="vtkSheetDistortion" label="Sheet Distortion">
      <Documentation
        short_help="How much a flattened or stretched sheet distorts the 3-D lumen surface: area ratio and angle distortion per triangle and per point, and their summary."
        long_help="Measures the map from the 3-D lumen surface (each sheet point's OriginalCoordinates, as Colon Flatten writes them and Quasistatic Stretch keeps them) to the sheet, triangle by triangle, in the two triangles' own planes.">
        Each 3-D triangle (its corners' OriginalCoordinates, mm) maps affinely onto the sheet
        triangle with the same corners; s1 >= s2 are the singular values of that map's 2x2
        Jacobian in the two triangles' planes. Cell arrays: AreaRatio = s1 s2 (sheet area over
        3-D area: 1 kept, below 1 compressed, above 1 expanded), AngleDistortion = s1 / s2
        (at least 1; 1 keeps angles), ConformalEnergy = (s1/s2 + s2/s1) / 2 (the MIPS energy),
        DegenerateTriangle (1 where the 3-D triangle has no area: left out of the summary, it
        shows its corners' averages). Point arrays AreaRatio and AngleDistortion: the
        3-D-area-weighted mean over each point's triangles. Field data: AreaRatioMinimum,
        Percentile5, Median, Percentile95, Maximum, Mean and the same for AngleDistortion
        (quantiles and mean weighted by 3-D area, i.e. fractions of the colon wall),
        AreaRatioOutsideFraction (fraction of the wall's area whose ratio lies outside [Lower
        Area Ratio, Upper Area Ratio]), AngleDistortionAboveFraction (above Upper Angle
        Distortion), DistortionSurfaceArea and DistortionSheetArea (mm^2),
        DistortionDegenerateTriangles, DistortionCollapsedTriangles (zero area on the sheet:
        AreaRatio 0, AngleDistortion 1e6).
        On a stretched sheet the reference is still the 3-D surface, so the values are those of
        flatten and stretch together; apply it to the flattened sheet too to tell them apart.
        Orientation is ignored (each triangle in its own plane): Colon Flatten's FoldedOver
        flags the triangles the sheet mirrors.
        Errors (empty output): no or empty input, no three-component OriginalCoordinates, cells
        that are not triangles (apply Triangulate), non-finite coordinates, every triangle
        without area. A parallel run measures the gathered sheet on the first process.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>A flattened or stretched sheet with the point array OriginalCoordinates (Colon Flatten, Quasistatic Stretch).</Documentation>
      </InputProperty>

      <DoubleVectorProperty name="LowerAreaRatio" label="Lower Area Ratio" command="SetLowerAreaRatio"
        number_of_elements="1" default_values="0.8">
        <DoubleRangeDomain name="range" min="0.01" max="1" />
        <Documentation>
          Area ratios (sheet over 3-D area, no unit) below this count as distorted in
          AreaRatioOutsideFraction (default 0.8: a fifth less area).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="UpperAreaRatio" label="Upper Area Ratio" command="SetUpperAreaRatio"
        number_of_elements="1" default_values="1.25">
        <DoubleRangeDomain name="range" min="1" max="100" />
        <Documentation>
          Area ratios above this count as distorted in AreaRatioOutsideFraction (default 1.25:
          a quarter more area).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="UpperAngleDistortion" label="Upper Angle Distortion"
        command="SetUpperAngleDistortion" number_of_elements="1" default_values="1.25"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="1" max="100" />
        <Documentation>
          Angle distortions (s1 / s2, no unit) above this count into
          AngleDistortionAboveFraction (default 1.25).
        </Documentation>
      </DoubleVectorProperty>

      <PropertyGroup label="Summary Bounds">
        <Property name="LowerAreaRatio" />
        <Property name="UpperAreaRatio" />
        <Property name="UpperAngleDistortion" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
