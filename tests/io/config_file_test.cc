// Overrides (docs/formats.md, "Overrides"): a scenario variant and a
// --set assignment each change the one field they name, and leave the
// rest of the base as it was.
#include "io/config_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/scenario.h"
#include "io/tuning_config.h"

namespace fassmc {
namespace {

const nlohmann::json kBase = nlohmann::json::parse(R"({
  "robot": {"type": "3rrr"},
  "plant": {"mass_scale": 1.2, "b_v": 0.05, "disturbance": {"amplitude": 0.05, "frequency_hz": 1.0},
            "payload_events": [{"t": 1.0, "mass": 0.5}, {"t": 2.0, "mass": 0.0}]},
  "trajectory": {"type": "circle", "radius": 0.1, "period": 7.0},
  "sim": {"integrator": "cvode", "duration": 7.0},
  "controllers": {"smc": {"Lambda": 10, "Gamma": 5, "K": 1}}
})");

std::string OverrideErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MergeVariantSections, AVariantChangesOnlyTheFieldItNames) {
  nlohmann::json file = kBase;
  file["validation"]["scenarios"] = {{{"name", "heavy"}, {"plant", {{"m_p", 1.2}}}}};
  MergeVariantSections(&file);
  const nlohmann::json& plant = file["validation"]["scenarios"][0]["plant"];
  EXPECT_EQ(plant.at("m_p"), 1.2);
  // The base's payload events, disturbance and friction all carry over.
  EXPECT_EQ(plant.at("payload_events"), kBase.at("plant").at("payload_events"));
  EXPECT_EQ(plant.at("disturbance"), kBase.at("plant").at("disturbance"));
  EXPECT_EQ(plant.at("b_v"), 0.05);
}

TEST(MergeVariantSections, NestedObjectsMergeAndNullRestoresTheDefault) {
  nlohmann::json file = kBase;
  file["tuning"]["scenarios"] = {
      {{"plant", {{"disturbance", {{"amplitude", 0.1}}}, {"payload_events", nullptr}}}, {"sim", {{"duration", 3.0}}}}};
  MergeVariantSections(&file);
  const nlohmann::json& v = file["tuning"]["scenarios"][0];
  EXPECT_EQ(v["plant"]["disturbance"], (nlohmann::json{{"amplitude", 0.1}, {"frequency_hz", 1.0}}));
  EXPECT_FALSE(v["plant"].contains("payload_events"));
  EXPECT_EQ(v["sim"], (nlohmann::json{{"integrator", "cvode"}, {"duration", 3.0}}));
}

TEST(MergeVariantSections, ATrajectoryOfAnotherTypeReplacesTheBasesWhole) {
  nlohmann::json file = kBase;
  const nlohmann::json line = {{"type", "line"}, {"start", {0, 0}}, {"end", {0.1, 0}}};
  file["validation"]["scenarios"] = {{{"trajectory", line}}, {{"trajectory", {{"period", 4.0}}}}};
  MergeVariantSections(&file);
  EXPECT_EQ(file["validation"]["scenarios"][0]["trajectory"], line);
  EXPECT_EQ(file["validation"]["scenarios"][1]["trajectory"],
            (nlohmann::json{{"type", "circle"}, {"radius", 0.1}, {"period", 4.0}}));
}

TEST(MergeVariantSections, TheStudysValidationScenariosMergeToo) {
  nlohmann::json file = kBase;
  file["study"]["validation"]["scenarios"] = {{{"plant", {{"m_p", 0.9}}}}};
  MergeVariantSections(&file);
  EXPECT_EQ(file["study"]["validation"]["scenarios"][0]["plant"]["b_v"], 0.05);
}

TEST(ConfigAssignment, ValuesAreJsonOrStrings) {
  EXPECT_EQ(ParseAssignment("plant.m_p=0.5").value, 0.5);
  EXPECT_EQ(ParseAssignment("trajectory.type=circle").value, "circle");
  EXPECT_EQ(ParseAssignment("sim.initial_offset=[0,0,0]").value, (nlohmann::json{0, 0, 0}));
  EXPECT_TRUE(ParseAssignment("plant.payload_events=null").value.is_null());
  EXPECT_EQ(ParseAssignment("description=a=b").value, "a=b");  // the first '=' splits
}

