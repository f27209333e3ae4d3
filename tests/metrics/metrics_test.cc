// The metrics of a run on synthetic runs whose answers are known by hand:
// RMS and max of error series, the settling time of the planar error to its
// band, the control energy of a constant torque, the chattering index of a
// square wave, the synchronization error with unit coupling, and the planar
// error from 1 s on.
#include "metrics/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "models/registry.h"

namespace fassmc {
namespace {

using Mech = ThreeRrr<double>;
using Sample = SimSample<Mech>;

// A run of n + 1 control samples t_k = k / 1000 s that follows its reference
// exactly with zero torque; `shape` then sets each sample's errors and torques.
SimResult<Mech> SyntheticRun(int n, const std::function<void(int k, Sample*)>& shape = {}) {
  SimResult<Mech> run;
  for (int k = 0; k <= n; ++k) {
    Sample s;
    s.t = k / 1000.0;
    s.theta_d << 0.3, -0.2, 0.1;
    s.theta = s.theta_d;
    s.dtheta.setZero();
    s.theta_meas = s.theta;
    s.dtheta_meas.setZero();
    s.dtheta_d.setZero();
    s.ddtheta_d.setZero();
    s.X_d << 0.01, -0.02, 0.05;
    s.X = s.X_d;
    s.tau.setZero();
    s.sing_inverse = s.sing_direct = 1.0;
    if (shape) shape(k, &s);
    run.samples.push_back(s);
  }
  return run;
}

// The planar error of a sample set to `e` [m], along the direction (3, 4) / 5.
void SetPlanarError(double e, Sample* s) {
  s->X[0] = s->X_d[0] + 0.6 * e;
  s->X[1] = s->X_d[1] + 0.8 * e;
}

TEST(MetricsTest, ARunWithoutSamplesHasZeroMetrics) {
  const TrackingMetrics m = CalcTrackingMetrics(SimResult<Mech>{});
  EXPECT_EQ(m.num_samples, 0);
  ASSERT_EQ(m.joint.size(), 3u);
  EXPECT_EQ(m.joint[0].rms, 0.0);
  EXPECT_EQ(m.joint[0].max, 0.0);
  EXPECT_EQ(m.planar.rms, 0.0);
  EXPECT_EQ(m.control_energy, 0.0);
  EXPECT_EQ(m.chattering_index, 0.0);
}

TEST(MetricsTest, JointTaskAndPlanarErrorsOfAKnownSeries) {
  const double e1[] = {1e-3, -2e-3, 3e-3, -4e-3};
  const SimResult<Mech> run = SyntheticRun(3, [&](int k, Sample* s) {
    s->theta[0] = s->theta_d[0] + e1[k];
    s->X[0] = s->X_d[0] + (k % 2 ? -3e-3 : 3e-3);  // |x error| 3 mm, |y error| 4 mm: planar 5 mm
    s->X[1] = s->X_d[1] + 4e-3;
  });
  const TrackingMetrics m = CalcTrackingMetrics(run);
  EXPECT_EQ(m.num_samples, 4);
  EXPECT_DOUBLE_EQ(m.duration, 0.003);
  ASSERT_EQ(m.joint.size(), 3u);
  EXPECT_EQ(m.joint_names, (std::vector<std::string>{"theta1", "theta2", "theta3"}));
  EXPECT_NEAR(m.joint[0].rms, std::sqrt(30.0 / 4) * 1e-3, 1e-15);
  EXPECT_NEAR(m.joint[0].max, 4e-3, 1e-15);
  EXPECT_EQ(m.joint[1].rms, 0.0);
  EXPECT_EQ(m.joint[2].max, 0.0);
  ASSERT_EQ(m.task.size(), 3u);
  EXPECT_EQ(m.task_names, (std::vector<std::string>{"x", "y", "phi"}));
  EXPECT_NEAR(m.task[0].rms, 3e-3, 1e-15);
  EXPECT_NEAR(m.task[1].max, 4e-3, 1e-15);
  EXPECT_EQ(m.task[2].rms, 0.0);
  EXPECT_NEAR(m.planar.rms, 5e-3, 1e-15);
  EXPECT_NEAR(m.planar.max, 5e-3, 1e-15);
}

TEST(MetricsTest, SettlingTimeIsWhenThePlanarErrorLastEntersTheBand) {
  // 2 mm until 0.3 s, then 0.5 mm: settled at the first sample inside, 0.3 s.
  auto entering = [](int k, Sample* s) { SetPlanarError(k < 300 ? 2e-3 : 0.5e-3, s); };
  const TrackingMetrics m = CalcTrackingMetrics(SyntheticRun(2000, entering));
  EXPECT_EQ(m.settling_band, 1e-3);
  EXPECT_NEAR(m.settling_time, 0.3, 1e-12);
  // A later excursion out of the band (1.5 mm, 0.70-0.709 s) moves it to 0.71 s.
  const TrackingMetrics again = CalcTrackingMetrics(SyntheticRun(2000, [&](int k, Sample* s) {
    entering(k, s);
    if (k >= 700 && k < 710) SetPlanarError(1.5e-3, s);
  }));
  EXPECT_NEAR(again.settling_time, 0.71, 1e-12);
  // Inside the band from the start: settled at once.
  const TrackingMetrics at_once = CalcTrackingMetrics(SyntheticRun(100, [](int, Sample* s) { SetPlanarError(0.9e-3, s); }));
  EXPECT_EQ(at_once.settling_time, 0.0);
}

TEST(MetricsTest, ARunThatNeverSettlesHasANegativeSettlingTime) {
  const TrackingMetrics never = CalcTrackingMetrics(SyntheticRun(500, [](int, Sample* s) { SetPlanarError(2e-3, s); }));
  EXPECT_LT(never.settling_time, 0.0);
  // Out of the band again at the last sample: not settled either.
  const TrackingMetrics late = CalcTrackingMetrics(SyntheticRun(500, [](int k, Sample* s) {
    SetPlanarError(k < 500 ? 0.5e-3 : 1.2e-3, s);
  }));
  EXPECT_LT(late.settling_time, 0.0);
}

TEST(MetricsTest, ControlEnergyOfAConstantTorqueIsTauSquaredTimesTheDuration) {
  const double T = 1.5, tau = 2.5;
  const TrackingMetrics m = CalcTrackingMetrics(SyntheticRun(1500, [&](int, Sample* s) { s->tau[1] = tau; }));
  EXPECT_DOUBLE_EQ(m.duration, T);
  EXPECT_NEAR(m.control_energy, tau * tau * T, 1e-12 * tau * tau * T);
  EXPECT_EQ(m.peak_torque, tau);
  EXPECT_EQ(m.chattering_index, 0.0) << "a constant torque does not chatter";
  // Every joint: |tau|^2 T.
  const TrackingMetrics all = CalcTrackingMetrics(SyntheticRun(1500, [](int, Sample* s) { s->tau << 1.0, -2.0, 3.0; }));
  EXPECT_NEAR(all.control_energy, 14.0 * T, 1e-12 * 14.0 * T);
  EXPECT_EQ(all.peak_torque, 3.0);
}

TEST(MetricsTest, ChatteringIndexOfASquareWaveIsItsTotalVariationPerSecond) {
  // Joint 1: +-3 N m at 5 Hz; joint 3: +-1 N m at 10 Hz; over 1 s. A square
  // wave of amplitude a and frequency f varies by 2a twice a period: 4 a f per second.
  auto square = [](int k, int half_period, double a) { return (k / half_period) % 2 == 0 ? a : -a; };
  const TrackingMetrics m = CalcTrackingMetrics(SyntheticRun(1000, [&](int k, Sample* s) {
    s->tau[0] = square(k, 100, 3.0);
    s->tau[2] = square(k, 50, 1.0);
  }));
  EXPECT_DOUBLE_EQ(m.duration, 1.0);
  EXPECT_NEAR(m.chattering_index, 4 * 3.0 * 5 + 4 * 1.0 * 10, 1e-9);
  EXPECT_EQ(m.peak_torque, 3.0);
}

TEST(MetricsTest, SyncErrorUsesUnitCouplingCyclically) {
  // e = (1, 2, 4) mm: eps = (e1 - e2, e2 - e3, e3 - e1) = (-1, -2, 3) mm.
  const TrackingMetrics m = CalcTrackingMetrics(SyntheticRun(10, [](int, Sample* s) {
    s->theta = s->theta_d + Vec<double, 3>(1e-3, 2e-3, 4e-3);
  }));
  EXPECT_NEAR(m.sync_rms, std::sqrt(14.0 / 3) * 1e-3, 1e-15);
  // Equal errors on every joint are synchronized: no sync error, whatever their size.
  const TrackingMetrics same = CalcTrackingMetrics(SyntheticRun(10, [](int, Sample* s) {
    s->theta = s->theta_d + Vec<double, 3>::Constant(0.02);
  }));
  EXPECT_NEAR(same.joint[0].rms, 0.02, 1e-15);
  EXPECT_NEAR(same.sync_rms, 0.0, 1e-15);
}

TEST(MetricsTest, PlanarErrorAfterCountsFromOneSecondOn) {
  // 1 cm (with a 5 cm spike just before 1 s) until 1 s, 1 mm from 1 s on.
  const TrackingMetrics m = CalcTrackingMetrics(SyntheticRun(2000, [](int k, Sample* s) {
    SetPlanarError(k == 999 ? 5e-2 : k < 1000 ? 1e-2 : 1e-3, s);
  }));
  EXPECT_EQ(m.after_time, 1.0);
  EXPECT_NEAR(m.planar_after.rms, 1e-3, 1e-15);
  EXPECT_NEAR(m.planar_after.max, 1e-3, 1e-15);
  EXPECT_NEAR(m.planar.max, 5e-2, 1e-15);
  EXPECT_GT(m.planar.rms, 5e-3);
  // The time is counted from the first sample: the same run shifted by 0.5 s.
  const TrackingMetrics shifted = CalcTrackingMetrics(SyntheticRun(2000, [](int k, Sample* s) {
    s->t += 0.5;
    SetPlanarError(k < 1000 ? 1e-2 : 1e-3, s);
  }));
  EXPECT_NEAR(shifted.planar_after.max, 1e-3, 1e-15);
}

TEST(MetricsTest, FinalWNormIsTheLastSampleOfTheControllersWNorm) {
  EXPECT_EQ(CalcTrackingMetrics(SyntheticRun(5)).final_W_norm, -1.0) << "no W";
  SimResult<Mech> run = SyntheticRun(5, [](int k, Sample* s) { s->controller_state = {10.0 * k, 0.5 * k}; });
  run.controller_state_names = {"s_norm", "W_norm"};
  run.weight_norm_index = 1;
  EXPECT_EQ(CalcTrackingMetrics(run).final_W_norm, 2.5);
}

}  // namespace
}  // namespace fassmc
