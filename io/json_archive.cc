#include "io/json_archive.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <vector>
#include <sstream>

#include "io/files.h"

namespace fassmc {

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

namespace {

// Deeper nesting is bad input: the file's structure, not a number of items,
// bounds what a parse costs (and a recursive copy's stack).
constexpr int kMaxJsonDepth = 64;
// What fassmc reads as JSON: configs, gain sets, checkpoints, study records.
constexpr std::uintmax_t kMaxJsonBytes = std::uintmax_t{256} << 20;

// The path of the key being parsed ("robot.m1", "tuning.scenarios[...]").
std::string KeyPath(const std::vector<std::string>& keys) {
  std::string p;
  for (const auto& k : keys) {
    if (k.empty()) continue;
    p += (p.empty() ? "" : ".") + k;
  }
  return p;
}

}  // namespace

JsonFile ReadJsonFile(const std::string& path) {
  JsonFile f{path, ReadTextFile(path, "JSON file", kMaxJsonBytes), {}};
  // Per open object the keys seen (a repeated key is an error, not resolved
  // silently), and the key each level sits under.
  std::vector<std::set<std::string>> seen;
  std::vector<std::string> keys;
  using Event = nlohmann::json::parse_event_t;
  auto check = [&](int depth, Event event, nlohmann::json& parsed) {
    if (depth > kMaxJsonDepth) {
      throw ConfigError(path, KeyPath(keys), "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    switch (event) {
      case Event::object_start:
        seen.emplace_back();
        keys.emplace_back();
        break;
      case Event::array_start:
        keys.emplace_back();
        break;
      case Event::key: {
        const std::string k = parsed.get<std::string>();
        if (!seen.empty() && !seen.back().insert(k).second) {
          keys.back() = k;
          throw ConfigError(path, KeyPath(keys), "duplicate key (each key may appear once in an object)");
        }
        if (!keys.empty()) keys.back() = k;
        break;
      }
      case Event::object_end:
        if (!seen.empty()) seen.pop_back();
        if (!keys.empty()) keys.pop_back();
        break;
      case Event::array_end:
        if (!keys.empty()) keys.pop_back();
        break;
      default:
        break;
    }
    return true;
  };
  try {
    f.json = nlohmann::json::parse(f.text, check);
  } catch (const nlohmann::json::exception& e) {
    const std::string what = e.what();
    const auto pos = what.find("parse error");
    const auto overflow = what.find("number overflow");
    const std::string why = pos != std::string::npos        ? what.substr(pos)
                            : overflow != std::string::npos ? what.substr(overflow) + ": beyond the range of a double"
                                                            : what;
    throw ConfigError(path, "", "not valid JSON (" + why + ")");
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

// An int: an integer JSON number within int's range.
int JsonReader::Integer(const nlohmann::json& v, const std::string& key) const {
  Expect(v.is_number_integer(), v, key, "an integer");
  // Beyond int it would wrap: 4294967301 is not 5.
  const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= 2147483647ull
                                           : v.get<std::int64_t>() >= -2147483648ll && v.get<std::int64_t>() <= 2147483647ll;
  if (!fits) Fail(key, "expected an integer from -2147483648 to 2147483647, got " + v.dump());
  return v.get<int>();
}

// The complaint of a value of the wrong JSON type.
void JsonReader::Expect(bool ok, const nlohmann::json& v, const std::string& key, const char* what) const {
  if (!ok) Fail(key, std::string("expected ") + what + ", got " + JsonTypeName(v));
}

nlohmann::json SchemaWriter::Object(const std::string& description) const {
  nlohmann::json s{{"type", "object"}, {"properties", properties_}, {"additionalProperties", false}};
  if (!required_.empty()) s["required"] = required_;
  if (!description.empty()) s["description"] = description;
  return s;
}

}  // namespace fassmc
