target_sources(FoldRemovalCore PRIVATE
  ColonPhantom.cpp
  FoldPhantom.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
