// The tuning file: a scenario (robot, plant, trajectory, sim) with the
// controller to tune and its starting gains (`controller`), plus `tuning`:
// tunables, bounds, cost, scenarios and the search. The validation file: a
// scenario plus `validation` (held-out scenarios, a Monte Carlo). And gain
// sets: the JSON a tuning job writes and simulate, compare and validate read.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/run_record.h"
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

// One controller's Monte Carlo in validate's metrics.json: its position
// error's RMS over the plants whose runs finished, and the runs that did not.
struct MonteCarloRecord {
  double planar_rms_mean_m = 0.0;
  double planar_rms_p95_m = 0.0;
  double planar_rms_max_m = 0.0;
  double chattering_mean = 0.0;
  int failures = 0;
  int interrupted = 0;
  int samples = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(planar_rms_mean_m, "mean of the runs' RMS position error [m]"));
    a->Visit(FASSMC_FIELD(planar_rms_p95_m, "its 95th percentile [m]"));
    a->Visit(FASSMC_FIELD(planar_rms_max_m, "its largest [m]"));
    a->Visit(FASSMC_FIELD(chattering_mean, "mean chattering index [N m/s]"));
    a->Visit(FASSMC_FIELD(failures, "runs a plant stopped (unreachable, singular, diverged, ...)"));
    a->Visit(FASSMC_FIELD(interrupted, "runs a signal kept from running"));
    a->Visit(FASSMC_FIELD(samples, "plants drawn"));
  }
};

// validate's metrics.json: which model each controller used, every run on
// every validation scenario, the Monte Carlo and what produced them.
struct ValidationMetrics {
  std::map<std::string, std::string> models;
  std::map<std::string, std::map<std::string, ControllerRunRecord>> scenarios;
  std::optional<std::map<std::string, MonteCarloRecord>> monte_carlo;
  std::optional<MonteCarloOptions> monte_carlo_settings;
  std::string robot;
  std::string integrator;
  Provenance build;
  bool interrupted = false;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(models, "each controller's model: its gain set's, or the scenario's robot"));
    a->Visit(FASSMC_FIELD(scenarios, "each validation scenario's runs, by controller"));
    a->Visit(FASSMC_FIELD(monte_carlo, "each controller over the perturbed plants (absent with no plants)"));
    a->Visit(FASSMC_FIELD(monte_carlo_settings, "how the plants were drawn"));
    a->Visit(FASSMC_FIELD(robot, "the mechanism"));
    a->Visit(FASSMC_FIELD(integrator, "the integrator of every run (cvode)"));
    build.Serialize(a);
    a->Visit(FASSMC_FIELD(interrupted, "a signal stopped the validation before every run was done"));
  }
};

// ------------------------------------------------------------- gain sets
// The file a tuning job writes and simulate, compare and validate read
// (docs/tuning.md, section "The tuning file"): one declaration, read, written
// and described (fassmc schema gain-set) from it.

// The robot a gain set is for: its mechanism and joint count.
struct GainSetRobot {
  std::string type;
  int num_joints = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(type, "the mechanism the gains are for").Required());
    a->Visit(FASSMC_FIELD(num_joints, "joints of the robot the gains are for")
                 .Within(1, 64, false, false, "a number of joints from 1 to 64").Required());
  }
};

// One tunable of the search: its bounds and its value at the start and the end.
struct TunedValue {
  std::string name;
  double start = 0.0, end = 0.0, lower = 0.0, upper = 0.0;
  bool log_space = true;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "the tunable (Lambda[0], eta, centers[1][3], ...)"));
    a->Visit(FASSMC_FIELD(start, "its value at the start of the search"));
    a->Visit(FASSMC_FIELD(end, "its tuned value"));
    a->Visit(FASSMC_FIELD(lower, "its lower bound"));
    a->Visit(FASSMC_FIELD(upper, "its upper bound"));
    a->Visit(FASSMC_FIELD(log_space, "searched as log(value)"));
  }
};

