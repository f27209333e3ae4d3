// fassmc identify and fassmc excite as a user meets them: a short recording
// of the record scenario identified end to end (what the log determines and
// what it does not, a robot file simulate accepts, torques predicted on a
// second log), an excitation trajectory simulate can follow, and every kind
// of bad log, robot or config exiting with status 2 and one line naming the
// file and what is wrong.
#include <gtest/gtest.h>

#include "app/cli_fixture.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <chrono>
#include <csignal>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using fassmc::testing::Outcome;

class IdentifyCliTest : public fassmc::testing::CliFixture {
 protected:
  static std::string Record() { return Src("experiments/paper/identification/record.json"); }


  // A recording of the record scenario into DIR/recording.csv: `extra` holds
  // the options (--trajectory, --duration); returns the CSV's path.
  std::string Simulate(const std::string& name, const std::string& extra) {
    const std::string out = Path(name);
    const Outcome o = Run("simulate --config " + Quote(Record()) + " " + extra + " --out " + Quote(out) +
                          " --no-figures --quiet");
    EXPECT_EQ(o.status, 0) << o.err;
    return out + "/recording.csv";
  }

  // A 2 s recording along the held-out trajectory (2001 samples at 1 kHz).
  std::string ShortRecording(const std::string& name = "rec") {
    return Simulate(name, "--trajectory " + Quote(Src("experiments/paper/identification/heldout_trajectory.json")) +
                              " --duration 2");
  }

  // The lines of a CSV file (the header first) and back.
  static std::vector<std::string> Lines(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) {
      if (!l.empty()) lines.push_back(l);
    }
    return lines;
  }
  static std::vector<std::string> Fields(const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  }
  static std::string Join(const std::vector<std::string>& f) {
    std::string s;
    for (size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
    return s;
  }
  std::string WriteLines(const std::string& name, const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    return Write(name, text);
  }
  static int ColumnOf(const std::vector<std::string>& lines, const std::string& column) {
    const auto h = Fields(lines.at(0));
    const auto it = std::find(h.begin(), h.end(), column);
    EXPECT_NE(it, h.end()) << column;
    return static_cast<int>(it - h.begin());
  }

  // A copy of the log with `edit` applied to its lines (lines[0] is the header).
  std::string Edited(const std::string& log, const std::string& name,
                     const std::function<void(std::vector<std::string>&)>& edit) {
    std::vector<std::string> lines = Lines(log);
    edit(lines);
    return WriteLines(name, lines);
  }
  // A copy of the log with one field replaced: `row` counts the header as row 1.
  std::string WithField(const std::string& log, const std::string& name, int row, const std::string& column,
                        const std::string& value) {
    return Edited(log, name, [&](std::vector<std::string>& lines) {
      auto f = Fields(lines.at(row - 1));
      f.at(ColumnOf(lines, column)) = value;
      lines[row - 1] = Join(f);
    });
  }
  // A copy of the log without the named columns.
  std::string Without(const std::string& log, const std::string& name, const std::vector<std::string>& columns) {
    return Edited(log, name, [&](std::vector<std::string>& lines) {
      std::vector<int> drop;
      for (const auto& c : columns) drop.push_back(ColumnOf(lines, c));
      for (auto& l : lines) {
        const auto f = Fields(l);
        std::vector<std::string> kept;
        for (int i = 0; i < static_cast<int>(f.size()); ++i) {
          if (std::find(drop.begin(), drop.end(), i) == drop.end()) kept.push_back(f[i]);
        }
        l = Join(kept);
      }
    });
  }

  std::string Identify(const std::string& log, const std::string& extra = "") {
    return "identify --robot " + Quote(Record()) + " --log " + Quote(log) + " --out " + Quote(Path("id.json")) +
           " --quiet " + extra;
  }

  // Exit status 2, a single line, naming the file and each of `needles`;
  // nothing written.
  void ExpectBadInput(const std::string& args, const std::string& file, const std::vector<std::string>& needles) {
    const Outcome o = Run(args);
    EXPECT_EQ(o.status, 2) << args << "\n" << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << "one line: " << o.err;
    EXPECT_NE(o.err.find(file), std::string::npos) << "names " << file << ": " << o.err;
    for (const auto& n : needles) EXPECT_NE(o.err.find(n), std::string::npos) << "'" << n << "' in: " << o.err;
    EXPECT_FALSE(fs::exists(Path("id.json"))) << "nothing written on bad input";
  }
};

