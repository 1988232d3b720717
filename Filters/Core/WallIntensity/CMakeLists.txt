target_sources(FoldRemovalCore PRIVATE
  WallIntensity.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
