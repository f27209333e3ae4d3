// Task-space reference trajectories (spec 3): the paper's circle, a quintic
// point-to-point move, and a sum of sines for excitation. Each gives the pose
// X_d(t) and its exact first and second derivatives, in closed form; joint
// references follow by exact inverse kinematics (ActiveJointModel).
// Task coordinates are (x, y[, phi]) in [m, m, rad]; the trajectory has as
// many as the mechanism (num_task).
#pragma once

#include <string>
#include <vector>

#include "common/eigen_types.h"

namespace fassmc {

enum class TrajectoryType { kCircle, kQuintic, kSines };

// One sinusoid of a sum of sines: X_j += amplitude_j sin(2 pi f t + phase_j).
struct SineComponent {
  std::vector<double> amplitude;   // per task coordinate [m or rad]
  double frequency_hz = 0.5;
  std::vector<double> phase_deg;   // per task coordinate; empty means zeros
};

struct TrajectoryOptions {
  TrajectoryType type = TrajectoryType::kCircle;
  int num_task = 3;
  // circle: x = x_c + R cos(w t + a0), y = y_c + R sin(w t + a0), phi = phi_d
  std::vector<double> center;      // (x_c, y_c[, phi_d]); empty: the mechanism's home pose
  double radius = 0.1;
  double period = 7.0;             // one lap [s]
  double start_angle_deg = 0.0;
  // quintic: from `start` to `end` in `move_time` seconds from `start_time`,
  // with zero velocity and acceleration at both ends; holds `end` afterwards.
  std::vector<double> start, end;
  double start_time = 0.0;
  double move_time = 2.0;
  // sines: X = center + s(t) sum of components, faded in over `ramp_time`
  // [s] by the quintic smoothstep s = 10u^3 - 15u^4 + 6u^5, u = clamp(t / ramp_time,
  // 0, 1), so that X(0) = center and dX(0) = ddX(0) = 0; 0 means no fade-in (s = 1).
  std::vector<SineComponent> components;
  double ramp_time = 0.0;

  // Throws std::invalid_argument naming the field (e.g. "radius: expected ...").
  void Validate() const;
};

// The reference at one instant.
template <typename T>
struct TaskReference {
  Eigen::Matrix<T, Eigen::Dynamic, 1, 0, 6, 1> X, dX, ddX;
};

// Evaluates the trajectory at time t. `opt` must have been validated and its
// `center` filled (ResolveTrajectory).
template <typename T>
TaskReference<T> EvalTrajectory(const TrajectoryOptions& opt, const T& t);

// Fills defaults that depend on the mechanism (the circle's centre, the
// sines' centre) from its home pose.
void ResolveTrajectory(const std::vector<double>& home_pose, TrajectoryOptions* opt);

const char* TrajectoryTypeName(TrajectoryType t);

extern template TaskReference<double> EvalTrajectory<double>(const TrajectoryOptions&, const double&);

}  // namespace fassmc

#include "trajectories/trajectory-inl.h"