// A 3 s recording of a plant that differs from the nominal robot: the fit is
// near exact, the rank is the 6 combinations a horizontal 3-RRR determines,
// the parameters that lump into others are reported as such, and the
// identified robot is a robot file simulate accepts; a second log validates it.
TEST_F(IdentifyCliTest, IdentifiesARecordingEndToEnd) {
  const std::string log =
      Simulate("a", "--trajectory " + Quote(Src("experiments/paper/identification/heldout_trajectory.json")) +
                        " --duration 3");
  const std::string held_out = Simulate("v", "--duration 2.5");  // the scenario's circle
  const std::string robot = Path("robot.json");
  const Outcome o = Run(Identify(log, "--out-robot " + Quote(robot) + " --validate " + Quote(held_out)));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(o.out.empty()) << "--quiet: " << o.out;

  const json id = json::parse(std::ifstream(Path("id.json")));
  ASSERT_TRUE(id.at("parameters").is_object());
  EXPECT_EQ(id["parameters"].size(), 10u);
  for (const auto& [name, p] : id["parameters"].items()) {
    EXPECT_TRUE(p.at("status").is_string()) << name;
    EXPECT_TRUE(p.at("value").is_number()) << name;
  }
  EXPECT_EQ(id.at("identifiability").at("at_initial_guess").at("rank"), 6)
      << "a horizontal plane: the passive link lumps into the active link and the platform";
  EXPECT_TRUE(id.at("base_parameters").is_array());
  EXPECT_FALSE(id["base_parameters"].empty());
  const json& r2 = id.at("fit").at("r_squared");
  ASSERT_EQ(r2.size(), 3u);
  for (const auto& r : r2) EXPECT_GT(r.get<double>(), 0.999);
  for (const std::string n : {"m1", "r1", "r2"}) {
    EXPECT_EQ(id["parameters"][n]["status"], "not identifiable") << n;
    EXPECT_TRUE(id["parameters"][n]["std_error"].is_null()) << n;
  }
  // Its warnings are said on stderr, --quiet or not, one prefixed line each.
  ASSERT_FALSE(id.at("warnings").empty());
  for (const auto& w : id["warnings"]) {
    EXPECT_NE(o.err.find("fassmc identify: warning: " + w.get<std::string>() + "\n"), std::string::npos) << o.err;
  }
  ASSERT_TRUE(id.contains("validation"));
  EXPECT_EQ(id["validation"].at("rms_error_nm").size(), 3u);
  EXPECT_EQ(id["validation"].at("log"), held_out);
  // The compared torques beside ID.json: measured and model per joint.
  for (const char* f : {"id.fit.csv", "id.validation.csv"}) {
    ASSERT_TRUE(fs::exists(Path(f))) << f;
    EXPECT_EQ(Fields(Lines(Path(f)).front()).size(), 7u) << f;
  }

  // The identified robot is a valid robot file.
  const Outcome s = Run("simulate --config " + Quote(Record()) + " --robot " + Quote(robot) +
                        " --duration 0.3 --out " + Quote(Path("b")) + " --no-figures --quiet");
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_TRUE(fs::exists(Path("b") + "/recording.csv"));
}

