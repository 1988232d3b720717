<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="MapToColon" class="vtkMapToColon" label="Map To Colon">
      <Documentation
        short_help="Takes points of the sheet (e.g. a selection extracted from the Stretched Sheet) back to the colon: their 3-D positions on the lumen surface, their voxel indices and HU in the CT volume, and the CT slice through them."
        long_help="Places every input point at its OriginalCoordinates (its position on the colon's lumen surface in the CT volume's world coordinates, mm, as Colon Flatten writes and Quasistatic Stretch carries), as a vertex; with the CT volume connected, adds VoxelIndex and HU, and makes the volume's slice through the points' centre.">
        How a reader uses it: select points or cells on the stretched sheet (Select Points On,
        Select Cells On, or a query in Find Data), extract them with Extract Selection (Copy
        Active Selection, Apply) and connect that to Map To Colon's Input and the CT volume
        to Volume. Output port 0 shows the picked points on the colon in 3-D (as big points
        over the lumen surface), output port 1 is the CT slice through them.
        Input: any data set whose points carry OriginalCoordinates (3 components, mm), e.g.
        the output of Extract Selection on the flattened or stretched sheet, or the whole
        sheet. Volume (optional): the CT volume (vtkImageData) the sheet was made from.
        Output port 0 (vtkPolyData): one vertex per input point at its OriginalCoordinates,
        with every input point array (LumenPointId: the id of the lumen surface's point the
        sheet point came from, for linking the sheet with the Lumen Surface; FeatureId;
        vtkOriginalPointIds from Extract Selection: the sheet's point ids), SheetCoordinates
        (the point's own position on the sheet, mm) and, with a Volume: VoxelIndex (i, j, k
        of the nearest voxel in the volume's extent: position = origin + direction
        diag(spacing) (i, j, k); -1 -1 -1 outside the volume) and HU (the Volume Array
        interpolated trilinearly at the position; NaN outside). Field data: Centre (mean
        position, mm), CentreVoxelIndex, PointsOutsideVolume.
        Output port 1 (vtkPolyData): with a Volume, the volume's index plane normal to Slice
        Axis nearest to Centre (clamped into the volume), as quads on the voxel centres
        coloured by the Volume Array; field data SliceAxis, SliceIndex, SliceOrigin (its first
        voxel, mm) and SliceCentre (Centre moved onto the plane, mm).
        Errors (with empty outputs): an input without points (an empty selection), an input
        without OriginalCoordinates, no Volume while Sample Volume is on, a Volume without the
        Volume Array or with a bad geometry, points none of which lie in the Volume. Points
        partly outside the Volume give a warning.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="coordinates" attribute_type="point" number_of_components="3" optional="1" />
        <Documentation>
          Points of the sheet with the point array OriginalCoordinates (3 components, mm):
          a selection of the Stretched or Flattened Sheet extracted with Extract Selection,
          or any point set carrying that array.
        </Documentation>
      </InputProperty>

      <InputProperty name="Volume" command="SetInputConnection" port_index="1" null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="volume_array" attribute_type="point" number_of_components="1" optional="1" />
        <Documentation>
          Optional: the CT volume the sheet was made from (vtkImageData, mm, the same world
          coordinates as OriginalCoordinates). Needed for VoxelIndex, HU and the slice.
        </Documentation>
        <Hints>
          <Optional />
        </Hints>
      </InputProperty>

      <IntVectorProperty name="SampleVolume" label="Sample Volume" command="SetSampleVolume"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          On (default): the points are looked up in the Volume (VoxelIndex, HU, the slice),
          and a missing Volume is an error. Off: the 3-D positions alone; the Volume is not
          needed and is ignored.
        </Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="VolumeArray" label="Volume Array" command="SetVolumeArrayName"
        number_of_elements="1" default_values="">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="volume_array">
          <RequiredProperties>
            <Property name="Volume" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The Volume's one-component point array to sample, in Hounsfield units (e.g. HU).
          Empty: the volume's active point scalars.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="SampleVolume" value="1" />
        </Hints>
      </StringVectorProperty>

      <IntVectorProperty name="SliceAxis" label="Slice Axis" command="SetSliceAxis"
        number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="I" />
          <Entry value="1" text="J" />
          <Entry value="2" text="K" />
        </EnumerationDomain>
        <Documentation>
          The volume's index axis the slice of output port 1 is normal to: K (default; the
          axial slice of a CT series stored slice by slice), J or I.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="SampleVolume" value="1" />
        </Hints>
      </IntVectorProperty>

      <OutputPort name="Points On Colon" index="0" />
      <OutputPort name="CT Slice" index="1" />

      <PropertyGroup label="CT Volume">
        <Property name="SampleVolume" />
        <Property name="VolumeArray" />
        <Property name="SliceAxis" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Fold Removal" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
