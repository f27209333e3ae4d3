// Hostile input, each case first reproduced by hand: what once crashed,
// wrapped, ran for ever or was silently resolved now exits with status 2 and
// one line naming the file (or flag) and the key or row, and writes nothing;
// what a real file may carry (a byte-order mark, CR line endings) is read.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_fixture.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using fassmc::testing::Outcome;

class HardeningTest : public fassmc::testing::CliFixture {
 protected:
  // The paper scenario with `edit` applied.
  std::string Paper(const std::string& name, const std::function<void(json&)>& edit) {
    json j = json::parse(Read(Src("experiments/paper/paper.json")));
    edit(j);
    return Write(name, j.dump());
  }
  // Status 2, one line, naming `file` and each needle, and no `out` written.
  void ExpectBadInput(const std::string& args, const std::string& file, const std::vector<std::string>& needles,
                      const std::string& out = "") {
    const Outcome o = Run(args);
    EXPECT_EQ(o.status, 2) << args << "\n" << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << "one line: " << o.err;
    EXPECT_NE(o.err.find(file), std::string::npos) << "names " << file << ": " << o.err;
    for (const auto& n : needles) EXPECT_NE(o.err.find(n), std::string::npos) << "'" << n << "' in: " << o.err;
    if (!out.empty()) {
      EXPECT_FALSE(fs::exists(out)) << "nothing written: " << out;
    }
  }
  std::string Simulate(const std::string& config, const std::string& extra = "") {
    return "simulate --config " + Quote(config) + " " + extra + " --out " + Quote(Path("out")) + " --no-figures --quiet";
  }
  // A log of the identification scenario (1 kHz, 3 s).
  std::string Log() {
    const Outcome o = Run("simulate --config " + Quote(Src("experiments/paper/identification/record.json")) +
                          " --trajectory " + Quote(Src("experiments/paper/identification/heldout_trajectory.json")) +
                          " --duration 3 --out " + Quote(Path("rec")) + " --no-figures --quiet");
    EXPECT_EQ(o.status, 0) << o.err;
    return Path("rec/recording.csv");
  }
  std::string Identify(const std::string& log, const std::string& extra = "") {
    return "identify --robot " + Quote(Src("experiments/paper/identification/record.json")) + " --log " + Quote(log) + " " +
           extra + " --out " + Quote(Path("id.json")) + " --quiet --no-figures";
  }
};

// JSON: nesting 150000 levels deep once overflowed the stack (SIGSEGV);
// duplicate keys were resolved silently; 1e400 gave a raw library message;
// integers above 2^31 wrapped (a fuzzy count of 4294967301 ran with 5).
TEST_F(HardeningTest, HostileJsonIsBadInputNamingTheKey) {
  std::string deep;
  for (int k = 0; k < 150000; ++k) deep += "{\"a\":";
  deep += "1";
  deep += std::string(150000, '}');
  const std::string d = Write("deep.json", deep);
  ExpectBadInput(Simulate(d), d, {"nested deeper than 64 levels"}, Path("out"));

  const std::string paper = Read(Src("experiments/paper/paper.json"));
  std::string dup = paper;
  dup.replace(dup.find("\"robot\": {"), 10, "\"robot\": {\"m1\": 1.0, \"m1\": 2.0, ");
  const std::string dk = Write("dup.json", dup);
  ExpectBadInput(Simulate(dk), dk, {"robot.m1: duplicate key"}, Path("out"));

  const std::string big = Paper("big.json", [](json& j) { j["sim"]["duration"] = 1.0; });
  std::string text = Read(big);
  text.replace(text.find("\"duration\":1.0"), 14, "\"duration\":1e400");
  const std::string b = Write("big.json", text);
  ExpectBadInput(Simulate(b), b, {"number overflow", "1e400"}, Path("out"));

  const std::string w = Paper("wrap.json", [](json& j) { j["controllers"]["fassmc"]["fuzzy"]["count"] = 4294967301ull; });
  ExpectBadInput(Simulate(w, "--controller fassmc"), w, {"controllers.fassmc.fuzzy.count", "4294967301"}, Path("out"));

  // A directory where a file belongs.
  fs::create_directories(Path("a_dir"));
  ExpectBadInput(Simulate(Path("a_dir")), Path("a_dir"), {"is a directory"}, Path("out"));
  ExpectBadInput(Simulate(Src("experiments/paper/paper.json"), "--robot " + Quote(Path("a_dir"))), Path("a_dir"),
                 {"is a directory"}, Path("out"));
}