// Which bound a tunable ended on.
enum class BoundSide { kLower, kUpper };
template <>
struct EnumTable<BoundSide> {
  static constexpr const char* kNoun = "bound";
  static constexpr std::array<std::pair<BoundSide, const char*>, 2> kEntries{
      {{BoundSide::kLower, "lower"}, {BoundSide::kUpper, "upper"}}};
};

// A tunable whose tuned value ended on a bound of the search (within a
// relative 1e-9, in the search's coordinates): the bound, not the cost,
// stopped it there (docs/tuning.md, section "Tunables on their bounds").
struct OnBound {
  std::string name;
  BoundSide bound = BoundSide::kLower;
  double value = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "the tunable"));
    a->Visit(FASSMC_FIELD(bound, "the bound it ended on: lower or upper"));
    a->Visit(FASSMC_FIELD(value, "its tuned value (the bound's)"));
  }
};

// One scenario of the cost: its cost and metrics at the start and the end
// (the metrics and status of simulate's metrics.json).
struct ScenarioOutcome {
  std::string name;
  double cost_before = 0.0, cost_after = 0.0;
  RunOutcome metrics_before, metrics_after;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "the scenario"));
    a->Visit(FASSMC_FIELD(cost_before, "its cost J_s at the starting gains"));
    a->Visit(FASSMC_FIELD(cost_after, "its cost J_s at the tuned gains"));
    a->Visit(FASSMC_FIELD(metrics_before, "its metrics at the starting gains (as in metrics.json)"));
    a->Visit(FASSMC_FIELD(metrics_after, "its metrics at the tuned gains"));
  }
};

// A moment of the search: an evaluation and when it finished.
struct SearchMoment {
  double evaluation = 0.0;
  double wall_time_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(evaluation, "the evaluation's number, from 1"));
    a->Visit(FASSMC_FIELD(wall_time_s, "when it finished, from the start of the search [s]"));
  }
};

// An improvement of the search: when, and the best cost from then on.
struct HistoryPoint : SearchMoment {
  double best_cost = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    SearchMoment::Serialize(a);
    a->Visit(FASSMC_FIELD(best_cost, "the best cost so far"));
  }
};

// A declaration with some of its fields left out (an archive that passes on
// every other field to `a`).
template <class Archive>
struct WithoutFields {
  Archive* a;
  std::vector<const void*> left_out;
  template <typename V>
  void Visit(const Field<V>& f) {
    if (std::find(left_out.begin(), left_out.end(), f.value) == left_out.end()) a->Visit(f);
  }
  template <typename F>
  void Group(const char* name, const char* doc, F&& body) {
    a->Group(name, doc, body);
  }
};

// The cost a gain set was tuned for: tuning.cost but its smoothing, its
// temperature and its failure cost, which shape the search only.
struct GainSetCost {
  tuning::CostOptions options;

  template <class Archive>
  void Serialize(Archive* a) {
    WithoutFields<Archive> shown{a, {&options.chattering_smoothing, &options.temperature, &options.failure_cost}};
    options.Serialize(&shown);
  }
};

// Which of several searches a gain set is: its start, and how many there were.
struct StartOf {
  std::optional<int> start, starts;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(start, "the start the gains come from (the best by cost)"));
    a->Visit(FASSMC_FIELD(starts, "the starts of the job"));
  }
};

// The weights a study may sweep (StudySweep::SweptWeights).
const std::vector<std::string>& SweptWeightNames();

// The point of a study a gain set is (written by study).
struct StudyPoint {
  std::string study_sha256, point, budget;
  std::map<std::string, double> swept;  // the swept weight: its value at the point
  StartOf of;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(study_sha256, "SHA-256 of the study file"));
    a->Visit(FASSMC_FIELD(point, "the point's name"));
    a->Visit(FASSMC_FIELD(budget, "the point's budget"));
    a->Visit(FASSMC_FIELD(swept, "the swept weight's value at the point").InlineMap().OneOf(SweptWeightNames(), "weight"));
    of.Serialize(a);
  }
};

