// Identification from logs as real robots record them: simulate writes a
// logger's file (integer stamps with jitter and dropouts, encoder counts
// from an offset, no velocities, noisy motor currents), identify reads it
// through the config's `log` section and recovers what the log determines;
// the same log in another dialect (semicolons, tabs, comments, other units)
// gives the same result; every malformed log exits 2 naming the file, the
// column and the row.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_fixture.h"
#include "identification/identification_fixture.h"
#include "identification/identify.h"
#include "io/identification_io.h"
#include "io/json_archive.h"
#include "io/scenario.h"
#include "models/mechanisms/five_bar.h"
#include "models/mechanisms/three_rrr.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Outcome;

class RobotLogTest : public testing::CliFixture {
 public:
  using CliFixture::Path;
  using CliFixture::Quote;
  using CliFixture::Src;
  using CliFixture::Write;
  static json ReadJson(const std::string& path) { return json::parse(std::ifstream(path)); }

  // The logger scenario (experiments/paper/identification/record_robot.json) with
  // `edit` applied, written to NAME.json.
  std::string LoggerScenario(const std::string& name, const std::function<void(json&)>& edit = {}) {
    json s = ReadJson(Src("experiments/paper/identification/record_robot.json"));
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
  std::string Trajectory(int variant, int num_task = 3) {
    return Write("trajectory" + std::to_string(variant) + ".json",
                 json{{"trajectory", WriteFields(testing::TestTrajectory(variant, num_task))}}.dump(2));
  }
  using CliFixture::Run;
};

using fassmc::testing::RelErr;

// The RMS of each current column of a logger's file.
std::vector<double> RmsOfCurrents(const std::string& csv, int joints) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // stamp, enc1..n, cur1..n
  std::vector<double> sum(joints, 0.0);
  int n = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(std::stod(x));
    for (int i = 0; i < joints; ++i) sum[i] += f[1 + joints + i] * f[1 + joints + i];
    ++n;
  }
  for (double& v : sum) v = std::sqrt(v / n);
  return sum;
}

// A logger's file of `scenario` (its recording section): 12 s at
// 500 Hz, 2^17 counts per revolution, 20 % stamp jitter, five 50 ms
// dropouts, and currents with noise of 1 % of their RMS (measured on a
// noise-free recording first), along an excitation designed by fassmc
// excite. Identified with `config`; the identified robot and a held-out log
// of the same logger (along the tests' sum of sines) are checked by the caller.
struct LoggerRun {
  RobotParams<double> truth, identified;
  json id;
  identification::Recording held_out;
  identification::IdentifyOptions options;
  std::vector<double> gains, gain_std_errors;  // with a payload log
};

// A `log` section as identify reads it, every default filled in.
json ResolvedLog(const json& section) {
  identification::LogFormat f;
  ReadFields(JsonReader(section, "log", ""), &f);
  return WriteFields(f);
}

