target_sources(FoldRemovalCore PRIVATE
  BendingEnergy.cpp
  MembraneEnergy.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
