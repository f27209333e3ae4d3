# fassmc_identification: recordings, the zero-phase filter, the Ceres
# equation-error and output-error fits, identifiability, excitation design.
# Uses the core only.
add_library(fassmc_identification
  recording.cc
  filter.cc
  torque_model.cc
  solve.cc
  equation_error.cc
  output_error.cc
  identifiability.cc
  report.cc
  identify.cc
  excitation.cc
)
target_include_directories(fassmc_identification PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fassmc>)
target_link_libraries(fassmc_identification PUBLIC fassmc_core Ceres::ceres)
# The Jet arithmetic of the model's torques and of the shooting residuals
# must be inlined to be fast (not in the sanitizer build, where it is slow to compile).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT FASSMC_SANITIZE)
  set_source_files_properties(torque_model.cc output_error.cc PROPERTIES
    COMPILE_OPTIONS "-finline-limit=2000;--param=inline-unit-growth=400")
endif()
# The small sources as one unit (UNITY_BUILD), the two that instantiate the
# mechanisms' Jets apart.
set_target_properties(fassmc_identification PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(torque_model.cc output_error.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(fassmc_identification PROPERTIES EXPORT_NAME identification)
add_library(fassmc::identification ALIAS fassmc_identification)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fassmc/identification
  FILES_MATCHING PATTERN "*.h")
