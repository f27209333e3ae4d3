// The scenario file: `robot`, `plant`, `trajectory`, `sim`, `recording`,
// `controller` (see README "File formats"). Reading is strict and validates every value;
// the resolved scenario (every default filled in) is written beside each run.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "controllers/controller_factory.h"
#include "io/json_reader.h"
#include "io/run_output.h"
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
  std::string trajectory_file;  // where `trajectory` came from (--trajectory); empty: `file`
  SimOptions sim;
  RecordingOptions recording;   // sensor noise of recording.csv
  ControllerOptions controller;                 // `controller`: the one `simulate` runs
  bool has_controller = false;
  std::vector<ControllerOptions> controllers;   // `controllers`: what `compare` runs, by name

  // The controller called `name` from `controllers` (or `controller`);
  // ConfigError listing the names otherwise.
  const ControllerOptions& Find(const std::string& name) const;
  // The file to name when the trajectory is at fault.
  const std::string& TrajectorySource() const { return trajectory_file.empty() ? file : trajectory_file; }
};

// A robot object: `type` selects the mechanism and its defaults, the other
// keys override them. Throws ConfigError naming file and field.
RobotParams<double> ReadRobot(JsonObject obj);

// A controller object (`type`, `note` and its gains), checked.
ControllerOptions ReadControllerObject(JsonObject obj, int num_joints);

// A whole scenario file, or its parsed JSON (`path` names it in messages).
// A non-empty `robot_file` (--robot) replaces the file's `robot` first
// (ReplaceRobot).
Scenario ReadScenario(const std::string& path, const std::string& robot_file = "");
Scenario ReadScenarioJson(const nlohmann::json& j, const std::string& path);

// --robot FILE: FILE (a bare robot object or a scenario, ReadRobotOrScenario)
// takes the place of the `robot` of the parsed scenario `*j` read from `path`,
// before anything is derived from it, so it is both the controller's model and
// the base the plant's overrides and scales apply to (the plant is validated
// again when the scenario is read). Nothing happens when robot_file is empty.
// ConfigError "--robot: FILE is a five_bar with 2 joints, the scenario is for
// a 3rrr with 3" when the mechanism or joint count differ.
void ReplaceRobot(const std::string& robot_file, const std::string& path, nlohmann::json* j);

// --trajectory FILE: FILE holds a bare trajectory object, or an object with a
// `trajectory` key (its other keys are ignored); either may have a number
// `duration` [s], which sets sim.duration unless `duration_given` (--duration).
// Replaces sc's trajectory; ConfigError naming FILE and the field.
void ApplyTrajectoryFile(const std::string& file, bool duration_given, Scenario* sc);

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
nlohmann::json TrajectoryToJson(const TrajectoryOptions& t);
nlohmann::json ScenarioToJson(const Scenario& s);

}  // namespace fassmc
