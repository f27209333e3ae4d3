#include "io/scenario.h"

#include "models/registry.h"

namespace fassmc {
namespace {

int NumJoints(const RobotParams<double>& robot) { return robot.num_chains(); }

std::vector<double> HomePose(const std::string& type) {
  std::vector<double> home;
  DispatchMechanism(type, [&](auto tag) {
    using Mech = typename decltype(tag)::template Of<double>;
    const auto h = Mech::HomePose();
    home.assign(h.data(), h.data() + h.size());
  });
  return home;
}

PlantOptions ReadPlant(JsonObject obj, int n) {
  PlantOptions p;
  for (const std::string& name : ScalarFieldNames()) {
    if (obj.Has(name)) p.overrides.emplace_back(name, obj.Number(name, 0.0));
  }
  p.mass_scale = obj.Number("mass_scale", p.mass_scale);
  p.inertia_scale = obj.Number("inertia_scale", p.inertia_scale);
  p.torque_limit = obj.Number("torque_limit", p.torque_limit);
  JsonObject d = obj.Object("disturbance");
  p.disturbance.amplitude = d.Numbers("amplitude", {}, n);
  p.disturbance.frequency_hz = d.Number("frequency_hz", p.disturbance.frequency_hz);
  p.disturbance.phase_deg = d.Numbers("phase_deg", {}, n);
  p.disturbance.offset = d.Numbers("offset", {}, n);
  d.Finish();
  JsonObject noise = obj.Object("noise");
  p.noise.theta_std = noise.Number("theta_std", p.noise.theta_std);
  p.noise.dtheta_std = noise.Number("dtheta_std", p.noise.dtheta_std);
  const int seed = noise.Integer("seed", static_cast<int>(p.noise.seed));
  if (seed < 0) noise.Fail("seed", "expected a non-negative integer");
  p.noise.seed = static_cast<std::uint64_t>(seed);
  noise.Finish();
  obj.Finish();
  CheckUnder(obj, [&] { p.Validate(n); });
  return p;
}

TrajectoryOptions ReadTrajectory(JsonObject obj, const std::vector<double>& home) {
  TrajectoryOptions t;
  const int nx = static_cast<int>(home.size());
  const std::string type = obj.String("type", "circle");
  if (type == "circle") {
    t.type = TrajectoryType::kCircle;
    t.center = obj.Numbers("center", {}, nx);
    t.radius = obj.Number("radius", t.radius);
    t.period = obj.Number("period", t.period);
    t.start_angle_deg = obj.Number("start_angle_deg", t.start_angle_deg);
  } else if (type == "quintic") {
    t.type = TrajectoryType::kQuintic;
    t.start = obj.Numbers("start", home, nx);
    t.end = obj.Numbers("end", {}, nx);
    if (t.end.empty()) obj.Fail("end", "expected the final pose of the move (" + std::to_string(nx) + " numbers)");
    t.start_time = obj.Number("start_time", t.start_time);
    t.move_time = obj.Number("move_time", t.move_time);
  } else if (type == "sines") {
    t.type = TrajectoryType::kSines;
    t.center = obj.Numbers("center", {}, nx);
    for (JsonObject c : obj.Objects("components")) {
      SineComponent s;
      s.amplitude = c.Numbers("amplitude", {}, nx);
      if (s.amplitude.empty()) c.Fail("amplitude", "expected " + std::to_string(nx) + " amplitudes");
      s.frequency_hz = c.Number("frequency_hz", s.frequency_hz);
      s.phase_deg = c.Numbers("phase_deg", {}, nx);
      c.Finish();
      t.components.push_back(s);
    }
    t.ramp_time = obj.Number("ramp_time", t.ramp_time);
  } else {
    obj.Fail("type", "expected \"circle\", \"quintic\" or \"sines\", got \"" + type + "\"");
  }
  obj.Finish();
  ResolveTrajectory(home, &t);
  CheckUnder(obj, [&] { t.Validate(); });
  return t;
}

RecordingOptions ReadRecording(JsonObject obj) {
  RecordingOptions r;
  r.theta_std = obj.Number("theta_std", r.theta_std);
  r.dtheta_std = obj.Number("dtheta_std", r.dtheta_std);
  r.tau_std = obj.Number("tau_std", r.tau_std);
  const int seed = obj.Integer("seed", static_cast<int>(r.seed));
  if (seed < 0) obj.Fail("seed", "expected a non-negative integer");
  r.seed = static_cast<std::uint64_t>(seed);
  obj.Finish();
  CheckUnder(obj, [&] { r.Validate(); });
  return r;
}

SimOptions ReadSim(JsonObject obj, int nx) {
  SimOptions s;
  const std::string integrator = obj.String("integrator", "rk4");
  if (integrator == "rk4") {
    s.integrator = IntegratorType::kRk4;
  } else if (integrator == "cvode") {
    s.integrator = IntegratorType::kCvode;
  } else {
    obj.Fail("integrator", "expected \"rk4\" or \"cvode\", got \"" + integrator + "\"");
  }
  s.control_rate_hz = obj.Number("control_rate_hz", s.control_rate_hz);
  s.duration = obj.Number("duration", s.duration);
  s.rk4_substeps = obj.Integer("rk4_substeps", s.rk4_substeps);
  s.cvode_rtol = obj.Number("cvode_rtol", s.cvode_rtol);
  s.cvode_atol = obj.Number("cvode_atol", s.cvode_atol);
  std::vector<double> offset{0.01, -0.01, 0.0};
  offset.resize(nx, 0.0);
  s.initial_offset = obj.Numbers("initial_offset", offset, nx);
  s.singularity_threshold = obj.Number("singularity_threshold", s.singularity_threshold);
  s.max_speed = obj.Number("max_speed", s.max_speed);
  obj.Finish();
  CheckUnder(obj, [&] { s.Validate(); });
  return s;
}

FuzzyOptions ReadFuzzy(JsonObject obj, int n) {
  FuzzyOptions f;
  const std::string membership = obj.String("membership", MembershipName(f.membership));
  if (membership == "gaussian") f.membership = MembershipType::kGaussian;
  else if (membership == "triangular") f.membership = MembershipType::kTriangular;
  else obj.Fail("membership", "expected \"gaussian\" or \"triangular\", got \"" + membership + "\"");
  const std::string structure = obj.String("structure", FuzzyStructureName(f.structure));
  if (structure == "grid") f.structure = FuzzyStructure::kGrid;
  else if (structure == "per_joint") f.structure = FuzzyStructure::kPerJoint;
  else obj.Fail("structure", "expected \"grid\" or \"per_joint\", got \"" + structure + "\"");
  const std::string inputs = obj.String("inputs", "s_star");
  if (inputs != "s_star") obj.Fail("inputs", "expected \"s_star\" (the sliding variables), got \"" + inputs + "\"");
  f.count = obj.Integer("count", f.count);
  f.range = obj.Number("range", f.range);
  // Lists of numbers, one per input.
  auto lists = [&](const std::string& key) {
    std::vector<std::vector<double>> out;
    obj.Accept(key);
    if (!obj.Has(key)) return out;
    const nlohmann::json& v = obj.json().at(key);
    if (!v.is_array()) obj.Fail(key, "expected one array of numbers per input, got " + JsonTypeName(v));
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string at = key + "[" + std::to_string(i) + "]";
      if (!v[i].is_array()) obj.Fail(at, "expected an array of numbers, got " + JsonTypeName(v[i]));
      std::vector<double> row;
      for (size_t j = 0; j < v[i].size(); ++j) {
        if (!v[i][j].is_number()) obj.Fail(at + "[" + std::to_string(j) + "]", "expected a number, got " + JsonTypeName(v[i][j]));
        row.push_back(v[i][j].get<double>());
      }
      out.push_back(row);
    }
    return out;
  };
  f.centers = lists("centers");
  f.widths = lists("widths");
  obj.Finish();
  return f;
}

ControllerOptions ReadController(JsonObject obj, int n) {
  ControllerOptions c;
  c.type = obj.String("type", c.type);
  c.note = obj.String("note", "");
  bool known = false;
  std::string names;
  for (const auto& name : ControllerNames()) {
    known = known || name == c.type;
    names += (names.empty() ? "\"" : ", \"") + name + "\"";
  }
  if (!known) obj.Fail("type", "unknown controller \"" + c.type + "\" (expected one of " + names + ")");
  if (c.type == "computed_torque") {
    c.computed_torque.kp = obj.Numbers("kp", std::vector<double>(n, 400.0), n);
    c.computed_torque.kd = obj.Numbers("kd", std::vector<double>(n, 40.0), n);
  } else {
    SlidingModeOptions& g = c.sliding_mode;
    SlidingModeKindOf(c.type, &g.kind);
    g.Lambda = obj.Numbers("Lambda", {}, n);
    g.Gamma = obj.Numbers("Gamma", {}, n);
    if (g.kind != SlidingModeKind::kFassmc) g.K = obj.Numbers("K", {}, n);
    if (g.kind == SlidingModeKind::kSmcBoundaryLayer) g.boundary_layer = obj.Numbers("boundary_layer", {}, n);
    if (g.kind == SlidingModeKind::kSyncSmc || g.kind == SlidingModeKind::kFassmc) {
      g.mu = obj.Number("mu", g.mu);
      g.c = obj.Numbers("c", {}, n);
    }
    if (g.kind == SlidingModeKind::kFassmc) {
      g.eta = obj.Number("eta", g.eta);
      g.leakage = obj.Number("leakage", g.leakage);
      g.w_max = obj.Number("w_max", g.w_max);
      JsonObject fuzzy = obj.Object("fuzzy");
      g.fuzzy = ReadFuzzy(fuzzy, n);
    }
  }
  obj.Finish();
  CheckUnder(obj, [&] { c.Resolve(n); });
  return c;
}

}  // namespace