// Every defect of a log is one line naming the file, the column and the row.
TEST_F(IdentifyCliTest, BadLogsExitTwoNamingTheColumnAndRow) {
  const std::string log = ShortRecording();
  const std::vector<std::string> lines = Lines(log);
  ASSERT_EQ(lines.size(), 2002u) << "header and 2001 samples";
  const int t = ColumnOf(lines, "t");

  // (a) Time that goes back: rows 11 and 12 (the header is row 1) swapped.
  const std::string back = Edited(log, "back.csv", [&](std::vector<std::string>& l) {
    auto a = Fields(l[10]), b = Fields(l[11]);
    std::swap(a[t], b[t]);
    l[10] = Join(a);
    l[11] = Join(b);
  });
  ExpectBadInput(Identify(back), back, {"t: row 12", "time decreases"});

  // (b) A duplicated time stamp (a logger writing a line twice).
  const std::string twice = Edited(log, "twice.csv", [&](std::vector<std::string>& l) {
    auto a = Fields(l[19]), b = Fields(l[20]);  // rows 20 and 21
    b[t] = a[t];
    l[20] = Join(b);
  });
  ExpectBadInput(Identify(twice), twice, {"t: row 21", "a duplicated time stamp"});

  // (c) A value that is not a number, found by the CSV reader.
  const std::string nan = WithField(log, "nan.csv", 31, "tau2", "nan");
  ExpectBadInput(Identify(nan), nan, {"row 31", "column tau2", "finite number", "nan"});

  // (d) A missing column.
  const std::string missing = Without(log, "missing.csv", {"dtheta2"});
  ExpectBadInput(Identify(missing), missing, {"missing column", "dtheta2"});
  const std::string no_angles = Without(log, "no_angles.csv", {"theta1", "theta2", "theta3"});
  ExpectBadInput(Identify(no_angles), no_angles, {"missing column", "theta1"});

  // (e) A log shorter than the filter needs.
  const std::string shorter = Edited(log, "short.csv", [](std::vector<std::string>& l) { l.resize(201); });
  ExpectBadInput(Identify(shorter), shorter, {"t: the log has 200 samples", "fewer than", "filter"});

  // (f) A log of another number of joints.
  const std::string two = Without(log, "two.csv", {"theta3", "dtheta3", "tau3"});
  ExpectBadInput(Identify(two), two, {"the log has 2 joints", "the robot has 3"});
}

// A robot that is not the one the log was recorded on.
TEST_F(IdentifyCliTest, ARobotThatDisagreesWithTheLogExitsTwo) {
  const std::string log = ShortRecording();
  // Another geometry: the logged angles have no pose.
  const std::string small = Write("small.json", R"({"type": "3rrr", "l1": 0.2, "l2": 0.3})");
  ExpectBadInput("identify --robot " + Quote(small) + " --log " + Quote(log) + " --out " + Quote(Path("id.json")) +
                     " --quiet",
                 log, {"theta: row 2:", "the robot's geometry"});
  // Another mechanism: a five-bar has two joints.
  const std::string five_bar = Write("five_bar.json", R"({"type": "five_bar"})");
  ExpectBadInput("identify --robot " + Quote(five_bar) + " --log " + Quote(log) + " --out " +
                     Quote(Path("id.json")) + " --quiet",
                 log, {"the log has 3 joints", "the robot has 2"});
}

// The identification config is strict.
TEST_F(IdentifyCliTest, BadConfigsExitTwoNamingTheField) {
  const std::string log = ShortRecording();
  const std::string unknown = Write("unknown.json", R"({"method": "equation_error", "cutoff_hz": 3})");
  ExpectBadInput(Identify(log, "--config " + Quote(unknown)), unknown, {"cutoff_hz", "unknown key"});
  const std::string m9 = Write("m9.json", R"({"free": ["m1", "m9"]})");
  ExpectBadInput(Identify(log, "--config " + Quote(m9)), m9, {"free", "unknown parameter \"m9\""});
  const std::string magic = Write("magic.json", R"({"method": "magic"})");
  ExpectBadInput(Identify(log, "--config " + Quote(magic)), magic, {"method", "\"magic\""});
  const std::string filter = Write("filter.json", R"({"filter": {"order": 0}})");
  ExpectBadInput(Identify(log, "--config " + Quote(filter)), filter, {"filter.order"});
  // A cut-off the log's rate cannot carry is found only with the log, and still named as the config's field.
  const std::string nyquist = Write("nyquist.json", R"({"filter": {"cutoff_hz": 600}})");
  ExpectBadInput(Identify(log, "--config " + Quote(nyquist)), nyquist, {"filter.cutoff_hz", "half the sample rate"});
}

