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
  ControllerOptions controller;                 // `controller`: the one `simulate` runs
  bool has_controller = false;
  std::vector<ControllerOptions> controllers;   // `controllers`: what `compare` runs, by name

  // The controller called `name` from `controllers` (or `controller`);
  // ConfigError listing the names otherwise.
  const ControllerOptions& Find(const std::string& name) const;
};

// A robot object: `type` selects the mechanism and its defaults, the other
// keys override them. Throws ConfigError naming file and field.
RobotParams<double> ReadRobot(JsonObject obj);

// A controller object (`type`, `note` and its gains), checked.
ControllerOptions ReadControllerObject(JsonObject obj, int num_joints);

// A whole scenario file, or its parsed JSON (`path` names it in messages).
Scenario ReadScenario(const std::string& path);
Scenario ReadScenarioJson(const nlohmann::json& j, const std::string& path);

// A variant of the scenario `base` (parsed JSON): the entry's `plant`,
// `trajectory` and `sim` replace the base's; `name` defaults to default_name.
Scenario ReadScenarioVariant(const nlohmann::json& base, JsonObject entry, const std::string& path,
                             const std::string& default_name, std::string* name);

// `path` holds either a bare robot object or a scenario (with a `robot` key).
RobotParams<double> ReadRobotOrScenario(const std::string& path);

// The command-line overrides of a run: --integrator (rk4 or cvode) when not
// empty, --duration when positive; ConfigError naming the flag otherwise.
void ApplyRunOverrides(const std::string& integrator, double duration, Scenario* sc);

nlohmann::json RobotToJson(const RobotParams<double>& p);
nlohmann::json ControllerToJson(const ControllerOptions& c);
nlohmann::json ScenarioToJson(const Scenario& s);

}  // namespace fassmc
