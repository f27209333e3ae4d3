// JSON at the edge: the archives that walk a struct's one declaration
// (Serialize, common/fields.h) to read it strictly from a file, write it back
// resolved, and describe it as JSON Schema (draft 2020-12).
//
// Reading: an unknown key, a wrong type or a bad value is a ConfigError that
// carries the file, the field's path (`robot.m1`, `tuning.scenarios[0].plant.m_p`)
// and the complaint as data; main() prints them as one line,
//   S.json: robot.m1: expected a number, got a string
// A missing key keeps the struct's default.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "common/fields.h"
#include "io/config_error.h"

namespace fassmc {

// A JSON file as read: its bytes (for a digest) and its parsed content.
struct JsonFile {
  std::string path, text;
  nlohmann::json json;
};
// ConfigError when the file cannot be read or is not JSON.
JsonFile ReadJsonFile(const std::string& path);

// "a string", "an array", ... for messages.
std::string JsonTypeName(const nlohmann::json& j);

// Runs f(); a FieldError it throws becomes a ConfigError at `path` in `file`.
template <class F>
void CheckedAt(const std::string& file, const std::string& path, F&& f) {
  try {
    f();
  } catch (const FieldError& e) {
    throw ConfigError(file, FieldError::JoinPath(path, e.field()), e.message());
  }
}

// Reads declared fields from one JSON object at `path` inside `file`; the
// keys it was asked for are remembered so that Finish() can reject the rest.
class JsonReader {
 public:
  JsonReader(nlohmann::json j, std::string file, std::string path);

  template <typename V>
  void Visit(const Field<V>& f);
  template <typename F>
  void Group(const char* name, const char* doc, F&& body);

  bool Has(const std::string& key) const { return j_.is_object() && j_.contains(key); }
  void Accept(const std::string& key) { used_.insert(key); }
  // The object under `key` (an empty one when absent), marked as known.
  JsonReader Child(const std::string& key);
  // Rejects every key not asked for (but a top-level "$schema", which
  // points editors at the file's JSON Schema).
  void Finish() const;
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;
  // Runs f(); a FieldError it throws becomes a ConfigError under this
  // object's `key` (the object itself when empty).
  template <class F>
  void Checked(const std::string& key, F&& f) const {
    CheckedAt(file_, Where(key), f);
  }
  std::string Where(const std::string& key) const { return FieldError::JoinPath(path_, key); }
  const nlohmann::json& json() const { return j_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  // A field's value `v` at `key` into *out, by the field's type; `f` is the
  // field (or, for an element, one made for it).
  template <typename V, typename Meta>
  void Read(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const;
  // The steps of Read for one kind of value each: a number, an int, an
  // unsigned, an enum by name, a list (a number where it broadcasts), an
  // optional (null: not given), an array of sections, and a map.
  double Number(const nlohmann::json& v, const std::string& key) const;
  int Integer(const nlohmann::json& v, const std::string& key) const;
  template <typename V>
  void ReadUnsigned(const nlohmann::json& v, const std::string& key, V* out) const;
  template <typename V>
  void ReadEnum(const nlohmann::json& v, const std::string& key, V* out) const;
  template <typename V, typename Meta>
  void ReadList(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const;
  template <typename V, typename Meta>
  void ReadOptional(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const;
  template <typename V>
  void ReadSections(const nlohmann::json& v, const std::string& key, V* out) const;
  template <typename V, typename Meta>
  void ReadMap(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const;
  // Fails at `key` with "expected WHAT, got TYPE" unless `ok`.
  void Expect(bool ok, const nlohmann::json& v, const std::string& key, const char* what) const;

  nlohmann::json j_;
  std::string file_, path_;
  std::set<std::string> used_;
};

// Reads every declared field of *out from r's object and rejects unknown keys.
template <typename S>
void ReadFields(JsonReader r, S* out) {
  out->Serialize(&r);
  r.Finish();
}

// A vector of optionals (null where a value is not defined), and a map by
// name of declared structs: kinds only results have.
template <typename V> struct IsOptionalVector : std::false_type {};
template <typename E> struct IsOptionalVector<std::vector<std::optional<E>>> : std::true_type {};
template <typename V> struct IsSectionMap : std::false_type {};
template <typename S>
struct IsSectionMap<std::map<std::string, S>> : std::bool_constant<IsSerializable<S>::value || IsSectionMap<S>::value> {};

// The value of one field as JSON.
template <typename V>
nlohmann::json ToJson(const V& v);

// Writes the declared fields; empty strings, empty arrays and empty optionals
// ("not given") are left out, but for fields marked Always() (a result's).
class JsonWriter {
 public:
  template <typename V>
  void Visit(const Field<V>& f) {
    if constexpr (std::is_same_v<V, std::map<std::string, double>>) {
      if (f.inline_map) {
        for (const auto& [k, x] : *f.value) out[k] = x;
        return;
      }
    }
    if constexpr (std::is_same_v<V, std::string> || IsVector<V>::value) {
      if (f.value->empty() && !f.always) return;
    }
    if constexpr (IsOptional<V>::value) {
      if (!f.value->has_value() && !f.always) return;
    }
    out[f.name] = ToJson(*f.value);
  }
  template <typename F>
  void Group(const char* name, const char*, F&& body) {
    JsonWriter sub;
    body(&sub);
    out[name] = sub.out;
  }
  nlohmann::json out = nlohmann::json::object();

 private:
  template <typename V> struct IsVector : std::false_type {};
  template <typename E> struct IsVector<std::vector<E>> : std::true_type {};
};

template <typename S>
nlohmann::json WriteFields(const S& s) {
  S copy = s;  // Serialize takes addresses
  JsonWriter w;
  copy.Serialize(&w);
  return w.out;
}

template <typename V>
nlohmann::json ToJson(const V& v) {
  if constexpr (IsOptional<V>::value) {
    return v ? ToJson(*v) : nlohmann::json(nullptr);
  } else if constexpr (HasEnumTable<V>::value) {
    return EnumName(v);
  } else if constexpr (IsSerializable<V>::value) {
    return WriteFields(v);
  } else if constexpr (IsSerializableVector<V>::value || IsOptionalVector<V>::value) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : v) a.push_back(ToJson(e));
    return a;
  } else if constexpr (IsSectionMap<V>::value) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [k, e] : v) o[k] = ToJson(e);
    return o;
  } else if constexpr (std::is_same_v<V, Vec2<double>>) {
    return {v.x(), v.y()};
  } else if constexpr (std::is_same_v<V, std::pair<double, double>>) {
    return {v.first, v.second};
  } else if constexpr (std::is_same_v<V, std::map<std::string, std::pair<double, double>>>) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [k, p] : v) o[k] = {p.first, p.second};
    return o;
  } else {
    return nlohmann::json(v);
  }
}

