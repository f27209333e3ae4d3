// Controllers by name, from plain options (the JSON binding lives in
// experiments/). Every controller uses the model it is given (the nominal or
// identified robot), never the plant.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers/computed_torque.h"
#include "controllers/sliding_mode.h"

namespace fassmc {

// The controller names, in the order of the comparison tables.
inline std::vector<std::string> ControllerNames() {
  return {"smc", "smc_bl", "sync_smc", "fassmc", "computed_torque"};
}

// The sliding-mode kind of a name; false for computed_torque and unknown names.
inline bool SlidingModeKindOf(const std::string& type, SlidingModeKind* kind) {
  for (SlidingModeKind k : {SlidingModeKind::kSmc, SlidingModeKind::kSmcBoundaryLayer,
                            SlidingModeKind::kSyncSmc, SlidingModeKind::kFassmc}) {
    if (type == SlidingModeKindName(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

struct ControllerOptions {
  std::string type = "computed_torque";
  ComputedTorqueOptions computed_torque;
  SlidingModeOptions sliding_mode;  // smc, smc_bl, sync_smc, fassmc
  std::string note;                 // why these gains (free text, kept with the results)

  // Resolves defaults and checks the gains; throws naming the key
  // ("type: unknown controller ...", "kp: ...", "Lambda: ...").
  void Resolve(int num_joints) {
    if (type == "computed_torque") {
      computed_torque.Validate(num_joints);
      return;
    }
    SlidingModeKind kind;
    if (SlidingModeKindOf(type, &kind)) {
      sliding_mode.kind = kind;
      sliding_mode.Resolve(num_joints);
      return;
    }
    std::string known;
    for (const auto& n : ControllerNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("type: unknown controller \"" + type + "\" (known: " + known + ")");
  }
};

// `opt` must have been resolved; the controller keeps a reference to `model`.
template <class Mech>
std::unique_ptr<Controller<Mech>> MakeController(const ControllerOptions& opt,
                                                 const ActiveJointModel<Mech>& model) {
  if (opt.type == "computed_torque") {
    return std::make_unique<ComputedTorqueController<Mech>>(model, opt.computed_torque);
  }
  SlidingModeKind kind;
  if (SlidingModeKindOf(opt.type, &kind)) {
    return std::make_unique<SlidingModeController<Mech>>(model, opt.sliding_mode);
  }
  throw std::invalid_argument("type: unknown controller \"" + opt.type + "\"");
}

}  // namespace fassmc
