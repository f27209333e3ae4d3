// The stages of the sampled-data loop (Simulate), MuJoCo-style: each is a
// function of the run's fixed inputs and its workspace LoopState, reading
// what earlier stages wrote and writing what later ones read. One control
// period, from sample t_k = k h to t_{k+1}:
//
//   DrawNoise     the measurement noise of sample k  -> noise_theta, noise_dtheta
//   Measure       plant state at t_k, references, singularity measures and
//                 the noisy measurement            -> sample
//   Control       tau_k = controller(measurement), its log values -> tau, sample
//   HoldAndLimit  |tau_i| <= limit; the torque held over [t_k, t_{k+1})
//                 (zero on a controller failure)    -> tau, sample.tau
//   (the driver logs the sample here)
//   CheckSingularity  the plant at t_k too close to a singularity: stop,
//                 keeping the sample (before crossing it)
//   Advance       (theta, theta') from t_k to t_{k+1} under the held torque,
//                 RK4 substeps or CVODE, on the plant of sample k (with
//                 payload events, PlantPhases)      -> theta, dtheta, q
//   CheckHealth   the step failed, the state is not finite, or a joint is
//                 faster than sim.max_speed: stop
//
// InitialState and StartIntegrator set the workspace up before the first
// sample. SampleAndControl (DrawNoise to HoldAndLimit) and StepToNext
// (CheckSingularity to CheckHealth) are the two halves of a period that
// every driver runs: Simulate, and the discrete adjoint of the tuning cost,
// which replays single periods without the noise draws and the checks. The stages are templated on the scalar like the rest of the loop.
// This header is part of sim/simulator.h; including either gives both.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "sim/cvode_integrator.h"
#include "sim/simulator.h"

namespace fassmc {

// The mutable state of one closed-loop run (MuJoCo's mjData beside the
// model): everything that changes from sample to sample.
template <class Mech>
struct LoopState {
  using T = typename Mech::Scalar;
  using VecA = Vec<T, Mech::kNumActive>;

  // The measurement noise's generator, seeded once per run.
  explicit LoopState(std::uint64_t noise_seed) : rng(noise_seed) {}

