// Task-space reference trajectories (docs/model.md#the-papers-scenario): the paper's circle, a quintic
// point-to-point move, rest-to-rest quintics through waypoints (the Delta's
// pick-and-place cycle, optionally blended), and a sum of sines for excitation. Each gives the pose
// X_d(t) and its exact first and second derivatives, in closed form; joint
// references follow by exact inverse kinematics (ActiveJointModel).
// Task coordinates are (x, y[, phi]) in [m, m, rad] for the planar robots and
// (x, y, z) [m] for the Delta; the trajectory has as many as the mechanism
// (num_task). The circle moves the first two (horizontal for the Delta).
#pragma once

#include <string>
#include <vector>

#include "common/eigen_types.h"
#include "common/fields.h"

namespace fassmc {

enum class TrajectoryType { kCircle, kQuintic, kWaypoints, kSines };
template <>
struct EnumTable<TrajectoryType> {
  static constexpr const char* kNoun = "trajectory";
  static constexpr std::array<std::pair<TrajectoryType, const char*>, 4> kEntries{
      {{TrajectoryType::kCircle, "circle"},
       {TrajectoryType::kQuintic, "quintic"},
       {TrajectoryType::kWaypoints, "waypoints"},
       {TrajectoryType::kSines, "sines"}}};
};

// One sinusoid of a sum of sines: X_j += amplitude_j sin(2 pi f t + phase_j).
struct SineComponent {
  std::vector<double> amplitude;   // per task coordinate [m or rad]
  double frequency_hz = 0.5;
  std::vector<double> phase_deg;   // per task coordinate; empty means zeros

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(amplitude, "amplitude per task coordinate [m or rad]").PerTask().Required());
    a->Visit(FASSMC_FIELD(frequency_hz, "frequency [Hz]").Positive("frequency [Hz]"));
    a->Visit(FASSMC_FIELD(phase_deg, "phase per task coordinate [deg]; empty: zeros").PerTask());
  }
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
  // waypoints: from points[0] through each next point, segment k a
  // rest-to-rest quintic of durations[k] seconds, the first from
  // `start_time`; holds the last point afterwards. With `blend` > 0 each
  // segment starts that long before the previous one ends (the two
  // displacements add), so the path no longer stops at the inner points:
  //   X(t) = points[0] + sum_k (points[k+1] - points[k]) s((t - t_k) / durations[k]),
  //   t_k = start_time + sum_{j<k} (durations[j] - blend).
  std::vector<std::vector<double>> points;
  std::vector<double> durations;
  double blend = 0.0;
  // sines: X = center + s(t) sum of components, faded in over `ramp_time`
  // [s] by the quintic smoothstep s = 10u^3 - 15u^4 + 6u^5, u = clamp(t / ramp_time,
  // 0, 1), so that X(0) = center and dX(0) = ddX(0) = 0; 0 means no fade-in (s = 1).
  std::vector<SineComponent> components;
  double ramp_time = 0.0;

  // Throws FieldError (e.g. field "radius", "expected a positive radius [m], got -1").
  void Validate() const;
  void ValidateWaypoints() const;

  // The fields of the selected `type` only.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(type, "circle, quintic (point to point), waypoints (rest-to-rest quintics through points) "
                                "or sines (excitation)").Discriminator());
    switch (type) {
      case TrajectoryType::kCircle:
        a->Visit(FASSMC_FIELD(center, "(x_c, y_c[, phi_d]) [m, m, rad]; default: the mechanism's home pose").PerTask());
        a->Visit(FASSMC_FIELD(radius, "radius [m]").Positive("radius [m]"));
        a->Visit(FASSMC_FIELD(period, "time of one lap [s]").Positive("time [s]"));
        a->Visit(FASSMC_FIELD(start_angle_deg, "angle at t = 0 [deg]").Finite("a finite angle [deg]"));
        break;
      case TrajectoryType::kQuintic:
        a->Visit(FASSMC_FIELD(start, "the initial pose; default: the mechanism's home pose").PerTask());
        a->Visit(FASSMC_FIELD(end, "the final pose, held after the move").PerTask().Required());
        a->Visit(FASSMC_FIELD(start_time, "when the move starts [s]").NonNegative("time [s]"));
        a->Visit(FASSMC_FIELD(move_time, "how long the move takes [s]").Positive("time [s]"));
        break;
      case TrajectoryType::kWaypoints:
        a->Visit(FASSMC_FIELD(points, "the poses, the first the start: one number per task coordinate each").Required());
        a->Visit(FASSMC_FIELD(durations, "each segment's time [s] (one per segment; one number: every segment)")
                     .Positive("time [s]").Required());
        a->Visit(FASSMC_FIELD(start_time, "when the first segment starts [s]").NonNegative("time [s]"));
        a->Visit(FASSMC_FIELD(blend, "how long each segment overlaps the one before [s]; 0: rest at every point")
                     .NonNegative("time [s] (0: rest-to-rest)"));
        break;
      case TrajectoryType::kSines:
        a->Visit(FASSMC_FIELD(center, "the pose the sines are added to; default: the mechanism's home pose").PerTask());
        a->Visit(FASSMC_FIELD(components, "the sinusoids").Required());
        a->Visit(FASSMC_FIELD(ramp_time, "fade-in from the centre at rest [s]; 0: none").NonNegative("time [s] (0: no fade-in)"));
        break;
    }
  }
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
// sines' centre, the quintic's start) from its home pose, and repeats single numbers given for
// per-coordinate fields; throws FieldError for a bad field.
void ResolveTrajectory(const std::vector<double>& home_pose, TrajectoryOptions* opt);

inline const char* TrajectoryTypeName(TrajectoryType t) { return EnumName(t); }

extern template TaskReference<double> EvalTrajectory<double>(const TrajectoryOptions&, const double&);

}  // namespace fassmc

#include "trajectories/trajectory-inl.h"
