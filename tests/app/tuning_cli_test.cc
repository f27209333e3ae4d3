// tune, gradcheck, validate and --gains as a user meets them: the gradcheck
// table, a short deterministic tuning job against golden metrics (a change
// that moves tuning either way fails), an interrupted tune that still writes its
// best gains, and bad input.
#include <gtest/gtest.h>

#include "app/cli_fixture.h"
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using fassmc::testing::Outcome;

// The digest of a file by coreutils' sha256sum, independent of the program's own.
std::string Sha256sum(const std::string& path) {
  FILE* pipe = ::popen(("sha256sum '" + path + "'").c_str(), "r");
  char digest[65] = {};
  const bool read = pipe && std::fscanf(pipe, "%64s", digest) == 1;
  if (pipe) ::pclose(pipe);
  return read ? digest : "";
}

class TuningCliTest : public fassmc::testing::CliFixture {
 protected:
  std::string With(const std::string& rel, const std::function<void(json&)>& change, const std::string& name) {
    json j = json::parse(std::ifstream(Src(rel)));
    change(j);
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << j.dump(2);
    return path;
  }
};

TEST_F(TuningCliTest, GradcheckWritesTheTableAndAgrees) {
  const std::string cfg = With("experiments/paper/tuning/fassmc.json", [](json& j) {
    j["sim"]["duration"] = 1.0;
    j["tuning"]["tunables"] = {"Lambda", "Gamma", "mu", "c", "eta", "centers", "widths"};
  }, "g.json");
  const std::string out = (dir_ / "grad.json").string();
  const Outcome o = Run("gradcheck --config '" + cfg + "' --out '" + out + "'");
  ASSERT_EQ(o.status, 0) << o.err;
  const json g = json::parse(std::ifstream(out));
  EXPECT_EQ(g["tunables"].size(), 3u + 3 + 1 + 3 + 1 + 15 + 15);
  for (const auto& t : g["tunables"]) {
    for (const char* k : {"name", "ad", "forward", "fd", "rel_error", "rel_error_forward"}) EXPECT_TRUE(t.contains(k)) << k;
  }
  // The default gradient is the adjoint: it agrees with central differences
  // to the check's tolerance and with forward mode to rounding.
  EXPECT_EQ(g["gradient"], "adjoint");
  EXPECT_LT(g["max_rel_error"].get<double>(), 1e-6);
  EXPECT_LT(g["max_rel_error_forward"].get<double>(), 1e-9);
  for (const char* k : {"cost_s", "gradient_s", "forward_s", "fd_s"}) {
    EXPECT_GT(g["timing"][k].get<double>(), 0.0) << k;
  }
  EXPECT_EQ(g["adjoint_memory"]["samples"], 1001);
  EXPECT_NE(o.out.find("widths[2][4]"), std::string::npos);
}

// tuning.gradient chooses the method gradcheck reports as `ad`.
TEST_F(TuningCliTest, GradcheckReportsTheChosenGradientMethod) {
  const std::string cfg = With("experiments/paper/tuning/smc_bl.json", [](json& j) {
    j["sim"]["duration"] = 0.5;
    j["tuning"]["gradient"] = "forward";
  }, "f.json");
  const std::string out = (dir_ / "f_grad.json").string();
  const Outcome o = Run("gradcheck --config '" + cfg + "' --out '" + out + "'");
  ASSERT_EQ(o.status, 0) << o.err;
  const json g = json::parse(std::ifstream(out));
  EXPECT_EQ(g["gradient"], "forward");
  EXPECT_EQ(g["max_rel_error_forward"].get<double>(), 0.0);  // the same Jets twice
  EXPECT_FALSE(g.contains("adjoint_memory"));
  const Outcome bad = Run("gradcheck --config '" +
                          With("experiments/paper/tuning/smc_bl.json", [](json& j) { j["tuning"]["gradient"] = "reverse"; },
                               "bad.json") + "'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("tuning.gradient: unknown gradient method \"reverse\" (expected \"adjoint\", \"forward\" or \"central\")"),
            std::string::npos) << bad.err;
}

