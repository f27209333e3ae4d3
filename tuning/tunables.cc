#include "tuning/tunables.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc::tuning {
namespace {

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

}  // namespace

std::vector<std::string> TunableGroups(const std::string& type) {
  if (type == "smc" || type == "sync_smc") {
    std::vector<std::string> g{"Lambda", "Gamma", "K"};
    if (type == "sync_smc") g.insert(g.end(), {"mu", "c"});
    return g;
  }
  if (type == "smc_bl") return {"Lambda", "Gamma", "K", "boundary_layer"};
  if (type == "fassmc") return {"Lambda", "Gamma", "mu", "c", "eta", "centers", "widths"};
  return {};
}

std::vector<std::string> DefaultTunableGroups(const std::string& type) {
  std::vector<std::string> g = TunableGroups(type);
  // c_i scale xi and s*: a common factor changes nothing but the units, so
  // the default leaves them; widths follow the centres' spacing by default.
  g.erase(std::remove_if(g.begin(), g.end(), [](const std::string& s) { return s == "c" || s == "widths"; }), g.end());
  return g;
}

std::vector<Tunable> MakeTunables(const ControllerOptions& c, const std::vector<std::string>& groups,
                                  const std::vector<GroupBounds>& bounds) {
  const std::vector<std::string> allowed = TunableGroups(c.name());
  if (allowed.empty()) throw std::invalid_argument("controller.type: " + std::string(c.name()) + " has no tunable gains (tune smc, smc_bl, sync_smc or fassmc)");
  for (const auto& g : groups) {
    if (!Contains(allowed, g)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw std::invalid_argument("tunables: unknown tunable \"" + g + "\" for " + c.name() + " (expected some of: " + list + ")");
    }
  }
  for (const auto& b : bounds) {
    if (!Contains(groups, b.group)) throw std::invalid_argument("bounds." + b.group + ": not among the tunables");
    if (!(std::isfinite(b.lower) && std::isfinite(b.upper) && b.lower < b.upper)) {
      std::ostringstream os;
      os << "bounds." << b.group << ": expected lower < upper, got [" << b.lower << ", " << b.upper << "]";
      throw std::invalid_argument(os.str());
    }
  }
  const SlidingModeOptions& s = c.sliding_mode;
  std::vector<Tunable> out;
  auto add = [&](const std::string& group, int i, int j, double value, bool log_space, double lo, double hi) {
    Tunable t;
    t.group = group;
    t.i = i;
    t.j = j;
    t.name = group == "mu" || group == "eta" ? group
             : (group == "centers" || group == "widths") ? group + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"
                                                          : group + "[" + std::to_string(i) + "]";
    t.log_space = log_space;
    t.lower = lo;
    t.upper = hi;
    for (const auto& b : bounds) {
      if (b.group == group) {
        t.lower = b.lower;
        t.upper = b.upper;
      }
    }
    if (log_space && !(t.lower > 0)) throw std::invalid_argument("bounds." + group + ": a positive gain needs a positive lower bound");
    t.value = std::min(std::max(value, t.lower), t.upper);
    out.push_back(t);
  };
  const int n = static_cast<int>(s.Lambda.size());
  for (const auto& g : groups) {
    if (g == "Lambda" || g == "Gamma" || g == "K" || g == "boundary_layer" || g == "c") {
      const std::vector<double>& v = g == "Lambda" ? s.Lambda : g == "Gamma" ? s.Gamma : g == "K" ? s.K
                                   : g == "boundary_layer" ? s.boundary_layer : s.c;
      for (int i = 0; i < n; ++i) add(g, i, 0, v[i], true, v[i] / 20, v[i] * 20);
    } else if (g == "mu") {
      const double mu = std::max(s.mu, 1e-3);  // searched in log space: from a positive start
      add(g, 0, 0, mu, true, mu / 20, mu * 20);
    } else if (g == "eta") {
      const double eta = std::max(s.eta, 1e-3);
      add(g, 0, 0, eta, true, eta / 20, eta * 20);
    } else if (g == "centers" || g == "widths") {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < s.fuzzy.count; ++j) {
          const auto& cs = s.fuzzy.centers[i];
          const double spacing = j + 1 < s.fuzzy.count ? cs[j + 1] - cs[j] : cs[j] - cs[j - 1];
          const double left = j > 0 ? cs[j] - cs[j - 1] : spacing;
          const double half = 0.45 * std::min(left, spacing);
          if (g == "centers") add(g, i, j, cs[j], false, cs[j] - half, cs[j] + half);
          else add(g, i, j, s.fuzzy.widths[i][j], true, s.fuzzy.widths[i][j] / 5, s.fuzzy.widths[i][j] * 5);
        }
      }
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
      (t.group == "centers" ? s.fuzzy.centers : s.fuzzy.widths)[t.i][t.j] = values[k];
    } else {
      GainSlot(s, t) = values[k];
    }
  }
  return out;
}

}  // namespace fassmc::tuning
