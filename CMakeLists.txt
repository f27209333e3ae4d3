cmake_minimum_required(VERSION 3.22)
project(fassmc VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release is CMake's -O3 -DNDEBUG. -march=native is deliberately not used:
# binaries stay portable between the developer machines and CI.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(FASSMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FASSMC_BUILD_BENCHMARKS "Build the Google Benchmark binary" ON)
option(FASSMC_BUILD_FUZZERS "Build the libFuzzer targets (clang; see scripts/fuzz.sh)" OFF)
option(FASSMC_SANITIZE "AddressSanitizer and UndefinedBehaviorSanitizer everywhere, -O1 (scripts/sanitize.sh)" OFF)
if(FASSMC_SANITIZE)
  add_compile_options(-O1 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  # Under ASan, Eigen stops trusting malloc's 16-byte alignment and pads its
  # blocks itself, while Ceres (built without ASan) frees such blocks as
  # malloc's: a bad free. ASan's malloc is 16-byte aligned, so say so.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian package found by its CMake config; nothing is
# downloaded at configure or build time (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED CONFIG COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
find_package(CLI11 2 REQUIRED CONFIG)
find_package(Ceres 2.1 QUIET REQUIRED CONFIG)
find_package(NLopt 2.7 REQUIRED CONFIG)
# The URDF parser of the ROS ecosystem, for robots read from URDF files (io/).
find_package(urdfdom REQUIRED CONFIG)  # its config gives no version (Debian 12: 3.0.1)
# MPI is optional, and on where it is found: a study then spreads its jobs
# over the ranks of mpirun; without it, the same jobs run on local threads.
option(FASSMC_WITH_MPI "distribute a study's jobs over MPI ranks when started by mpirun" ON)
if(FASSMC_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# Version and commit, recorded in every run's outputs.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE FASSMC_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FASSMC_GIT_COMMIT)
  set(FASSMC_GIT_COMMIT "unknown")
endif()

include(GNUInstallDirs)
add_subdirectory(src)
add_subdirectory(tuning)
add_subdirectory(identification)
add_subdirectory(io)
add_subdirectory(app)
if(FASSMC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  add_subdirectory(bench)
endif()
# The installable package (cmake --install; see cmake/install.cmake).
include(cmake/install.cmake)

if(FASSMC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED CONFIG)
  add_subdirectory(tests)
endif()

if(FASSMC_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
