// Identification from logs as real robots record them: simulate writes a
// logger's file (integer stamps with jitter and dropouts, encoder counts
// from an offset, no velocities, noisy motor currents), identify reads it
// through the config's `log` section and recovers what the log determines;
// the same log in another dialect (semicolons, tabs, comments, other units)
// gives the same result; every malformed log exits 2 naming the file, the
// column and the row.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/cli_fixture.h"
#include "identification/identification_fixture.h"
#include "identification/identify.h"
#include "io/identification_io.h"
#include "io/json_archive.h"
#include "io/scenario.h"
#include "models/mechanisms/three_rrr.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Outcome;

class RobotLogTest : public testing::CliFixture {
 protected:
  static std::string Quote(const std::string& s) { return "'" + s + "'"; }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  static json ReadJson(const std::string& path) { return json::parse(std::ifstream(path)); }

  // The logger scenario (experiments/identification/record_robot.json) with
  // `edit` applied, written to NAME.json.
  std::string LoggerScenario(const std::string& name, const std::function<void(json&)>& edit = {}) {
    json s = ReadJson(Src("experiments/identification/record_robot.json"));
    if (edit) edit(s);
    return Write(name + ".json", s.dump(2));
  }
  // A recording of `scenario` along `trajectory` for `duration` s into DIR.
  void Record(const std::string& scenario, const std::string& trajectory, double duration, const std::string& dir) {
    const Outcome o = Run("simulate --config " + Quote(scenario) + " --trajectory " + Quote(trajectory) +
                          " --duration " + std::to_string(duration) + " --out " + Quote(Path(dir)) +
                          " --no-figures --quiet");
    ASSERT_EQ(o.status, 0) << o.err;
  }
  // The excitation of the identification tests as a trajectory file.
  std::string Trajectory(int variant) {
    return Write("trajectory" + std::to_string(variant) + ".json",
                 json{{"trajectory", WriteFields(testing::TestTrajectory(variant))}}.dump(2));
  }
  // The true plant of the record scenarios.
  static RobotParams<double> TruePlant() {
    const Scenario sc = ReadScenario(Src("experiments/identification/record.json"));
    return MakePlantParams(sc.robot, sc.plant);
  }
};

double RelErr(double a, double b) { return std::abs(a - b) / std::abs(b); }

