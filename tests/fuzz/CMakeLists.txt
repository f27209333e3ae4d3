# libFuzzer targets (clang only; scripts/fuzz.sh configures a build with
# -DFASSMC_BUILD_FUZZERS=ON and the sanitizers for every library).
foreach(target scenario tuning validation study identify robot gain_set trajectory csv_log fuzzy_snapshot fis fll)
  add_executable(fuzz_${target} fuzz_readers.cc)
  target_compile_definitions(fuzz_${target} PRIVATE FASSMC_FUZZ_TARGET="${target}"
                             FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${target} PRIVATE fassmc_io)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
