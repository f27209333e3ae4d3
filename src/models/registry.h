// Every registered mechanism (models/mechanisms/*.h) and a dispatch from the
// robot file's `type` to code templated on the mechanism.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "models/active_joint_model.h"
#include "models/mechanism_list.h"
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
#undef FASSMC_EXTERN_MECHANISM

// A mechanism class template as a value: MechanismTag<ThreeRrr>::Of<double>.
template <template <typename> class M>
struct MechanismTag {
  template <typename T>
  using Of = M<T>;
  static constexpr const char* kName = M<double>::kName;
};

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
  if (!found) {
    std::string known;
    for (const auto& n : MechanismNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("type: unknown mechanism \"" + type + "\" (known: " + known + ")");
  }
}

}  // namespace fassmc