// excite designs a trajectory no worse than its random start, in the file
// format simulate --trajectory reads.
TEST_F(IdentifyCliTest, ExciteWritesATrajectorySimulateFollows) {
  const std::string traj = Path("t.json");
  const Outcome o = Run("excite --robot " + Quote(Record()) + " --out " + Quote(traj) +
                        " --max-evaluations 60 --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(o.out.empty()) << "--quiet: " << o.out;
  const json t = json::parse(std::ifstream(traj));
  EXPECT_EQ(t.at("trajectory").at("type"), "sines");
  EXPECT_EQ(t.at("duration"), 12.0);
  EXPECT_LE(t.at("design").at("condition_number").get<double>(),
            t["design"].at("initial_condition_number").get<double>());
  const Outcome s = Run("simulate --config " + Quote(Record()) + " --trajectory " + Quote(traj) +
                        " --duration 0.5 --out " + Quote(Path("c")) + " --no-figures --quiet");
  EXPECT_EQ(s.status, 0) << s.err;

  const Outcome bad = Run("excite --robot " + Quote(Record()) + " --out " + Quote(Path("bad.json")) +
                          " --harmonics 0 --quiet");
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_NE(bad.err.find("--harmonics"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(Path("bad.json")));
}

// The Delta through excite, simulate and identify: the design is no worse
// than its start, and the log it makes determines six combinations (four
// inertial, b_v and f_c) of the ten parameters.
TEST_F(IdentifyCliTest, TheDeltaIsExcitedRecordedAndIdentifiedToRankSix) {
  const std::string record = Src("experiments/delta/identification/record.json"), traj = Path("delta.json");
  Outcome o = Run("excite --robot " + Quote(record) + " --out " + Quote(traj) + " --max-evaluations 60 --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json t = json::parse(std::ifstream(traj));
  EXPECT_EQ(t.at("trajectory").at("components").at(0).at("amplitude").size(), 3u);
  EXPECT_LE(t.at("design").at("condition_number").get<double>(),
            t["design"].at("initial_condition_number").get<double>());
  o = Run("simulate --config " + Quote(record) + " --trajectory " + Quote(traj) + " --duration 6 --out " +
          Quote(Path("rec")) + " --no-figures --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  o = Run("identify --robot " + Quote(record) + " --log " + Quote(Path("rec/recording.csv")) + " --out " +
          Quote(Path("id.json")) + " --no-figures --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  const json id = json::parse(std::ifstream(Path("id.json")));
  EXPECT_EQ(id.at("identifiability").at("at_initial_guess").at("rank"), 6);
  EXPECT_EQ(id["identifiability"]["at_initial_guess"].at("free").size(), 10u);
}

TEST_F(IdentifyCliTest, IdentifyAndExciteHaveHelp) {
  const Outcome o = Run("identify --help");
  EXPECT_EQ(o.status, 0);
  EXPECT_NE(o.out.find("--log"), std::string::npos) << o.out;
  const Outcome e = Run("excite --help");
  EXPECT_EQ(e.status, 0);
  EXPECT_NE(e.out.find("--max-evaluations"), std::string::npos) << e.out;
  EXPECT_EQ(Run("identify --robot " + Quote(Record())).status, 2) << "missing required options";
}

// Runs fassmc with `args`, sends SIGINT after `ms`, and returns the exit status.
int RunAndInterrupt(const std::vector<std::string>& args, int ms) {
  std::vector<char*> argv{const_cast<char*>(FASSMC_BINARY)};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execv(FASSMC_BINARY, argv.data());
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  ::kill(pid, SIGINT);
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST_F(IdentifyCliTest, InterruptedJobsStillWriteWhatTheyHave) {
  // The excitation search: the best design within the limits so far.
  const std::string traj = Path("t.json");
  EXPECT_EQ(RunAndInterrupt({"excite", "--robot", Record(), "--out", traj, "--max-evaluations", "1000000", "--quiet"},
                            1500),
            130);
  ASSERT_TRUE(fs::exists(traj));
  const json t = json::parse(std::ifstream(traj));
  EXPECT_EQ(t["design"]["stop"], "interrupted");
  EXPECT_LE(t["design"]["condition_number"].get<double>(), t["design"]["initial_condition_number"].get<double>());
  // The output-error fit (about 10 s on this 6 s log): the point it reached.
  const std::string log = Simulate("long", "--trajectory " + Quote(Src("experiments/paper/identification/heldout_trajectory.json")) +
                                               " --duration 6");
  const std::string cfg = Write("oe.json", R"({"method": "output_error", "max_iterations": 1000})");
  const std::string id = Path("id.json");
  EXPECT_EQ(RunAndInterrupt({"identify", "--robot", Record(), "--log", log, "--config", cfg, "--out", id, "--quiet"},
                            1500),
            130);
  ASSERT_TRUE(fs::exists(id));
  const json r = json::parse(std::ifstream(id));
  EXPECT_TRUE(r["interrupted"].get<bool>());
  EXPECT_LE(r["solver"]["final_cost"].get<double>(), r["solver"]["initial_cost"].get<double>());
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left";
  }
}

}  // namespace
