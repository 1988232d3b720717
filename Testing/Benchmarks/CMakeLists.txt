# Benchmarks: executables to run by hand, not tests.
add_executable(BenchmarkCenterline BenchmarkCenterline.cpp)
target_link_libraries(BenchmarkCenterline PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
add_executable(BenchmarkStretch BenchmarkStretch.cpp LinearSolverComparison.cpp)
target_include_directories(BenchmarkStretch PRIVATE ../Core/Helpers)
target_link_libraries(BenchmarkStretch PRIVATE FoldRemoval::Core FoldRemoval::Warnings)

# Optional: BenchmarkStretch --compare-amg also runs hypre's BoomerAMG and PETSc's GAMG when
# their development packages are installed (libhypre-dev, libpetsc-real-dev); the plugin and
# the benchmark build without them. Both need MPI (one rank is enough).
option(FOLDREMOVAL_COMPARE_AMG
  "Build BenchmarkStretch's comparison with hypre and PETSc when they are found" ON)
if (FOLDREMOVAL_COMPARE_AMG)
  find_package(MPI COMPONENTS C QUIET)
  find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre)
  find_library(HYPRE_LIBRARY HYPRE)
  find_package(PkgConfig QUIET)
  if (PkgConfig_FOUND)
    pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
  endif ()
  # The C interface of MPI only (no deprecated C++ bindings, which need libmpi_cxx).
  target_compile_definitions(BenchmarkStretch PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  if (MPI_C_FOUND AND HYPRE_INCLUDE_DIR AND HYPRE_LIBRARY)
    target_compile_definitions(BenchmarkStretch PRIVATE FOLDREMOVAL_HAVE_HYPRE)
    target_include_directories(BenchmarkStretch SYSTEM PRIVATE "${HYPRE_INCLUDE_DIR}")
    target_link_libraries(BenchmarkStretch PRIVATE "${HYPRE_LIBRARY}" MPI::MPI_C)
    message(STATUS "BenchmarkStretch --compare-amg: with hypre (${HYPRE_LIBRARY})")
  endif ()
  if (MPI_C_FOUND AND PETSC_FOUND)
    target_compile_definitions(BenchmarkStretch PRIVATE FOLDREMOVAL_HAVE_PETSC)
    target_link_libraries(BenchmarkStretch PRIVATE PkgConfig::PETSC MPI::MPI_C)
    message(STATUS "BenchmarkStretch --compare-amg: with PETSc ${PETSC_VERSION}")
  endif ()
endif ()
