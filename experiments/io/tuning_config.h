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
// algorithm asked of smc, ...).
TuningJob ReadTuningJob(const std::string& path);

// A gain set: the controller it holds and the robot it is for.
struct GainSet {
  std::string file;
  std::string robot_type;
  int num_joints = 0;
  ControllerOptions controller;
  nlohmann::json json;
};

// Reads a gain set and checks it belongs to `scenario`'s robot; ConfigError
// naming the file and key otherwise.
GainSet ReadGainSet(const std::string& path, const Scenario& scenario);

}  // namespace fassmc
