// The files of identification: the CSV log (columns by name: t, theta1..n,
// dtheta1..n, tau1..n, optional ddtheta1..n; other columns are ignored) and
// the identification config (see README "Identification").
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "identification/excitation.h"
#include "identification/identify.h"
#include "identification/recording.h"
#include "io/json_reader.h"

namespace fassmc {

// Reads a log for a robot with `num_joints` joints. ConfigError naming the
// file, the column and the row: a missing column, a log for another number
// of joints, a non-finite value, time that does not increase or is irregular.
identification::Recording ReadRecording(const std::string& path, int num_joints);

// A library message about the log as a ConfigError naming the file, its
// "row N" (data rows from 1) turned into the file's row (the header is row 1).
ConfigError LogError(const std::string& path, const std::string& message);

// The identification config; a missing key takes the default.
identification::IdentifyOptions ReadIdentifyConfig(const std::string& path);
nlohmann::json IdentifyOptionsToJson(const identification::IdentifyOptions& opt);

}  // namespace fassmc
