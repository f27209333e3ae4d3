#include "io/tuning_config.h"

#include "common/version.h"
#include "io/config_file.h"
#include "io/files.h"
#include "io/sha256.h"

namespace fassmc {
namespace {

// The scenarios of a tuning or validation section: the base when none is
// given, else each variant on the base; errors name `at`[k].
// A name is also a folder of validate's output: it must be one, and unique.
std::vector<std::pair<std::string, Scenario>> Variants(const Scenario& base, const std::vector<ScenarioVariant>& given,
                                                       const std::string& file, const std::string& at) {
  std::vector<std::pair<std::string, Scenario>> out;
  if (given.empty()) out.emplace_back("nominal", base);
  for (size_t k = 0; k < given.size(); ++k) {
    const std::string where = at + ".scenarios[" + std::to_string(k) + "]";
    const std::string name = given[k].name.empty() ? "scenario" + std::to_string(k + 1) : given[k].name;
    const std::string why = FolderNameProblem(name);
    if (!why.empty()) throw ConfigError(file, where + ".name", why);
    for (const auto& [other, s] : out) {
      if (other == name) throw ConfigError(file, where + ".name", "\"" + name + "\" names an earlier scenario too; names must differ");
    }
    out.emplace_back(name, ApplyVariant(base, given[k].sections, where));
  }
  return out;
}

}  // namespace

TuningJob ReadTuningJob(const std::string& path, const std::string& robot_file) {
  return ReadTuningJob(ReadConfigFile(path), robot_file);
}

TuningJob ReadTuningJob(const JsonFile& file, const std::string& robot_file) {
  const std::string& path = file.path;
  if (!file.json.is_object()) throw ConfigError(path, "", "expected a JSON object");
  if (!file.json.contains("tuning")) throw ConfigError(path, "tuning", "expected the tuning settings (tunables, cost, algorithm, ...)");
  const std::optional<RobotOverride> robot = ReadRobotOverride(robot_file);
  TuningJob job;
  job.file = path;
  job.config_text = file.text;
  job.robot_file = robot_file;
  job.base = ReadScenario(file, robot ? &*robot : nullptr);
  if (!job.base.has_controller) throw ConfigError(path, "controller", "expected the controller to tune, with its starting gains");
  const ControllerOptions& c = job.base.controller;
  if (c.type == ControllerKind::kComputedTorque) {
    throw ConfigError(path, "controller.type", "computed_torque has no tunable gains (tune smc, smc_bl, sync_smc or fassmc)");
  }

  JsonReader t(file.json.at("tuning"), path, "tuning");
  TuningSection section;
  if (!HasGainGradient(c.type)) section.search.algorithm = "LN_BOBYQA";
  ReadFields(t, &section);
  t.Checked("", [&] {
    CheckFields(&section, FieldContext{});
    section.search.Validate();
  });
  job.groups = section.tunables.empty() ? tuning::DefaultTunableGroups(c.name()) : section.tunables;
  for (const auto& [group, lu] : section.bounds) job.bounds.push_back({group, lu.first, lu.second});
  t.Checked("", [&] { tuning::MakeTunables(c, job.groups, job.bounds); });
  if (section.search.NeedsGradient() && !HasGainGradient(c.type)) {
    t.Fail("algorithm", section.search.algorithm + " needs gradients, and " + c.name() +
                            "'s sign() has none: choose a derivative-free algorithm (LN_BOBYQA, LN_SBPLX, "
                            "LN_NELDERMEAD) or a global one");
  }
  job.cost = section.cost;
  job.search = section.search;
  job.starts = section.starts;
  job.gradient.method = section.gradient;
  job.gradient.max_memory_mb = section.max_memory_mb;
  job.gradient.fd_step = section.fd_step;
  for (const auto& [name, s] : Variants(job.base, section.scenarios, path, "tuning")) {
    job.scenarios.push_back({name, MakePlantParams(s.robot, s.plant), s.plant, s.trajectory, s.sim});
  }
  return job;
}

ValidationJob ReadValidationJob(const std::string& path, const std::string& robot_file) {
  return ReadValidationJob(ReadConfigFile(path), robot_file);
}

ValidationJob ReadValidationJob(const JsonFile& file, const std::string& robot_file) {
  const std::string& path = file.path;
  if (!file.json.is_object()) throw ConfigError(path, "", "expected a JSON object");
  const std::optional<RobotOverride> robot = ReadRobotOverride(robot_file);
  ValidationJob job;
  job.base = ReadScenario(file, robot ? &*robot : nullptr, /*controllers=*/false);
  JsonReader v(file.json.value("validation", nlohmann::json::object()), path, "validation");
  ValidationSection section;
  ReadFields(v, &section);
  v.Checked("", [&] { CheckFields(&section, FieldContext{}); });
  job.scenarios = Variants(job.base, section.scenarios, path, "validation");
  // CVODE for every run: the reference integrator, not the tuning one.
  for (auto& [name, s] : job.scenarios) s.sim.integrator = IntegratorType::kCvode;
  job.monte_carlo = section.monte_carlo;
  return job;
}

GainSet ReadGainSet(const std::string& path, const Scenario& scenario) {
  const JsonFile file = ReadJsonFile(path);
  JsonReader top(file.json, path, "");
  if (!top.Has("fassmc_gain_set")) top.Fail("fassmc_gain_set", "missing: not a gain set written by fassmc tune");
  GainSet g;
  g.file = path;
  JsonReader robot = top.Child("robot");
  robot.Visit(MakeField("type", &g.robot_type, ""));
  robot.Visit(MakeField("num_joints", &g.num_joints, ""));
  if (g.robot_type != scenario.robot.type) {
    robot.Fail("type", "the gains are for a " + g.robot_type + ", the scenario's robot is a " + scenario.robot.type);
  }
  if (g.num_joints != scenario.robot.num_chains()) {
    robot.Fail("num_joints", "the gains are for " + std::to_string(g.num_joints) + " joints, the robot has " +
                                 std::to_string(scenario.robot.num_chains()));
  }
  if (!top.Has("controller")) top.Fail("controller", "missing");
  g.controller = ReadController(top.Child("controller"), g.num_joints);
  // The robot the controller was tuned on: the same mechanism and joints.
  if (top.Has("model")) {
    JsonReader model = top.Child("model");
    g.model = ReadRobot(model);
    g.has_model = true;
    if (g.model.type != scenario.robot.type) {
      model.Fail("type", "the gains' model is a " + g.model.type + ", the scenario's robot is a " + scenario.robot.type);
    }
    if (g.model.num_chains() != scenario.robot.num_chains()) {
      model.Fail("", "the gains' model has " + std::to_string(g.model.num_chains()) + " joints, the robot has " +
                         std::to_string(scenario.robot.num_chains()));
    }
  }
  return g;
}

nlohmann::json GainSetToJson(const TuningJob& job, const TuneOutcome& o) {
  const tuning::SearchResult& r = o.search;
  nlohmann::json g;
  g["fassmc_gain_set"] = 1;
  g["robot"] = {{"type", job.base.robot.type}, {"num_joints", job.base.robot.num_chains()}};
  // The full robot the controller was tuned on: the model it runs on when loaded.
  g["model"] = WriteFields(job.base.robot);
  g["controller"] = WriteFields(o.tuned);
  g["cost_start"] = r.cost_start;
  g["cost_end"] = r.cost_best;
  g["scenarios"] = o.scenarios;
  nlohmann::json tj = nlohmann::json::array();
  for (size_t k = 0; k < o.tunables.size(); ++k) {
    const tuning::Tunable& t = o.tunables[k];
    tj.push_back({{"name", t.name}, {"start", t.value}, {"end", o.best[k]}, {"lower", t.lower}, {"upper", t.upper},
                  {"log_space", t.log_space}});
  }
  g["tunables"] = tj;
  g["algorithm"] = job.search.algorithm;
  if (job.search.algorithm == "G_MLSL_LDS") g["local_algorithm"] = job.search.local_algorithm;
  g["gradient"] = o.gradient ? EnumName(job.gradient.method) : "none";
  g["evaluations"] = r.evaluations;
  g["wall_time_s"] = r.wall_time;
  g["stop_reason"] = tuning::SearchStopName(r.stop_reason);
  // When the search first came within 1 % of the best cost it found.
  for (const auto& h : r.history) {
    if (h[2] <= r.cost_best * 1.01) {
      g["within_1pct_of_best"] = {{"evaluation", h[0]}, {"wall_time_s", h[1]}};
      break;
    }
  }
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& h : r.history) hist.push_back({{"evaluation", h[0]}, {"wall_time_s", h[1]}, {"best_cost", h[2]}});
  g["history"] = hist;
  if (!o.last_failed_run.empty()) g["last_failed_run"] = o.last_failed_run;
  const nlohmann::json cost = WriteFields(job.cost);
  for (const char* key : {"error", "weight_error", "time_weight", "weight_energy", "weight_chattering", "aggregate"}) {
    g["cost"][key] = cost.at(key);
  }
  g["provenance"] = {{"config", job.file}, {"config_sha256", Sha256Hex(job.config_text)},
                     {"fassmc_version", kVersion}, {"git_commit", kGitCommit}, {"seed", job.search.seed}};
  if (!job.robot_file.empty()) g["provenance"]["robot_file"] = job.robot_file;
  // How the gradients were had, and what one cost, in cost evaluations (both timed in the search).
  g["provenance"]["gradient"] = o.gradient ? EnumName(job.gradient.method) : "none";
  if (o.gradient) g["provenance"]["gradient_cost_evaluations"] = o.gradient_cost_evaluations;
  return g;
}

