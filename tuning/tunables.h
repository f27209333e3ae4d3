// What a tuning job moves: named scalar parameters of a sliding-mode
// controller ("Lambda[0]", "mu", "centers[1][3]", ...), each with bounds and
// whether it is searched in log space (every gain the analysis needs
// positive). The optimizer's vector x holds log(value) for those, the value
// otherwise.
#pragma once

#include <cassert>
#include <string>
#include <vector>

#include "controllers/controller_factory.h"

namespace fassmc::tuning {

// The groups of tunables: one per gain vector or scalar of
// SlidingModeOptions, and the fuzzy centres and widths.
enum class TunableGroup { kLambda, kGamma, kK, kBoundaryLayer, kC, kMu, kEta, kCenters, kWidths };

}  // namespace fassmc::tuning

// The group's name in tuning files and tunable names.
template <>
struct fassmc::EnumTable<fassmc::tuning::TunableGroup> {
  using G = fassmc::tuning::TunableGroup;
  static constexpr const char* kNoun = "tunable";
  static constexpr std::array<std::pair<G, const char*>, 9> kEntries{
      {{G::kLambda, "Lambda"}, {G::kGamma, "Gamma"}, {G::kK, "K"}, {G::kBoundaryLayer, "boundary_layer"}, {G::kC, "c"},
       {G::kMu, "mu"}, {G::kEta, "eta"}, {G::kCenters, "centers"}, {G::kWidths, "widths"}}};
};

namespace fassmc::tuning {

inline const char* TunableGroupName(TunableGroup g) { return EnumName(g); }
// The group of a name; false (and *g unchanged) for an unknown one.
inline bool ParseTunableGroup(const std::string& name, TunableGroup* g) { return EnumFromName(name, g); }

struct Tunable {
  std::string name;    // e.g. "Lambda[0]"
  TunableGroup group = TunableGroup::kLambda;
  int i = 0, j = 0;    // indices within the group
  bool log_space = true;
  double lower = 0.0, upper = 0.0;  // bounds on the value (not on x)
  double value = 0.0;               // the starting value
};

// Bounds of a group by name, as given in the tuning file.
struct GroupBounds {
  std::string group;
  double lower, upper;
};

// The groups a controller type can tune, and its default selection.
std::vector<std::string> TunableGroups(const std::string& controller_type);
std::vector<std::string> DefaultTunableGroups(const std::string& controller_type);

// The tunables of `groups` for the resolved controller `c`, with `bounds`
// overriding the defaults (for gains [value / 20, value * 20], and centres
// within 0.45 of their spacing, so they stay ordered). Throws
// FieldError naming the key ("tunables", "bounds.Lambda").
std::vector<Tunable> MakeTunables(const ControllerOptions& c, const std::vector<std::string>& groups,
                                  const std::vector<GroupBounds>& bounds);

// x for the starting values, and the bounds on x.
std::vector<double> StartVector(const std::vector<Tunable>& t);
void VectorBounds(const std::vector<Tunable>& t, std::vector<double>* lower, std::vector<double>* upper);

// The value of tunable k at x (exp for log-space ones), in the scalar T.
template <typename T>
T TunableValue(const Tunable& t, const T& x) {
  using std::exp;
  return t.log_space ? exp(x) : x;
}

// The gain a tunable of group Lambda, Gamma, K, boundary_layer, c, mu or eta
// names, in any gain storage with those members: SlidingModeGains<T, N> (the
// controller's, in T) or SlidingModeOptions (the settings, in double).
template <class Gains>
auto& GainSlot(Gains& g, const Tunable& t) {
  switch (t.group) {
    case TunableGroup::kLambda: return g.Lambda[t.i];
    case TunableGroup::kGamma: return g.Gamma[t.i];
    case TunableGroup::kK: return g.K[t.i];
    case TunableGroup::kBoundaryLayer: return g.boundary_layer[t.i];
    case TunableGroup::kC: return g.c[t.i];
    case TunableGroup::kMu: return g.mu;
    case TunableGroup::kEta:
    case TunableGroup::kCenters:
    case TunableGroup::kWidths: break;
  }
  assert(t.group == TunableGroup::kEta);
  return g.eta;
}

inline bool IsFuzzyGroup(const Tunable& t) {
  return t.group == TunableGroup::kCenters || t.group == TunableGroup::kWidths;
}

// Writes values (one per tunable) into a controller's gains and fuzzy system.
template <class Mech>
void ApplyTunables(const std::vector<Tunable>& tunables, const std::vector<typename Mech::Scalar>& values,
                   SlidingModeController<Mech>* c) {
  for (size_t k = 0; k < tunables.size(); ++k) {
    const Tunable& t = tunables[k];
    if (IsFuzzyGroup(t)) {
      auto& params = t.group == TunableGroup::kCenters ? c->fuzzy().centers() : c->fuzzy().widths();
      params[t.i * c->fuzzy().count() + t.j] = values[k];
    } else {
      GainSlot(c->gains(), t) = values[k];
    }
  }
}

// The controller options with the tunables set to `values` (for gain sets).
ControllerOptions WithValues(const ControllerOptions& c, const std::vector<Tunable>& tunables,
                             const std::vector<double>& values);

}  // namespace fassmc::tuning