// JSON Schema (draft 2020-12) of declared fields: types, limits, enums,
// descriptions and defaults (the struct's values); unknown keys are not allowed.
class SchemaWriter {
 public:
  // `discriminator_required`: the file must give the discriminator (a branch
  // other than the default one).
  explicit SchemaWriter(bool discriminator_required = false) : discriminator_required_(discriminator_required) {}
  template <typename V>
  void Visit(const Field<V>& f);
  template <typename F>
  void Group(const char* name, const char* doc, F&& body) {
    SchemaWriter sub;
    body(&sub);
    properties_[name] = sub.Object(doc);
  }
  // The object schema of what was visited.
  nlohmann::json Object(const std::string& description = "") const;
  nlohmann::json& properties() { return properties_; }

 private:
  bool discriminator_required_;
  nlohmann::json properties_ = nlohmann::json::object();
  std::vector<std::string> required_;
};

// The schema of a declared value (a struct, a number, an array...).
template <typename V>
nlohmann::json SchemaOfValue(const V& prototype, const Field<V>* f);

// The schema of S as declared, starting from `prototype`. When S has an enum
// discriminator, one branch per value (oneOf), `type` required in all but the
// prototype's.
template <typename S>
nlohmann::json SchemaOf(const S& prototype = S());

// The schema of S with its discriminator fixed to `value` (optional in the file).
template <typename S, typename E>
nlohmann::json VariantSchema(S prototype, E value, bool discriminator_required);

namespace internal {

// Sets an enum discriminator to a value.
template <typename E>
struct DiscriminatorSetter {
  E value;
  template <typename V>
  void Visit(const Field<V>& f) {
    if constexpr (std::is_same_v<V, E>) {
      if (f.discriminator) *f.value = value;
    }
  }
  template <typename F> void Group(const char*, const char*, F&&) {}
};

// At an enum discriminator, adds one branch per value to *branches.
template <typename S>
struct Brancher {
  const S* prototype;
  nlohmann::json* branches;
  template <typename V>
  void Visit(const Field<V>& f) {
    if constexpr (HasEnumTable<V>::value) {
      if (f.discriminator && branches->empty()) {
        const V current = *f.value;
        for (const auto& entry : EnumTable<V>::kEntries) {
          branches->push_back(VariantSchema(*prototype, entry.first, entry.first != current));
        }
      }
    }
  }
  template <typename F> void Group(const char*, const char*, F&&) {}
};

template <typename V>
nlohmann::json NumberSchema(const char* type, const Limits& l) {
  nlohmann::json s{{"type", type}};
  if (std::isfinite(l.lower)) s[l.lower_open ? "exclusiveMinimum" : "minimum"] = l.lower;
  if (std::isfinite(l.upper)) s[l.upper_open ? "exclusiveMaximum" : "maximum"] = l.upper;
  return s;
}

}  // namespace internal

