// One declaration per settings struct (after Drake's Serialize(Archive*)):
// every struct that a file configures has
//
//   template <class Archive>
//   void Serialize(Archive* a) {
//     a->Visit(FASSMC_FIELD(l1, "active link length A_i B_i [m]").Positive("length [m]"));
//     ...
//   }
//
// naming each field once, with its description and constraint; the default is
// the struct's in-class initializer. Archives walk that declaration: here in
// the core, CheckFields (constraints and sizes, for Validate) and CastFields
// (scalar conversion, for Cast<U>); at the edge, in experiments/io, the strict
// JSON reader, the writer of the resolved config and the JSON Schema writer.
// Nothing here names a JSON type.
//
// Errors in user settings are FieldError: the field's path and the complaint
// as data, so a caller can put the path under its own (`plant` + `m_p`)
// without reading the text.
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/eigen_types.h"

namespace fassmc {

// A bad value of one field: `field` is its path below the struct that threw
// ("widths[1][2]", "disturbance.amplitude"), `message` what is wrong ("expected
// a positive width, got 0"). what() is "field: message".
class FieldError : public std::invalid_argument {
 public:
  FieldError(std::string field, std::string message)
      : std::invalid_argument(field.empty() ? message : field + ": " + message),
        field_(std::move(field)), message_(std::move(message)) {}
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }
  // The same error one level up: `parent` + "." + field (or parent + "[i]...").
  FieldError Within(const std::string& parent) const { return FieldError(JoinPath(parent, field_), message_); }

  static std::string JoinPath(const std::string& parent, const std::string& field) {
    if (parent.empty()) return field;
    if (field.empty()) return parent;
    return field[0] == '[' ? parent + field : parent + "." + field;
  }

 private:
  std::string field_, message_;
};

// Runs f(); a FieldError it throws comes out under `parent`.
template <class F>
void WithinField(const std::string& parent, F&& f) {
  try {
    f();
  } catch (const FieldError& e) {
    throw e.Within(parent);
  }
}

// How many elements an array field has: any number, one per active joint, or
// one per task coordinate (the mechanism's; see FieldContext).
enum class Extent { kAny, kPerJoint, kPerTask };

// The sizes a mechanism gives to per-joint and per-task fields; 0: unknown
// (no size is checked).
struct FieldContext {
  int num_joints = 0;
  int num_task = 0;
  int Size(Extent e) const { return e == Extent::kPerJoint ? num_joints : e == Extent::kPerTask ? num_task : 0; }
};

// A closed or open interval a number (or every number of an array) must lie
// in, and how to say so ("a positive mass [kg]"). Numbers must be finite.
struct Limits {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  bool lower_open = false, upper_open = false;
  std::string what;  // empty: any finite number
  bool Holds(double v) const {
    if (!std::isfinite(v)) return false;
    if (lower_open ? !(v > lower) : !(v >= lower)) return false;
    return upper_open ? v < upper : v <= upper;
  }
};

// Names for an enum, one table each: specialize EnumTable<E> with
//   static constexpr const char* kNoun = "integrator";
//   static constexpr std::array<std::pair<E, const char*>, 2> kEntries{{...}};
template <typename E>
struct EnumTable;

template <typename E, typename = void>
struct HasEnumTable : std::false_type {};
template <typename E>
struct HasEnumTable<E, std::void_t<decltype(EnumTable<E>::kEntries)>> : std::true_type {};

template <typename E>
const char* EnumName(E value) {
  for (const auto& [e, name] : EnumTable<E>::kEntries) {
    if (e == value) return name;
  }
  return "?";
}

template <typename E>
bool EnumFromName(const std::string& name, E* value) {
  for (const auto& [e, n] : EnumTable<E>::kEntries) {
    if (name == n) {
      *value = e;
      return true;
    }
  }
  return false;
}

// The names of a table, for messages and schemas.
template <typename E>
std::vector<std::string> EnumNames() {
  std::vector<std::string> out;
  for (const auto& entry : EnumTable<E>::kEntries) out.push_back(entry.second);
  return out;
}

