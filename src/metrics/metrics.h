// Metrics of a run, in SI units: RMS and maximum of each joint error
// e_i = theta_i - theta_d_i [rad], of each task-coordinate error X - X_d
// [m, rad], and of the planar position error |(x, y) - (x_d, y_d)| [m] (also
// from t = 1 s on, past the transient of the paper's initial offset); the
// RMS synchronization error (eps_i = e_i - e_{i+1}, cyclic, with every c_i = 1
// so that controllers compare on one scale) [rad]; the settling time of the
// planar error to 1 mm (the time after which it stays below; -1 if it never
// does) [s]; the control energy int |tau|^2 dt [N^2 m^2 s]; the chattering
// index, the total variation of tau per second summed over joints [N m / s];
// the peak torque [N m]; and the final |W|_F of an adaptive controller.
// Averages are over the control samples (equally spaced); integrals are sums
// over the held torques times the sample period.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/simulator.h"

namespace fassmc {

struct ErrorStats {
  double rms = 0.0;
  double max = 0.0;   // of the absolute value
};

// RMS and max |x| of a series; zeros for an empty one.
ErrorStats CalcErrorStats(const std::vector<double>& x);

struct TrackingMetrics {
  std::vector<std::string> joint_names;
  std::vector<ErrorStats> joint;       // [rad]
  std::vector<std::string> task_names;
  std::vector<ErrorStats> task;        // x, y [m]; phi [rad]
  ErrorStats planar;                   // [m]
  ErrorStats planar_after;             // the planar error from t = after_time on [m]
  double after_time = 1.0;             // [s], past the transient of the initial offset
  double sync_rms = 0.0;               // [rad]
  double settling_time = -1.0;         // [s], -1: never within settling_band
  double settling_band = 1e-3;         // [m]
  double control_energy = 0.0;         // [N^2 m^2 s]
  double chattering_index = 0.0;       // [N m / s]
  double peak_torque = 0.0;            // [N m]
  double final_W_norm = -1.0;          // -1: the controller has no W
  int num_samples = 0;
  double duration = 0.0;               // of the samples [s]
};

template <class Mech>
TrackingMetrics CalcTrackingMetrics(const SimResult<Mech>& run) {
  constexpr int kN = Mech::kNumActive;
  constexpr int kNX = Mech::kNumTask;
  TrackingMetrics m;
  const size_t num = run.samples.size();
  m.num_samples = static_cast<int>(num);
  m.duration = num ? run.samples.back().t - run.samples.front().t : 0.0;
  std::vector<double> e(num);
  for (int i = 0; i < kN; ++i) {
    for (size_t k = 0; k < num; ++k) e[k] = run.samples[k].theta[i] - run.samples[k].theta_d[i];
    m.joint_names.push_back("theta" + std::to_string(i + 1));
    m.joint.push_back(CalcErrorStats(e));
  }
  for (int j = 0; j < kNX; ++j) {
    for (size_t k = 0; k < num; ++k) e[k] = run.samples[k].X[j] - run.samples[k].X_d[j];
    m.task_names.push_back(Mech::TaskNames()[j]);
    m.task.push_back(CalcErrorStats(e));
  }
  for (size_t k = 0; k < num; ++k) {
    e[k] = std::hypot(run.samples[k].X[0] - run.samples[k].X_d[0],
                      run.samples[k].X[1] - run.samples[k].X_d[1]);
  }
  m.planar = CalcErrorStats(e);
  std::vector<double> late;
  for (size_t k = 0; k < num; ++k) {
    if (run.samples[k].t - run.samples.front().t >= m.after_time) late.push_back(e[k]);
  }
  m.planar_after = CalcErrorStats(late);
  // Settling: the first sample after the last one outside the band.
  m.settling_time = 0.0;
  for (size_t k = num; k-- > 0;) {
    if (e[k] > m.settling_band) {
      m.settling_time = k + 1 < num ? run.samples[k + 1].t - run.samples.front().t : -1.0;
      break;
    }
  }
  // Synchronization error with unit coupling.
  double sum = 0.0;
  for (size_t k = 0; k < num; ++k) {
    const auto& s = run.samples[k];
    for (int i = 0; i < kN; ++i) {
      const int next = (i + 1) % kN;
      const double eps = (s.theta[i] - s.theta_d[i]) - (s.theta[next] - s.theta_d[next]);
      sum += eps * eps;
    }
  }
  m.sync_rms = num ? std::sqrt(sum / (num * kN)) : 0.0;
  // Torques: energy of the held torques, total variation, peak.
  const double h = num > 1 ? run.samples[1].t - run.samples[0].t : 0.0;
  double variation = 0.0;
  for (size_t k = 0; k < num; ++k) {
    const auto& tau = run.samples[k].tau;
    if (k + 1 < num) m.control_energy += tau.squaredNorm() * h;
    m.peak_torque = std::max(m.peak_torque, tau.cwiseAbs().maxCoeff());
    if (k > 0) variation += (tau - run.samples[k - 1].tau).cwiseAbs().sum();
  }
  m.chattering_index = m.duration > 0 ? variation / m.duration : 0.0;
  if (run.weight_norm_index >= 0 && num) m.final_W_norm = run.samples.back().controller_state[run.weight_norm_index];
  return m;
}

}  // namespace fassmc
