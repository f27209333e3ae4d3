#include "sim/plant.h"

#include <memory>
#include <string>


namespace fassmc {
void DisturbanceOptions::Validate(int n) const {
  DisturbanceOptions copy = *this;
  CheckFields(&copy, FieldContext{n, 0});
}

void PlantOptions::Validate(int n) const {
  PlantOptions copy = *this;
  CheckFields(&copy, FieldContext{n, 0});
  CheckPayloadEvents();
}

void PlantOptions::CheckPayloadEvents() const {
  for (size_t k = 1; k < payload_events.size(); ++k) {
    if (!(payload_events[k].t > payload_events[k - 1].t)) {
      throw FieldError("payload_events[" + std::to_string(k) + "].t",
                       "expected a time after the previous event's (" + std::to_string(payload_events[k - 1].t) +
                           " s), got " + std::to_string(payload_events[k].t));
    }
  }
}

RobotParams<double> MakePlantParams(const RobotParams<double>& robot, const PlantOptions& plant) {
  RobotParams<double> p = robot;
  for (const auto& [name, value] : plant.overrides) {
    double* field = FindScalarField(&p, name);
    if (!field) throw FieldError(name, "not a robot parameter");
    *field = value;
  }
  if (p.tree_values) {
    auto scaled = std::make_shared<ClosedTree<double>>(*p.tree_values);
    for (TreeBody<double>& b : scaled->tree.bodies) b.inertia = b.inertia.Scaled(plant.mass_scale, plant.inertia_scale);
    p.tree_values = scaled;
    p.tree = scaled;
    return p;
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