// "\"a\", \"b\" or \"c\"".
inline std::string QuotedList(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) {
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + ("\"" + names[i] + "\"");
  }
  return s;
}

// One declared field: its name, where it lives, its description and rules.
template <typename V>
struct Field {
  Field(const char* name_, V* value_, const char* doc_) : name(name_), value(value_), doc(doc_) {}
  const char* name;
  V* value;
  const char* doc;
  Limits limits;                                    // numbers, or every number of an array
  Extent extent = Extent::kAny;                     // arrays
  bool broadcast = false;                           // a single number stands for every element
  bool required = false;                            // no default: the file must give it
  bool discriminator = false;                       // selects which other fields exist
  bool inline_map = false;                          // a map whose entries sit in the parent object
  bool always = false;                              // written even when empty ([], "" or null)
  const char* unit = nullptr;                       // a result's unit, listed in its file's `units`
  const std::vector<std::string>* names = nullptr;  // allowed strings, map keys or vector elements
  const char* noun = "value";                       // "unknown <noun> \"x\""

  Field& Positive(const std::string& what) { return Within(0, kInf, true, false, "a positive " + what); }
  Field& NonNegative(const std::string& what) { return Within(0, kInf, false, false, "a non-negative " + what); }
  Field& Finite(const std::string& what) { return Within(-kInf, kInf, false, false, what); }
  // lower <= v <= upper (or lower < v, v < upper when open).
  Field& Within(double lower, double upper, bool lower_open, bool upper_open, const std::string& what) {
    limits = Limits{lower, upper, lower_open, upper_open, what};
    return *this;
  }
  // Per-joint and per-task arrays may be given as one number for every element.
  Field& PerJoint() { extent = Extent::kPerJoint; broadcast = true; return *this; }
  Field& PerTask() { extent = Extent::kPerTask; broadcast = true; return *this; }
  Field& Required() { required = true; return *this; }
  Field& Discriminator() { discriminator = true; return *this; }
  Field& InlineMap() { inline_map = true; return *this; }
  // A result's field that a file always has, empty or null included.
  Field& Always() { always = true; return *this; }
  Field& Unit(const char* what) { unit = what; return *this; }
  // `allowed` must outlive the field (a function's static list, say).
  Field& OneOf(const std::vector<std::string>& allowed, const char* what) {
    names = &allowed;
    noun = what;
    return *this;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
};

template <typename V>
Field<V> MakeField(const char* name, V* value, const char* doc) {
  return Field<V>{name, value, doc};
}

#define FASSMC_FIELD(member, doc) ::fassmc::MakeField(#member, &member, doc)

// Whether S declares its fields (has Serialize).
namespace internal {
struct ProbeArchive {
  template <typename V> void Visit(const Field<V>&) {}
  template <typename F> void Group(const char*, const char*, F&&) {}
};
}  // namespace internal

template <typename S, typename = void>
struct IsSerializable : std::false_type {};
template <typename S>
struct IsSerializable<S, std::void_t<decltype(std::declval<S&>().Serialize(
                             static_cast<internal::ProbeArchive*>(nullptr)))>> : std::true_type {};

// Whether V is a std::optional (a section a file may leave out).
template <typename V> struct IsOptional : std::false_type {};
template <typename V> struct IsOptional<std::optional<V>> : std::true_type {};

// Whether V is a std::vector of structs that declare their fields.
template <typename V>
struct IsSerializableVector : std::false_type {};
template <typename S>
struct IsSerializableVector<std::vector<S>> : IsSerializable<S> {};

// Checks every declared field of *obj: numbers within their limits, arrays of
// the size their extent gives (per-joint and per-task by `ctx`; a size-1
// broadcast array is first repeated to that size), strings among their names.
// Throws FieldError with the field's path.
class FieldChecker {
 public:
  explicit FieldChecker(const FieldContext& ctx) : ctx_(ctx) {}

  template <typename V>
  void Visit(const Field<V>& f) {
    WithinField(f.name, [&] { Check(f, f.value); });
  }