// `payload_mass` > 0: the drive gains too. The config's torque scale is then
// the torque constant's nominal value, 0.2 N m/A against the true 0.21 (so
// every gain should come out 1.05), and a second log of the same logger
// carries payload_mass more at the platform.
LoggerRun IdentifyALoggersFile(RobotLogTest* t, json scenario, std::string config, int joints,
                               double payload_mass = 0.0) {
  LoggerRun r;
  json& rec = scenario["recording"];
  EXPECT_EQ(rec.at("rate_hz"), 500);
  EXPECT_EQ(rec.at("counts_per_rev"), 131072);
  EXPECT_EQ(rec.at("jitter"), 0.2);
  EXPECT_EQ(rec.at("dropouts").size(), 5u);
  rec["current_std"] = 0.0;
  const std::string clean = t->Write("clean.json", scenario.dump(2));
  // The excitation as a user makes it: fassmc excite on the robot.
  const std::string excitation = t->Path("excitation.json");
  const Outcome e = t->Run("excite --robot " + RobotLogTest::Quote(clean) + " --out " + RobotLogTest::Quote(excitation) +
                           " --max-evaluations 400 --quiet");
  EXPECT_EQ(e.status, 0) << e.err;
  t->Record(clean, excitation, 12.0, "clean");
  std::vector<double> noise = RmsOfCurrents(t->Path("clean/recording.csv"), joints);
  for (double& v : noise) v *= 0.01;
  rec["current_std"] = noise;
  const std::string noisy = t->Write("noisy.json", scenario.dump(2));
  t->Record(noisy, excitation, 12.0, "excite");
  // The config reads what simulate says the file is (both as identify reads them).
  EXPECT_EQ(ResolvedLog(RobotLogTest::ReadJson(config).at("log")),
            ResolvedLog(RobotLogTest::ReadJson(t->Path("excite/recording_format.json")).at("log")));
  if (payload_mass > 0) {
    json loaded = scenario;
    const double m_p = loaded["plant"].value("m_p", 0.0);
    loaded["plant"]["m_p"] = m_p + payload_mass;
    loaded["recording"]["seed"] = rec.value("seed", 1) + 5;
    t->Record(t->Write("payload.json", loaded.dump(2)), excitation, 12.0, "payload");
    json c = RobotLogTest::ReadJson(config);
    c["log"]["tau"]["scale"] = 0.2;
    c["drive_gains"] = {{"payload_log", "payload/recording.csv"}, {"payload_mass", payload_mass}};
    config = t->Write("identify_gains.json", c.dump(2));  // beside payload/, which it names relatively
  }
  const std::string robot = t->Path("robot.json");
  const Outcome o = t->Run("identify --robot " + RobotLogTest::Quote(noisy) + " --log " +
                           RobotLogTest::Quote(t->Path("excite/recording.csv")) + " --config " + RobotLogTest::Quote(config) +
                           " --out " + RobotLogTest::Quote(t->Path("id.json")) + " --out-robot " +
                           RobotLogTest::Quote(robot) + " --quiet --no-figures");
  EXPECT_EQ(o.status, 0) << o.err;
  r.id = RobotLogTest::ReadJson(t->Path("id.json"));
  r.identified = ReadRobotOrScenario(robot);
  const Scenario sc = ReadScenario(noisy);
  r.truth = MakePlantParams(sc.robot, sc.plant);
  // A held-out log of the same logger (its own noise and jitter).
  rec["seed"] = rec.value("seed", 1) + 12;
  t->Record(t->Write("heldout.json", scenario.dump(2)), t->Trajectory(1, joints), 8.0, "heldout");
  r.options = ReadIdentifyConfig(config);
  r.held_out = ReadRecording(t->Path("heldout/recording.csv"), joints, &*r.options.log);
  if (payload_mass > 0) {
    const json& g = r.id.at("drive_gains");
    r.gains = g.at("gains").get<std::vector<double>>();
    r.gain_std_errors = g.at("std_errors").get<std::vector<double>>();
    EXPECT_NE(r.id.at("identifiability").at("drive_gains_scale").get<std::string>().find("payload"), std::string::npos);
  }
  return r;
}

// The drive gains within 1 % of the truth (1.05), each with a standard error
// that covers the error it has within three.
void ExpectGains(const LoggerRun& r, int joints) {
  ASSERT_EQ(r.gains.size(), static_cast<size_t>(joints));
  for (int i = 0; i < joints; ++i) {
    EXPECT_LT(RelErr(r.gains[i], 1.05), 0.01) << "joint " << i + 1 << ": " << r.gains[i];
    EXPECT_GT(r.gain_std_errors[i], 0.0);
    EXPECT_LT(std::abs(r.gains[i] - 1.05), 3 * r.gain_std_errors[i] + 1e-4) << "joint " << i + 1;
    std::cout << "drive gain " << i + 1 << ": " << 100 * (r.gains[i] - 1.05) / 1.05 << " % (std error "
              << r.gain_std_errors[i] << ")\n";
  }
}

