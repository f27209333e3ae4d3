// Strict reading of JSON configuration: an unknown key, a wrong type or a
// bad value is a ConfigError whose message names the file, the field and
// what was expected, e.g.
//   S.json: robot.m1: expected a number, got a string
// A missing key takes the documented default.
#pragma once

#include <nlohmann/json.hpp>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace fassmc {

// Bad user input; main() turns it into exit status 2 and one line.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Parses a JSON file; ConfigError when it cannot be read or parsed.
nlohmann::json ReadJsonFile(const std::string& path);

// A view of one JSON object at `path` inside `file`, which remembers the keys
// it was asked for so that Finish() can reject the others.
class JsonObject {
 public:
  JsonObject(const nlohmann::json& j, std::string file, std::string path);

  bool Has(const std::string& key) const;
  // Marks `key` as known without reading it.
  void Accept(const std::string& key) { used_.insert(key); }
  double Number(const std::string& key, double fallback);
  int Integer(const std::string& key, int fallback);
  std::string String(const std::string& key, const std::string& fallback);
  // An array of numbers; a single number is repeated `size` times when
  // size > 0. `size` > 0 also fixes the expected length.
  std::vector<double> Numbers(const std::string& key, const std::vector<double>& fallback,
                              int size = 0);
  std::vector<int> Integers(const std::string& key, const std::vector<int>& fallback, int size = 0);
  // A nested object (an empty one when absent).
  JsonObject Object(const std::string& key);
  // The elements of an array of objects.
  std::vector<JsonObject> Objects(const std::string& key);
  // Rejects every key not asked for; `context` says where it was expected.
  void Finish() const;

  // A ConfigError for `key` (or for this object when key is empty).
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  std::string Where(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return j_; }

 private:
  const nlohmann::json& Get(const std::string& key) const;
  nlohmann::json j_;
  std::string file_, path_;
  std::set<std::string> used_;
};

// Runs a core check that throws std::invalid_argument("field: what") and
// reports its complaint as a ConfigError under `obj`'s path.
template <class F>
void CheckUnder(const JsonObject& obj, F&& check) {
  try {
    check();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const auto colon = what.find(": ");
    if (colon == std::string::npos) obj.Fail("", what);
    obj.Fail(what.substr(0, colon), what.substr(colon + 2));
  }
}

// "a string", "an array", ... for error messages.
std::string JsonTypeName(const nlohmann::json& j);

}  // namespace fassmc
