#include "io/tuning_config.h"

#include <fstream>
#include <sstream>

namespace fassmc {

TuningJob ReadTuningJob(const std::string& path, const std::string& robot_file) {
  TuningJob job;
  job.file = path;
  job.robot_file = robot_file;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(path + ": cannot open the file");
    std::stringstream ss;
    ss << in.rdbuf();
    job.config_text = ss.str();
  }
  nlohmann::json all;
  try {
    all = nlohmann::json::parse(job.config_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!all.is_object()) throw ConfigError(path + ": expected a JSON object");
  if (!all.contains("tuning")) throw ConfigError(path + ": tuning: expected the tuning settings (tunables, cost, algorithm, ...)");
  // --robot: before the base and the scenarios (their plants) are derived from it.
  ReplaceRobot(robot_file, path, &all);
  nlohmann::json base_json = all;
  base_json.erase("tuning");
  job.base = ReadScenarioJson(base_json, path);
  if (!job.base.has_controller) throw ConfigError(path + ": controller: expected the controller to tune, with its starting gains");
  const ControllerOptions& c = job.base.controller;

  JsonObject t(all.at("tuning"), path, "tuning");
  // Tunables and their bounds.
  if (t.Has("tunables")) {
    t.Accept("tunables");
    const auto& v = t.json().at("tunables");
    if (!v.is_array()) t.Fail("tunables", "expected an array of names");
    for (const auto& name : v) {
      if (!name.is_string()) t.Fail("tunables", "expected an array of names, got " + JsonTypeName(name));
      job.groups.push_back(name.get<std::string>());
    }
  } else {
    job.groups = tuning::DefaultTunableGroups(c.type);
  }
  JsonObject b = t.Object("bounds");
  for (auto it = b.json().begin(); it != b.json().end(); ++it) {
    const std::vector<double> lu = b.Numbers(it.key(), {}, 0);
    if (lu.size() != 2) b.Fail(it.key(), "expected [lower, upper]");
    job.bounds.push_back({it.key(), lu[0], lu[1]});
  }
  CheckUnder(t, [&] { tuning::MakeTunables(c, job.groups, job.bounds); });

  // The cost.
  JsonObject co = t.Object("cost");
  job.cost.error = co.String("error", job.cost.error);
  job.cost.weight_error = co.Number("weight_error", job.cost.weight_error);
  job.cost.time_weight = co.Number("time_weight", job.cost.time_weight);
  job.cost.weight_energy = co.Number("weight_energy", job.cost.weight_energy);
  job.cost.weight_chattering = co.Number("weight_chattering", job.cost.weight_chattering);
  job.cost.chattering_smoothing = co.Number("chattering_smoothing", job.cost.chattering_smoothing);
  job.cost.aggregate = co.String("aggregate", job.cost.aggregate);
  job.cost.temperature = co.Number("temperature", job.cost.temperature);
  job.cost.failure_cost = co.Number("failure_cost", job.cost.failure_cost);
  co.Finish();
  CheckUnder(t, [&] { job.cost.Validate(); });

  // The search.
  job.search.algorithm = t.String("algorithm", c.type == "smc" || c.type == "sync_smc" ? "LN_BOBYQA" : job.search.algorithm);
  job.search.local_algorithm = t.String("local_algorithm", job.search.local_algorithm);
  job.search.maxeval = t.Integer("maxeval", job.search.maxeval);
  job.search.maxtime = t.Number("maxtime", job.search.maxtime);
  job.search.ftol_rel = t.Number("ftol_rel", job.search.ftol_rel);
  job.search.xtol_rel = t.Number("xtol_rel", job.search.xtol_rel);
  const int seed = t.Integer("seed", 1);
  if (seed < 0) t.Fail("seed", "expected a non-negative integer");
  job.search.seed = static_cast<unsigned>(seed);
  job.fd_step = t.Number("fd_step", job.fd_step);
  if (!(job.fd_step > 0 && job.fd_step < 1)) t.Fail("fd_step", "expected a step in (0, 1)");
  CheckUnder(t, [&] { job.search.Validate(); });
  if (job.search.NeedsGradient() && (c.type == "smc" || c.type == "sync_smc")) {
    t.Fail("algorithm", job.search.algorithm + " needs gradients, and " + c.type +
                            "'s sign() has none: choose a derivative-free algorithm (LN_BOBYQA, LN_SBPLX, "
                            "LN_NELDERMEAD) or a global one");
  }

  // Scenarios: each replaces the base's plant, trajectory or sim.
  const std::vector<JsonObject> entries = t.Objects("scenarios");
  if (entries.empty()) {
    job.scenarios.push_back({"nominal", MakePlantParams(job.base.robot, job.base.plant), job.base.plant,
                             job.base.trajectory, job.base.sim});
  }
  for (size_t k = 0; k < entries.size(); ++k) {
    std::string name;
    const Scenario s = ReadScenarioVariant(base_json, entries[k], path, "scenario" + std::to_string(k + 1), &name);
    job.scenarios.push_back({name, MakePlantParams(s.robot, s.plant), s.plant, s.trajectory, s.sim});
  }
  t.Finish();
  return job;
}

GainSet ReadGainSet(const std::string& path, const Scenario& scenario) {
  GainSet g;
  g.file = path;
  g.json = ReadJsonFile(path);
  JsonObject top(g.json, path, "");
  if (!top.Has("fassmc_gain_set")) top.Fail("fassmc_gain_set", "missing: not a gain set written by fassmc tune");
  JsonObject robot = top.Object("robot");
  g.robot_type = robot.String("type", "");
  g.num_joints = robot.Integer("num_joints", 0);
  if (g.robot_type != scenario.robot.type) {
    robot.Fail("type", "the gains are for a " + g.robot_type + ", the scenario's robot is a " + scenario.robot.type);
  }
  if (g.num_joints != scenario.robot.num_chains()) {
    robot.Fail("num_joints", "the gains are for " + std::to_string(g.num_joints) + " joints, the robot has " +
                                 std::to_string(scenario.robot.num_chains()));
  }
  if (!top.Has("controller")) top.Fail("controller", "missing");
  g.controller = ReadControllerObject(top.Object("controller"), g.num_joints);
  // The robot the controller was tuned on: the same mechanism and joints.
  if (top.Has("model")) {
    JsonObject model = top.Object("model");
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

ControllerSetup MakeControllerSetup(const Scenario& sc, const ControllerOptions& controller, const GainSet* gains) {
  if (gains && gains->has_model) return {controller.type, controller, gains->model, gains->file};
  return {controller.type, controller, sc.robot, kScenarioRobot};
}

}  // namespace fassmc
