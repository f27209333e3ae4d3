// The fassmc command line as a user meets it: the paper scenario runs and
// writes its files, `dynamics` agrees with the library, and every kind of bad
// input exits with status 2 and one line naming the file and the field,
// leaving nothing half-written.
#include <gtest/gtest.h>

#include "app/cli_fixture.h"
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include "io/csv.h"
#include "io/files.h"
#include "io/scenario.h"
#include "models/registry.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;

std::string FindGnuplotForTest() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0 ? "gnuplot" : ""; }

// The whole of a file ("" when it cannot be read).
std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// BASE.png is a PNG (its 8 magic bytes and more) and BASE.svg an SVG document.
void ExpectFigure(const std::string& base) {
  const std::string png = ReadAll(base + ".png"), svg = ReadAll(base + ".svg");
  const std::string magic("\x89PNG\r\n\x1a\n", 8);
  EXPECT_GT(png.size(), magic.size()) << base << ".png is missing or empty";
  EXPECT_EQ(png.compare(0, magic.size(), magic), 0) << base << ".png is not a PNG";
  EXPECT_NE(svg.find("<svg"), std::string::npos) << base << ".svg is missing or not an SVG";
}

using testing::Outcome;

class CliTest : public testing::CliFixture {
 protected:
  // The paper scenario with one change applied to its JSON.
  std::string PaperWith(const std::function<void(nlohmann::json&)>& change, const std::string& name = "s.json") {
    std::ifstream in(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json");
    nlohmann::json j = nlohmann::json::parse(in);
    change(j);
    return Write(name, j.dump(2));
  }

  // Exit status 2, a single line, naming the file and each of `needles`.
  void ExpectBadInput(const std::string& args, const std::string& file,
                      const std::vector<std::string>& needles) {
    const Outcome o = Run(args);
    EXPECT_EQ(o.status, 2) << args << "\n" << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << "one line: " << o.err;
    EXPECT_NE(o.err.find(file), std::string::npos) << "names the file: " << o.err;
    for (const auto& n : needles) EXPECT_NE(o.err.find(n), std::string::npos) << "'" << n << "' in: " << o.err;
  }

  // `dynamics` gives the library's inverse dynamics at states of poses around
  // the home pose: the 3-RRR's, and the Delta's (in space, under gravity).
  template <class Mech>
  CsvTable CheckDynamicsAgainstTheLibrary(const std::string& type, const std::string& name) {
    const ActiveJointModel<Mech> model(Mech::DefaultParams());
    std::ostringstream csv;
    csv << "theta1,theta2,theta3,dtheta1,dtheta2,dtheta3,ddtheta1,ddtheta2,ddtheta3\n";
    std::vector<Vec<double, 3>> expected;
    for (int k = 0; k < 5; ++k) {
      const Vec<double, 3> X = Mech::HomePose() + Vec<double, 3>(0.02 * k, -0.01 * k, 0.03 * k);
      Vec<double, 3> th, dth(0.1 * k, -0.2, 0.3), ddth(1.0, -0.5 * k, 0.25);
      EXPECT_TRUE(model.InverseKinematics(X, &th));
      typename ActiveJointModel<Mech>::Pose q;
      model.CalcPose(th, X, &q);
      expected.push_back(model.CalcInverseDynamics(q, dth, ddth));
      csv << FormatExact(th[0]) << "," << FormatExact(th[1]) << "," << FormatExact(th[2]) << ","
          << dth[0] << "," << dth[1] << "," << dth[2] << "," << ddth[0] << "," << ddth[1] << "," << ddth[2] << "\n";
    }
    const std::string in = Write(name + "_states.csv", csv.str());
    const std::string robot = Write(name + "_robot.json", "{\"type\": \"" + type + "\"}");
    const std::string out = Path(name + "_tau.csv");
    EXPECT_EQ(Run("dynamics --robot '" + robot + "' --in '" + in + "' --out '" + out + "'").status, 0);
    const CsvTable tau = ReadCsv(out);
    EXPECT_EQ(tau.rows.size(), 5u);
    for (size_t k = 0; k < std::min<size_t>(5, tau.rows.size()); ++k)
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(tau.rows[k][i], expected[k][i], 1e-12) << type;
    return tau;
  }
};

TEST_F(CliTest, EverySubcommandHasHelp) {
  for (const std::string sub : {"", "simulate ", "compare ", "dynamics "}) {
    const Outcome o = Run(sub + "--help");
    EXPECT_EQ(o.status, 0) << sub;
    EXPECT_NE(o.out.find("--"), std::string::npos) << sub;
  }
  EXPECT_EQ(Run("simulate").status, 2) << "missing required options";
  EXPECT_EQ(Run("frobnicate").status, 2);
}

// --version: the project's version as CMake declares it, and the commit it
// was built from (12 hex digits, or "unknown" outside a git checkout).
TEST_F(CliTest, VersionPrintsTheProjectVersionAndTheCommit) {
  const Outcome o = Run("--version");
  EXPECT_EQ(o.status, 0) << o.err;
  const std::regex expected(std::regex_replace(FASSMC_PROJECT_VERSION, std::regex(R"(\.)"), R"(\.)") +
                            R"( \(([0-9a-f]{12}|unknown)\)\n)");
  EXPECT_TRUE(std::regex_match(o.out, expected)) << "'" << o.out << "' for version " << FASSMC_PROJECT_VERSION;
  EXPECT_FALSE(std::regex_match("9.9.9 (0123456789ab)\n", expected)) << "the pattern must reject another version";
}

TEST_F(CliTest, SimulateWritesTheLogMetricsAndResolvedConfig) {
  const std::string out = (dir_ / "run").string();
  const Outcome o = Run("simulate --config '" + std::string(FASSMC_SOURCE_DIR) +
                        "/experiments/paper/paper.json' --controller computed_torque --out '" + out + "' --no-figures");
  ASSERT_EQ(o.status, 0) << o.err;
  const CsvTable log = ReadCsv(out + "/log.csv");
  EXPECT_EQ(log.rows.size(), 7001u);
  for (const std::string c : {"t", "theta1", "theta2", "theta3", "dtheta1", "dtheta3", "tau1", "tau3",
                               "x", "y", "phi", "x_d", "y_d", "phi_d"}) {
    EXPECT_TRUE(log.HasColumn(c)) << c;
  }
  // Rows are control samples 1 ms apart; numbers carry 17 significant digits.
  EXPECT_DOUBLE_EQ(log.rows[1][log.Column("t")], 0.001);
  std::ifstream raw(out + "/log.csv");
  std::string header, row;
  std::getline(raw, header);
  std::getline(raw, row);
  std::getline(raw, row);
  EXPECT_GT(row.size(), 200u) << row;
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  EXPECT_EQ(m["status"], "ok");
  for (const std::string j : {"theta1", "theta2", "theta3"}) {
    EXPECT_GT(m["joint_error_rad"][j]["rms"].get<double>(), 0.0);
    EXPECT_GE(m["joint_error_rad"][j]["max"].get<double>(), m["joint_error_rad"][j]["rms"].get<double>());
  }
  EXPECT_GT(m["task_error"]["x"]["max"].get<double>(), 0.005);  // the 1 cm initial offset
  EXPECT_TRUE(m["task_error"].contains("y"));
  // The resolved scenario reads back and runs the same.
  const std::string again = (dir_ / "again").string();
  ASSERT_EQ(Run("simulate --config '" + out + "/config.json' --out '" + again + "' --no-figures --quiet").status, 0);
  const CsvTable log2 = ReadCsv(again + "/log.csv");
  EXPECT_EQ(log2.rows.back(), log.rows.back());
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left";
  }
}

