#include "io/study_config.h"

#include <cmath>

#include "io/config_file.h"
#include "io/files.h"
#include "io/scenario_keys.h"
#include "io/sha256.h"

namespace fassmc {
namespace {

// A ConfigError of the derived tuning or validation file, moved to where the
// user wrote the key: `from`... becomes `to`... (whole-line errors pass).
template <class F>
auto Relocated(const std::string& from, const std::string& to, F&& f) {
  try {
    return f();
  } catch (const ConfigError& e) {
    if (e.path().empty() || e.path().compare(0, from.size(), from) != 0) throw;
    throw ConfigError(e.file(), to + e.path().substr(from.size()), e.message());
  }
}

}  // namespace

std::vector<std::string> StudySetsOfTuning() {
  const TuningSection t;
  const tuning::SearchOptions& s = t.search;
  return {FieldName(t, s.algorithm), FieldName(t, s.local_algorithm), FieldName(t, s.maxeval), FieldName(t, s.maxtime),
          FieldName(t, s.seed)};
}

namespace {

// What the study sets itself, and so a study file must leave out.
void RejectStudyOwnKeys(const JsonFile& f, const std::string& weight) {
  const nlohmann::json& j = f.json;
  for (const char* key : {scenario_key::kController, scenario_key::kControllers}) {
    if (j.contains(key)) throw ConfigError(f.path, key, "a study's controllers are given in study.controllers");
  }
  if (!j.contains(scenario_key::kTuning) || !j.at(scenario_key::kTuning).is_object()) {
    throw ConfigError(f.path, scenario_key::kTuning, "expected the tuning settings (tunables, cost, scenarios, ...)");
  }
  const nlohmann::json& t = j.at(scenario_key::kTuning);
  const std::vector<std::string> own = StudySetsOfTuning();
  const char* why[] = {"is chosen per controller (study.controllers.NAME.", "is chosen per controller (study.controllers.NAME.",
                       "is set by study.budgets", "is set by study.budgets", "is set by study.seed"};
  for (size_t k = 0; k < own.size(); ++k) {
    const std::string reason = why[k] + (k < 2 ? own[k] + ")" : std::string());
    if (t.contains(own[k])) {
      throw ConfigError(f.path, std::string(scenario_key::kTuning) + "." + own[k], "in a study it " + reason + "; leave it out");
    }
  }
  if (t.contains("cost") && t.at("cost").is_object() && t.at("cost").contains(weight)) {
    throw ConfigError(f.path, "tuning.cost." + weight, "is swept by study.sweep; leave it out");
  }
}

// The `study` section as declared (but `controllers`, read on its own),
// each field checked.
StudySection ReadStudySection(JsonReader* st) {
  StudySection section;
  section.Serialize(st);
  st->Accept(scenario_key::kControllers);
  st->Finish();
  st->Checked("", [&] { CheckFields(&section, FieldContext{}); });
  return section;
}

// The sweep's grid checked: `to` at least `from`, equal for one point and
// different for more.
void CheckSweep(const JsonReader& st, const StudySweep& sw) {
  if (sw.to < sw.from) st.Fail("sweep.to", "expected at least sweep.from (" + FormatExact(sw.from) + ")");
  if (sw.points == 1 && sw.to != sw.from) st.Fail("sweep.points", "one point needs sweep.from equal to sweep.to; give 2 or more");
  if (sw.points > 1 && sw.to == sw.from) st.Fail("sweep.to", "equals sweep.from: a grid of " + std::to_string(sw.points) + " equal weights");
}

// The grid: `points` weights log-spaced from `from` to `to`, the last one
// `to` exactly.
std::vector<double> SweepWeights(const StudySweep& sw) {
  std::vector<double> weights;
  for (int k = 0; k < sw.points; ++k) {
    const double f = sw.points == 1 ? 0.0 : static_cast<double>(k) / (sw.points - 1);
    weights.push_back(k == sw.points - 1 ? sw.to : sw.from * std::pow(sw.to / sw.from, f));
  }
  return weights;
}

// Each budget of the study named once, by a folder-safe word without '-',
// and bounding the evaluations, the time or both.
void CheckBudgets(const JsonReader& st, const Study& s) {
  for (size_t b = 0; b < s.budgets.size(); ++b) {
    const StudyBudget& bu = s.budgets[b];
    const std::string at = "budgets[" + std::to_string(b) + "]";
    const std::string why = FolderNameProblem(bu.name);
    if (!why.empty()) st.Fail(at + ".name", why);
    if (bu.name.find('-') != std::string::npos) st.Fail(at + ".name", "may not hold '-' (it separates a point's budget from its number)");
    if (s.BudgetIndex(bu.name) != static_cast<int>(b)) st.Fail(at + ".name", "\"" + bu.name + "\" names an earlier budget too");
    if (bu.evaluations == 0 && bu.seconds == 0) {
      st.Fail(at, "a budget of 0: give evaluations, seconds or both (the tuning stops at the first reached)");
    }
  }
}

// study.controllers: an object whose keys are controller types, each an object.
void CheckControllerKeys(const JsonReader& all) {
  if (!all.json().is_object()) all.Fail("", "expected an object keyed by controller type (smc, smc_bl, sync_smc, fassmc)");
  for (const auto& [key, value] : all.json().items()) {
    bool known = false;
    for (const auto& [kind, name] : EnumTable<ControllerKind>::kEntries) known = known || key == name;
    if (!known) all.Fail(key, "unknown controller (expected smc, smc_bl, sync_smc or fassmc)");
    if (!value.is_object()) all.Fail(key, "expected an object: the starting gains (and optionally algorithm)");
  }
}

// The file's JSON without its `study` section, which the jobs derived from
// it do not read.
nlohmann::json WithoutStudy(const JsonFile& file) {
  nlohmann::json derived = file.json;
  derived.erase(scenario_key::kStudy);
  return derived;
}

// Controller `name` of study.controllers as a tuning job of the file with
// that controller (its algorithm and local_algorithm moved into `tuning`);
// an error names the key where the user wrote it.
StudyController ReadStudyController(const JsonFile& file, const JsonReader& all, ControllerKind kind, const char* name,
                                    const std::string& robot_file) {
  const std::string at = "study.controllers." + std::string(name);
  if (kind == ControllerKind::kComputedTorque) {
    throw ConfigError(file.path, at, "computed_torque has no tunable gains, so no weight of the cost can move it");
  }
  nlohmann::json entry = all.json().at(name);
  if (entry.contains(scenario_key::kType) && entry.at(scenario_key::kType) != name) {
    throw ConfigError(file.path, at + ".type", std::string("must be \"") + name + "\" here, or left out");
  }
  entry[scenario_key::kType] = name;
  nlohmann::json derived = WithoutStudy(file);
  nlohmann::json& tuning = derived[scenario_key::kTuning];
  const std::vector<std::string> own = StudySetsOfTuning();
  for (const std::string& key : {own[0], own[1]}) {  // the algorithms, chosen per controller
    if (entry.contains(key)) {
      tuning[key] = entry.at(key);
      entry.erase(key);
    }
  }
  derived[scenario_key::kController] = entry;
  JsonFile one{file.path, file.text, derived};
  StudyController c;
  c.name = name;
  c.job = Relocated(scenario_key::kController, at, [&] {
    const std::string tuning_at = std::string(scenario_key::kTuning) + ".";
    return Relocated(tuning_at + own[0], at + "." + own[0], [&] {
      return Relocated(tuning_at + own[1], at + "." + own[1], [&] { return ReadTuningJob(one, robot_file); });
    });
  });
  return c;
}

// The controllers, in the table's order; each a tuning job of the file with
// that controller, and the tuning section free of what the study sets.
std::vector<StudyController> ReadStudyControllers(const JsonFile& file, JsonReader* st, const std::string& weight,
                                                  const std::string& robot_file) {
  RejectStudyOwnKeys(file, weight);
  if (!file.json.at(scenario_key::kStudy).contains(scenario_key::kControllers)) st->Fail(scenario_key::kControllers, "expected the controllers to compare");
  JsonReader all = st->Child(scenario_key::kControllers);
  CheckControllerKeys(all);
  std::vector<StudyController> controllers;
  for (const auto& [kind, name] : EnumTable<ControllerKind>::kEntries) {
    if (all.Has(name)) controllers.push_back(ReadStudyController(file, all, kind, name, robot_file));
  }
  if (controllers.empty()) all.Fail("", "expected at least one controller");
  return controllers;
}

// The validation: the file's scenario with study.validation as its `validation`.
ValidationJob ReadStudyValidation(const JsonFile& file, const std::string& robot_file) {
  nlohmann::json derived = WithoutStudy(file);
  derived.erase(scenario_key::kTuning);
  if (file.json.at(scenario_key::kStudy).contains(scenario_key::kValidation)) derived[scenario_key::kValidation] = file.json.at(scenario_key::kStudy).at(scenario_key::kValidation);
  return Relocated(scenario_key::kValidation, "study.validation",
                   [&] { return ReadValidationJob(JsonFile{file.path, file.text, derived}, robot_file); });
}

}  // namespace

const std::vector<std::string>& StudySweep::SweptWeights() {
  static const std::vector<std::string> names{"weight_chattering", "weight_energy"};
  return names;
}

bool Study::NeedsCalibration() const {
  for (const StudyBudget& b : budgets) {
    if (b.seconds > 0) return true;
  }
  return false;
}

int Study::ControllerIndex(const std::string& name) const {
  for (size_t i = 0; i < controllers.size(); ++i) {
    if (controllers[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Study::BudgetIndex(const std::string& name) const {
  for (size_t i = 0; i < budgets.size(); ++i) {
    if (budgets[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Study ReadStudy(const std::string& path, const std::string& robot_file) {
  const JsonFile file = ReadConfigFile(path);
  if (!file.json.is_object()) throw ConfigError(path, "", "expected a JSON object");
  if (!file.json.contains(scenario_key::kStudy)) {
    throw ConfigError(path, scenario_key::kStudy, "expected the study settings (controllers, sweep, starts, budgets, validation)");
  }
  Study s;
  s.file = path;
  s.text = file.text;
  s.robot_file = robot_file;
  s.sha256 = Sha256Hex(robot_file.empty() ? file.text : file.text + ReadJsonFile(robot_file).text);

  // The study's own settings: the sweep and its grid, the starts, the seed
  // and the budgets (30 evaluations, and 5 s of one core, when none are given).
  JsonReader st(file.json.at(scenario_key::kStudy), path, scenario_key::kStudy);
  const StudySection section = ReadStudySection(&st);
  CheckSweep(st, section.sweep);
  s.sweep = section.sweep;
  s.weights = SweepWeights(section.sweep);
  s.starts = section.starts;
  s.seed = section.seed;
  s.budgets = section.budgets;
  if (s.budgets.empty()) s.budgets = {{"evaluations", 30, 0.0}, {"time", 0, 5.0}};
  CheckBudgets(st, s);

  s.controllers = ReadStudyControllers(file, &st, s.sweep.weight, robot_file);
  s.validation = ReadStudyValidation(file, robot_file);
  return s;
}

TuningJob PointJob(const Study& study, int controller, int weight, int evaluations) {
  TuningJob job = study.controllers[controller].job;
  const double w = study.weights[weight];
  if (study.sweep.weight == "weight_chattering") {
    job.cost.weight_chattering = w;
  } else {
    job.cost.weight_energy = w;
  }
  job.search.maxeval = evaluations;
  job.search.maxtime = 1e9;  // never reached: the budget is the evaluations
  job.search.seed = study.seed;
  return job;
}

}  // namespace fassmc