// |value - golden| <= rel |golden|, naming the metric and both numbers in full.
void ExpectWithinBand(const std::string& what, double value, double golden, double rel) {
  char numbers[160];
  std::snprintf(numbers, sizeof numbers, "%.17g against the golden %.17g (relative band %g)", value, golden, rel);
  EXPECT_LE(std::abs(value - golden), rel * std::abs(golden)) << what << ": " << numbers;
}

// The golden metrics of tests/regression/smc_bl_short.json (see its golden
// file for how they were produced and what the tolerances mean): the cost at
// the starting gains is deterministic and matches to 1e-12 relative; the
// tuned metrics fall within the golden band on both sides, so tuning that
// gets worse, or better than it should without a new golden file, fails.
TEST_F(TuningCliTest, ARegressionJobReachesItsGoldenMetrics) {
  const std::string out = (dir_ / "gains.json").string();
  const Outcome o = Run("tune --config '" + Src("tests/regression/smc_bl_short.json") + "' --out '" + out + "' --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json g = json::parse(std::ifstream(out));
  const json golden = json::parse(std::ifstream(Src("tests/regression/smc_bl_short.golden.json")));
  const auto& tol = golden["tolerance"];
  EXPECT_EQ(g["stop_reason"], "maxeval");
  ExpectWithinBand("cost_start", g["cost_start"].get<double>(), golden["cost_start"].get<double>(), 1e-12);
  ExpectWithinBand("cost_end", g["cost_end"].get<double>(), golden["cost_end"].get<double>(), tol["cost"].get<double>());
  EXPECT_LT(g["cost_end"].get<double>(), g["cost_start"].get<double>());
  const auto& after = g["scenarios"][0]["metrics_after"];
  ExpectWithinBand("planar_rms_m", after["planar_error_m"]["rms"].get<double>(), golden["planar_rms_m"].get<double>(),
                   tol["planar_rms"].get<double>());
  ExpectWithinBand("chattering_index", after["chattering_index"].get<double>(), golden["chattering_index"].get<double>(),
                   tol["chattering"].get<double>());
  // No tunable ended on a bound: no warning, and no on_bounds.
  EXPECT_FALSE(g.contains("on_bounds"));
  EXPECT_EQ(o.err.find("bound"), std::string::npos) << o.err;
  // The gain set is complete and loads back: simulate runs it.
  for (const char* k : {"controller", "cost_start", "cost_end", "scenarios", "algorithm", "evaluations", "wall_time_s",
                        "stop_reason", "provenance", "tunables", "model"}) {
    EXPECT_TRUE(g.contains(k)) << k;
  }
  // The model is the full robot the controller was tuned on.
  EXPECT_EQ(g["model"]["type"], "3rrr");
  EXPECT_TRUE(g["model"].contains("I_p"));
  EXPECT_TRUE(g["model"].contains("sigma"));
  // Its gradients were the adjoint's (the default), and what one cost is on record.
  EXPECT_EQ(g["gradient"], "adjoint");
  EXPECT_EQ(g["provenance"]["gradient"], "adjoint");
  EXPECT_GT(g["provenance"]["gradient_cost_evaluations"].get<double>(), 1.0);
  // The provenance's digest is the SHA-256 of the configuration file's bytes.
  EXPECT_EQ(g["provenance"]["config_sha256"].get<std::string>(), Sha256sum(Src("tests/regression/smc_bl_short.json")));
  const Outcome sim = Run("simulate --config '" + Src("experiments/paper/paper.json") + "' --gains '" + out + "' --out '" +
                          (dir_ / "sim").string() + "' --no-figures --quiet");
  EXPECT_EQ(sim.status, 0) << sim.err;
}

// A tunable held on a bound of its search is named in a warning (even with
// --quiet) and in the gain set's on_bounds. The regression job's switching
// gains K grow from their start of 0.15; an upper bound of 0.15 holds them
// there, and nothing else.
TEST_F(TuningCliTest, ATunableEndingOnABoundIsWarnedAboutAndListed) {
  const std::string cfg = With("tests/regression/smc_bl_short.json",
                               [](json& j) { j["tuning"]["bounds"]["K"] = {0.0075, 0.15}; }, "tight.json");
  const std::string out = (dir_ / "tight_gains.json").string();
  const Outcome o = Run("tune --config '" + cfg + "' --out '" + out + "' --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json g = json::parse(std::ifstream(out));
  ASSERT_TRUE(g.contains("on_bounds")) << g.dump(2);
  std::set<std::string> named;
  for (const json& b : g["on_bounds"]) {
    const std::string name = b["name"];
    named.insert(name);
    EXPECT_EQ(b["bound"], "upper") << name;
    EXPECT_NEAR(b["value"].get<double>(), 0.15, 1e-12) << name;
    EXPECT_NE(o.err.find("warning: " + name + " ended on its upper bound"), std::string::npos) << o.err;
  }
  EXPECT_EQ(named, (std::set<std::string>{"K[0]", "K[1]", "K[2]"}));
  EXPECT_NE(o.err.find("tuning.bounds.K"), std::string::npos) << "the warning says which bounds to widen: " << o.err;
  // The listed tunables are those whose end is their bound; the others moved freely inside theirs.
  for (const json& t : g["tunables"]) {
    const double end = t["end"], lower = t["lower"], upper = t["upper"];
    EXPECT_EQ(named.count(t["name"]) > 0, std::abs(end - upper) <= 1e-9 * upper) << t.dump();
    EXPECT_GT(end, lower) << t.dump();
  }
  // The gain set with its new field loads back.
  const Outcome sim = Run("simulate --config '" + Src("experiments/paper/paper.json") + "' --gains '" + out +
                          "' --duration 0.1 --out '" + (dir_ / "sim").string() + "' --no-figures --quiet");
  EXPECT_EQ(sim.status, 0) << sim.err;
}

TEST_F(TuningCliTest, AnInterruptedTuneStillWritesItsBestGains) {
  const std::string cfg = With("experiments/paper/tuning/fassmc.json", [](json& j) {
    j["tuning"]["maxeval"] = 100000;
    j["tuning"]["maxtime"] = 600;
  }, "long.json");
  const std::string out = (dir_ / "gains.json").string();
  const pid_t pid = Start({"tune", "--config", cfg, "--out", out, "--quiet"});
  ASSERT_GE(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ::kill(pid, SIGINT);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130);
  ASSERT_TRUE(fs::exists(out));
  const json g = json::parse(std::ifstream(out));
  EXPECT_EQ(g["stop_reason"], "interrupted");
  EXPECT_GE(g["evaluations"].get<int>(), 1);
  EXPECT_LE(g["cost_end"].get<double>(), g["cost_start"].get<double>());
  EXPECT_EQ(g["controller"]["type"], "fassmc");
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left";
  }
}

// kill -9 in the middle of a search, then --resume from the checkpoint: the
// same gain set as a search never stopped (LD_LBFGS is deterministic), from
// fewer new evaluations; --progress has one line per evaluation.
TEST_F(TuningCliTest, AKilledTuneResumesToTheSameGainSet) {
  const std::string cfg = With("tests/regression/smc_bl_short.json", [](json& j) {
    j["tuning"]["maxeval"] = 40;
    j["tuning"]["ftol_rel"] = 0;
    j["tuning"]["xtol_rel"] = 0;
  }, "job.json");
  const std::string full = (dir_ / "full.json").string(), part = (dir_ / "part.json").string();
  const std::string progress = (dir_ / "full.jsonl").string();
  ASSERT_EQ(Run("tune --config '" + cfg + "' --out '" + full + "' --progress '" + progress + "' --quiet").status, 0);
  EXPECT_FALSE(fs::exists(dir_ / "full.checkpoint.json")) << "a finished search removes its checkpoint";
  const json a = json::parse(std::ifstream(full));
  int lines = 0;
  std::ifstream pl(progress);
  for (std::string line; std::getline(pl, line); ++lines) {
    const json p = json::parse(line);
    EXPECT_EQ(p["evaluation"], lines + 1);
    EXPECT_FALSE(p["replayed"].get<bool>());
  }
  EXPECT_EQ(lines, a["evaluations"].get<int>());

  // Killed once the checkpoint holds some evaluations (it is written every five).
  const std::string checkpoint = (dir_ / "part.checkpoint.json").string();
  const pid_t pid = Start({"tune", "--config", cfg, "--out", part, "--quiet"});
  ASSERT_GE(pid, 0);
  int recorded = 0;
  for (int k = 0; k < 12000 && recorded < 10; ++k) {  // up to 4 min: slow under the sanitizers
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      recorded = static_cast<int>(json::parse(std::ifstream(checkpoint))["evaluations"].size());
    } catch (const std::exception&) {
      recorded = 0;  // not written yet (it is renamed into place whole, so never half)
    }
  }
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st));
  ASSERT_GE(recorded, 10);
  ASSERT_FALSE(fs::exists(part)) << "killed before the end";

  const Outcome o = Run("tune --config '" + cfg + "' --out '" + part + "' --resume '" + checkpoint + "' --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json b = json::parse(std::ifstream(part));
  EXPECT_EQ(b["controller"], a["controller"]);
  EXPECT_EQ(b["cost_end"], a["cost_end"]);
  EXPECT_EQ(b["evaluations"], a["evaluations"]);
  EXPECT_EQ(b["stop_reason"], a["stop_reason"]);
  ASSERT_EQ(b["history"].size(), a["history"].size());
  for (size_t k = 0; k < a["history"].size(); ++k) {
    EXPECT_EQ(b["history"][k]["evaluation"], a["history"][k]["evaluation"]);
    EXPECT_EQ(b["history"][k]["best_cost"], a["history"][k]["best_cost"]);
  }
  EXPECT_GE(b["provenance"]["replayed_evaluations"].get<int>(), recorded);
  EXPECT_LT(b["provenance"]["replayed_evaluations"].get<int>(), a["evaluations"].get<int>());

  // A checkpoint of another job is refused, naming the key.
  const std::string other = With("tests/regression/smc_bl_short.json", [](json& j) { j["tuning"]["maxeval"] = 39; }, "other.json");
  json c = json::parse(std::ifstream(full));  // not a checkpoint at all
  std::ofstream((dir_ / "not.json").string()) << c.dump();
  const Outcome not_one = Run("tune --config '" + other + "' --out '" + (dir_ / "o.json").string() + "' --resume '" +
                              (dir_ / "not.json").string() + "' --quiet");
  EXPECT_EQ(not_one.status, 2);
  EXPECT_NE(not_one.err.find("fassmc_tune_checkpoint: missing"), std::string::npos) << not_one.err;
  ASSERT_EQ(Run("tune --config '" + cfg + "' --out '" + part + "' --quiet").status, 0);
  std::ofstream((dir_ / "ck.json").string()) << json{{"fassmc_tune_checkpoint", 1}, {"config_sha256", "0"},
                                                     {"algorithm", "LD_LBFGS"}, {"tunables", json::array()}}.dump();
  const Outcome wrong = Run("tune --config '" + other + "' --out '" + (dir_ / "o.json").string() + "' --resume '" +
                            (dir_ / "ck.json").string() + "' --quiet");
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.err.find("ck.json: config_sha256: the checkpoint is of another tuning file"), std::string::npos)
      << wrong.err;
  EXPECT_FALSE(fs::exists(dir_ / "o.json"));
}