TEST_F(CliTest, DynamicsAgreesWithTheLibrary) {
  CheckDynamicsAgainstTheLibrary<ThreeRrr<double>>("3rrr", "rrr");
  // The Delta's torques carry its weight (about 0.94 N m per arm at home).
  const CsvTable delta = CheckDynamicsAgainstTheLibrary<Delta<double>>("delta", "delta");
  EXPECT_GT(std::abs(delta.rows[0][0]), 0.5);
  // A scenario file serves as the robot too, and without --out the torques go to stdout.
  const Outcome o = Run("dynamics --robot '" + std::string(FASSMC_SOURCE_DIR) +
                        "/experiments/paper/paper.json' --in '" + Path("rrr_states.csv") + "'");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.out.rfind("tau1,tau2,tau3\n", 0), 0u);
}

TEST_F(CliTest, BadScenariosExitTwoNamingTheField) {
  using J = nlohmann::json;
  struct Case {
    std::function<void(J&)> change;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {[](J& j) { j["robot"]["colour"] = "red"; }, {"robot.colour", "unknown key"}},
      {[](J& j) { j["robot"]["m1"] = "heavy"; }, {"robot.m1", "expected a number"}},
      {[](J& j) { j["robot"]["m1"] = -1.0; }, {"robot.m1", "positive mass"}},
      {[](J& j) { j["robot"]["l2"] = 0.0; }, {"robot.l2", "positive length"}},
      {[](J& j) { j["robot"]["type"] = "stewart"; }, {"robot.type", "unknown mechanism"}},
      {[](J& j) { j["robot"]["alpha_deg"] = {90, 210}; }, {"robot.alpha_deg", "expected 3"}},
      {[](J& j) { j["robot"]["gravity"] = {0, 0, -9.81}; }, {"robot.gravity", "expected 2 numbers for a 3rrr"}},
      {[](J& j) { j["plant"]["mass_scale"] = -2; }, {"plant.mass_scale", "positive"}},
      {[](J& j) { j["plant"]["m_p"] = 0; }, {"plant.m_p", "positive mass"}},
      {[](J& j) { j["plant"]["disturbance"]["amplitude"] = {0.1, 0.1}; }, {"plant.disturbance.amplitude", "expected 3"}},
      {[](J& j) { j["trajectory"]["type"] = "spiral"; }, {"trajectory.type", "circle"}},
      {[](J& j) { j["trajectory"]["radius"] = 0.6; }, {"trajectory", "out of reach"}},
      {[](J& j) { j["trajectory"]["radius"] = -0.1; }, {"trajectory.radius", "positive"}},
      {[](J& j) { j["trajectory"]["move_time"] = 1; }, {"trajectory.move_time", "unknown key"}},
      {[](J& j) { j["sim"]["integrator"] = "euler"; }, {"sim.integrator", "rk4"}},
      {[](J& j) { j["sim"]["control_rate_hz"] = 0; }, {"sim.control_rate_hz", "positive"}},
      {[](J& j) { j["sim"]["rk4_substeps"] = 1.5; }, {"sim.rk4_substeps", "integer"}},
      {[](J& j) { j["controller"]["type"] = "pid"; }, {"controller.type", "unknown controller"}},
      {[](J& j) { j["controller"]["kp"] = {1, 2}; }, {"controller.kp", "expected 3"}},
      {[](J& j) { j["controller"]["kd"] = {1, -2, 3}; }, {"controller.kd", "positive"}},
      {[](J& j) { j["extra"] = 1; }, {"extra", "unknown key"}},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::string file = PaperWith(cases[k].change, "bad" + std::to_string(k) + ".json");
    const std::string out = (dir_ / ("out" + std::to_string(k))).string();
    ExpectBadInput("simulate --config '" + file + "' --controller fassmc --out '" + out + "'", file, cases[k].needles);
    EXPECT_FALSE(fs::exists(out + "/log.csv")) << "nothing written for bad input";
  }
  const std::string broken = Write("broken.json", "{\"robot\": {\"m1\": 1.0,}}");
  ExpectBadInput("simulate --config '" + broken + "' --out '" + (dir_ / "o").string() + "'", broken, {"not valid JSON"});
  ExpectBadInput("simulate --config '" + (dir_ / "missing.json").string() + "' --out x", "missing.json", {"cannot open"});
}

