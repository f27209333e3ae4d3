// fassmc study and merge: bad study files name their key; the short study
// gives one front.json however it runs (threads, mpirun -n 2, two shards
// merged, stopped and resumed); a worker rank killed mid-study loses nothing;
// the summary names the leader of every metric it prints.
// And the other jobs that go to MPI ranks: tune's multistarts, validate's
// Monte Carlo.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/cli_fixture.h"

namespace fassmc::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class StudyTest : public CliFixture {
 protected:
  // The short study, changed by `edit`, written to the test's folder.
  std::string Short(const std::string& name, const std::function<void(json&)>& edit = nullptr) {
    json j = json::parse(Read(Src("tests/regression/study_short.json")));
    if (edit) edit(j);
    return Write(name, j.dump(2));
  }
  Outcome Study(const std::string& config, const std::string& out, const std::string& more = "") {
    return Run("study --config " + Quote(config) + " --out " + Quote(out) + " --quiet --no-figures " + more);
  }
  void ExpectBadStudy(const std::function<void(json&)>& edit, const std::string& key) {
    const std::string f = Short("bad.json", edit);
    const Outcome o = Study(f, Path("out"));
    EXPECT_EQ(o.status, 2) << key << ": " << o.err;
    EXPECT_NE(o.err.find(f + ": " + key), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(Path("out/front.json")));
  }
  // Polls until `done` holds, or 240 s have passed (instrumented builds are slow).
  static void WaitFor(const std::function<bool()>& done) {
    const auto t0 = std::chrono::steady_clock::now();
    while (!done() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(240)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  static int Records(const std::string& dir) {
    int n = 0;
    if (!fs::exists(dir + "/jobs")) return 0;
    for (const auto& e : fs::recursive_directory_iterator(dir + "/jobs")) n += e.is_regular_file() ? 1 : 0;
    return n;
  }
  // The pid of the fassmc rank `rank` among mpirun's children.
  static pid_t RankPid(pid_t mpirun, int rank) {
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      const std::string env = Read(e.path().string() + "/environ");
      const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
      const std::string stat = Read(e.path().string() + "/stat");
      const size_t close = stat.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream in(stat.substr(close + 2));
      char state;
      pid_t ppid = 0;
      in >> state >> ppid;
      if (ppid != mpirun) continue;
      for (size_t at = 0; (at = env.find(want, at)) != std::string::npos; at += want.size()) {
        if ((at == 0 || env[at - 1] == '\0') && (at + want.size() == env.size() || env[at + want.size()] == '\0')) {
          return static_cast<pid_t>(std::stoi(name));
        }
      }
    }
    return -1;
  }
};

TEST_F(StudyTest, BadStudyFilesNameTheKey) {
  ExpectBadStudy([](json& j) { j["study"]["sweep"]["points"] = 0; }, "study.sweep.points");
  ExpectBadStudy([](json& j) { j["study"]["sweep"]["to"] = 0.001; }, "study.sweep.to");
  ExpectBadStudy([](json& j) { j["study"]["sweep"]["weight"] = "weight_error"; }, "study.sweep.weight");
  ExpectBadStudy([](json& j) { j["study"]["controllers"] = json::object(); }, "study.controllers");
  ExpectBadStudy([](json& j) { j["study"]["controllers"]["computed_torque"] = json::object(); },
                 "study.controllers.computed_torque");
  ExpectBadStudy([](json& j) { j["study"]["budgets"][0] = {{"name", "none"}}; }, "study.budgets[0]");
  ExpectBadStudy([](json& j) { j["study"]["budgets"][1]["seconds"] = 0; }, "study.budgets[1]");
  ExpectBadStudy([](json& j) { j["study"]["starts"] = 0; }, "study.starts");
  ExpectBadStudy([](json& j) { j["tuning"]["cost"]["weight_chattering"] = 0.1; }, "tuning.cost.weight_chattering");
  ExpectBadStudy([](json& j) { j["tuning"]["maxeval"] = 10; }, "tuning.maxeval");
  ExpectBadStudy([](json& j) { j["controller"] = {{"type", "smc"}}; }, "controller");
  ExpectBadStudy([](json& j) { j["study"]["controllers"]["smc"]["algorithm"] = "LD_LBFGS"; },
                 "study.controllers.smc.algorithm");
  ExpectBadStudy([](json& j) { j["study"]["controllers"]["fassmc"]["eta"] = -1; }, "study.controllers.fassmc.eta");
  ExpectBadStudy([](json& j) { j["study"]["validation"]["monte_carlo"]["samples"] = -1; },
                 "study.validation.monte_carlo.samples");
  // A folder that holds something else is not overwritten.
  fs::create_directories(Path("full"));
  Write("full/file.txt", "keep");
  const Outcome o = Study(Src("tests/regression/study_short.json"), Path("full"));
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_NE(o.err.find("--out"), std::string::npos) << o.err;
  EXPECT_EQ(Read(Path("full/file.txt")), "keep");
  const Outcome shard = Study(Src("tests/regression/study_short.json"), Path("s"), "--shard 3/2");
  EXPECT_EQ(shard.status, 2) << shard.err;
  EXPECT_NE(shard.err.find("--shard"), std::string::npos) << shard.err;
}

// The reference run on threads, then every other way of running the same
// study (with its calibration, so that the time budgets give the same
// numbers of evaluations) must write the same front.json, byte for byte.
TEST_F(StudyTest, EveryWayOfRunningGivesOneFront) {
  const std::string config = Src("tests/regression/study_short.json");
  const Outcome a = Study(config, Path("threads"), "--threads 2");
  ASSERT_EQ(a.status, 0) << a.err;
  const std::string front = Read(Path("threads/front.json"));
  const json f = json::parse(front);
  EXPECT_TRUE(f.at("complete").get<bool>());
  ASSERT_EQ(f.at("budgets").size(), 2u);
  for (const json& b : f.at("budgets")) {
    for (const json& c : b.at("controllers")) {
      EXPECT_EQ(c.at("points").size(), 2u) << c.dump();
      EXPECT_GT(c.at("hypervolume").get<double>(), 0.0);
      bool any = false;
      for (const json& p : c.at("points")) any = any || p.at("non_dominated").get<bool>();
      EXPECT_TRUE(any) << "a front has a non-dominated point";
    }
  }
  // The time budget gives each controller its own number of evaluations.
  const json& time = f.at("budgets")[1].at("controllers");
  EXPECT_NE(time[0].at("evaluations_per_tuning"), time[1].at("evaluations_per_tuning"));
  for (const char* g : {"smc/evaluations-1", "smc/time-2", "fassmc/evaluations-2", "fassmc/time-1"}) {
    const json gs = json::parse(Read(Path("threads/gains/" + std::string(g) + ".json")));
    EXPECT_EQ(gs.at("fassmc_gain_set"), 1);
    EXPECT_TRUE(gs.at("provenance").contains("study")) << g;
  }
  EXPECT_NE(Read(Path("threads/summary.md")).find("The paper's claim"), std::string::npos);
  const std::string cal = "--calibration " + Quote(Path("threads/calibration.json"));

  // One thread: the same.
  ASSERT_EQ(Study(config, Path("one"), "--threads 1 " + cal).status, 0);
  EXPECT_EQ(Read(Path("one/front.json")), front);

  // Two shards, merged.
  ASSERT_EQ(Study(config, Path("s1"), "--shard 1/2 " + cal).status, 0);
  ASSERT_EQ(Study(config, Path("s2"), "--shard 2/2 " + cal).status, 0);
  const json part = json::parse(Read(Path("s1/front.json")));
  EXPECT_FALSE(part.at("complete").get<bool>());
  ASSERT_FALSE(part.at("missing").empty());
  EXPECT_EQ(part.at("missing")[0].at("why"), "in another shard");
  const Outcome m = Run("merge " + Quote(Path("s1")) + " " + Quote(Path("s2")) + " --out " + Quote(Path("merged")) +
                        " --quiet --no-figures");
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(Read(Path("merged/front.json")), front);
  // Shards of different calibrations are not merged.
  ASSERT_EQ(Study(config, Path("s2b"), "--shard 2/2").status, 0);
  const Outcome bad = Run("merge " + Quote(Path("s1")) + " " + Quote(Path("s2b")) + " --out " + Quote(Path("m2")) + " --quiet");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("calibration"), std::string::npos) << bad.err;

#ifdef FASSMC_MPIEXEC
  const Outcome mpi = RunShell(std::string(FASSMC_MPIEXEC) + " -n 2 --allow-run-as-root --oversubscribe '" + FASSMC_BINARY +
                          "' study --config " + Quote(config) + " --out " + Quote(Path("mpi")) +
                               " --quiet --no-figures " + cal);
  ASSERT_EQ(mpi.status, 0) << mpi.out << mpi.err;
  EXPECT_EQ(Read(Path("mpi/front.json")), front);
  EXPECT_EQ(json::parse(Read(Path("mpi/scaling.json"))).at("cluster"), "mpi");
#endif
}

