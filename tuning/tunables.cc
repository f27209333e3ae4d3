#include "tuning/tunables.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc::tuning {
namespace {

// The names of the fields a declaration gives, nested ones too (the fuzzy
// system's), in order.
struct FieldNames {
  std::vector<std::string> names;
  template <typename V>
  void Visit(const Field<V>& f) {
    names.push_back(f.name);
    if constexpr (IsSerializable<V>::value) f.value->Serialize(this);
  }
  template <typename F>
  void Group(const char* name, const char*, F&& body) {
    names.push_back(name);
    body(this);
  }
};

// What a line of SlidingModeOptions::VisitTunables says, without where it lives.
struct Mark {
  std::string name;
  bool by_default;
};

// The lines a controller type can tune, in the order of its tunables: those
// whose field the type's options declare. Each with its line's index.
std::vector<std::pair<int, Mark>> MarksOf(const std::string& type) {
  SlidingModeOptions options;
  if (!EnumFromName(type, &options.kind)) return {};
  FieldNames declared;
  options.Serialize(&declared);
  std::vector<std::pair<int, Mark>> marks;
  int line = 0;
  SlidingModeOptions::VisitTunables([&](const auto& mark) {
    const auto& n = declared.names;
    if (std::find(n.begin(), n.end(), mark.name) != n.end()) marks.push_back({line, Mark{mark.name, mark.by_default}});
    ++line;
  });
  return marks;
}

// The names of `marks`, or of those a job tunes by default.
std::vector<std::string> Names(const std::vector<std::pair<int, Mark>>& marks, bool defaults_only) {
  std::vector<std::string> names;
  for (const auto& [line, mark] : marks) {
    if (mark.by_default || !defaults_only) names.push_back(mark.name);
  }
  return names;
}

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// The lines of `names` in SlidingModeOptions::VisitTunables, checked
// against the controller's; throws naming the first unknown one.
std::vector<int> ResolveGroups(const ControllerOptions& c, const std::vector<std::string>& names) {
  const std::vector<std::pair<int, Mark>> marks = MarksOf(c.name());
  if (marks.empty()) {
    throw FieldError("type", std::string(c.name()) + " has no tunable gains (tune smc, smc_bl, sync_smc or fassmc)");
  }
  std::vector<int> lines;
  for (const auto& g : names) {
    const auto found = std::find_if(marks.begin(), marks.end(), [&](const auto& m) { return m.second.name == g; });
    if (found == marks.end()) {
      std::string list;
      for (const auto& a : Names(marks, false)) list += (list.empty() ? "" : ", ") + a;
      throw FieldError("tunables", "unknown tunable \"" + g + "\" for " + c.name() + " (expected some of: " + list + ")");
    }
    lines.push_back(found->first);
  }
  return lines;
}

void CheckBounds(const std::vector<std::string>& groups, const std::vector<GroupBounds>& bounds) {
  for (const auto& b : bounds) {
    if (!Contains(groups, b.group)) throw FieldError("bounds." + b.group, "not among the tunables");
    if (!(std::isfinite(b.lower) && std::isfinite(b.upper) && b.lower < b.upper)) {
      std::ostringstream os;
      os << "expected lower < upper, got [" << b.lower << ", " << b.upper << "]";
      throw FieldError("bounds." + b.group, os.str());
    }
  }
}

// One tunable: entry (i, j) of the group `name` (line `mark`), named as
// its range says, its default bounds [lo, hi] overridden by the group's in `bounds`.
Tunable MakeTunable(const std::string& name, int mark, TunableRange range, int i, int j, double value, bool log_space,
                    double lo, double hi, const std::vector<GroupBounds>& bounds) {
  Tunable t;
  t.group = name;
  t.mark = mark;
  t.i = i;
  t.j = j;
  t.name = range == TunableRange::kRate ? name
           : (range == TunableRange::kCentres || range == TunableRange::kWidths)
               ? name + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"
               : name + "[" + std::to_string(i) + "]";
  t.log_space = log_space;
  t.lower = lo;
  t.upper = hi;
  for (const auto& b : bounds) {
    if (b.group == name) {
      t.lower = b.lower;
      t.upper = b.upper;
    }
  }
  if (log_space && !(t.lower > 0)) throw FieldError("bounds." + name, "a positive gain needs a positive lower bound");
  t.value = std::min(std::max(value, t.lower), t.upper);
  return t;
}

// The tunables of one fuzzy group: centres within 0.45 of their spacing, widths within a factor 5.
void AddFuzzy(const FuzzyOptions& f, const std::string& name, int mark, TunableRange range, int n,
              const std::vector<GroupBounds>& bounds, std::vector<Tunable>* out) {
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < f.count; ++j) {
      const auto& cs = f.centers[i];
      const double spacing = j + 1 < f.count ? cs[j + 1] - cs[j] : cs[j] - cs[j - 1];
      const double left = j > 0 ? cs[j] - cs[j - 1] : spacing;
      const double half = 0.45 * std::min(left, spacing);
      if (range == TunableRange::kCentres) {
        out->push_back(MakeTunable(name, mark, range, i, j, cs[j], false, cs[j] - half, cs[j] + half, bounds));
      } else {
        out->push_back(MakeTunable(name, mark, range, i, j, f.widths[i][j], true, f.widths[i][j] / 5,
                                   f.widths[i][j] * 5, bounds));
      }
    }
  }
}