TEST_F(CliTest, BadStateFilesExitTwoNamingTheRow) {
  const std::string robot = Write("robot.json", "{}");
  const std::string header = "theta1,theta2,theta3,dtheta1,dtheta2,dtheta3,ddtheta1,ddtheta2,ddtheta3\n";
  Vec<double, 3> th;
  const ActiveJointModel<ThreeRrr<double>> model(ThreeRrr<double>::DefaultParams());
  ASSERT_TRUE(model.InverseKinematics(ThreeRrr<double>::HomePose(), &th));
  const std::string good = FormatExact(th[0]) + "," + FormatExact(th[1]) + "," + FormatExact(th[2]) + ",0,0,0,0,0,0\n";
  struct Case {
    std::string text;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"theta1,theta2,theta3,dtheta1,dtheta2,dtheta3,ddtheta1,ddtheta3\n0,0,0,0,0,0,0,0\n", {"missing column", "ddtheta2"}},
      {header + good + "nan,0,0,0,0,0,0,0,0\n", {"row 3", "theta1", "finite number"}},
      {header + good + good + "1,2,3\n", {"row 4", "expected 9 fields"}},
      {header + good + "0.1,0.2,abc,0,0,0,0,0,0\n", {"row 3", "theta3"}},
      {header + "3,3,3,0,0,0,0,0,0\n", {"row 2", "no pose"}},
      {header, {"no data rows"}},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::string in = Write("states" + std::to_string(k) + ".csv", cases[k].text);
    const std::string out = (dir_ / ("tau" + std::to_string(k) + ".csv")).string();
    ExpectBadInput("dynamics --robot '" + robot + "' --in '" + in + "' --out '" + out + "'", in, cases[k].needles);
    EXPECT_FALSE(fs::exists(out));
  }
  const std::string bad_robot = Write("bad_robot.json", "{\"m2\": -3}");
  const std::string in = Write("ok.csv", header + good);
  ExpectBadInput("dynamics --robot '" + bad_robot + "' --in '" + in + "'", bad_robot, {"m2", "positive mass"});
}

// A plant driven off by a disturbance far beyond what the gains can hold
// stops at a singularity: exit 1, a clear message, and the log so far.
TEST_F(CliTest, ARunThatMeetsASingularityStopsAndKeepsItsLog) {
  const std::string file = PaperWith([](nlohmann::json& j) {
    j["controller"]["kp"] = {1, 1, 1};
    j["controller"]["kd"] = {1, 1, 1};
    j["plant"]["disturbance"] = {{"offset", {3.0, -3.0, 3.0}}};
  });
  const std::string out = (dir_ / "run").string();
  const Outcome o = Run("simulate --config '" + file + "' --out '" + out + "' --no-figures --quiet");
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("the run stopped"), std::string::npos) << o.err;
  const CsvTable log = ReadCsv(out + "/log.csv");
  EXPECT_GT(log.rows.size(), 10u);
  EXPECT_LT(log.rows.size(), 7001u);
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  EXPECT_NE(m["status"], "ok");
  EXPECT_TRUE(m.contains("message"));
}

TEST_F(CliTest, AFiveBarScenarioRuns) {
  const std::string file = Write("five.json", R"({
    "robot": {"type": "five_bar"},
    "trajectory": {"type": "quintic", "end": [0.05, 0.4], "move_time": 1.0},
    "sim": {"duration": 1.5, "integrator": "cvode"},
    "controller": {"type": "computed_torque", "kp": 400, "kd": 40}
  })");
  const std::string out = (dir_ / "five").string();
  const Outcome o = Run("simulate --config '" + file + "' --out '" + out + "' --no-figures");
  ASSERT_EQ(o.status, 0) << o.err;
  const CsvTable log = ReadCsv(out + "/log.csv");
  EXPECT_TRUE(log.HasColumn("tau2"));
  EXPECT_FALSE(log.HasColumn("tau3"));
  EXPECT_FALSE(log.HasColumn("phi"));
  EXPECT_NEAR(log.rows.back()[log.Column("x")], 0.05, 2e-3);
}

// The Delta runs through the same command: a horizontal circle about its
// home pose, from the paper's initial offset, under gravity along -z; its
// gravity has three components, and two are refused naming the key.
TEST_F(CliTest, ADeltaScenarioRuns) {
  const std::string file = Write("delta.json", R"({
    "robot": {"type": "delta"},
    "trajectory": {"type": "circle", "center": [0, 0, -0.8], "radius": 0.05, "period": 2.0},
    "sim": {"duration": 1.0},
    "controller": {"type": "computed_torque", "kp": 400, "kd": 40}
  })");
  const std::string out = (dir_ / "delta").string();
  const Outcome o = Run("simulate --config '" + file + "' --out '" + out + "' --no-figures");
  ASSERT_EQ(o.status, 0) << o.err;
  const CsvTable log = ReadCsv(out + "/log.csv");
  ASSERT_TRUE(log.HasColumn("z"));
  EXPECT_FALSE(log.HasColumn("phi"));
  const auto& last = log.rows.back();
  for (const char* c : {"x", "y", "z"}) {
    EXPECT_NEAR(last[log.Column(c)], last[log.Column(std::string(c) + "_d")], 1e-4) << c;
  }
  const nlohmann::json config = nlohmann::json::parse(std::ifstream(out + "/config.json"));
  EXPECT_EQ(config["robot"]["gravity"], nlohmann::json({0.0, 0.0, -9.81}));
  const std::string planar = Write("delta_planar_gravity.json", R"({
    "robot": {"type": "delta", "gravity": [0, -9.81]},
    "controller": {"type": "computed_torque"}
  })");
  ExpectBadInput("simulate --config '" + planar + "' --out '" + (dir_ / "delta2").string() + "'", planar,
                 {"robot.gravity", "expected 3 numbers for a delta"});
}

