// JSON Schemas (draft 2020-12) of the files fassmc reads and writes, made
// from the same declarations the readers and writers use, for editors and
// validators.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace fassmc {

// The kinds: scenario, tuning, validation, study, identify, robot, gain-set,
// trajectory, fuzzy-snapshot, tune-checkpoint, tune-starts-checkpoint,
// tune-progress, gradcheck; and the results metrics, manifest,
// identification, excitation; and the files of a study folder:
// study-meta, calibration, study-request, study-record, front, scaling.
const std::vector<std::string>& SchemaNames();

// The schema of one kind; ConfigError for an unknown name.
nlohmann::json SchemaFor(const std::string& name);

}  // namespace fassmc