// ---------------------------------------------------------------- reading

template <typename V>
void JsonReader::Visit(const Field<V>& f) {
  if constexpr (std::is_same_v<V, std::map<std::string, double>>) {
    if (f.inline_map) {
      for (const std::string& name : *f.names) {
        used_.insert(name);
        if (Has(name)) (*f.value)[name] = Number(j_.at(name), name);
      }
      return;
    }
  }
  used_.insert(f.name);
  if (!Has(f.name)) {
    if (f.required) Fail(f.name, "missing: it has no default");
    return;
  }
  Read(j_.at(f.name), f.name, f, f.value);
}

template <typename F>
void JsonReader::Group(const char* name, const char*, F&& body) {
  JsonReader sub = Child(name);
  body(&sub);
  sub.Finish();
}

// unsigned or std::uint64_t: a non-negative integer, within 32 bits for unsigned.
template <typename V>
void JsonReader::ReadUnsigned(const nlohmann::json& v, const std::string& key, V* out) const {
  Expect(v.is_number_integer(), v, key, "a non-negative integer");
  if (!v.is_number_unsigned() && v.get<long long>() < 0) Fail(key, "expected a non-negative integer");
  if (std::is_same_v<V, unsigned> && v.get<std::uint64_t>() > 4294967295ull) {
    Fail(key, "expected an integer from 0 to 4294967295, got " + v.dump());
  }
  *out = v.get<V>();
}

// An enum: one of its names.
template <typename V>
void JsonReader::ReadEnum(const nlohmann::json& v, const std::string& key, V* out) const {
  Expect(v.is_string(), v, key, "a string");
  if (!EnumFromName(v.get<std::string>(), out)) {
    Fail(key, std::string("unknown ") + EnumTable<V>::kNoun + " \"" + v.get<std::string>() + "\" (expected " +
                  QuotedList(EnumNames<V>()) + ")");
  }
}