// The Delta's pick-and-place cycle (waypoints) with the documented payload (docs/delta.md)
// picked at the end of the first down move and dropped at the end of the
// return: the log carries the payload, the metrics say when it changed, and
// events out of order are refused naming the event.
TEST_F(CliTest, ADeltaPicksAndPlacesAPayload) {
  const std::string file = Write("delta_pick.json", R"({
    "robot": {"type": "delta"},
    "plant": {"payload_events": [{"t": 1.2, "mass": 0.5}, {"t": 2.4, "mass": 0}]},
    "trajectory": {"type": "waypoints",
                   "points": [[-0.1525, 0, -0.8], [-0.1525, 0, -0.775], [0.1525, 0, -0.775], [0.1525, 0, -0.8],
                              [0.1525, 0, -0.775], [-0.1525, 0, -0.775], [-0.1525, 0, -0.8]],
                   "durations": [0.3, 0.6, 0.3, 0.3, 0.6, 0.3]},
    "sim": {"duration": 2.5, "initial_offset": [0, 0, 0]},
    "controller": {"type": "computed_torque", "kp": 400, "kd": 40}
  })");
  const std::string out = (dir_ / "delta_pick").string();
  const Outcome o = Run("simulate --config '" + file + "' --out '" + out + "' --no-figures");
  ASSERT_EQ(o.status, 0) << o.err;
  const CsvTable log = ReadCsv(out + "/log.csv");
  ASSERT_TRUE(log.HasColumn("payload"));
  EXPECT_EQ(log.rows[1199][log.Column("payload")], 0.0);
  EXPECT_EQ(log.rows[1200][log.Column("payload")], 0.5);
  EXPECT_EQ(log.rows[2400][log.Column("payload")], 0.0);
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  ASSERT_EQ(m["payload_changes"].size(), 2u);
  EXPECT_NEAR(m["payload_changes"][0]["t"].get<double>(), 1.2, 1e-12);
  EXPECT_EQ(m["payload_changes"][0]["mass"].get<double>(), 0.5);
  EXPECT_NEAR(m["payload_changes"][1]["t"].get<double>(), 2.4, 1e-12);
  // The model does not know the payload: the tracking error grows while it is carried.
  auto height_error = [&](int row) {
    return std::abs(log.rows[row][log.Column("z")] - log.rows[row][log.Column("z_d")]);
  };
  EXPECT_GT(height_error(1500), 10 * height_error(1100));
  const std::string bad = Write("delta_pick_bad.json", R"({
    "robot": {"type": "delta"},
    "plant": {"payload_events": [{"t": 1.2, "mass": 0.5}, {"t": 0.4, "mass": 0}]},
    "controller": {"type": "computed_torque"}
  })");
  ExpectBadInput("simulate --config '" + bad + "' --out '" + (dir_ / "delta_pick_bad").string() + "'", bad,
                 {"plant.payload_events[1].t", "expected a time after the previous event's"});
}

// The Delta's comparison (experiments/delta/delta.json, in the demo): every
// controller runs the two pick-and-place cycles with the unknown payload to
// the end, the sliding-mode ones within a few millimetres in space; the
// metrics say when the payload changed, the summary speaks of the position
// error with its Z column, and the figures include the side views.
TEST_F(CliTest, CompareRunsEveryControllerOnTheDeltasPickAndPlace) {
  const std::string out = (dir_ / "delta_cmp").string();
  const Outcome o = Run("compare --config '" + std::string(FASSMC_SOURCE_DIR) + "/experiments/delta/delta.json' --out '" + out + "'");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  for (const std::string name : {"smc", "smc_bl", "sync_smc", "fassmc", "computed_torque"}) {
    const auto& c = m["controllers"][name];
    EXPECT_EQ(c["status"], "ok") << name;
    ASSERT_EQ(c["payload_changes"].size(), 4u) << name;
    EXPECT_NEAR(c["payload_changes"][2]["t"].get<double>(), 3.6, 1e-12);
    EXPECT_EQ(c["payload_changes"][2]["mass"].get<double>(), 0.5);
    if (name != "computed_torque") {
      EXPECT_LT(c["planar_error_m"]["rms"].get<double>(), 3e-3) << name;
    }
  }
  // The model-based baseline does not know the payload: centimetres low while it is carried.
  EXPECT_GT(m["controllers"]["computed_torque"]["planar_error_m"]["max"].get<double>(), 0.02);
  std::ifstream summary(out + "/summary.md");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("position RMS [mm]"), std::string::npos);
  EXPECT_NE(text.find("Z RMS [mm]"), std::string::npos);
  if (!FindGnuplotForTest().empty()) {
    for (const char* f : {"xy", "xz", "yz", "z_error"}) EXPECT_TRUE(std::filesystem::exists(out + "/" + f + ".png")) << f;
  }
}

// The paper comparison: every controller stays stable on the paper scenario,
// and compare writes one log per controller, the metrics keyed by name, the
// summary table and the figures.
TEST_F(CliTest, CompareRunsEveryControllerOfThePaperScenario) {
  const std::string out = (dir_ / "cmp").string();
  const Outcome o = Run("compare --config '" + std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json' --out '" + out + "'");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  for (const std::string name : {"smc", "smc_bl", "sync_smc", "fassmc", "computed_torque"}) {
    ASSERT_TRUE(m["controllers"].contains(name)) << name;
    const auto& c = m["controllers"][name];
    EXPECT_EQ(c["status"], "ok") << name;
    EXPECT_LT(c["planar_error_m"]["rms"].get<double>(), 5e-3) << name;
    EXPECT_FALSE(c["settling_time_s"].is_null()) << name << " never settles to 1 mm";
    EXPECT_GT(c["chattering_index"].get<double>(), 0.0);
    const CsvTable log = ReadCsv(out + "/" + name + "/log.csv");
    EXPECT_EQ(log.rows.size(), 7001u);
    const auto& last = log.rows.back();
    EXPECT_LT(std::hypot(last[log.Column("x")] - last[log.Column("x_d")], last[log.Column("y")] - last[log.Column("y_d")]), 1e-3)
        << name;
  }
  EXPECT_TRUE(m["controllers"]["fassmc"].contains("final_W_norm"));
  // The sign term chatters, the fuzzy term does not.
  EXPECT_GT(m["controllers"]["smc"]["chattering_index"].get<double>(),
            10 * m["controllers"]["fassmc"]["chattering_index"].get<double>());
  std::ifstream summary(out + "/summary.md");
  std::stringstream ss;
  ss << summary.rdbuf();
  EXPECT_NE(ss.str().find("| fassmc |"), std::string::npos);
  EXPECT_NE(ss.str().find("What the numbers show"), std::string::npos);
  if (FindGnuplotForTest().empty()) {
    GTEST_SKIP() << "gnuplot is not installed: the figures of compare are not checked (apt-get install gnuplot-nox)";
  }
  for (const std::string f : {"xy", "joint1_error", "joint2_error", "joint3_error", "x_error", "y_error", "torque1"}) {
    ExpectFigure(out + "/" + f);
  }
}