// Where a gain set comes from.
struct GainSetProvenance {
  std::string config, config_sha256, fassmc_version, git_commit;
  unsigned seed = 1;
  std::string robot_file;
  std::string gradient;
  std::optional<double> gradient_cost_evaluations;
  std::string resumed_from;
  std::optional<int> replayed_evaluations;
  StartOf best;
  std::optional<int> starts_finished;
  std::optional<StudyPoint> study;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(config, "the tuning file"));
    a->Visit(FASSMC_FIELD(config_sha256, "its SHA-256"));
    a->Visit(FASSMC_FIELD(fassmc_version, "the version of fassmc that tuned"));
    a->Visit(FASSMC_FIELD(git_commit, "its commit"));
    a->Visit(FASSMC_FIELD(seed, "tuning.seed"));
    a->Visit(FASSMC_FIELD(robot_file, "--robot, when it replaced the file's robot"));
    a->Visit(FASSMC_FIELD(gradient, "how gradients were had: adjoint, forward, central, or none"));
    a->Visit(FASSMC_FIELD(gradient_cost_evaluations, "one gradient's time over one cost evaluation's, as measured"));
    a->Visit(FASSMC_FIELD(resumed_from, "the checkpoint a resumed tune continued"));
    a->Visit(FASSMC_FIELD(replayed_evaluations, "evaluations answered from that checkpoint"));
    best.Serialize(a);
    a->Visit(FASSMC_FIELD(starts_finished, "the starts that finished (fewer when interrupted)"));
    a->Visit(FASSMC_FIELD(study, "the study point the gains are"));
  }
};

// How one search of several ended.
struct StartOutcome {
  std::optional<int> start;  // absent in a study's job result, which knows its start
  double cost = 0.0;
  int evaluations = 0;
  std::string stop_reason;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(start, "the start's number (0: from the controller's gains)"));
    a->Visit(FASSMC_FIELD(cost, "the best cost it found"));
    a->Visit(FASSMC_FIELD(evaluations, "its evaluations"));
    a->Visit(FASSMC_FIELD(stop_reason, "why it stopped"));
  }
};

// The gain set: the tuned controller, the robot and model it was tuned on,
// costs and metrics before and after, the search's history and provenance.
// Only fassmc_gain_set, robot and controller are needed to run it.
struct GainSetFile {
  int fassmc_gain_set = 1;
  GainSetRobot robot;
  std::optional<RobotParams<double>> model;
  ControllerOptions controller;
  double cost_start = 0.0, cost_end = 0.0;
  std::vector<ScenarioOutcome> scenarios;
  std::vector<TunedValue> tunables;
  std::vector<OnBound> on_bounds;
  std::string algorithm, local_algorithm, gradient;
  int evaluations = 0;
  double wall_time_s = 0.0;
  std::string stop_reason;
  std::optional<SearchMoment> within_1pct_of_best;
  std::vector<HistoryPoint> history;
  std::string last_failed_run;
  GainSetCost cost;
  GainSetProvenance provenance;
  std::vector<StartOutcome> starts;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_gain_set, "format version").Within(1, 1, false, false, "1").Required());
    a->Visit(FASSMC_FIELD(robot, "the robot the gains are for").Required());
    a->Visit(FASSMC_FIELD(model, "the full robot the controller was tuned on: the model it runs on when loaded"));
    a->Visit(FASSMC_FIELD(controller, "the tuned controller").Required());
    a->Visit(FASSMC_FIELD(cost_start, "the cost at the starting gains"));
    a->Visit(FASSMC_FIELD(cost_end, "the cost at the tuned gains"));
    a->Visit(FASSMC_FIELD(scenarios, "per scenario of the cost: costs and metrics before and after"));
    a->Visit(FASSMC_FIELD(tunables, "the tunables: bounds, start and end"));
    a->Visit(FASSMC_FIELD(on_bounds, "the tunables that ended on a bound; absent when none did"));
    a->Visit(FASSMC_FIELD(algorithm, "the NLopt algorithm"));
    a->Visit(FASSMC_FIELD(local_algorithm, "G_MLSL_LDS's local algorithm"));
    a->Visit(FASSMC_FIELD(gradient, "how gradients were had: adjoint, forward, central, or none"));
    a->Visit(FASSMC_FIELD(evaluations, "the search's evaluations"));
    a->Visit(FASSMC_FIELD(wall_time_s, "the search's wall time [s]"));
    a->Visit(FASSMC_FIELD(stop_reason, "why the search stopped"));
    a->Visit(FASSMC_FIELD(within_1pct_of_best, "when the search first came within 1 % of its best cost"));
    a->Visit(FASSMC_FIELD(history, "every improvement of the best cost"));
    a->Visit(FASSMC_FIELD(last_failed_run, "why the last failed run failed, when one did"));
    a->Visit(FASSMC_FIELD(cost, "the cost the gains were tuned for"));
    a->Visit(FASSMC_FIELD(provenance, "where the gains come from"));
    a->Visit(FASSMC_FIELD(starts, "every start of a multistart tune (tuning.starts > 1)"));
  }
};

