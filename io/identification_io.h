// The files of identification: the CSV log (columns by name: t, theta1..n,
// dtheta1..n, tau1..n, optional ddtheta1..n, or as the config's `log`
// section maps them; other columns are ignored) and the identification
// config (docs/identification.md).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "identification/identify.h"
#include "identification/recording.h"
#include "io/json_archive.h"

namespace fassmc {

// Reads a log for a robot with `num_joints` joints: without `format`, the
// simulator's own columns in SI units; with it, the columns and units it
// names (its per-joint scales and offsets already checked against
// num_joints). ConfigError naming the file, the column and the row: a
// missing column, a log for another number of joints, a non-finite value,
// time that does not increase.
identification::Recording ReadRecording(const std::string& path, int num_joints,
                                        const identification::LogFormat* format = nullptr);

// A bad value of the log at `path` as a ConfigError naming the file, the
// column (the log's own name for it when `format` renames it) and the row.
ConfigError LogError(const std::string& path, const identification::RecordingError& e,
                     const identification::LogFormat* format = nullptr);

// The identification config; a missing key takes the default.
identification::IdentifyOptions ReadIdentifyConfig(const std::string& path);
// The settings as used: `free` and `priority` resolved.
nlohmann::json IdentifyOptionsToJson(const identification::IdentifyOptions& opt);

}  // namespace fassmc