TEST_F(CliTest, CompareFiltersControllersAndRejectsUnknownNames) {
  const std::string paper = std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json";
  const std::string out = (dir_ / "two").string();
  ASSERT_EQ(Run("compare --config '" + paper + "' --out '" + out + "' --controllers smc,fassmc --duration 1 --no-figures --quiet").status, 0);
  EXPECT_TRUE(fs::exists(out + "/smc/log.csv"));
  EXPECT_TRUE(fs::exists(out + "/fassmc/log.csv"));
  EXPECT_FALSE(fs::exists(out + "/sync_smc"));
  const Outcome bad = Run("compare --config '" + paper + "' --out '" + out + "' --controllers smc,fuzzy_pid");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--controllers: unknown controller \"fuzzy_pid\""), std::string::npos) << bad.err;
  const std::string one = PaperWith([](nlohmann::json& j) { j["controllers"].erase("smc_bl"); });
  const Outcome missing = Run("compare --config '" + one + "' --out '" + out + "' --controllers smc_bl");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no controller \"smc_bl\""), std::string::npos) << missing.err;
  const Outcome several = Run("simulate --config '" + paper + "' --out '" + out + "'");
  EXPECT_EQ(several.status, 2);
  EXPECT_NE(several.err.find("--controller"), std::string::npos) << several.err;
}

TEST_F(CliTest, BadControllerGainsExitTwoNamingTheKey) {
  using J = nlohmann::json;
  struct Case {
    std::function<void(J&)> change;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {[](J& j) { j["controllers"]["smc"]["Lambda"] = {5, 5}; }, {"controllers.smc.Lambda", "expected 3"}},
      {[](J& j) { j["controllers"]["sync_smc"]["Gamma"] = {10, 0, 10}; }, {"controllers.sync_smc.Gamma", "positive"}},
      {[](J& j) { j["controllers"]["smc_bl"]["boundary_layer"] = -0.1; }, {"controllers.smc_bl.boundary_layer", "positive"}},
      {[](J& j) { j["controllers"]["sync_smc"]["c"] = {1, 1, 0}; }, {"controllers.sync_smc.c", "positive"}},
      {[](J& j) { j["controllers"]["fassmc"]["K"] = {1, 1, 1}; }, {"controllers.fassmc.K", "unknown key"}},
      {[](J& j) { j["controllers"]["fassmc"]["eta"] = -5; }, {"controllers.fassmc.eta", "non-negative"}},
      {[](J& j) { j["controllers"]["fassmc"]["fuzzy"]["widths"] = {{0.2, 0.2, 0.2, 0.2, 0.2}, {0.2, 0.2, 0, 0.2, 0.2}, {0.2, 0.2, 0.2, 0.2, 0.2}}; },
       {"controllers.fassmc.fuzzy.widths[1][2]", "positive width"}},
      {[](J& j) { j["controllers"]["fassmc"]["fuzzy"]["membership"] = "bell"; }, {"controllers.fassmc.fuzzy.membership"}},
      {[](J& j) { j["controllers"]["fuzzy_pid"] = J::object(); }, {"controllers.fuzzy_pid", "unknown key"}},
      {[](J& j) { j["controllers"]["smc"]["type"] = "fassmc"; }, {"controllers.smc.type"}},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::string file = PaperWith(cases[k].change, "gains" + std::to_string(k) + ".json");
    ExpectBadInput("compare --config '" + file + "' --out '" + (dir_ / "o").string() + "'", file, cases[k].needles);
  }
}

TEST_F(CliTest, TheFiveBarComparisonRunsThroughTheSameControllers) {
  const std::string out = (dir_ / "five").string();
  const Outcome o = Run("compare --config '" + std::string(FASSMC_SOURCE_DIR) +
                        "/experiments/five_bar/five_bar.json' --out '" + out + "' --duration 3");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(out + "/metrics.json"));
  for (const std::string name : {"smc", "smc_bl", "sync_smc", "fassmc", "computed_torque"}) {
    EXPECT_EQ(m["controllers"][name]["status"], "ok") << name;
    EXPECT_LT(m["controllers"][name]["planar_error_after_m"]["rms"].get<double>(), 1e-3) << name;
  }
  if (FindGnuplotForTest().empty()) {
    GTEST_SKIP() << "gnuplot is not installed: the five-bar's figures are not checked (apt-get install gnuplot-nox)";
  }
  ExpectFigure(out + "/joint2_error");
  EXPECT_FALSE(fs::exists(out + "/joint3_error.png")) << "two joints, two joint-error figures";
  EXPECT_FALSE(fs::exists(out + "/joint3_error.svg"));
}