// summary.md names the leader of every metric its tables print, and the
// leader it names is the one front.json says leads: the largest
// hypervolumes, the least RMS error and chattering of any point.
TEST_F(StudyTest, TheSummaryNamesTheLeaderOfEveryMetric) {
  const std::string config = Short("evaluations.json", [](json& j) {
    j["study"]["budgets"] = json::array({{{"name", "evaluations"}, {"evaluations", 4}}});
    j["study"]["starts"] = 1;
  });
  ASSERT_EQ(Study(config, Path("s"), "--threads 2").status, 0);
  const json front = json::parse(Read(Path("s/front.json")));
  const json& controllers = front.at("budgets")[0].at("controllers");
  // Who front.json says leads each metric of the table.
  const auto leader = [&](const std::function<double(const json&)>& score) {
    std::string best;
    double top = -1e300;
    for (const json& c : controllers) {
      if (!c.at("points").empty() && score(c) > top) {
        top = score(c);
        best = c.at("name").get<std::string>();
      }
    }
    return best;
  };
  const auto least = [](const char* key) {
    return [key](const json& c) {
      double v = 1e300;
      for (const json& p : c.at("points")) v = std::min(v, p.at(key).get<double>());
      return -v;
    };
  };
  const std::map<std::string, std::string> expected{
      {"hypervolume (chattering)", leader([](const json& c) { return c.at("hypervolume").get<double>(); })},
      {"hypervolume (energy)", leader([](const json& c) { return c.at("hypervolume_energy").get<double>(); })},
      {"best RMS [mm]", leader(least("planar_rms_m"))},
      {"least chattering [N m/s]", leader(least("chattering"))}};
  // Every metric column of the table, and the leader lines under it.
  std::istringstream md(Read(Path("s/summary.md")));
  std::vector<std::string> metrics;
  std::string line, leaders;
  while (std::getline(md, line)) {
    if (line.rfind("| controller |", 0) == 0) {
      std::istringstream cells(line);
      std::string cell;
      int k = 0;
      while (std::getline(cells, cell, '|')) {
        cell.erase(0, cell.find_first_not_of(' '));
        cell.erase(cell.find_last_not_of(' ') + 1);
        if (!cell.empty() && k++ >= 4) metrics.push_back(cell);  // after controller, evaluations, points, non-dominated
      }
    }
    if (line.rfind("- Lowest ", 0) == 0 || line.rfind("- Highest ", 0) == 0) leaders += line + "\n";
  }
  ASSERT_EQ(metrics.size(), expected.size()) << "a metric the test does not know; add its leader above";
  ASSERT_FALSE(leaders.empty());
  for (const std::string& m : metrics) {
    ASSERT_TRUE(expected.count(m)) << m;
    EXPECT_NE(leaders.find(m + ": **" + expected.at(m) + "**"), std::string::npos) << m << " in " << leaders;
  }
}

