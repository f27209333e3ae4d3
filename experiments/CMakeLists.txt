# The command line and its file bindings (JSON, CSV, figures), on top of the core.
add_library(fassmc_experiments
  io/json_archive.cc
  io/schema.cc
  io/scenario.cc
  io/csv.cc
  io/files.cc
  io/figures.cc
  io/run_output.cc
  simulate.cc
  compare.cc
  tune.cc
  validate.cc
  io/sha256.cc
  io/tuning_config.cc
  dynamics.cc
  identify.cc
  interrupt.cc
  io/identification_io.cc
  schema.cc
  io/study_config.cc
  io/fuzzy_files.cc
  fuzzy.cc
  front.cc
  scheduler.cc
  study.cc
)
target_include_directories(fassmc_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fassmc_experiments PUBLIC fassmc_core fassmc_tuning fassmc_identification nlohmann_json::nlohmann_json)

# With MPI (the top level's FASSMC_WITH_MPI), a study's jobs go to the
# ranks of mpirun; without, to local threads.
if(MPI_CXX_FOUND)
  target_sources(fassmc_experiments PRIVATE scheduler_mpi.cc)
  target_link_libraries(fassmc_experiments PRIVATE MPI::MPI_CXX)
  target_compile_definitions(fassmc_experiments PRIVATE FASSMC_WITH_MPI=1)
  message(STATUS "fassmc: MPI ${MPI_CXX_VERSION} found; a study runs on the ranks of mpirun")
else()
  message(STATUS "fassmc: built without MPI; a study runs on local threads")
endif()

add_executable(fassmc main.cc)
target_link_libraries(fassmc PRIVATE fassmc_experiments CLI11::CLI11)
set_target_properties(fassmc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(FASSMC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(bench)
endif()
