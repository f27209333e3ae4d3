// Controllers by name, from plain options (the JSON binding lives in
// experiments/). Every controller uses the model it is given (the nominal or
// identified robot), never the plant.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/computed_torque.h"

namespace fassmc {

struct ControllerOptions {
  std::string type = "computed_torque";
  ComputedTorqueOptions computed_torque;

  // Throws naming the key ("type: unknown controller ...", "kp: ...").
  void Validate(int num_joints) const {
    if (type == "computed_torque") {
      computed_torque.Validate(num_joints);
      return;
    }
    throw std::invalid_argument("type: unknown controller \"" + type + "\" (known: computed_torque)");
  }
};

inline std::vector<std::string> ControllerNames() { return {"computed_torque"}; }

template <class Mech>
std::unique_ptr<Controller<Mech>> MakeController(const ControllerOptions& opt,
                                                 const ActiveJointModel<Mech>& model) {
  if (opt.type == "computed_torque") {
    return std::make_unique<ComputedTorqueController<Mech>>(model, opt.computed_torque);
  }
  throw std::invalid_argument("type: unknown controller \"" + opt.type + "\"");
}

}  // namespace fassmc