// A study stopped by SIGTERM keeps its finished jobs, says what is missing,
// and --resume finishes it with the front of an uninterrupted run.
TEST_F(StudyTest, AStoppedStudyResumesToTheSameFront) {
  const std::string config = Short("longer.json", [](json& j) { j["study"]["sweep"]["points"] = 4; });
  ASSERT_EQ(Study(config, Path("whole"), "--threads 2").status, 0);
  const std::string cal = Path("whole/calibration.json");
  const pid_t pid = Start({"study", "--config", config, "--out", Path("stopped"), "--calibration", cal, "--threads",
                           "2", "--no-figures"});
  ASSERT_GT(pid, 0);
  WaitFor([&] { return Records(Path("stopped")) >= 3; });
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130);
  const int kept = Records(Path("stopped"));
  EXPECT_GE(kept, 3);
  const json partial = json::parse(Read(Path("stopped/front.json")));
  EXPECT_FALSE(partial.at("complete").get<bool>());
  EXPECT_FALSE(partial.at("missing").empty());
  const Outcome r = Study(config, Path("stopped"), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Read(Path("stopped/front.json")), Read(Path("whole/front.json")));
  // Without --resume, a started study is not overwritten.
  EXPECT_EQ(Study(config, Path("stopped")).status, 2);
}

