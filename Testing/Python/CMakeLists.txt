# Tests that load the built plugin in pvbatch / pvpython / the GUI and assert on numbers.
find_program(PVBATCH_EXECUTABLE pvbatch REQUIRED)
find_program(PVPYTHON_EXECUTABLE pvpython REQUIRED)
find_program(PARAVIEW_EXECUTABLE paraview REQUIRED)
set(FOLDREMOVAL_PLUGIN_FILE "${FOLDREMOVAL_PLUGIN_DIR}/FoldRemoval.so")
set(FOLDREMOVAL_TEST_ENV
  "FOLDREMOVAL_PLUGIN=${FOLDREMOVAL_PLUGIN_FILE}"
  "FOLDREMOVAL_BASELINES=${CMAKE_CURRENT_SOURCE_DIR}/../Data/Baseline"
  "FOLDREMOVAL_TEST_OUTPUT=${PROJECT_BINARY_DIR}/Testing/Output"
  # The tests' helpers (foldremoval_testing.py) and the main job's package (foldremoval_job).
  "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}:${PROJECT_SOURCE_DIR}/Scripts"
  "OMPI_MCA_btl_vader_single_copy_mechanism=none"
  ${FOLDREMOVAL_SANITIZER_TEST_ENV})
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/Testing/Output")
# The client-server test starts pvserver and pvpython from pvpython's folder.
list(APPEND FOLDREMOVAL_TEST_ENV "FOLDREMOVAL_PVPYTHON=${PVPYTHON_EXECUTABLE}")

# mpiexec for the MPI tests (ParaView's MPI). Open MPI refuses to run as root, and 2 ranks on
# fewer cores, unless told to: as root those flags are added (decided when configuring).
find_package(MPI REQUIRED COMPONENTS C)
set(FOLDREMOVAL_MPIEXEC_FLAGS)
execute_process(COMMAND id -u OUTPUT_VARIABLE foldremoval_uid OUTPUT_STRIP_TRAILING_WHITESPACE)
execute_process(COMMAND "${MPIEXEC_EXECUTABLE}" --version
  OUTPUT_VARIABLE foldremoval_mpiexec_version ERROR_VARIABLE foldremoval_mpiexec_version)
if (foldremoval_uid STREQUAL "0" AND foldremoval_mpiexec_version MATCHES "Open MPI|OpenRTE")
  list(APPEND FOLDREMOVAL_MPIEXEC_FLAGS --allow-run-as-root --oversubscribe)
endif ()

# The sections of a test script, "<n>_<name>": the functions marked "@ft.section", numbered
# from 1 in the order they are defined (as foldremoval_testing.run_sections numbers them).
function (foldremoval_script_sections script_path out)
  file(STRINGS "${script_path}" lines REGEX "^(@ft\\.section|def [A-Za-z0-9_]+)")
  set(sections)
  set(marked FALSE)
  set(number 0)
  foreach (line IN LISTS lines)
    if (line MATCHES "^@ft\\.section")
      set(marked TRUE)
    elseif (marked AND line MATCHES "^def ([A-Za-z0-9_]+)")
      math(EXPR number "${number} + 1")
      list(APPEND sections "${number}_${CMAKE_MATCH_1}")
      set(marked FALSE)
    endif ()
  endforeach ()
  set("${out}" "${sections}" PARENT_SCOPE)
endfunction ()

