// FASSMC's fuzzy system leaves fassmc and comes back: simulate and compare
// write its snapshots, export-fuzzy writes them as .fis and .fll, fuzzy-eval
// reads both back to the project's own outputs, and a scenario starts FASSMC
// from an imported rule base. Bad files exit 2 with one line naming the line.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>

#include "cli_fixture.h"
#include "io/csv.h"
#include "io/files.h"
#include "io/fuzzy_files.h"

namespace fassmc {
namespace {

class FuzzyCliTest : public testing::CliFixture {
 protected:
  // The paper scenario with its fassmc controller only, changed by `change`.
  std::string Scenario(const std::function<void(nlohmann::json&)>& change, const std::string& name = "s.json") {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(Src("experiments/paper/paper.json")));
    nlohmann::json c = j["controllers"]["fassmc"];
    j.erase("controllers");
    c["type"] = "fassmc";
    j["controller"] = c;
    j["sim"]["duration"] = 1.0;
    change(j);
    return Write(name, j.dump(2));
  }
  // The log's column `name` at the row of time t.
  static double LogAt(const CsvTable& log, const std::string& name, double t) {
    const int ct = log.Column("t"), c = log.Column(name);
    for (const auto& row : log.rows) {
      if (std::abs(row[ct] - t) < 1e-9) return row[c];
    }
    ADD_FAILURE() << "no row at t = " << t;
    return NAN;
  }
  // The snapshot's .fis and .fll files evaluate as the project's own system.
  void ExpectExportsEvaluateAsTheSnapshot(const std::string& dir, const std::string& snapshot);
  static double Norm(const FuzzySnapshot& s) {
    double sum = 0.0;
    for (const auto& row : s.W) {
      for (double w : row) sum += w * w;
    }
    return std::sqrt(sum);
  }
};

TEST_F(FuzzyCliTest, SimulateWritesTheFuzzySystemAtTheEndAndAtTheGivenTimes) {
  const std::string config = Scenario([](nlohmann::json& j) { j["sim"]["fuzzy_snapshots"] = {0.25, 0.5}; });
  const auto r = Run("simulate --config " + Quote(config) + " --out " + Quote(Path("run")) + " --no-figures --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const CsvTable log = ReadCsv(Path("run/log.csv"));
  // The weights after the sample at each time: their norm is the log's W_norm there.
  for (const auto& [file, t] : std::vector<std::pair<std::string, double>>{
           {"fuzzy_t0.25.json", 0.25}, {"fuzzy_t0.5.json", 0.5}, {"fuzzy_final.json", 1.0}}) {
    SCOPED_TRACE(file);
    const FuzzySnapshot s = ReadFuzzySnapshot(Path("run/" + file));
    EXPECT_NEAR(s.t, t, 1e-12);
    EXPECT_EQ(s.num_rules(), 125);
    const double norm = LogAt(log, "W_norm", t);
    EXPECT_GT(norm, 0.0);
    EXPECT_NEAR(Norm(s), norm, 1e-12 * norm);
  }
  // Times beyond the run are bad input.
  const std::string late = Scenario([](nlohmann::json& j) { j["sim"]["fuzzy_snapshots"] = {2.0}; }, "late.json");
  const auto bad = Run("simulate --config " + Quote(late) + " --out " + Quote(Path("late")) + " --quiet");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("sim.fuzzy_snapshots[0]"), std::string::npos) << bad.err;
}

TEST_F(FuzzyCliTest, CompareWritesASnapshotForFassmcOnly) {
  const auto r = Run("compare --config " + Quote(Src("experiments/paper/paper.json")) + " --out " + Quote(Path("cmp")) +
                     " --duration 0.2 --no-figures --quiet --controllers smc,fassmc");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(Path("cmp/fassmc/fuzzy_final.json")));
  EXPECT_FALSE(std::filesystem::exists(Path("cmp/smc/fuzzy_final.json")));
}

