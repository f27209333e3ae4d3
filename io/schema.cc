#include "io/schema.h"

#include "io/files.h"
#include "io/identification_io.h"
#include "io/run_record.h"
#include "io/scenario_keys.h"
#include "io/study_config.h"
#include "io/study_files.h"
#include "io/tuning_config.h"
#include "models/registry.h"

namespace fassmc {
namespace {

// The JSON Schema draft every schema follows.
constexpr const char* kSchemaDraft = "https://json-schema.org/draft/2020-12/schema";

// One branch per mechanism, each with that mechanism's defaults.
nlohmann::json RobotSchema() {
  nlohmann::json branches = nlohmann::json::array();
  const std::string default_type = RobotParams<double>().type;
  for (const std::string& name : RobotTypeNames()) {
    RobotParams<double> p = UrdfRobotDefaults();
    if (name != p.type) DispatchMechanism(name, [&](auto tag) { p = decltype(tag)::template Of<double>::DefaultParams(); });
    SchemaWriter w;
    p.Serialize(&w);
    nlohmann::json b = w.Object("a " + name);
    b["properties"]["type"] = {{"const", name}, {"description", "mechanism: selects the defaults of every other field"}};
    if (name != default_type) b["required"] = {"type"};
    branches.push_back(b);
  }
  return {{"oneOf", branches}, {"description", "the robot: `type` selects the mechanism and its defaults"}};
}

// Scenario files and the files built on them; `extra` adds their own section.
nlohmann::json ScenarioSchema(const char* title, const char* section, const nlohmann::json& extra) {
  SchemaWriter w;
  ScenarioSections sections;
  sections.Serialize(&w);
  RecordingOptions recording;
  w.Visit(MakeField(scenario_key::kRecording, &recording, "sensor noise of recording.csv (never seen by the controller)"));
  nlohmann::json props = w.properties();
  props["description"] = {{"type", "string"}, {"description", "free text"}};
  props[scenario_key::kRobot] = RobotSchema();
  props[scenario_key::kController] = SchemaOf(ControllerOptions());
  props[scenario_key::kController]["description"] = "the controller simulate runs (and tune starts from)";
  nlohmann::json controllers = {{"type", "object"}, {"additionalProperties", false}, {"minProperties", 1},
                                {"description", "the controllers compare runs, by name"}};
  for (const auto& [kind, name] : EnumTable<ControllerKind>::kEntries) {
    controllers["properties"][name] = VariantSchema(ControllerOptions(), kind, false);
  }
  props[scenario_key::kControllers] = controllers;
  for (const char* other : {scenario_key::kTuning, scenario_key::kValidation}) props[other] = {{"type", "object"}};
  nlohmann::json schema = {{"$schema", kSchemaDraft},
                           {"title", title},
                           {"type", "object"},
                           {"properties", props},
                           {"additionalProperties", false}};
  if (section) {
    schema["properties"][section] = extra;
    schema["required"] = {section};
  }
  return schema;
}

// A merge patch of a section (docs/formats.md, "Overrides"): every field
// may be left out or null (the base's value, or the default), and a
// trajectory's branch need not be named.
nlohmann::json PatchSchema(nlohmann::json s) {
  s.erase("required");
  if (s.contains("oneOf")) {
    s["anyOf"] = s["oneOf"];
    s.erase("oneOf");
  }
  if (s.contains("anyOf")) {
    for (auto& b : s["anyOf"]) b = PatchSchema(b);
  }
  if (s.contains("properties")) {
    for (auto& [key, p] : s["properties"].items()) {
      if (p.contains("properties") || p.contains("oneOf")) p = PatchSchema(p);
      p = {{"anyOf", {p, {{"type", "null"}}}}, {"description", p.value("description", "")}};
    }
  }
  return s;
}

// A tuning or validation section whose scenarios are patches of the base's sections.
nlohmann::json WithPatchScenarios(nlohmann::json section) {
  nlohmann::json& variant = section["properties"]["scenarios"]["items"]["properties"];
  for (const char* key : {scenario_key::kPlant, scenario_key::kTrajectory, scenario_key::kSim}) variant[key] = PatchSchema(variant[key]);
  return section;
}

nlohmann::json TrajectorySchema() {
  nlohmann::json bare = SchemaOf(TrajectoryOptions());
  const nlohmann::json duration = {{"type", "number"}, {"exclusiveMinimum", 0},
                                   {"description", "sets sim.duration [s] unless --duration is given"}};
  for (auto& branch : bare["oneOf"]) branch["properties"][scenario_key::kDuration] = duration;
  const nlohmann::json wrapped = {{"type", "object"},
                                  {"required", {scenario_key::kTrajectory}},
                                  {"properties", {{scenario_key::kTrajectory, SchemaOf(TrajectoryOptions())}, {scenario_key::kDuration, duration}}},
                                  {"additionalProperties", true}};
  return {{"$schema", kSchemaDraft},
          {"title", "fassmc trajectory (for --trajectory)"},
          {"oneOf", {bare, wrapped}}};
}


// Every kind's top level may name its schema, for editors.
void AllowSchemaKey(nlohmann::json* s) {
  const nlohmann::json key = {{"type", "string"}, {"description", "the file's JSON Schema (fassmc schema NAME), for editors"}};
  if (s->contains("oneOf")) {
    for (auto& branch : (*s)["oneOf"]) AllowSchemaKey(&branch);
  } else if (s->contains("properties")) {
    (*s)["properties"]["$schema"] = key;
  }
}

// A schema as a file of its own: the draft it follows and its title.
nlohmann::json Titled(nlohmann::json s, const char* title) {
  s["$schema"] = kSchemaDraft;
  s["title"] = title;
  return s;
}

// A declaration's schema, but a robot model (a gain set's `model`): one
// branch per mechanism, as a robot file's.
struct ModelAsRobot {
  SchemaWriter w;
  template <typename V>
  void Visit(const Field<V>& f) {
    w.Visit(f);
    if constexpr (std::is_same_v<V, std::optional<RobotParams<double>>>) {
      w.properties()[f.name] = RobotSchema();
      w.properties()[f.name]["description"] = f.doc;
    }
  }
  template <typename F>
  void Group(const char* name, const char* doc, F&& body) {
    w.Group(name, doc, body);
  }
};

nlohmann::json GainSetSchema() {
  ModelAsRobot m;
  GainSetFile g;
  g.Serialize(&m);
  return Titled(m.w.Object(), "fassmc gain set (written by fassmc tune)");
}

// The study's controllers keyed by type (but computed_torque, which has no
// gains to tune), each with its starting gains and its algorithms.
nlohmann::json StudyControllersSchema() {
  nlohmann::json controllers = {{"type", "object"}, {"additionalProperties", false}, {"minProperties", 1},
                                {"description", "the controllers to compare, by type: starting gains and algorithm"}};
  const TuningSection t;
  const nlohmann::json tuning = SchemaOf(t)["properties"];
  for (const auto& [kind, name] : EnumTable<ControllerKind>::kEntries) {
    if (kind == ControllerKind::kComputedTorque) continue;
    nlohmann::json c = VariantSchema(ControllerOptions(), kind, false);
    for (const std::string& key : {FieldName(t, t.search.algorithm), FieldName(t, t.search.local_algorithm)}) {
      c["properties"][key] = tuning[key];
    }
    controllers["properties"][name] = c;
  }
  return controllers;
}

// The study file: a scenario with the tuning section without what the study
// sets itself, and the study section with its controllers.
nlohmann::json StudySchema() {
  nlohmann::json tuning = WithPatchScenarios(SchemaOf(TuningSection()));
  for (const std::string& key : StudySetsOfTuning()) tuning["properties"].erase(key);
  nlohmann::json study = SchemaOf(StudySection());
  study["properties"][scenario_key::kValidation] = WithPatchScenarios(study["properties"][scenario_key::kValidation]);
  study["properties"][scenario_key::kControllers] = StudyControllersSchema();
  study["required"] = {scenario_key::kControllers};
  nlohmann::json s = ScenarioSchema("fassmc trade-off study", scenario_key::kStudy, study);
  s["properties"][scenario_key::kTuning] = tuning;
  s["required"].push_back(scenario_key::kTuning);
  for (const char* key : {scenario_key::kController, scenario_key::kControllers, scenario_key::kValidation}) s["properties"].erase(key);
  return s;
}

// The files of a study folder (io/study_files.h); null for another name.
nlohmann::json StudyFileSchema(const std::string& name) {
  if (name == "study-meta") return Titled(SchemaOf(StudyMeta()), "fassmc study folder (study.json)");
  if (name == "calibration") {
    return Titled(SchemaOf(StudyCalibration()), "fassmc study calibration (calibration.json, study --calibration)");
  }
  if (name == "study-request") return Titled(SchemaOf(StudyJobRequest()), "fassmc study job request (to a worker)");
  if (name == "study-record") {
    // A tuning's result is a TuningStart, its gain set the gain-set kind.
    const TuningStart start;
    nlohmann::json result = SchemaOf(start);
    nlohmann::json gain_set = GainSetSchema();
    gain_set.erase("$schema");
    gain_set.erase("title");
    result["properties"][FieldName(start, start.gain_set)] = gain_set;
    TuneJobRecord tune;
    tune.result = nlohmann::json::object();
    nlohmann::json s = {{"anyOf", {SchemaOf(tune), SchemaOf(ValidationJobRecord())}}};
    const std::string key = FieldName(tune, tune.result);
    result["description"] = s["anyOf"][0]["properties"][key]["description"];
    s["anyOf"][0]["properties"][key] = result;
    s["anyOf"][0]["description"] = "a tuning: its cost, evaluations, stop reason, tuned values and gain set";
    s["anyOf"][1]["description"] = "a validation: the means over its runs";
    return Titled(s, "fassmc study job record (jobs/tune/..., jobs/validate/...)");
  }
  if (name == "front") return Titled(SchemaOf(StudyFront()), "fassmc study fronts (front.json)");
  if (name == "scaling") return Titled(SchemaOf(StudyScaling()), "fassmc study scaling (scaling.json)");
  return nullptr;
}

nlohmann::json SchemaOfKind(const std::string& name) {
  if (name == "scenario") return ScenarioSchema("fassmc scenario", nullptr, {});
  if (name == "tuning") {
    nlohmann::json s = ScenarioSchema("fassmc tuning job", scenario_key::kTuning, WithPatchScenarios(SchemaOf(TuningSection())));
    s["required"].push_back(scenario_key::kController);
    return s;
  }
  if (name == "validation") {
    nlohmann::json s = ScenarioSchema("fassmc validation job", scenario_key::kValidation, WithPatchScenarios(SchemaOf(ValidationSection())));
    for (const char* key : {scenario_key::kController, scenario_key::kControllers}) {
      s["properties"][key] = {{"description", "not read: the gain sets bring the controllers"}};
    }
    return s;
  }
  if (name == "study") return StudySchema();
  if (name == "identify") {
    nlohmann::json s = SchemaOf(identification::IdentifyOptions());
    s["properties"]["description"] = {{"type", "string"}};
    return Titled(s, "fassmc identification settings (identify --config)");
  }
  if (name == "robot") return Titled(RobotSchema(), "fassmc robot (a bare robot object, as --robot and identify --out-robot use)");
  if (name == "fuzzy-snapshot") {
    return Titled(SchemaOf(FuzzySnapshot()),
                  "fassmc fuzzy system snapshot (fuzzy_final.json, fuzzy_t<time>.json; export-fuzzy --in)");
  }
  if (name == "gain-set") return GainSetSchema();
  if (name == "tune-checkpoint") {
    return Titled(SchemaOf(TuneCheckpoint()), "fassmc tune checkpoint (OUT.checkpoint.json; tune --resume)");
  }
  if (name == "gradcheck") return Titled(SchemaOf(GradcheckReport()), "fassmc gradcheck report (gradcheck --out)");
  if (name == "tune-progress") return Titled(SchemaOf(TuneProgressLine()), "fassmc tune --progress (one line of it)");
  if (name == "tune-starts-checkpoint") {
    return Titled(SchemaOf(TuneStartsCheckpoint()),
                  "fassmc multistart tune checkpoint (OUT.checkpoint.json with tuning.starts > 1; tune --resume)");
  }
  // What simulate, identify and excite write (io/run_record.h, io/identification_io.h).
  if (name == "metrics") return Titled(SchemaOf(SimulateMetrics()), "fassmc simulate metrics (metrics.json)");
  if (name == "compare-metrics") return Titled(SchemaOf(ComparisonMetrics()), "fassmc compare metrics (metrics.json)");
  if (name == "validate-metrics") {
    return Titled(SchemaOf(ValidationMetrics()), "fassmc validate metrics (metrics.json)");
  }
  if (name == "manifest") return Titled(SchemaOf(Manifest()), "fassmc output folder manifest (manifest.json)");
  if (name == "identification") {
    return Titled(SchemaOf(IdentificationRecord()), "fassmc identification result (identify --out ID.json)");
  }
  if (name == "excitation") return Titled(SchemaOf(ExcitationFile()), "fassmc excitation trajectory (excite --out)");
  if (const nlohmann::json s = StudyFileSchema(name); !s.is_null()) return s;
  if (name == "trajectory") return TrajectorySchema();
  throw ConfigError("schema: unknown file kind \"" + name + "\" (expected " + QuotedList(SchemaNames()) + ")");
}

}  // namespace

const std::vector<std::string>& SchemaNames() {
  static const std::vector<std::string> names{"scenario", scenario_key::kTuning, scenario_key::kValidation, scenario_key::kStudy, "identify",
                                              "robot", "gain-set", scenario_key::kTrajectory, "fuzzy-snapshot",
                                              "tune-checkpoint", "tune-starts-checkpoint", "tune-progress",
                                              "gradcheck", "metrics", "compare-metrics", "validate-metrics", "manifest", "identification", "excitation",
                                              "study-meta", "calibration", "study-request", "study-record",
                                              "front", "scaling"};
  return names;
}

nlohmann::json SchemaFor(const std::string& name) {
  nlohmann::json s = SchemaOfKind(name);
  AllowSchemaKey(&s);
  return s;
}

}  // namespace fassmc
