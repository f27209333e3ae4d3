#include "models/robot_params.h"

namespace fassmc {

void ValidateRobotParams(const RobotParams<double>& p, int num_chains) {
  RobotParams<double> copy = p;
  CheckFields(&copy, FieldContext{num_chains, 0});
  if (p.type == RobotParams<double>::kUrdfType) return;  // its tree was checked when it was read
  if (static_cast<int>(p.alpha_deg.size()) != num_chains) {
    throw FieldError("alpha_deg", "expected " + std::to_string(num_chains) + " angles for a " + p.type + ", got " +
                                      std::to_string(p.alpha_deg.size()));
  }
  for (size_t i = 0; i < p.sigma.size(); ++i) {
    if (p.sigma[i] != 1 && p.sigma[i] != -1) {
      throw FieldError("sigma[" + std::to_string(i) + "]", "expected +1 or -1, got " + std::to_string(p.sigma[i]));
    }
  }
}

RobotParams<double> UrdfRobotDefaults() {
  RobotParams<double> p;
  p.type = RobotParams<double>::kUrdfType;
  p.gravity = {0.0, 0.0, 0.0};
  return p;
}

const std::vector<std::string>& DynamicParamNames() {
  static const std::vector<std::string> names{"m1", "r1", "I1", "m2", "r2", "I2",
                                              "m_p", "I_p", "b_v", "f_c"};
  return names;
}

const std::vector<std::string>& LinkParamSuffixes() {
  static const std::vector<std::string> names{"m", "mx", "my", "mz", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
  return names;
}

std::vector<std::string> DynamicParamNames(const RobotParams<double>& robot) {
  if (!robot.tree_values) return DynamicParamNames();
  std::vector<std::string> names;
  for (int i : InertialBodies(*robot.tree_values)) {
    for (const std::string& s : LinkParamSuffixes()) names.push_back(robot.tree_values->tree.bodies[i].name + "." + s);
  }
  names.push_back("b_v");
  names.push_back("f_c");
  return names;
}

}  // namespace fassmc

namespace fassmc {
namespace {
struct ScalarNames {
  std::vector<std::string> names;
  template <typename V>
  void Visit(const Field<V>& f) {
    if constexpr (std::is_same_v<V, double>) names.push_back(f.name);
  }
};
}  // namespace

const std::vector<std::string>& ScalarFieldNames() {
  static const std::vector<std::string> names = [] {
    ScalarNames collect;
    RobotParams<double>().Serialize(&collect);
    return collect.names;
  }();
  return names;
}
}  // namespace fassmc
