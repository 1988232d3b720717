<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <!-- Debian's ParaView 5.11 ships VTK's NIfTI reader but no reader proxy for it; this
         declares one so File > Open, OpenDataFile and the main job read .nii / .nii.gz. -->
    <SourceProxy name="NIfTIImageReader" class="vtkNIFTIImageReader" label="NIfTI Image Reader">
      <Documentation
        short_help="Reads a NIfTI-1/NIfTI-2 volume (.nii, .nii.gz) such as a CT exported by 3D Slicer or dcm2niix."
        long_help="VTK's vtkNIFTIImageReader: the voxel values as stored, on a grid with the file's voxel size (pixdim, mm) and origin 0.">
        The output is a vtkImageData with one point array (NIFTI) holding the stored voxel
        values. Two things a CT user must know: the scaling scl_slope / scl_inter of the
        header is NOT applied (the FoldRemoval main job applies it to get Hounsfield units;
        in the GUI use a Calculator, slope x NIFTI + intercept, when the header has a
        scaling), and the qform / sform orientation is not applied: the grid is axis-aligned
        with the voxel size as spacing, so coordinates are in mm but in voxel order, not in
        the scanner's patient frame.
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1" animateable="0">
        <FileListDomain name="files" />
        <Documentation>The .nii or .nii.gz file.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="nii nii.gz" file_description="NIfTI Image Files" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
