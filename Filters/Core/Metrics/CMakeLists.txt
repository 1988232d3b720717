target_sources(FoldRemovalCore PRIVATE
  FeatureMetrics.cpp
  SheetCut.cpp
  SheetFeatureDetection.cpp
  SurfaceCurvature.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