ControllerOptions ReadControllerObject(JsonObject obj, int num_joints) { return ReadController(std::move(obj), num_joints); }

RobotParams<double> ReadRobot(JsonObject obj) {
  const std::string type = obj.String("type", "3rrr");
  RobotParams<double> p;
  bool known = false;
  for (const auto& name : MechanismNames()) known = known || name == type;
  if (!known) {
    std::string names;
    for (const auto& name : MechanismNames()) names += (names.empty() ? "\"" : ", \"") + name + "\"";
    obj.Fail("type", "unknown mechanism \"" + type + "\" (expected one of " + names + ")");
  }
  DispatchMechanism(type, [&](auto tag) {
    using Mech = typename decltype(tag)::template Of<double>;
    p = Mech::DefaultParams();
  });
  const int n = p.num_chains();
  for (const std::string& name : ScalarFieldNames()) {
    double* field = FindScalarField(&p, name);
    *field = obj.Number(name, *field);
  }
  p.alpha_deg = obj.Numbers("alpha_deg", p.alpha_deg, n);
  p.sigma = obj.Integers("sigma", p.sigma, n);
  const std::vector<double> g = obj.Numbers("gravity", {p.gravity.x(), p.gravity.y()}, 0);
  if (g.size() != 2) obj.Fail("gravity", "expected 2 numbers [m/s^2], got " + std::to_string(g.size()));
  p.gravity = Vec2<double>(g[0], g[1]);
  obj.Finish();
  CheckUnder(obj, [&] { ValidateRobotParams(p, n); });
  return p;
}

