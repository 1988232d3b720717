# C++ unit tests of the VTK-free algorithm code, one folder per stage as in Filters/Core.
add_executable(FoldRemovalCoreTests
  Common/TestColonSegments.cpp
  Common/TestRotationMinimizingFrame.cpp
  Common/TestTriangleMesh.cpp
  Common/TestVoxelComponents.cpp
  LumenSurface/TestCapFlip.cpp
  LumenSurface/TestEdgeCollapse.cpp
  LumenSurface/TestTaggedFluid.cpp
  Centerline/TestCenterline.cpp
  Centerline/TestCenterlineClosedEnds.cpp
  Flatten/TestFlatten.cpp
  Flatten/TestFlattenClosedEnds.cpp
  MapToColon/TestVolumeSampling.cpp
  Stretch/TestFoldGrowth.cpp
  Stretch/TestQuasistaticSolver.cpp
  Stretch/TestStretchAssembly.cpp
  Stretch/Energies/TestBendingEnergy.cpp
  Stretch/Energies/TestMembraneEnergy.cpp
  Stretch/Linear/TestBlockSymmetricMatrix.cpp
  Stretch/Linear/TestConjugateGradient.cpp
  Stretch/Linear/TestGalerkinProduct.cpp
  Stretch/Linear/TestMeshCoarsening.cpp
  Stretch/Linear/TestSparseCholesky.cpp
  Distortion/TestSheetDistortion.cpp
  Metrics/TestFeatureMetrics.cpp
  Metrics/TestSheetCut.cpp
  Metrics/TestSheetFeatureDetection.cpp
  Metrics/TestSurfaceCurvature.cpp
  Phantoms/TestColonPhantom.cpp
  Phantoms/TestColonPhantomRealistic.cpp
  Phantoms/TestColonPhantomWholeColon.cpp
  Phantoms/TestFoldPhantom.cpp
  WallIntensity/TestWallIntensity.cpp
  )
target_include_directories(FoldRemovalCoreTests PRIVATE Helpers)
target_link_libraries(FoldRemovalCoreTests PRIVATE FoldRemoval::Core FoldRemoval::Warnings GTest::gtest_main)
if (FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE)
  target_sources(FoldRemovalCoreTests PRIVATE "${FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE}")
endif ()
include(GoogleTest)
gtest_discover_tests(FoldRemovalCoreTests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit")
