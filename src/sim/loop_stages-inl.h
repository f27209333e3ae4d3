// Definitions of the loop's stages (sim/loop_stages.h).
#pragma once

#include <cmath>
#include <sstream>
#include <type_traits>

namespace fassmc {

template <class Mech>
SimStatus InitialState(const ActiveJointModel<Mech>& plant, const ReferenceSamples<Mech>& ref,
                       const SimOptions& opt, LoopState<Mech>* ws, std::string* message) {
  using T = typename Mech::Scalar;
  constexpr int kNX = Mech::kNumTask;
  // The pose X_d(0) + offset, the initial guess of the plant's IK.
  Vec<T, kNX> X = ref.X[0];
  for (int j = 0; j < kNX; ++j) {
    const double off = opt.initial_offset.empty() ? SpecInitialOffset(j)
                                                  : opt.initial_offset[j];
    X[j] += T(off);
  }
  ws->h = 1.0 / opt.control_rate_hz;
  ws->dtheta.setZero();
  int chain = -1;
  if (!plant.InverseKinematics(X, &ws->theta, &chain)) {
    *message = "sim.initial_offset: the initial pose is out of reach of chain " + std::to_string(chain + 1);
    return SimStatus::kUnreachable;
  }
  plant.CalcPose(ws->theta, X, &ws->q);
  return SimStatus::kOk;
}

template <class Mech>
SimStatus StartIntegrator(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& disturbance,
                          const SimOptions& opt, LoopState<Mech>* ws, std::string* message) {
  if (opt.integrator != IntegratorType::kCvode) return SimStatus::kOk;
  if constexpr (std::is_same_v<typename Mech::Scalar, double>) {
    ws->cvode = std::make_shared<CvodeIntegrator<Mech>>(plant, disturbance, opt.cvode_rtol, opt.cvode_atol,
                                                        opt.cvode_iteration == CvodeIteration::kNewton,
                                                        opt.cvode_first_step);
    return SimStatus::kOk;
  } else {
    *message = "sim.integrator: cvode integrates double states only; use rk4";
    return SimStatus::kIntegratorFailed;
  }
}

template <class Mech>
void DrawNoise(const NoiseOptions& noise, LoopState<Mech>* ws) {
  if (!noise.active()) return;
  for (int i = 0; i < Mech::kNumActive; ++i) {
    ws->noise_theta[i] = noise.theta_std * ws->normal(ws->rng);
    ws->noise_dtheta[i] = noise.dtheta_std * ws->normal(ws->rng);
  }
}

template <class Mech>
void Measure(const ActiveJointModel<Mech>& plant, const ReferenceSamples<Mech>& ref,
             const NoiseOptions& noise, LoopState<Mech>* ws) {
  using T = typename Mech::Scalar;
  SimSample<Mech>& s = ws->sample;
  const int k = ws->k;
  // The plant at t_k and the references of sample k.
  s.t = T(k * ws->h);
  s.theta = ws->theta;
  s.dtheta = ws->dtheta;
  s.X = ws->q.X;
  s.X_d = ref.X[k];
  s.theta_d = ref.theta[k];
  s.dtheta_d = ref.dtheta[k];
  s.ddtheta_d = ref.ddtheta[k];
  const auto sing = plant.CalcSingularity(ws->q);
  s.sing_inverse = sing.inverse;
  s.sing_direct = sing.direct;
  // What the controller sees: the state, with the measurement noise.
  s.theta_meas = ws->theta;
  s.dtheta_meas = ws->dtheta;
  if (noise.active()) {
    for (int i = 0; i < Mech::kNumActive; ++i) {
      s.theta_meas[i] += T(ws->noise_theta[i]);
      s.dtheta_meas[i] += T(ws->noise_dtheta[i]);
    }
  }
}

template <class Mech>
void Control(Controller<Mech>* controller, LoopState<Mech>* ws) {
  using T = typename Mech::Scalar;
  const SimSample<Mech>& s = ws->sample;
  ControlInput<Mech> in;
  in.t = s.t;
  in.dt = T(ws->h);
  in.theta = s.theta_meas;
  in.dtheta = s.dtheta_meas;
  in.theta_d = s.theta_d;
  in.dtheta_d = s.dtheta_d;
  in.ddtheta_d = s.ddtheta_d;
  in.X_d = s.X_d;
  ws->control_ok = controller->Compute(in, &ws->tau);
  if (ws->log_controller) controller->LogValues(&ws->sample.controller_state);
}

template <class Mech>
void HoldAndLimit(double torque_limit, LoopState<Mech>* ws) {
  using T = typename Mech::Scalar;
  const double limit = torque_limit;
  if (ws->control_ok && limit > 0) {
    for (int i = 0; i < Mech::kNumActive; ++i) {
      if (ws->tau[i] > T(limit)) ws->tau[i] = T(limit);
      if (ws->tau[i] < T(-limit)) ws->tau[i] = T(-limit);
    }
  }
  ws->sample.tau = ws->control_ok ? ws->tau : Vec<T, Mech::kNumActive>::Zero();
}

template <class Mech>
SimStatus CheckSingularity(const LoopState<Mech>& ws, const SimOptions& opt, std::string* message) {
  const char* kind = nullptr;
  if (!internal::NearSingularity(ws.sample.sing_inverse, ws.sample.sing_direct, opt.singularity_threshold,
                                 &kind)) {
    return SimStatus::kOk;
  }
  std::ostringstream os;
  os << "t = " << ws.k * ws.h << " s: the plant is too close to a " << kind
     << " singularity (measure below sim.singularity_threshold = " << opt.singularity_threshold << ")";
  *message = os.str();
  return SimStatus::kSingular;
}

template <class Mech>
bool Advance(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& disturbance,
             const SimOptions& opt, LoopState<Mech>* ws) {
  using T = typename Mech::Scalar;
  const int k = ws->k;
  const double h = ws->h;
  ws->step_ok = true;
  ws->step_error.clear();
  // CVODE over [t_k, t_{k+1}].
  if constexpr (std::is_same_v<T, double>) {
    if (ws->cvode) {
      ws->cvode->SetPlant(plant);
      ws->step_ok = ws->cvode->Advance(k * h, (k + 1) * h, ws->tau, &ws->theta, &ws->dtheta, &ws->q, &ws->step_error);
      return ws->step_ok;
    }
  }
  // RK4 substeps of h / substeps.
  const T t = T(k * h);
  const int substeps = opt.rk4_substeps;
  const T h_sub = T(h / substeps);
  for (int j = 0; j < substeps && ws->step_ok; ++j) {
    ws->step_ok = Rk4Step(plant, disturbance, T(t + T(j) * h_sub), h_sub, ws->tau, &ws->theta, &ws->dtheta,
                          &ws->q);
  }
  if (!ws->step_ok) ws->step_error = "a chain cannot reach the pose of an RK4 stage";
  return ws->step_ok;
}

template <class Mech>
SimStatus CheckHealth(const LoopState<Mech>& ws, const SimOptions& opt, std::string* message) {
  using T = typename Mech::Scalar;
  constexpr int kN = Mech::kNumActive;
  const double t_next = (ws.k + 1) * ws.h;
  // A non-finite state, then a failed step.
  bool finite = true;
  for (int i = 0; i < kN; ++i) {
    finite = finite && internal::IsFiniteScalar(ws.theta[i]) && internal::IsFiniteScalar(ws.dtheta[i]);
  }
  if (!finite || !ws.step_ok) {
    std::ostringstream os;
    os << "t = " << t_next << " s: "
       << (!finite                  ? "the state is no longer finite"
           : ws.step_error.empty() ? "plant forward kinematics failed"
                                   : ws.step_error);
    *message = os.str();
    return !finite ? SimStatus::kDiverged : ws.cvode ? SimStatus::kIntegratorFailed : SimStatus::kKinematicsFailed;
  }
  // A joint faster than sim.max_speed.
  T speed = T(0);
  for (int i = 0; i < kN; ++i) {
    using std::abs;
    if (abs(ws.dtheta[i]) > speed) speed = abs(ws.dtheta[i]);
  }
  if (speed > T(opt.max_speed)) {
    std::ostringstream os;
    os << "t = " << t_next << " s: a joint speed exceeds sim.max_speed = " << opt.max_speed << " rad/s (diverged)";
    *message = os.str();
    return SimStatus::kDiverged;
  }
  return SimStatus::kOk;
}

template <class Mech>
void SampleAndControl(const LoopInputs<Mech>& in, Controller<Mech>* controller, LoopState<Mech>* ws) {
  DrawNoise(in.plant_opt.noise, ws);
  Measure(in.plant, in.ref, in.plant_opt.noise, ws);
  ws->sample.payload = in.PayloadAt(ws->k);
  Control(controller, ws);
  HoldAndLimit(in.plant_opt.torque_limit, ws);
}

template <class Mech>
SimStatus StepToNext(const LoopInputs<Mech>& in, LoopState<Mech>* ws, std::string* message) {
  // Stop before crossing a singularity, keeping the log so far.
  SimStatus status = CheckSingularity(*ws, in.opt, message);
  if (status != SimStatus::kOk) return status;
  // Zero-order hold over [t_k, t_k+1].
  Advance(in.PlantAt(ws->k), in.plant_opt.disturbance, in.opt, ws);
  return CheckHealth(*ws, in.opt, message);
}

}  // namespace fassmc
