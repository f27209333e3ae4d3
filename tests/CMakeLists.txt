include(GoogleTest)

# One helper adds a test binary; tests mirror the source folders. A binary
# holds the tests of one area, compiled as one unit (UNITY_BUILD): each test
# file alone spent most of its time parsing the same headers again.
function(fassmc_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fassmc_core GTest::gtest_main Ceres::ceres)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # -O1: the tests' own code is checks and small drivers (the libraries they
  # call keep -O3); full optimization of their templates took a third of the
  # build of a clean clone.
  target_compile_options(${name} PRIVATE -O1)
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 300)
endfunction()

# The model's properties on every mechanism: the largest unit, on its own.
fassmc_add_test(active_joint_model_test models/active_joint_model_test.cc)
# The shipped robots' URDF twins run through the same properties, read with the format library.
target_link_libraries(active_joint_model_test PRIVATE fassmc_io)
target_compile_definitions(active_joint_model_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The rigid-body-tree algorithms and their spatial algebra, against closed forms and derivatives,
# and the closed tree against a hand-written mechanism.
fassmc_add_test(tree_test models/tree_dynamics_test.cc models/closed_tree_test.cc models/tree_mechanism_test.cc)
# The rest of the core: trajectories, simulator, metrics, fuzzy systems,
# controllers, the optimizer's wrapper, and the layering of the sources.
fassmc_add_test(core_test
  trajectories/trajectory_test.cc sim/simulator_test.cc metrics/metrics_test.cc sim/loop_stages_test.cc
  common/parallel_test.cc optim/nlopt_minimize_test.cc layering_test.cc fuzzy/fuzzy_system_test.cc
  controllers/sliding_mode_test.cc)
target_compile_definitions(core_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

fassmc_add_test(tuning_test
  tuning/tunables_test.cc tuning/search_test.cc tuning/reverse_test.cc tuning/gradcheck_test.cc
  tuning/tuning_test.cc tuning/adjoint_test.cc)
target_link_libraries(tuning_test PRIVATE fassmc_io)
target_compile_definitions(tuning_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

fassmc_add_test(identification_test
  identification/identify_test.cc identification/filter_test.cc identification/excitation_test.cc
  identification/torque_model_test.cc identification/solve_test.cc identification/equation_error_test.cc
  identification/identifiability_test.cc identification/report_test.cc)
target_link_libraries(identification_test PRIVATE fassmc_identification)

# The file-format library in process: the archive, config overrides,
# checksums, fuzzy files, the gain set's declaration, figures, run records,
# the study folder's files, the URDF reader.
fassmc_add_test(io_test io/sha256_test.cc io/fuzzy_files_test.cc io/json_archive_test.cc io/config_file_test.cc
  io/tuning_config_test.cc io/figures_test.cc io/records_test.cc io/study_files_test.cc io/urdf_robot_test.cc
  io/urdf_twins_test.cc)
target_link_libraries(io_test PRIVATE fassmc_io)
target_compile_definitions(io_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The job system in process: fronts, dominance, the schedule, the reporter.
fassmc_add_test(jobs_test app/jobs/front_test.cc app/jobs/progress_test.cc app/jobs/scheduler_test.cc)
target_link_libraries(jobs_test PRIVATE fassmc_jobs)

# The tests that run the fassmc binary (tests/app/cli_fixture.h).
# They start it and read its files: nothing in them needs the optimizer,
# which would take 40 % of their build time.
fassmc_add_test(cli_test
  app/cli_test.cc app/tuning_cli_test.cc app/identify_cli_test.cc
  app/hardening_test.cc app/robot_log_test.cc app/outputs_test.cc
  app/fuzzy_cli_test.cc app/study_test.cc)
add_dependencies(cli_test fassmc)
target_link_libraries(cli_test PRIVATE fassmc_io nlohmann_json::nlohmann_json)
target_compile_options(cli_test PRIVATE -O0)
target_compile_definitions(cli_test PRIVATE
  FASSMC_BINARY="$<TARGET_FILE:fassmc>"
  FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  # What `fassmc --version` must print, from the project's own declaration.
  FASSMC_PROJECT_VERSION="${PROJECT_VERSION}")
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(cli_test PRIVATE FASSMC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# The benchmark binary must keep running (a smoke run; no timing is
# checked; built when FASSMC_BUILD_BENCHMARKS is on, as CI builds it): the dynamics, and once each benchmark that reads a file of the
# tree (the paper and Delta scenarios, the tuning job, the identification
# job), so that a moved file fails here rather than in a measurement.
if(FASSMC_BUILD_BENCHMARKS)
  add_test(NAME bench_smoke
    COMMAND fassmc_bench
            "--benchmark_filter=ForwardDynamics|PaperRunRk4$|DeltaCycleFassmcRk4$|TuningCost/1/|TuningCostAndGradient/1/|IdentifyEquationError|IdentifyLoggerFile"
            --benchmark_min_time=0.01)
endif()

# Every shipped config, and every file fassmc writes for another command,
# against the schemas of `fassmc schema`, by an independent validator.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME schema_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schemas.py
          $<TARGET_FILE:fassmc> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/schema_work)
set_tests_properties(schema_test PROPERTIES TIMEOUT 300)

# The docs (docs/README.md): every relative link and anchor of README.md and
# docs/ resolves, every docs/ page a source comment cites exists, every flag
# the docs show is in its command's --help; and the checker finds a broken
# link, a missing anchor and an unknown flag in a tree made to have them.
add_test(NAME docs_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py $<TARGET_FILE:fassmc> ${PROJECT_SOURCE_DIR})
# The pages of docs/ generated from the binary (the file kinds from their
# declarations, each command's --help) are what the generator writes now.
add_test(NAME docs_generated_test
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/generate-docs.py $<TARGET_FILE:fassmc> ${PROJECT_SOURCE_DIR}
          --check)
# No function of the libraries and the application longer than a screen.
add_test(NAME long_functions_test
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/long-functions.py)
set_tests_properties(long_functions_test PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME long_functions_self_test
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/long-functions.py --self-test)
# The shipped URDF robots run as their hand-written twins do (docs/urdf.md).
add_test(NAME urdf_twins_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/urdf/compare_twins.py $<TARGET_FILE:fassmc> ${PROJECT_SOURCE_DIR})
# No JSON key spelled twice in the libraries and the application.
add_test(NAME json_keys_test
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/json-keys.py)
add_test(NAME json_keys_self_test
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/json-keys.py --self-test)
add_test(NAME docs_checker_self_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py --self-test)

# The exported .fis and .fll files in fuzzylite, when it is installed
# (scripts/install-deps.sh installs it).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FUZZYLITE QUIET IMPORTED_TARGET fuzzylite)
endif()
if(FUZZYLITE_FOUND)
  fassmc_add_test(fuzzylite_reference_test io/fuzzylite_reference_test.cc)
  target_link_libraries(fuzzylite_reference_test PRIVATE fassmc_io PkgConfig::FUZZYLITE)
else()
  message(STATUS "fassmc: fuzzylite not found; the check of exported fuzzy systems in it is not built")
endif()

# The installed package as another CMake project uses it: cmake --install
# into a temporary prefix, then examples/downstream built against it and run
# (tests/install/downstream_test.sh says what else it checks).
add_test(NAME InstallTest.DownstreamExampleBuildsAndRuns
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/downstream_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER} $<CONFIG> ${CMAKE_GENERATOR})
set_tests_properties(InstallTest.DownstreamExampleBuildsAndRuns PROPERTIES TIMEOUT 300)