// Durations: nan was ignored, inf ran one sample, and 1e9 on the command
// line or in a trajectory file bypassed the sample limit and died in an
// allocation (excite wrote such a file and exited 0).
TEST_F(HardeningTest, DurationsGoThroughOneLimit) {
  const std::string paper = Src("experiments/paper/paper.json");
  for (const char* d : {"nan", "inf", "-1"}) {
    ExpectBadInput(Simulate(paper, std::string("--duration ") + d), "--duration", {"positive finite time"}, Path("out"));
  }
  ExpectBadInput(Simulate(paper, "--duration 1e9"), "--duration", {"more than 1e8 control samples"}, Path("out"));
  const std::string traj =
      Write("long.json", R"({"trajectory": {"type": "circle", "radius": 0.05, "period": 4}, "duration": 1e9})");
  ExpectBadInput(Simulate(paper, "--trajectory " + Quote(traj)), traj, {"duration", "more than 1e8 control samples"},
                 Path("out"));
  ExpectBadInput("excite --robot " + Quote(paper) + " --duration 1e9 --out " + Quote(Path("ex.json")) + " --quiet",
                 "--duration", {"up to 1e5 s"}, Path("ex.json"));
}

// identify: a log of a robot standing still crashed in the identifiability
// step's QR (both methods); 100000 threads took 2.4 GB and terminated;
// a decimation of 1e8 fitted one sample and reported parameters identified.
TEST_F(HardeningTest, IdentifyRefusesWhatCannotBeFitted) {
  const std::string log = Log();
  std::ifstream in(log);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  std::string still = header + "\n";
  for (int k = 0; k < 3000; ++k) {
    std::string row = first.substr(first.find(','));
    still += std::to_string(k * 0.001) + row + "\n";
  }
  const std::string s = Write("still.csv", still);
  ExpectBadInput(Identify(s), s, {"theta", "determines none of the free parameters", "does not move"}, Path("id.json"));
  const std::string oe = Write("oe.json", R"({"method": "output_error"})");
  ExpectBadInput(Identify(s, "--config " + Quote(oe)), s, {"does not move"}, Path("id.json"));

  const std::string threads = Write("threads.json", R"({"threads": 100000})");
  ExpectBadInput(Identify(log, "--config " + Quote(threads)), threads, {"threads", "to 256", "100000"}, Path("id.json"));
  ExpectBadInput(Identify(log, "--threads 100000"), "--threads", {"256"}, Path("id.json"));

  // One torque of 1e308 exited 0 with null costs and "identified" parameters.
  std::ifstream lin(log);
  std::vector<std::string> lines;
  for (std::string l; std::getline(lin, l);) lines.push_back(l);
  std::vector<std::string> cells;
  std::stringstream row(lines[500]);
  for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
  cells[7] = "1e308";  // tau1
  std::string edited;
  for (size_t c = 0; c < cells.size(); ++c) edited += (c ? "," : "") + cells[c];
  lines[500] = edited;
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  const std::string huge = Write("huge.csv", text);
  ExpectBadInput(Identify(huge), huge, {"tau1: row 501", "1e+308"}, Path("id.json"));

  const std::string dec = Write("dec.json", R"({"filter": {"decimation": 100000000}})");
  ExpectBadInput(Identify(log, "--config " + Quote(dec)), dec, {"filter.decimation", "1 fitted rows", "10 per free parameter"},
                 Path("id.json"));
}

