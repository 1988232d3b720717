# VTK-free algorithm code (Eigen, CHOLMOD, plain arrays). Linked privately into the
# VTK module FoldRemoval::Filters and into the unit tests under Testing/Cxx.
add_library(FoldRemovalCore STATIC
  Centerline.cpp
  ColonPhantom.cpp
  EdgeCollapse.cpp
  FoldPhantom.cpp
  FeatureMetrics.cpp
  Flatten.cpp
  SurfaceCurvature.cpp
  BendingEnergy.cpp
  BlockSymmetricMatrix.cpp
  MembraneEnergy.cpp
  MeshCoarsening.cpp
  QuasistaticSolver.cpp
  RotationMinimizingFrame.cpp
  SparseCholesky.cpp
  TriangleMesh.cpp
  VoxelComponents.cpp
  )
add_library(FoldRemoval::Core ALIAS FoldRemovalCore)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(FoldRemovalCore PUBLIC Eigen3::Eigen PRIVATE FoldRemoval::CHOLMOD)
target_compile_options(FoldRemovalCore PRIVATE -Wall -Wextra)
