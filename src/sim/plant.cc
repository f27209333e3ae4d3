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

namespace {

// The tree with every body's mass times `mass_scale` (its centre of mass
// kept) and its inertia about the centre of mass times `inertia_scale`:
// I_c = I + [h]x [h]x / m from the inertia I about the body's origin.
std::shared_ptr<const ClosedTree<double>> ScaledTree(const ClosedTree<double>& ct, double mass_scale,
                                                     double inertia_scale) {
  if (mass_scale == 1.0 && inertia_scale == 1.0) return std::make_shared<const ClosedTree<double>>(ct);
  auto scaled = std::make_shared<ClosedTree<double>>(ct);
  for (TreeBody<double>& b : scaled->tree.bodies) {
    SpatialInertia<double>& in = b.inertia;
    const Mat3<double> hh = in.m > 0 ? Mat3<double>(Skew(in.h) * Skew(in.h) / in.m) : Mat3<double>::Zero();
    in.I = inertia_scale * (in.I + hh) - mass_scale * hh;
    in.m *= mass_scale;
    in.h *= mass_scale;
  }
  return scaled;
}

}  // namespace

RobotParams<double> MakePlantParams(const RobotParams<double>& robot, const PlantOptions& plant) {
  RobotParams<double> p = robot;
  for (const auto& [name, value] : plant.overrides) {
    double* field = FindScalarField(&p, name);
    if (!field) throw FieldError(name, "not a robot parameter");
    *field = value;
  }
  if (p.tree_values) {
    if (!plant.payload_events.empty()) {
      throw FieldError("payload_events", "not available yet for a robot read from a URDF");
    }
    p.tree_values = ScaledTree(*p.tree_values, plant.mass_scale, plant.inertia_scale);
    p.tree = p.tree_values;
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
