target_sources(FoldRemovalCore PRIVATE
  ColonSegments.cpp
  RotationMinimizingFrame.cpp
  SheetHeightField.cpp
  TriangleMesh.cpp
  VoxelComponents.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
