// The sampled-data closed loop: at every control sample t_k = k / rate the
// controller sees the (optionally noisy) measured state and returns a torque
// that a zero-order hold applies to the plant until t_{k+1}. Between samples
// the plant is integrated either by SUNDIALS CVODE (the accurate reference,
// double only) or by a fixed-step RK4 with substeps, templated on the scalar
// (the path automatic differentiation flows through).
//
// A run is a pure function of its inputs: every piece of mutable state lives
// in the call, so runs may proceed on several threads at once.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "common/fields.h"
#include "models/active_joint_model.h"
#include "sim/controller.h"
#include "sim/plant.h"
#include "trajectories/trajectory.h"

namespace fassmc {

enum class IntegratorType { kRk4, kCvode };
template <>
struct EnumTable<IntegratorType> {
  static constexpr const char* kNoun = "integrator";
  static constexpr std::array<std::pair<IntegratorType, const char*>, 2> kEntries{
      {{IntegratorType::kRk4, "rk4"}, {IntegratorType::kCvode, "cvode"}}};
};
inline const char* IntegratorName(IntegratorType t) { return EnumName(t); }

// How CVODE solves each implicit Adams-Moulton step: fixed-point iteration
// (no Jacobian; the plant is not stiff at the usual friction and gains) or
// Newton with a dense difference-quotient Jacobian (for stiff plants).
enum class CvodeIteration { kFixedPoint, kNewton };
template <>
struct EnumTable<CvodeIteration> {
  static constexpr const char* kNoun = "CVODE iteration";
  static constexpr std::array<std::pair<CvodeIteration, const char*>, 2> kEntries{
      {{CvodeIteration::kFixedPoint, "fixed_point"}, {CvodeIteration::kNewton, "newton"}}};
};

// The paper's initial offset of the platform from X_d(0) (docs/model.md#the-papers-scenario:
// (+0.01 m, -0.01 m), zero in any further coordinate), coordinate j.
inline double SpecInitialOffset(int j) { return j == 0 ? 0.01 : j == 1 ? -0.01 : 0.0; }

struct SimOptions {
  double control_rate_hz = 1000.0;
  double duration = 7.0;                 // [s]
  IntegratorType integrator = IntegratorType::kRk4;
  int rk4_substeps = 1;                  // RK4 steps per control period
  double cvode_rtol = 1e-10;
  double cvode_atol = 1e-12;
  CvodeIteration cvode_iteration = CvodeIteration::kFixedPoint;
  double cvode_first_step = 1e-8;        // of the control period, after each restart; 0: CVODE's estimate
  // Task-space offset of the initial pose from X_d(0), at rest (docs/model.md#the-papers-scenario:
  // (+0.01 m, -0.01 m)); empty means the paper's, truncated to the task size.
  std::vector<double> initial_offset;
  double singularity_threshold = 1e-3;   // stop when a measure falls below
  double max_speed = 100.0;              // [rad/s]; faster is divergence
  // Times [s] at which the commands write FASSMC's fuzzy system (memberships
  // and W) beside the run, increasing, within the run; the simulation itself
  // does not read them.
  std::vector<double> fuzzy_snapshots;
  bool keep_samples = true;              // false: only the observer sees them (cost evaluation)
  bool controller_log = true;            // false: samples carry no controller_state (cost evaluation)
  // When set, the run ends after the first sample at which it reads true
  // (status kInterrupted); a caller's cancel button or a signal handler's flag.
  const std::atomic<bool>* stop = nullptr;

  void Validate() const;                 // throws FieldError
  // Fills the paper's initial offset for `num_task` coordinates when it is
  // empty, and validates (initial_offset must then have num_task entries).
  void Resolve(int num_task);
  int num_samples() const;               // control periods in `duration`

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(integrator, "rk4 (fixed step, differentiable) or cvode (the accurate reference)"));
    a->Visit(FASSMC_FIELD(control_rate_hz, "control (sample) rate [Hz]").Positive("rate [Hz]"));
    a->Visit(FASSMC_FIELD(duration, "simulated time [s]").Positive("time [s]"));
    a->Visit(FASSMC_FIELD(rk4_substeps, "RK4 steps per control period").Within(1, 1000, false, false, "an integer from 1 to 1000"));
    a->Visit(FASSMC_FIELD(cvode_rtol, "CVODE relative tolerance").Within(0, 1, true, true, "a number in (0, 1)"));
    a->Visit(FASSMC_FIELD(cvode_atol, "CVODE absolute tolerance").Positive("number"));
    a->Visit(FASSMC_FIELD(cvode_iteration,
                          "fixed_point (no Jacobian) or newton (dense Jacobian, for stiff plants): how CVODE solves its implicit steps"));
    a->Visit(FASSMC_FIELD(cvode_first_step,
                          "CVODE's first step after each sample's restart, as a fraction of the control period; 0 leaves it to CVODE's own estimate")
                 .Within(0, 1, false, true, "a number in [0, 1)"));
    a->Visit(FASSMC_FIELD(initial_offset, "task-space offset of the initial pose from X_d(0), at rest; default (0.01, -0.01[, 0])")
                 .PerTask());
    a->Visit(FASSMC_FIELD(singularity_threshold, "stop when a singularity measure falls below this")
                 .Within(0, 1, false, true, "a number in [0, 1)"));
    a->Visit(FASSMC_FIELD(max_speed, "a faster joint counts as divergence [rad/s]").Positive("speed [rad/s]"));
    a->Visit(FASSMC_FIELD(fuzzy_snapshots, "times [s] at which fassmc's fuzzy system (memberships and W) is written, "
                                           "increasing, within the run")
                 .NonNegative("time [s]"));
  }
};