// compare (and validate, which runs its controllers the same way) with a
// run that stops: under --quiet stderr said nothing of which run, when or why.
TEST_F(HardeningTest, AStoppedRunIsNamedWithWhenAndWhyEvenWhenQuiet) {
  const std::string cfg = Paper("diverging.json", [](json& j) {
    j["controllers"] = {{"computed_torque", {{"kp", 400}, {"kd", 40}}}, {"smc", {{"Lambda", 5}, {"Gamma", 10}, {"K", 1e5}}}};
    j["sim"]["duration"] = 1.0;
  });
  const Outcome o = Run("compare --config " + Quote(cfg) + " --out " + Quote(Path("cmp")) + " --no-figures --quiet");
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find(Path("cmp") + "/smc: the run stopped: t = 0.001 s"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("max_speed"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("computed_torque"), std::string::npos) << "the run that finished is not named: " << o.err;
  EXPECT_TRUE(fs::exists(Path("cmp/smc/log.csv"))) << "the stopped run's log is kept";
}

// A mistyped subcommand was answered "a subcommand is required".
TEST_F(HardeningTest, AnUnknownSubcommandIsNamed) {
  const Outcome o = Run("simulat --config x.json");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("unknown subcommand \"simulat\""), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("simulate, compare"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
}

// excite blamed a short --duration on "--ramp-time", an option it does not have.
TEST_F(HardeningTest, ExciteNamesOnlyOptionsItHas) {
  const std::string paper = Src("experiments/paper/paper.json");
  ExpectBadInput("excite --robot " + Quote(paper) + " --duration 0.5 --out " + Quote(Path("ex.json")) + " --quiet",
                 "--duration", {"--duration: expected more than the ramp time of 1 s, got 0.5"}, Path("ex.json"));
  const Outcome o = Run("excite --robot " + Quote(paper) + " --duration 0.5 --out " + Quote(Path("ex.json")) + " --quiet");
  EXPECT_EQ(o.err.find("--ramp-time"), std::string::npos) << o.err;
}

// CSV: a UTF-8 byte-order mark and CR or CR LF line endings were reported
// as a missing column; a duplicated column was silently resolved.
TEST_F(HardeningTest, CsvLineEndingsAndByteOrderMarkAreReadAndDuplicateColumnsAreNot) {
  // One row of a real pose: the first sample of a recording.
  std::ifstream in(Log());
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::stringstream ss(line);
  std::vector<std::string> f;
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  const std::string header = "theta1,theta2,theta3,dtheta1,dtheta2,dtheta3,ddtheta1,ddtheta2,ddtheta3";
  const std::string row = f[1] + "," + f[2] + "," + f[3] + ",0.1,-0.2,0.3,1,2,3";
  const std::string robot = Src("experiments/paper/paper.json");
  auto dynamics = [&](const std::string& name, const std::string& text) {
    const std::string out = Path(name + ".out.csv");
    const Outcome o = Run("dynamics --robot " + Quote(robot) + " --in " + Quote(Write(name + ".csv", text)) +
                          " --out " + Quote(out));
    EXPECT_EQ(o.status, 0) << name << ": " << o.err;
    return Read(out);
  };
  const std::string plain = dynamics("plain", header + "\n" + row + "\n");
  EXPECT_EQ(dynamics("bom", "\xEF\xBB\xBF" + header + "\n" + row + "\n"), plain);
  EXPECT_EQ(dynamics("crlf", header + "\r\n" + row + "\r\n"), plain);
  EXPECT_EQ(dynamics("cr", header + "\r" + row + "\r"), plain);
  const std::string twice = Write("twice.csv", "theta1,theta1,theta3,dtheta1,dtheta2,dtheta3,ddtheta1,ddtheta2,ddtheta3\n" + row + "\n");
  ExpectBadInput("dynamics --robot " + Quote(robot) + " --in " + Quote(twice) + " --out " + Quote(Path("t.out.csv")),
                 twice, {"row 1", "column \"theta1\" appears twice"}, Path("t.out.csv"));
  // Columns are bounded (the header check is quadratic in them), with the bound in the message.
  std::string wide = header;
  for (int k = 0; k < 1000; ++k) wide += ",extra" + std::to_string(k);
  const std::string many = Write("wide.csv", wide + "\n");
  ExpectBadInput("dynamics --robot " + Quote(robot) + " --in " + Quote(many) + " --out " + Quote(Path("w.out.csv")),
                 many, {"row 1", "1009 columns, more than the limit of 1000"}, Path("w.out.csv"));
}

}  // namespace
