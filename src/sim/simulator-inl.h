#pragma once

#include <cmath>
#include <random>
#include <sstream>
#include <type_traits>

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
  using T = typename Mech::Scalar;
  constexpr int kN = Mech::kNumActive;
  constexpr int kNX = Mech::kNumTask;
  using VecA = Vec<T, kN>;
  using VecX = Vec<T, kNX>;
  SimResult<Mech> result;
  result.controller_state_names = controller->LogNames();

  // Joint references at every sample, checked for reach and singularity.
  ReferenceSamples<Mech> ref;
  result.status = CalcReferences(reference, traj, opt, &ref, &result.message);
  if (!result.ok()) return result;

  // Initial state: at rest at X_d(0) + offset (spec 3), by the plant's own IK.
  VecX X = ref.X[0];  // the plant's pose: initial guess, then the CVODE warm start
  for (int j = 0; j < kNX; ++j) {
    const double off = opt.initial_offset.empty() ? (j == 0 ? 0.01 : j == 1 ? -0.01 : 0.0)
                                                  : opt.initial_offset[j];
    X[j] += T(off);
  }
  VecA theta, dtheta = VecA::Zero();
  int chain = -1;
  if (!plant.InverseKinematics(X, &theta, &chain)) {
    result.status = SimStatus::kUnreachable;
    result.message = "sim.initial_offset: the initial pose is out of reach of chain " +
                     std::to_string(chain + 1);
    return result;
  }
  typename ActiveJointModel<Mech>::Pose q;  // the plant's configuration, kept current
  plant.CalcPose(theta, X, &q);

  const int num = opt.num_samples();
  const double h = 1.0 / opt.control_rate_hz;
  const int substeps = opt.rk4_substeps;
  const T h_sub = T(h / substeps);
  std::unique_ptr<CvodeIntegrator<Mech>> cvode;
  if constexpr (std::is_same_v<T, double>) {
    if (opt.integrator == IntegratorType::kCvode) {
      cvode = std::make_unique<CvodeIntegrator<Mech>>(plant, plant_opt.disturbance, opt.cvode_rtol,
                                                     opt.cvode_atol, opt.fk);
    }
  } else if (opt.integrator == IntegratorType::kCvode) {
    result.status = SimStatus::kIntegratorFailed;
    result.message = "sim.integrator: cvode integrates double states only; use rk4";
    return result;
  }

  std::mt19937_64 rng(plant_opt.noise.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const bool noisy = plant_opt.noise.active();
  const double limit = plant_opt.torque_limit;
  controller->Reset();
  if (opt.keep_samples) result.samples.reserve(num + 1);

  SimSample<Mech> s;  // reused from sample to sample (its controller-state buffer too)
  for (int k = 0; k <= num; ++k) {
    const T t = T(k * h);
    s.t = t;
    s.theta = theta;
    s.dtheta = dtheta;
    s.X = q.X;
    s.X_d = ref.X[k];
    s.theta_d = ref.theta[k];
    s.dtheta_d = ref.dtheta[k];
    s.ddtheta_d = ref.ddtheta[k];
    const auto sing = plant.CalcSingularity(q);
    s.sing_inverse = sing.inverse;
    s.sing_direct = sing.direct;

    // Measurement, then the control law at this sample.
    s.theta_meas = theta;
    s.dtheta_meas = dtheta;
    if (noisy) {
      for (int i = 0; i < kN; ++i) {
        s.theta_meas[i] += T(plant_opt.noise.theta_std * normal(rng));
        s.dtheta_meas[i] += T(plant_opt.noise.dtheta_std * normal(rng));
      }
    }
    ControlInput<Mech> in;
    in.t = t;
    in.dt = T(h);
    in.theta = s.theta_meas;
    in.dtheta = s.dtheta_meas;
    in.theta_d = s.theta_d;
    in.dtheta_d = s.dtheta_d;
    in.ddtheta_d = s.ddtheta_d;
    in.X_d = s.X_d;
    VecA tau;
    const bool control_ok = controller->Compute(in, &tau);
    if (control_ok && limit > 0) {
      for (int i = 0; i < kN; ++i) {
        if (tau[i] > T(limit)) tau[i] = T(limit);
        if (tau[i] < T(-limit)) tau[i] = T(-limit);
      }
    }
    s.tau = control_ok ? tau : VecA::Zero();
    controller->LogValues(&s.controller_state);
    if (observer) observer(s);
    if (opt.keep_samples) result.samples.push_back(s);
    if (!control_ok) {
      result.status = SimStatus::kControllerFailed;
      result.message = controller->error();
      break;
    }
    if (k == num) break;

    // Stop before crossing a singularity, keeping the log so far.
    const char* kind = nullptr;
    if (internal::NearSingularity(sing.inverse, sing.direct, opt.singularity_threshold, &kind)) {
      std::ostringstream os;
      os << "t = " << k * h << " s: the plant is too close to a " << kind
         << " singularity (measure below sim.singularity_threshold = " << opt.singularity_threshold << ")";
      result.status = SimStatus::kSingular;
      result.message = os.str();
      break;
    }

    // Zero-order hold over [t_k, t_k+1].
    bool step_ok = true;
    std::string why;
    if constexpr (std::is_same_v<T, double>) {
      if (cvode) {
        X = q.X;
        step_ok = cvode->Advance(k * h, (k + 1) * h, tau, &theta, &dtheta, &X, &why);
        if (step_ok) step_ok = plant.ForwardKinematics(theta, &X, opt.fk, &q) == FkStatus::kOk;
      }
    }
    if (!cvode) {
      for (int j = 0; j < substeps && step_ok; ++j) {
        step_ok = Rk4Step(plant, plant_opt.disturbance, T(t + T(j) * h_sub), h_sub, tau, &theta,
                          &dtheta, &q, opt.fk);
      }
      if (!step_ok) why = "forward kinematics failed inside an RK4 step";
    }
    bool finite = true;
    for (int i = 0; i < kN; ++i) {
      finite = finite && internal::IsFiniteScalar(theta[i]) && internal::IsFiniteScalar(dtheta[i]);
    }
    if (!finite || !step_ok) {
      std::ostringstream os;
      os << "t = " << (k + 1) * h << " s: "
         << (!finite ? "the state is no longer finite" : why.empty() ? "plant forward kinematics failed" : why);
      result.status = !finite ? SimStatus::kDiverged
                              : cvode ? SimStatus::kIntegratorFailed : SimStatus::kKinematicsFailed;
      result.message = os.str();
      break;
    }
    T speed = T(0);
    for (int i = 0; i < kN; ++i) {
      using std::abs;
      if (abs(dtheta[i]) > speed) speed = abs(dtheta[i]);
    }
    if (speed > T(opt.max_speed)) {
      std::ostringstream os;
      os << "t = " << (k + 1) * h << " s: a joint speed exceeds sim.max_speed = " << opt.max_speed
         << " rad/s (diverged)";
      result.status = SimStatus::kDiverged;
      result.message = os.str();
      break;
    }
  }
  return result;
}

}  // namespace fassmc
