#include "io/json_reader.h"

#include <cmath>
#include <fstream>
#include <sstream>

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

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("parse error");
    throw ConfigError(path + ": not valid JSON (" + (pos == std::string::npos ? what : what.substr(pos)) + ")");
  }
}

JsonObject::JsonObject(const nlohmann::json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_null() && !j_.is_object()) {
    throw ConfigError(file_ + ": " + (path_.empty() ? "top level" : path_) +
                      ": expected an object, got " + JsonTypeName(j_));
  }
}

std::string JsonObject::Where(const std::string& key) const {
  if (key.empty()) return path_.empty() ? "top level" : path_;
  return path_.empty() ? key : path_ + "." + key;
}

void JsonObject::Fail(const std::string& key, const std::string& what) const {
  throw ConfigError(file_ + ": " + Where(key) + ": " + what);
}

bool JsonObject::Has(const std::string& key) const { return j_.is_object() && j_.contains(key); }

const nlohmann::json& JsonObject::Get(const std::string& key) const { return j_.at(key); }

double JsonObject::Number(const std::string& key, double fallback) {
  used_.insert(key);
  if (!Has(key)) return fallback;
  const auto& v = Get(key);
  if (!v.is_number()) Fail(key, "expected a number, got " + JsonTypeName(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) Fail(key, "expected a finite number");
  return d;
}

int JsonObject::Integer(const std::string& key, int fallback) {
  used_.insert(key);
  if (!Has(key)) return fallback;
  const auto& v = Get(key);
  if (!v.is_number_integer()) Fail(key, "expected an integer, got " + JsonTypeName(v));
  return v.get<int>();
}

std::string JsonObject::String(const std::string& key, const std::string& fallback) {
  used_.insert(key);
  if (!Has(key)) return fallback;
  const auto& v = Get(key);
  if (!v.is_string()) Fail(key, "expected a string, got " + JsonTypeName(v));
  return v.get<std::string>();
}

std::vector<double> JsonObject::Numbers(const std::string& key, const std::vector<double>& fallback,
                                        int size) {
  used_.insert(key);
  if (!Has(key)) return fallback;
  const auto& v = Get(key);
  if (v.is_number() && size > 0) return std::vector<double>(size, Number(key, 0.0));
  if (!v.is_array()) {
    Fail(key, std::string("expected ") + (size > 0 ? "a number or " : "") + "an array of numbers, got " +
                  JsonTypeName(v));
  }
  if (size > 0 && static_cast<int>(v.size()) != size) {
    std::ostringstream os;
    os << "expected " << size << " numbers, got " << v.size();
    Fail(key, os.str());
  }
  std::vector<double> out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) {
      Fail(key + "[" + std::to_string(i) + "]", "expected a number, got " + JsonTypeName(v[i]));
    }
    out.push_back(v[i].get<double>());
  }
  return out;
}

std::vector<int> JsonObject::Integers(const std::string& key, const std::vector<int>& fallback,
                                      int size) {
  used_.insert(key);
  if (!Has(key)) return fallback;
  const auto& v = Get(key);
  if (!v.is_array()) Fail(key, "expected an array of integers, got " + JsonTypeName(v));
  if (size > 0 && static_cast<int>(v.size()) != size) {
    Fail(key, "expected " + std::to_string(size) + " integers, got " + std::to_string(v.size()));
  }
  std::vector<int> out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number_integer()) {
      Fail(key + "[" + std::to_string(i) + "]", "expected an integer, got " + JsonTypeName(v[i]));
    }
    out.push_back(v[i].get<int>());
  }
  return out;
}

JsonObject JsonObject::Object(const std::string& key) {
  used_.insert(key);
  if (!Has(key)) return JsonObject(nlohmann::json::object(), file_, Where(key));
  const auto& v = Get(key);
  if (!v.is_object()) Fail(key, "expected an object, got " + JsonTypeName(v));
  return JsonObject(v, file_, Where(key));
}

std::vector<JsonObject> JsonObject::Objects(const std::string& key) {
  used_.insert(key);
  std::vector<JsonObject> out;
  if (!Has(key)) return out;
  const auto& v = Get(key);
  if (!v.is_array()) Fail(key, "expected an array of objects, got " + JsonTypeName(v));
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string at = key + "[" + std::to_string(i) + "]";
    if (!v[i].is_object()) Fail(at, "expected an object, got " + JsonTypeName(v[i]));
    out.emplace_back(v[i], file_, Where(at));
  }
  return out;
}

void JsonObject::Finish() const {
  if (!j_.is_object()) return;
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (!used_.count(it.key())) {
      std::string known;
      for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
      Fail(it.key(), "unknown key (expected one of: " + known + ")");
    }
  }
}

}  // namespace fassmc
