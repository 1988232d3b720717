<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="ColonLumenSurface" class="vtkColonLumenSurface" label="Colon Lumen Surface">
      <Documentation
        short_help="Clean, manifold triangle surface of the colon lumen (air-mucosa isosurface) from a CT volume, normals into the lumen."
        long_help="Extracts the air-mucosa boundary of the colon lumen from a CT volume in Hounsfield units: the isosurface of one connected air component (the lumen), triangles only, with no duplicate points, no zero-area triangles and no non-manifold edges, normals pointing into the lumen, and the volume's point arrays (labels by nearest voxel) carried onto the surface. Lengths in mm.">
        Input: a vtkImageData (any spacing, origin and scalar type) with a one-component
        point array in Hounsfield units (HU).
        Air is every voxel below Iso Value; its face-connected components are labelled, and
        one is kept as the lumen: the one holding the voxel nearest to Seed Point when Use
        Seed Point is on, otherwise the largest air component that touches none of the 12
        edges of the volume's box (air outside the body fills the box's corners and reaches
        its edges; a colon segment only crosses its faces; the Colon Centerline filter uses
        the same rule). Air of
        every other component counts as tissue, so only the lumen's own wall is extracted
        (flying edges). Where the colon leaves the volume through a face the surface is open.
        Values within 0.1 % of the data range of Iso Value are moved just off it, so that no
        vertex lies on a voxel (no coincident vertices, no zero-area triangles); this shifts
        the surface by well under 0.01 voxel where the wall's HU profile is steep.
        Then optional windowed-sinc smoothing (the open ends stay on the volume's faces) and
        optional quadric decimation. Point normals (array Normals) come from the triangles'
        winding and point into the lumen, towards a fly-through viewer.
        Every point array of the volume arrives on the surface: integer arrays (labels such
        as FeatureId and FeatureType) from the nearest voxel, never mixed into fractional ids;
        floating-point arrays (such as HU) interpolated trilinearly.
        Errors (with an empty output): input not an image, no or multi-component scalars,
        an empty or flat volume, no air or no tissue at Iso Value, a seed outside the volume
        or in tissue, no air component away from the volume's edges.
        Parallel runs (mpiexec pvbatch, a pvserver on several processes): the lumen is a
        property of the whole volume, so the first process asks its input for the whole
        volume (the others ask for none of it: image readers and the Colon CT Phantom then
        read or make it once) and makes the whole surface; the other processes' outputs are
        empty.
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
        <Documentation>The CT volume (vtkImageData) with a point array in Hounsfield units.</Documentation>
      </InputProperty>

      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The one-component point array of Hounsfield units to contour (e.g. HU).</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="IsoValue" label="Iso Value" command="SetIsoValue"
        number_of_elements="1" default_values="-500">
        <DoubleRangeDomain name="range" min="-1100" max="4100" />
        <Documentation>
          The air-mucosa boundary in the array's units, HU (default -500): between insufflated
          air (about -1000) and the colon wall (about +40), near their midpoint -480 where a
          blurred edge crosses the true wall (-500 puts the surface about 0.03 mm into the air).
          Voxels below it are air. For data stored with an offset (e.g. unsigned HU + 1024)
          shift it by the same offset.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="UseSeedPoint" label="Use Seed Point" command="SetUseSeedPoint"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          On: keep the air component that holds the voxel nearest to Seed Point. Off (default):
          keep the largest air component that touches none of the 12 edges of the volume's
          box (air outside the body reaches the edges; a colon segment only crosses faces).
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
          A point in the colon's air, in world coordinates (mm); used when Use Seed Point is
          on. It must lie inside the volume and its nearest voxel must be air (below Iso
          Value). In the GUI it is placed at the volume's centre and can be dragged with the
          handle widget.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Smoothing" command="SetSmoothing" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Windowed-sinc smoothing of the surface (default off: the flying-edges vertices lie
          within 0.05 voxel of the wall on average). With the default iterations and pass band
          it removes the voxel staircase and keeps polyp diameters within 2 %. The open ends
          stay on the volume's faces.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SmoothingIterations" label="Smoothing Iterations"
        command="SetSmoothingIterations" number_of_elements="1" default_values="10"
        panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="500" />
        <Documentation>Iterations of the windowed-sinc filter (default 10); more smooths more.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="Smoothing" value="1" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="SmoothingPassBand" label="Smoothing Pass Band"
        command="SetSmoothingPassBand" number_of_elements="1" default_values="0.1"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.001" max="2" />
        <Documentation>
          Pass band of the windowed-sinc filter, 0.001 to 2 (default 0.1); smaller values
          smooth more.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="Smoothing" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="Decimation" command="SetDecimation" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Quadric decimation of the surface (default off).</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="TargetReduction" label="Target Reduction"
        command="SetTargetReduction" number_of_elements="1" default_values="0.5"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="0.99" />
        <Documentation>
          Fraction of the triangles that decimation removes, 0 to 0.99 (default 0.5).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="Decimation" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MinimumEdgeLength" label="Minimum Edge Length"
        command="SetMinimumEdgeLength" number_of_elements="1" default_values="0.1"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="0.5" />
        <Documentation>
          Edges shorter than this fraction of the smallest voxel spacing (voxels, 0 to 0.5;
          default 0.1; 0 keeps every edge) are collapsed, shortest first, unless that would
          change the surface's topology or turn a triangle by more than 60 degrees. Flying
          edges puts vertices within 1e-3 voxel of each other where the field passes near a
          voxel; their needle triangles made the Quasistatic Stretch's Newton iterations stall
          on the benchmark phantom. The surface moves by at most half this length. Field data
          MinimumEdgeCollapses counts the collapsed edges.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MaximumTriangleAngle" label="Maximum Triangle Angle"
        command="SetMaximumTriangleAngle" number_of_elements="1" default_values="0"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="179.9" />
        <Documentation>
          Triangles with an angle above this (degrees; default 0, off; else above 90 and below
          180, e.g. 160) have their long edge flipped after the short-edge collapse: the sliver
          caps of the isosurface (three nearly collinear vertices on edges of normal length),
          whose hinges snap in the Quasistatic Stretch and cut its steps. Off by default: the
          new triangulation can change where Fold Growth's grid finds a polyp's flank, and
          Quasistatic Stretch already solves on a copy whose caps are flipped (its Solver Maximum
          Triangle Angle, default 160), with Fold Growth reading the surface's own triangles. A flip is
          made only when it raises the worse quality of the two triangles, makes no edge that
          exists already and turns neither new triangle by more than 30 degrees; boundary edges
          are never flipped and no point moves. Field data CapEdgeFlips counts the flips and
          CapTrianglesLeft the triangles still above the angle.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="TaggedFluid" label="Tagged Fluid" command="SetTaggedFluid"
        number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>
          Off (default): the lumen is its air only. On: the lumen is its air plus the tagged
          residual fluid connected to it (voxels at or above Tagged Fluid Threshold,
          face-connected to voxels within 3 voxels of the lumen's air) and the partial-volume
          band of the air-fluid level between them (at most 3 voxels along an axis). The
          fluid's values are remapped so that the mid value between soft tissue and fluid
          (their medians in the volume) falls on Iso Value: the surface follows the wall under
          the fluid as it does under the air, not the air-fluid level, and leaves no false
          membrane at the level. Point array Tagged is 1 where the wall was under fluid; field
          data TaggedFluidEstimatedHU (tissue, fluid), TaggedFluidVoxels and LevelBandVoxels.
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

      <IntVectorProperty name="FillLumenIslands" label="Fill Lumen Islands"
        command="SetFillLumenIslands" number_of_elements="1" default_values="1"
        panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          On (default): every connected piece of non-lumen voxels except the largest (the
          body's tissue, with the colon wall, its folds and polyps) is made lumen, so that a
          rectal catheter or debris floating in the lumen is not part of the surface. A
          catheter touching the wall belongs to the body and stays. Field data
          LumenIslandVoxels counts the voxels filled. Off: islands give closed surfaces of
          their own.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="Segments" label="Segments" command="SetSegments"
        number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Largest" />
          <Entry value="1" text="All colon segments" />
        </EnumerationDomain>
        <Documentation>
          Which air components become surface. Largest (default): one component, the one
          holding Seed Point with Use Seed Point, else the largest one touching no edge of the
          volume's box. All colon segments: every air component that passes the colon segment
          rules, in this order: it touches no edge of the box (air outside the body does); its
          volume is at least Minimum Segment Volume; its length along its own axis at least
          Minimum Segment Length; the radius of the cylinder of its volume and length between
          Minimum and Maximum Segment Radius (small bowel is thinner, lung and stomach wider).
          Each segment is contoured on its own; the segments are ordered along the colon,
          starting from the segment end lowest in world z (the rectum, for an axial CT in
          patient coordinates) and chaining nearest ends; the point and cell array SegmentId
          numbers them 0.. in that order. Field data: SegmentVolume (ml), SegmentAxisLength
          (mm) and AirComponents (every component, its size and extent, and the rule that
          excluded it). When no component is a colon segment the error lists every component
          with its rule. Use Seed Point applies to Largest only.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="MinimumSegmentVolume" label="Minimum Segment Volume"
        command="SetMinimumSegmentVolume" number_of_elements="1" default_values="2"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Segments All: the smallest colon segment, in ml (default 2); smaller air (bubbles, noise) is not a segment.</Documentation>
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
        <Documentation>Segments All: the thinnest colon segment, in mm (default 7): the radius of the cylinder of the segment's volume and axis length. Air-filled small bowel and colon too narrow to read are thinner.</Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MaximumSegmentRadius" label="Maximum Segment Radius"
        command="SetMaximumSegmentRadius" number_of_elements="1" default_values="40"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Segments All: the widest colon segment, in mm (default 40; the caecum is about 45 mm in radius at most). Lung bases and a gas-filled stomach are wider.</Documentation>
      </DoubleVectorProperty>

      <PropertyGroup label="Tagged Fluid and Islands">
        <Property name="TaggedFluid" />
        <Property name="TaggedFluidThreshold" />
        <Property name="FillLumenIslands" />
      </PropertyGroup>

      <PropertyGroup label="Isosurface">
        <Property name="SelectInputScalars" />
        <Property name="IsoValue" />
      </PropertyGroup>
      <PropertyGroup label="Lumen Component">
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
      <PropertyGroup label="Smoothing">
        <Property name="Smoothing" />
        <Property name="SmoothingIterations" />
        <Property name="SmoothingPassBand" />
      </PropertyGroup>
      <PropertyGroup label="Decimation and Short Edges">
        <Property name="Decimation" />
        <Property name="TargetReduction" />
        <Property name="MinimumEdgeLength" />
        <Property name="MaximumTriangleAngle" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