// tuning.starts: the searches run as jobs (threads or ranks), the best kept;
// killed with SIGKILL, --resume reruns only the unfinished ones and ends with
// the gain set of an unbroken run.
TEST_F(StudyTest, TuneMultistartsResumeAfterAKillToTheSameGains) {
  json t = json::parse(Read(Src("tests/regression/smc_bl_short.json")));
  t["tuning"]["starts"] = 4;
  const std::string cfg = Write("t.json", t.dump(2));
  const auto tune = [&](const std::string& out, const std::string& more) {
    return Run("tune --config " + Quote(cfg) + " --out " + Quote(Path(out)) + " --quiet " + more);
  };
  ASSERT_EQ(tune("whole.json", "--threads 2").status, 0);
  const json whole = json::parse(Read(Path("whole.json")));
  ASSERT_EQ(whole.at("starts").size(), 4u);
  EXPECT_EQ(whole.at("provenance").at("starts_finished"), 4);
  double best = 1e300;
  for (const json& st : whole.at("starts")) best = std::min(best, st.at("cost").get<double>());
  EXPECT_EQ(whole.at("cost_end").get<double>(), best);
  EXPECT_FALSE(fs::exists(Path("whole.checkpoint.json")));

  const pid_t pid = Start({"tune", "--config", cfg, "--out", Path("k.json"), "--threads", "1", "--quiet"});
  ASSERT_GT(pid, 0);
  const std::string ck = Path("k.checkpoint.json");
  WaitFor([&] { return fs::exists(ck) && json::parse(Read(ck)).at("finished").size() >= 1; });
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  const size_t kept = json::parse(Read(ck)).at("finished").size();
  ASSERT_GE(kept, 1u);
  ASSERT_LT(kept, 4u) << "the kill came after the last start";
  const Outcome r = tune("k.json", "--resume " + Quote(ck));
  ASSERT_EQ(r.status, 0) << r.err;
  const json resumed = json::parse(Read(Path("k.json")));
  EXPECT_EQ(resumed.at("controller"), whole.at("controller"));
  EXPECT_EQ(resumed.at("starts"), whole.at("starts"));
#ifdef FASSMC_MPIEXEC
  const Outcome mpi = RunShell(std::string(FASSMC_MPIEXEC) + " -n 2 --allow-run-as-root --oversubscribe '" + FASSMC_BINARY +
                               "' tune --config " + Quote(cfg) + " --out " + Quote(Path("mpi.json")) + " --quiet");
  ASSERT_EQ(mpi.status, 0) << mpi.out << mpi.err;
  const json m = json::parse(Read(Path("mpi.json")));
  EXPECT_EQ(m.at("controller"), whole.at("controller"));
  EXPECT_EQ(m.at("starts"), whole.at("starts"));
#endif
}