# foldremoval_add_python_test(<name> <script> [PVPYTHON|GUI|MPI [SYMMETRIC]] [LABELS ...])
# MPI: pvbatch under mpiexec with 2 ranks; SYMMETRIC: pvbatch --symmetric (the script runs on
# every rank, as the main job's cohort mode needs). A script made of sections (foldremoval_testing.py)
# gives one test per section, <name>.<n>_<section>, which runs the script with that argument;
# any other script gives the one test <name>.
function (foldremoval_add_python_test name script)
  cmake_parse_arguments(arg "PVPYTHON;GUI;MPI;SYMMETRIC" "" "LABELS" ${ARGN})
  set(script_path "${CMAKE_CURRENT_SOURCE_DIR}/${script}")
  if (arg_GUI)
    set(command "${PARAVIEW_EXECUTABLE}" --dr "--script=${script_path}" --exit)
  elseif (arg_PVPYTHON)
    set(command "${PVPYTHON_EXECUTABLE}" --force-offscreen-rendering "${script_path}")
  elseif (arg_MPI)
    set(symmetric)
    if (arg_SYMMETRIC)
      set(symmetric --symmetric)
    endif ()
    set(command "${MPIEXEC_EXECUTABLE}" ${MPIEXEC_NUMPROC_FLAG} 2 ${FOLDREMOVAL_MPIEXEC_FLAGS} ${MPIEXEC_PREFLAGS}
      "${PVBATCH_EXECUTABLE}" ${MPIEXEC_POSTFLAGS} ${symmetric} --force-offscreen-rendering "${script_path}")
  else ()
    set(command "${PVBATCH_EXECUTABLE}" --force-offscreen-rendering "${script_path}")
  endif ()
  # Adding or renaming a section re-registers the tests.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${script_path}")
  foldremoval_script_sections("${script_path}" sections)
  if (sections AND arg_GUI)
    # paraview --script=... takes no arguments for the script.
    message(FATAL_ERROR "${script}: a GUI test script cannot be made of sections")
  endif ()
  set(tests)
  if (sections)
    foreach (section IN LISTS sections)
      add_test(NAME "${name}.${section}" COMMAND ${command} "${section}")
      list(APPEND tests "${name}.${section}")
    endforeach ()
  else ()
    add_test(NAME "${name}" COMMAND ${command})
    list(APPEND tests "${name}")
  endif ()
  math(EXPR timeout "600 * ${FOLDREMOVAL_TEST_TIMEOUT_FACTOR}")
  set_tests_properties(${tests} PROPERTIES
    ENVIRONMENT "${FOLDREMOVAL_TEST_ENV}"
    LABELS "python;${arg_LABELS}"
    TIMEOUT ${timeout}
    # A Python exception or a failed assertion must fail the test even where the
    # executable's exit code would not say so.
    FAIL_REGULAR_EXPRESSION "Traceback|AssertionError|FOLDREMOVAL TEST FAILED")
  if (arg_MPI)
    set_tests_properties(${tests} PROPERTIES PROCESSORS 2)
  endif ()
endfunction ()

foldremoval_add_python_test(PluginLoads TestPluginLoads.py)
# The README's first example and the sample files of Data/.
foldremoval_add_python_test(SampleData TestSampleData.py)
foldremoval_add_python_test(FoldPhantom TestFoldPhantom.py)
foldremoval_add_python_test(FoldMetrics TestFoldMetrics.py)
foldremoval_add_python_test(FeatureDetection TestFeatureDetection.py)
foldremoval_add_python_test(ColonCTPhantom TestColonCTPhantom.py)
foldremoval_add_python_test(ColonCTPhantomRealistic TestColonCTPhantomRealistic.py)
foldremoval_add_python_test(ColonSegments TestColonSegments.py)
foldremoval_add_python_test(ColonLumenSurface TestColonLumenSurface.py)
foldremoval_add_python_test(ColonCenterline TestColonCenterline.py)
foldremoval_add_python_test(ColonFlatten TestColonFlatten.py)
foldremoval_add_python_test(MapToColon TestMapToColon.py)
foldremoval_add_python_test(QuasistaticStretch TestQuasistaticStretch.py)
foldremoval_add_python_test(CTSheetStretch TestCTSheetStretch.py)
foldremoval_add_python_test(SheetDistortion TestSheetDistortion.py)
foldremoval_add_python_test(WallIntensity TestWallIntensity.py)
foldremoval_add_python_test(FilterProgress TestFilterProgress.py)
foldremoval_add_python_test(GUIMenusAndApply TestGUI.py GUI LABELS gui)
foldremoval_add_python_test(RenderFoldPhantom TestRenderFoldPhantom.py LABELS rendering)
foldremoval_add_python_test(MainJob TestMainJob.py)
# MainJobState opens the state file MainJob writes.
set_tests_properties(MainJob PROPERTIES FIXTURES_SETUP MainJobResults)
foldremoval_add_python_test(MainJobState TestMainJobState.py LABELS rendering)
set_tests_properties(MainJobState PROPERTIES FIXTURES_REQUIRED MainJobResults)
foldremoval_add_python_test(MainJobDistortion TestMainJobDistortion.py)
foldremoval_script_sections("${CMAKE_CURRENT_SOURCE_DIR}/TestMainJobDistortion.py" distortion_sections)
foreach (section IN LISTS distortion_sections)
  set_tests_properties("MainJobDistortion.${section}" PROPERTIES FIXTURES_REQUIRED MainJobResults)