// The snapshot through both formats and back gives the torques the project's
// own system gives, on inputs inside and outside the centres.
void FuzzyCliTest::ExpectExportsEvaluateAsTheSnapshot(const std::string& dir, const std::string& snapshot) {
  const FuzzySnapshot s = ReadFuzzySnapshot(snapshot);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-1.5, 1.5);  // centres on [-0.5, 0.5]
  std::string csv = "s1,s2,s3\n";
  std::vector<std::vector<double>> inputs(200, std::vector<double>(3));
  for (auto& row : inputs) {
    for (double& v : row) v = x(rng);
    csv += FormatExact(row[0]) + "," + FormatExact(row[1]) + "," + FormatExact(row[2]) + "\n";
  }
  const std::string in = Write("in.csv", csv);
  const FuzzyEvaluator eval(s);
  for (const char* ext : {".fis", ".fll"}) {
    const std::string file = dir + "/f" + ext, out = dir + "/u" + ext + ".csv";
    auto r = Run("export-fuzzy --in " + Quote(snapshot) + " --out " + Quote(file) + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    r = Run("fuzzy-eval --fis " + Quote(file) + " --in " + Quote(in) + " --out " + Quote(out) + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    const CsvTable u = ReadCsv(out);
    ASSERT_EQ(u.rows.size(), inputs.size());
    ASSERT_EQ(u.header, (std::vector<std::string>{"u1", "u2", "u3"}));
    for (size_t k = 0; k < inputs.size(); ++k) {
      double expected[3];
      eval.Evaluate(inputs[k].data(), expected);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(u.rows[k][i], expected[i], 1e-12);
    }
  }
}

TEST_F(FuzzyCliTest, ExportedFilesEvaluateToTheSnapshotsTorques) {
  for (const char* structure : {"grid", "per_joint"}) {
    SCOPED_TRACE(structure);
    const std::string dir = Path(structure);
    const std::string config = Scenario([&](nlohmann::json& j) {
      j["controller"]["fuzzy"]["structure"] = structure;
      j["controller"]["fuzzy"]["membership"] = "triangular";
    }, std::string(structure) + ".json");
    ASSERT_EQ(Run("simulate --config " + Quote(config) + " --out " + Quote(dir) + " --no-figures --quiet").status, 0);
    ExpectExportsEvaluateAsTheSnapshot(dir, dir + "/fuzzy_final.json");
  }
}

// The Delta's FASSMC, after a payload change, exports the same way.
TEST_F(FuzzyCliTest, TheDeltasFuzzySystemExportsToo) {
  const std::string dir = Path("delta");
  const auto r = Run("simulate --config " + Quote(Src("experiments/delta/delta.json")) +
                     " --controller fassmc --duration 1.5 --out " + Quote(dir) + " --no-figures --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_GT(Norm(ReadFuzzySnapshot(dir + "/fuzzy_final.json")), 0.0) << "the system must have adapted";
  ExpectExportsEvaluateAsTheSnapshot(dir, dir + "/fuzzy_final.json");
}

// With eta = 0 nothing adapts, so W stays the imported W(0) throughout.
TEST_F(FuzzyCliTest, AScenarioStartsFromAnImportedRuleBase) {
  const std::string first = Scenario([](nlohmann::json&) {});
  ASSERT_EQ(Run("simulate --config " + Quote(first) + " --out " + Quote(Path("a")) + " --no-figures --quiet").status, 0);
  const FuzzySnapshot learned = ReadFuzzySnapshot(Path("a/fuzzy_final.json"));
  for (const char* ext : {".fis", ".fll"}) {
    SCOPED_TRACE(ext);
    const std::string rules = std::string("learned") + ext;
    ASSERT_EQ(Run("export-fuzzy --in " + Quote(Path("a/fuzzy_final.json")) + " --out " + Quote(Path(rules)) + " --quiet").status, 0);
    const std::string config = Scenario([&](nlohmann::json& j) {
      j["controller"]["eta"] = 0.0;
      j["controller"]["fuzzy"] = {{"import", rules}};  // beside the scenario
    }, std::string("import") + ext + ".json");
    const std::string out = Path(std::string("b") + ext);
    const auto r = Run("simulate --config " + Quote(config) + " --out " + Quote(out) + " --no-figures --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    const CsvTable log = ReadCsv(out + "/log.csv");
    const int c = log.Column("W_norm");
    for (const auto& row : log.rows) ASSERT_NEAR(row[c], Norm(learned), 1e-12 * Norm(learned));
    // The resolved scenario holds the imported values themselves.
    const nlohmann::json resolved = nlohmann::json::parse(std::ifstream(out + "/config.json"));
    EXPECT_EQ(resolved["controller"]["fuzzy"]["initial_weights"].get<std::vector<std::vector<double>>>(), learned.W);
    EXPECT_FALSE(resolved["controller"]["fuzzy"].contains("import"));
  }
  // An import beside memberships of its own is bad input.
  const std::string both = Scenario([](nlohmann::json& j) {
    j["controller"]["fuzzy"] = {{"import", "learned.fis"}, {"count", 3}};
  }, "both.json");
  const auto r = Run("simulate --config " + Quote(both) + " --out " + Quote(Path("c")) + " --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("controller.fuzzy.count: given beside `import`"), std::string::npos) << r.err;
}

TEST_F(FuzzyCliTest, BadFuzzyFilesExit2WithOneLineNamingTheLine) {
  const std::string in = Write("in.csv", "s1,s2,s3\n0,0,0\n");
  const std::string mamdani = Write("m.fis", "[System]\nName='x'\nType='mamdani'\n");
  auto r = Run("fuzzy-eval --fis " + Quote(mamdani) + " --in " + Quote(in));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "fassmc: " + mamdani + ": line 3: Type: expected 'sugeno' (a Takagi-Sugeno system; Mamdani outputs are not representable), got 'mamdani'\n");
  const std::string fll = Write("b.fll", "Engine: x\nInputVariable: s1\n  enabled: true\n  term: a Sigmoid 0 1\n");
  r = Run("fuzzy-eval --fis " + Quote(fll) + " --in " + Quote(in));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(fll + ": line 4: membership a: expected one of Gaussian, Triangle, Ramp, Trapezoid, got Sigmoid"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  r = Run("fuzzy-eval --fis " + Quote(Write("x.txt", "")) + " --in " + Quote(in));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--fis: expected a .fis or .fll file"), std::string::npos) << r.err;
  r = Run("export-fuzzy --in " + Quote(Write("s.json", "{\"W\": []}")) + " --out " + Quote(Path("f.fis")));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("s.json: centers: "), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("f.fis")));
}

}  // namespace
}  // namespace fassmc