enum class SimStatus {
  kOk,
  kUnreachable,       // the reference or the initial pose is out of reach or singular
  kSingular,          // the plant came too close to a singularity
  kDiverged,          // non-finite state or speed above max_speed
  kKinematicsFailed,  // the plant reached a pose a chain cannot (inside an RK4 step)
  kControllerFailed,
  kIntegratorFailed,
  kInterrupted,       // SimOptions::stop was set
};
template <>
struct EnumTable<SimStatus> {
  static constexpr const char* kNoun = "status";
  static constexpr std::array<std::pair<SimStatus, const char*>, 8> kEntries{
      {{SimStatus::kOk, "ok"},
       {SimStatus::kUnreachable, "unreachable"},
       {SimStatus::kSingular, "singular"},
       {SimStatus::kDiverged, "diverged"},
       {SimStatus::kKinematicsFailed, "kinematics_failed"},
       {SimStatus::kControllerFailed, "controller_failed"},
       {SimStatus::kIntegratorFailed, "integrator_failed"},
       {SimStatus::kInterrupted, "interrupted"}}};
};
inline const char* SimStatusName(SimStatus s) { return EnumName(s); }

// One control sample: the state at t_k and the torque held from t_k on.
template <class Mech>
struct SimSample {
  using T = typename Mech::Scalar;
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;
  T t;
  Vec<T, kN> theta, dtheta, tau;
  Vec<T, kN> theta_meas, dtheta_meas;     // what the controller saw
  Vec<T, kN> theta_d, dtheta_d, ddtheta_d;
  Vec<T, kNX> X, X_d;
  T sing_inverse, sing_direct;            // singularity measures of the plant
  double payload = 0.0;                   // the mass the plant carries at P from this sample on [kg]
  std::vector<T> controller_state;
};

template <class Mech>
struct SimResult {
  SimStatus status = SimStatus::kOk;
  std::string message;                    // why the run stopped early
  std::vector<SimSample<Mech>> samples;
  std::vector<std::string> controller_state_names;
  int weight_norm_index = -1;             // Controller::WeightNormIndex of the run's controller
  std::vector<std::string> task_names;    // the plant's task coordinates ("x", "y", ...)
  bool ok() const { return status == SimStatus::kOk; }
};

// Joint references at every sample, by exact IK on the reference model.
template <class Mech>
struct ReferenceSamples {
  using T = typename Mech::Scalar;
  std::vector<Vec<T, Mech::kNumActive>> theta, dtheta, ddtheta;
  std::vector<Vec<T, Mech::kNumTask>> X;
};

// The references of a run. Returns kUnreachable with a message naming the
// time and the chain where the trajectory leaves the workspace or comes
// closer to a singularity than opt.singularity_threshold.
template <class Mech>
SimStatus CalcReferences(const ActiveJointModel<Mech>& model, const TrajectoryOptions& traj,
                         const SimOptions& opt, ReferenceSamples<Mech>* ref, std::string* message);

// Runs the closed loop. `plant` is the true robot, `plant_opt` its
// disturbance, noise and torque limit; `reference` is the model the joint
// references come from (the controller's). The controller is Reset() first.
// A function called with every sample as it is made (may be empty).
template <class Mech>
using SampleObserver = std::function<void(const SimSample<Mech>&)>;

template <class Mech>
SimResult<Mech> Simulate(const ActiveJointModel<Mech>& plant, const PlantOptions& plant_opt,
                         const ActiveJointModel<Mech>& reference, Controller<Mech>* controller,
                         const TrajectoryOptions& traj, const SimOptions& opt,
                         const SampleObserver<Mech>& observer = {});

// One fixed RK4 step of length h of the plant under the constant torque tau,
// from (theta, dtheta) whose configuration is *pose; all three are updated.
// The step integrates the task pose X and X' (inverse kinematics is closed
// form, so no stage solves forward kinematics). False when a chain cannot
// reach a stage's pose: theta and dtheta are then unchanged, *pose may not
// be (the run stops there).
template <class Mech>
bool Rk4Step(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& dist,
             const typename Mech::Scalar& t, const typename Mech::Scalar& h,
             const Vec<typename Mech::Scalar, Mech::kNumActive>& tau,
             Vec<typename Mech::Scalar, Mech::kNumActive>* theta,
             Vec<typename Mech::Scalar, Mech::kNumActive>* dtheta,
             typename ActiveJointModel<Mech>::Pose* pose);

}  // namespace fassmc

// The loop's stages, and with them every definition (sim/simulator-inl.h).
#include "sim/loop_stages.h"
