<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="ColonCenterline" class="vtkColonCenterline" label="Colon Centerline">
      <Documentation
        short_help="Centerline of the colon lumen from the CT volume: one polyline at uniform arc length with ArcLength, Radius and a rotation-minimizing frame."
        long_help="Computes the central path of the colon lumen from end to end of the segment, from the CT volume (not the surface): a minimal path through the lumen's distance map that keeps to the middle where haustral folds indent the lumen, smoothed and recentred, resampled every Sample Spacing mm, with the point arrays ArcLength (mm), Radius (mm, distance to the wall), and a non-twisting rotation-minimizing frame Tangent, Normal, Binormal. Lengths in mm.">
        Input: the CT VOLUME (vtkImageData with a one-component point array in Hounsfield
        units, any scalar type, spacing and origin), the same input as Colon Lumen Surface -
        not the lumen surface.
        The lumen is the face-connected air (below Iso Value) component holding Seed Point
        (Use Seed Point), else the one holding Start Point (Use End Points), else the largest
        air component touching none of the 12 edges of the volume's box (air outside the
        body fills the box's corners and reaches its edges; a colon segment only crosses its
        faces). An exact Euclidean distance map of the lumen (anisotropic spacing) drives a
        minimal path (Dijkstra on the 26-neighbourhood) whose cost grows steeply towards the
        wall. The end points are Start Point and End Point (Use End Points) or found
        automatically: where the lumen leaves the volume through its faces, or for a closed
        end the geodesically farthest point moved back into the wide lumen. The path is
        smoothed (local quadratic regression), recentred (each sample moves to the centre of
        a robust circle fitted to the wall in its normal plane; folds and polyps, which
        indent only part of the circumference, are rejected as outliers; within one lumen
        radius of each end, where the lumen may leave the volume obliquely or end on a fold's
        flank, the samples take the axis of a surface of revolution fitted in 3-D to the wall
        over the last two radii instead, so neither cut-off circles nor tilted planes bias
        the ends), smoothed again over half a lumen radius (so the line's curvature follows
        the lumen's and its normal planes do not cross inside it, which would fold a
        flattened sheet over) and resampled.
        With automatic end points the line starts at its lower end in world z (for an axial
        CT in patient coordinates the inferior end), so ArcLength is reproducible; user end
        points keep their order, from Start Point to End Point.
        Output: one polyline (vtkPolyData) with ArcLength (mm from the start), Radius (mm,
        distance to the nearest wall point), Tangent, Normal and Binormal (the
        rotation-minimizing frame, double-reflection method: it does not twist; angles
        around the centerline, e.g. Colon Flatten's Cut Angle, are measured from Normal
        towards Binormal). Field data EndPointMethod: user, faces, faces+farthest or
        farthest.
        Errors (with an empty output): input not a volume (e.g. the lumen surface), no or a
        multi-component array, a volume too small, no air or no wall at Iso Value, no lumen
        component, a seed or end point outside the volume or in tissue, end points not
        connected through the lumen, a lumen too short.
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): the lumen and its
        distance map are properties of the whole volume, so the first process asks its input
        for the whole volume (the others ask for none of it: image readers and the Colon CT
        Phantom then read or make it once) and computes the whole line; the other processes'
        outputs are empty.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1" />
        <Documentation>
          The CT volume (vtkImageData) with a point array in Hounsfield units - not the lumen
          surface.
        </Documentation>
      </InputProperty>

      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The one-component point array of Hounsfield units (e.g. HU).</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="IsoValue" label="Iso Value" command="SetIsoValue"
        number_of_elements="1" default_values="-500">
        <DoubleRangeDomain name="range" min="-1100" max="4100" />
        <Documentation>
          The air-mucosa boundary in the array's units, HU (default -500, the same as Colon
          Lumen Surface's, so the line is centred in that surface). Voxels below it are the
          lumen's air. For data stored with an offset (e.g. unsigned HU + 1024) shift it by
          the same offset.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="TaggedFluid" label="Tagged Fluid" command="SetTaggedFluid"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Off (default): the lumen is the air below Iso Value. On: the lumen is also the tagged
          residual fluid connected to air (voxels at or above Tagged Fluid Threshold,
          face-connected to voxels within 3 voxels of air), the partial-volume band of the
          air-fluid level between them (at most 3 voxels along an axis), and the pieces of
          tissue inside the lumen (a rectal catheter), as Colon Lumen Surface's Tagged Fluid and
          Fill Lumen Islands make its surface: the line is centred in the lumen under the fluid
          too. Use the same setting as the Colon Lumen Surface the line is used with.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="TaggedFluidThreshold" label="Tagged Fluid Threshold"
        command="SetTaggedFluidThreshold" number_of_elements="1" default_values="200">
        <DoubleRangeDomain name="range" min="-500" max="2000" />
        <Documentation>
          HU at and above which a voxel is tagged fluid (default 200; tagged fluid is about 450
          to 950 HU, soft tissue about +40). Must be above Iso Value. Only with Tagged Fluid on.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="TaggedFluid" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="UseEndPoints" label="Use End Points" command="SetUseEndPoints"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Off (default): the end points are found automatically (where the lumen leaves the
          volume, or the far ends of a closed lumen) and the line starts at the lower one in
          world z. On: the line runs from Start Point to End Point.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="StartPoint" label="Start Point" command="SetStartPoint"
        number_of_elements="3" default_values="0 0 0">
        <BoundsDomain name="range" mode="normal" default_mode="min">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </BoundsDomain>
        <Documentation>
          First end of the line, world coordinates (mm), used with Use End Points. It must lie
          in the lumen's air (its nearest lumen voxel within two voxels). In the GUI it can be
          dragged with its handle widget.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="EndPoint" label="End Point" command="SetEndPoint"
        number_of_elements="3" default_values="0 0 0">
        <BoundsDomain name="range" mode="normal" default_mode="max">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </BoundsDomain>
        <Documentation>
          Last end of the line, world coordinates (mm), used with Use End Points; it must be
          connected to Start Point through the lumen's air.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="UseSeedPoint" label="Use Seed Point" command="SetUseSeedPoint"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          On: the lumen is the air component holding Seed Point. Off (default): the component
          holding Start Point (with Use End Points), else the largest air component touching
          none of the volume box's edges.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="SeedPoint" label="Seed Point" command="SetSeedPoint"
        number_of_elements="3" default_values="0 0 0">
        <BoundsDomain name="range" mode="normal" default_mode="mid">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </BoundsDomain>
        <Documentation>
          A point in the colon's air, world coordinates (mm), used with Use Seed Point. It must
          lie inside the volume, in air (below Iso Value).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SampleSpacing" label="Sample Spacing" command="SetSampleSpacing"
        number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0.01" max="100" />
        <Documentation>
          Distance between the output points along the line, mm (default 1; adjusted down
          slightly so the last point is the end point).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SmoothingSigma" label="Smoothing Sigma" command="SetSmoothingSigma"
        number_of_elements="1" default_values="0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1000" />
        <Documentation>
          Gaussian width of the local quadratic regression that smooths the minimal path, mm
          (default 0: automatic, the larger of 2 voxels and a quarter of the median lumen
          radius). Larger values smooth more; unlike plain averaging this does not pull the
          line towards the inside of bends. (With Recenter, the recentred line is smoothed the
          same way over half the median lumen radius.)
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Recenter" command="SetRecenter" number_of_elements="1"
        default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          On (default): move each sample to the centre of a robust circle fitted to the wall
          in its normal plane (folds and polyps rejected as outliers). Off: the smoothed
          minimal path only (less centred in folds and bends).
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="InitialNormal" label="Initial Normal" command="SetInitialNormal"
        number_of_elements="3" default_values="0 0 0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Direction of the frame's first Normal, projected normal to the first tangent
          (default 0 0 0: an arbitrary perpendicular, the coordinate axis least aligned with
          the tangent). Colon Flatten measures its Cut Angle from Normal, so this fixes where
          the sheet is cut open. Unitless direction in world coordinates.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Segments" label="Segments" command="SetSegments"
        number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Largest" />
          <Entry value="1" text="All colon segments" />
        </EnumerationDomain>
        <Documentation>
          Largest (default): one line through one air component (the seed's, the start
          point's, or the largest one touching no edge of the volume's box). All colon
          segments: a line through every air component that is a colon segment by the rules
          of Colon Lumen Surface (touching no edge of the box, at least Minimum Segment Volume,
          at least Minimum Segment Length along its axis, a radius between Minimum and Maximum
          Segment Radius), ordered along the colon like the surface's segments (the same
          SegmentId); Use Seed Point and Use End Points are then ignored. Each line starts at
          its end facing the previous segment (the first at its end lowest in world z) and
          carries its own ArcLength; point and cell array SegmentId. Field data, the coverage:
          SegmentLength (mm per segment), SegmentStart (mm along the colon, with the gaps
          before it), GapLength (mm, the straight distance from one line's end to the next
          one's start), CoveredLength (mm, the sum of the segment lengths). A volume with no
          colon segment is an error listing every air component and the rule that excluded it.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="MinimumSegmentVolume" label="Minimum Segment Volume"
        command="SetMinimumSegmentVolume" number_of_elements="1" default_values="2"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Segments All: the smallest colon segment, in ml (default 2), as in Colon Lumen Surface.</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MinimumSegmentLength" label="Minimum Segment Length"
        command="SetMinimumSegmentLength" number_of_elements="1" default_values="20"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Segments All: the shortest colon segment along its own axis, in mm (default 20).</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MinimumSegmentRadius" label="Minimum Segment Radius"
        command="SetMinimumSegmentRadius" number_of_elements="1" default_values="7"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Segments All: the thinnest colon segment, in mm (default 7; the radius of the cylinder of its volume and axis length).</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MaximumSegmentRadius" label="Maximum Segment Radius"
        command="SetMaximumSegmentRadius" number_of_elements="1" default_values="40"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Segments All: the widest colon segment, in mm (default 40).</Documentation>
      </DoubleVectorProperty>

      <PropertyGroup label="Lumen">
        <Property name="SelectInputScalars" />
        <Property name="IsoValue" />
        <Property name="TaggedFluid" />
        <Property name="TaggedFluidThreshold" />
        <Property name="Segments" />
        <Property name="UseSeedPoint" />
      </PropertyGroup>
      <PropertyGroup label="Colon Segment Rules">
        <Property name="MinimumSegmentVolume" />
        <Property name="MinimumSegmentLength" />
        <Property name="MinimumSegmentRadius" />
        <Property name="MaximumSegmentRadius" />
      </PropertyGroup>
      <PropertyGroup label="Seed Point" panel_widget="InteractiveHandle">
        <Property function="WorldPosition" name="SeedPoint" />
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
            property="UseSeedPoint" value="1" />
        </Hints>
      </PropertyGroup>
      <PropertyGroup label="End Points">
        <Property name="UseEndPoints" />
      </PropertyGroup>
      <PropertyGroup label="Start Point" panel_widget="InteractiveHandle">
        <Property function="WorldPosition" name="StartPoint" />
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
            property="UseEndPoints" value="1" />
        </Hints>
      </PropertyGroup>
      <PropertyGroup label="End Point" panel_widget="InteractiveHandle">
        <Property function="WorldPosition" name="EndPoint" />
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
            property="UseEndPoints" value="1" />
        </Hints>
      </PropertyGroup>
      <PropertyGroup label="Path">
        <Property name="SampleSpacing" />
        <Property name="SmoothingSigma" />
        <Property name="Recenter" />
        <Property name="InitialNormal" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
