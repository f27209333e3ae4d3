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
#include "models/mechanism_list.h"
#include "models/tree/tree_shapes.h"

namespace fassmc {

// The controllers, in the order of the comparison tables.
enum class ControllerKind { kSmc, kSmcBoundaryLayer, kSyncSmc, kFassmc, kComputedTorque };
template <>
struct EnumTable<ControllerKind> {
  static constexpr const char* kNoun = "controller";
  static constexpr std::array<std::pair<ControllerKind, const char*>, 5> kEntries{
      {{ControllerKind::kSmc, "smc"},
       {ControllerKind::kSmcBoundaryLayer, "smc_bl"},
       {ControllerKind::kSyncSmc, "sync_smc"},
       {ControllerKind::kFassmc, "fassmc"},
       {ControllerKind::kComputedTorque, "computed_torque"}}};
};
inline const char* ControllerName(ControllerKind k) { return EnumName(k); }
inline std::vector<std::string> ControllerNames() { return EnumNames<ControllerKind>(); }

// The sliding-mode kind of a controller; false for computed torque.
inline bool SlidingModeKindOf(ControllerKind type, SlidingModeKind* kind) {
  switch (type) {
    case ControllerKind::kSmc: *kind = SlidingModeKind::kSmc; return true;
    case ControllerKind::kSmcBoundaryLayer: *kind = SlidingModeKind::kSmcBoundaryLayer; return true;
    case ControllerKind::kSyncSmc: *kind = SlidingModeKind::kSyncSmc; return true;
    case ControllerKind::kFassmc: *kind = SlidingModeKind::kFassmc; return true;
    case ControllerKind::kComputedTorque: return false;
  }
  return false;
}

// Whether the closed-loop cost has a derivative in this controller's gains:
// smc and sync_smc switch by sign(s*), which has none.
inline bool HasGainGradient(ControllerKind k) {
  return k == ControllerKind::kSmcBoundaryLayer || k == ControllerKind::kFassmc;
}

struct ControllerOptions {
  ControllerKind type = ControllerKind::kComputedTorque;
  ComputedTorqueOptions computed_torque;
  SlidingModeOptions sliding_mode;  // smc, smc_bl, sync_smc, fassmc
  std::string note;                 // why these gains (free text, kept with the results)

  const char* name() const { return ControllerName(type); }

  // Resolves defaults and checks the gains; throws FieldError naming the key
  // ("kp", "Lambda[1]", "fuzzy.widths[1][2]").
  void Resolve(int num_joints) {
    if (SlidingModeKindOf(type, &sliding_mode.kind)) {
      sliding_mode.Resolve(num_joints);
    } else {
      computed_torque.Resolve(num_joints);
    }
  }

  // `type`, `note` and the gains of that type, side by side.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(type, "the control law").Discriminator());
    a->Visit(FASSMC_FIELD(note, "why these gains (free text, kept with the results)"));
    if (SlidingModeKindOf(type, &sliding_mode.kind)) {
      sliding_mode.Serialize(a);
    } else {
      computed_torque.Serialize(a);
    }
  }
};

// `opt` must have been resolved; the controller keeps a reference to `model`.
template <class Mech>
std::unique_ptr<Controller<Mech>> MakeController(const ControllerOptions& opt,
                                                 const ActiveJointModel<Mech>& model) {
  if (opt.type == ControllerKind::kComputedTorque) {
    return std::make_unique<ComputedTorqueController<Mech>>(model, opt.computed_torque);
  }
  return std::make_unique<SlidingModeController<Mech>>(model, opt.sliding_mode);
}

// Compiled once for every mechanism in double (controllers/controller_instances.cc).
#define FASSMC_EXTERN_CONTROLLERS(M)                          \
  extern template class SlidingModeController<M<double>>;     \
  extern template class ComputedTorqueController<M<double>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_EXTERN_CONTROLLERS)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_EXTERN_CONTROLLERS)
#undef FASSMC_EXTERN_CONTROLLERS

}  // namespace fassmc
