// Trajectories: the closed-form derivatives equal Jet derivatives of the
// pose (first) and central differences of the velocity (second); the
// waypoints rest at every point (the Delta's pick-and-place cycle) or, blended,
// pass the inner points without stopping; bad options are rejected with the
// field's name.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include "test_util.h"
#include "trajectories/trajectory.h"

namespace fassmc {
namespace {

// The Delta's pick-and-place cycle (docs/delta.md#tasks): up 25 mm, across 305 mm,
// down, and back; 0.3, 0.6, 0.3 s per leg, 2.4 s in all without a blend.
TrajectoryOptions PickAndPlace(double blend, double start_time = 0.0) {
  TrajectoryOptions w;
  w.type = TrajectoryType::kWaypoints;
  const double x = 0.1525, z = -0.80, up = 0.025;
  w.points = {{-x, 0, z}, {-x, 0, z + up}, {x, 0, z + up}, {x, 0, z}, {x, 0, z + up}, {-x, 0, z + up}, {-x, 0, z}};
  w.durations = {0.3, 0.6, 0.3, 0.3, 0.6, 0.3};
  w.blend = blend;
  w.start_time = start_time;
  return w;
}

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
  // Started after t = 0 (differences across the start would see its jerk).
  out.push_back(PickAndPlace(0.0, 0.05));
  out.push_back(PickAndPlace(0.15, 0.05));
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

TEST(TrajectoryTest, WaypointsRestAtEveryPointAndBlendedOnlyAtTheEnds) {
  const TrajectoryOptions w = PickAndPlace(0.0);
  const double ends[] = {0.0, 0.3, 0.9, 1.2, 1.5, 2.1, 2.4};
  for (int k = 0; k < 7; ++k) {
    const auto r = EvalTrajectory(w, ends[k]);
    for (int j = 0; j < 3; ++j) {
      // (Zero up to the rounding of the summed segment times.)
      EXPECT_NEAR(r.X[j], w.points[k][j], 1e-15) << k;
      EXPECT_NEAR(r.dX[j], 0.0, 1e-13) << k;
      EXPECT_NEAR(r.ddX[j], 0.0, 1e-12) << k;
    }
  }
  // Halfway across: the quintic's peak speed 15/8 of the mean, 305 mm in 0.6 s.
  EXPECT_NEAR(EvalTrajectory(w, 0.6).dX[0], 15.0 / 8.0 * 0.305 / 0.6, 1e-12);
  EXPECT_NEAR(EvalTrajectory(w, 3.0).X[0], -0.1525, 1e-15);  // holds the last point
  // Blended: the same points at the ends, 5 x 0.15 s sooner, and moving at
  // the inner points (the lift and the move across overlap).
  const TrajectoryOptions b = PickAndPlace(0.15);
  const auto end = EvalTrajectory(b, 2.4 - 5 * 0.15);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(end.X[j], w.points[0][j], 1e-15);
    EXPECT_NEAR(end.dX[j], 0.0, 1e-13);
  }
  EXPECT_GT(EvalTrajectory(b, 0.3 - 0.15).dX.norm(), 0.1);
  // Within the box the points span: no overshoot in height.
  for (double t = 0.0; t < 1.65; t += 0.01) {
    const auto r = EvalTrajectory(b, t);
    EXPECT_LE(r.X[2], -0.775 + 1e-15);
    EXPECT_GE(r.X[2], -0.80 - 1e-15);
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
  TrajectoryOptions w = PickAndPlace(0.0);
  w.points[2] = {0.1, 0.0};
  EXPECT_EQ(message(w).rfind("points[2]:", 0), 0u) << message(w);
  w = PickAndPlace(0.0);
  w.durations.pop_back();
  EXPECT_EQ(message(w).rfind("durations:", 0), 0u) << message(w);
  w = PickAndPlace(0.0);
  w.durations[1] = -0.6;
  EXPECT_EQ(message(w).rfind("durations[1]:", 0), 0u) << message(w);
  w = PickAndPlace(0.3);  // as long as a lift: the next segment would start with it
  EXPECT_EQ(message(w).rfind("blend:", 0), 0u) << message(w);
  w = PickAndPlace(0.0);
  w.points.resize(1);
  w.durations.clear();
  EXPECT_EQ(message(w).rfind("durations:", 0), 0u) << message(w);  // no segment, no duration: missing
}

}  // namespace
}  // namespace fassmc
