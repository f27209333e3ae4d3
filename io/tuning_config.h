// The tuning file: a scenario (robot, plant, trajectory, sim) with the
// controller to tune and its starting gains (`controller`), plus `tuning`:
// tunables, bounds, cost, scenarios and the search. The validation file: a
// scenario plus `validation` (held-out scenarios, a Monte Carlo). And gain
// sets: the JSON a tuning job writes and simulate, compare and validate read.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/scenario.h"
#include "tuning/cost.h"
#include "tuning/problem.h"
#include "tuning/search.h"
#include "tuning/tunables.h"

namespace fassmc {

// The `tuning` section as declared.
struct TuningSection {
  std::vector<std::string> tunables;   // groups; empty: the controller's default groups
  std::map<std::string, std::pair<double, double>> bounds;
  tuning::CostOptions cost;
  tuning::SearchOptions search;        // its fields sit in the section itself
  // Central-difference step in x for gradcheck: near the cube root of the
  // cost's relative noise (about 1e-13 over thousands of samples), the step
  // that balances truncation and rounding.
  double fd_step = 3e-5;
  tuning::GradientMethod gradient = tuning::GradientMethod::kAdjoint;
  double max_memory_mb = 256.0;
  int starts = 1;
  std::vector<ScenarioVariant> scenarios;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(tunables, "the gain groups to tune (Lambda, Gamma, K, boundary_layer, mu, c, eta, centers, "
                                    "widths); default: the controller's usual ones"));
    a->Visit(FASSMC_FIELD(bounds, "[lower, upper] per group, replacing the defaults (value / 20 to value * 20)"));
    a->Visit(FASSMC_FIELD(cost, "the closed-loop cost"));
    search.Serialize(a);
    a->Visit(FASSMC_FIELD(fd_step, "central-difference step (in x) of gradcheck and of gradient central")
                 .Within(0, 1, true, true, "a step in (0, 1)"));
    a->Visit(FASSMC_FIELD(gradient, "how gradient algorithms get the gradient: adjoint (one reverse sweep), "
                                    "forward (Jets, the check) or central (differences)"));
    a->Visit(FASSMC_FIELD(max_memory_mb, "what the adjoint may keep per scenario run [MB]; beyond, it checkpoints")
                 .Within(0.1, 1e7, false, false, "a memory bound in [0.1, 1e7] MB"));
    a->Visit(FASSMC_FIELD(scenarios, "what the cost is averaged over; default: the file's own scenario"));
    a->Visit(FASSMC_FIELD(starts, "searches: from the controller's gains, then from seeded random points in the "
                                  "bounds; the best by cost is the gain set (under mpirun, one per rank at a time)")
                 .Within(1, 100, false, false, "a number of starts from 1 to 100"));
  }
};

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
  tuning::GradientOptions gradient;        // method, memory bound, fd_step
  int starts = 1;                          // multistarts (StartPoint), the best kept
};

// Reads and checks a tuning file; ConfigError naming the key otherwise
// (an unknown tunable or algorithm, bounds with lower above upper, a gradient
// algorithm asked of smc, ...). A non-empty `robot_file` (--robot) replaces
// the file's robot before the base and the scenarios' plants are derived.
TuningJob ReadTuningJob(const std::string& path, const std::string& robot_file = "");
// The same of a file already read (a study's derived tuning files).
TuningJob ReadTuningJob(const JsonFile& file, const std::string& robot_file = "");

// A seeded Monte Carlo over the plant's parameters.
struct MonteCarloOptions {
  int samples = 20;
  unsigned seed = 1;
  double mass_spread = 0.2;      // masses x U(1 - s, 1 + s)
  double inertia_spread = 0.2;
  double friction_spread = 0.5;  // b_v, f_c

  template <class Archive>
  void Serialize(Archive* a) {
    const std::string spread = "relative spread in [0, 1)";
    a->Visit(FASSMC_FIELD(samples, "plants drawn; 0: none").Within(0, 100000, false, false, "a number of plants from 0 to 100000"));
    a->Visit(FASSMC_FIELD(seed, "seed of the draws"));
    a->Visit(FASSMC_FIELD(mass_spread, "masses times U(1 - s, 1 + s)").Within(0, 1, false, true, "a " + spread));
    a->Visit(FASSMC_FIELD(inertia_spread, "inertias likewise").Within(0, 1, false, true, "a " + spread));
    a->Visit(FASSMC_FIELD(friction_spread, "b_v and f_c likewise").Within(0, 1, false, true, "a " + spread));
  }
};

