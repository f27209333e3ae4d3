// A config file as the readers see it (docs/formats.md, "Overrides"): the
// file, then the command line's `--set path=value` assignments, then each
// scenario variant's sections merged onto the base's (JSON Merge Patch,
// RFC 7386), so that a variant, like --set, names only what it changes.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "io/json_archive.h"

namespace fassmc {

// One `--set path=value`: `path` is keys joined by dots, with [k] for the
// k-th element of an array (`plant.m_p`, `tuning.scenarios[1].plant.m_p`);
// `value` is JSON when it parses as JSON, a string otherwise (`circle`);
// null removes the key, so that its default applies.
struct ConfigAssignment {
  std::string path;
  nlohmann::json value;
};
// ConfigError "--set: ..." when `text` is not PATH=VALUE.
ConfigAssignment ParseAssignment(const std::string& text);
// Sets `a` in `j`, making the objects on its path as needed; ConfigError
// naming the flag and the path when the path runs through a value that is
// not an object (or an array index out of range).
void ApplyAssignment(const ConfigAssignment& a, nlohmann::json* j);

// The command's --set assignments, given once by the command line before
// the command runs: they apply to the file named `config` (its --config).
void SetConfigAssignments(const std::string& config, const std::vector<std::string>& assignments);

// The sections `plant`, `trajectory` and `sim` of every scenario variant
// (tuning.scenarios, validation.scenarios, study.validation.scenarios)
// merged onto the file's own: an object merges key by key (null removes a
// key), anything else replaces. A trajectory of another `type` than the
// base's replaces the base's whole (the keys of one type mean nothing to
// another).
void MergeVariantSections(nlohmann::json* file);

// Reads a config file: ReadJsonFile, the --set assignments when `path` is
// the command's config (the text then becomes the assigned JSON, so that
// its digest tells the runs apart), and MergeVariantSections.
JsonFile ReadConfigFile(const std::string& path);

}  // namespace fassmc
