// Excitation design: a task-space sum of sines, X(t) = X_home + s(t) sum_k
// (a_k sin(2 pi k f0 t) + b_k cos(2 pi k f0 t)) with a smooth fade-in s(t),
// whose torque Jacobian (CalcTorqueJacobian, columns scaled to unit norm) has
// the smallest condition number over the identifiable parameters, while every
// sample stays inside the workspace, away from both kinds of singularity and
// below a joint-speed limit. Searched with NLopt (derivative-free subplex).
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "identification/identify.h"
#include "models/robot_params.h"
#include "optim/nlopt_minimize.h"
#include "trajectories/trajectory.h"

namespace fassmc::identification {

struct ExcitationOptions : ParameterNamesOf {
  int harmonics = 5;                 // k = 1..harmonics
  double base_frequency_hz = 0.2;    // f0; the trajectory repeats every 1 / f0
  double duration = 12.0;            // of the recording it is designed for [s]
  double ramp_time = 1.0;            // fade-in from the home pose at rest [s]
  // Bound on each coordinate's amplitude at harmonic k: max_amplitude_j / k
  // ([m] for x, y; [rad] for phi). Empty: 0.08 m and 0.25 rad.
  std::vector<double> max_amplitude;
  double min_inverse = 0.25;         // singularity measures (ActiveJointModel::Singularity) to keep above
  double min_direct = 0.15;
  double max_joint_speed = 3.0;      // [rad/s]
  int samples_per_second = 25;       // where the constraints and the Jacobian are evaluated
  int max_evaluations = 2000;
  double seconds_limit = 60.0;       // stop the search after this long
  unsigned seed = 1;                 // of the random start
  std::vector<std::string> free;     // parameters the condition is for; empty: all

  void Validate(int num_task) const; // throws FieldError

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(harmonics, "harmonics k = 1..harmonics").Within(1, 20, false, false, "1 to 20"));
    a->Visit(FASSMC_FIELD(base_frequency_hz, "f0 [Hz]").Positive("frequency [Hz]"));
    // A recording longer than 1e5 s would pass simulate's limit of 1e8 samples at 1 kHz.
    a->Visit(FASSMC_FIELD(duration, "of the recording it is designed for [s]")
                 .Within(0, 1e5, true, false, "a positive time up to 1e5 s (1e8 samples at 1 kHz)"));
    a->Visit(FASSMC_FIELD(ramp_time, "fade-in from the home pose at rest [s]").NonNegative("time [s]"));
    a->Visit(FASSMC_FIELD(max_amplitude, "amplitude bound per coordinate at k = 1; empty: 0.08 m and 0.25 rad")
                 .PerTask().Positive("amplitude"));
    a->Visit(FASSMC_FIELD(min_inverse, "inverse singularity measure to keep above").Within(0, 1, false, true, "[0, 1)"));
    a->Visit(FASSMC_FIELD(min_direct, "direct singularity measure to keep above").Within(0, 1, false, true, "[0, 1)"));
    a->Visit(FASSMC_FIELD(max_joint_speed, "[rad/s]").Positive("speed [rad/s]"));
    a->Visit(FASSMC_FIELD(samples_per_second, "where limits and the Jacobian are evaluated").Within(1, 1e6, false, false, "at least 1"));
    a->Visit(FASSMC_FIELD(max_evaluations, "search budget").Within(1, 1e9, false, false, "at least 1"));
    a->Visit(FASSMC_FIELD(seconds_limit, "search time limit [s]").Positive("time [s]"));
    a->Visit(FASSMC_FIELD(seed, "seed of the random start"));
    a->Visit(FASSMC_FIELD(free, "parameters the condition is for; empty: all").OneOf(parameter_names(), "parameter"));
  }
};

// How an excitation search ended, in the words the trajectory file records:
// "evaluation budget reached", "time limit reached", "stopped by round-off",
// "interrupted" or "converged".
const char* ExcitationStopName(StopReason r);

struct ExcitationResult {
  TrajectoryOptions trajectory;      // type sines, centre the home pose, fade-in
  double condition = 0.0;            // of the base columns at the design
  double initial_condition = 0.0;    // at the random start
  Identifiability identifiability;   // of the design, on the robot's parameters
  int evaluations = 0;
  double seconds = 0.0;
  double min_inverse = 0.0, min_direct = 0.0, max_joint_speed = 0.0;  // over the samples
  StopReason stop_reason = StopReason::kFailed;
};

// Throws std::invalid_argument when no feasible start is found (a robot whose
// home pose is too close to a singularity for the limits, say). `progress`
// gets (evaluations, best condition) every 50 evaluations; once *interrupt is
// set the search stops with the best design so far (stop_reason kInterrupted).
ExcitationResult DesignExcitation(const RobotParams<double>& robot, const ExcitationOptions& opt,
                                  const std::function<void(int, double)>& progress = {},
                                  const std::atomic<bool>* interrupt = nullptr);

}  // namespace fassmc::identification
