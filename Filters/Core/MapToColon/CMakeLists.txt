target_sources(FoldRemovalCore PRIVATE
  VolumeSampling.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
