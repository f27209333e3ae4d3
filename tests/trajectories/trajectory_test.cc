// Trajectories: the closed-form derivatives equal Jet derivatives of the
// pose (first) and central differences of the velocity (second); bad options
// are rejected with the field's name.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include "test_util.h"
#include "trajectories/trajectory.h"

namespace fassmc {
namespace {

std::vector<TrajectoryOptions> AllTypes() {
  std::vector<TrajectoryOptions> out;
  TrajectoryOptions c;
  c.center = {0.01, -0.02, 0.1};
  c.start_angle_deg = 30;
  out.push_back(c);
  TrajectoryOptions q;
  q.type = TrajectoryType::kQuintic;
  q.start = {0.0, 0.0, 0.0};
  q.end = {0.05, -0.03, 0.2};
  q.start_time = 0.5;
  q.move_time = 1.5;
  out.push_back(q);
  TrajectoryOptions s;
  s.type = TrajectoryType::kSines;
  s.center = {0.0, 0.0, 0.0};
  s.components = {{{0.03, 0.02, 0.1}, 0.4, {0, 90, 45}}, {{0.01, 0.015, 0.05}, 1.3, {}}};
  out.push_back(s);
  // The same sum faded in over 1.2 s (the derivative checks sample inside the ramp).
  TrajectoryOptions ramped = s;
  ramped.center = {0.01, -0.02, 0.05};
  ramped.ramp_time = 1.2;
  out.push_back(ramped);
  return out;
}

TEST(TrajectoryTest, DerivativesAreExact) {
  for (const TrajectoryOptions& opt : AllTypes()) {
    opt.Validate();
    for (double t = 0.0; t < 3.0; t += 0.173) {
      const auto r = EvalTrajectory(opt, t);
      const auto rj = EvalTrajectory(opt, testing::MakeJet(t, 1.0));
      const double h = 1e-6;
      const auto rp = EvalTrajectory(opt, t + h), rm = EvalTrajectory(opt, t - h);
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(rj.X[j].a, r.X[j], 1e-15);
        EXPECT_NEAR(rj.X[j].v[0], r.dX[j], 1e-12) << TrajectoryTypeName(opt.type) << " t=" << t;
        EXPECT_NEAR((rp.dX[j] - rm.dX[j]) / (2 * h), r.ddX[j], 1e-6) << TrajectoryTypeName(opt.type);
      }
    }
  }
}

TEST(TrajectoryTest, CircleAndQuinticHaveTheirShape) {
  const TrajectoryOptions c = AllTypes()[0];
  for (double t = 0.0; t < 7.0; t += 0.5) {
    const auto r = EvalTrajectory(c, t);
    EXPECT_NEAR(std::hypot(r.X[0] - 0.01, r.X[1] + 0.02), 0.1, 1e-15);
    EXPECT_DOUBLE_EQ(r.X[2], 0.1);
  }
  const TrajectoryOptions q = AllTypes()[1];
  const auto before = EvalTrajectory(q, 0.2), after = EvalTrajectory(q, 2.5);
  EXPECT_DOUBLE_EQ(before.X[0], 0.0);
  EXPECT_DOUBLE_EQ(after.X[0], 0.05);
  EXPECT_DOUBLE_EQ(after.dX[1], 0.0);
  EXPECT_DOUBLE_EQ(before.ddX[2], 0.0);
}

// The fade-in starts at rest on the centre, is smooth through the ramp (the
// derivative checks above), and leaves the plain sum of sines after it.
TEST(TrajectoryTest, SinesFadeInFromRestAtTheCentre) {
  const TrajectoryOptions ramped = AllTypes()[3];
  TrajectoryOptions plain = ramped;
  plain.ramp_time = 0;
  const auto r0 = EvalTrajectory(ramped, 0.0);
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(r0.X[j], ramped.center[j]);
    EXPECT_EQ(r0.dX[j], 0.0);
    EXPECT_EQ(r0.ddX[j], 0.0);
  }
  // Just after the start: velocity O(t^2), so the reference leaves the centre gently.
  const auto early = EvalTrajectory(ramped, 1e-3);
  EXPECT_LT(early.dX.norm(), 1e-5);
  // Inside the ramp the sum is scaled down; after it the two are identical.
  const auto mid = EvalTrajectory(ramped, 0.6), mid_plain = EvalTrajectory(plain, 0.6);
  EXPECT_NEAR(mid.X[0] - ramped.center[0], 0.5 * (mid_plain.X[0] - plain.center[0]), 1e-15);  // s(1/2) = 1/2
  for (double t : {1.2, 1.7, 2.9}) {
    const auto a = EvalTrajectory(ramped, t), b = EvalTrajectory(plain, t);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(a.X[j], b.X[j], 1e-15) << t;
      EXPECT_NEAR(a.dX[j], b.dX[j], 1e-15) << t;
      EXPECT_NEAR(a.ddX[j], b.ddX[j], 1e-14) << t;
    }
  }
  // Finite differences of the pose and the velocity across the whole ramp, and
  // the Jet's derivative of the velocity equals ddX.
  const double h = 1e-6;
  for (double t = 0.01; t < 1.3; t += 0.037) {
    const auto r = EvalTrajectory(ramped, t), rp = EvalTrajectory(ramped, t + h), rm = EvalTrajectory(ramped, t - h);
    const auto rj = EvalTrajectory(ramped, testing::MakeJet(t, 1.0));
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR((rp.X[j] - rm.X[j]) / (2 * h), r.dX[j], 1e-8) << "t=" << t;
      EXPECT_NEAR((rp.dX[j] - rm.dX[j]) / (2 * h), r.ddX[j], 1e-6) << "t=" << t;
      EXPECT_NEAR(rj.dX[j].v[0], r.ddX[j], 1e-12) << "t=" << t;
    }
  }
}

TEST(TrajectoryTest, BadOptionsNameTheirField) {
  auto message = [](TrajectoryOptions o) {
    try {
      o.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TrajectoryOptions c = AllTypes()[0];
  c.radius = -1;
  EXPECT_EQ(message(c).rfind("radius:", 0), 0u) << message(c);
  c = AllTypes()[0];
  c.center = {0.0, 0.0};
  EXPECT_EQ(message(c).rfind("center:", 0), 0u);
  TrajectoryOptions q = AllTypes()[1];
  q.move_time = 0;
  EXPECT_EQ(message(q).rfind("move_time:", 0), 0u);
  TrajectoryOptions s = AllTypes()[2];
  s.components[1].amplitude = {0.1, 0.2};  // one number would stand for every coordinate
  EXPECT_EQ(message(s).rfind("components[1].amplitude:", 0), 0u) << message(s);
  s = AllTypes()[3];
  s.ramp_time = -0.5;
  EXPECT_EQ(message(s).rfind("ramp_time:", 0), 0u) << message(s);
}

}  // namespace
}  // namespace fassmc
