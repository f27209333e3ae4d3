include(GoogleTest)

# One helper adds a test binary; tests mirror the source folders.
function(fassmc_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fassmc_core GTest::gtest_main Ceres::ceres)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # -O1: the tests' own code is checks and small drivers (the libraries they
  # call keep -O3); full optimization of their templates took a third of the
  # build of a clean clone.
  target_compile_options(${name} PRIVATE -O1)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 300)
endfunction()

fassmc_add_test(active_joint_model_test models/active_joint_model_test.cc)
fassmc_add_test(trajectory_test trajectories/trajectory_test.cc)
fassmc_add_test(simulator_test sim/simulator_test.cc)
fassmc_add_test(metrics_test metrics/metrics_test.cc)
fassmc_add_test(loop_stages_test sim/loop_stages_test.cc)
fassmc_add_test(parallel_test common/parallel_test.cc)
fassmc_add_test(nlopt_minimize_test optim/nlopt_minimize_test.cc)
fassmc_add_test(layering_test layering_test.cc)
target_compile_definitions(layering_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A test that runs the fassmc binary (tests/experiments/cli_fixture.h).
function(fassmc_add_cli_test name)
  fassmc_add_test(${name} ${ARGN})
  add_dependencies(${name} fassmc)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  # They start the binary and read its files: nothing in them needs the
  # optimizer, which would take 40 % of their build time.
  target_compile_options(${name} PRIVATE -O0)
  target_compile_definitions(${name} PRIVATE
    FASSMC_BINARY="$<TARGET_FILE:fassmc>"
    FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

fassmc_add_cli_test(cli_test experiments/cli_test.cc)
target_link_libraries(cli_test PRIVATE fassmc_experiments)
# What `fassmc --version` must print, from the project's own declaration.
target_compile_definitions(cli_test PRIVATE FASSMC_PROJECT_VERSION="${PROJECT_VERSION}")
fassmc_add_test(sha256_test experiments/io/sha256_test.cc)
target_link_libraries(sha256_test PRIVATE fassmc_experiments)

# The benchmark binary must keep running (a smoke run; no timing is checked).
if(FASSMC_BUILD_BENCHMARKS)
  add_test(NAME bench_smoke
    COMMAND fassmc_bench --benchmark_filter=ForwardDynamics --benchmark_min_time=0.01)
endif()

fassmc_add_test(fuzzy_system_test fuzzy/fuzzy_system_test.cc)
fassmc_add_test(sliding_mode_test controllers/sliding_mode_test.cc)

fassmc_add_test(gradcheck_test tuning/gradcheck_test.cc)
target_link_libraries(gradcheck_test PRIVATE fassmc_tuning)
fassmc_add_test(tuning_test tuning/tuning_test.cc)
target_link_libraries(tuning_test PRIVATE fassmc_experiments)
target_compile_definitions(tuning_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fassmc_add_test(adjoint_test tuning/adjoint_test.cc)
target_link_libraries(adjoint_test PRIVATE fassmc_experiments)
target_compile_definitions(adjoint_test PRIVATE FASSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(t tunables_test search_test reverse_test)
  fassmc_add_test(${t} tuning/${t}.cc)
  target_link_libraries(${t} PRIVATE fassmc_tuning)
endforeach()

fassmc_add_cli_test(tuning_cli_test experiments/tuning_cli_test.cc)

foreach(t identify_test filter_test excitation_test torque_model_test solve_test equation_error_test
         identifiability_test report_test)
  fassmc_add_test(${t} identification/${t}.cc)
  target_link_libraries(${t} PRIVATE fassmc_identification)
endforeach()

fassmc_add_cli_test(identify_cli_test experiments/identify_cli_test.cc)
fassmc_add_cli_test(hardening_test experiments/hardening_test.cc)
fassmc_add_cli_test(robot_log_test experiments/robot_log_test.cc)
fassmc_add_cli_test(outputs_test experiments/outputs_test.cc)
fassmc_add_test(front_test experiments/front_test.cc)
target_link_libraries(front_test PRIVATE fassmc_experiments)
fassmc_add_cli_test(study_test experiments/study_test.cc)
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(study_test PRIVATE FASSMC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
target_link_libraries(robot_log_test PRIVATE fassmc_experiments fassmc_identification)

# Every shipped config, and every file fassmc writes for another command,
# against the schemas of `fassmc schema`, by an independent validator.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME schema_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schemas.py
          $<TARGET_FILE:fassmc> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/schema_work)
set_tests_properties(schema_test PROPERTIES TIMEOUT 300)

fassmc_add_test(fuzzy_files_test experiments/io/fuzzy_files_test.cc)
target_link_libraries(fuzzy_files_test PRIVATE fassmc_experiments)
fassmc_add_cli_test(fuzzy_cli_test experiments/fuzzy_cli_test.cc)
target_link_libraries(fuzzy_cli_test PRIVATE fassmc_experiments)
# The exported .fis and .fll files in fuzzylite, when it is installed
# (scripts/install-deps.sh installs it).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FUZZYLITE QUIET IMPORTED_TARGET fuzzylite)
endif()
if(FUZZYLITE_FOUND)
  fassmc_add_test(fuzzylite_reference_test experiments/io/fuzzylite_reference_test.cc)
  target_link_libraries(fuzzylite_reference_test PRIVATE fassmc_experiments PkgConfig::FUZZYLITE)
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
