// Outputs as a user's files deserve: an output that would replace an input,
// land outside --out or fail to be written is refused before any work
// (status 2, one line); an output folder is replaced whole, so that a SIGTERM
// at any moment leaves the old set or the new one, never a mix, and no
// temporary file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/cli_fixture.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using fassmc::testing::Outcome;

class OutputsTest : public fassmc::testing::CliFixture {
 protected:
  void ExpectRefused(const std::string& args, const std::vector<std::string>& needles) {
    const Outcome o = Run(args);
    EXPECT_EQ(o.status, 2) << args << "\n" << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << "one line: " << o.err;
    for (const auto& n : needles) EXPECT_NE(o.err.find(n), std::string::npos) << "'" << n << "' in: " << o.err;
  }
  // Runs fassmc with `args`, sends SIGTERM after `delay`; the wait status.
  static int RunAndTerminate(const std::vector<std::string>& args, std::chrono::milliseconds delay) {
    const pid_t pid = Start(args);
    if (pid < 0) return -1;
    std::this_thread::sleep_for(delay);
    ::kill(pid, SIGTERM);
    int st = 0;
    ::waitpid(pid, &st, 0);
    return st;
  }
  // No temporary or staging name anywhere under the test's folder.
  void ExpectNoTemporaries() {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
      EXPECT_EQ(e.path().filename().string().find(".old."), std::string::npos) << "left behind: " << e.path();
    }
  }
  // The folder holds exactly the files its manifest lists, at their sizes; the manifest.
  json ExpectWhole(const std::string& dir) {
    const json m = json::parse(Read(dir + "/manifest.json"));
    std::vector<std::string> listed, present;
    for (const auto& f : m["files"]) {
      listed.push_back(f["path"]);
      const std::string p = dir + "/" + f["path"].get<std::string>();
      EXPECT_TRUE(fs::exists(p)) << p;
      if (fs::exists(p)) {
        EXPECT_EQ(fs::file_size(p), f["bytes"].get<std::uintmax_t>()) << p;
      }
    }
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().filename() != "manifest.json") {
        present.push_back(fs::relative(e.path(), dir).generic_string());
      }
    }
    std::sort(listed.begin(), listed.end());
    std::sort(present.begin(), present.end());
    EXPECT_EQ(listed, present) << dir;
    return m;
  }
};

// Once, `identify --out LOG` replaced the log, `tune --out` the config, and
// `simulate --out D --config D/config.json` the folder holding its input.
TEST_F(OutputsTest, AnOutputThatWouldReplaceAnInputIsRefused) {
  const std::string paper = Src("experiments/paper/paper.json");
  const std::string cfg = Write("paper.json", Read(paper));
  ExpectRefused("tune --config " + Quote(Src("experiments/paper/tuning/smc_bl.json")) + " --out " +
                    Quote(Src("experiments/paper/tuning/smc_bl.json")) + " --quiet",
                {"--out: ", "is also the input --config"});
  const std::string in = Write("in.csv", "theta1,theta2,theta3\n0,0,0\n");
  ExpectRefused("dynamics --robot " + Quote(cfg) + " --in " + Quote(in) + " --out " + Quote(in),
                {"--out: " + in + " is also the input --in"});
  ExpectRefused("identify --robot " + Quote(cfg) + " --log " + Quote(cfg) + " --out " + Quote(cfg) + " --quiet",
                {"--out: " + cfg + " is also the input"});
  ExpectRefused("identify --robot " + Quote(cfg) + " --log " + Quote(cfg) + " --out " + Quote(Path("id.json")) +
                    " --out-robot " + Quote(cfg) + " --quiet",
                {"--out-robot: " + cfg + " is also the input"});
  ExpectRefused("excite --robot " + Quote(cfg) + " --out " + Quote(cfg) + " --quiet", {"is also the input --robot"});
  // A folder holding an input: the folder is replaced whole.
  fs::create_directories(Path("d"));
  const std::string inside = Write("d/config.json", Read(paper));
  ExpectRefused("simulate --config " + Quote(inside) + " --controller smc --out " + Quote(Path("d")) + " --quiet",
                {"--out: " + Path("d") + " holds the input --config"});
  EXPECT_EQ(Read(inside), Read(paper)) << "the input is untouched";
  EXPECT_EQ(Read(cfg), Read(paper));
}

