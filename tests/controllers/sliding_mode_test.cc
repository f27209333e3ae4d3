// The sliding-mode family: sync_smc without coupling is smc, torque for
// torque; the Lyapunov function of docs/controllers.md#corrections-to-the-paper does not increase along a FASSMC
// run on an exact model (allowing for sampling), and does with the adaptation
// sign flipped; adaptation reduces the error under a constant matched
// disturbance; every controller runs the five-bar.
#include <gtest/gtest.h>

#include "controllers/controller_factory.h"
#include "metrics/metrics.h"
#include "test_util.h"

namespace fassmc {
namespace {

using Mech = ThreeRrr<double>;
using Model = ActiveJointModel<Mech>;

SlidingModeOptions Gains(SlidingModeKind kind, int n = 3) {
  SlidingModeOptions o;
  o.kind = kind;
  o.Lambda.assign(n, 5.0);
  o.Gamma.assign(n, 10.0);
  if (kind != SlidingModeKind::kFassmc) o.K.assign(n, 0.15);
  if (kind == SlidingModeKind::kSmcBoundaryLayer) o.boundary_layer.assign(n, 0.01);
  if (kind == SlidingModeKind::kSyncSmc || kind == SlidingModeKind::kFassmc) o.mu = 2.0;
  if (kind == SlidingModeKind::kFassmc) o.eta = 200.0;
  o.Resolve(n);
  return o;
}

PlantOptions UncertainPlant() {
  PlantOptions p;
  p.mass_scale = 1.2;
  p.inertia_scale = 1.2;
  p.overrides = {{"b_v", 0.05}, {"f_c", 0.05}};
  p.disturbance.amplitude = {0.05, 0.05, 0.05};
  return p;
}

TrajectoryOptions CircleAbout(const std::vector<double>& home) {
  TrajectoryOptions t;
  ResolveTrajectory(home, &t);
  return t;
}

TEST(SlidingModeTest, SyncSmcWithoutCouplingGivesExactlySmcTorques) {
  const RobotParams<double> robot = Mech::DefaultParams();
  const PlantOptions plant_opt = UncertainPlant();
  const Model model(robot), plant(MakePlantParams(robot, plant_opt));
  SlidingModeOptions sync = Gains(SlidingModeKind::kSyncSmc);
  sync.mu = 0.0;
  sync.c = {1.0, 1.0, 1.0};
  SlidingModeController<Mech> a(model, Gains(SlidingModeKind::kSmc)), b(model, sync);
  SimOptions opt;
  opt.duration = 2.0;
  const auto ra = Simulate(plant, plant_opt, model, &a, CircleAbout({0, 0, 0}), opt);
  const auto rb = Simulate(plant, plant_opt, model, &b, CircleAbout({0, 0, 0}), opt);
  ASSERT_TRUE(ra.ok() && rb.ok());
  ASSERT_EQ(ra.samples.size(), rb.samples.size());
  for (size_t k = 0; k < ra.samples.size(); ++k) ASSERT_EQ(ra.samples[k].tau, rb.samples[k].tau) << "sample " << k;
  // And the coupling does change them (the check could fail).
  SlidingModeController<Mech> c(model, Gains(SlidingModeKind::kSyncSmc));
  const auto rc = Simulate(plant, plant_opt, model, &c, CircleAbout({0, 0, 0}), opt);
  EXPECT_NE(rc.samples[500].tau, ra.samples[500].tau);
}

// V = 1/2 s*^T M_a s* + |W|_F^2 / (2 eta) along a run on a plant equal to the
// model (W* = 0): the largest rise over a sample, against the total fall.
struct LyapunovTrace {
  double V0, Vend, max_rise;
};
LyapunovTrace Lyapunov(double eta_sign) {
  const Model model(Mech::DefaultParams());
  SlidingModeOptions opt = Gains(SlidingModeKind::kFassmc);
  SlidingModeController<Mech> ctrl(model, opt);
  ctrl.gains().eta = eta_sign * opt.eta;
  SimOptions sim;
  sim.duration = 3.0;
  sim.integrator = IntegratorType::kCvode;
  const auto run = Simulate(model, PlantOptions(), model, &ctrl, CircleAbout({0, 0, 0}), sim);
  EXPECT_TRUE(run.ok()) << run.message;
  const auto& names = run.controller_state_names;
  const int w_col = static_cast<int>(std::find(names.begin(), names.end(), "W_norm") - names.begin());
  LyapunovTrace t{0, 0, 0};
  double prev = 0;
  for (size_t k = 0; k < run.samples.size(); ++k) {
    const auto& s = run.samples[k];
    Vec<double, 3> s_star(s.controller_state[0], s.controller_state[1], s.controller_state[2]);
    Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const double W = s.controller_state[w_col];
    const double V = 0.5 * s_star.dot(model.CalcMassMatrix(q) * s_star) + W * W / (2 * opt.eta);
    if (k == 0) t.V0 = V;
    if (k > 0) t.max_rise = std::max(t.max_rise, V - prev);
    prev = V;
  }
  t.Vend = prev;
  return t;
}

TEST(SlidingModeTest, LyapunovFunctionDoesNotIncreaseAlongAFassmcRun) {
  const LyapunovTrace t = Lyapunov(+1.0);
  // V falls (W need not return to W* = 0: it settles where s* = 0).
  EXPECT_LT(t.Vend, 0.1 * t.V0);
  // Sampling: the held torque lags s* by up to one period; a rise of 1e-4 of
  // V(0) over one sample allows for that, where a wrong sign rises by far more.
  EXPECT_LT(t.max_rise, 1e-4 * t.V0) << "V0 " << t.V0 << " max rise " << t.max_rise;
  const LyapunovTrace wrong = Lyapunov(-1.0);
  EXPECT_GT(wrong.max_rise, 1e-4 * wrong.V0) << "the flipped adaptation law must fail the check";
}

TEST(SlidingModeTest, AdaptationReducesTheErrorUnderAConstantMatchedDisturbance) {
  const Model model(Mech::DefaultParams());
  PlantOptions p;
  p.disturbance.offset = {0.3, -0.2, 0.25};  // N m, entering beside friction
  // RMS joint error after the transient from the initial offset (t >= 2 s):
  // without adaptation a constant disturbance d leaves s* = d / Lambda.
  auto rms = [&](double eta) {
    SlidingModeOptions opt = Gains(SlidingModeKind::kFassmc);
    opt.eta = eta;
    SlidingModeController<Mech> ctrl(model, opt);
    const auto run = Simulate(model, p, model, &ctrl, CircleAbout({0, 0, 0}), SimOptions());
    EXPECT_TRUE(run.ok()) << run.message;
    double sum = 0.0;
    int count = 0;
    for (const auto& s : run.samples) {
      if (s.t < 2.0) continue;
      sum += (s.theta - s.theta_d).squaredNorm();
      ++count;
    }
    return std::sqrt(sum / count);
  };
  const double adaptive = rms(200.0), fixed = rms(0.0);
  EXPECT_LT(adaptive, 0.3 * fixed) << "adaptive " << adaptive << ", eta = 0 " << fixed;
}

TEST(SlidingModeTest, EveryControllerRunsTheFiveBar) {
  using Five = FiveBar<double>;
  const ActiveJointModel<Five> model(Five::DefaultParams());
  PlantOptions p;
  p.mass_scale = 1.2;
  p.overrides = {{"b_v", 0.02}, {"f_c", 0.02}};
  p.disturbance.amplitude = {0.02, 0.02};
  const ActiveJointModel<Five> plant(MakePlantParams(Five::DefaultParams(), p));
  for (SlidingModeKind kind : {SlidingModeKind::kSmc, SlidingModeKind::kSmcBoundaryLayer,
                               SlidingModeKind::kSyncSmc, SlidingModeKind::kFassmc}) {
    SlidingModeController<Five> ctrl(model, Gains(kind, 2));
    const auto run = Simulate(plant, p, model, &ctrl, CircleAbout({0.0, 0.35}), SimOptions());
    ASSERT_TRUE(run.ok()) << SlidingModeKindName(kind) << ": " << run.message;
    const TrackingMetrics m = CalcTrackingMetrics(run);
    EXPECT_LT(m.planar.rms, 5e-3) << SlidingModeKindName(kind);
    EXPECT_LT(std::hypot(run.samples.back().X[0] - run.samples.back().X_d[0],
                         run.samples.back().X[1] - run.samples.back().X_d[1]), 2e-3)
        << SlidingModeKindName(kind);
  }
}

TEST(SlidingModeTest, BadGainsNameTheKey) {
  auto message = [](SlidingModeOptions o) {
    try {
      o.Resolve(3);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SlidingModeOptions o = Gains(SlidingModeKind::kSyncSmc);
  o.Lambda = {1, 2};
  EXPECT_EQ(message(o).rfind("Lambda: expected 3", 0), 0u) << message(o);
  o = Gains(SlidingModeKind::kSyncSmc);
  o.K = {1, 0, 1};
  EXPECT_EQ(message(o).rfind("K[1]: expected a positive gain", 0), 0u) << message(o);
  o = Gains(SlidingModeKind::kSyncSmc);
  o.c = {1, -1, 1};
  EXPECT_EQ(message(o).rfind("c[1]: expected a positive coupling", 0), 0u) << message(o);
  o = Gains(SlidingModeKind::kFassmc);
  o.eta = -1;
  EXPECT_EQ(message(o).rfind("eta:", 0), 0u) << message(o);
  o = Gains(SlidingModeKind::kSmc);
  o.mu = 1.0;
  EXPECT_EQ(message(o).rfind("mu: not a gain of smc", 0), 0u) << message(o);
}

}  // namespace
}  // namespace fassmc

namespace fassmc {
namespace {

// The controllers are templated on the scalar: with Jet gains, the derivative
// of a closed-loop result with respect to a gain equals central differences
// of double runs (boundary-layer SMC and FASSMC; smc's sign() has none).
TEST(SlidingModeTest, GainDerivativesFlowThroughTheClosedLoop) {
  using JetMech = ThreeRrr<testing::Jet1>;
  const RobotParams<double> robot = Mech::DefaultParams();
  const PlantOptions plant_opt = UncertainPlant();
  SimOptions sim;
  sim.duration = 1.0;
  const TrajectoryOptions traj = CircleAbout({0, 0, 0});
  for (SlidingModeKind kind : {SlidingModeKind::kSmcBoundaryLayer, SlidingModeKind::kFassmc}) {
    const SlidingModeOptions opt = Gains(kind);
    // Sum of squared planar errors over the run, as a function of Lambda_1 and eta.
    auto cost_double = [&](double lambda1, double eta) {
      const Model model(robot), plant(MakePlantParams(robot, plant_opt));
      SlidingModeController<Mech> c(model, opt);
      c.gains().Lambda[0] = lambda1;
      c.gains().eta = eta;
      const auto run = Simulate(plant, plant_opt, model, &c, traj, sim);
      EXPECT_TRUE(run.ok());
      double sum = 0;
      for (const auto& s : run.samples) sum += (s.X - s.X_d).head<2>().squaredNorm();
      return sum;
    };
    const ActiveJointModel<JetMech> model(robot.Cast<testing::Jet1>());
    const ActiveJointModel<JetMech> plant(MakePlantParams(robot, plant_opt).Cast<testing::Jet1>());
    for (int which = 0; which < (kind == SlidingModeKind::kFassmc ? 2 : 1); ++which) {
      SlidingModeController<JetMech> c(model, opt);
      if (which == 0) c.gains().Lambda[0] = testing::MakeJet(opt.Lambda[0], 1.0);
      if (which == 1) c.gains().eta = testing::MakeJet(opt.eta, 1.0);
      const auto run = Simulate(plant, plant_opt, model, &c, traj, sim);
      ASSERT_TRUE(run.ok()) << run.message;
      testing::Jet1 sum(0.0);
      for (const auto& s : run.samples) sum += (s.X - s.X_d).head<2>().squaredNorm();
      const double l = opt.Lambda[0], e = opt.eta;
      const double h = which == 0 ? 1e-5 : 1e-3;
      const double fd = which == 0 ? (cost_double(l + h, e) - cost_double(l - h, e)) / (2 * h)
                                   : (cost_double(l, e + h) - cost_double(l, e - h)) / (2 * h);
      EXPECT_NEAR(sum.a, cost_double(l, e), 1e-12 * sum.a) << SlidingModeKindName(kind);
      EXPECT_NEAR(sum.v[0], fd, 1e-5 * std::abs(fd) + 1e-12) << SlidingModeKindName(kind) << (which ? " eta" : " Lambda_1");
      EXPECT_NE(sum.v[0], 0.0);
    }
  }
}

}  // namespace
}  // namespace fassmc

namespace fassmc {
namespace {

// Leakage and projection keep W bounded: with a constant disturbance the
// projection holds |W|_F at its bound, and leakage ends with a smaller W.
TEST(SlidingModeTest, LeakageAndProjectionBoundTheWeights) {
  const Model model(Mech::DefaultParams());
  PlantOptions p;
  p.disturbance.offset = {0.3, -0.2, 0.25};
  auto final_and_max_W = [&](double leakage, double w_max) {
    SlidingModeOptions opt = Gains(SlidingModeKind::kFassmc);
    opt.leakage = leakage;
    opt.w_max = w_max;
    SlidingModeController<Mech> ctrl(model, opt);
    const auto run = Simulate(model, p, model, &ctrl, CircleAbout({0, 0, 0}), SimOptions());
    EXPECT_TRUE(run.ok()) << run.message;
    const size_t col = run.controller_state_names.size() - 1;
    EXPECT_EQ(run.controller_state_names[col], "W_norm");
    EXPECT_EQ(run.weight_norm_index, static_cast<int>(col)) << "the metrics find |W| by this index";
    double mx = 0.0;
    for (const auto& s : run.samples) mx = std::max(mx, s.controller_state[col]);
    return std::make_pair(run.samples.back().controller_state[col], mx);
  };
  const auto plain = final_and_max_W(0.0, 0.0);
  const auto projected = final_and_max_W(0.0, 0.2);
  const auto leaky = final_and_max_W(2.0, 0.0);
  EXPECT_GT(plain.second, 0.3);
  EXPECT_LE(projected.second, 0.2 + 1e-12);
  EXPECT_LT(leaky.first, 0.9 * plain.first);
}

// The leakage is a gain: set through gains() (as tuning does) with the
// option at 0, it acts exactly as the option would, and it does act.
TEST(SlidingModeTest, LeakageSetThroughTheGainsActs) {
  const Model model(Mech::DefaultParams());
  PlantOptions p;
  p.disturbance.offset = {0.3, -0.2, 0.25};
  SimOptions sim;
  sim.duration = 2.0;
  const SlidingModeOptions plain = Gains(SlidingModeKind::kFassmc);
  SlidingModeOptions leaky_option = plain;
  leaky_option.leakage = 2.0;
  SlidingModeController<Mech> a(model, plain), b(model, plain), c(model, leaky_option);
  b.gains().leakage = 2.0;
  const auto ra = Simulate(model, p, model, &a, CircleAbout({0, 0, 0}), sim);
  const auto rb = Simulate(model, p, model, &b, CircleAbout({0, 0, 0}), sim);
  const auto rc = Simulate(model, p, model, &c, CircleAbout({0, 0, 0}), sim);
  ASSERT_TRUE(ra.ok() && rb.ok() && rc.ok());
  ASSERT_EQ(rb.samples.size(), rc.samples.size());
  for (size_t k = 0; k < rb.samples.size(); ++k) {
    ASSERT_EQ(rb.samples[k].tau, rc.samples[k].tau) << "sample " << k;
  }
  EXPECT_TRUE(b.W() == c.W());
  EXPECT_NE(ra.samples.back().tau, rb.samples.back().tau) << "the leakage set through gains() is ignored";
  EXPECT_LT(std::sqrt(b.W().squaredNorm()), 0.9 * std::sqrt(a.W().squaredNorm()));
}

}  // namespace
}  // namespace fassmc
