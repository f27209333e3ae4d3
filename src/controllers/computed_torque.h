// Computed torque with PD feedback, the simplest model-based baseline:
//   tau = M_a (theta_d'' - K_d e' - K_p e) + C_a theta' + G_a,   e = theta - theta_d,
// with M_a, C_a, G_a from the controller's model (nominal parameters).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "models/active_joint_model.h"
#include "sim/controller.h"

namespace fassmc {

struct ComputedTorqueOptions {
  std::vector<double> kp{400.0, 400.0, 400.0};  // [1/s^2]: natural frequency 20 rad/s
  std::vector<double> kd{40.0, 40.0, 40.0};     // [1/s]: critically damped
  // Throws naming the key, e.g. "kp: expected 3 positive gains, got 2".
  void Validate(int num_joints) const {
    for (const auto* g : {&kp, &kd}) {
      const std::string key = g == &kp ? "kp" : "kd";
      if (static_cast<int>(g->size()) != num_joints) {
        throw std::invalid_argument(key + ": expected " + std::to_string(num_joints) +
                                    " gains (one per active joint), got " + std::to_string(g->size()));
      }
      for (double v : *g) {
        if (!(v > 0 && std::isfinite(v))) throw std::invalid_argument(key + ": expected positive gains");
      }
    }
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
    for (int i = 0; i < kN; ++i) {
      kp_[i] = T(opt.kp[i]);
      kd_[i] = T(opt.kd[i]);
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
