target_sources(FoldRemovalCore PRIVATE
  CapFlip.cpp
  EdgeCollapse.cpp
  TaggedFluid.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
