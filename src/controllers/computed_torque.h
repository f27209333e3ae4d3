// Computed torque with PD feedback, the simplest model-based baseline:
//   tau = M_a (theta_d'' - K_d e' - K_p e) + C_a theta' + G_a,   e = theta - theta_d,
// with M_a, C_a, G_a from the controller's model (nominal parameters).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/fields.h"
#include "models/active_joint_model.h"
#include "sim/controller.h"

namespace fassmc {

struct ComputedTorqueOptions {
  // One gain per active joint; a single value stands for every joint.
  std::vector<double> kp{400.0};  // [1/s^2]: natural frequency 20 rad/s
  std::vector<double> kd{40.0};   // [1/s]: critically damped
  // Repeats single gains to `num_joints` and checks them; throws FieldError
  // ("kp", "expected 3 numbers (one per active joint), got 2").
  void Resolve(int num_joints) { CheckFields(this, FieldContext{num_joints, 0}); }

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(kp, "position gains [1/s^2]").PerJoint().Positive("gain [1/s^2]"));
    a->Visit(FASSMC_FIELD(kd, "velocity gains [1/s]").PerJoint().Positive("gain [1/s]"));
  }
};

template <class Mech>
class ComputedTorqueController final : public Controller<Mech> {
 public:
  using T = typename Mech::Scalar;
  using Model = ActiveJointModel<Mech>;
  static constexpr int kN = Mech::kNumActive;
  using VecA = Vec<T, kN>;

  ComputedTorqueController(const Model& model, const ComputedTorqueOptions& opt)
      : model_(model) {
    // Unresolved options may still hold one gain for every joint.
    for (int i = 0; i < kN; ++i) {
      kp_[i] = T(opt.kp[opt.kp.size() == 1 ? 0 : i]);
      kd_[i] = T(opt.kd[opt.kd.size() == 1 ? 0 : i]);
    }
  }

  void Reset() override { pose_.Reset(); }
  const char* name() const override { return "computed_torque"; }

  bool Compute(const ControlInput<Mech>& in, VecA* tau) override {
    if (!pose_.Update(model_, in.theta, in.X_d, &this->error_)) return false;
    const typename Model::Pose& q = pose_.pose();
    const typename Model::Terms terms = model_.CalcTerms(q, in.dtheta);
    const VecA e = in.theta - in.theta_d;
    const VecA de = in.dtheta - in.dtheta_d;
    const VecA v = in.ddtheta_d - kd_.cwiseProduct(de) - kp_.cwiseProduct(e);
    // The nominal model has no friction unless the robot file gives some.
    *tau = terms.M * v + terms.C_dq + terms.G + terms.F;
    return true;
  }

 private:
  const Model& model_;
  VecA kp_, kd_;
  ModelPoseTracker<Mech> pose_;
};

}  // namespace fassmc
