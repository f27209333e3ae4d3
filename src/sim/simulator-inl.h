#pragma once

#include <cmath>
#include <sstream>

#include "sim/cvode_integrator.h"

namespace fassmc {
namespace internal {

// theta'' of the plant at a known configuration q:
// M_a theta'' = tau - C_a theta' - G_a - F_a - d(t).
template <class Mech>
Vec<typename Mech::Scalar, Mech::kNumActive> PlantAccelerationAt(
    const ActiveJointModel<Mech>& plant, const DisturbanceOptions& dist,
    const typename Mech::Scalar& t, const typename ActiveJointModel<Mech>::Pose& q,
    const Vec<typename Mech::Scalar, Mech::kNumActive>& dtheta,
    const Vec<typename Mech::Scalar, Mech::kNumActive>& tau) {
  using T = typename Mech::Scalar;
  constexpr int kN = Mech::kNumActive;
  if (!dist.active()) return plant.CalcForwardDynamics(q, dtheta, tau);
  return plant.CalcForwardDynamics(q, dtheta, Vec<T, kN>(tau - dist.template Eval<T, kN>(t)));
}

// The same where only theta is known: forward kinematics from the warm start
// *X first (updated); false if it fails.
template <class Mech>
bool PlantAcceleration(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& dist,
                       const typename Mech::Scalar& t,
                       const Vec<typename Mech::Scalar, Mech::kNumActive>& theta,
                       const Vec<typename Mech::Scalar, Mech::kNumActive>& dtheta,
                       const Vec<typename Mech::Scalar, Mech::kNumActive>& tau,
                       Vec<typename Mech::Scalar, Mech::kNumTask>* X, const FkOptions& fk,
                       Vec<typename Mech::Scalar, Mech::kNumActive>* ddtheta) {
  typename ActiveJointModel<Mech>::Pose q;
  if (plant.ForwardKinematics(theta, X, fk, &q) != FkStatus::kOk) return false;
  *ddtheta = PlantAccelerationAt(plant, dist, t, q, dtheta, tau);
  return true;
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
             typename ActiveJointModel<Mech>::Pose* pose, const FkOptions& fk) {
  using T = typename Mech::Scalar;
  using VecA = Vec<T, Mech::kNumActive>;
  using Pose = typename ActiveJointModel<Mech>::Pose;
  using internal::PlantAccelerationAt;
  // Classic RK4 on y = (theta, theta'), torque held constant. Every stage's
  // forward kinematics starts from a second-order prediction off the pose at
  // the step's start, so Newton needs a single step.
  const Pose& q0 = *pose;
  auto pose_at = [&](const VecA& th, Pose* q) {
    auto X = plant.PredictPose(q0, VecA(th - q0.theta));
    return plant.ForwardKinematics(th, &X, fk, q) == FkStatus::kOk;
  };
  const T half = T(0.5) * h;
  const VecA v0 = *dtheta;
  Pose q1, q2, q3;
  const VecA a1 = PlantAccelerationAt(plant, dist, t, q0, v0, tau);
  const VecA th1 = q0.theta + half * v0, v1 = v0 + half * a1;
  if (!pose_at(th1, &q1)) return false;
  const VecA a2 = PlantAccelerationAt(plant, dist, T(t + half), q1, v1, tau);
  const VecA th2 = q0.theta + half * v1, v2 = v0 + half * a2;
  if (!pose_at(th2, &q2)) return false;
  const VecA a3 = PlantAccelerationAt(plant, dist, T(t + half), q2, v2, tau);
  const VecA th3 = q0.theta + h * v2, v3 = v0 + h * a3;
  if (!pose_at(th3, &q3)) return false;
  const VecA a4 = PlantAccelerationAt(plant, dist, T(t + h), q3, v3, tau);
  const T sixth = h / T(6);
  const VecA theta_new = q0.theta + sixth * (v0 + T(2) * v1 + T(2) * v2 + v3);
  const VecA dtheta_new = v0 + sixth * (a1 + T(2) * a2 + T(2) * a3 + a4);
  Pose q_new;
  if (!pose_at(theta_new, &q_new)) return false;
  *theta = theta_new;
  *dtheta = dtheta_new;
  *pose = q_new;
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
  for (int k = 0; k < num; ++k) {
    const T t = T(k * h);
    const TaskReference<T> r = EvalTrajectory(traj, t);
    const Vec<T, kNX> X = r.X.template head<kNX>();
    int chain = -1;
    if (!model.InverseKinematics(X, Vec<T, kNX>(r.dX.template head<kNX>()),
                                 Vec<T, kNX>(r.ddX.template head<kNX>()), &ref->theta[k],
                                 &ref->dtheta[k], &ref->ddtheta[k], &chain)) {
      std::ostringstream os;
      os << "trajectory: the pose at t = " << k * h << " s is out of reach of chain " << chain + 1;
      *message = os.str();
      return SimStatus::kUnreachable;
    }
    typename ActiveJointModel<Mech>::Pose q;
    model.CalcPose(ref->theta[k], X, &q);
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
  const LoopInputs<Mech> in{plant, plant_opt, ref, opt};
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
    result.status = StepToNext(in, &ws, &result.message);
    if (!result.ok()) break;
  }
  return result;
}

}  // namespace fassmc