TEST_F(TuningCliTest, ValidateRunsGainSetsWithCvodeAndMonteCarlo) {
  const std::string gains = (dir_ / "smc_bl.json").string();
  ASSERT_EQ(Run("tune --config '" + Src("tests/regression/smc_bl_short.json") + "' --out '" + gains + "' --quiet").status, 0);
  const std::string cfg = With("experiments/paper/tuning/validate.json", [](json& j) {
    j["sim"]["duration"] = 1.0;
    j["validation"]["scenarios"] = {{{"name", "paper"}}, {{"name", "heavy"}, {"plant", {{"mass_scale", 1.5}}}}};
    j["validation"]["monte_carlo"]["samples"] = 3;
  }, "v.json");
  const std::string out = (dir_ / "val").string();
  const Outcome o = Run("validate --config '" + cfg + "' --gains '" + gains + "' --out '" + out + "' --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json m = json::parse(std::ifstream(out + "/metrics.json"));
  EXPECT_EQ(m["scenarios"]["paper"]["smc_bl"]["status"], "ok");
  EXPECT_EQ(m["scenarios"]["heavy"]["smc_bl"]["status"], "ok");
  EXPECT_EQ(m["monte_carlo"]["smc_bl"]["samples"], 3);
  EXPECT_EQ(m["integrator"], "cvode");
  EXPECT_TRUE(fs::exists(out + "/summary.md"));
  EXPECT_TRUE(fs::exists(out + "/paper/smc_bl/log.csv"));
  // The gain set carries its model, and validate says so, per gain set and per run.
  EXPECT_EQ(m["models"]["smc_bl"], gains);
  EXPECT_EQ(m["scenarios"]["paper"]["smc_bl"]["model"], gains);
  // --robot of another mechanism is refused before anything runs.
  const std::string five = (dir_ / "five.json").string();
  std::ofstream(five) << R"({"type": "five_bar"})";
  const Outcome bad = Run("validate --config '" + cfg + "' --gains '" + gains + "' --robot '" + five + "' --out '" + out + "2' --quiet");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--robot: " + five + " is a five_bar"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out + "2"));
}

// The Delta's job (experiments/delta/tuning/) runs as shipped, cut short:
// FASSMC tuned with adjoint gradients on the pick-and-place cycle with its
// payload lowers the cost, and its gain set validates on the held-out cycle
// with CVODE, the payload changes reported.
TEST_F(TuningCliTest, TheDeltasJobTunesAndValidates) {
  const std::string cfg = With("experiments/delta/tuning/fassmc.json", [](json& j) { j["tuning"]["maxeval"] = 3; },
                               "delta_fassmc.json");
  const std::string gains = (dir_ / "delta_fassmc_gains.json").string();
  ASSERT_EQ(Run("tune --config '" + cfg + "' --out '" + gains + "' --quiet").status, 0);
  const json g = json::parse(std::ifstream(gains));
  EXPECT_EQ(g["robot"]["type"], "delta");
  EXPECT_LT(g["cost_end"].get<double>(), g["cost_start"].get<double>());
  EXPECT_EQ(g["provenance"]["gradient"], "adjoint");
  const std::string val = With("experiments/delta/tuning/validate.json", [](json& j) {
    j["validation"]["scenarios"] = {{{"name", "pick_and_place"}}};
    j["validation"]["monte_carlo"]["samples"] = 0;
  }, "delta_validate.json");
  const std::string out = (dir_ / "delta_val").string();
  const Outcome o = Run("validate --config '" + val + "' --gains '" + gains + "' --out '" + out + "' --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json m = json::parse(std::ifstream(out + "/metrics.json"));
  const json& run = m["scenarios"]["pick_and_place"]["fassmc"];
  EXPECT_EQ(run["status"], "ok");
  EXPECT_EQ(run["payload_changes"].size(), 4u);
  EXPECT_LT(run["planar_error_m"]["rms"].get<double>(), 3e-3);
}

// --robot on tune and gradcheck replaces the robot the cost is computed on:
// the base and every tuning scenario's plant.
TEST_F(TuningCliTest, ARobotFileReplacesTheTuningJobsRobot) {
  const std::string cfg = With("tests/regression/smc_bl_short.json", [](json& j) {
    j["sim"]["duration"] = 0.3;
    j["tuning"]["tunables"] = {"Lambda"};
  }, "short.json");
  const std::string heavy = (dir_ / "heavy.json").string();
  std::ofstream(heavy) << R"({"type": "3rrr", "m_p": 2.0, "I_p": 0.02})";
  const std::string a = (dir_ / "a.json").string(), b = (dir_ / "b.json").string();
  ASSERT_EQ(Run("gradcheck --config '" + cfg + "' --out '" + a + "'").status, 0);
  const Outcome o = Run("gradcheck --config '" + cfg + "' --robot '" + heavy + "' --out '" + b + "'");
  ASSERT_EQ(o.status, 0) << o.err;
  const json ga = json::parse(std::ifstream(a)), gb = json::parse(std::ifstream(b));
  EXPECT_NE(ga["cost"].get<double>(), gb["cost"].get<double>());
  EXPECT_LT(gb["max_rel_error"].get<double>(), 1e-6);
  // The gain set of a tune with --robot carries that robot as its model.
  const std::string cfg2 = With("tests/regression/smc_bl_short.json", [](json& j) {
    j["sim"]["duration"] = 0.3;
    j["tuning"]["maxeval"] = 2;
    j["tuning"]["algorithm"] = "LN_BOBYQA";
  }, "tiny.json");
  const std::string gains = (dir_ / "gains.json").string();
  const Outcome t = Run("tune --config '" + cfg2 + "' --robot '" + heavy + "' --out '" + gains + "' --quiet");
  ASSERT_EQ(t.status, 0) << t.err;
  const json g = json::parse(std::ifstream(gains));
  EXPECT_EQ(g["model"]["m_p"], 2.0);
  EXPECT_EQ(g["model"]["I_p"], 0.02);
  EXPECT_EQ(g["provenance"]["robot_file"], heavy);
  const std::string five = (dir_ / "five.json").string();
  std::ofstream(five) << R"({"type": "five_bar"})";
  const Outcome bad = Run("tune --config '" + cfg2 + "' --robot '" + five + "' --out '" + (dir_ / "g2.json").string() + "'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--robot"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "g2.json"));
}

TEST_F(TuningCliTest, BadTuningInputExitsTwoNamingTheKey) {
  struct Case {
    std::string base;
    std::function<void(json&)> change;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"fassmc", [](json& j) { j["tuning"]["bounds"] = {{"Lambda", {10, 1}}}; }, {"tuning.bounds.Lambda", "lower < upper"}},
      {"fassmc", [](json& j) { j["tuning"]["algorithm"] = "LD_NEWTON_MAGIC"; }, {"tuning.algorithm", "unknown algorithm"}},
      {"fassmc", [](json& j) { j["tuning"]["tunables"] = {"Lambda", "K"}; }, {"tuning.tunables", "unknown tunable \"K\""}},
      {"smc", [](json& j) { j["tuning"]["algorithm"] = "LD_LBFGS"; }, {"tuning.algorithm", "needs gradients"}},
      {"fassmc", [](json& j) { j["tuning"]["cost"]["aggregate"] = "max"; }, {"tuning.cost.aggregate"}},
      {"fassmc", [](json& j) { j["tuning"]["scenarios"] = {{{"name", "x"}, {"plant", {{"m1", -1}}}}}; }, {"tuning.scenarios[0].plant.m1"}},
      {"fassmc", [](json& j) { j.erase("tuning"); }, {"tuning"}},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::string cfg = With("experiments/paper/tuning/" + cases[k].base + ".json", cases[k].change, "bad" + std::to_string(k) + ".json");
    const Outcome o = Run("tune --config '" + cfg + "' --out '" + (dir_ / "g.json").string() + "'");
    EXPECT_EQ(o.status, 2) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    for (const auto& n : cases[k].needles) EXPECT_NE(o.err.find(n), std::string::npos) << "'" << n << "' in " << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "g.json"));
  }
  // A gain file for another robot or another controller.
  const std::string gains = (dir_ / "gains.json").string();
  ASSERT_EQ(Run("tune --config '" + Src("tests/regression/smc_bl_short.json") + "' --out '" + gains + "' --quiet").status, 0);
  const Outcome robot = Run("simulate --config '" + Src("experiments/five_bar/five_bar.json") + "' --gains '" + gains +
                            "' --out '" + (dir_ / "s").string() + "'");
  EXPECT_EQ(robot.status, 2);
  EXPECT_NE(robot.err.find("robot.type"), std::string::npos) << robot.err;
  const std::string other = With("tests/regression/smc_bl_short.json", [](json&) {}, "x.json");
  json g = json::parse(std::ifstream(gains));
  g["controller"]["type"] = "fassmc";  // smc_bl's gains under another controller's name
  std::ofstream(gains) << g.dump();
  const Outcome ctrl = Run("simulate --config '" + Src("experiments/paper/paper.json") + "' --gains '" + gains +
                           "' --out '" + (dir_ / "s").string() + "'");
  EXPECT_EQ(ctrl.status, 2);
  EXPECT_NE(ctrl.err.find("controller."), std::string::npos) << ctrl.err;
  const Outcome grad_smc = Run("gradcheck --config '" + Src("experiments/paper/tuning/smc.json") + "'");
  EXPECT_EQ(grad_smc.status, 2);
  // A tuning file is a scenario too: simulate runs its starting controller.
  const Outcome sim = Run("simulate --config '" + Src("experiments/paper/tuning/smc.json") + "' --out '" +
                          (dir_ / "tuning_sim").string() + "' --no-figures --quiet");
  EXPECT_EQ(sim.status, 0) << sim.err;
}

}  // namespace
