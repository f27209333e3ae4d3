#include "io/config_file.h"

#include <cctype>
#include <filesystem>

#include "io/scenario_keys.h"

namespace fassmc {
namespace {

struct Assignments {
  std::string config;
  std::vector<ConfigAssignment> list;
};
Assignments& CommandLine() {
  static Assignments a;
  return a;
}

// `path` split into its steps: a key, or an array index (key empty).
struct Step {
  std::string key;
  long index = -1;
};
std::vector<Step> Steps(const std::string& path) {
  const auto bad = [&](const std::string& why) { throw ConfigError("--set: " + path + ": " + why); };
  std::vector<Step> steps;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) bad("expected [INDEX] with a closing bracket");
      const std::string digits = path.substr(i + 1, close - i - 1);
      for (char c : digits) {
        if (!std::isdigit(static_cast<unsigned char>(c))) bad("expected a whole number in [" + digits + "]");
      }
      steps.push_back({"", std::stol(digits)});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    const size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) bad("expected a key between the dots");
    steps.push_back({key, -1});
    i = end == std::string::npos ? path.size() : (path[end] == '.' ? end + 1 : end);
    if (end != std::string::npos && path[end] == '.' && i == path.size()) bad("expected a key after the last dot");
  }
  if (steps.empty()) bad("expected a path");
  return steps;
}

std::string Prefix(const std::vector<Step>& steps, size_t n) {
  std::string p;
  for (size_t k = 0; k < n; ++k) {
    p += steps[k].key.empty() ? "[" + std::to_string(steps[k].index) + "]" : (p.empty() ? "" : ".") + steps[k].key;
  }
  return p;
}

// `variant` merged onto `base` (RFC 7386), or in place of it for a
// trajectory of another type.
nlohmann::json MergedSection(const std::string& key, const nlohmann::json& base, const nlohmann::json& variant) {
  if (!base.is_object() || !variant.is_object()) return variant;
  if (key == scenario_key::kTrajectory && variant.contains(scenario_key::kType) && variant.at(scenario_key::kType) != base.value(scenario_key::kType, nlohmann::json()))
    return variant;
  nlohmann::json merged = base;
  merged.merge_patch(variant);
  return merged;
}

void MergeVariants(const nlohmann::json& base, nlohmann::json* section) {
  if (!section->is_object() || !section->contains("scenarios") || !section->at("scenarios").is_array()) return;
  for (nlohmann::json& variant : section->at("scenarios")) {
    if (!variant.is_object()) continue;  // the reader names what is wrong with it
    for (const char* key : {scenario_key::kPlant, scenario_key::kTrajectory, scenario_key::kSim}) {
      if (!variant.contains(key)) continue;
      const nlohmann::json none = nlohmann::json::object();  // a base without it: the defaults
      variant[key] = MergedSection(key, base.contains(key) ? base.at(key) : none, variant.at(key));
    }
  }
}

}  // namespace

ConfigAssignment ParseAssignment(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set: expected PATH=VALUE (plant.m_p=0.5, trajectory.type=circle), got \"" + text + "\"");
  }
  ConfigAssignment a{text.substr(0, eq), {}};
  Steps(a.path);  // checks the path
  const std::string value = text.substr(eq + 1);
  a.value = nlohmann::json::parse(value, nullptr, /*allow_exceptions=*/false);
  if (a.value.is_discarded()) a.value = value;
  return a;
}

void ApplyAssignment(const ConfigAssignment& a, nlohmann::json* j) {
  const std::vector<Step> steps = Steps(a.path);
  nlohmann::json* at = j;
  for (size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const bool last = k + 1 == steps.size();
    const std::string here = k == 0 ? "the file" : Prefix(steps, k);
    if (s.key.empty()) {
      if (!at->is_array()) throw ConfigError("--set: " + a.path + ": " + here + " is not an array");
      if (s.index >= static_cast<long>(at->size())) {
        throw ConfigError("--set: " + a.path + ": " + here + " has " + std::to_string(at->size()) + " elements");
      }
      at = &(*at)[static_cast<size_t>(s.index)];
    } else {
      if (at->is_null()) *at = nlohmann::json::object();
      if (!at->is_object()) throw ConfigError("--set: " + a.path + ": " + here + " is " + JsonTypeName(*at) + ", not an object");
      if (last && a.value.is_null()) {
        at->erase(s.key);
        return;
      }
      at = &(*at)[s.key];
    }
  }
  *at = a.value;
}

void SetConfigAssignments(const std::string& config, const std::vector<std::string>& assignments) {
  Assignments& cl = CommandLine();
  cl.config = config;
  cl.list.clear();
  for (const std::string& text : assignments) cl.list.push_back(ParseAssignment(text));
}

void MergeVariantSections(nlohmann::json* file) {
  if (!file->is_object()) return;
  for (const char* section : {scenario_key::kTuning, scenario_key::kValidation}) {
    if (file->contains(section)) MergeVariants(*file, &(*file)[section]);
  }
  if (file->contains(scenario_key::kStudy) && file->at(scenario_key::kStudy).is_object() && file->at(scenario_key::kStudy).contains(scenario_key::kValidation)) {
    MergeVariants(*file, &(*file)[scenario_key::kStudy][scenario_key::kValidation]);
  }
}

JsonFile ReadConfigFile(const std::string& path) {
  JsonFile f = ReadJsonFile(path);
  const Assignments& cl = CommandLine();
  std::error_code ec;
  if (!cl.list.empty() && !cl.config.empty() && std::filesystem::equivalent(path, cl.config, ec)) {
    for (const ConfigAssignment& a : cl.list) ApplyAssignment(a, &f.json);
    f.text = f.json.dump(2) + "\n";
  }
  MergeVariantSections(&f.json);
  return f;
}

}  // namespace fassmc