Scenario ReadScenario(const std::string& path, const std::string& robot_file) {
  nlohmann::json j = ReadJsonFile(path);
  ReplaceRobot(robot_file, path, &j);
  return ReadScenarioJson(j, path);
}

void ReplaceRobot(const std::string& robot_file, const std::string& path, nlohmann::json* j) {
  if (robot_file.empty()) return;
  const RobotParams<double> robot = ReadRobotOrScenario(robot_file);
  if (!j->is_object()) return;  // ReadScenarioJson says what is wrong with the scenario
  // The scenario's own robot, read as it stands, for its mechanism and joint count.
  const RobotParams<double> own = ReadRobot(JsonObject(j->value("robot", nlohmann::json::object()), path, "robot"));
  if (robot.type != own.type || robot.num_chains() != own.num_chains()) {
    throw ConfigError("--robot: " + robot_file + " is a " + robot.type + " with " + std::to_string(robot.num_chains()) +
                      " joints, the scenario is for a " + own.type + " with " +
                      std::to_string(own.num_chains()));
  }
  (*j)["robot"] = RobotToJson(robot);
}

void ApplyTrajectoryFile(const std::string& file, bool duration_given, Scenario* sc) {
  const nlohmann::json j = ReadJsonFile(file);
  JsonObject top(j, file, "");
  // The duration, allowed in either form.
  const double duration = top.Number("duration", 0.0);
  if (top.Has("duration") && !(duration > 0)) top.Fail("duration", "expected a positive time [s]");
  TrajectoryOptions t;
  if (top.Has("trajectory")) {
    t = ReadTrajectory(top.Object("trajectory"), HomePose(sc->robot.type));
  } else {
    nlohmann::json bare = j;
    bare.erase("duration");
    t = ReadTrajectory(JsonObject(bare, file, ""), HomePose(sc->robot.type));
  }
  sc->trajectory = t;
  sc->trajectory_file = file;
  if (top.Has("duration") && !duration_given) sc->sim.duration = duration;
}

