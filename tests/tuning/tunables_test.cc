// The tunables of a controller: each type's groups and default selection,
// the declaration beside the options' Serialize marks exactly the tunables
// made, bounds override the defaults, x <->
// value round-trips through log space, ApplyTunables and WithValues write
// every group into its own slot, and bad selections fail naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "models/registry.h"
#include "tuning/tunables.h"

namespace fassmc::tuning {
namespace {

using Mech = ThreeRrr<double>;
using Strings = std::vector<std::string>;

ControllerOptions Options(const std::string& type) {
  ControllerOptions c;
  EXPECT_TRUE(EnumFromName(type, &c.type)) << type;
  SlidingModeOptions& s = c.sliding_mode;
  s.Lambda = {5.0, 6.0, 7.0};
  s.Gamma = {10.0, 11.0, 12.0};
  if (type != "fassmc") s.K = {0.1, 0.2, 0.3};
  if (type == "smc_bl") s.boundary_layer = {0.01, 0.02, 0.03};
  if (type == "sync_smc" || type == "fassmc") {
    s.mu = 2.0;
    s.c = {1.0, 1.5, 2.0};
  }
  if (type == "fassmc") s.eta = 200.0;
  c.Resolve(3);
  return c;
}

std::string ErrorOf(const ControllerOptions& c, const Strings& groups, const std::vector<GroupBounds>& bounds = {}) {
  try {
    MakeTunables(c, groups, bounds);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TunablesTest, EachControllerHasItsGroupsAndDefaults) {
  EXPECT_EQ(TunableGroups("smc"), (Strings{"Lambda", "Gamma", "K"}));
  EXPECT_EQ(TunableGroups("smc_bl"), (Strings{"Lambda", "Gamma", "K", "boundary_layer"}));
  EXPECT_EQ(TunableGroups("sync_smc"), (Strings{"Lambda", "Gamma", "K", "mu", "c"}));
  EXPECT_EQ(TunableGroups("fassmc"), (Strings{"Lambda", "Gamma", "mu", "c", "eta", "centers", "widths"}));
  EXPECT_TRUE(TunableGroups("computed_torque").empty());
  // The defaults leave out c (a common factor is only a unit) and the widths.
  EXPECT_EQ(DefaultTunableGroups("smc"), (Strings{"Lambda", "Gamma", "K"}));
  EXPECT_EQ(DefaultTunableGroups("smc_bl"), (Strings{"Lambda", "Gamma", "K", "boundary_layer"}));
  EXPECT_EQ(DefaultTunableGroups("sync_smc"), (Strings{"Lambda", "Gamma", "K", "mu"}));
  EXPECT_EQ(DefaultTunableGroups("fassmc"), (Strings{"Lambda", "Gamma", "mu", "eta", "centers"}));
}

// The declaration beside SlidingModeOptions::Serialize is the one list:
// every line it marks is made by some controller, each controller's
// tunables come in its order, group by group, each entry pointing back at
// its line, and the defaults are the lines marked so.
TEST(TunablesTest, TheDeclarationMarksExactlyTheTunablesMakeTunablesMakes) {
  Strings marked, by_default;
  SlidingModeOptions::VisitTunables([&](const auto& mark) {
    marked.push_back(mark.name);
    if (mark.by_default) by_default.push_back(mark.name);
  });
  EXPECT_EQ(marked, (Strings{"Lambda", "Gamma", "K", "boundary_layer", "mu", "c", "eta", "centers", "widths"}));
  std::set<std::string> made;
  for (const std::string type : {"smc", "smc_bl", "sync_smc", "fassmc"}) {
    const std::vector<Tunable> t = MakeTunables(Options(type), TunableGroups(type), {});
    Strings groups, defaults;
    int line = -1;
    for (const Tunable& x : t) {
      ASSERT_GE(x.mark, 0);
      ASSERT_LT(x.mark, static_cast<int>(marked.size()));
      EXPECT_EQ(marked[x.mark], x.group) << type << " " << x.name;
      EXPECT_GE(x.mark, line) << type << ": " << x.name << " out of the declaration's order";
      if (groups.empty() || groups.back() != x.group) groups.push_back(x.group);
      line = x.mark;
      made.insert(x.group);
    }
    EXPECT_EQ(groups, TunableGroups(type)) << type;
    for (const std::string& g : groups) {
      if (std::find(by_default.begin(), by_default.end(), g) != by_default.end()) defaults.push_back(g);
    }
    EXPECT_EQ(DefaultTunableGroups(type), defaults) << type;
  }
  EXPECT_EQ(made, std::set<std::string>(marked.begin(), marked.end())) << "a marked line no controller tunes";
}

TEST(TunablesTest, EveryGroupGivesItsNamedTunablesWithDefaultBounds) {
  const ControllerOptions c = Options("fassmc");
  const std::vector<Tunable> t = MakeTunables(c, TunableGroups("fassmc"), {});
  ASSERT_EQ(t.size(), 3u + 3u + 1u + 3u + 1u + 15u + 15u);
  EXPECT_EQ(t[0].name, "Lambda[0]");
  EXPECT_EQ(t[0].group, "Lambda");
  EXPECT_DOUBLE_EQ(t[0].lower, 5.0 / 20);
  EXPECT_DOUBLE_EQ(t[0].upper, 5.0 * 20);
  EXPECT_EQ(t[5].name, "Gamma[2]");
  EXPECT_EQ(t[6].name, "mu");
  EXPECT_EQ(t[6].value, 2.0);
  EXPECT_EQ(t[9].name, "c[2]");
  EXPECT_EQ(t[10].name, "eta");
  EXPECT_DOUBLE_EQ(t[10].upper, 200.0 * 20);
  EXPECT_EQ(t[11 + 5 + 3].name, "centers[1][3]");
  EXPECT_EQ(t[11 + 5 + 3].group, "centers");
  EXPECT_FALSE(t[11].log_space) << "centres may be negative";
  EXPECT_EQ(t[26 + 14].name, "widths[2][4]");
  EXPECT_TRUE(t[26].log_space);
  // Centres stay ordered: each within 0.45 of its spacing.
  const auto& cs = c.sliding_mode.fuzzy.centers[0];
  EXPECT_DOUBLE_EQ(t[12].lower, cs[1] - 0.45 * (cs[1] - cs[0]));
  EXPECT_LT(t[12].upper, t[13].lower);
}

TEST(TunablesTest, BoundsOverrideTheDefaultsAndClampTheStart) {
  const ControllerOptions c = Options("smc");
  const std::vector<Tunable> t = MakeTunables(c, {"Lambda", "K"}, {{"Lambda", 6.5, 50.0}});
  ASSERT_EQ(t.size(), 6u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(t[i].lower, 6.5);
    EXPECT_EQ(t[i].upper, 50.0);
  }
  EXPECT_EQ(t[0].value, 6.5) << "5 clamped into [6.5, 50]";
  EXPECT_EQ(t[2].value, 7.0);
  EXPECT_DOUBLE_EQ(t[3].lower, 0.1 / 20) << "K keeps its defaults";
}

TEST(TunablesTest, StartVectorAndTunableValueRoundTripThroughLogSpace) {
  const ControllerOptions c = Options("fassmc");
  const std::vector<Tunable> t = MakeTunables(c, TunableGroups("fassmc"), {});
  const std::vector<double> x = StartVector(t);
  std::vector<double> lower, upper;
  VectorBounds(t, &lower, &upper);
  ASSERT_EQ(x.size(), t.size());
  for (size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(TunableValue(t[k], x[k]), t[k].value, 1e-14 * std::abs(t[k].value)) << t[k].name;
    if (t[k].log_space) {
      EXPECT_EQ(x[k], std::log(t[k].value)) << t[k].name;
      EXPECT_EQ(lower[k], std::log(t[k].lower)) << t[k].name;
      EXPECT_EQ(upper[k], std::log(t[k].upper)) << t[k].name;
    } else {
      EXPECT_EQ(x[k], t[k].value) << t[k].name;
      EXPECT_EQ(lower[k], t[k].lower) << t[k].name;
    }
    EXPECT_LE(lower[k], x[k]);
    EXPECT_LE(x[k], upper[k]);
  }
}

// Distinct values, one per tunable: any slot written twice or missed shows.
std::vector<double> DistinctValues(const std::vector<Tunable>& t) {
  std::vector<double> v;
  for (size_t k = 0; k < t.size(); ++k) v.push_back(t[k].value * (1.0 + 0.001 * (k + 1)) + 1e-6 * (k + 1));
  return v;
}

TEST(TunablesTest, ApplyTunablesWritesEveryGroupIntoItsSlot) {
  const ActiveJointModel<Mech> model(Mech::DefaultParams());
  for (const std::string type : {"fassmc", "smc_bl", "sync_smc"}) {
    const ControllerOptions c = Options(type);
    const std::vector<Tunable> t = MakeTunables(c, TunableGroups(type), {});
    const std::vector<double> v = DistinctValues(t);
    SlidingModeController<Mech> ctrl(model, c.sliding_mode);
    ApplyTunables(t, v, &ctrl);
    const ControllerOptions w = WithValues(c, t, v);
    const auto& g = ctrl.gains();
    const SlidingModeOptions& s = w.sliding_mode;
    for (size_t k = 0; k < t.size(); ++k) {
      const int i = t[k].i, j = t[k].j;
      double in_controller = 0.0, in_options = 0.0;
      const std::string& group = t[k].group;
      if (group == "Lambda") in_controller = g.Lambda[i], in_options = s.Lambda[i];
      if (group == "Gamma") in_controller = g.Gamma[i], in_options = s.Gamma[i];
      if (group == "K") in_controller = g.K[i], in_options = s.K[i];
      if (group == "boundary_layer") in_controller = g.boundary_layer[i], in_options = s.boundary_layer[i];
      if (group == "c") in_controller = g.c[i], in_options = s.c[i];
      if (group == "mu") in_controller = g.mu, in_options = s.mu;
      if (group == "eta") in_controller = g.eta, in_options = s.eta;
      if (group == "centers") {
        in_controller = ctrl.fuzzy().centers()[i * ctrl.fuzzy().count() + j], in_options = s.fuzzy.centers[i][j];
      }
      if (group == "widths") {
        in_controller = ctrl.fuzzy().widths()[i * ctrl.fuzzy().count() + j], in_options = s.fuzzy.widths[i][j];
      }
      EXPECT_EQ(in_controller, v[k]) << type << " " << t[k].name;
      EXPECT_EQ(in_options, v[k]) << type << " " << t[k].name;
    }
    // What is not tuned keeps its value.
    EXPECT_EQ(g.leakage, 0.0);
    if (type == "smc_bl") {
      EXPECT_EQ(s.mu, 0.0);
    }
  }
}

TEST(TunablesTest, BadSelectionsFailNamingTheKey) {
  const ControllerOptions fassmc = Options("fassmc");
  EXPECT_EQ(ErrorOf(fassmc, {"Lambda", "foo"}),
            "tunables: unknown tunable \"foo\" for fassmc (expected some of: Lambda, Gamma, mu, c, eta, centers, widths)");
  EXPECT_EQ(ErrorOf(fassmc, {"K"}).rfind("tunables: unknown tunable \"K\" for fassmc", 0), 0u) << "not a fassmc gain";
  ControllerOptions ct;
  ct.type = ControllerKind::kComputedTorque;
  EXPECT_EQ(ErrorOf(ct, {"Lambda"}),
            "type: computed_torque has no tunable gains (tune smc, smc_bl, sync_smc or fassmc)");
  EXPECT_EQ(ErrorOf(fassmc, {"Lambda"}, {{"eta", 1.0, 2.0}}), "bounds.eta: not among the tunables");
  EXPECT_EQ(ErrorOf(fassmc, {"Lambda"}, {{"Lambda", 5.0, 1.0}}), "bounds.Lambda: expected lower < upper, got [5, 1]");
  EXPECT_EQ(ErrorOf(fassmc, {"Lambda"}, {{"Lambda", 0.0, 1.0}}),
            "bounds.Lambda: a positive gain needs a positive lower bound");
  EXPECT_EQ(ErrorOf(fassmc, {"centers"}, {{"centers", -1.0, 1.0}}), "") << "centres are not in log space";
}

}  // namespace
}  // namespace fassmc::tuning
