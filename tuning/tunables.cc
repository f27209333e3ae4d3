#include "tuning/tunables.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc::tuning {
namespace {

// The groups a controller type can tune, in the order of its tunables.
std::vector<TunableGroup> GroupsOf(const std::string& type) {
  using G = TunableGroup;
  ControllerKind kind = ControllerKind::kComputedTorque;
  EnumFromName(type, &kind);
  switch (kind) {
    case ControllerKind::kSmc: return {G::kLambda, G::kGamma, G::kK};
    case ControllerKind::kSyncSmc: return {G::kLambda, G::kGamma, G::kK, G::kMu, G::kC};
    case ControllerKind::kSmcBoundaryLayer: return {G::kLambda, G::kGamma, G::kK, G::kBoundaryLayer};
    case ControllerKind::kFassmc: return {G::kLambda, G::kGamma, G::kMu, G::kC, G::kEta, G::kCenters, G::kWidths};
    case ControllerKind::kComputedTorque: return {};
  }
  return {};
}

std::vector<std::string> Names(const std::vector<TunableGroup>& groups) {
  std::vector<std::string> names;
  for (TunableGroup g : groups) names.push_back(TunableGroupName(g));
  return names;
}

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// The groups of `names`, checked against the controller's; throws naming the first unknown one.
std::vector<TunableGroup> ResolveGroups(const ControllerOptions& c, const std::vector<std::string>& names) {
  const std::vector<std::string> allowed = TunableGroups(c.name());
  if (allowed.empty()) {
    throw FieldError("type", std::string(c.name()) + " has no tunable gains (tune smc, smc_bl, sync_smc or fassmc)");
  }
  std::vector<TunableGroup> groups;
  for (const auto& g : names) {
    TunableGroup group;
    if (!Contains(allowed, g) || !ParseTunableGroup(g, &group)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw FieldError("tunables", "unknown tunable \"" + g + "\" for " + c.name() + " (expected some of: " + list + ")");
    }
    groups.push_back(group);
  }
  return groups;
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

// One tunable, its default bounds [lo, hi] overridden by the group's in `bounds`.
Tunable MakeTunable(TunableGroup group, int i, int j, double value, bool log_space, double lo, double hi,
                    const std::vector<GroupBounds>& bounds) {
  const std::string name = TunableGroupName(group);
  Tunable t;
  t.group = group;
  t.i = i;
  t.j = j;
  t.name = group == TunableGroup::kMu || group == TunableGroup::kEta ? name
           : (group == TunableGroup::kCenters || group == TunableGroup::kWidths)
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
void AddFuzzy(const FuzzyOptions& f, TunableGroup group, int n, const std::vector<GroupBounds>& bounds,
              std::vector<Tunable>* out) {
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < f.count; ++j) {
      const auto& cs = f.centers[i];
      const double spacing = j + 1 < f.count ? cs[j + 1] - cs[j] : cs[j] - cs[j - 1];
      const double left = j > 0 ? cs[j] - cs[j - 1] : spacing;
      const double half = 0.45 * std::min(left, spacing);
      if (group == TunableGroup::kCenters) {
        out->push_back(MakeTunable(group, i, j, cs[j], false, cs[j] - half, cs[j] + half, bounds));
      } else {
        out->push_back(MakeTunable(group, i, j, f.widths[i][j], true, f.widths[i][j] / 5, f.widths[i][j] * 5, bounds));
      }
    }
  }
}

}  // namespace

std::vector<std::string> TunableGroups(const std::string& type) { return Names(GroupsOf(type)); }

std::vector<std::string> DefaultTunableGroups(const std::string& type) {
  std::vector<TunableGroup> g = GroupsOf(type);
  // c_i scale xi and s*: a common factor changes nothing but the units, so
  // the default leaves them; widths follow the centres' spacing by default.
  g.erase(std::remove_if(g.begin(), g.end(),
                         [](TunableGroup x) { return x == TunableGroup::kC || x == TunableGroup::kWidths; }),
          g.end());
  return Names(g);
}

std::vector<Tunable> MakeTunables(const ControllerOptions& c, const std::vector<std::string>& groups,
                                  const std::vector<GroupBounds>& bounds) {
  const std::vector<TunableGroup> resolved = ResolveGroups(c, groups);
  CheckBounds(groups, bounds);
  const SlidingModeOptions& s = c.sliding_mode;
  std::vector<Tunable> out;
  const int n = static_cast<int>(s.Lambda.size());
  for (TunableGroup g : resolved) {
    switch (g) {
      case TunableGroup::kLambda:
      case TunableGroup::kGamma:
      case TunableGroup::kK:
      case TunableGroup::kBoundaryLayer:
      case TunableGroup::kC: {
        const std::vector<double>& v = g == TunableGroup::kLambda ? s.Lambda
                                       : g == TunableGroup::kGamma ? s.Gamma
                                       : g == TunableGroup::kK     ? s.K
                                       : g == TunableGroup::kBoundaryLayer ? s.boundary_layer
                                                                           : s.c;
        for (int i = 0; i < n; ++i) out.push_back(MakeTunable(g, i, 0, v[i], true, v[i] / 20, v[i] * 20, bounds));
        break;
      }
      case TunableGroup::kMu:
      case TunableGroup::kEta: {
        // Searched in log space: from a positive start.
        const double v = std::max(g == TunableGroup::kMu ? s.mu : s.eta, 1e-3);
        out.push_back(MakeTunable(g, 0, 0, v, true, v / 20, v * 20, bounds));
        break;
      }
      case TunableGroup::kCenters:
      case TunableGroup::kWidths:
        AddFuzzy(s.fuzzy, g, n, bounds, &out);
        break;
    }
  }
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
  for (size_t k = 0; k < tunables.size(); ++k) {
    const Tunable& t = tunables[k];
    if (IsFuzzyGroup(t)) {
      (t.group == TunableGroup::kCenters ? s.fuzzy.centers : s.fuzzy.widths)[t.i][t.j] = values[k];
    } else {
      GainSlot(s, t) = values[k];
    }
  }
  return out;
}

}  // namespace fassmc::tuning