Scenario ReadScenarioJson(const nlohmann::json& j, const std::string& path) {
  JsonObject top(j, path, "");
  // Tuning and validation files are scenarios too: their own sections are
  // read by tune and validate, and left alone here.
  top.Accept("tuning");
  top.Accept("validation");
  Scenario s;
  s.file = path;
  s.description = top.String("description", "");
  s.robot = ReadRobot(top.Object("robot"));
  const int n = NumJoints(s.robot);
  const std::vector<double> home = HomePose(s.robot.type);
  s.plant = ReadPlant(top.Object("plant"), n);
  // The plant's own parameters must make physical sense too.
  {
    JsonObject plant_view(top.json().value("plant", nlohmann::json::object()), path, "plant");
    CheckUnder(plant_view, [&] { ValidateRobotParams(MakePlantParams(s.robot, s.plant), n); });
  }
  s.trajectory = ReadTrajectory(top.Object("trajectory"), home);
  s.sim = ReadSim(top.Object("sim"), static_cast<int>(home.size()));
  s.recording = ReadRecording(top.Object("recording"));
  if (top.Has("controllers")) {
    JsonObject all = top.Object("controllers");
    for (const std::string& name : ControllerNames()) {
      if (!all.Has(name)) continue;
      JsonObject one = all.Object(name);
      if (one.Has("type") && one.json().at("type") != name) one.Fail("type", "must be \"" + name + "\" here, or left out");
      nlohmann::json j = one.json();
      j["type"] = name;
      s.controllers.push_back(ReadController(JsonObject(j, path, one.path()), n));
    }
    all.Finish();
    if (s.controllers.empty()) all.Fail("", "expected at least one controller");
  }
  if (top.Has("controller") || s.controllers.empty()) {
    s.controller = ReadController(top.Object("controller"), n);
    s.has_controller = true;
  }
  top.Finish();
  return s;
}

