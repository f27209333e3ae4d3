#include "sim/plant.h"


namespace fassmc {
void DisturbanceOptions::Validate(int n) const {
  DisturbanceOptions copy = *this;
  CheckFields(&copy, FieldContext{n, 0});
}

void PlantOptions::Validate(int n) const {
  PlantOptions copy = *this;
  CheckFields(&copy, FieldContext{n, 0});
}

RobotParams<double> MakePlantParams(const RobotParams<double>& robot, const PlantOptions& plant) {
  RobotParams<double> p = robot;
  for (const auto& [name, value] : plant.overrides) {
    double* field = FindScalarField(&p, name);
    if (!field) throw FieldError(name, "not a robot parameter");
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