// A gain set as simulate, compare and validate use it: the controller it
// holds, the robot it is for and, when it has `model`, the full robot the
// controller was tuned on (its model).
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
  std::vector<ScenarioOutcome> scenarios;
  std::vector<OnBound> on_bounds;
  std::string last_failed_run;
};

// The gain set a tuning job writes: the tuned controller, the robot and
// model, costs, the search's history and provenance.
GainSetFile MakeGainSet(const TuningJob& job, const TuneOutcome& outcome);

// One search of several (tune's tuning.starts, a study point's starts), as
// a job's result: how it ended, the tunables' values and the gain set.
struct TuningStart : StartOutcome {
  std::vector<double> values;
  GainSetFile gain_set;

  template <class Archive>
  void Serialize(Archive* a) {
    StartOutcome::Serialize(a);
    a->Visit(FASSMC_FIELD(values, "the tunables' tuned values, in the search's order"));
    a->Visit(FASSMC_FIELD(gain_set, "the start's gain set").Required());
  }
};

// A job's result read back (a study's record); ConfigError naming `file`
// and the key under `path` otherwise.
TuningStart ReadTuningStart(const nlohmann::json& j, const std::string& file, const std::string& path);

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

// What identifies a tuning job in its checkpoints: the digests of its files.
struct JobDigests {
  std::string config_sha256, robot_sha256;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(config_sha256, "SHA-256 of the tuning file").Required());
    a->Visit(FASSMC_FIELD(robot_sha256, "SHA-256 of the --robot file; empty without one"));
  }
};

// One search's checkpoint (OUT.checkpoint.json; fassmc schema tune-checkpoint).
struct TuneCheckpoint {
  int fassmc_tune_checkpoint = 1;
  JobDigests digests;
  std::string algorithm;
  std::vector<std::string> tunables;
  std::vector<CheckpointEvaluation> evaluations;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_tune_checkpoint, "format version").Within(1, 1, false, false, "1").Required());
    digests.Serialize(a);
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

// One line of `tune --progress` (JSON lines, one per evaluation; fassmc
// schema tune-progress).
struct TuneProgressLine {
  int evaluation = 0;
  double cost = 0.0, best_cost = 0.0, elapsed_s = 0.0;
  bool replayed = false;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(evaluation, "the evaluation's number, from 1"));
    a->Visit(FASSMC_FIELD(cost, "its cost"));
    a->Visit(FASSMC_FIELD(best_cost, "the best cost so far"));
    a->Visit(FASSMC_FIELD(elapsed_s, "when it finished, from the start of the search [s]"));
    a->Visit(FASSMC_FIELD(replayed, "answered from the --resume checkpoint, without running"));
  }
};

// A multistart's checkpoint (tuning.starts > 1; fassmc schema
// tune-starts-checkpoint): the starts that finished, each with its gain set.
struct TuneStartsCheckpoint {
  int fassmc_tune_starts = 1;
  JobDigests digests;
  int starts = 0;
  std::vector<TuningStart> finished;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_tune_starts, "format version").Within(1, 1, false, false, "1").Required());
    digests.Serialize(a);
    a->Visit(FASSMC_FIELD(starts, "the job's starts"));
    a->Visit(FASSMC_FIELD(finished, "the starts that finished, each with its number and gain set"));
  }
};

