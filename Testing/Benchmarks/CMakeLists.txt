# Benchmarks: executables to run by hand, not tests.
add_executable(BenchmarkCenterline BenchmarkCenterline.cpp)
target_link_libraries(BenchmarkCenterline PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
add_executable(BenchmarkStretch BenchmarkStretch.cpp LinearSolverComparison.cpp)
target_include_directories(BenchmarkStretch PRIVATE ../Core/Helpers)
target_link_libraries(BenchmarkStretch PRIVATE FoldRemoval::Core FoldRemoval::Warnings)

# Optional: BenchmarkStretchAmg, the same benchmark whose --compare-amg also runs hypre's
# BoomerAMG and PETSc's GAMG, built when their development packages are installed
# (libhypre-dev, libpetsc-real-dev; both need MPI, one rank is enough). A separate executable:
# with these libraries (and Open MPI) loaded the stretch's peak memory at 1M points rose by
# about 0.5 GB, so BenchmarkStretch itself stays free of them.
option(FOLDREMOVAL_COMPARE_AMG
  "Build BenchmarkStretchAmg (comparison with hypre and PETSc) when they are found" ON)
if (FOLDREMOVAL_COMPARE_AMG)
  find_package(MPI COMPONENTS C QUIET)
  find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre)
  find_library(HYPRE_LIBRARY HYPRE)
  find_package(PkgConfig QUIET)
  if (PkgConfig_FOUND)
    pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
  endif ()
  set(have_hypre OFF)
  if (MPI_C_FOUND AND HYPRE_INCLUDE_DIR AND HYPRE_LIBRARY)
    set(have_hypre ON)
  endif ()
  set(have_petsc OFF)
  if (MPI_C_FOUND AND PETSC_FOUND)
    set(have_petsc ON)
  endif ()
  if (have_hypre OR have_petsc)
    add_executable(BenchmarkStretchAmg BenchmarkStretch.cpp LinearSolverComparison.cpp)
    target_include_directories(BenchmarkStretchAmg PRIVATE ../Core/Helpers)
    target_link_libraries(BenchmarkStretchAmg
      PRIVATE FoldRemoval::Core FoldRemoval::Warnings MPI::MPI_C)
    # The C interface of MPI only (no deprecated C++ bindings, which need libmpi_cxx).
    target_compile_definitions(BenchmarkStretchAmg PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  endif ()
  if (have_hypre)
    target_compile_definitions(BenchmarkStretchAmg PRIVATE FOLDREMOVAL_HAVE_HYPRE)
    target_include_directories(BenchmarkStretchAmg SYSTEM PRIVATE "${HYPRE_INCLUDE_DIR}")
    target_link_libraries(BenchmarkStretchAmg PRIVATE "${HYPRE_LIBRARY}")
    message(STATUS "BenchmarkStretchAmg: with hypre (${HYPRE_LIBRARY})")
  endif ()
  if (have_petsc)
    target_compile_definitions(BenchmarkStretchAmg PRIVATE FOLDREMOVAL_HAVE_PETSC)
    target_link_libraries(BenchmarkStretchAmg PRIVATE PkgConfig::PETSC)
    message(STATUS "BenchmarkStretchAmg: with PETSc ${PETSC_VERSION}")
  endif ()
endif ()
add_executable(BenchmarkCurvature BenchmarkCurvature.cpp)
target_include_directories(BenchmarkCurvature PRIVATE ../Core/Helpers)
target_link_libraries(BenchmarkCurvature PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
add_executable(BenchmarkFoldGrowth BenchmarkFoldGrowth.cpp)
target_include_directories(BenchmarkFoldGrowth PRIVATE ../Core/Helpers)
target_link_libraries(BenchmarkFoldGrowth PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
# The grown shape of a main job's labelled sheet (sheet.vtp), feature by feature: reads VTK XML,
# so only with the plugin's VTK.
if (FOLDREMOVAL_BUILD_PLUGIN)
  add_executable(GrowSheetFeatures GrowSheetFeatures.cxx)
  target_link_libraries(GrowSheetFeatures PRIVATE FoldRemoval::Core FoldRemoval::Warnings
    VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
endif ()
