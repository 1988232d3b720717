# The VTK module FoldRemoval::Filters: one thin VTK class per proxy, in the folder of its stage
# (the same folders as Core/, which holds the VTK-free algorithms they call).
set(classes
  Centerline/vtkColonCenterline
  Distortion/vtkSheetDistortion
  Flatten/vtkColonFlatten
  MapToColon/vtkMapToColon
  LumenSurface/vtkColonLumenSurface
  Metrics/vtkFoldMetrics
  Phantoms/vtkColonCTPhantomSource
  Phantoms/vtkFoldPhantomSource
  Stretch/vtkQuasistaticStretch
  WallIntensity/vtkWallIntensity
  )

vtk_module_add_module(FoldRemoval::Filters
  CLASSES ${classes}
  SOURCES Common/FoldRemovalAlgorithm.cxx Common/FoldRemovalParallel.cxx
          Common/FoldRemovalPolyDataMesh.cxx
  PRIVATE_HEADERS Common/FoldRemovalAlgorithm.h Common/FoldRemovalParallel.h
                  Common/FoldRemovalPolyDataMesh.h)
foreach (stage IN ITEMS Common LumenSurface Centerline Flatten Stretch Metrics Distortion WallIntensity
    MapToColon Phantoms)
  vtk_module_include(FoldRemoval::Filters PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${stage}>")
endforeach ()
vtk_module_link(FoldRemoval::Filters
  PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
