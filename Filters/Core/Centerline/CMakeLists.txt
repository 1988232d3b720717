target_sources(FoldRemovalCore PRIVATE
  Centerline.cpp
  CenterlineClosedEnds.cpp
  CenterlineGraph.cpp
  CenterlinePath.cpp
  CenterlineWallFit.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