endforeach ()
# The reader's pick on the sheet shown in the 3-D and CT slice views of the job's state.
foldremoval_add_python_test(GUIReading TestGUIReading.py GUI LABELS gui)
set_tests_properties(GUIReading PROPERTIES FIXTURES_REQUIRED MainJobResults)
foldremoval_add_python_test(MainJobInputs TestMainJobInputs.py)
# DICOM series in every patient position and an oblique orientation, and bad DICOM folders.
foldremoval_add_python_test(DICOMInput TestDICOMInput.py)
# Candidates reads the polyp candidates and pictures MainJob writes (and runs its own job).
foldremoval_add_python_test(Candidates TestCandidates.py LABELS rendering)
foldremoval_script_sections("${CMAKE_CURRENT_SOURCE_DIR}/TestCandidates.py" foldremoval_candidate_tests)
list(TRANSFORM foldremoval_candidate_tests PREPEND "Candidates.")
set_tests_properties(${foldremoval_candidate_tests} PROPERTIES FIXTURES_REQUIRED MainJobResults)
# Cohort mode: serially (its results are the reference of the 2-rank run), on 2 MPI ranks
# (pvbatch --symmetric), and refused under MPI without --symmetric. One BLAS thread: the same
# arithmetic in every run, so the numbers compare equal.
foldremoval_add_python_test(MainJobCohort TestMainJobCohort.py LABELS mpi)
foldremoval_add_python_test(MainJobCohortTwoRanks TestMainJobCohortMPI.py MPI SYMMETRIC LABELS mpi)
foldremoval_add_python_test(MainJobCohortNotSymmetric TestMainJobCohortNotSymmetric.py MPI LABELS mpi)
get_property(foldremoval_cohort_tests DIRECTORY PROPERTY TESTS)
list(FILTER foldremoval_cohort_tests INCLUDE REGEX "^MainJobCohort")
set_property(TEST ${foldremoval_cohort_tests} APPEND PROPERTY ENVIRONMENT "OPENBLAS_NUM_THREADS=1" "OMP_NUM_THREADS=1")
get_property(foldremoval_cohort_serial DIRECTORY PROPERTY TESTS)
list(FILTER foldremoval_cohort_serial INCLUDE REGEX "^MainJobCohort\\.")
# Its sections share one output folder (the first deletes it and runs the cohort into it, the
# second runs it again there): never two at a time.
set_tests_properties(${foldremoval_cohort_serial} PROPERTIES FIXTURES_SETUP MainJobCohortReference
  RESOURCE_LOCK MainJobCohortSerialOutput)
get_property(foldremoval_cohort_mpi DIRECTORY PROPERTY TESTS)
list(FILTER foldremoval_cohort_mpi INCLUDE REGEX "^MainJobCohortTwoRanks")
set_tests_properties(${foldremoval_cohort_mpi} PROPERTIES FIXTURES_REQUIRED MainJobCohortReference)
foldremoval_add_python_test(MainJobRealistic TestMainJobRealistic.py)
# Parallel: the same pipelines serially (the reference) and on 2 MPI ranks; client-server.
foldremoval_add_python_test(ParallelSerialReference TestParallel.py LABELS mpi)
set_tests_properties(ParallelSerialReference PROPERTIES FIXTURES_SETUP ParallelReference)
foldremoval_add_python_test(ParallelTwoRanks TestParallel.py MPI LABELS mpi)
set_tests_properties(ParallelTwoRanks PROPERTIES FIXTURES_REQUIRED ParallelReference)
# One BLAS thread in both: the same arithmetic, so even iteration counts compare equal.
set_property(TEST ParallelSerialReference ParallelTwoRanks APPEND PROPERTY ENVIRONMENT
  "OPENBLAS_NUM_THREADS=1" "OMP_NUM_THREADS=1")
foldremoval_add_python_test(ClientServer TestClientServer.py PVPYTHON LABELS clientserver)

