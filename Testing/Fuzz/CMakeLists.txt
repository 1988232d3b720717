# libFuzzer targets of the VTK-free Core entry points that take a mesh, the seed generator,
# and one ctest per target that runs it over its seeds and the saved reproducers once
# (Scripts/run-fuzzers.sh does the real fuzzing). Configured only with
# FOLDREMOVAL_BUILD_FUZZERS=ON (Clang; see CMake/FoldRemovalSanitizers.cmake).
set(foldremoval_fuzz_targets TriangleMesh SurfaceCurvature Flatten QuasistaticStretch FeatureMetrics EdgeCollapse CapFlip)

add_executable(MakeFuzzSeeds MakeFuzzSeeds.cpp ${FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE})
target_link_libraries(MakeFuzzSeeds PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
set(foldremoval_seed_dir "${CMAKE_CURRENT_BINARY_DIR}/Seeds")
add_custom_command(OUTPUT "${foldremoval_seed_dir}/stamp"
  COMMAND "${CMAKE_COMMAND}" -E rm -rf "${foldremoval_seed_dir}"
  COMMAND MakeFuzzSeeds "${foldremoval_seed_dir}"
  COMMAND "${CMAKE_COMMAND}" -E touch "${foldremoval_seed_dir}/stamp"
  DEPENDS MakeFuzzSeeds
  COMMENT "Writing the fuzz seed corpus")
add_custom_target(FuzzSeeds ALL DEPENDS "${foldremoval_seed_dir}/stamp")

foreach (target IN LISTS foldremoval_fuzz_targets)
  add_executable(Fuzz${target} Fuzz${target}.cpp ${FOLDREMOVAL_SANITIZER_DEFAULTS_SOURCE})
  target_link_libraries(Fuzz${target} PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
  target_link_options(Fuzz${target} PRIVATE -fsanitize=fuzzer)
  if (BUILD_TESTING)
    # Every seed and saved reproducer once: a quick regression check, not fuzzing.
    set(inputs "${foldremoval_seed_dir}/${target}")
    if (IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/Reproducers/${target}")
      list(APPEND inputs "${CMAKE_CURRENT_SOURCE_DIR}/Reproducers/${target}")
    endif ()
    add_test(NAME Fuzz${target}Corpus COMMAND Fuzz${target} -runs=0 ${inputs})
    set_tests_properties(Fuzz${target}Corpus PROPERTIES LABELS "fuzz" TIMEOUT 300)
  endif ()
endforeach ()