// simulate writes recording.csv: the log's sample instants, true joint
// angles and velocities and the held torques, plus the recording's own
// sensor noise, which neither the state nor the controller ever sees.
TEST_F(CliTest, SimulateWritesARecordingWithItsOwnSensorNoise) {
  const std::string paper = std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json";
  const std::string clean = (dir_ / "clean").string();
  ASSERT_EQ(Run("simulate --config '" + paper + "' --controller computed_torque --out '" + clean + "' --no-figures --quiet").status, 0);
  const CsvTable log = ReadCsv(clean + "/log.csv");
  const CsvTable rec = ReadCsv(clean + "/recording.csv");
  const std::vector<std::string> columns{"t", "theta1", "theta2", "theta3", "dtheta1", "dtheta2", "dtheta3", "tau1", "tau2", "tau3"};
  EXPECT_EQ(rec.header, columns);
  ASSERT_EQ(rec.rows.size(), log.rows.size());
  ASSERT_EQ(rec.rows.size(), 7001u);
  for (size_t k = 0; k < rec.rows.size(); ++k) {
    for (size_t c = 0; c < columns.size(); ++c) ASSERT_EQ(rec.rows[k][c], log.rows[k][log.Column(columns[c])]) << k << " " << columns[c];
  }
  // With noise: only the recording changes, by zero-mean noise of the asked std.
  const double stds[] = {2e-3, 0.05, 0.1};  // theta [rad], dtheta [rad/s], tau [N m]
  const std::string noisy_cfg = PaperWith([&](nlohmann::json& j) {
    j["recording"] = {{"theta_std", stds[0]}, {"dtheta_std", stds[1]}, {"tau_std", stds[2]}, {"seed", 7}};
  });
  const std::string noisy = (dir_ / "noisy").string();
  ASSERT_EQ(Run("simulate --config '" + noisy_cfg + "' --controller computed_torque --out '" + noisy + "' --no-figures --quiet").status, 0);
  const CsvTable log2 = ReadCsv(noisy + "/log.csv");
  const CsvTable rec2 = ReadCsv(noisy + "/recording.csv");
  EXPECT_EQ(log2.rows, log.rows) << "the recording's noise must not reach the state or the controller";
  ASSERT_EQ(rec2.rows.size(), log.rows.size());
  for (int group = 0; group < 3; ++group) {
    for (int i = 0; i < 3; ++i) {
      const int c = 1 + 3 * group + i;
      double sum = 0, sum2 = 0;
      for (size_t k = 0; k < rec2.rows.size(); ++k) {
        const double d = rec2.rows[k][c] - log.rows[k][log.Column(columns[c])];
        sum += d;
        sum2 += d * d;
      }
      const double n = rec2.rows.size(), mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
      EXPECT_NEAR(sd, stds[group], 0.1 * stds[group]) << columns[c];
      EXPECT_LT(std::abs(mean), 5 * stds[group] / std::sqrt(n)) << columns[c];
    }
  }
  for (size_t k = 0; k < rec2.rows.size(); ++k) ASSERT_EQ(rec2.rows[k][0], log.rows[k][0]);
  const nlohmann::json resolved = nlohmann::json::parse(std::ifstream(noisy + "/config.json"));
  EXPECT_EQ(resolved["recording"]["tau_std"], stds[2]);
  EXPECT_EQ(resolved["recording"]["seed"], 7);
  // The same seed gives the same recording (the resolved config reproduces it).
  const std::string again = (dir_ / "again").string();
  ASSERT_EQ(Run("simulate --config '" + noisy + "/config.json' --out '" + again + "' --no-figures --quiet").status, 0);
  EXPECT_EQ(ReadCsv(again + "/recording.csv").rows, rec2.rows);
  // A negative standard deviation is bad input.
  const std::string bad = PaperWith([](nlohmann::json& j) { j["recording"] = {{"tau_std", -0.1}}; }, "bad.json");
  ExpectBadInput("simulate --config '" + bad + "' --controller computed_torque --out '" + (dir_ / "bad").string() + "'", bad,
                 {"recording.tau_std", "non-negative"});
  const std::string unknown = PaperWith([](nlohmann::json& j) { j["recording"] = {{"tau_sd", 0.1}}; }, "unknown.json");
  ExpectBadInput("simulate --config '" + unknown + "' --controller computed_torque --out '" + (dir_ / "bad").string() + "'",
                 unknown, {"recording.tau_sd", "unknown key"});
}

// --trajectory FILE: a bare trajectory object or one under `trajectory`
// (other keys ignored, `duration` used unless --duration is given).
TEST_F(CliTest, ATrajectoryFileReplacesTheScenarios) {
  const std::string paper = std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json";
  const std::string wrapped = Write("excitation.json", R"({
    "description": "written by some other tool", "anything": [1, 2],
    "duration": 0.4,
    "trajectory": {"type": "sines", "center": [0.01, 0.0, 0.0], "ramp_time": 0.2,
                   "components": [{"amplitude": [0.02, 0.02, 0.05], "frequency_hz": 1.5, "phase_deg": [0, 90, 0]}]}
  })");
  const std::string out = (dir_ / "w").string();
  const Outcome o = Run("simulate --config '" + paper + "' --controller computed_torque --trajectory '" + wrapped + "' --out '" +
                        out + "' --no-figures --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const CsvTable log = ReadCsv(out + "/log.csv");
  EXPECT_EQ(log.rows.size(), 401u) << "the file's duration";
  EXPECT_DOUBLE_EQ(log.rows[0][log.Column("x_d")], 0.01) << "the ramp starts on the centre";
  const nlohmann::json resolved = nlohmann::json::parse(std::ifstream(out + "/config.json"));
  EXPECT_EQ(resolved["trajectory"]["type"], "sines");
  EXPECT_EQ(resolved["trajectory"]["ramp_time"], 0.2);
  EXPECT_EQ(resolved["sim"]["duration"], 0.4);
  // --duration wins over the file's; a bare trajectory object works too, in compare as well.
  const std::string bare = Write("bare.json", R"({"type": "circle", "radius": 0.05, "period": 2})");
  const std::string out2 = (dir_ / "b").string();
  ASSERT_EQ(Run("simulate --config '" + paper + "' --controller computed_torque --trajectory '" + wrapped + "' --duration 0.2 --out '" +
                out2 + "' --no-figures --quiet").status, 0);
  EXPECT_EQ(ReadCsv(out2 + "/log.csv").rows.size(), 201u);
  const std::string out3 = (dir_ / "c").string();
  ASSERT_EQ(Run("compare --config '" + paper + "' --controllers smc_bl,computed_torque --trajectory '" + bare +
                "' --duration 0.2 --out '" + out3 + "' --no-figures --quiet").status, 0);
  const CsvTable cmp = ReadCsv(out3 + "/smc_bl/log.csv");
  EXPECT_NEAR(cmp.rows[0][cmp.Column("x_d")], 0.05, 1e-12) << "the bare circle, radius 0.05 about the home pose";
  // Errors name the trajectory file and the field.
  const std::string bad_field = Write("bad_field.json", R"({"trajectory": {"type": "circle", "radius": -1}})");
  ExpectBadInput("simulate --config '" + paper + "' --controller smc --trajectory '" + bad_field + "' --out '" + out + "'", bad_field,
                 {"trajectory.radius", "positive"});
  const std::string bad_key = Write("bad_key.json", R"({"type": "circle", "radius": 0.05, "colour": 1})");
  ExpectBadInput("simulate --config '" + paper + "' --controller smc --trajectory '" + bad_key + "' --out '" + out + "'", bad_key,
                 {"colour", "unknown key"});
  const std::string bad_duration = Write("bad_duration.json", R"({"duration": -2, "trajectory": {"type": "circle"}})");
  ExpectBadInput("simulate --config '" + paper + "' --controller smc --trajectory '" + bad_duration + "' --out '" + out + "'",
                 bad_duration, {"duration", "positive"});
  const std::string far = Write("far.json", R"({"type": "circle", "radius": 0.6})");
  ExpectBadInput("simulate --config '" + paper + "' --controller smc --trajectory '" + far + "' --out '" + out + "'", far,
                 {"out of reach"});
}