void ApplyRunOverrides(const std::string& integrator, double duration, Scenario* sc) {
  if (!integrator.empty()) {
    if (integrator == "rk4") sc->sim.integrator = IntegratorType::kRk4;
    else if (integrator == "cvode") sc->sim.integrator = IntegratorType::kCvode;
    else throw ConfigError("--integrator: expected rk4 or cvode, got \"" + integrator + "\"");
  }
  if (duration < 0) throw ConfigError("--duration: expected a positive time [s]");
  if (duration > 0) sc->sim.duration = duration;
}

const ControllerOptions& Scenario::Find(const std::string& name) const {
  for (const auto& c : controllers) {
    if (c.type == name) return c;
  }
  if (has_controller && controller.type == name) return controller;
  std::string names;
  for (const auto& c : controllers) names += (names.empty() ? "" : ", ") + c.type;
  if (has_controller) names += (names.empty() ? "" : ", ") + controller.type;
  throw ConfigError(file + ": no controller \"" + name + "\" in the scenario (it has: " + names + ")");
}

Scenario ReadScenarioVariant(const nlohmann::json& base, JsonObject entry, const std::string& path,
                             const std::string& default_name, std::string* name) {
  *name = entry.String("name", default_name);
  nlohmann::json sj = base;
  for (const char* key : {"controllers", "tuning", "validation"}) sj.erase(key);
  for (const char* key : {"plant", "trajectory", "sim"}) {
    entry.Accept(key);
    if (entry.Has(key)) sj[key] = entry.json().at(key);
  }
  entry.Finish();
  try {
    return ReadScenarioJson(sj, path);
  } catch (const ConfigError& err) {
    // "F: plant.m1: ..." becomes "F: <entry>.plant.m1: ...".
    std::string what = err.what();
    const std::string prefix = path + ": ";
    if (what.rfind(prefix, 0) == 0) what = prefix + entry.path() + "." + what.substr(prefix.size());
    throw ConfigError(what);
  }
}

RobotParams<double> ReadRobotOrScenario(const std::string& path) {
  const nlohmann::json j = ReadJsonFile(path);
  if (j.is_object() && j.contains("robot")) return ReadScenario(path).robot;
  return ReadRobot(JsonObject(j, path, ""));
}

nlohmann::json RobotToJson(const RobotParams<double>& p) {
  nlohmann::json j;
  j["type"] = p.type;
  RobotParams<double> copy = p;
  for (const std::string& name : ScalarFieldNames()) j[name] = *FindScalarField(&copy, name);
  j["alpha_deg"] = p.alpha_deg;
  j["sigma"] = p.sigma;
  j["gravity"] = {p.gravity.x(), p.gravity.y()};
  return j;
}

nlohmann::json ControllerToJson(const ControllerOptions& c) {
  nlohmann::json j{{"type", c.type}};
  if (!c.note.empty()) j["note"] = c.note;
  if (c.type == "computed_torque") {
    j["kp"] = c.computed_torque.kp;
    j["kd"] = c.computed_torque.kd;
    return j;
  }
  const SlidingModeOptions& g = c.sliding_mode;
  j["Lambda"] = g.Lambda;
  j["Gamma"] = g.Gamma;
  if (!g.K.empty()) j["K"] = g.K;
  if (!g.boundary_layer.empty()) j["boundary_layer"] = g.boundary_layer;
  if (g.kind == SlidingModeKind::kSyncSmc || g.kind == SlidingModeKind::kFassmc) {
    j["mu"] = g.mu;
    j["c"] = g.c;
  }
  if (g.kind == SlidingModeKind::kFassmc) {
    j["eta"] = g.eta;
    j["leakage"] = g.leakage;
    j["w_max"] = g.w_max;
    j["fuzzy"] = {{"membership", MembershipName(g.fuzzy.membership)},
                  {"structure", FuzzyStructureName(g.fuzzy.structure)},
                  {"inputs", "s_star"},
                  {"count", g.fuzzy.count},
                  {"range", g.fuzzy.range},
                  {"centers", g.fuzzy.centers},
                  {"widths", g.fuzzy.widths}};
  }
  return j;
}