TEST(ConfigAssignment, ABadAssignmentNamesTheFlag) {
  for (const char* bad : {"plant.m_p", "=1", "plant..m_p=1", "plant.=1", "a[x]=1", "a[1=1"}) {
    const std::string e = OverrideErrorOf([&] { ParseAssignment(bad); });
    EXPECT_EQ(e.rfind("--set: ", 0), 0u) << bad << ": " << e;
  }
}

TEST(ConfigAssignment, SetsOneFieldAndMakesTheObjectsOnItsPath) {
  nlohmann::json j = kBase;
  ApplyAssignment(ParseAssignment("plant.m_p=0.7"), &j);
  ApplyAssignment(ParseAssignment("controllers.fassmc.eta=300"), &j);
  ApplyAssignment(ParseAssignment("plant.payload_events[1].mass=0.25"), &j);
  ApplyAssignment(ParseAssignment("sim.duration=null"), &j);
  EXPECT_EQ(j["plant"]["m_p"], 0.7);
  EXPECT_EQ(j["plant"]["b_v"], 0.05);
  EXPECT_EQ(j["controllers"]["fassmc"]["eta"], 300);
  EXPECT_EQ(j["plant"]["payload_events"][1]["mass"], 0.25);
  EXPECT_EQ(j["plant"]["payload_events"][0]["mass"], 0.5);
  EXPECT_FALSE(j["sim"].contains("duration"));
}

TEST(ConfigAssignment, APathThroughANumberOrPastAnArrayIsAnError) {
  nlohmann::json j = kBase;
  const std::string through = OverrideErrorOf([&] { ApplyAssignment(ParseAssignment("plant.b_v.x=1"), &j); });
  EXPECT_NE(through.find("plant.b_v is a number, not an object"), std::string::npos) << through;
  const std::string past = OverrideErrorOf([&] { ApplyAssignment(ParseAssignment("plant.payload_events[5].t=1"), &j); });
  EXPECT_NE(past.find("has 2 elements"), std::string::npos) << past;
}

class ConfigFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() / ("fassmc_config_" + std::to_string(::getpid()) + ".json")).string();
    std::ofstream(path_) << kBase.dump(2);
  }
  void TearDown() override {
    SetConfigAssignments("", {});
    std::filesystem::remove(path_);
  }
  std::string path_;
};

TEST_F(ConfigFileTest, ASetOnTheCommandLineChangesOneFieldOfTheScenarioRead) {
  const Scenario before = ReadScenario(path_);
  SetConfigAssignments(path_, {"plant.m_p=0.8"});
  const Scenario after = ReadScenario(path_);
  EXPECT_EQ(after.plant.overrides.at("m_p"), 0.8);
  EXPECT_EQ(before.plant.overrides.count("m_p"), 0u);
  // Everything else as the file says.
  EXPECT_EQ(after.plant.overrides.at("b_v"), before.plant.overrides.at("b_v"));
  EXPECT_EQ(after.plant.mass_scale, before.plant.mass_scale);
  EXPECT_EQ(after.plant.payload_events.size(), 2u);
  EXPECT_EQ(after.sim.duration, before.sim.duration);
  EXPECT_EQ(after.trajectory.radius, before.trajectory.radius);
}

TEST_F(ConfigFileTest, TheAssignedTextHasItsOwnDigest) {
  const std::string plain = ReadConfigFile(path_).text;
  SetConfigAssignments(path_, {"plant.m_p=0.8"});
  const JsonFile set = ReadConfigFile(path_);
  EXPECT_NE(set.text, plain);
  EXPECT_EQ(nlohmann::json::parse(set.text).at("plant").at("m_p"), 0.8);
}

TEST_F(ConfigFileTest, AssignmentsApplyOnlyToTheCommandsConfig) {
  SetConfigAssignments("/some/other.json", {"plant.m_p=0.8"});
  EXPECT_EQ(ReadScenario(path_).plant.overrides.count("m_p"), 0u);
}

TEST_F(ConfigFileTest, AnAssignedValueIsCheckedLikeTheFilesOwn) {
  SetConfigAssignments(path_, {"plant.b_v=\"lots\""});
  const std::string e = OverrideErrorOf([&] { ReadScenario(path_); });
  EXPECT_NE(e.find("plant.b_v"), std::string::npos) << e;
}

}  // namespace
}  // namespace fassmc