// The log: 12 s at 500 Hz, 2^17 counts per revolution, currents
// with noise of 1 % of their RMS, 20 % stamp jitter, five 50 ms dropouts.
// The six combinations a horizontal 3-RRR determines come out within 1 %
// and the identified robot predicts a held-out log of the same kind within
// 1.2 times the noise floor (the true parameters through the same
// preprocessing), while the nominal robot does not.
TEST_F(RobotLogTest, ALoggersPositionOnlyFileIsIdentifiedWithinOnePercent) {
  const std::string scenario = Src("experiments/identification/record_robot.json");
  const json rec_opt = ReadJson(scenario).at("recording");
  ASSERT_EQ(rec_opt.at("rate_hz"), 500);
  ASSERT_EQ(rec_opt.at("counts_per_rev"), 131072);
  ASSERT_EQ(rec_opt.at("jitter"), 0.2);
  ASSERT_EQ(rec_opt.at("dropouts").size(), 5u);
  Record(scenario, Trajectory(0), 12.0, "excite");
  // The shipped identify config reads what simulate says the file is.
  const std::string config = Src("experiments/identification/identify_robot.json");
  EXPECT_EQ(ReadJson(config).at("log"), ReadJson(Path("excite/recording_format.json")).at("log"));

  const std::string robot = Path("robot.json");
  const Outcome o = Run("identify --robot " + Quote(Src("experiments/identification/record.json")) + " --log " +
                        Quote(Path("excite/recording.csv")) + " --config " + Quote(config) + " --out " +
                        Quote(Path("id.json")) + " --out-robot " + Quote(robot) + " --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json id = ReadJson(Path("id.json"));
  EXPECT_FALSE(id.at("log").at("has_velocity").get<bool>());
  const json& pre = id.at("preprocessing");
  ASSERT_EQ(pre.at("gaps").size(), 5u);
  for (const json& g : pre["gaps"]) {
    EXPECT_EQ(g.at("handled"), "split");
    EXPECT_NEAR(g.at("duration_s").get<double>(), 0.052, 0.003);
  }
  ASSERT_EQ(pre.at("segments").size(), 6u);
  for (const json& s : pre["segments"]) {
    EXPECT_TRUE(s.at("resampled").get<bool>());
    EXPECT_TRUE(s.at("used").get<bool>());
  }

  const RobotParams<double> truth = TruePlant();
  const RobotParams<double> got = ReadRobotOrScenario(robot);
  const auto want = testing::LumpedOf(truth), have = testing::LumpedOf(got);
  const std::vector<std::pair<const char*, std::pair<double, double>>> combos = {
      {"active link", {have.active, want.active}},
      {"coupling", {have.coupling, want.coupling}},
      {"platform mass", {have.platform_mass, want.platform_mass}},
      {"platform inertia", {have.platform_inertia, want.platform_inertia}},
      {"b_v", {got.b_v, truth.b_v}},
      {"f_c", {got.f_c, truth.f_c}}};
  for (const auto& [name, v] : combos) {
    EXPECT_LT(RelErr(v.first, v.second), 0.01) << name << ": " << v.first << " against " << v.second;
    std::cout << name << ": " << 100 * (v.first - v.second) / v.second << " %\n";
  }

  // A held-out log of the same logger (its own noise and jitter).
  Record(LoggerScenario("heldout", [](json& s) { s["recording"]["seed"] = 23; }),
         Src("experiments/identification/heldout_trajectory.json"), 8.0, "heldout");
  const identification::IdentifyOptions opt = ReadIdentifyConfig(config);
  const identification::Recording held = ReadRecording(Path("heldout/recording.csv"), 3, &*opt.log);
  EXPECT_FALSE(held.has_velocity());
  const auto ident = identification::PredictTorques(got, held, opt.preprocess);
  const auto floor = identification::PredictTorques(truth, held, opt.preprocess);
  const auto nominal = identification::PredictTorques(ThreeRrr<double>::DefaultParams(), held, opt.preprocess);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(ident.rms_error[i], 1.2 * floor.rms_error[i]) << "joint " << i + 1;
    EXPECT_GT(nominal.rms_error[i], 2.0 * floor.rms_error[i]) << "the check must be able to fail";
    std::cout << "joint " << i + 1 << ": held-out error " << ident.rms_error[i] / floor.rms_error[i]
              << " x the floor\n";
  }
}

// One log, three dialects: the simulator's own columns in SI units; the same
// numbers with semicolons, comment lines, renamed columns, time in
// milliseconds, angles in millidegrees from an offset and torques in
// per-mille of 2 N m; and tabs. Identification gives the same parameters.
TEST_F(RobotLogTest, ALogSectionMapsColumnsUnitsAndSeparators) {
  Record(Src("experiments/identification/record.json"), Src("experiments/identification/heldout_trajectory.json"),
         3.0, "si");
  std::ifstream in(Path("si/recording.csv"));
  std::string header, line;
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) r.push_back(std::stod(f));
    rows.push_back(r);
  }
  ASSERT_EQ(rows.size(), 3001u);
  const double deg = M_PI / 180.0, offset[3] = {0.3, -0.1, 2.0};
  auto dialect = [&](const std::string& name, char sep) {
    std::ostringstream os;
    os.precision(17);
    os << "# exported by a drive's logger\n# units: ms, mdeg, mdeg/s, permille of 2 N m\n";
    const char* cols[] = {"time_ms", "q1", "q2", "q3", "v1", "v2", "v3", "u1", "u2", "u3"};
    for (int c = 0; c < 10; ++c) os << (c ? std::string(1, sep) : "") << cols[c];
    os << "\n";
    for (size_t k = 0; k < rows.size(); ++k) {
      if (k == 1500) os << "# the operator pressed a key\n";
      const auto& r = rows[k];
      os << r[0] * 1e3;
      for (int i = 0; i < 3; ++i) os << sep << (r[1 + i] - offset[i]) / (1e-3 * deg);
      for (int i = 0; i < 3; ++i) os << sep << r[4 + i] / (1e-3 * deg);
      for (int i = 0; i < 3; ++i) os << sep << r[7 + i] / 2e-3;
      os << "\n";
    }
    return Write(name, os.str());
  };
  const json log = {{"time", {{"column", "time_ms"}, {"scale", 1e-3}}},
                    {"theta", {{"columns", {"q1", "q2", "q3"}}, {"scale", 1e-3 * deg}, {"offset", {0.3, -0.1, 2.0}}}},
                    {"dtheta", {{"columns", {"v1", "v2", "v3"}}, {"scale", 1e-3 * deg}}},
                    {"tau", {{"columns", {"u1", "u2", "u3"}}, {"scale", {2e-3, 2e-3, 2e-3}}}}};
  const std::string config = Write("id_config.json", json{{"log", log}}.dump(2));
  auto identify = [&](const std::string& csv, const std::string& extra) {
    const std::string out = Path(fs::path(csv).stem().string() + ".id.json");
    const Outcome o = Run("identify --robot " + Quote(Src("experiments/identification/record.json")) + " --log " +
                          Quote(csv) + " " + extra + " --out " + Quote(out) + " --quiet --no-figures");
    EXPECT_EQ(o.status, 0) << o.err;
    return ReadJson(out);
  };
  const json si = identify(Path("si/recording.csv"), "");
  for (const auto& [name, sep] : {std::pair<std::string, char>{"semicolons.csv", ';'}, {"tabs.csv", '\t'}}) {
    const json other = identify(dialect(name, sep), "--config " + Quote(config));
    for (const auto& [p, v] : si.at("parameters").items()) {
      const double a = v.at("value"), b = other.at("parameters").at(p).at("value");
      EXPECT_NEAR(b, a, 1e-7 * std::max(1.0, std::abs(a))) << name << ": " << p;
    }
  }
}

