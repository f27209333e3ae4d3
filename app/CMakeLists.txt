# The application (docs/layout.md), in four layers, each a target that links
# only downward:
#   jobs/       the job system: the scheduler (local threads or MPI ranks),
#               fronts (dominance, hypervolume, leaders), the interrupt flag
#   workflows/  what several commands run: controllers on a scenario, a
#               validation, a tuning run
#   commands/   one file per subcommand
#   cli/        main: the command line (CLI11), the only catch-all
add_library(fassmc_jobs jobs/scheduler.cc jobs/front.cc jobs/interrupt.cc jobs/progress.cc)
target_include_directories(fassmc_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fassmc_jobs PUBLIC fassmc_core)
# With MPI (the top level's FASSMC_WITH_MPI), a study's jobs go to the
# ranks of mpirun; without, to local threads.
if(MPI_CXX_FOUND)
  target_sources(fassmc_jobs PRIVATE jobs/scheduler_mpi.cc)
  target_link_libraries(fassmc_jobs PRIVATE MPI::MPI_CXX)
  target_compile_definitions(fassmc_jobs PRIVATE FASSMC_WITH_MPI=1)
  message(STATUS "fassmc: MPI ${MPI_CXX_VERSION} found; a study runs on the ranks of mpirun")
else()
  message(STATUS "fassmc: built without MPI; a study runs on local threads")
endif()

add_library(fassmc_workflows workflows/validation.cc workflows/tune_run.cc workflows/comparison.cc)
target_link_libraries(fassmc_workflows PUBLIC fassmc_io fassmc_jobs)

add_library(fassmc_commands
  commands/simulate.cc
  commands/compare.cc
  commands/tune.cc
  commands/validate.cc
  commands/study.cc
  commands/dynamics.cc
  commands/identify.cc
  commands/fuzzy.cc
  commands/schema.cc
)
target_link_libraries(fassmc_commands PUBLIC fassmc_workflows)
# Each layer's sources compile in units (UNITY_BUILD): the commands instantiate
# the same workflows for every mechanism, and alone each parsed the same headers.
set_target_properties(fassmc_jobs fassmc_workflows PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_target_properties(fassmc_commands PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)

add_executable(fassmc cli/main.cc)
target_link_libraries(fassmc PRIVATE fassmc_commands CLI11::CLI11)
set_target_properties(fassmc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