// The tunables of line `line` of SlidingModeOptions::VisitTunables, by its range.
void AddGroup(const SlidingModeOptions& s, int line, const std::vector<GroupBounds>& bounds, std::vector<Tunable>* out) {
  const int n = static_cast<int>(s.Lambda.size());
  WithMark(line, [&](const auto& mark) {
    using M = std::decay_t<decltype(mark)>;
    if constexpr (M::kFuzzy) {
      AddFuzzy(s.fuzzy, mark.name, line, M::kRange, n, bounds, out);
    } else if constexpr (M::kRange == TunableRange::kRate) {
      // Searched in log space: from a positive start.
      const double v = std::max(mark.at(s), 1e-3);
      out->push_back(MakeTunable(mark.name, line, M::kRange, 0, 0, v, true, v / 20, v * 20, bounds));
    } else {
      const std::vector<double>& v = mark.at(s);
      for (int i = 0; i < n; ++i) {
        out->push_back(MakeTunable(mark.name, line, M::kRange, i, 0, v[i], true, v[i] / 20, v[i] * 20, bounds));
      }
    }
  });
}

}  // namespace

std::vector<std::string> TunableGroups(const std::string& type) { return Names(MarksOf(type), false); }

std::vector<std::string> DefaultTunableGroups(const std::string& type) { return Names(MarksOf(type), true); }

std::vector<Tunable> MakeTunables(const ControllerOptions& c, const std::vector<std::string>& groups,
                                  const std::vector<GroupBounds>& bounds) {
  const std::vector<int> lines = ResolveGroups(c, groups);
  CheckBounds(groups, bounds);
  std::vector<Tunable> out;
  for (int line : lines) AddGroup(c.sliding_mode, line, bounds, &out);
  return out;
}

std::vector<double> StartVector(const std::vector<Tunable>& t) {
  std::vector<double> x;
  for (const auto& v : t) x.push_back(v.log_space ? std::log(v.value) : v.value);
  return x;
}

void VectorBounds(const std::vector<Tunable>& t, std::vector<double>* lower, std::vector<double>* upper) {
  lower->clear();
  upper->clear();
  for (const auto& v : t) {
    lower->push_back(v.log_space ? std::log(v.lower) : v.lower);
    upper->push_back(v.log_space ? std::log(v.upper) : v.upper);
  }
}

ControllerOptions WithValues(const ControllerOptions& c, const std::vector<Tunable>& tunables,
                             const std::vector<double>& values) {
  ControllerOptions out = c;
  SlidingModeOptions& s = out.sliding_mode;
  for (size_t k = 0; k < tunables.size(); ++k) TunableEntry<double>(s, s.fuzzy, tunables[k]) = values[k];
  return out;
}

}  // namespace fassmc::tuning
