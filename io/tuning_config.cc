#include "io/tuning_config.h"

#include "common/version.h"
#include "io/config_file.h"
#include "io/files.h"
#include "io/scenario_keys.h"
#include "io/sha256.h"
#include "io/study_config.h"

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
  if (!file.json.contains(scenario_key::kTuning)) throw ConfigError(path, scenario_key::kTuning, "expected the tuning settings (tunables, cost, algorithm, ...)");
  const std::optional<RobotOverride> robot = ReadRobotOverride(robot_file);
  TuningJob job;
  job.file = path;
  job.config_text = file.text;
  job.robot_file = robot_file;
  job.base = ReadScenario(file, robot ? &*robot : nullptr);
  if (!job.base.has_controller) throw ConfigError(path, scenario_key::kController, "expected the controller to tune, with its starting gains");
  const ControllerOptions& c = job.base.controller;
  if (c.type == ControllerKind::kComputedTorque) {
    throw ConfigError(path, "controller.type", "computed_torque has no tunable gains (tune smc, smc_bl, sync_smc or fassmc)");
  }

  JsonReader t(file.json.at(scenario_key::kTuning), path, scenario_key::kTuning);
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
    t.Fail(FieldName(section, section.search.algorithm), section.search.algorithm + " needs gradients, and " + c.name() +
                            "'s sign() has none: choose a derivative-free algorithm (LN_BOBYQA, LN_SBPLX, "
                            "LN_NELDERMEAD) or a global one");
  }
  job.cost = section.cost;
  job.search = section.search;
  job.starts = section.starts;
  job.gradient.method = section.gradient;
  job.gradient.max_memory_mb = section.max_memory_mb;
  job.gradient.fd_step = section.fd_step;
  for (const auto& [name, s] : Variants(job.base, section.scenarios, path, scenario_key::kTuning)) {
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
  JsonReader v(file.json.value(scenario_key::kValidation, nlohmann::json::object()), path, scenario_key::kValidation);
  ValidationSection section;
  ReadFields(v, &section);
  v.Checked("", [&] { CheckFields(&section, FieldContext{}); });
  job.scenarios = Variants(job.base, section.scenarios, path, scenario_key::kValidation);
  // CVODE for every run: the reference integrator, not the tuning one.
  for (auto& [name, s] : job.scenarios) s.sim.integrator = IntegratorType::kCvode;
  job.monte_carlo = section.monte_carlo;
  return job;
}

const std::vector<std::string>& SweptWeightNames() { return StudySweep::SweptWeights(); }

namespace {

// A gain set's robot against the scenario's: the same mechanism and joint
// count; FieldError naming the key otherwise.
void CheckRobotFor(GainSetRobot* g, const RobotParams<double>& robot) {
  if (g->type != robot.type) {
    throw FieldError(FieldName(*g, g->type), "the gains are for a " + g->type + ", the scenario's robot is a " + robot.type);
  }
  if (g->num_joints != robot.num_chains()) {
    throw FieldError(FieldName(*g, g->num_joints), "the gains are for " + std::to_string(g->num_joints) +
                                                    " joints, the robot has " + std::to_string(robot.num_chains()));
  }
}

// The robot the controller was tuned on against the scenario's: the same
// mechanism and joints.
void CheckModelFor(RobotParams<double>* model, const RobotParams<double>& robot) {
  if (model->type != robot.type) {
    throw FieldError(FieldName(*model, model->type),
                     "the gains' model is a " + model->type + ", the scenario's robot is a " + robot.type);
  }
  if (model->num_chains() != robot.num_chains()) {
    throw FieldError("", "the gains' model has " + std::to_string(model->num_chains()) + " joints, the robot has " +
                             std::to_string(robot.num_chains()));
  }
}

// Reads gain sets and the files that hold them (a start's result, a
// multistart's checkpoint) as declared, but the controller through
// ReadController (fuzzy files, per-joint sizes) and the model through
// ReadRobot (the mechanism's defaults), as a scenario's are read; with
// `expected`, the robot and the model checked against it as soon as read.
class GainSetReader {
 public:
  explicit GainSetReader(JsonReader r, const RobotParams<double>* expected = nullptr)
      : r_(std::move(r)), expected_(expected) {}

