#include "io/json_archive.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace fassmc {

ConfigError::ConfigError(std::string file, std::string path, std::string message)
    : std::invalid_argument(file + ": " + (path.empty() ? "" : path + ": ") + message),
      file_(std::move(file)), path_(std::move(path)), message_(std::move(message)) {}

std::string JsonTypeName(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::boolean: return "a boolean";
    default: return "a number";
  }
}

JsonFile ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "", "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  JsonFile f{path, ss.str(), {}};
  try {
    f.json = nlohmann::json::parse(f.text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::string what = e.what();
    const auto pos = what.find("parse error");
    throw ConfigError(path, "", "not valid JSON (" + (pos == std::string::npos ? what : what.substr(pos)) + ")");
  }
  return f;
}

JsonReader::JsonReader(nlohmann::json j, std::string file, std::string path)
    : j_(std::move(j)), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_null() && !j_.is_object()) Fail("", "expected an object, got " + JsonTypeName(j_));
}

void JsonReader::Fail(const std::string& key, const std::string& message) const {
  const std::string where = Where(key);
  throw ConfigError(file_, where.empty() ? "top level" : where, message);
}

JsonReader JsonReader::Child(const std::string& key) {
  used_.insert(key);
  if (!Has(key)) return JsonReader(nlohmann::json::object(), file_, Where(key));
  const nlohmann::json& v = j_.at(key);
  if (!v.is_object()) Fail(key, "expected an object, got " + JsonTypeName(v));
  return JsonReader(v, file_, Where(key));
}

void JsonReader::Finish() const {
  if (!j_.is_object()) return;
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (used_.count(it.key())) continue;
    if (path_.empty() && it.key() == "$schema") continue;  // where an editor finds the file's schema
    std::string known;
    for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
    Fail(it.key(), "unknown key (expected one of: " + known + ")");
  }
}

double JsonReader::Number(const nlohmann::json& v, const std::string& key) const {
  if (!v.is_number()) Fail(key, "expected a number, got " + JsonTypeName(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) Fail(key, "expected a finite number");
  return d;
}

nlohmann::json SchemaWriter::Object(const std::string& description) const {
  nlohmann::json s{{"type", "object"}, {"properties", properties_}, {"additionalProperties", false}};
  if (!required_.empty()) s["required"] = required_;
  if (!description.empty()) s["description"] = description;
  return s;
}

}  // namespace fassmc
