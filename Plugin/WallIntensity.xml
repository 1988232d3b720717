<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="WallIntensity" class="vtkWallIntensity" label="Wall Intensity">
      <Documentation
        short_help="CT values of the colon wall under each sheet point: the mean and maximum HU along the wall normal over a slab below the surface (WallMeanHU, WallMaxHU)."
        long_help="Samples the CT volume at each sheet point's original 3-D position along the wall's normal, from Slab Start to Slab Start + Slab Depth mm into the wall, so the sheet can be coloured like a translucent dissection view.">
        Input: a sheet with the point array OriginalCoordinates (Colon Flatten, Quasistatic
        Stretch, Sheet Distortion), or a 3-D surface itself with Use Original Coordinates off
        (the Colon Lumen Surface). Volume: the CT volume it was made from.
        The wall normal at each point is the area-weighted normal of the 3-D surface made of
        the input's triangles at their original positions, pointed into the wall: Normal
        Direction "Automatic" takes the side where the volume is brighter 1 mm from the surface
        for most points (air in the lumen, soft tissue in the wall). The volume is interpolated
        trilinearly at Number Of Samples midpoints of the slab; point arrays WallMeanHU (their
        mean: the slab's mean value) and WallMaxHU (their maximum), in the volume's units (HU).
        Tagged stool (bright) and contrast show in WallMaxHU; a polyp is soft tissue (about
        +40 HU) where the wall behind a fold would be air. Points whose slab lies wholly outside
        the volume get NaN (field data WallPointsOutsideVolume). Field data also: WallSlabStart,
        WallSlabDepth, WallNumberOfSamples, WallNormalSign (+1: along the triangles'
        counter-clockwise normals). The volume's direction matrix is honoured.
        Errors (empty output): no sheet or volume, no OriginalCoordinates, non-triangle cells,
        missing or multi-component scalars, Slab Depth not above 0, Slab Start below 0, no
        sample, no point with air on one side and wall on the other (Automatic). The whole
        volume is requested; a parallel run computes on the first process.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData" />
        </DataTypeDomain>
        <Documentation>The sheet (with OriginalCoordinates) or the 3-D surface.</Documentation>
      </InputProperty>
      <InputProperty name="Volume" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="point" number_of_components="1" />
        <Documentation>The CT volume (vtkImageData) in Hounsfield units, the one the surface was made from.</Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Volume" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The volume's one-component point array of Hounsfield units (e.g. HU).</Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="SlabDepth" label="Slab Depth" command="SetSlabDepth"
        number_of_elements="1" default_values="2">
        <DoubleRangeDomain name="range" min="0.1" max="20" />
        <Documentation>
          Thickness in mm of the slab sampled along the wall normal (default 2; the colon wall
          is 1-3 mm thick).
        </Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SlabStart" label="Slab Start" command="SetSlabStart"
        number_of_elements="1" default_values="0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="20" />
        <Documentation>
          Depth in mm below the surface where the slab begins (default 0, the surface). The
          surface lies on the blurred air-wall edge: start at about the blur's width (1 mm) to
          leave it out of WallMeanHU.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfSamples" label="Number Of Samples" command="SetNumberOfSamples"
        number_of_elements="1" default_values="8" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="100" />
        <Documentation>
          Samples along each normal, at the midpoints of equal parts of the slab (default 8:
          every 0.25 mm of the default slab, finer than a CT voxel).
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NormalDirection" label="Normal Direction" command="SetNormalDirection"
        number_of_elements="1" default_values="0" panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic" />
          <Entry value="1" text="Along Normals" />
          <Entry value="2" text="Against Normals" />
        </EnumerationDomain>
        <Documentation>
          Which way the wall lies from the surface: Automatic (default; the brighter side for
          most points), or along / against the normals of the triangles' counter-clockwise side.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="UseOriginalCoordinates" label="Use Original Coordinates"
        command="SetUseOriginalCoordinates" number_of_elements="1" default_values="1"
        panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          On (default): the 3-D positions are the point array OriginalCoordinates (a sheet).
          Off: the input's own points (a 3-D surface such as the Colon Lumen Surface).
        </Documentation>
      </IntVectorProperty>

      <PropertyGroup label="Slab">
        <Property name="SlabDepth" />
        <Property name="SlabStart" />
        <Property name="NumberOfSamples" />
        <Property name="NormalDirection" />
        <Property name="UseOriginalCoordinates" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