  template <typename V>
  void Visit(const Field<V>& f) {
    if constexpr (std::is_same_v<V, ControllerOptions>) {
      Need(f);
      *f.value = ReadController(r_.Child(f.name), num_joints_);
    } else if constexpr (std::is_same_v<V, std::optional<RobotParams<double>>>) {
      if (r_.Has(f.name)) *f.value = ReadRobot(r_.Child(f.name));
      r_.Accept(f.name);
      if (expected_ && *f.value) r_.Checked(f.name, [&] { CheckModelFor(&**f.value, *expected_); });
    } else if constexpr (std::is_same_v<V, GainSetFile>) {
      Need(f);
      *f.value = ReadAll<GainSetFile>(r_.Child(f.name));
    } else if constexpr (std::is_same_v<V, std::vector<TuningStart>>) {
      r_.Accept(f.name);
      if (!r_.Has(f.name)) return;
      const nlohmann::json& all = r_.json().at(f.name);
      if (!all.is_array()) r_.Fail(f.name, "expected an array of objects, got " + JsonTypeName(all));
      f.value->clear();
      for (size_t i = 0; i < all.size(); ++i) {
        const std::string at = f.name + ("[" + std::to_string(i) + "]");
        if (!all[i].is_object()) r_.Fail(at, "expected an object, got " + JsonTypeName(all[i]));
        f.value->push_back(ReadAll<TuningStart>(JsonReader(all[i], r_.file(), r_.Where(at))));
      }
    } else {
      r_.Visit(f);
      if constexpr (std::is_same_v<V, GainSetRobot>) {
        num_joints_ = f.value->num_joints;
        if (expected_) r_.Checked(f.name, [&] { CheckRobotFor(f.value, *expected_); });
      }
    }
  }
  template <typename F>
  void Group(const char* name, const char* doc, F&& body) {
    r_.Group(name, doc, body);
  }

  // Every declared field of S from r, unknown keys rejected.
  template <typename S>
  static S ReadAll(JsonReader r, const RobotParams<double>* expected = nullptr) {
    GainSetReader reader(std::move(r), expected);
    S s;
    s.Serialize(&reader);
    reader.r_.Finish();
    return s;
  }

 private:
  template <typename V>
  void Need(const Field<V>& f) {
    if (f.required && !r_.Has(f.name)) r_.Fail(f.name, "missing: it has no default");
  }

  JsonReader r_;
  const RobotParams<double>* expected_;
  int num_joints_ = 0;
};

// A file's top level, with the format's marker field `marker` of `prototype`
// (fassmc_gain_set, fassmc_tune_checkpoint, fassmc_tune_starts) present.
template <typename S>
JsonReader MarkedTop(const JsonFile& file, S* prototype, const int* marker, const char* what) {
  JsonReader top(file.json, file.path, "");
  const std::string key = FieldName(*prototype, *marker);
  if (!file.json.is_object() || !top.Has(key)) top.Fail(key, std::string("missing: not ") + what);
  return top;
}

// The point at which the search first came within 1 % of the best cost it found.
std::optional<SearchMoment> WithinOnePercent(const tuning::SearchResult& r) {
  for (const auto& h : r.history) {
    if (h[2] <= r.cost_best * 1.01) return SearchMoment{h[0], h[1]};
  }
  return std::nullopt;
}

// The tuning file, the version that tuned and how the gradients were had.
GainSetProvenance MakeProvenance(const TuningJob& job, const TuneOutcome& o) {
  GainSetProvenance p;
  p.config = job.file;
  p.config_sha256 = Sha256Hex(job.config_text);
  p.fassmc_version = kVersion;
  p.git_commit = kGitCommit;
  p.seed = job.search.seed;
  p.robot_file = job.robot_file;
  // How the gradients were had, and what one cost, in cost evaluations (both timed in the search).
  p.gradient = o.gradient ? EnumName(job.gradient.method) : "none";
  if (o.gradient) p.gradient_cost_evaluations = o.gradient_cost_evaluations;
  return p;
}

}  // namespace

GainSet ReadGainSet(const std::string& path, const Scenario& scenario) {
  const JsonFile file = ReadJsonFile(path);
  GainSetFile g;
  const JsonReader top = MarkedTop(file, &g, &g.fassmc_gain_set, "a gain set written by fassmc tune");
  g = GainSetReader::ReadAll<GainSetFile>(top, &scenario.robot);
  GainSet out;
  out.file = path;
  out.robot_type = g.robot.type;
  out.num_joints = g.robot.num_joints;
  out.controller = g.controller;
  out.has_model = g.model.has_value();
  if (g.model) out.model = *g.model;
  return out;
}

GainSetFile MakeGainSet(const TuningJob& job, const TuneOutcome& o) {
  const tuning::SearchResult& r = o.search;
  GainSetFile g;
  g.robot = {job.base.robot.type, job.base.robot.num_chains()};
  // The full robot the controller was tuned on: the model it runs on when loaded.
  g.model = job.base.robot;
  g.controller = o.tuned;
  g.cost_start = r.cost_start;
  g.cost_end = r.cost_best;
  g.scenarios = o.scenarios;
  for (size_t k = 0; k < o.tunables.size(); ++k) {
    const tuning::Tunable& t = o.tunables[k];
    g.tunables.push_back({t.name, t.value, o.best[k], t.lower, t.upper, t.log_space});
  }
  g.on_bounds = o.on_bounds;
  g.algorithm = job.search.algorithm;
  if (job.search.algorithm == "G_MLSL_LDS") g.local_algorithm = job.search.local_algorithm;
  g.gradient = o.gradient ? EnumName(job.gradient.method) : "none";
  g.evaluations = r.evaluations;
  g.wall_time_s = r.wall_time;
  g.stop_reason = tuning::SearchStopName(r.stop_reason);
  g.within_1pct_of_best = WithinOnePercent(r);
  for (const auto& h : r.history) g.history.push_back(HistoryPoint{{h[0], h[1]}, h[2]});
  g.last_failed_run = o.last_failed_run;
  g.cost.options = job.cost;
  g.provenance = MakeProvenance(job, o);
  return g;
}