// Reads a multistart's checkpoint and checks it is one of `expected`'s job
// with `starts` starts; ConfigError naming the file and key otherwise.
TuneStartsCheckpoint ReadStartsCheckpoint(const std::string& path, const TuneCheckpoint& expected, int starts);

// ------------------------------------------------------------- gradcheck
// What `gradcheck --out` writes (fassmc schema gradcheck; docs/tuning.md,
// section "Gradients").

// One tunable's derivative by each method.
struct GradcheckRow {
  std::string name;
  double ad = 0.0, forward = 0.0, fd = 0.0, rel_error = 0.0, rel_error_forward = 0.0, abs_error = 0.0;
  bool log_space = true;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "the tunable"));
    a->Visit(FASSMC_FIELD(ad, "dJ/dx by tuning.gradient's method"));
    a->Visit(FASSMC_FIELD(forward, "dJ/dx by forward mode (Jets)"));
    a->Visit(FASSMC_FIELD(fd, "dJ/dx by central differences"));
    a->Visit(FASSMC_FIELD(rel_error, "ad against fd, relative (0 under an absolute difference of 1e-9)"));
    a->Visit(FASSMC_FIELD(rel_error_forward, "ad against forward, relative"));
    a->Visit(FASSMC_FIELD(abs_error, "|ad - fd|"));
    a->Visit(FASSMC_FIELD(log_space, "x is log(value)"));
  }
};

// What each method took on one thread [s].
struct GradcheckTiming {
  int threads = 1;
  double cost_s = 0.0, gradient_s = 0.0, forward_s = 0.0, fd_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(threads, "threads of the timings"));
    a->Visit(FASSMC_FIELD(cost_s, "one cost evaluation [s]"));
    a->Visit(FASSMC_FIELD(gradient_s, "one gradient by tuning.gradient's method [s]"));
    a->Visit(FASSMC_FIELD(forward_s, "one gradient by forward mode [s]"));
    a->Visit(FASSMC_FIELD(fd_s, "the central differences [s]"));
  }
};

// What the adjoint kept (tuning::AdjointStats).
struct AdjointMemory {
  int samples = 0;
  double bytes_per_sample = 0.0, stored_bytes = 0.0;
  int segments = 1;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(samples, "control samples of the run"));
    a->Visit(FASSMC_FIELD(bytes_per_sample, "bytes kept per sample"));
    a->Visit(FASSMC_FIELD(stored_bytes, "what was kept at most [bytes]"));
    a->Visit(FASSMC_FIELD(segments, "1: every sample kept; more: checkpointed"));
  }
};

struct GradcheckReport {
  double cost = 0.0;
  tuning::GradientMethod gradient = tuning::GradientMethod::kAdjoint;
  std::vector<GradcheckRow> tunables;
  double max_rel_error = 0.0, max_rel_error_forward = 0.0, fd_step = 0.0, gradient_time_s = 0.0;
  GradcheckTiming timing;
  std::optional<AdjointMemory> adjoint_memory;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(cost, "the cost at the starting gains"));
    a->Visit(FASSMC_FIELD(gradient, "tuning.gradient: the method of `ad`"));
    a->Visit(FASSMC_FIELD(tunables, "per tunable: the derivative by each method"));
    a->Visit(FASSMC_FIELD(max_rel_error, "the largest rel_error"));
    a->Visit(FASSMC_FIELD(max_rel_error_forward, "the largest rel_error_forward"));
    a->Visit(FASSMC_FIELD(fd_step, "tuning.fd_step"));
    a->Visit(FASSMC_FIELD(gradient_time_s, "one gradient by tuning.gradient's method [s]"));
    a->Visit(FASSMC_FIELD(timing, "each method's time on one thread"));
    a->Visit(FASSMC_FIELD(adjoint_memory, "what the adjoint kept (gradient adjoint)"));
  }
};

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