  double h = 0.0;                           // control period 1 / rate [s] (InitialState)
  int k = 0;                                // current sample, t_k = k h (the driver)
  VecA theta, dtheta;                       // plant state at t_k; at t_{k+1} after Advance
  typename ActiveJointModel<Mech>::Pose q;  // the plant's configuration at theta, kept current
  // CVODE for double runs that ask for it, null for RK4. A shared_ptr binds
  // its deleter where it is made (double only), so other scalars never need CVODE.
  std::shared_ptr<CvodeIntegrator<Mech>> cvode;
  std::mt19937_64 rng;                      // measurement noise (DrawNoise)
  std::normal_distribution<double> normal{0.0, 1.0};
  Vec<double, Mech::kNumActive> noise_theta = Vec<double, Mech::kNumActive>::Zero();   // of sample k
  Vec<double, Mech::kNumActive> noise_dtheta = Vec<double, Mech::kNumActive>::Zero();
  SimSample<Mech> sample;                   // sample k (Measure, Control, HoldAndLimit)
  VecA tau;                                 // the controller's torque, then the held one
  bool control_ok = false;                  // Control succeeded
  bool log_controller = true;               // Control fills sample.controller_state
  bool step_ok = true;                      // Advance succeeded
  std::string step_error;                   // why it did not ("" when the plant's FK failed)
};

// The plant at rest at X_d(0) + offset (docs/model.md#the-papers-scenario: sim.initial_offset, by
// default (+0.01 m, -0.01 m)), by the plant's own inverse kinematics; sets
// ws->h, theta, dtheta = 0 and q. kUnreachable with *message when the pose is
// out of reach, kOk otherwise.
template <class Mech>
SimStatus InitialState(const ActiveJointModel<Mech>& plant, const ReferenceSamples<Mech>& ref,
                       const SimOptions& opt, LoopState<Mech>* ws, std::string* message);

// Makes the CVODE integrator when opt.integrator asks for it (double runs
// only: other scalars get kIntegratorFailed with *message). kOk otherwise.
template <class Mech>
SimStatus StartIntegrator(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& disturbance,
                          const SimOptions& opt, LoopState<Mech>* ws, std::string* message);

// The measurement noise of sample k: noise_theta_i = sigma_theta n,
// noise_dtheta_i = sigma_dtheta n with n ~ N(0, 1) drawn from ws->rng in the
// order theta_1, theta'_1, theta_2, ... (no draw without noise).
template <class Mech>
void DrawNoise(const NoiseOptions& noise, LoopState<Mech>* ws);

// Sample k of the run: t_k = k h, the plant's state, pose and singularity
// measures, the references of sample k, and the measurement the controller
// sees, theta + noise_theta and theta' + noise_dtheta (exactly the state
// without noise).
template <class Mech>
void Measure(const ActiveJointModel<Mech>& plant, const ReferenceSamples<Mech>& ref,
             const NoiseOptions& noise, LoopState<Mech>* ws);

// The control law at sample k, on the measurement and references of
// ws->sample with period h: ws->tau, ws->control_ok, and (when
// ws->log_controller) the controller's log values in
// ws->sample.controller_state.
template <class Mech>
void Control(Controller<Mech>* controller, LoopState<Mech>* ws);

// The torque limit, tau_i := min(max(tau_i, -limit), limit) when limit > 0
// (values within it are left as they are), and the zero-order hold: the
// torque applied over [t_k, t_{k+1}), recorded in ws->sample.tau, zero when
// the controller failed.
template <class Mech>
void HoldAndLimit(double torque_limit, LoopState<Mech>* ws);

// Whether the plant at t_k (ws->sample's measures) is closer to a singularity
// than opt.singularity_threshold: kSingular with *message naming the time and
// the kind, kOk otherwise.
template <class Mech>
SimStatus CheckSingularity(const LoopState<Mech>& ws, const SimOptions& opt, std::string* message);

// Integrates the plant from t_k to t_{k+1} under the held torque ws->tau:
// by CVODE when ws->cvode is set, else by opt.rk4_substeps steps of Rk4Step
// of length h / substeps; both integrate the task pose and give the
// configuration at t_{k+1} without forward kinematics. Sets ws->step_ok and ws->step_error; returns step_ok.
template <class Mech>
bool Advance(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& disturbance,
             const SimOptions& opt, LoopState<Mech>* ws);

// The outcome of Advance, at t_{k+1}, in this order: kDiverged when the
// state is not finite, kIntegratorFailed (CVODE) or kKinematicsFailed (RK4)
// when the step failed, kDiverged when some |theta'_i| > opt.max_speed; each
// with *message naming the time. kOk otherwise.
template <class Mech>
SimStatus CheckHealth(const LoopState<Mech>& ws, const SimOptions& opt, std::string* message);

// The plant's dynamics over a run with payload events (plant_opt.payload_events):
// the plant as given, then, from the first sample at or after each event's
// time, the same plant with the event's mass added to m_p. Only the dynamics
// change (a payload at P leaves the kinematics as they were).
template <class Mech>
class PlantPhases {
 public:
  using T = typename Mech::Scalar;
  // h: the control period [s].
  PlantPhases(const ActiveJointModel<Mech>& plant, const std::vector<PayloadEvent>& events, double h)
      : plant_(plant) {
    for (const PayloadEvent& e : events) {
      const RobotParams<T> p = WithPayload(plant.params(), e.mass);
      first_.push_back(static_cast<int>(std::ceil(e.t / h - 1e-9)));
      mass_.push_back(e.mass);
      models_.emplace_back(p);
    }
  }
  // The plant over the period that starts at sample k, and the payload it carries.
  const ActiveJointModel<Mech>& At(int k) const {
    const int phase = Phase(k);
    return phase < 0 ? plant_ : models_[phase];
  }
  double PayloadAt(int k) const {
    const int phase = Phase(k);
    return phase < 0 ? 0.0 : mass_[phase];
  }

 private:
  int Phase(int k) const {
    int phase = static_cast<int>(first_.size()) - 1;
    while (phase >= 0 && k < first_[phase]) --phase;
    return phase;
  }
  const ActiveJointModel<Mech>& plant_;
  std::vector<int> first_;  // each event's first sample
  std::vector<double> mass_;
  std::vector<ActiveJointModel<Mech>> models_;
};

// The fixed inputs of a run's periods.
template <class Mech>
struct LoopInputs {
  const ActiveJointModel<Mech>& plant;
  const PlantOptions& plant_opt;
  const ReferenceSamples<Mech>& ref;
  const SimOptions& opt;
  const PlantPhases<Mech>* phases = nullptr;  // with payload events; null: `plant` throughout

  const ActiveJointModel<Mech>& PlantAt(int k) const { return phases ? phases->At(k) : plant; }
  double PayloadAt(int k) const { return phases ? phases->PayloadAt(k) : 0.0; }
};

// Sample k: DrawNoise, Measure, Control, HoldAndLimit.
template <class Mech>
void SampleAndControl(const LoopInputs<Mech>& in, Controller<Mech>* controller, LoopState<Mech>* ws);

// From sample k (not the last, its controller succeeded) to k + 1:
// CheckSingularity, Advance, CheckHealth; the first status that is not kOk,
// with *message.
template <class Mech>
SimStatus StepToNext(const LoopInputs<Mech>& in, LoopState<Mech>* ws, std::string* message);

}  // namespace fassmc

#include "sim/simulator-inl.h"
#include "sim/loop_stages-inl.h"