// A folder fassmc did not write is not replaced (it could be a home folder),
// the working folder neither; unwritable outputs are found before the work.
TEST_F(OutputsTest, UnwritableOrForeignOutputsAreRefusedBeforeTheWork) {
  const std::string paper = Src("experiments/paper/paper.json");
  fs::create_directories(Path("mine"));
  Write("mine/notes.txt", "keep me");
  const std::string sim = "simulate --config " + Quote(paper) + " --controller smc --duration 0.1 --quiet --out ";
  ExpectRefused(sim + Quote(Path("mine")), {"fassmc did not write", "no metrics.json"});
  EXPECT_EQ(Read(Path("mine/notes.txt")), "keep me");
  ExpectRefused(sim + Quote(Path("mine/notes.txt")), {"is a file; expected a folder"});
  ExpectRefused(sim + Quote(Path("mine/notes.txt/sub")), {"cannot create the folder"});
  ExpectRefused(sim + "/proc/fassmc_out", {"cannot write in /proc"});
  ExpectRefused(sim + ".", {"give a folder of its own"});
  // tune finds it before the search, not after.
  const auto t0 = std::chrono::steady_clock::now();
  ExpectRefused("tune --config " + Quote(Src("experiments/paper/tuning/fassmc.json")) + " --out /proc/gains.json --quiet",
                {"--out: /proc/gains.json: cannot write in /proc"});
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60)) << "refused before the search";
  ExpectRefused("tune --config " + Quote(Src("experiments/paper/tuning/fassmc.json")) + " --out " + Quote(Path("mine")) +
                    " --quiet",
                {"is a folder; expected a file name"});
  ExpectRefused("schema scenario --out " + Quote(Path("mine/notes.txt/s.json")), {"cannot create the folder"});
}

// A scenario named "../../escaped" once wrote outside --out; two scenarios
// of one name ran both and reported one.
TEST_F(OutputsTest, ValidationScenarioNamesAreFolderNamesAndUnique) {
  json j = json::parse(Read(Src("experiments/paper/tuning/validate.json")));
  j["validation"]["scenarios"] = {{{"name", "paper"}}, {{"name", "../../escaped"}}};
  const std::string escaping = Write("escaping.json", j.dump());
  j["validation"]["scenarios"] = {{{"name", "paper"}}, {{"name", "paper"}, {"plant", {{"mass_scale", 1.5}}}}};
  const std::string twice = Write("twice.json", j.dump());
  const std::string gains = Write("g.json", "{}");  // not reached: the config is read first
  ExpectRefused("validate --config " + Quote(escaping) + " --gains " + Quote(gains) + " --out " + Quote(Path("v")),
                {escaping + ": validation.scenarios[1].name: ", "it names a folder", "../../escaped"});
  ExpectRefused("validate --config " + Quote(twice) + " --gains " + Quote(gains) + " --out " + Quote(Path("v")),
                {twice + ": validation.scenarios[1].name: ", "names an earlier scenario"});
  EXPECT_FALSE(fs::exists(Path("v")));
}

// A rerun replaces the folder whole: files of the earlier run that this one
// does not write are gone (no mix of old and new), and the manifest lists the set.
TEST_F(OutputsTest, ARerunReplacesTheFolderWhole) {
  const std::string paper = Src("experiments/paper/paper.json");
  const std::string out = Path("run");
  ASSERT_EQ(Run("simulate --config " + Quote(paper) + " --controller fassmc --duration 0.2 --out " + Quote(out) +
                " --quiet").status, 0);
  ExpectWhole(out);
  Write("run/stale_extra.csv", "from an earlier version\n");
  ASSERT_EQ(Run("simulate --config " + Quote(paper) + " --controller smc --duration 0.1 --no-figures --out " +
                Quote(out) + " --quiet").status, 0);
  const json m = ExpectWhole(out);
  EXPECT_FALSE(fs::exists(out + "/stale_extra.csv"));
  EXPECT_FALSE(fs::exists(out + "/xy.png")) << "the earlier run's figure is gone with its set";
  EXPECT_EQ(json::parse(Read(out + "/metrics.json"))["controller"], "smc");
  ExpectNoTemporaries();
}

// SIGTERM at several moments of simulate (during the run, the writing, the
// figures): afterwards the folder is the earlier set or a whole new one (an
// interrupted run's set says so), and no temporary file is left.
TEST_F(OutputsTest, SigtermDuringSimulateLeavesAWholeSetAndNoTemporaries) {
  const std::string paper = Src("experiments/paper/paper.json");
  const std::string out = Path("run");
  ASSERT_EQ(Run("simulate --config " + Quote(paper) + " --controller smc --duration 0.1 --out " + Quote(out) +
                " --no-figures --quiet").status, 0);
  const std::string first = Read(out + "/manifest.json");
  int replaced = 0, interrupted = 0;
  for (int ms : {0, 5, 30, 100, 250, 500, 900, 1500}) {
    const int st = RunAndTerminate({"simulate", "--config", paper, "--controller", "fassmc", "--integrator", "cvode",
                                    "--out", out, "--quiet"},
                                   std::chrono::milliseconds(ms));
    SCOPED_TRACE("SIGTERM after " + std::to_string(ms) + " ms");
    // Killed before the command started, interrupted (130) or done (0).
    if (WIFEXITED(st)) {
      EXPECT_TRUE(WEXITSTATUS(st) == 0 || WEXITSTATUS(st) == 130) << WEXITSTATUS(st);
    } else {
      EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM);
    }
    ExpectWhole(out);
    ExpectNoTemporaries();
    const json metrics = json::parse(Read(out + "/metrics.json"));
    if (Read(out + "/manifest.json") != first) {
      ++replaced;
      EXPECT_EQ(metrics["controller"], "fassmc");
      if (WIFEXITED(st) && WEXITSTATUS(st) == 130) {
        ++interrupted;
        EXPECT_EQ(metrics["status"], "interrupted");
      }
    } else {
      EXPECT_EQ(metrics["controller"], "smc") << "the earlier set, whole";
    }
  }
  EXPECT_GE(replaced, 1);
  EXPECT_GE(interrupted, 1) << "some SIGTERM came during the run";
}