// A vector of numbers, integers, strings or rows of numbers: an array, each
// element read as a field of its own; a lone number where the field broadcasts.
template <typename V, typename Meta>
void JsonReader::ReadList(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const {
  using E = typename V::value_type;
  if constexpr (std::is_same_v<V, std::vector<double>>) {
    if (v.is_number() && f.broadcast) {
      *out = {Number(v, key)};
      return;
    }
  }
  Expect(v.is_array(), v, key, f.broadcast ? "a number or an array of numbers" : "an array");
  out->clear();
  for (size_t i = 0; i < v.size(); ++i) {
    E e{};
    Read(v[i], key + "[" + std::to_string(i) + "]", Field<E>{f.name, nullptr, f.doc}, &e);
    out->push_back(e);
  }
}

// An optional: null for none, otherwise its value.
template <typename V, typename Meta>
void JsonReader::ReadOptional(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const {
  if (v.is_null()) {  // null: not given
    out->reset();
    return;
  }
  out->emplace();
  Read(v, key, Field<typename V::value_type>{f.name, nullptr, f.doc}, &**out);
}

// A vector of declared structs: an array of objects, each read strictly.
template <typename V>
void JsonReader::ReadSections(const nlohmann::json& v, const std::string& key, V* out) const {
  Expect(v.is_array(), v, key, "an array of objects");
  out->assign(v.size(), typename V::value_type{});
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string at = key + "[" + std::to_string(i) + "]";
    if (!v[i].is_object()) Fail(at, "expected an object, got " + JsonTypeName(v[i]));
    ReadFields(JsonReader(v[i], file_, Where(at)), &(*out)[i]);
  }
}

// A map by name: an object whose keys are among the field's names (when it
// has them), each value read as a field of its own.
template <typename V, typename Meta>
void JsonReader::ReadMap(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const {
  Expect(v.is_object(), v, key, "an object");
  out->clear();
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string at = key + "." + it.key();
    if (f.names && std::find(f.names->begin(), f.names->end(), it.key()) == f.names->end()) {
      Fail(at, std::string("unknown ") + f.noun + " (expected one of " + QuotedList(*f.names) + ")");
    }
    typename V::mapped_type e{};
    Read(it.value(), at, Field<typename V::mapped_type>{f.name, nullptr, f.doc}, &e);
    (*out)[it.key()] = e;
  }
}

// One value by its type: simple ones here, the others through their step.
template <typename V, typename Meta>
void JsonReader::Read(const nlohmann::json& v, const std::string& key, const Meta& f, V* out) const {
  if constexpr (std::is_same_v<V, double>) {
    *out = Number(v, key);
  } else if constexpr (std::is_same_v<V, int>) {
    *out = Integer(v, key);
  } else if constexpr (std::is_same_v<V, unsigned> || std::is_same_v<V, std::uint64_t>) {
    ReadUnsigned(v, key, out);
  } else if constexpr (std::is_same_v<V, bool>) {
    Expect(v.is_boolean(), v, key, "true or false");
    *out = v.get<bool>();
  } else if constexpr (std::is_same_v<V, std::string>) {
    Expect(v.is_string(), v, key, "a string");
    *out = v.get<std::string>();
  } else if constexpr (HasEnumTable<V>::value) {
    ReadEnum(v, key, out);
  } else if constexpr (std::is_same_v<V, std::vector<double>> || std::is_same_v<V, std::vector<int>> ||
                       std::is_same_v<V, std::vector<std::string>> ||
                       std::is_same_v<V, std::vector<std::vector<double>>>) {
    ReadList(v, key, f, out);
  } else if constexpr (IsOptional<V>::value) {
    ReadOptional(v, key, f, out);
  } else if constexpr (IsSerializable<V>::value) {
    Expect(v.is_object(), v, key, "an object");
    *out = V{};  // a section given replaces the default (or inherited) one whole
    ReadFields(JsonReader(v, file_, Where(key)), out);
  } else if constexpr (IsSerializableVector<V>::value) {
    ReadSections(v, key, out);
  } else if constexpr (std::is_same_v<V, Vec2<double>>) {
    Expect(v.is_array() && v.size() == 2, v, key, "2 numbers");
    *out = Vec2<double>(Number(v[0], key + "[0]"), Number(v[1], key + "[1]"));
  } else if constexpr (std::is_same_v<V, std::pair<double, double>>) {
    Expect(v.is_array() && v.size() == 2, v, key, "[lower, upper]");
    *out = {Number(v[0], key + "[0]"), Number(v[1], key + "[1]")};
  } else if constexpr (std::is_same_v<V, std::map<std::string, double>> ||
                       std::is_same_v<V, std::map<std::string, std::pair<double, double>>> ||
                       std::is_same_v<V, std::map<std::string, std::string>> || IsSectionMap<V>::value) {
    ReadMap(v, key, f, out);
  } else if constexpr (std::is_same_v<V, nlohmann::json>) {
    *out = v;  // a document another declaration describes, kept as it is
  } else {
    static_assert(sizeof(V) == 0, "no JSON binding for this field type");
  }
}

// ---------------------------------------------------------------- schema

namespace internal {

// A list of numbers, integers or strings (a lone item where the field broadcasts).
template <typename V>
nlohmann::json ListSchema(const Limits& l, const Field<V>* f) {
  using E = typename V::value_type;
  Field<E> item{"", nullptr, ""};
  item.limits = l;
  if (f) item.names = f->names;
  nlohmann::json s{{"type", "array"}, {"items", SchemaOfValue(E{}, &item)}};
  if (f && f->broadcast) return {{"oneOf", {SchemaOfValue(E{}, &item), s}}};
  return s;
}

}  // namespace internal

template <typename V>
nlohmann::json SchemaOfValue(const V& v, const Field<V>* f) {
  using internal::NumberSchema;
  const Limits none;
  const Limits& l = f ? f->limits : none;
  if constexpr (std::is_same_v<V, double>) {
    return NumberSchema<V>("number", l);
  } else if constexpr (std::is_same_v<V, int>) {
    return NumberSchema<V>("integer", l);
  } else if constexpr (std::is_same_v<V, unsigned> || std::is_same_v<V, std::uint64_t>) {
    return {{"type", "integer"}, {"minimum", 0}};
  } else if constexpr (std::is_same_v<V, bool>) {
    return {{"type", "boolean"}};
  } else if constexpr (std::is_same_v<V, std::string>) {
    nlohmann::json s{{"type", "string"}};
    if (f && f->names) s["enum"] = *f->names;
    return s;
  } else if constexpr (HasEnumTable<V>::value) {
    return {{"enum", EnumNames<V>()}};
  } else if constexpr (std::is_same_v<V, std::vector<double>> || std::is_same_v<V, std::vector<int>> ||
                       std::is_same_v<V, std::vector<std::string>>) {
    return internal::ListSchema<V>(l, f);
  } else if constexpr (std::is_same_v<V, std::vector<std::vector<double>>>) {
    return {{"type", "array"}, {"items", {{"type", "array"}, {"items", NumberSchema<double>("number", l)}}}};
  } else if constexpr (IsOptional<V>::value) {
    return {{"oneOf", {SchemaOfValue(v.value_or(typename V::value_type{}), static_cast<const Field<typename V::value_type>*>(nullptr)),
                       {{"type", "null"}}}}};
  } else if constexpr (IsSerializable<V>::value) {
    return SchemaOf(v);
  } else if constexpr (IsSerializableVector<V>::value) {
    return {{"type", "array"}, {"items", SchemaOf(typename V::value_type{})}};
  } else if constexpr (IsOptionalVector<V>::value) {
    using E = typename V::value_type::value_type;
    return {{"type", "array"}, {"items", {{"oneOf", {SchemaOfValue(E{}, static_cast<const Field<E>*>(nullptr)), {{"type", "null"}}}}}}};
  } else if constexpr (IsSectionMap<V>::value) {
    using M = typename V::mapped_type;
    nlohmann::json s{{"type", "object"}, {"additionalProperties", SchemaOfValue(M{}, static_cast<const Field<M>*>(nullptr))}};
    if (f && f->names) s["propertyNames"] = {{"enum", *f->names}};
    return s;
  } else if constexpr (std::is_same_v<V, std::map<std::string, std::string>>) {
    return {{"type", "object"}, {"additionalProperties", {{"type", "string"}}}};
  } else if constexpr (std::is_same_v<V, Vec2<double>> || std::is_same_v<V, std::pair<double, double>>) {
    return {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}};
  } else if constexpr (std::is_same_v<V, std::map<std::string, double>> ||
                       std::is_same_v<V, std::map<std::string, std::pair<double, double>>>) {
    using M = typename V::mapped_type;
    nlohmann::json s{{"type", "object"}, {"additionalProperties", SchemaOfValue(M{}, static_cast<const Field<M>*>(nullptr))}};
    if constexpr (std::is_same_v<V, std::map<std::string, double>>) s["additionalProperties"] = NumberSchema<double>("number", l);
    if (f && f->names) s["propertyNames"] = {{"enum", *f->names}};
    return s;
  } else if constexpr (std::is_same_v<V, nlohmann::json>) {
    return nlohmann::json::object();  // any JSON
  } else {
    static_assert(sizeof(V) == 0, "no schema for this field type");
  }
}