TuningStart ReadTuningStart(const nlohmann::json& j, const std::string& file, const std::string& path) {
  const JsonReader r(j, file, path);
  if (!j.is_object()) r.Fail("", "expected an object, got " + JsonTypeName(j));
  return GainSetReader::ReadAll<TuningStart>(r);
}

TuneCheckpoint NewCheckpoint(const TuningJob& job, const std::vector<tuning::Tunable>& tunables) {
  TuneCheckpoint c;
  c.digests.config_sha256 = Sha256Hex(job.config_text);
  if (!job.robot_file.empty()) c.digests.robot_sha256 = Sha256Hex(ReadJsonFile(job.robot_file).text);
  c.algorithm = job.search.algorithm == "G_MLSL_LDS" ? "G_MLSL_LDS/" + job.search.local_algorithm : job.search.algorithm;
  for (const tuning::Tunable& t : tunables) c.tunables.push_back(t.name);
  return c;
}

namespace {

// A checkpoint's digests against those of `expected`'s job (both kinds of
// checkpoint: one search's, and a multistart's); ConfigError naming the key.
void CheckDigests(const JsonReader& top, JobDigests read, const TuneCheckpoint& expected) {
  if (read.config_sha256 != expected.digests.config_sha256) {
    top.Fail(FieldName(read, read.config_sha256), "the checkpoint is of another tuning file (or the file changed since)");
  }
  if (read.robot_sha256 != expected.digests.robot_sha256) {
    top.Fail(FieldName(read, read.robot_sha256), "the checkpoint was written with another --robot (or none)");
  }
}

}  // namespace

tuning::SearchReplay ReadCheckpoint(const std::string& path, const TuneCheckpoint& expected) {
  const JsonFile file = ReadJsonFile(path);
  TuneCheckpoint c;
  const JsonReader top = MarkedTop(file, &c, &c.fassmc_tune_checkpoint, "a checkpoint written by fassmc tune");
  ReadFields(top, &c);
  CheckDigests(top, c.digests, expected);
  if (c.algorithm != expected.algorithm) {
    top.Fail(FieldName(c, c.algorithm), "the checkpoint's is " + c.algorithm + ", the job's " + expected.algorithm);
  }
  if (c.tunables != expected.tunables) top.Fail(FieldName(c, c.tunables), "the checkpoint's tunables are not the job's");
  tuning::SearchReplay replay;
  const size_t n = expected.tunables.size();
  const std::string list = FieldName(c, c.evaluations);
  for (size_t k = 0; k < c.evaluations.size(); ++k) {
    CheckpointEvaluation& e = c.evaluations[k];
    const std::string at = list + "[" + std::to_string(k) + "].";
    if (e.x.size() != n) top.Fail(at + FieldName(e, e.x), "expected " + std::to_string(n) + " numbers, one per tunable");
    if (!e.gradient.empty() && e.gradient.size() != n) {
      top.Fail(at + FieldName(e, e.gradient), "expected " + std::to_string(n) + " numbers");
    }
    replay.evaluations.push_back({e.x, e.cost, e.gradient, e.elapsed_s});
  }
  return replay;
}

TuneStartsCheckpoint ReadStartsCheckpoint(const std::string& path, const TuneCheckpoint& expected, int starts) {
  const JsonFile file = ReadJsonFile(path);
  TuneStartsCheckpoint c;
  const JsonReader top =
      MarkedTop(file, &c, &c.fassmc_tune_starts, "the checkpoint of a tune with tuning.starts > 1");
  c = GainSetReader::ReadAll<TuneStartsCheckpoint>(top);
  CheckDigests(top, c.digests, expected);
  for (const TuningStart& r : c.finished) {
    if (!r.start || *r.start < 0 || *r.start >= starts) {
      top.Fail(FieldName(c, c.finished), "expected the finished starts, each with its number below " +
                                            std::to_string(starts));
    }
  }
  return c;
}

ControllerSetup MakeControllerSetup(const Scenario& sc, const ControllerOptions& controller, const GainSet* gains) {
  if (gains && gains->has_model) return {controller.name(), controller, gains->model, gains->file};
  return {controller.name(), controller, sc.robot, kScenarioRobot};
}

}  // namespace fassmc