// The preprocessing found the five dropouts, split the log there and
// resampled every segment; the identified robot predicts the held-out log
// within 1.2 times the noise floor (the true parameters through the same
// preprocessing; `within`), while the nominal robot does not.
void ExpectPreprocessedAndPredicted(const LoggerRun& r, const RobotParams<double>& nominal, int joints,
                                    double within = 1.2) {
  EXPECT_FALSE(r.id.at("log").at("has_velocity").get<bool>());
  const json& pre = r.id.at("preprocessing");
  EXPECT_EQ(pre.at("gaps").size(), 5u);
  for (const json& g : pre["gaps"]) {
    EXPECT_EQ(g.at("handled"), "split");
    EXPECT_NEAR(g.at("duration_s").get<double>(), 0.052, 0.003);
  }
  EXPECT_EQ(pre.at("segments").size(), 6u);
  for (const json& s : pre["segments"]) {
    EXPECT_TRUE(s.at("resampled").get<bool>());
    EXPECT_TRUE(s.at("used").get<bool>());
  }
  EXPECT_FALSE(r.held_out.has_velocity());
  const auto ident = identification::PredictTorques(r.identified, r.held_out, r.options.preprocess, 0, &r.gains);
  // The floor: the true parameters on the true torques (the gains' truth).
  const std::vector<double> true_gains(r.gains.empty() ? 0 : joints, 1.05);
  const auto floor = identification::PredictTorques(r.truth, r.held_out, r.options.preprocess, 0, &true_gains);
  const auto off = identification::PredictTorques(nominal, r.held_out, r.options.preprocess, 0, &true_gains);
  for (int i = 0; i < joints; ++i) {
    EXPECT_LT(ident.rms_error[i], within * floor.rms_error[i]) << "joint " << i + 1;
    EXPECT_GT(off.rms_error[i], 2.0 * floor.rms_error[i]) << "the check must be able to fail";
    std::cout << "joint " << i + 1 << ": held-out error " << ident.rms_error[i] / floor.rms_error[i]
              << " x the floor\n";
  }
}

void ExpectWithinOnePercent(const std::vector<std::pair<const char*, std::pair<double, double>>>& combos) {
  for (const auto& [name, v] : combos) {
    EXPECT_LT(RelErr(v.first, v.second), 0.01) << name << ": " << v.first << " against " << v.second;
    std::cout << name << ": " << 100 * (v.first - v.second) / v.second << " %\n";
  }
}

void ExpectThreeRrrCombinations(const LoggerRun& r) {
  const auto want = testing::LumpedOf(r.truth), have = testing::LumpedOf(r.identified);
  ExpectWithinOnePercent({{"active link", {have.active, want.active}},
                          {"coupling", {have.coupling, want.coupling}},
                          {"platform mass", {have.platform_mass, want.platform_mass}},
                          {"platform inertia", {have.platform_inertia, want.platform_inertia}},
                          {"b_v", {r.identified.b_v, r.truth.b_v}},
                          {"f_c", {r.identified.f_c, r.truth.f_c}}});
}

// The 3-RRR: the six combinations a horizontal 3-RRR determines (the
// lumped inertia of the active links, the passive links' coupling, the
// platform's lumped mass and inertia, viscous and Coulomb friction) within 1 %.
TEST_F(RobotLogTest, ALoggersPositionOnlyFileIsIdentifiedWithinOnePercent) {
  const LoggerRun r = IdentifyALoggersFile(this, ReadJson(Src("experiments/paper/identification/record_robot.json")),
                                           Src("experiments/paper/identification/identify_robot.json"), 3);
  ExpectThreeRrrCombinations(r);
  ExpectPreprocessedAndPredicted(r, ThreeRrr<double>::DefaultParams(), 3);
}

// The five-bar: both chains meet at the point P, which carries the payload,
// so the log determines five combinations: the active links' lumped inertia,
// the passive links' coupling, the point mass at P with what the passive
// links put there, and friction.
// The logger scenario and its identify config on the five-bar.
json FiveBarScenario() {
  json s = RobotLogTest::ReadJson(RobotLogTest::Src("experiments/paper/identification/record_robot.json"));
  s["robot"] = {{"type", "five_bar"}};
  s["plant"] = {{"m1", 0.66}, {"r1", 0.13}, {"I1", 0.0034}, {"m2", 0.86}, {"r2", 0.18},
                {"I2", 0.0085}, {"m_p", 0.36}, {"b_v", 0.03}, {"f_c", 0.02}};
  s["sim"]["initial_offset"] = {0, 0};
  s["controller"] = {{"type", "computed_torque"}, {"kp", 400}, {"kd", 40}};
  s["recording"]["encoder_offset"] = {0.1, -0.2};
  return s;
}
json FiveBarConfig() {
  json c = RobotLogTest::ReadJson(RobotLogTest::Src("experiments/paper/identification/identify_robot.json"));
  c["log"]["theta"]["columns"] = {"enc1", "enc2"};
  c["log"]["theta"]["offset"] = {0.1, -0.2};
  c["log"]["tau"]["columns"] = {"cur1", "cur2"};
  c["log"]["tau"]["scale"] = {0.21, 0.21};
  return c;
}