nlohmann::json TrajectoryToJson(const TrajectoryOptions& t) {
  nlohmann::json tr;
  tr["type"] = TrajectoryTypeName(t.type);
  switch (t.type) {
    case TrajectoryType::kCircle:
      tr["center"] = t.center;
      tr["radius"] = t.radius;
      tr["period"] = t.period;
      tr["start_angle_deg"] = t.start_angle_deg;
      break;
    case TrajectoryType::kQuintic:
      tr["start"] = t.start;
      tr["end"] = t.end;
      tr["start_time"] = t.start_time;
      tr["move_time"] = t.move_time;
      break;
    case TrajectoryType::kSines: {
      tr["center"] = t.center;
      nlohmann::json comps = nlohmann::json::array();
      for (const auto& c : t.components) {
        nlohmann::json cj{{"amplitude", c.amplitude}, {"frequency_hz", c.frequency_hz}};
        if (!c.phase_deg.empty()) cj["phase_deg"] = c.phase_deg;
        comps.push_back(cj);
      }
      tr["components"] = comps;
      tr["ramp_time"] = t.ramp_time;
      break;
    }
  }
  return tr;
}

nlohmann::json ScenarioToJson(const Scenario& s) {
  nlohmann::json j;
  if (!s.description.empty()) j["description"] = s.description;
  j["robot"] = RobotToJson(s.robot);
  nlohmann::json plant = nlohmann::json::object();
  for (const auto& [name, value] : s.plant.overrides) plant[name] = value;
  plant["mass_scale"] = s.plant.mass_scale;
  plant["inertia_scale"] = s.plant.inertia_scale;
  plant["torque_limit"] = s.plant.torque_limit;
  nlohmann::json d = nlohmann::json::object();
  if (!s.plant.disturbance.amplitude.empty()) d["amplitude"] = s.plant.disturbance.amplitude;
  d["frequency_hz"] = s.plant.disturbance.frequency_hz;
  if (!s.plant.disturbance.phase_deg.empty()) d["phase_deg"] = s.plant.disturbance.phase_deg;
  if (!s.plant.disturbance.offset.empty()) d["offset"] = s.plant.disturbance.offset;
  plant["disturbance"] = d;
  plant["noise"] = {{"theta_std", s.plant.noise.theta_std},
                    {"dtheta_std", s.plant.noise.dtheta_std},
                    {"seed", s.plant.noise.seed}};
  j["plant"] = plant;
  j["trajectory"] = TrajectoryToJson(s.trajectory);
  j["sim"] = {{"integrator", IntegratorName(s.sim.integrator)},
              {"control_rate_hz", s.sim.control_rate_hz},
              {"duration", s.sim.duration},
              {"rk4_substeps", s.sim.rk4_substeps},
              {"cvode_rtol", s.sim.cvode_rtol},
              {"cvode_atol", s.sim.cvode_atol},
              {"initial_offset", s.sim.initial_offset},
              {"singularity_threshold", s.sim.singularity_threshold},
              {"max_speed", s.sim.max_speed}};
  j["recording"] = {{"theta_std", s.recording.theta_std},
                    {"dtheta_std", s.recording.dtheta_std},
                    {"tau_std", s.recording.tau_std},
                    {"seed", s.recording.seed}};
  if (s.has_controller) j["controller"] = ControllerToJson(s.controller);
  if (!s.controllers.empty()) {
    nlohmann::json all = nlohmann::json::object();
    for (const auto& c : s.controllers) {
      nlohmann::json cj = ControllerToJson(c);
      cj.erase("type");
      all[c.type] = cj;
    }
    j["controllers"] = all;
  }
  return j;
}

}  // namespace fassmc
