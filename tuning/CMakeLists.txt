# fassmc_tuning: the differentiable closed-loop cost, its exact gradient
# (Jets through the sampled-data loop), its check against central differences,
# and the search (the core's NLopt wrapper). Uses the core.
add_library(fassmc_tuning
  tunables.cc
  problem.cc
  problem_forward.cc
  problem_adjoint.cc
  search.cc
  gradcheck.cc
)
target_include_directories(fassmc_tuning PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fassmc>)
target_link_libraries(fassmc_tuning PUBLIC fassmc_core Ceres::ceres)
# The Jet arithmetic of the gradient must be inlined to be fast (not in the
# sanitizer build: instrumented, such inlining takes a quarter of an hour).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT FASSMC_SANITIZE)
  set_source_files_properties(problem.cc problem_forward.cc problem_adjoint.cc PROPERTIES COMPILE_OPTIONS "-finline-limit=2000;--param=inline-unit-growth=400")
endif()
# The small sources as one unit (UNITY_BUILD), the tuning problem's three apart.
set_target_properties(fassmc_tuning PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(problem.cc problem_forward.cc problem_adjoint.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(fassmc_tuning PROPERTIES EXPORT_NAME tuning)
add_library(fassmc::tuning ALIAS fassmc_tuning)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fassmc/tuning
  FILES_MATCHING PATTERN "*.h")