// The five combinations a five-bar determines within 1 %.
void ExpectFiveBarCombinations(const LoggerRun& r) {
  auto lumped = [](const RobotParams<double>& p) {
    const double lambda = p.r2 / p.l2, i2 = p.I2 / (p.l2 * p.l2);
    const double a = p.m2 * (1 - lambda) * (1 - lambda) + i2, b = p.m2 * lambda * (1 - lambda) - i2,
                 c = p.m2 * lambda * lambda + i2;
    return std::array<double, 3>{p.I1 + p.m1 * p.r1 * p.r1 + a * p.l1 * p.l1, b, p.m_p + 2 * c};
  };
  const auto want = lumped(r.truth), have = lumped(r.identified);
  ExpectWithinOnePercent({{"active link", {have[0], want[0]}},
                          {"coupling", {have[1], want[1]}},
                          {"point mass", {have[2], want[2]}},
                          {"b_v", {r.identified.b_v, r.truth.b_v}},
                          {"f_c", {r.identified.f_c, r.truth.f_c}}});
}

TEST_F(RobotLogTest, TheSameOnTheFiveBar) {
  const LoggerRun r = IdentifyALoggersFile(this, FiveBarScenario(), Write("identify_five_bar.json", FiveBarConfig().dump(2)), 2);
  EXPECT_EQ(r.id.at("identifiability").at("at_initial_guess").at("rank"), 5);
  ExpectFiveBarCombinations(r);
  ExpectPreprocessedAndPredicted(r, FiveBar<double>::DefaultParams(), 2);
}

// Currents through torque constants that are not trusted: one gain per
// joint is fitted with the parameters, its scale fixed by a second log with
// 0.5 kg more at the platform. The gains come out within 1 %, the
// combinations still within 1 %; the held-out log, on which the gains' and
// the parameters' errors add, within 1.5 times the floor.
TEST_F(RobotLogTest, DriveGainsFromAKnownPayloadComeOutWithinOnePercent) {
  const LoggerRun r = IdentifyALoggersFile(this, ReadJson(Src("experiments/paper/identification/record_robot.json")),
                                           Src("experiments/paper/identification/identify_robot.json"), 3, 0.5);
  ExpectGains(r, 3);
  ExpectThreeRrrCombinations(r);
  ExpectPreprocessedAndPredicted(r, ThreeRrr<double>::DefaultParams(), 3, 1.5);
}

TEST_F(RobotLogTest, DriveGainsOnTheFiveBarToo) {
  const LoggerRun r =
      IdentifyALoggersFile(this, FiveBarScenario(), Write("identify_five_bar.json", FiveBarConfig().dump(2)), 2, 0.5);
  ExpectGains(r, 2);
  ExpectFiveBarCombinations(r);
  ExpectPreprocessedAndPredicted(r, FiveBar<double>::DefaultParams(), 2, 1.5);
}

// One log, three dialects: the simulator's own columns in SI units; the same
// numbers with semicolons, comment lines, renamed columns, time in
// milliseconds, angles in millidegrees from an offset and torques in
// per-mille of 2 N m; and tabs. Identification gives the same parameters.
TEST_F(RobotLogTest, ALogSectionMapsColumnsUnitsAndSeparators) {
  Record(Src("experiments/paper/identification/record.json"), Src("experiments/paper/identification/heldout_trajectory.json"),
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
    const Outcome o = Run("identify --robot " + Quote(Src("experiments/paper/identification/record.json")) + " --log " +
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
  const std::string config = Src("experiments/paper/identification/identify_robot.json");
  const std::string head = "stamp,enc1,enc2,enc3,cur1,cur2,cur3\n";
  std::string good;
  for (int k = 0; k < 8; ++k) good += std::to_string(2000 * k) + ",-9175,40774,79249,0.1,0.2,0.3\n";
  auto expect_bad = [&](const std::string& name, const std::string& text, const std::string& cfg,
                        const std::vector<std::string>& needles) {
    const std::string log = Write(name, text);
    const std::string named = cfg == config ? log : cfg;  // a config's fault names the config
    const Outcome o = Run("identify --robot " + Quote(Src("experiments/paper/identification/record.json")) + " --log " +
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
