# The Google Benchmark binary (docs/benchmarks.md): the figures the docs
# give, measured in a Release build.
add_executable(fassmc_bench bench_main.cc)
target_link_libraries(fassmc_bench PRIVATE fassmc_io benchmark::benchmark)
target_compile_definitions(fassmc_bench PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(fassmc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