template <typename V>
void SchemaWriter::Visit(const Field<V>& f) {
  if constexpr (std::is_same_v<V, std::map<std::string, double>>) {
    if (f.inline_map) {
      for (const std::string& name : *f.names) {
        properties_[name] = internal::NumberSchema<double>("number", f.limits);
        properties_[name]["description"] = std::string(f.doc) + ": " + name;
      }
      return;
    }
  }
  if constexpr (HasEnumTable<V>::value) {
    if (f.discriminator) {
      properties_[f.name] = {{"const", EnumName(*f.value)}, {"description", f.doc}};
      if (discriminator_required_) required_.push_back(f.name);
      return;
    }
  }
  nlohmann::json s = SchemaOfValue(*f.value, &f);
  if (s.contains("type") && s["type"] == "object" && s.contains("description")) {
    s["description"] = std::string(f.doc) + ". " + s["description"].get<std::string>();
  } else {
    s["description"] = f.doc;
  }
  const nlohmann::json value = ToJson(*f.value);
  const bool empty = (value.is_array() || value.is_string() || value.is_object()) && value.empty();
  if (!f.required && !empty && !IsSerializable<V>::value) s["default"] = value;
  if (f.required) required_.push_back(f.name);
  properties_[f.name] = s;
}

template <typename S, typename E>
nlohmann::json VariantSchema(S prototype, E value, bool discriminator_required) {
  internal::DiscriminatorSetter<E> set{value};
  prototype.Serialize(&set);
  SchemaWriter w(discriminator_required);
  prototype.Serialize(&w);
  return w.Object();
}

template <typename S>
nlohmann::json SchemaOf(const S& prototype) {
  S copy = prototype;
  nlohmann::json branches = nlohmann::json::array();
  internal::Brancher<S> brancher{&prototype, &branches};
  copy.Serialize(&brancher);
  if (!branches.empty()) return {{"oneOf", branches}};
  SchemaWriter w;
  copy.Serialize(&w);
  return w.Object();
}

}  // namespace fassmc