// --robot FILE replaces the scenario's robot: the controller's model and the
// base of the plant both change; another mechanism is refused.
TEST_F(CliTest, ARobotFileReplacesTheScenariosRobot) {
  const std::string paper = std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json";
  const std::string heavy = Write("heavy.json", R"({"type": "3rrr", "m_p": 2.0})");
  const std::string base = (dir_ / "base").string(), with = (dir_ / "with").string();
  const std::string common = " --controller computed_torque --duration 0.3 --no-figures --quiet";
  ASSERT_EQ(Run("simulate --config '" + paper + "' --out '" + base + "'" + common).status, 0);
  const Outcome o = Run("simulate --config '" + paper + "' --robot '" + heavy + "' --out '" + with + "'" + common);
  ASSERT_EQ(o.status, 0) << o.err;
  const CsvTable a = ReadCsv(base + "/log.csv"), b = ReadCsv(with + "/log.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  EXPECT_NE(a.rows.back()[a.Column("tau1")], b.rows.back()[b.Column("tau1")]) << "a heavier platform needs other torques";
  const nlohmann::json resolved = nlohmann::json::parse(std::ifstream(with + "/config.json"));
  EXPECT_EQ(resolved["robot"]["m_p"], 2.0);
  EXPECT_EQ(resolved["plant"]["mass_scale"], 1.2) << "the plant's scales still apply, now to the new robot";
  // A scenario file serves as the robot; compare takes --robot too.
  const std::string scen = PaperWith([](nlohmann::json& j) { j["robot"]["m_p"] = 2.0; }, "heavy_scenario.json");
  const std::string cmp = (dir_ / "cmp").string();
  ASSERT_EQ(Run("compare --config '" + paper + "' --controllers computed_torque --robot '" + scen + "' --duration 0.3 --out '" + cmp +
                "' --no-figures --quiet").status, 0);
  EXPECT_EQ(ReadCsv(cmp + "/computed_torque/log.csv").rows, b.rows);
  // Another mechanism, or a robot that makes the plant unphysical, is bad input.
  const std::string five = Write("five.json", R"({"type": "five_bar"})");
  ExpectBadInput("simulate --config '" + paper + "' --robot '" + five + "' --out '" + with + "'" + common, five,
                 {"--robot", "five_bar with 2 joints", "3rrr with 3"});
  ExpectBadInput("compare --config '" + paper + "' --robot '" + five + "' --out '" + cmp + "'", five, {"--robot"});
  const std::string negative = Write("negative.json", R"({"type": "3rrr", "m1": -1})");
  ExpectBadInput("simulate --config '" + paper + "' --robot '" + negative + "' --out '" + with + "'" + common, negative,
                 {"m1", "positive mass"});
}

// A gain set with `model` runs its controller on that model, on the
// scenario's plant; without `model` the controller's model is the scenario's robot.
TEST_F(CliTest, AGainSetsModelIsTheControllersModel) {
  const std::string paper = std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json";
  std::ifstream in(paper);
  const nlohmann::json pj = nlohmann::json::parse(in);
  const Scenario sc = ReadScenario(paper);
  auto gain_set = [&](const std::string& name, const nlohmann::json* model) {
    nlohmann::json g{{"fassmc_gain_set", 1},
                     {"robot", {{"type", "3rrr"}, {"num_joints", 3}}},
                     {"controller", pj["controllers"]["computed_torque"]}};
    g["controller"]["type"] = "computed_torque";
    if (model) g["model"] = *model;
    return Write(name, g.dump(2));
  };
  nlohmann::json same = WriteFields(sc.robot), other = same, five = WriteFields(FiveBar<double>::DefaultParams());
  other["I_p"] = 3 * same["I_p"].get<double>();
  const std::string plain = gain_set("plain.json", nullptr), own = gain_set("own.json", &same),
                    changed = gain_set("changed.json", &other), wrong = gain_set("wrong.json", &five);
  auto run = [&](const std::string& gains, const std::string& name) {
    const std::string out = (dir_ / name).string();
    const Outcome o = Run("simulate --config '" + paper + "' --gains '" + gains + "' --duration 0.3 --out '" + out + "' --no-figures --quiet");
    EXPECT_EQ(o.status, 0) << o.err;
    return out;
  };
  const std::string a = run(plain, "a"), b = run(own, "b"), c = run(changed, "c");
  const CsvTable la = ReadCsv(a + "/log.csv"), lb = ReadCsv(b + "/log.csv"), lc = ReadCsv(c + "/log.csv");
  EXPECT_EQ(la.rows, lb.rows) << "a model equal to the scenario's robot changes nothing";
  EXPECT_NE(la.rows.back()[la.Column("tau1")], lc.rows.back()[lc.Column("tau1")]) << "another I_p, another controller";
  // The plant is the scenario's: the start is the same, and the resolved scenario keeps its robot.
  EXPECT_EQ(la.rows[0][la.Column("theta1")], lc.rows[0][lc.Column("theta1")]);
  const nlohmann::json ma = nlohmann::json::parse(std::ifstream(a + "/metrics.json"));
  const nlohmann::json mc = nlohmann::json::parse(std::ifstream(c + "/metrics.json"));
  EXPECT_EQ(ma["model"], "scenario robot");
  EXPECT_EQ(mc["model"], changed);
  const nlohmann::json resolved = nlohmann::json::parse(std::ifstream(c + "/config.json"));
  EXPECT_EQ(resolved["robot"]["I_p"], same["I_p"]);
  // compare: the same controller model, recorded per controller.
  const std::string cmp = (dir_ / "cmp").string();
  ASSERT_EQ(Run("compare --config '" + paper + "' --controllers computed_torque,smc --gains '" + changed + "' --duration 0.3 --out '" +
                cmp + "' --no-figures --quiet").status, 0);
  EXPECT_EQ(ReadCsv(cmp + "/computed_torque/log.csv").rows, lc.rows);
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(cmp + "/metrics.json"));
  EXPECT_EQ(m["controllers"]["computed_torque"]["model"], changed);
  EXPECT_EQ(m["controllers"]["smc"]["model"], "scenario robot");
  // A model of another mechanism is refused.
  ExpectBadInput("simulate --config '" + paper + "' --gains '" + wrong + "' --out '" + (dir_ / "w").string() + "'", wrong,
                 {"model.type", "five_bar"});
}

}  // namespace
}  // namespace fassmc