  template <typename F>
  void Group(const char* name, const char*, F&& body) {
    WithinField(name, [&] { body(this); });
  }

 private:
  template <typename V>
  static std::string Got(const V& v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }

  template <typename V>
  static void Number(const Field<V>& f, double v, const std::string& where) {
    if (f.limits.what.empty()) {
      if (!std::isfinite(v)) throw FieldError(where, "expected a finite number, got " + Got(v));
      return;
    }
    if (!f.limits.Holds(v)) throw FieldError(where, "expected " + f.limits.what + ", got " + Got(v));
  }

  template <typename V, typename E>
  void Sized(const Field<V>& f, std::vector<E>* v) {
    const int n = ctx_.Size(f.extent);
    if (n <= 0 || v->empty()) {
      if (f.required && v->empty()) throw FieldError("", "missing: it has no default");
      return;
    }
    if (f.broadcast && v->size() == 1) v->assign(n, (*v)[0]);
    if (static_cast<int>(v->size()) != n) {
      const char* per = f.extent == Extent::kPerJoint ? "one per active joint" : "one per task coordinate";
      throw FieldError("", "expected " + std::to_string(n) + " numbers (" + per + "), got " + std::to_string(v->size()));
    }
  }

  template <typename V>
  void Check(const Field<V>& f, V* v) {
    if constexpr (std::is_same_v<V, double>) {
      Number(f, *v, "");
    } else if constexpr (std::is_same_v<V, int>) {
      if (!f.limits.what.empty() && !f.limits.Holds(*v)) throw FieldError("", "expected " + f.limits.what + ", got " + Got(*v));
    } else if constexpr (std::is_same_v<V, std::string>) {
      if (f.names && !Contains(*f.names, *v)) {
        throw FieldError("", std::string("unknown ") + f.noun + " \"" + *v + "\" (expected " + QuotedList(*f.names) + ")");
      }
    } else if constexpr (std::is_same_v<V, std::vector<double>> || std::is_same_v<V, std::vector<int>>) {
      Sized(f, v);
      for (size_t i = 0; i < v->size(); ++i) {
        const std::string at = "[" + std::to_string(i) + "]";
        if (!f.limits.what.empty() && !f.limits.Holds((*v)[i])) {
          throw FieldError(at, "expected " + f.limits.what + ", got " + Got((*v)[i]));
        }
        if (f.limits.what.empty() && !std::isfinite(double((*v)[i]))) throw FieldError(at, "expected a finite number");
      }
    } else if constexpr (std::is_same_v<V, std::vector<std::vector<double>>>) {
      for (size_t i = 0; i < v->size(); ++i) {
        for (size_t j = 0; j < (*v)[i].size(); ++j) Number(f, (*v)[i][j], "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
    } else if constexpr (std::is_same_v<V, std::vector<std::string>>) {
      for (size_t i = 0; i < v->size(); ++i) {
        if (f.names && !Contains(*f.names, (*v)[i])) {
          throw FieldError("[" + std::to_string(i) + "]", std::string("unknown ") + f.noun + " \"" + (*v)[i] + "\" (expected " +
                                                              QuotedList(*f.names) + ")");
        }
      }
    } else if constexpr (std::is_same_v<V, std::map<std::string, double>>) {
      for (auto& [key, x] : *v) {
        if (f.names && !Contains(*f.names, key)) {
          throw FieldError(key, std::string("unknown ") + f.noun + " (expected one of " + QuotedList(*f.names) + ")");
        }
        Number(f, x, key);
      }
    } else if constexpr (std::is_same_v<V, Vec2<double>>) {
      for (int k = 0; k < 2; ++k) Number(f, (*v)[k], "[" + std::to_string(k) + "]");
    } else if constexpr (IsOptional<V>::value) {
      if (v->has_value()) Check(Field<typename V::value_type>{f.name, nullptr, f.doc}, &**v);
    } else if constexpr (IsSerializable<V>::value) {
      v->Serialize(this);
    } else if constexpr (IsSerializableVector<V>::value) {
      for (size_t i = 0; i < v->size(); ++i) WithinField("[" + std::to_string(i) + "]", [&] { (*v)[i].Serialize(this); });
    }
    // Enums, booleans, seeds and pairs have nothing to check beyond their type.
  }

  static bool Contains(const std::vector<std::string>& names, const std::string& s) {
    for (const auto& n : names) {
      if (n == s) return true;
    }
    return false;
  }

  FieldContext ctx_;
};

// Checks (and broadcasts) the declared fields of *obj; see FieldChecker.
template <typename S>
void CheckFields(S* obj, const FieldContext& ctx) {
  FieldChecker checker(ctx);
  obj->Serialize(&checker);
}

// Copies the declared fields of `from` (scalar T) into *to (scalar U): T and
// containers of T are converted by U(x) (to double: their values),
// everything else copied.
namespace internal {

template <typename V, typename T, typename U>
struct Rebind { using type = V; };
template <typename T, typename U>
struct Rebind<T, T, U> { using type = U; };
template <typename T, typename U>
struct Rebind<std::vector<T>, T, U> { using type = std::vector<U>; };
template <typename T, typename U>
struct Rebind<Vec2<T>, T, U> { using type = Vec2<U>; };

// Collects the addresses of the target's fields in declaration order.
struct AddressCollector {
  std::vector<void*> addresses;
  template <typename V> void Visit(const Field<V>& f) { addresses.push_back(f.value); }
  template <typename F> void Group(const char*, const char*, F&& body) { body(this); }
};

// x in scalar U: U(x), or x's value when U is double and T carries derivatives.
template <typename U, typename T>
U CastScalar(const T& x) {
  if constexpr (std::is_same_v<U, double> && !std::is_floating_point_v<T>) {
    return ValueOf(x);
  } else {
    return U(x);
  }
}

template <typename T, typename U>
struct CastFeeder {
  const std::vector<void*>* addresses;
  size_t next = 0;
  template <typename V>
  void Visit(const Field<V>& f) {
    using Target = typename Rebind<V, T, U>::type;
    Target* out = static_cast<Target*>((*addresses)[next++]);
    if constexpr (std::is_same_v<V, T> && !std::is_same_v<T, U>) {
      *out = CastScalar<U>(*f.value);
    } else if constexpr (std::is_same_v<V, std::vector<T>> && !std::is_same_v<T, U>) {
      out->resize(f.value->size());
      for (size_t i = 0; i < f.value->size(); ++i) (*out)[i] = CastScalar<U>((*f.value)[i]);
    } else if constexpr (std::is_same_v<V, Vec2<T>> && !std::is_same_v<T, U>) {
      *out = Vec2<U>(CastScalar<U>(f.value->x()), CastScalar<U>(f.value->y()));
    } else {
      *out = *f.value;
    }
  }
  template <typename F> void Group(const char*, const char*, F&& body) { body(this); }
};

}  // namespace internal

template <typename T, typename U, template <typename> class S>
void CastFields(const S<T>& from, S<U>* to) {
  internal::AddressCollector collect;
  to->Serialize(&collect);
  internal::CastFeeder<T, U> feed{&collect.addresses};
  const_cast<S<T>&>(from).Serialize(&feed);  // Serialize only takes addresses
}

// The declared name of the field of `obj` that `member` is (a member of obj,
// or of a struct whose fields obj visits inline), for the messages of checks
// made outside the declaration: a key is spelled once, where it is declared.
namespace internal {
struct NameFinder {
  const void* address;
  const char* name = nullptr;
  template <typename V> void Visit(const Field<V>& f) {
    if (static_cast<const void*>(f.value) == address) name = f.name;
  }
  template <typename F> void Group(const char*, const char*, F&&) {}
};
}  // namespace internal

template <typename S, typename V>
std::string FieldName(const S& obj, const V& member) {
  internal::NameFinder finder{&member};
  const_cast<S&>(obj).Serialize(&finder);  // Serialize only takes addresses
  assert(finder.name && "not a declared field of obj");
  return finder.name ? finder.name : "";
}

}  // namespace fassmc
