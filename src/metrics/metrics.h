// Metrics of a run, in SI units: RMS and maximum of each joint error
// e_i = theta_i - theta_d_i [rad], of each task-coordinate error X - X_d
// [m, rad], and of the position error of the platform point P,
// |(x, y) - (x_d, y_d)| for the planar robots and |(x, y, z) - (x_d, y_d, z_d)|
// for the Delta (called "planar" in names and files either way) [m] (also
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
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "sim/simulator.h"

namespace fassmc {

// How many task coordinates are P's position: the leading x, y (and z) of
// the task's names, 2 for a planar robot and 3 for a spatial one.
inline int PositionDimOf(const std::vector<std::string>& task_names) {
  static const char* const kAxes[] = {"x", "y", "z"};
  int n = 0;
  while (n < 3 && n < static_cast<int>(task_names.size()) && task_names[n] == kAxes[n]) ++n;
  return n;
}

struct ErrorStats {
  double rms = 0.0;
  double max = 0.0;   // of the absolute value
};


struct TrackingMetrics {
  std::vector<std::string> joint_names;
  std::vector<ErrorStats> joint;       // [rad]
  std::vector<std::string> task_names;
  std::vector<ErrorStats> task;        // x, y [m]; phi [rad]
  int space_dim = 2;                   // the position coordinates: x, y (planar) or x, y, z (the Delta)
  ErrorStats planar;                   // |P - P_d| over them [m] ("planar" for the planar robots' sake)
  ErrorStats planar_after;             // the planar error from t = after_time on [m]
  double after_time = 1.0;             // [s], past the transient of the initial offset
  double sync_rms = 0.0;               // [rad]
  double settling_time = -1.0;         // [s], -1: never within settling_band
  double settling_band = 1e-3;         // [m]
  double control_energy = 0.0;         // [N^2 m^2 s]
  double chattering_index = 0.0;       // [N m / s]
  double peak_torque = 0.0;            // [N m]
  double final_W_norm = -1.0;          // -1: the controller has no W
  struct PayloadChange {
    double t;                          // the first sample that carries it [s]
    double mass;                       // [kg]
  };
  std::vector<PayloadChange> payload_changes;  // when the plant's payload changed (payload events)
  int num_samples = 0;
  double duration = 0.0;               // of the samples [s]
};

// The metrics accumulated sample by sample, so that a run of any length
// needs no samples kept (the same sums in the same order as over a whole
// run: CalcTrackingMetrics is this over run.samples).
template <class Mech>
class MetricsAccumulator {
 public:
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;

  // `weight_norm_index`: Controller::WeightNormIndex, -1 without W;
  // `task_names`: the task coordinates' (ActiveJointModel::TaskNames).
  MetricsAccumulator(int weight_norm_index, const std::vector<std::string>& task_names)
      : weight_norm_index_(weight_norm_index) {
    for (int i = 0; i < kN; ++i) m_.joint_names.push_back("theta" + std::to_string(i + 1));
    m_.task_names = task_names;
    if constexpr (!internal::HasRuntimeTask<Mech>::value) {  // a hand-written mechanism knows its own
      if (m_.task_names.empty()) m_.task_names.assign(Mech::TaskNames(), Mech::TaskNames() + kNX);
    }
    m_.space_dim = PositionDimOf(m_.task_names);
  }

  // |P - P_d| over the position coordinates (the first space_dim of X).
  double PositionError(const SimSample<Mech>& s) const {
    if constexpr (kNX >= 3) {
      if (m_.space_dim == 3) return std::hypot(s.X[0] - s.X_d[0], s.X[1] - s.X_d[1], s.X[2] - s.X_d[2]);
    }
    return std::hypot(s.X[0] - s.X_d[0], s.X[1] - s.X_d[1]);
  }