namespace fassmc {
namespace {

// A markdown table of a summary: its headings, its rows, and the text after
// it up to the next table.
struct SummaryTableText {
  std::vector<std::string> headings;
  std::vector<std::vector<std::string>> rows;
  std::string after;
};

std::vector<std::string> SummaryCells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line.substr(1));
  std::string cell;
  while (std::getline(in, cell, '|')) {
    const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    if (a != std::string::npos) cells.push_back(cell.substr(a, b - a + 1));
  }
  return cells;
}

std::vector<SummaryTableText> SummaryTables(const std::string& md) {
  std::vector<SummaryTableText> tables;
  std::stringstream in(md);
  std::string line;
  bool in_table = false;
  while (std::getline(in, line)) {
    if (line.rfind("| --- ", 0) == 0) continue;
    if (line.rfind("| ", 0) == 0) {
      if (!in_table) {
        tables.push_back({});
        tables.back().headings = SummaryCells(line);
        in_table = true;
      } else {
        tables.back().rows.push_back(SummaryCells(line));
      }
      continue;
    }
    in_table = false;
    if (line.rfind("#", 0) == 0) continue;
    if (!tables.empty()) tables.back().after += line + "\n";
  }
  return tables;
}

// Every metric a summary's tables print has its leader named under the
// table, and the leader is a row with the lowest number in that column
// among the rows that finished. Returns the leader of each column, by table.
std::vector<std::map<std::string, std::string>> ExpectLeaders(const std::string& md) {
  std::vector<std::map<std::string, std::string>> leaders;
  for (const SummaryTableText& t : SummaryTables(md)) {
    leaders.emplace_back();
    EXPECT_FALSE(t.rows.empty());
    for (size_t k = 1; k < t.headings.size(); ++k) {
      const std::regex line("- Lowest " + std::regex_replace(t.headings[k], std::regex(R"([\[\]\^().*+?])"), R"(\$&)") +
                            R"(: \*\*([^*]+)\*\* \(([^)]*)\)\.)");
      std::smatch m;
      if (!std::regex_search(t.after, m, line)) {
        ADD_FAILURE() << "no leader for \"" << t.headings[k] << "\" in:\n" << t.after;
        continue;
      }
      leaders.back()[t.headings[k]] = m[1];
      double lowest = std::numeric_limits<double>::infinity(), of_leader = std::nan("");
      for (const auto& row : t.rows) {
        if (row[0].find("(stopped") != std::string::npos) continue;
        char* end = nullptr;
        const double v = std::strtod(row[k].c_str(), &end);
        if (end == row[k].c_str()) continue;  // "never", "-": not ranked
        lowest = std::min(lowest, v);
        if (row[0] == m[1].str()) of_leader = v;
      }
      EXPECT_EQ(of_leader, lowest) << t.headings[k] << ": " << m[1] << " is not the lowest";
    }
  }
  return leaders;
}

class LeadersTest : public testing::CliFixture {};

// The comparison's summary names the leader of every column it prints, in
// summary.md and on stdout alike; the whole run and the time after 1 s have
// a leader each, and when they differ the summary says so.
TEST_F(LeadersTest, CompareNamesTheLeaderOfEveryMetric) {
  const std::string out = Path("cmp");
  const Outcome o = Run("compare --config '" + Src("experiments/paper/paper.json") + "' --out '" + out +
                        "' --duration 1.5 --no-figures --threads 2");
  ASSERT_EQ(o.status, 0) << o.err;
  std::ifstream in(out + "/summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto leaders = ExpectLeaders(md);
  ASSERT_EQ(leaders.size(), 1u);
  EXPECT_EQ(leaders[0].size(), 11u) << "every metric of the table";
  EXPECT_NE(o.out.find(md), std::string::npos) << "stdout carries the summary with its leaders";
  const std::string whole = leaders[0].at("planar RMS [mm]"), late = leaders[0].at("planar RMS after 1 s [mm]");
  EXPECT_EQ(md.find("- After 1 s the lowest RMS planar error is") != std::string::npos, whole != late)
      << whole << " / " << late;
}

// validate names the leader of every column of each scenario's table and
// of the Monte Carlo's.
TEST_F(LeadersTest, ValidateNamesTheLeaderOfEveryMetric) {
  std::ifstream seed(Src("tests/fuzz/seeds/gain_set/smc_bl.json"));
  nlohmann::json g = nlohmann::json::parse(seed);
  const std::string a = Write("firm.json", g.dump());
  for (auto& k : g["controller"]["K"]) k = 3 * k.get<double>();
  const std::string b = Write("stiff.json", g.dump());
  std::ifstream vin(Src("experiments/paper/tuning/validate.json"));
  nlohmann::json v = nlohmann::json::parse(vin);
  v["sim"]["duration"] = 1.5;
  v["validation"]["scenarios"] = {{{"name", "paper"}}, {{"name", "heavy"}, {"plant", {{"mass_scale", 1.5}}}}};
  v["validation"]["monte_carlo"]["samples"] = 2;
  const std::string cfg = Write("v.json", v.dump());
  const std::string out = Path("val");
  const Outcome o = Run("validate --config '" + cfg + "' --gains '" + a + "' '" + b + "' --out '" + out +
                        "' --no-figures --threads 2");
  ASSERT_EQ(o.status, 0) << o.err;
  std::ifstream in(out + "/summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto leaders = ExpectLeaders(md);
  ASSERT_EQ(leaders.size(), 3u) << "two scenarios and the Monte Carlo";
  EXPECT_EQ(leaders[0].size(), 7u);
  EXPECT_EQ(leaders[2].size(), 5u);
  EXPECT_NE(o.out.find(md), std::string::npos) << "stdout carries the summary with its leaders";
}

}  // namespace
}  // namespace fassmc
