// What a tuning job moves: named scalar parameters of a sliding-mode
// controller ("Lambda[0]", "mu", "centers[1][3]", ...), each with bounds and
// whether it is searched in log space (every gain the analysis needs
// positive). The optimizer's vector x holds log(value) for those, the value
// otherwise.
#pragma once

#include <cassert>
#include <string>
#include <type_traits>
#include <vector>

#include "controllers/controller_factory.h"

namespace fassmc::tuning {

// One scalar a tuning job moves: an entry of a gain, or of the fuzzy centres
// or widths, of a line of SlidingModeOptions::VisitTunables.
struct Tunable {
  std::string name;    // e.g. "Lambda[0]"
  std::string group;   // the field it is an entry of: "Lambda", "centers"
  int mark = 0;        // that field's line in SlidingModeOptions::VisitTunables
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

// Calls f(mark) with the TunableMark of line `k` of SlidingModeOptions::VisitTunables.
template <class F>
void WithMark(int k, F&& f) {
  int line = 0;
  SlidingModeOptions::VisitTunables([&](const auto& mark) {
    if (line++ == k) f(mark);
  });
}

// Entry (i, j) of the fuzzy centres or widths: of the settings (one row per
// input), or of a fuzzy system (rows of count() entries, one after another).
inline double& FuzzyEntry(std::vector<std::vector<double>>& v, int i, int j, const FuzzyOptions&) { return v[i][j]; }
template <typename T>
T& FuzzyEntry(std::vector<T>& v, int i, int j, const FuzzySystem<T>& f) {
  return v[i * f.count() + j];
}

// Where tunable t lives: in `gains` (SlidingModeGains<T, N>, the
// controller's, or SlidingModeOptions, the settings) for a gain, in `fuzzy`
// (FuzzySystem<T>, or FuzzyOptions) for the centres and widths.
template <typename Scalar, class Gains, class Fuzzy>
Scalar& TunableEntry(Gains& gains, Fuzzy& fuzzy, const Tunable& t) {
  Scalar* entry = nullptr;
  WithMark(t.mark, [&](const auto& mark) {
    using Mark = std::decay_t<decltype(mark)>;
    if constexpr (Mark::kFuzzy) {
      entry = &FuzzyEntry(mark.at(fuzzy), t.i, t.j, fuzzy);
    } else if constexpr (Mark::kRange == TunableRange::kRate) {
      entry = &mark.at(gains);
    } else {
      entry = &mark.at(gains)[t.i];
    }
  });
  assert(entry);
  return *entry;
}

// Writes values (one per tunable) into a controller's gains and fuzzy system.
template <class Mech>
void ApplyTunables(const std::vector<Tunable>& tunables, const std::vector<typename Mech::Scalar>& values,
                   SlidingModeController<Mech>* c) {
  for (size_t k = 0; k < tunables.size(); ++k) {
    TunableEntry<typename Mech::Scalar>(c->gains(), c->fuzzy(), tunables[k]) = values[k];
  }
}

// The controller options with the tunables set to `values` (for gain sets).
ControllerOptions WithValues(const ControllerOptions& c, const std::vector<Tunable>& tunables,
                             const std::vector<double>& values);

}  // namespace fassmc::tuning
