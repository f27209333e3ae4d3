// The scenario file: `robot`, `plant`, `trajectory`, `sim`, `controller`
// (see README "File formats"). Reading is strict and validates every value;
// the resolved scenario (every default filled in) is written beside each run.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "controllers/controller_factory.h"
#include "io/json_reader.h"
#include "models/robot_params.h"
#include "sim/plant.h"
#include "sim/simulator.h"
#include "trajectories/trajectory.h"

namespace fassmc {

struct Scenario {
  std::string file;          // where it was read from
  std::string description;
  RobotParams<double> robot;
  PlantOptions plant;
  TrajectoryOptions trajectory;
  SimOptions sim;
  ControllerOptions controller;
};

// A robot object: `type` selects the mechanism and its defaults, the other
// keys override them. Throws ConfigError naming file and field.
RobotParams<double> ReadRobot(JsonObject obj);

// A whole scenario file.
Scenario ReadScenario(const std::string& path);

// `path` holds either a bare robot object or a scenario (with a `robot` key).
RobotParams<double> ReadRobotOrScenario(const std::string& path);

nlohmann::json RobotToJson(const RobotParams<double>& p);
nlohmann::json ScenarioToJson(const Scenario& s);

}  // namespace fassmc
