#pragma once

#include <cmath>
#include <sstream>

#include "sim/cvode_integrator.h"

namespace fassmc {
namespace internal {

// The torque the plant's dynamics see: tau less the disturbance d(t).
template <class Mech>
Vec<typename Mech::Scalar, Mech::kNumActive> NetTorque(const DisturbanceOptions& dist,
                                                       const typename Mech::Scalar& t,
                                                       const Vec<typename Mech::Scalar, Mech::kNumActive>& tau) {
  using VecA = Vec<typename Mech::Scalar, Mech::kNumActive>;
  return dist.active() ? VecA(tau - dist.template Eval<typename Mech::Scalar, Mech::kNumActive>(t)) : tau;
}

// X'' of the plant at the configuration q and joint velocity theta' under
// the net torque: M_a theta'' = net - C_a theta' - G_a - F_a, then
// X'' = Psi_X theta'' + H_X(theta', theta'). The right-hand side of both
// integrators (RK4 and CVODE step the task state).
template <class Mech>
Vec<typename Mech::Scalar, Mech::kNumTask> PlantTaskAcceleration(
    const ActiveJointModel<Mech>& plant, const typename ActiveJointModel<Mech>::Pose& q,
    const Vec<typename Mech::Scalar, Mech::kNumActive>& dtheta,
    const Vec<typename Mech::Scalar, Mech::kNumActive>& net) {
  const auto terms = plant.CalcTerms(q, dtheta);
  return plant.CalcTaskAcceleration(q, terms, ActiveJointModel<Mech>::SolveAcceleration(terms, net));
}

// Whether a configuration is closer to a singularity than `threshold`, and
// which kind, for messages.
template <typename T>
bool NearSingularity(const T& inverse, const T& direct, double threshold, const char** kind) {
  if (inverse < T(threshold)) {
    *kind = "type I (chain stretched or folded)";
    return true;
  }
  if (direct < T(threshold)) {
    *kind = "type II (direct-kinematic)";
    return true;
  }
  return false;
}

template <typename T>
bool IsFiniteScalar(const T& x) {
  using std::isfinite;
  return isfinite(x);
}

}  // namespace internal

template <class Mech>
bool Rk4Step(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& dist,
             const typename Mech::Scalar& t, const typename Mech::Scalar& h,
             const Vec<typename Mech::Scalar, Mech::kNumActive>& tau,
             Vec<typename Mech::Scalar, Mech::kNumActive>* theta,
             Vec<typename Mech::Scalar, Mech::kNumActive>* dtheta,
             typename ActiveJointModel<Mech>::Pose* pose) {
  using T = typename Mech::Scalar;
  constexpr int kN = Mech::kNumActive;
  using VecA = Vec<T, kN>;
  using VecX = Vec<T, Mech::kNumTask>;
  using Pose = typename ActiveJointModel<Mech>::Pose;
  // Classic RK4 on the task state y = (X, X'), torque held constant. Inverse
  // kinematics is closed form, so every stage's configuration comes without
  // Newton, and theta, theta' follow from it (theta = IK(X),
  // theta' = Psi_X^-1 X'). In and out the state is (theta, theta') as before.
  // The step's end leaves Psi to the next step (a replay of one step on a
  // tape then records none that nothing reads).
  plant.CompletePsi(pose);
  const Pose& q0 = *pose;
  const T half = T(0.5) * h;
  // The torque less the disturbance at the step's three distinct times.
  using internal::NetTorque;
  const VecA net0 = NetTorque<Mech>(dist, t, tau), net_half = NetTorque<Mech>(dist, T(t + half), tau),
             net1 = NetTorque<Mech>(dist, T(t + h), tau);
  // The stages' dynamics need no joint angles; the step's end does.
  auto pose_at = [&](const VecX& X, const VecX& dX, Pose* q, VecA* v, const VecA* theta_near = nullptr) {
    plant.SeedPose(q0, q);
    if (!plant.PoseAtTask(X, theta_near, q, nullptr, /*with_psi=*/theta_near == nullptr)) return false;
    *v = plant.JointVelocity(*q, dX);
    return true;
  };
  // One pose serves the three inner stages in turn (each is done with before
  // the next is solved), and the step's end is solved into *pose itself,
  // seeded from what it held: a pose of the generic mechanism is large.
  const VecX X0 = q0.X;
  const VecA theta0 = q0.theta;
  const VecX dX0 = plant.TaskVelocity(q0, *dtheta);
  Pose stage;
  VecA v1, v2, v3, v_new;
  const VecX a1 = internal::PlantTaskAcceleration(plant, q0, *dtheta, net0);
  const VecX dX1 = dX0 + half * a1;
  if (!pose_at(VecX(X0 + half * dX0), dX1, &stage, &v1)) return false;
  const VecX a2 = internal::PlantTaskAcceleration(plant, stage, v1, net_half);
  const VecX dX2 = dX0 + half * a2;
  if (!pose_at(VecX(X0 + half * dX1), dX2, &stage, &v2)) return false;
  const VecX a3 = internal::PlantTaskAcceleration(plant, stage, v2, net_half);
  const VecX dX3 = dX0 + h * a3;
  if (!pose_at(VecX(X0 + h * dX2), dX3, &stage, &v3)) return false;
  const VecX a4 = internal::PlantTaskAcceleration(plant, stage, v3, net1);
  const T sixth = h / T(6);
  const VecX X_new = X0 + sixth * (dX0 + T(2) * dX1 + T(2) * dX2 + dX3);
  const VecX dX_new = dX0 + sixth * (a1 + T(2) * a2 + T(2) * a3 + a4);
  if (!pose_at(X_new, dX_new, pose, &v_new, &theta0)) return false;
  *theta = pose->theta;
  *dtheta = v_new;
  return true;
}

template <class Mech>
SimStatus CalcReferences(const ActiveJointModel<Mech>& model, const TrajectoryOptions& traj,
                         const SimOptions& opt, ReferenceSamples<Mech>* ref,
                         std::string* message) {
  using T = typename Mech::Scalar;
  constexpr int kNX = Mech::kNumTask;
  const int num = opt.num_samples() + 1;
  ref->theta.resize(num);
  ref->dtheta.resize(num);
  ref->ddtheta.resize(num);
  ref->X.resize(num);
  const double h = 1.0 / opt.control_rate_hz;
  // Each sample's configuration (solved by Newton, for the generic
  // mechanism) starts from the last.
  typename ActiveJointModel<Mech>::Pose q;
  for (int k = 0; k < num; ++k) {
    const T t = T(k * h);
    const TaskReference<T> r = EvalTrajectory(traj, t);
    const Vec<T, kNX> X = r.X.template head<kNX>();
    int chain = -1;
    if (!model.InverseKinematics(X, Vec<T, kNX>(r.dX.template head<kNX>()),
                                 Vec<T, kNX>(r.ddX.template head<kNX>()), &ref->theta[k],
                                 &ref->dtheta[k], &ref->ddtheta[k], &chain, &q)) {
      std::ostringstream os;
      os << "trajectory: the pose at t = " << k * h << " s is out of reach of chain " << chain + 1;
      *message = os.str();
      return SimStatus::kUnreachable;
    }
    const auto s = model.CalcSingularity(q);
    const char* kind = nullptr;
    if (internal::NearSingularity(s.inverse, s.direct, opt.singularity_threshold, &kind)) {
      std::ostringstream os;
      os << "trajectory: the pose at t = " << k * h << " s is too close to a " << kind
         << " singularity (sim.singularity_threshold = " << opt.singularity_threshold << ")";
      *message = os.str();
      return SimStatus::kUnreachable;
    }
    ref->X[k] = X;
  }
  return SimStatus::kOk;
}

template <class Mech>
SimResult<Mech> Simulate(const ActiveJointModel<Mech>& plant, const PlantOptions& plant_opt,
                         const ActiveJointModel<Mech>& reference, Controller<Mech>* controller,
                         const TrajectoryOptions& traj, const SimOptions& opt,
                         const SampleObserver<Mech>& observer) {
  SimResult<Mech> result;
  result.controller_state_names = controller->LogNames();
  result.weight_norm_index = controller->WeightNormIndex();
  result.task_names = plant.TaskNames();

  // Joint references at every sample, checked for reach and singularity.
  ReferenceSamples<Mech> ref;
  result.status = CalcReferences(reference, traj, opt, &ref, &result.message);
  if (!result.ok()) return result;

  // The plant at rest at X_d(0) + offset, and its integrator.
  LoopState<Mech> ws(plant_opt.noise.seed);
  result.status = InitialState(plant, ref, opt, &ws, &result.message);
  if (!result.ok()) return result;
  result.status = StartIntegrator(plant, plant_opt.disturbance, opt, &ws, &result.message);
  if (!result.ok()) return result;
  controller->Reset();
  const int num = opt.num_samples();
  if (opt.keep_samples) result.samples.reserve(num + 1);

  // One control period per sample (the stages of sim/loop_stages.h).
  ws.log_controller = opt.controller_log;
  const PlantPhases<Mech> phases(plant, plant_opt.payload_events, 1.0 / opt.control_rate_hz);
  const LoopInputs<Mech> in{plant, plant_opt, ref, opt, plant_opt.payload_events.empty() ? nullptr : &phases};
  for (ws.k = 0; ws.k <= num; ++ws.k) {
    SampleAndControl(in, controller, &ws);
    if (observer) observer(ws.sample);
    if (opt.keep_samples) result.samples.push_back(ws.sample);
    if (!ws.control_ok) {
      result.status = SimStatus::kControllerFailed;
      result.message = controller->error();
      break;
    }
    if (ws.k == num) break;
    if (opt.stop && opt.stop->load(std::memory_order_relaxed)) {
      result.status = SimStatus::kInterrupted;
      std::ostringstream os;
      os << "t = " << ws.k * ws.h << " s: interrupted";
      result.message = os.str();
      break;
    }
    result.status = StepToNext(in, &ws, &result.message);
    if (!result.ok()) break;
  }
  return result;
}

}  // namespace fassmc