TuneCheckpoint NewCheckpoint(const TuningJob& job, const std::vector<tuning::Tunable>& tunables) {
  TuneCheckpoint c;
  c.config_sha256 = Sha256Hex(job.config_text);
  if (!job.robot_file.empty()) c.robot_sha256 = Sha256Hex(ReadJsonFile(job.robot_file).text);
  c.algorithm = job.search.algorithm == "G_MLSL_LDS" ? "G_MLSL_LDS/" + job.search.local_algorithm : job.search.algorithm;
  for (const tuning::Tunable& t : tunables) c.tunables.push_back(t.name);
  return c;
}

void CheckCheckpointDigests(const JsonReader& top, const std::string& config_sha256, const std::string& robot_sha256,
                            const TuneCheckpoint& expected) {
  if (config_sha256 != expected.config_sha256) {
    top.Fail("config_sha256", "the checkpoint is of another tuning file (or the file changed since)");
  }
  if (robot_sha256 != expected.robot_sha256) {
    top.Fail("robot_sha256", "the checkpoint was written with another --robot (or none)");
  }
}

tuning::SearchReplay ReadCheckpoint(const std::string& path, const TuneCheckpoint& expected) {
  const JsonFile file = ReadJsonFile(path);
  JsonReader top(file.json, path, "");
  if (!file.json.is_object() || !top.Has("fassmc_tune_checkpoint")) {
    top.Fail("fassmc_tune_checkpoint", "missing: not a checkpoint written by fassmc tune");
  }
  TuneCheckpoint c;
  ReadFields(top, &c);
  CheckCheckpointDigests(top, c.config_sha256, c.robot_sha256, expected);
  if (c.algorithm != expected.algorithm) top.Fail("algorithm", "the checkpoint's is " + c.algorithm + ", the job's " + expected.algorithm);
  if (c.tunables != expected.tunables) top.Fail("tunables", "the checkpoint's tunables are not the job's");
  tuning::SearchReplay replay;
  const size_t n = expected.tunables.size();
  for (size_t k = 0; k < c.evaluations.size(); ++k) {
    const CheckpointEvaluation& e = c.evaluations[k];
    const std::string at = "evaluations[" + std::to_string(k) + "]";
    if (e.x.size() != n) top.Fail(at + ".x", "expected " + std::to_string(n) + " numbers, one per tunable");
    if (!e.gradient.empty() && e.gradient.size() != n) top.Fail(at + ".gradient", "expected " + std::to_string(n) + " numbers");
    replay.evaluations.push_back({e.x, e.cost, e.gradient, e.elapsed_s});
  }
  return replay;
}

ControllerSetup MakeControllerSetup(const Scenario& sc, const ControllerOptions& controller, const GainSet* gains) {
  if (gains && gains->has_model) return {controller.name(), controller, gains->model, gains->file};
  return {controller.name(), controller, sc.robot, kScenarioRobot};
}

}  // namespace fassmc
