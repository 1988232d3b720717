# FOLDREMOVAL_SANITIZE: a list of GCC/Clang sanitizers (e.g. "address;undefined") compiled
# into everything this project builds (Core, the VTK module, the plugin, tests, benchmarks).
# ParaView, VTK, Python and Qt stay uninstrumented. Scripts/run-sanitizers.sh configures
# such a build and runs the whole test suite in it.
#
# pvbatch, pvpython and paraview are not built with ASan, so the ASan runtime must be the
# first library loaded when they load the instrumented plugin: the tests then run with
# LD_PRELOAD=<the compiler's libasan> (FOLDREMOVAL_SANITIZER_TEST_ENV, used by
# Testing/CMakeLists.txt) and ASAN_OPTIONS/UBSAN_OPTIONS as below. Our own executables (unit
# tests, fuzzers) link FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE instead, which compiles the same
# options in, with leak detection on (gtest_discover_tests cannot pass a list of variables).

set(FOLDREMOVAL_SANITIZE "" CACHE STRING
  "Sanitizers to build with, a list such as address;undefined (empty: none)")

# FOLDREMOVAL_BUILD_FUZZERS: the libFuzzer targets of Testing/Fuzz (Scripts/run-fuzzers.sh).
# Clang only; everything is then compiled with libFuzzer's coverage instrumentation, and with
# ASan + UBSan unless FOLDREMOVAL_SANITIZE says otherwise.
option(FOLDREMOVAL_BUILD_FUZZERS "Build the libFuzzer fuzz targets in Testing/Fuzz (Clang only)" OFF)
if (FOLDREMOVAL_BUILD_FUZZERS)
  if (NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FOLDREMOVAL_BUILD_FUZZERS needs Clang's libFuzzer: configure a new build folder "
      "with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (see Scripts/run-fuzzers.sh).")
  endif ()
  if (NOT FOLDREMOVAL_SANITIZE)
    set(FOLDREMOVAL_SANITIZE "address;undefined" CACHE STRING
      "Sanitizers to build with, a list such as address;undefined (empty: none)" FORCE)
  endif ()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif ()

set(FOLDREMOVAL_SANITIZER_TEST_ENV "")
set(FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE "")
set(FOLDREMOVAL_TEST_TIMEOUT_FACTOR 1)
if (NOT FOLDREMOVAL_SANITIZE)
  return ()
endif ()

list(JOIN FOLDREMOVAL_SANITIZE "," foldremoval_sanitize_flags)
# Any UBSan finding must fail the run, not scroll past: no recovery.
add_compile_options("-fsanitize=${foldremoval_sanitize_flags}" -fno-omit-frame-pointer -g)
if ("undefined" IN_LIST FOLDREMOVAL_SANITIZE)
  add_compile_options(-fno-sanitize-recover=all)
endif ()
add_link_options("-fsanitize=${foldremoval_sanitize_flags}")

get_filename_component(foldremoval_suppressions "${CMAKE_CURRENT_LIST_DIR}/../Testing/Sanitizers" ABSOLUTE)
set(FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE "${foldremoval_suppressions}/SanitizerDefaults.cpp")
# halt_on_error / abort_on_error: a finding ends the process with a non-zero status (ctest
# fails the test) and prints the report on stderr. detect_leaks=0 for the ParaView
# executables: ParaView, Python and Qt leave allocations behind at exit by design; leaks in our
# own code are checked in our own executables (unit tests, LumenSurfaceAnalytic) instead.
# alloc_dealloc_mismatch=0: uninstrumented libraries (Qt, VTK's third parties) mix
# new[]/delete inside themselves, which ASan would report against them.
set(foldremoval_asan_common
  "halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=0:strict_string_checks=0")
set(foldremoval_ubsan_options
  "print_stacktrace=1:halt_on_error=1:suppressions=${foldremoval_suppressions}/ubsan.supp")
set(FOLDREMOVAL_SANITIZER_TEST_ENV
  "ASAN_OPTIONS=${foldremoval_asan_common}:detect_leaks=0:alloc_dealloc_mismatch=0:new_delete_type_mismatch=0"
  "UBSAN_OPTIONS=${foldremoval_ubsan_options}")

if ("address" IN_LIST FOLDREMOVAL_SANITIZE)
  execute_process(
    COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libasan.so
    OUTPUT_VARIABLE foldremoval_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  if (CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    execute_process(
      COMMAND "${CMAKE_CXX_COMPILER}" -print-file-name=libclang_rt.asan-x86_64.so
      OUTPUT_VARIABLE foldremoval_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif ()
  get_filename_component(foldremoval_libasan "${foldremoval_libasan}" REALPATH)
  if (NOT EXISTS "${foldremoval_libasan}")
    message(FATAL_ERROR "FOLDREMOVAL_SANITIZE=address: the compiler's ASan runtime was not "
      "found (${foldremoval_libasan}); install libasan (GCC) or libclang-rt-dev (Clang).")
  endif ()
  list(APPEND FOLDREMOVAL_SANITIZER_TEST_ENV "LD_PRELOAD=${foldremoval_libasan}")
  message(STATUS "FoldRemoval: sanitizers ${foldremoval_sanitize_flags}; ParaView tests preload ${foldremoval_libasan}")
endif ()

# Instrumented code runs 2-5x slower: give the tests that much more time.
set(FOLDREMOVAL_TEST_TIMEOUT_FACTOR 4)
