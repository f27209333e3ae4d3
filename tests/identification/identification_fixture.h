// Simulated recordings for the identification tests: a plant whose dynamic
// parameters differ from the nominal robot, driven by computed torque on the
// nominal model along a sum of sines, sampled at 1 kHz.
#pragma once

#include <cmath>
#include <random>

#include "controllers/controller_factory.h"
#include "identification/recording.h"
#include "models/mechanisms/delta.h"
#include "models/registry.h"
#include "sim/simulator.h"

namespace fassmc::testing {

// The nominal 3-RRR with every dynamic parameter moved, and friction.
inline RobotParams<double> TruePlant(const RobotParams<double>& nominal) {
  RobotParams<double> p = nominal;
  p.m1 = 1.15; p.r1 = 0.21; p.I1 = 0.0037;
  p.m2 = 1.32; p.r2 = 0.28; p.I2 = 0.0081;
  p.m_p = 0.71; p.I_p = 0.0062;
  p.b_v = 0.05; p.f_c = 0.03;
  return p;
}

// The nominal 3-RRR and that plant.
inline const RobotParams<double> kNominal = ThreeRrr<double>::DefaultParams();
inline const RobotParams<double> kTrue = TruePlant(kNominal);

inline double RelErr(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Sums of sines about the home pose; `variant` 0 excites, 1 is held out.
inline TrajectoryOptions TestTrajectory(int variant, int num_task = 3) {
  TrajectoryOptions t;
  t.type = TrajectoryType::kSines;
  t.num_task = num_task;
  t.ramp_time = 0.5;
  const double f0 = variant == 0 ? 0.4 : 0.37;
  const double mult[3] = {1, 2, 4};
  const double amp[3][3] = {{0.06, 0.05, 0.25}, {0.03, 0.03, 0.12}, {0.012, 0.014, 0.06}};
  const double ph[3][3] = {{0, 90, 30}, {40, 170, 260}, {300, 20, 120}};
  for (int k = 0; k < 3; ++k) {
    SineComponent c;
    c.frequency_hz = mult[k] * f0;
    for (int j = 0; j < num_task; ++j) {
      c.amplitude.push_back(amp[k][j]);
      c.phase_deg.push_back(ph[k][j] + 55.0 * variant);
    }
    t.components.push_back(c);
  }
  return t;
}

struct NoiseLevels {
  double theta = 0.0, dtheta = 0.0, tau = 0.0;
};

// Runs `plant` on the trajectory and returns what the sensors record.
template <class Mech>
identification::Recording Record(const RobotParams<double>& nominal, const RobotParams<double>& plant_params,
                                 const TrajectoryOptions& traj_in, double duration, const NoiseLevels& noise = {},
                                 unsigned seed = 3) {
  const ActiveJointModel<Mech> model(nominal), plant(plant_params);
  ControllerOptions c;
  c.type = ControllerKind::kComputedTorque;
  c.computed_torque.kp.assign(Mech::kNumActive, 400.0);
  c.computed_torque.kd.assign(Mech::kNumActive, 40.0);
  c.Resolve(Mech::kNumActive);
  auto controller = MakeController<Mech>(c, model);
  TrajectoryOptions traj = traj_in;
  const Vec<double, Mech::kNumTask> home = Mech::HomePose();
  ResolveTrajectory(std::vector<double>(home.data(), home.data() + Mech::kNumTask), &traj);
  SimOptions so;
  so.duration = duration;
  so.initial_offset.assign(Mech::kNumTask, 0.0);
  const SimResult<Mech> run = Simulate(plant, PlantOptions{}, model, controller.get(), traj, so);
  EXPECT_TRUE(run.ok()) << run.message;
  const int n = static_cast<int>(run.samples.size()), kN = Mech::kNumActive;
  identification::Recording rec;
  rec.theta.resize(n, kN);
  rec.dtheta.resize(n, kN);
  rec.tau.resize(n, kN);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const auto& s = run.samples[k];
    rec.t.push_back(s.t);
    for (int i = 0; i < kN; ++i) {
      rec.theta(k, i) = s.theta[i] + noise.theta * g(rng);
      rec.dtheta(k, i) = s.dtheta[i] + noise.dtheta * g(rng);
      rec.tau(k, i) = s.tau[i] + noise.tau * g(rng);
    }
  }
  return rec;
}

// The six quantities a horizontal-plane log of the symmetric 3-RRR
// determines. The passive link moves with its two joints B and C, so its
// kinetic energy is 1/2 a |v_B|^2 + b v_B.v_C + 1/2 c |v_C|^2 with
// lambda = r2 / l2, a = m2 (1 - lambda)^2 + I2 / l2^2,
// b = m2 lambda (1 - lambda) - I2 / l2^2, c = m2 lambda^2 + I2 / l2^2.
// |v_B|^2 = l1^2 theta'^2 lumps a into the active link; the three |v_C|^2
// sum to 3 |v_P|^2 + 3 r_p^2 phi'^2 (the platform points are symmetric), so c
// lumps into the platform's mass and inertia; b stays on its own.
struct Lumped {
  double active, coupling, platform_mass, platform_inertia;
};
inline Lumped LumpedOf(const RobotParams<double>& p) {
  const double lambda = p.r2 / p.l2, i2 = p.I2 / (p.l2 * p.l2);
  const double a = p.m2 * (1 - lambda) * (1 - lambda) + i2, b = p.m2 * lambda * (1 - lambda) - i2,
               c = p.m2 * lambda * lambda + i2;
  return {p.I1 + p.m1 * p.r1 * p.r1 + a * p.l1 * p.l1, b, p.m_p + 3 * c, p.I_p + 3 * c * p.r_p * p.r_p};
}

// The nominal Delta with every dynamic parameter moved, and friction (I_p
// too, which a platform that only translates never shows).
inline RobotParams<double> TrueDelta() {
  RobotParams<double> p = Delta<double>::DefaultParams();
  p.m1 = 0.41; p.r1 = 0.135; p.I1 = 0.0052;
  p.m2 = 0.095; p.r2 = 0.37; p.I2 = 0.0050;
  p.m_p = 0.26; p.I_p = 0.0004;
  p.b_v = 0.04; p.f_c = 0.03;
  return p;
}

// Sums of sines in space about the Delta's home pose; `variant` 0 excites,
// 1 is held out.
inline TrajectoryOptions DeltaTrajectory(int variant) {
  TrajectoryOptions t = TestTrajectory(variant, 3);
  const double z_amp[3] = {0.04, 0.02, 0.01};
  for (int k = 0; k < 3; ++k) t.components[k].amplitude[2] = z_amp[k];
  return t;
}

// The four inertial combinations a Delta's torques determine under gravity
// (docs/delta.md#identification): with lambda = r2 / l2 the forearm's energy is
// 1/2 a |v_B|^2 + b v_B.v_C + 1/2 c |v_C|^2 (a, b, c as for the 3-RRR) and
// its weight hangs (1 - lambda) at B and lambda at C. v_C = P' in every
// chain, so a lumps into the arm, c into the platform's moving mass
// m_p + 3c; gravity adds the arm's first moment with (1 - lambda) m2 l1 and
// the platform's weight m_p + 3 m2 lambda. As m_p + 3c = m_p + 3 m2 lambda
// - 3b, the moving mass follows from the weight and b: four, not five.
struct DeltaLumped {
  double arm_inertia, arm_moment, platform_weight, coupling;
};
inline DeltaLumped DeltaLumpedOf(const RobotParams<double>& p) {
  const double lambda = p.r2 / p.l2, i2 = p.I2 / (p.l2 * p.l2);
  return {p.I1 + p.m1 * p.r1 * p.r1 + p.l1 * p.l1 * (p.m2 * (1 - lambda) * (1 - lambda) + i2),
          p.m1 * p.r1 + p.m2 * (1 - lambda) * p.l1, p.m_p + 3 * p.m2 * lambda,
          p.m2 * lambda * (1 - lambda) - i2};
}

}  // namespace fassmc::testing