  void Add(const SimSample<Mech>& s) {
    if (num_ == 0) t0_ = s.t;
    if (num_ == 1) h_ = s.t - t0_;
    for (int i = 0; i < kN; ++i) joint_[i].Add(s.theta[i] - s.theta_d[i]);
    for (int j = 0; j < kNX; ++j) task_[j].Add(s.X[j] - s.X_d[j]);
    const double e = PositionError(s);
    planar_.Add(e);
    if (s.t - t0_ >= m_.after_time) planar_after_.Add(e);
    // Settling: the first sample after the last one outside the band.
    if (num_ > 0 && last_outside_) settling_ = s.t - t0_;
    last_outside_ = e > m_.settling_band;
    ever_outside_ = ever_outside_ || last_outside_;
    for (int i = 0; i < kN; ++i) {
      const int next = (i + 1) % kN;
      const double eps = (s.theta[i] - s.theta_d[i]) - (s.theta[next] - s.theta_d[next]);
      sync_ += eps * eps;
    }
    // Torques: energy of the held torques (each up to the next sample), total variation, peak.
    if (num_ > 0) {
      m_.control_energy += prev_tau_.squaredNorm() * h_;
      variation_ += (s.tau - prev_tau_).cwiseAbs().sum();
    }
    m_.peak_torque = std::max(m_.peak_torque, s.tau.cwiseAbs().maxCoeff());
    prev_tau_ = s.tau;
    if (s.payload != (num_ ? prev_payload_ : 0.0)) m_.payload_changes.push_back({s.t, s.payload});
    prev_payload_ = s.payload;
    t_last_ = s.t;
    if (weight_norm_index_ >= 0 && weight_norm_index_ < static_cast<int>(s.controller_state.size())) {
      final_W_ = s.controller_state[weight_norm_index_];
    }
    ++num_;
  }

  TrackingMetrics Result() const {
    TrackingMetrics m = m_;
    m.num_samples = static_cast<int>(num_);
    m.duration = num_ ? t_last_ - t0_ : 0.0;
    for (int i = 0; i < kN; ++i) m.joint.push_back(joint_[i].Stats());
    for (int j = 0; j < kNX; ++j) m.task.push_back(task_[j].Stats());
    m.planar = planar_.Stats();
    m.planar_after = planar_after_.Stats();
    m.settling_time = !ever_outside_ ? 0.0 : last_outside_ ? -1.0 : settling_;
    m.sync_rms = num_ ? std::sqrt(sync_ / (num_ * kN)) : 0.0;
    m.chattering_index = m.duration > 0 ? variation_ / m.duration : 0.0;
    if (weight_norm_index_ >= 0 && num_) m.final_W_norm = final_W_;
    return m;
  }

 private:
  // RMS and max |x| of a series; zeros for an empty one.
  struct Series {
    double sum = 0.0, max = 0.0;
    size_t n = 0;
    void Add(double v) {
      sum += v * v;
      max = std::max(max, std::abs(v));
      ++n;
    }
    ErrorStats Stats() const { return n ? ErrorStats{std::sqrt(sum / n), max} : ErrorStats{}; }
  };
  int weight_norm_index_;
  TrackingMetrics m_;
  size_t num_ = 0;
  double t0_ = 0.0, h_ = 0.0, t_last_ = 0.0, prev_payload_ = 0.0;
  std::array<Series, kN> joint_;
  std::array<Series, kNX> task_;
  Series planar_, planar_after_;
  bool last_outside_ = false, ever_outside_ = false;
  double settling_ = 0.0, sync_ = 0.0, variation_ = 0.0, final_W_ = 0.0;
  Vec<double, kN> prev_tau_ = Vec<double, kN>::Zero();
};

template <class Mech>
TrackingMetrics CalcTrackingMetrics(const SimResult<Mech>& run) {
  MetricsAccumulator<Mech> acc(run.weight_norm_index, run.task_names);
  for (const auto& s : run.samples) acc.Add(s);
  return acc.Result();
}

}  // namespace fassmc
