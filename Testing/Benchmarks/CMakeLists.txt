# Benchmarks: executables to run by hand, not tests.
add_executable(BenchmarkCenterline BenchmarkCenterline.cpp)
target_link_libraries(BenchmarkCenterline PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
add_executable(BenchmarkStretch BenchmarkStretch.cpp)
target_include_directories(BenchmarkStretch PRIVATE ../Core/Helpers)
target_link_libraries(BenchmarkStretch PRIVATE FoldRemoval::Core FoldRemoval::Warnings)