#ifdef FASSMC_MPIEXEC
// A worker rank killed mid-study: mpirun (Open MPI 4.1) ends every process;
// every record written before stays, front.json names the missing points,
// and --resume completes the same front as an unbroken run.
TEST_F(StudyTest, AKilledRankLosesNothing) {
  const std::string config = Short("longer.json", [](json& j) { j["study"]["sweep"]["points"] = 4; });
  ASSERT_EQ(Study(config, Path("whole"), "--threads 2").status, 0);
  const std::string cal = Path("whole/calibration.json");
  const std::string mpiexec = FASSMC_MPIEXEC;
  std::vector<char*> argv;
  const std::vector<std::string> args{mpiexec, "-n", "2", "--allow-run-as-root", "--oversubscribe", FASSMC_BINARY,
                                      "study", "--config", config, "--out", Path("mpi"), "--calibration", cal,
                                      "--quiet", "--no-figures"};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, Path("mpirun.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t mpirun = -1;
  ASSERT_EQ(posix_spawn(&mpirun, mpiexec.c_str(), &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  WaitFor([&] { return Records(Path("mpi")) >= 3 && fs::exists(Path("mpi/front.json")); });
  const pid_t worker = RankPid(mpirun, 1);
  ASSERT_GT(worker, 0) << "no rank 1 among mpirun's children";
  ::kill(worker, SIGKILL);
  int st = 0;
  ::waitpid(mpirun, &st, 0);
  EXPECT_FALSE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "a study that lost a rank cannot have succeeded";
  // Every record is whole (written atomically) and is kept by the resume.
  std::map<std::string, std::string> before;
  for (const auto& e : fs::recursive_directory_iterator(Path("mpi/jobs"))) {
    if (!e.is_regular_file()) continue;
    before[e.path().string()] = Read(e.path().string());
    EXPECT_NO_THROW(json::parse(before[e.path().string()])) << e.path();
  }
  EXPECT_GE(before.size(), 3u);
  // front.json, rewritten as each point is validated, names what is missing.
  const json partial = json::parse(Read(Path("mpi/front.json")));
  EXPECT_FALSE(partial.at("complete").get<bool>());
  EXPECT_FALSE(partial.at("missing").empty());
  for (const json& m : partial.at("missing")) {
    EXPECT_FALSE(fs::exists(Path("mpi/jobs/validate/" + m.at("point").get<std::string>() + ".json"))) << m.dump();
  }
  const Outcome r = Study(config, Path("mpi"), "--resume");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const auto& [path, text] : before) EXPECT_EQ(Read(path), text) << path << " was rewritten";
  EXPECT_EQ(Read(Path("mpi/front.json")), Read(Path("whole/front.json")));
}

// validate under mpirun: the Monte Carlo's runs go to the ranks, and the
// results are those of one process on threads; bad input still ends every rank.
TEST_F(StudyTest, ValidateUnderMpiGivesTheSameResults) {
  const std::string gains = Path("smc_bl.json");
  ASSERT_EQ(Run("tune --config " + Quote(Src("tests/regression/smc_bl_short.json")) + " --out " + Quote(gains) + " --quiet").status, 0);
  json v = json::parse(Read(Src("tests/regression/study_short.json")));
  v["validation"] = v["study"]["validation"];
  v["validation"]["monte_carlo"]["samples"] = 6;
  v.erase("study");
  v.erase("tuning");
  const std::string cfg = Write("v.json", v.dump(2));
  const std::string args = "validate --config " + Quote(cfg) + " --gains " + Quote(gains) + " --no-figures --quiet --out ";
  ASSERT_EQ(Run(args + Quote(Path("threads"))).status, 0);
  const std::string mpi = std::string(FASSMC_MPIEXEC) + " -n 2 --allow-run-as-root --oversubscribe '" + FASSMC_BINARY + "' ";
  const Outcome o = RunShell(mpi + args + Quote(Path("mpi")));
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  const json a = json::parse(Read(Path("threads/metrics.json"))), b = json::parse(Read(Path("mpi/metrics.json")));
  EXPECT_EQ(a.at("monte_carlo"), b.at("monte_carlo"));
  EXPECT_EQ(a.at("monte_carlo").at("smc_bl").at("samples"), 6);
  EXPECT_EQ(Read(Path("threads/summary.md")), Read(Path("mpi/summary.md")));
  // An output that cannot be written: exit 2 from rank 0, and no rank left waiting.
  const std::string file = Write("a_file", "x");
  const Outcome bad = RunShell(mpi + args + Quote(file + "/out"));
  EXPECT_EQ(bad.status, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("--out"), std::string::npos) << bad.err;
}
#endif

}  // namespace
}  // namespace fassmc::testing