// validate likewise: scenario folders and Monte Carlo, then the set whole.
TEST_F(OutputsTest, SigtermDuringValidateLeavesAWholeSetAndNoTemporaries) {
  const std::string gains = Path("smc_bl.json");
  json t = json::parse(Read(Src("tests/regression/smc_bl_short.json")));
  t["tuning"]["maxeval"] = 2;
  const std::string job = Write("tune.json", t.dump());
  ASSERT_EQ(Run("tune --config " + Quote(job) + " --out " + Quote(gains) + " --quiet").status, 0);
  json v = json::parse(Read(Src("experiments/paper/tuning/validate.json")));
  v["sim"]["duration"] = 1.0;
  v["validation"]["monte_carlo"]["samples"] = 6;
  const std::string cfg = Write("v.json", v.dump());
  const std::string out = Path("val");
  const std::vector<std::string> args{"validate", "--config", cfg, "--gains", gains, "--out", out, "--quiet", "--threads", "1"};
  int interrupted = 0;
  for (int ms : {0, 20, 200, 600, 1200, 2500}) {
    const int st = RunAndTerminate(args, std::chrono::milliseconds(ms));
    SCOPED_TRACE("SIGTERM after " + std::to_string(ms) + " ms");
    if (WIFEXITED(st)) {
      EXPECT_TRUE(WEXITSTATUS(st) == 0 || WEXITSTATUS(st) == 130) << WEXITSTATUS(st);
      interrupted += WEXITSTATUS(st) == 130;
    } else {
      EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM);
    }
    ExpectNoTemporaries();
    if (fs::exists(out)) {
      ExpectWhole(out);
      const json m = json::parse(Read(out + "/metrics.json"));
      if (WIFEXITED(st) && WEXITSTATUS(st) == 130) {
        EXPECT_TRUE(m["interrupted"].get<bool>());
      }
    }
  }
  EXPECT_GE(interrupted, 1);
}

// A run's log, recording and metrics are streamed as the samples come: a run
// of 60 s (60000 samples, which once held 1.3 KB each, 80 MB in all) needs
// no more memory than a short one.
TEST_F(OutputsTest, ALongRunStreamsItsFilesInBoundedMemory) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine make RSS meaningless";
#endif
  const std::string paper = Src("experiments/paper/paper.json");
  const Outcome o = Run("simulate --config " + Quote(paper) + " --controller fassmc --duration 60 --no-figures --out " +
                        Quote(Path("long")) + " --quiet");
  ASSERT_EQ(o.status, 0) << o.err;
  struct rusage usage {};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  const json m = json::parse(Read(Path("long/metrics.json")));
  EXPECT_EQ(m["samples"], 60001);
  EXPECT_GT(fs::file_size(Path("long/log.csv")), 30u << 20) << "the whole log was written";
  EXPECT_LT(usage.ru_maxrss, 50 * 1024) << "peak resident memory [KB] of the run";
  ExpectWhole(Path("long"));
}

// A user's "lab" recording once started 14 mm and 18 A off because the
// paper's 1 cm initial offset applied without a word: simulate now says so,
// naming the offset and the field, and the resolved config shows it; a
// recording scenario that sets the offset to zero hears nothing of it.
TEST_F(OutputsTest, ARecordingOffTheReferenceIsSaidAndTheResolvedConfigShowsTheOffset) {
  const std::string scenario = Write("lab.json", R"({"robot": {"type": "3rrr"}, "trajectory": {"type": "circle"},
    "controller": {"type": "computed_torque"}, "recording": {"tau_std": 0.01}})");
  Outcome o = Run("simulate --config " + Quote(scenario) + " --duration 0.05 --no-figures --out " + Quote(Path("lab")));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.err.find("fassmc simulate: "), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("sim.initial_offset = (x 0.01, y -0.01, phi 0)"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("recording.csv"), std::string::npos) << o.err;
  const json config = json::parse(Read(Path("lab/config.json")));
  EXPECT_EQ(config["sim"]["initial_offset"], json({0.01, -0.01, 0.0})) << "the default that applied is shown";
  ExpectWhole(Path("lab"));

  o = Run("simulate --config " + Quote(scenario) + " --duration 0.05 --no-figures --quiet --out " + Quote(Path("q")));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.err, "") << "--quiet silences the note";

  o = Run("simulate --config " + Quote(Src("experiments/paper/identification/record.json")) +
          " --duration 0.05 --no-figures --out " + Quote(Path("zero")));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.err.find("initial_offset"), std::string::npos) << "a zero offset is not mentioned: " << o.err;
}

}  // namespace
