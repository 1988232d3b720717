# One class per proxy. Each is a thin VTK wrapper over the VTK-free code in Core/.
set(classes
  vtkColonCenterline
  vtkColonFlatten
  vtkColonCTPhantomSource
  vtkColonLumenSurface
  vtkFoldMetrics
  vtkFoldPhantomSource
  vtkQuasistaticStretch
  )

vtk_module_add_module(FoldRemoval::Filters
  CLASSES ${classes}
  SOURCES FoldRemovalPolyDataMesh.cxx FoldRemovalParallel.cxx
  PRIVATE_HEADERS FoldRemovalPolyDataMesh.h FoldRemovalParallel.h)
vtk_module_link(FoldRemoval::Filters
  PRIVATE FoldRemoval::Core)
