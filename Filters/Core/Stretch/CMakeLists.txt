target_sources(FoldRemovalCore PRIVATE
  QuasistaticSolver.cpp
  StretchAssembly.cpp
  StretchLoadPath.cpp
  StretchMultilevel.cpp
  StretchNewton.cpp
  StretchProblem.cpp
  FoldGrowth.cpp)
target_include_directories(FoldRemovalCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
add_subdirectory(Energies)
add_subdirectory(Linear)