// The `validation` section as declared.
struct ValidationSection {
  std::vector<ScenarioVariant> scenarios;
  MonteCarloOptions monte_carlo;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(scenarios, "held-out scenarios, each run with CVODE; default: the file's own"));
    a->Visit(FASSMC_FIELD(monte_carlo, "perturbed plants of the first scenario"));
  }
};

struct ValidationJob {
  Scenario base;
  std::vector<std::pair<std::string, Scenario>> scenarios;  // by name, integrator CVODE
  MonteCarloOptions monte_carlo;
};

ValidationJob ReadValidationJob(const std::string& path, const std::string& robot_file = "");
ValidationJob ReadValidationJob(const JsonFile& file, const std::string& robot_file = "");

// A gain set: the controller it holds, the robot it is for and, when it has
// `model`, the full robot the controller was tuned on (its model).
struct GainSet {
  std::string file;
  std::string robot_type;
  int num_joints = 0;
  ControllerOptions controller;
  bool has_model = false;
  RobotParams<double> model;
};

// Reads a gain set and checks it belongs to `scenario`'s robot (`robot` and
// `model`: mechanism and joint count); ConfigError naming the file and key
// otherwise.
GainSet ReadGainSet(const std::string& path, const Scenario& scenario);

// What a search produced, for the gain set.
struct TuneOutcome {
  ControllerOptions tuned;
  std::vector<tuning::Tunable> tunables;
  std::vector<double> best;            // the tunables' values
  tuning::SearchResult search;
  bool gradient = false;               // the algorithm used gradients
  double gradient_cost_evaluations = 0.0;  // one gradient's time over one cost evaluation's, measured
  nlohmann::json scenarios;            // per scenario: costs and metrics before and after
  std::string last_failed_run;
};

// The gain set a tuning job writes: the tuned controller, the robot and
// model, costs, the search's history and provenance.
nlohmann::json GainSetToJson(const TuningJob& job, const TuneOutcome& outcome);

// The checkpoint `tune` keeps beside its gain set: every evaluation so far,
// so that `tune --resume` replays them and goes on (tuning::SearchReplay),
// and what identifies the job (the config's and the robot file's digests,
// the algorithm, the tunables).
struct CheckpointEvaluation {
  std::vector<double> x, gradient;
  double cost = 0.0;
  double elapsed_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(x, "the point (the search's own coordinates)").Required());
    a->Visit(FASSMC_FIELD(cost, "its cost").Required());
    a->Visit(FASSMC_FIELD(gradient, "its gradient; absent for derivative-free algorithms"));
    a->Visit(FASSMC_FIELD(elapsed_s, "when it finished, from the start of the search [s]").NonNegative("time [s]"));
  }
};

struct TuneCheckpoint {
  int fassmc_tune_checkpoint = 1;
  std::string config_sha256, robot_sha256, algorithm;
  std::vector<std::string> tunables;
  std::vector<CheckpointEvaluation> evaluations;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_tune_checkpoint, "format version").Within(1, 1, false, false, "1").Required());
    a->Visit(FASSMC_FIELD(config_sha256, "SHA-256 of the tuning file").Required());
    a->Visit(FASSMC_FIELD(robot_sha256, "SHA-256 of the --robot file; empty without one"));
    a->Visit(FASSMC_FIELD(algorithm, "the NLopt algorithm").Required());
    a->Visit(FASSMC_FIELD(tunables, "the tunables' names, in the search's order").Required());
    a->Visit(FASSMC_FIELD(evaluations, "every evaluation so far, in order"));
  }
};

// The checkpoint of `job` with no evaluations yet.
TuneCheckpoint NewCheckpoint(const TuningJob& job, const std::vector<tuning::Tunable>& tunables);

// Reads a checkpoint and checks it is one of `expected`'s job; ConfigError
// naming the file and key otherwise (another config, robot, algorithm or
// set of tunables, a point of the wrong size).
tuning::SearchReplay ReadCheckpoint(const std::string& path, const TuneCheckpoint& expected);

// A checkpoint's digests against those of `expected`'s job (both kinds of
// checkpoint: one search's, and a multistart's); ConfigError naming the key.
void CheckCheckpointDigests(const JsonReader& top, const std::string& config_sha256, const std::string& robot_sha256,
                            const TuneCheckpoint& expected);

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
