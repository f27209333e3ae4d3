#include "io/scenario.h"

#include <algorithm>
#include <cmath>

#include "io/config_file.h"
#include "io/files.h"
#include "io/fuzzy_files.h"
#include "io/scenario_keys.h"
#include "io/urdf_robot.h"
#include "models/registry.h"

namespace fassmc {
namespace {

std::vector<double> HomePose(const RobotParams<double>& robot) {
  if (robot.type == RobotParams<double>::kUrdfType) return robot.home;
  std::vector<double> home;
  DispatchMechanism(robot.type, [&](auto tag) {
    const auto h = decltype(tag)::template Of<double>::HomePose();
    home.assign(h.data(), h.data() + h.size());
  });
  return home;
}

// The sections given, resolved against the robot; errors under `at`.
void ResolveSections(const ScenarioSections& given, const std::string& at, Scenario* s) {
  const int n = s->robot.num_chains();
  const std::vector<double> home = HomePose(s->robot);
  auto under = [&](const char* key) { return FieldError::JoinPath(at, key); };
  if (given.plant) {
    CheckedAt(s->file, under(scenario_key::kPlant), [&] {
      s->plant = *given.plant;
      s->plant.Resolve(n);
      ValidateRobotParams(MakePlantParams(s->robot, s->plant), n);  // the plant's own parameters
    });
  }
  if (given.trajectory) {
    CheckedAt(s->file, under(scenario_key::kTrajectory), [&] {
      s->trajectory = *given.trajectory;
      ResolveTrajectory(home, &s->trajectory);
      s->trajectory.Validate();
    });
  }
  if (given.sim) {
    CheckedAt(s->file, under(scenario_key::kSim), [&] {
      s->sim = *given.sim;
      s->sim.Resolve(static_cast<int>(home.size()));
    });
  }
}

// A fuzzy system's `import`, read before the controller is resolved.
void ImportFuzzy(const JsonReader& r, int n, ControllerOptions* c) {
  if (c->type != ControllerKind::kFassmc) return;
  const std::string key = FieldName(*c, c->sliding_mode.fuzzy);
  const nlohmann::json given = r.json().is_object() && r.json().contains(key) ? r.json().at(key) : nlohmann::json();
  ApplyFuzzyImport(r.file(), r.Where(key), given, n, &c->sliding_mode.fuzzy);
}

// `controllers`: an object keyed by controller name, in table order.
std::vector<ControllerOptions> ReadControllers(JsonReader all, int n) {
  std::vector<ControllerOptions> out;
  for (const auto& [kind, name] : EnumTable<ControllerKind>::kEntries) {
    if (!all.Has(name)) continue;
    JsonReader one = all.Child(name);
    if (one.Has(scenario_key::kType) && one.json().at(scenario_key::kType) != name) one.Fail(scenario_key::kType, std::string("must be \"") + name + "\" here, or left out");
    ControllerOptions c;
    c.type = kind;
    ReadFields(one, &c);
    ImportFuzzy(one, n, &c);
    one.Checked("", [&] { c.Resolve(n); });
    out.push_back(c);
  }
  all.Finish();
  if (out.empty()) all.Fail("", "expected at least one controller");
  return out;
}

// A robot of type "urdf": its fields, then its URDF and closed tree.
RobotParams<double> ReadUrdfRobot(JsonReader r) {
  RobotParams<double> p = UrdfRobotDefaults();
  ReadFields(r, &p);
  r.Checked("", [&] { CheckFields(&p, FieldContext{0, 0}); });
  LoadUrdfRobot(r.file(), r.Where(""), &p);
  return p;
}

}  // namespace

RobotParams<double> ReadRobot(JsonReader r) {
  // The mechanism first: it sets the defaults of every other field.
  std::string type = RobotParams<double>().type;
  r.Visit(FASSMC_FIELD(type, ""));
  const std::vector<std::string> names = RobotTypeNames();
  if (std::find(names.begin(), names.end(), type) == names.end()) {
    r.Fail(scenario_key::kType, "unknown mechanism \"" + type + "\" (expected " + QuotedList(names) + ")");
  }
  if (type == RobotParams<double>::kUrdfType) return ReadUrdfRobot(r);
  RobotParams<double> p;
  int n = 0, space_dim = 0;
  DispatchMechanism(type, [&](auto tag) {
    using Mech = typename decltype(tag)::template Of<double>;
    p = Mech::DefaultParams();
    n = Mech::kNumActive;
    space_dim = Mech::kSpaceDim;
  });
  ReadFields(r, &p);
  r.Checked("", [&] {
    CheckFields(&p, FieldContext{n, 0});  // single numbers repeated per chain
    ValidateRobotParams(p, n);
    // One gravity component per dimension of the mechanism's space.
    if (static_cast<int>(p.gravity.size()) != space_dim) {
      throw FieldError("gravity", "expected " + std::to_string(space_dim) + " numbers for a " + type +
                                      " (one per dimension of its space), got " + std::to_string(p.gravity.size()));
    }
  });
  return p;
}

RobotParams<double> ReadRobotOrScenario(const std::string& path) {
  const JsonFile f = ReadJsonFile(path);
  if (f.json.is_object() && f.json.contains(scenario_key::kRobot)) return ReadScenario(f).robot;
  return ReadRobot(JsonReader(f.json, path, ""));
}

std::optional<RobotOverride> ReadRobotOverride(const std::string& file) {
  if (file.empty()) return std::nullopt;
  return RobotOverride{file, ReadRobotOrScenario(file)};
}

ControllerOptions ReadController(JsonReader r, int num_joints) {
  ControllerOptions c;
  ReadFields(r, &c);
  ImportFuzzy(r, num_joints, &c);
  r.Checked("", [&] { c.Resolve(num_joints); });
  return c;
}

Scenario ReadScenario(const JsonFile& file, const RobotOverride* robot, bool controllers) {
  JsonReader top(file.json, file.path, "");
  // Tuning and validation files are scenarios too: their own sections are
  // read by tune and validate, and left alone here.
  top.Accept(scenario_key::kTuning);
  top.Accept(scenario_key::kValidation);
  Scenario s;
  s.file = file.path;
  top.Visit(MakeField(scenario_key::kDescription, &s.description, ""));
  s.robot = ReadRobot(top.Child(scenario_key::kRobot));
  if (robot) {
    const RobotParams<double>& r = robot->robot;
    if (r.type != s.robot.type || r.num_chains() != s.robot.num_chains()) {
      throw ConfigError("--robot: " + robot->file + " is a " + r.type + " with " + std::to_string(r.num_chains()) +
                        " joints, the scenario is for a " + s.robot.type + " with " +
                        std::to_string(s.robot.num_chains()));
    }
    s.robot = r;
  }
  const int n = s.robot.num_chains();
  ScenarioSections sections;
  sections.Serialize(&top);
  if (!sections.plant) sections.plant.emplace();
  if (!sections.trajectory) sections.trajectory.emplace();
  if (!sections.sim) sections.sim.emplace();
  ResolveSections(sections, "", &s);
  top.Visit(MakeField(scenario_key::kRecording, &s.recording, ""));
  top.Checked(scenario_key::kRecording, [&] { CheckFields(&s.recording, FieldContext{n, 0}); });
  if (!controllers) {
    top.Accept(scenario_key::kController);
    top.Accept(scenario_key::kControllers);
  } else if (top.Has(scenario_key::kControllers)) {
    s.controllers = ReadControllers(top.Child(scenario_key::kControllers), n);
  }
  if (controllers && (top.Has(scenario_key::kController) || s.controllers.empty())) {
    s.controller = ReadController(top.Child(scenario_key::kController), n);
    s.has_controller = true;
  }
  top.Finish();
  return s;
}

Scenario ReadScenario(const std::string& path, const std::string& robot_file) {
  const std::optional<RobotOverride> robot = ReadRobotOverride(robot_file);
  return ReadScenario(ReadConfigFile(path), robot ? &*robot : nullptr);
}

Scenario ApplyVariant(const Scenario& base, const ScenarioSections& variant, const std::string& at) {
  Scenario s = base;
  ResolveSections(variant, at, &s);
  return s;
}

void ApplyTrajectoryFile(const std::string& file, bool duration_given, Scenario* sc) {
  const JsonFile f = ReadJsonFile(file);
  JsonReader top(f.json, file, "");
  double duration = 0.0;
  top.Visit(MakeField(scenario_key::kDuration, &duration, ""));
  if (top.Has(scenario_key::kDuration) && !(duration > 0)) top.Fail(scenario_key::kDuration, "expected a positive time [s]");
  ScenarioSections given;
  given.trajectory.emplace();
  if (top.Has(scenario_key::kTrajectory)) {
    ReadFields(top.Child(scenario_key::kTrajectory), &*given.trajectory);
  } else {
    ReadFields(top, &*given.trajectory);  // a bare trajectory beside `duration`
  }
  Scenario s = *sc;
  s.file = file;
  ResolveSections(given, top.Has(scenario_key::kTrajectory) ? scenario_key::kTrajectory : "", &s);
  sc->trajectory = s.trajectory;
  sc->trajectory_file = file;
  if (top.Has(scenario_key::kDuration) && !duration_given) {
    sc->sim.duration = duration;
    top.Checked("", [&] { sc->sim.Validate(); });  // the sample limit, as for sim.duration
  }
}

void ApplyRunOverrides(const std::string& integrator, double duration, Scenario* sc) {
  if (!integrator.empty() && !EnumFromName(integrator, &sc->sim.integrator)) {
    throw ConfigError("--integrator: expected rk4 or cvode, got \"" + integrator + "\"");
  }
  // 0 is the flag's "not given"; anything else must be a positive finite time.
  if (duration == 0) return;
  if (!(duration > 0) || !std::isfinite(duration)) {
    throw ConfigError("--duration: expected a positive finite time [s], got " + FormatExact(duration));
  }
  sc->sim.duration = duration;
  try {
    sc->sim.Validate();
  } catch (const FieldError& e) {
    throw ConfigError("--duration: " + e.message());
  }
}

const ControllerOptions& Scenario::Find(const std::string& name) const {
  for (const auto& c : controllers) {
    if (name == c.name()) return c;
  }
  if (has_controller && name == controller.name()) return controller;
  std::string names;
  for (const auto& c : controllers) names += (names.empty() ? "" : ", ") + std::string(c.name());
  if (has_controller) names += (names.empty() ? "" : ", ") + std::string(controller.name());
  throw ConfigError(file + ": no controller \"" + name + "\" in the scenario (it has: " + names + ")");
}

nlohmann::json ScenarioToJson(const Scenario& s) {
  nlohmann::json j;
  if (!s.description.empty()) j[scenario_key::kDescription] = s.description;
  j[scenario_key::kRobot] = WriteFields(s.robot);
  j[scenario_key::kPlant] = WriteFields(s.plant);
  j[scenario_key::kTrajectory] = WriteFields(s.trajectory);
  j[scenario_key::kSim] = WriteFields(s.sim);
  j[scenario_key::kRecording] = WriteFields(s.recording);
  if (s.has_controller) j[scenario_key::kController] = WriteFields(s.controller);
  for (const auto& c : s.controllers) {
    nlohmann::json cj = WriteFields(c);
    cj.erase(scenario_key::kType);
    j[scenario_key::kControllers][c.name()] = cj;
  }
  return j;
}

}  // namespace fassmc
