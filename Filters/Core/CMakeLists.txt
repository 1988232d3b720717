# VTK-free algorithm code (Eigen, CHOLMOD, plain arrays), one folder per pipeline stage.
# Linked privately into the VTK module FoldRemoval::Filters and into the unit tests under
# Testing/Core. Each folder adds its own sources and is on the include path, so units include
# each other by file name.
add_library(FoldRemovalCore STATIC)
add_library(FoldRemoval::Core ALIAS FoldRemovalCore)
target_link_libraries(FoldRemovalCore PUBLIC Eigen3::Eigen PRIVATE FoldRemoval::CHOLMOD FoldRemoval::Warnings ${CMAKE_DL_LIBS})

foreach (stage IN ITEMS
    Common        # triangle mesh, voxel components, rotation-minimizing frames, thread loop
    LumenSurface  # short-edge collapse of the isosurface
    Centerline    # minimal path through the lumen, smoothing, frames
    Flatten       # cutting the tube and laying it out as a sheet
    Stretch       # the quasistatic finite-element stretch (Energies/, Linear/ inside)
    Metrics       # curvature, fold and polyp measures
    Distortion    # area and angle distortion of a sheet against its 3-D surface
    WallIntensity # CT values sampled in the wall under a sheet's points
    MapToColon    # from sheet points back to the CT volume's voxels
    Phantoms)     # the Fold Phantom and Colon CT Phantom generators
  add_subdirectory(${stage})
endforeach ()
