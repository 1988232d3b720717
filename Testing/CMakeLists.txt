# The tests mirror the code: Core/<stage>/ tests the VTK-free algorithms (GoogleTest),
# Filters/ the VTK module in plain VTK pipelines, Python/ the plugin in pvbatch, pvpython and
# the GUI. Benchmarks/ holds executables that print figures; they are not tests.
find_package(GTest REQUIRED)
add_subdirectory(Core)
add_subdirectory(Benchmarks)
if (NOT FOLDREMOVAL_BUILD_PLUGIN)
  return ()
endif ()
add_subdirectory(Filters)
add_subdirectory(Python)

add_test(NAME InstallLayout COMMAND "${CMAKE_COMMAND}"
  "-DBUILD_DIR=${CMAKE_BINARY_DIR}" "-DSTAGE=${CMAKE_CURRENT_BINARY_DIR}/InstallStage"
  "-DPLUGIN_DIR=${CMAKE_INSTALL_FULL_LIBDIR}/${PARAVIEW_PLUGIN_SUBDIR}"
  "-DCONF_DIR=${ParaView_PREFIX_PATH}/bin"
  -P "${CMAKE_CURRENT_SOURCE_DIR}/CheckInstall.cmake")
set_tests_properties(InstallLayout PROPERTIES LABELS "install")
