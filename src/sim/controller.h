// The digital controller interface: called once per control sample with the
// measured active-joint state and the joint references, it returns the torque
// that the zero-order hold applies until the next sample. A controller owns
// its internal state (integrals, adaptive weights) and its own model of the
// robot; it never sees the plant's parameters.
#pragma once

#include <string>
#include <vector>

#include "common/eigen_types.h"
#include "models/active_joint_model.h"

namespace fassmc {

template <class Mech>
struct ControlInput {
  using T = typename Mech::Scalar;
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;
  T t;                                     // sample time [s]
  Vec<T, kN> theta, dtheta;                // measured [rad, rad/s]
  Vec<T, kN> theta_d, dtheta_d, ddtheta_d; // references from exact IK
  Vec<T, kNX> X_d;                         // task reference (warm start for the model's FK)
  T dt;                                    // sample period [s]
};

template <class Mech>
class Controller {
 public:
  using T = typename Mech::Scalar;
  static constexpr int kN = Mech::kNumActive;
  virtual ~Controller() = default;

  // Back to the initial internal state, before a run.
  virtual void Reset() = 0;
  // The torque at one sample. False on a numerical failure (its model's
  // forward kinematics failed, say), with the reason in error().
  virtual bool Compute(const ControlInput<Mech>& in, Vec<T, kN>* tau) = 0;
  virtual const char* name() const = 0;
  // Internal state written to the log beside the torques, one value per name.
  virtual std::vector<std::string> LogNames() const { return {}; }
  virtual void LogValues(std::vector<T>* values) const { values->clear(); }
  // Where LogValues puts |W|_F of an adaptive controller; -1 when it has none.
  virtual int WeightNormIndex() const { return -1; }

  const std::string& error() const { return error_; }

 protected:
  std::string error_;
};

// A controller's view of its own model's configuration: forward kinematics
// of the measured angles on the controller's model, warm-started from the
// reference pose at the first sample and then predicted from the previous
// sample's pose (one Newton step).
template <class Mech>
class ModelPoseTracker {
 public:
  using Model = ActiveJointModel<Mech>;
  using T = typename Mech::Scalar;

  void Reset() { valid_ = false; }
  // False, with the reason in *error, when forward kinematics fails.
  bool Update(const Model& model, const Vec<T, Mech::kNumActive>& theta,
              const Vec<T, Mech::kNumTask>& X_d, std::string* error) {
    Vec<T, Mech::kNumTask> X =
        valid_ ? model.PredictPose(q_, Vec<T, Mech::kNumActive>(theta - q_.theta)) : X_d;
    const FkStatus fk = model.ForwardKinematics(theta, &X, FkOptions(), &q_);
    valid_ = fk == FkStatus::kOk;
    if (!valid_) *error = std::string("controller model: forward kinematics failed (") + FkStatusMessage(fk) + ")";
    return valid_;
  }
  const typename Model::Pose& pose() const { return q_; }

  // The tracker's state as numbers, for replaying single samples: whether it
  // has a pose, then the pose's theta and X (kStateSize values). Loading
  // rebuilds the pose from them on `model`.
  static constexpr int kStateSize = 1 + Mech::kNumActive + Mech::kNumTask;
  void SaveState(T* out) const {
    out[0] = T(valid_ ? 1.0 : 0.0);
    for (int i = 0; i < Mech::kNumActive; ++i) out[1 + i] = q_.theta[i];
    for (int j = 0; j < Mech::kNumTask; ++j) out[1 + Mech::kNumActive + j] = q_.X[j];
  }
  // The pose only warm-starts Newton, which keeps no derivative of its
  // start: it is loaded as constants.
  void LoadState(const Model& model, const T* in) {
    valid_ = in[0] != T(0);
    if (!valid_) return;
    Vec<T, Mech::kNumActive> theta;
    Vec<T, Mech::kNumTask> X;
    for (int i = 0; i < Mech::kNumActive; ++i) theta[i] = Constant(in[1 + i]);
    for (int j = 0; j < Mech::kNumTask; ++j) X[j] = Constant(in[1 + Mech::kNumActive + j]);
    model.CalcPose(theta, X, &q_);
  }

 private:
  typename Model::Pose q_;
  bool valid_ = false;
};

}  // namespace fassmc
