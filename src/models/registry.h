// Every registered mechanism (models/mechanisms/*.h) and a dispatch from the
// robot file's `type` to code templated on the mechanism.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "models/active_joint_model.h"
#include "models/mechanism_list.h"
#include "models/tree/tree_shapes.h"
#include "sim/simulator.h"

namespace fassmc {

#define FASSMC_EXTERN_MECHANISM(M)                                                                \
  extern template class ActiveJointModel<M<double>>;                                             \
  extern template SimResult<M<double>> Simulate(const ActiveJointModel<M<double>>&,              \
                                                const PlantOptions&,                              \
                                                const ActiveJointModel<M<double>>&,               \
                                                Controller<M<double>>*, const TrajectoryOptions&, \
                                                const SimOptions&, const SampleObserver<M<double>>&);
FASSMC_FOR_EACH_MECHANISM(FASSMC_EXTERN_MECHANISM)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_EXTERN_MECHANISM)
#undef FASSMC_EXTERN_MECHANISM

// A mechanism class template as a value: MechanismTag<ThreeRrr>::Of<double>.
template <template <typename> class M>
struct MechanismTag {
  template <typename T>
  using Of = M<T>;
  static constexpr const char* kName = M<double>::kName;
};

// Whether a compiled shape of the generic mechanism takes a closed tree of
// `num_active` actuated joints, `num_q` coordinates and a space of `space_dim`
// (2 or 3: a shape's bodies are in space, so it takes both).
inline bool HasTreeShape(int num_active, int num_q, int space_dim) {
  bool found = false;
#define FASSMC_FITS(M)                                                                                    \
  found = found || (num_active == M<double>::kNumActive && num_q <= M<double>::kMaxQ &&                  \
                    space_dim <= M<double>::kSpaceDim);
  FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_FITS)
#undef FASSMC_FITS
  return found;
}

// The names robot files may give as `type`.
inline std::vector<std::string> MechanismNames() {
  std::vector<std::string> names;
#define FASSMC_NAME(M) names.push_back(M<double>::kName);
  FASSMC_FOR_EACH_MECHANISM(FASSMC_NAME)
#undef FASSMC_NAME
  return names;
}

// The names robot files may give as `type`: the mechanisms and "urdf".
inline std::vector<std::string> RobotTypeNames() {
  std::vector<std::string> names = MechanismNames();
  names.push_back(RobotParams<double>::kUrdfType);
  return names;
}

// Calls f(MechanismTag<M>{}) for the mechanism whose kName is `type`.
// Throws std::invalid_argument listing the known names otherwise.
template <class F>
void DispatchMechanism(const std::string& type, F&& f) {
  bool found = false;
#define FASSMC_DISPATCH(M)                   \
  if (!found && type == M<double>::kName) { \
    found = true;                            \
    f(MechanismTag<M>{});                    \
  }
  FASSMC_FOR_EACH_MECHANISM(FASSMC_DISPATCH)
#undef FASSMC_DISPATCH
  if (!found && type == RobotParams<double>::kUrdfType) {
    throw std::invalid_argument("a robot read from a URDF: this command does not take one yet (docs/urdf.md)");
  }
  if (!found) {
    std::string known;
    for (const auto& n : MechanismNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("type: unknown mechanism \"" + type + "\" (known: " + known + ")");
  }
}

// Calls f(MechanismTag<M>{}) for the mechanism that computes `robot`: its
// type's, or for a robot read from a URDF the first shape of the generic
// mechanism that fits its tree (HasTreeShape; the reader checks it).
template <class F>
void DispatchRobot(const RobotParams<double>& robot, F&& f) {
  if (!robot.tree_values) {
    DispatchMechanism(robot.type, f);
    return;
  }
  const int n = robot.tree_values->num_active(), nq = robot.tree_values->num_q();
  const int dim = SpaceDimOf(robot.tree_values->coordinates);
  bool found = false;
#define FASSMC_DISPATCH_TREE(M)                                                                          \
  if (!found && n == M<double>::kNumActive && nq <= M<double>::kMaxQ && dim <= M<double>::kSpaceDim) { \
    found = true;                                                                        \
    f(MechanismTag<M>{});                                                                \
  }
  FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_DISPATCH_TREE)
#undef FASSMC_DISPATCH_TREE
  if (!found) throw std::invalid_argument("robot: no compiled shape of the generic mechanism for its tree");
}

// The names of the robot's task coordinates, in order.
inline std::vector<std::string> TaskNamesOf(const RobotParams<double>& robot) {
  std::vector<std::string> names;
  if (robot.tree_values) {
    for (TaskCoordinate c : robot.tree_values->coordinates) names.push_back(EnumName(c));
    return names;
  }
  DispatchMechanism(robot.type, [&](auto tag) {
    using Mech = typename decltype(tag)::template Of<double>;
    names.assign(Mech::TaskNames(), Mech::TaskNames() + Mech::kNumTask);
  });
  return names;
}

}  // namespace fassmc
