# fassmc_core: models, kinematics, dynamics, trajectories, the sampled-data
# simulator, metrics, the NLopt wrapper and ParallelFor. It depends on
# Eigen, SUNDIALS and NLopt only, and knows nothing of tuning/,
# identification/ or experiments/.

# Mechanisms are discovered: every header in models/mechanisms/ that declares
# FASSMC_REGISTER_MECHANISM(Name) is added to the generated list, so a new
# mechanism is one new file there and nothing else changes.
file(GLOB FASSMC_MECHANISM_HEADERS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/models/mechanisms/*.h)
list(SORT FASSMC_MECHANISM_HEADERS)
set(FASSMC_MECHANISM_INCLUDES "")
set(FASSMC_MECHANISM_NAMES "")
foreach(header ${FASSMC_MECHANISM_HEADERS})
  file(STRINGS ${header} lines REGEX "^FASSMC_REGISTER_MECHANISM\\([A-Za-z0-9_]+\\)")
  foreach(line ${lines})
    string(REGEX REPLACE "^FASSMC_REGISTER_MECHANISM\\(([A-Za-z0-9_]+)\\).*" "\\1" name "${line}")
    file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${header})
    string(APPEND FASSMC_MECHANISM_INCLUDES "#include \"${rel}\"\n")
    string(APPEND FASSMC_MECHANISM_NAMES " X(${name})")
  endforeach()
endforeach()
if(FASSMC_MECHANISM_NAMES STREQUAL "")
  message(FATAL_ERROR "no mechanism found in src/models/mechanisms/")
endif()
set(FASSMC_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
configure_file(models/mechanism_list.h.in ${FASSMC_GENERATED_DIR}/models/mechanism_list.h @ONLY)
configure_file(common/version.h.in ${FASSMC_GENERATED_DIR}/common/version.h @ONLY)

find_package(Threads REQUIRED)
add_library(fassmc_core
  models/robot_params.cc
  fuzzy/fuzzy_system.cc
  controllers/sliding_mode.cc
  controllers/controller_instances.cc
  models/mechanism_instances.cc
  models/tree/closed_tree_check.cc
  trajectories/trajectory.cc
  sim/plant.cc
  sim/simulator.cc
  sim/cvode_integrator.cc
  optim/nlopt_minimize.cc
  common/parallel.cc
)
# Headers are included by their path below src/ ("sim/simulator.h"); an
# installed tree keeps that layout under include/fassmc (cmake/install.cmake).
target_include_directories(fassmc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${FASSMC_GENERATED_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fassmc>)
target_link_libraries(fassmc_core
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
          NLopt::nlopt Threads::Threads)
# The controllers run inside the tuning problems' cost, whose units are
# compiled with deep inlining (tuning/CMakeLists.txt); their one copy gets
# the same (not in the sanitizer build).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT FASSMC_SANITIZE)
  set_source_files_properties(controllers/controller_instances.cc PROPERTIES
    COMPILE_OPTIONS "-finline-limit=2000;--param=inline-unit-growth=400")
endif()
# The small sources compile as one unit (UNITY_BUILD): alone, each spent
# most of its time parsing the same headers; the template instantiations of
# every mechanism stay apart, to compile in parallel.
set_target_properties(fassmc_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(controllers/controller_instances.cc models/mechanism_instances.cc sim/simulator.cc
  sim/cvode_integrator.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(fassmc_core PROPERTIES EXPORT_NAME core)
add_library(fassmc::core ALIAS fassmc_core)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ ${FASSMC_GENERATED_DIR}/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fassmc FILES_MATCHING PATTERN "*.h")
