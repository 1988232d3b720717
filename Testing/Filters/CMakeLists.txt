# C++ tests of the VTK module (its filters composed in a plain pipeline, no ParaView).
add_executable(TestLumenSurfaceAnalytic TestLumenSurfaceAnalytic.cxx)
target_include_directories(TestLumenSurfaceAnalytic PRIVATE ../Core/Helpers)
target_link_libraries(TestLumenSurfaceAnalytic PRIVATE FoldRemoval::Filters FoldRemoval::Core FoldRemoval::Warnings
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel GTest::gtest_main)
if (FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE)
  target_sources(TestLumenSurfaceAnalytic PRIVATE "${FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE}")
endif ()
add_test(NAME LumenSurfaceAnalytic COMMAND TestLumenSurfaceAnalytic)
math(EXPR foldremoval_timeout "120 * ${FOLDREMOVAL_TEST_TIMEOUT_FACTOR}")
set_tests_properties(LumenSurfaceAnalytic PROPERTIES LABELS "unit;vtk" TIMEOUT ${foldremoval_timeout})
# Every filter in plain VTK pipelines, good input and error paths: in the sanitizer build this
# is where LeakSanitizer checks the filters (the ParaView executables run without it).
add_executable(TestFilterPipelines TestFilterPipelines.cxx ${FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE})
target_link_libraries(TestFilterPipelines PRIVATE FoldRemoval::Filters FoldRemoval::Warnings
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel GTest::gtest_main)
add_test(NAME FilterPipelines COMMAND TestFilterPipelines)
math(EXPR foldremoval_timeout "300 * ${FOLDREMOVAL_TEST_TIMEOUT_FACTOR}")
set_tests_properties(FilterPipelines PROPERTIES LABELS "unit;vtk" TIMEOUT ${foldremoval_timeout})

