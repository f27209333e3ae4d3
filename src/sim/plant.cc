#include "sim/plant.h"

#include <sstream>
#include <stdexcept>

namespace fassmc {
namespace {

void CheckPerJoint(const std::string& field, const std::vector<double>& v, int n) {
  if (v.empty()) return;
  if (static_cast<int>(v.size()) != n) {
    std::ostringstream os;
    os << field << ": expected " << n << " numbers (one per active joint), got " << v.size();
    throw std::invalid_argument(os.str());
  }
  for (double x : v) {
    if (!std::isfinite(x)) throw std::invalid_argument(field + ": expected finite numbers");
  }
}

}  // namespace

void DisturbanceOptions::Validate(int n) const {
  CheckPerJoint("disturbance.amplitude", amplitude, n);
  CheckPerJoint("disturbance.phase_deg", phase_deg, n);
  CheckPerJoint("disturbance.offset", offset, n);
  if (!(std::isfinite(frequency_hz) && frequency_hz >= 0)) {
    throw std::invalid_argument("disturbance.frequency_hz: expected a non-negative frequency [Hz]");
  }
}

void PlantOptions::Validate(int n) const {
  if (!(std::isfinite(mass_scale) && mass_scale > 0)) {
    throw std::invalid_argument("mass_scale: expected a positive factor, got " + std::to_string(mass_scale));
  }
  if (!(std::isfinite(inertia_scale) && inertia_scale > 0)) {
    throw std::invalid_argument("inertia_scale: expected a positive factor, got " + std::to_string(inertia_scale));
  }
  if (!(std::isfinite(torque_limit) && torque_limit >= 0)) {
    throw std::invalid_argument("torque_limit: expected a non-negative torque [N m] (0: none)");
  }
  if (!(noise.theta_std >= 0 && std::isfinite(noise.theta_std))) {
    throw std::invalid_argument("noise.theta_std: expected a non-negative standard deviation [rad]");
  }
  if (!(noise.dtheta_std >= 0 && std::isfinite(noise.dtheta_std))) {
    throw std::invalid_argument("noise.dtheta_std: expected a non-negative standard deviation [rad/s]");
  }
  disturbance.Validate(n);
}

RobotParams<double> MakePlantParams(const RobotParams<double>& robot, const PlantOptions& plant) {
  RobotParams<double> p = robot;
  for (const auto& [name, value] : plant.overrides) {
    double* field = FindScalarField(&p, name);
    if (!field) throw std::invalid_argument(name + ": not a robot parameter");
    *field = value;
  }
  p.m1 *= plant.mass_scale;
  p.m2 *= plant.mass_scale;
  p.m_p *= plant.mass_scale;
  p.I1 *= plant.inertia_scale;
  p.I2 *= plant.inertia_scale;
  p.I_p *= plant.inertia_scale;
  return p;
}

}  // namespace fassmc
