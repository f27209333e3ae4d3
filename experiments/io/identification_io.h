// The files of identification: the CSV log (columns by name: t, theta1..n,
// dtheta1..n, tau1..n, optional ddtheta1..n; other columns are ignored) and
// the identification config (see README "Identification").
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "identification/identify.h"
#include "identification/recording.h"
#include "io/json_archive.h"

namespace fassmc {

// Reads a log for a robot with `num_joints` joints. ConfigError naming the
// file, the column and the row: a missing column, a log for another number
// of joints, a non-finite value, time that does not increase or is irregular.
identification::Recording ReadRecording(const std::string& path, int num_joints);

// A bad value of the log at `path` as a ConfigError naming the file, the
// column and the file's row (the header is row 1, data rows follow).
ConfigError LogError(const std::string& path, const identification::RecordingError& e);

// The identification config; a missing key takes the default.
identification::IdentifyOptions ReadIdentifyConfig(const std::string& path);
// The settings as used: `free` and `priority` resolved.
nlohmann::json IdentifyOptionsToJson(const identification::IdentifyOptions& opt);

}  // namespace fassmc
