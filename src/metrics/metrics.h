// Tracking metrics of a run, in SI units: RMS and maximum of each joint error
// e_i = theta_i - theta_d_i [rad], of each task-coordinate error X - X_d
// [m, rad], and of the planar position error |(x, y) - (x_d, y_d)| [m].
// Averages are over the control samples (equally spaced).
#pragma once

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
  return m;
}

}  // namespace fassmc
