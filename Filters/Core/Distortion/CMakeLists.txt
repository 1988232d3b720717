target_sources(FoldRemovalCore PRIVATE
  SheetDistortion.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
