#include "models/robot_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fassmc {
namespace {

[[noreturn]] void Fail(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << field << ": expected " << expected << ", got " << got;
  throw std::invalid_argument(os.str());
}

void Positive(const std::string& field, double v, const std::string& what) {
  if (!(std::isfinite(v) && v > 0)) Fail(field, "a positive " + what, v);
}

void NonNegative(const std::string& field, double v, const std::string& what) {
  if (!(std::isfinite(v) && v >= 0)) Fail(field, "a non-negative " + what, v);
}

}  // namespace

void ValidateRobotParams(const RobotParams<double>& p, int num_chains) {
  if (p.num_chains() != num_chains) {
    std::ostringstream os;
    os << "alpha_deg: expected " << num_chains << " angles for a " << p.type << ", got "
       << p.num_chains();
    throw std::invalid_argument(os.str());
  }
  if (static_cast<int>(p.sigma.size()) != num_chains) {
    std::ostringstream os;
    os << "sigma: expected " << num_chains << " working modes for a " << p.type << ", got "
       << p.sigma.size();
    throw std::invalid_argument(os.str());
  }
  for (size_t i = 0; i < p.sigma.size(); ++i) {
    if (p.sigma[i] != 1 && p.sigma[i] != -1) {
      Fail("sigma[" + std::to_string(i) + "]", "+1 or -1", p.sigma[i]);
    }
  }
  for (size_t i = 0; i < p.alpha_deg.size(); ++i) {
    if (!std::isfinite(p.alpha_deg[i])) Fail("alpha_deg[" + std::to_string(i) + "]", "a finite angle [deg]", p.alpha_deg[i]);
  }
  NonNegative("R_b", p.R_b, "length [m]");
  Positive("l1", p.l1, "length [m]");
  Positive("l2", p.l2, "length [m]");
  NonNegative("r_p", p.r_p, "length [m]");
  Positive("m1", p.m1, "mass [kg]");
  Positive("m2", p.m2, "mass [kg]");
  Positive("m_p", p.m_p, "mass [kg]");
  NonNegative("r1", p.r1, "CoM distance [m]");
  NonNegative("r2", p.r2, "CoM distance [m]");
  NonNegative("I1", p.I1, "inertia [kg m^2]");
  NonNegative("I2", p.I2, "inertia [kg m^2]");
  NonNegative("I_p", p.I_p, "inertia [kg m^2]");
  NonNegative("b_v", p.b_v, "viscous friction [N m s/rad]");
  NonNegative("f_c", p.f_c, "Coulomb friction [N m]");
  Positive("v_s", p.v_s, "Stribeck velocity [rad/s]");
  for (int k = 0; k < 2; ++k) {
    if (!std::isfinite(p.gravity[k])) Fail("gravity", "two finite numbers [m/s^2]", p.gravity[k]);
  }
}

const std::vector<std::string>& DynamicParamNames() {
  static const std::vector<std::string> names{"m1", "r1", "I1", "m2", "r2", "I2",
                                              "m_p", "I_p", "b_v", "f_c"};
  return names;
}

}  // namespace fassmc

namespace fassmc {
const std::vector<std::string>& ScalarFieldNames() {
  static const std::vector<std::string> names{"R_b", "l1", "l2", "r_p", "m1", "r1", "I1", "m2",
                                              "r2", "I2", "m_p", "I_p", "b_v", "f_c", "v_s"};
  return names;
}
}  // namespace fassmc
