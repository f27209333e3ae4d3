// The tuning file: a scenario (robot, plant, trajectory, sim) with the
// controller to tune and its starting gains (`controller`), plus `tuning`:
// tunables, bounds, cost, scenarios and the search. And gain sets: the JSON a
// tuning job writes and simulate/compare/validate read.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "io/scenario.h"
#include "tuning/cost.h"
#include "tuning/search.h"
#include "tuning/tunables.h"

namespace fassmc {

struct TuningJob {
  std::string file;
  std::string config_text;                 // the file's bytes, for its SHA-256
  std::string robot_file;                  // --robot, when it replaced the file's robot
  Scenario base;                           // robot, nominal scenario, start controller
  std::vector<tuning::TuningScenario> scenarios;
  std::vector<std::string> groups;         // tunable groups
  std::vector<tuning::GroupBounds> bounds;
  tuning::CostOptions cost;
  tuning::SearchOptions search;
  // Central-difference step in x for gradcheck: near the cube root of the
  // cost's relative noise (about 1e-13 over thousands of samples), the step
  // that balances truncation and rounding.
  double fd_step = 3e-5;
};

// Reads and checks a tuning file; ConfigError naming the key otherwise
// (an unknown tunable or algorithm, bounds with lower above upper, a gradient
// algorithm asked of smc, ...). A non-empty `robot_file` (--robot) replaces
// the file's robot before the base and the scenarios' plants are derived
// (ReplaceRobot).
TuningJob ReadTuningJob(const std::string& path, const std::string& robot_file = "");

// A gain set: the controller it holds, the robot it is for and, when it has
// `model`, the full robot the controller was tuned on (its model).
struct GainSet {
  std::string file;
  std::string robot_type;
  int num_joints = 0;
  ControllerOptions controller;
  bool has_model = false;
  RobotParams<double> model;
  nlohmann::json json;
};

// Reads a gain set and checks it belongs to `scenario`'s robot (`robot` and
// `model`: mechanism and joint count); ConfigError naming the file and key
// otherwise.
GainSet ReadGainSet(const std::string& path, const Scenario& scenario);

// A controller to run and the robot its model is built from.
inline constexpr char kScenarioRobot[] = "scenario robot";
struct ControllerSetup {
  std::string name;              // what results call it: the controller's type, unless two share it
  ControllerOptions controller;
  RobotParams<double> model;     // the controller's model (never the plant)
  std::string model_source;      // kScenarioRobot, or the gain set's file
};

// The one place a controller's model is chosen: the `model` of the gain set
// `gains` when given and it has one, the scenario's robot otherwise. The
// plant is always the scenario's (MakePlantParams(sc.robot, sc.plant)).
ControllerSetup MakeControllerSetup(const Scenario& sc, const ControllerOptions& controller,
                                    const GainSet* gains = nullptr);

}  // namespace fassmc
