# fassmc_io: the file formats (docs/layout.md). The archive that reads,
# writes and describes declared structs as JSON; the sections of every
# config file; CSV; atomic files and output folders; figures (gnuplot);
# SHA-256; fuzzy systems as snapshots, .fis and .fll; URDF robots (urdfdom). It sits on the core,
# tuning and identification (it declares their files) and includes nothing
# of the application.
add_library(fassmc_io
  config_error.cc
  config_file.cc
  json_archive.cc
  schema.cc
  scenario.cc
  csv.cc
  files.cc
  figures.cc
  run_output.cc
  run_record.cc
  sha256.cc
  tuning_config.cc
  identification_io.cc
  study_config.cc
  study_files.cc
  fuzzy_files.cc
  urdf_robot.cc
  urdf_loader.cc
)
target_include_directories(fassmc_io PUBLIC ${PROJECT_SOURCE_DIR})
# Compiled in units of six sources (UNITY_BUILD): each alone spent most of
# its time parsing the same headers (nlohmann/json, the model's).
set_target_properties(fassmc_io PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
target_link_libraries(fassmc_io PUBLIC fassmc_core fassmc_tuning fassmc_identification nlohmann_json::nlohmann_json
                      PRIVATE urdfdom::urdfdom_model)
