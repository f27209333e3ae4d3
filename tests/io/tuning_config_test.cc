// The gain set and the files that hold one, read and written through their
// declarations: a gain set the reference tune wrote reads back to the same
// JSON, a bare one (fassmc_gain_set, robot, controller) runs, an unknown key
// or another robot is refused naming the key, and the checkpoint's and the
// start's declarations round-trip.
#include "io/tuning_config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "io/config_error.h"
#include "io/json_archive.h"
#include "io/scenario.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;

std::string Src(const std::string& rel) { return std::string(FASSMC_SOURCE_DIR) + "/" + rel; }

nlohmann::json ReadJson(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

class TuningConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fassmc_tuning_config_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const nlohmann::json& j) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << j.dump(2);
    return path;
  }
  // The ConfigError message of reading `j` as a gain set for the paper's robot.
  std::string Refusal(const nlohmann::json& j) {
    try {
      ReadGainSet(Write("g.json", j), paper_);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  const Scenario paper_ = ReadScenario(Src("experiments/paper/paper.json"));
  // A gain set the reference tune wrote (the fuzzers' seed).
  const nlohmann::json written_ = ReadJson(Src("tests/fuzz/seeds/gain_set/smc_bl.json"));
};

TEST_F(TuningConfigTest, AWrittenGainSetReadsBackToTheSameJson) {
  const GainSet g = ReadGainSet(Write("written.json", written_), paper_);
  EXPECT_EQ(g.robot_type, "3rrr");
  EXPECT_EQ(g.num_joints, 3);
  EXPECT_TRUE(g.has_model);
  EXPECT_EQ(WriteFields(g.controller), written_["controller"]);
  // Through the declaration and back: every key and value kept.
  const nlohmann::json start = {{"cost", 1.0}, {"evaluations", 3}, {"stop_reason", "maxeval"}, {"gain_set", written_}};
  const TuningStart t = ReadTuningStart(start, "start.json", "");
  EXPECT_EQ(WriteFields(t.gain_set), written_);
  EXPECT_EQ(WriteFields(t), start);
  EXPECT_FALSE(t.start.has_value()) << "a study's start result has no number of its own";
}

TEST_F(TuningConfigTest, ABareGainSetRunsAndTheWriterLeavesOutWhatIsNotGiven) {
  const nlohmann::json bare = {{"fassmc_gain_set", 1}, {"robot", written_["robot"]}, {"controller", written_["controller"]}};
  const GainSet g = ReadGainSet(Write("bare.json", bare), paper_);
  EXPECT_FALSE(g.has_model);
  // No on_bounds when no tunable ended on a bound; listed when one did.
  GainSetFile f;
  EXPECT_FALSE(WriteFields(f).contains("on_bounds"));
  f.on_bounds.push_back({"eta", BoundSide::kUpper, 2.5});
  EXPECT_EQ(WriteFields(f)["on_bounds"], nlohmann::json::parse(R"([{"name": "eta", "bound": "upper", "value": 2.5}])"));
}

TEST_F(TuningConfigTest, ABadGainSetIsRefusedNamingTheKey) {
  nlohmann::json j = written_;
  j["colour"] = "red";
  EXPECT_NE(Refusal(j).find("colour: unknown key"), std::string::npos) << Refusal(j);
  j = written_;
  j["provenance"]["seeed"] = 1;
  EXPECT_NE(Refusal(j).find("provenance.seeed: unknown key"), std::string::npos) << Refusal(j);
  j = written_;
  j["robot"]["num_joints"] = 2;
  EXPECT_NE(Refusal(j).find("robot.num_joints: the gains are for 2 joints"), std::string::npos) << Refusal(j);
  j = written_;
  j["model"] = WriteFields(ReadRobot(JsonReader(nlohmann::json{{"type", "five_bar"}}, "five.json", "")));
  EXPECT_NE(Refusal(j).find("model.type: the gains' model is a five_bar"), std::string::npos) << Refusal(j);
  j = written_;
  j.erase("fassmc_gain_set");
  EXPECT_NE(Refusal(j).find("fassmc_gain_set: missing"), std::string::npos) << Refusal(j);
  j = written_;
  j["on_bounds"] = nlohmann::json::parse(R"([{"name": "eta", "bound": "sideways", "value": 1}])");
  EXPECT_NE(Refusal(j).find("on_bounds[0].bound: unknown bound \"sideways\""), std::string::npos) << Refusal(j);
  // Negative control: the gain set as written is accepted.
  EXPECT_EQ(Refusal(written_), "");
}

TEST_F(TuningConfigTest, CheckpointsRoundTripThroughTheirDeclarations) {
  TuneCheckpoint c;
  c.digests.config_sha256 = "ab";
  c.algorithm = "LD_LBFGS";
  c.tunables = {"Lambda[0]", "eta"};
  c.evaluations.push_back({{0.5, 1.5}, {-1.0, 2.0}, 3.0, 0.25});
  const nlohmann::json j = WriteFields(c);
  EXPECT_EQ(j["config_sha256"], "ab");
  EXPECT_FALSE(j.contains("robot_sha256")) << "no --robot: left out";
  TuneCheckpoint back;
  ReadFields(JsonReader(j, "c.json", ""), &back);
  EXPECT_EQ(WriteFields(back), j);
  const std::string path = Write("c.json", j);
  const tuning::SearchReplay replay = ReadCheckpoint(path, c);
  ASSERT_EQ(replay.evaluations.size(), 1u);
  EXPECT_EQ(replay.evaluations[0].gradient, (std::vector<double>{-1.0, 2.0}));
  // Another tuning file's checkpoint is refused naming the digest.
  TuneCheckpoint other = c;
  other.digests.config_sha256 = "cd";
  try {
    ReadCheckpoint(path, other);
    ADD_FAILURE() << "another job's checkpoint was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("config_sha256: the checkpoint is of another tuning file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace fassmc
