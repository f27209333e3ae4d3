// The scenario file: `robot`, `plant`, `trajectory`, `sim`, `recording`,
// `controller` or `controllers` (docs/formats.md). Each section is
// read by its struct's declaration (json_archive.h); the resolved scenario
// (every default filled in) is written beside each run.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "controllers/controller_factory.h"
#include "io/json_archive.h"
#include "io/run_output.h"
#include "models/robot_params.h"
#include "sim/plant.h"
#include "sim/simulator.h"
#include "trajectories/trajectory.h"

namespace fassmc {

// The sections a tuning or validation scenario may replace; a scenario file
// has them too (absent: the defaults).
struct ScenarioSections {
  std::optional<PlantOptions> plant;
  std::optional<TrajectoryOptions> trajectory;
  std::optional<SimOptions> sim;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(plant, "the true robot: parameter overrides, scales, disturbance, noise, torque limit"));
    a->Visit(FASSMC_FIELD(trajectory, "the task-space reference"));
    a->Visit(FASSMC_FIELD(sim, "sampled-data simulation settings"));
  }
};

// One scenario of a tuning or validation file: a name and what it changes.
struct ScenarioVariant {
  std::string name;
  ScenarioSections sections;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "what results call it; default scenario1, scenario2, ..."));
    sections.Serialize(a);
  }
};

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
// keys override them; checked.
RobotParams<double> ReadRobot(JsonReader r);
// `path` holds either a bare robot object or a scenario (with a `robot` key).
RobotParams<double> ReadRobotOrScenario(const std::string& path);

// --robot FILE (a bare robot or a scenario), read once: it takes the place of
// a file's `robot` before anything is derived from it, so it is both the
// controller's model and the base of the plant.
struct RobotOverride {
  std::string file;
  RobotParams<double> robot;
};
std::optional<RobotOverride> ReadRobotOverride(const std::string& file);  // nullopt when file is empty

// A controller object (`type`, `note` and the gains of that type), resolved
// for `num_joints` joints.
ControllerOptions ReadController(JsonReader r, int num_joints);

// A whole scenario file (or a tuning or validation file: their own sections
// are left to their readers). With `robot`, ConfigError "--robot: R.json is a
// five_bar with 2 joints, the scenario is for a 3rrr with 3" when the
// mechanism or joint count differ.
// Without `controllers` (validation files: the gain sets bring them), the
// file's controller keys are left unread.
Scenario ReadScenario(const JsonFile& file, const RobotOverride* robot = nullptr, bool controllers = true);
Scenario ReadScenario(const std::string& path, const std::string& robot_file = "");

// `base` with the variant's sections in place of its own, resolved; errors
// name the variant's path (`at`, e.g. "tuning.scenarios[0]").
Scenario ApplyVariant(const Scenario& base, const ScenarioSections& variant, const std::string& at);

// --trajectory FILE: a bare trajectory object, or an object with a
// `trajectory` key (its other keys are ignored); either may have a number
// `duration` [s], which sets sim.duration unless `duration_given` (--duration).
void ApplyTrajectoryFile(const std::string& file, bool duration_given, Scenario* sc);

// The command-line overrides of a run: --integrator (rk4 or cvode) when not
// empty, --duration when positive; ConfigError naming the flag otherwise.
void ApplyRunOverrides(const std::string& integrator, double duration, Scenario* sc);

// The resolved scenario as written beside a run.
nlohmann::json ScenarioToJson(const Scenario& s);

}  // namespace fassmc