// Every malformed log of a logger's kind exits 2 with one line naming the
// file, the column and the row, and writes nothing.
TEST_F(RobotLogTest, MalformedLoggerFilesExitTwoNamingFileColumnAndRow) {
  const std::string config = Src("experiments/identification/identify_robot.json");
  const std::string head = "stamp,enc1,enc2,enc3,cur1,cur2,cur3\n";
  std::string good;
  for (int k = 0; k < 8; ++k) good += std::to_string(2000 * k) + ",-9175,40774,79249,0.1,0.2,0.3\n";
  auto expect_bad = [&](const std::string& name, const std::string& text, const std::string& cfg,
                        const std::vector<std::string>& needles) {
    const std::string log = Write(name, text);
    const std::string named = cfg == config ? log : cfg;  // a config's fault names the config
    const Outcome o = Run("identify --robot " + Quote(Src("experiments/identification/record.json")) + " --log " +
                          Quote(log) + " --config " + Quote(cfg) + " --out " + Quote(Path("id.json")) + " --quiet");
    EXPECT_EQ(o.status, 2) << name << ": " << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << name << ": one line: " << o.err;
    EXPECT_NE(o.err.find(named), std::string::npos) << name << ": names the file: " << o.err;
    for (const auto& n : needles) EXPECT_NE(o.err.find(n), std::string::npos) << name << ": '" << n << "' in: " << o.err;
    EXPECT_FALSE(fs::exists(Path("id.json"))) << name << ": nothing written";
  };
  expect_bad("duplicated.csv", head + good + "14000,-9175,40774,79249,0.1,0.2,0.3\n", config,
             {"stamp: row 10", "a duplicated time stamp"});
  expect_bad("decreasing.csv", head + good + "13000,-9175,40774,79249,0.1,0.2,0.3\n", config,
             {"stamp: row 10", "time decreases"});
  expect_bad("text.csv", head + good + "16000,-9175,x40774,79249,0.1,0.2,0.3\n", config,
             {"row 10", "column enc2", "finite number"});
  expect_bad("empty.csv", "", config, {"empty file"});
  expect_bad("comments_only.csv", "# nothing logged\n", config, {"empty file"});
  expect_bad("renamed.csv", "stamp,e1,e2,e3,cur1,cur2,cur3\n" + good, config, {"row 1", "missing column \"enc1\""});
  // The config's faults name the config and the field.
  json c = ReadJson(config);
  c["log"]["theta"]["scale"] = {1e-4, 1e-4};
  expect_bad("short_scale.csv", head + good, Write("short_scale.json", c.dump()),
             {"log.theta.scale", "expected 3 numbers"});
  c = ReadJson(config);
  c["log"]["tau"]["columns"] = {"cur1", "cur2"};
  expect_bad("two_columns.csv", head + good, Write("two_columns.json", c.dump()), {"log.tau.columns", "expected 3 columns"});
  c = ReadJson(config);
  c["log"]["time"]["scale"] = "us";
  expect_bad("unit.csv", head + good, Write("unit.json", c.dump()), {"log.time.scale", "expected a number"});
}

}  // namespace
}  // namespace fassmc
