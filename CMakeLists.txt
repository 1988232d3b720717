cmake_minimum_required(VERSION 3.16)
project(FoldRemoval VERSION 0.1.0 LANGUAGES C CXX)

# C is needed: ParaView's MPI target requires MPI_C.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

# A plugin must be a shared library: a static archive cannot be loaded by ParaView.
set(BUILD_SHARED_LIBS ON)

# OFF builds only the VTK-free algorithm library and its unit tests (no ParaView needed):
# quick to iterate on, and the base for sanitizer and fuzzing builds.
option(FOLDREMOVAL_BUILD_PLUGIN "Build the ParaView plugin and its pvbatch/GUI tests" ON)
if (FOLDREMOVAL_BUILD_PLUGIN)
  find_package(ParaView 5.11 REQUIRED)
endif ()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# SuiteSparse 5.x ships no CMake config: find CHOLMOD by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(FoldRemoval::CHOLMOD INTERFACE IMPORTED)
target_include_directories(FoldRemoval::CHOLMOD INTERFACE "${CHOLMOD_INCLUDE_DIR}")
target_link_libraries(FoldRemoval::CHOLMOD INTERFACE "${CHOLMOD_LIBRARY}" "${SUITESPARSE_CONFIG_LIBRARY}")

# Install where ParaView itself lives by default (/usr on Debian), so that the plugin lands in
# ParaView's own plugin directory. GNUInstallDirs must see the final prefix.
if (FOLDREMOVAL_BUILD_PLUGIN AND CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX "${ParaView_PREFIX_PATH}" CACHE PATH "Install prefix" FORCE)
endif ()
include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

# FOLDREMOVAL_SANITIZE (e.g. address;undefined): build everything with sanitizers
# (Scripts/run-sanitizers.sh). Must come before the first target.
include(CMake/FoldRemovalSanitizers.cmake)

# One set of warnings for every target of the project (its own code, not ParaView's headers).
add_library(FoldRemovalWarnings INTERFACE)
add_library(FoldRemoval::Warnings ALIAS FoldRemovalWarnings)
target_compile_options(FoldRemovalWarnings INTERFACE -Wall -Wextra -Wshadow)

# The VTK-free algorithms: a plain static library, unit-tested on its own.
add_subdirectory(Filters/Core)

if (FOLDREMOVAL_BUILD_PLUGIN)
paraview_plugin_scan(
  PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS  plugins
  ENABLE_BY_DEFAULT ON)
paraview_plugin_build(
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "${PARAVIEW_PLUGIN_SUBDIR}"
  PLUGINS_FILE_NAME "FoldRemoval.plugins.xml"
  INSTALL_HEADERS OFF
  PLUGINS ${plugins})

set(FOLDREMOVAL_PLUGIN_DIR "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/${PARAVIEW_PLUGIN_SUBDIR}/FoldRemoval")

# ParaView's executables read <their folder>/<name>.conf, a list of plugin configuration XML
# files (vtkPVPluginTracker::LoadPluginConfigurationXMLs); listing ours there makes
# "FoldRemoval" appear in Tools > Manage Plugins and work with LoadDistributedPlugin().
option(FOLDREMOVAL_REGISTER_WITH_PARAVIEW
  "On install, list the plugin in the .conf files beside ParaView's executables" ON)
if (FOLDREMOVAL_REGISTER_WITH_PARAVIEW)
  set(foldremoval_plugins_xml
    "${CMAKE_INSTALL_FULL_LIBDIR}/${PARAVIEW_PLUGIN_SUBDIR}/FoldRemoval.plugins.xml")
  set(foldremoval_conf_dir "${ParaView_PREFIX_PATH}/bin")
  configure_file(CMake/RegisterWithParaView.cmake.in
    "${CMAKE_BINARY_DIR}/RegisterWithParaView.cmake" @ONLY)
  install(SCRIPT "${CMAKE_BINARY_DIR}/RegisterWithParaView.cmake")
endif ()
endif ()

include(CTest)
if (BUILD_TESTING)
  add_subdirectory(Testing)
endif ()

# libFuzzer targets of the VTK-free entry points (option in CMake/FoldRemovalSanitizers.cmake).
if (FOLDREMOVAL_BUILD_FUZZERS)
  add_subdirectory(Testing/Fuzz)
endif ()
