target_sources(FoldRemovalCore PRIVATE
  Flatten.cpp
  FlattenClosedEnds.cpp
  FlattenLocalFrame.cpp
  FlattenMesh.cpp
  FlattenProjector.cpp
  FlattenTrim.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
