// The result files as declared structs written through the archive: the
// manifest lists every file with its size, sorted; metrics.json lists the
// unit of each metric that is written, and only of those; a result's fields
// marked Always() are written empty or null, the others left out when
// empty; each file's schema comes from the same declaration.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "io/files.h"
#include "io/identification_io.h"
#include "io/json_archive.h"
#include "io/run_record.h"
#include "io/tuning_config.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;

TEST(RecordsTest, TheManifestListsEveryFileWithItsSizeByPath) {
  const fs::path dir = fs::temp_directory_path() / ("fassmc_manifest_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "smc");
  std::ofstream(dir / "metrics.json") << "{}";
  std::ofstream(dir / "smc" / "log.csv") << "t\n0\n";
  std::ofstream(dir / "a.csv") << "";
  const nlohmann::json m = WriteFields(ListFiles(dir.string()));
  fs::remove_all(dir);
  const nlohmann::json expected = {{"files",
                                    {{{"path", "a.csv"}, {"bytes", 0}},
                                     {{"path", "metrics.json"}, {"bytes", 2}},
                                     {{"path", "smc/log.csv"}, {"bytes", 4}}}}};
  EXPECT_EQ(m, expected);
}

TEST(RecordsTest, MetricsListTheUnitOfEveryMetricWritten) {
  TrackingMetrics t;
  t.joint_names = {"theta1"};
  t.joint = {{0.1, 0.2}};
  t.task_names = {"x", "y", "phi"};
  t.task = {{1, 2}, {3, 4}, {5, 6}};
  nlohmann::json j = WriteFields(MakeMetricsRecord(t));
  EXPECT_TRUE(j.at("settling_time_s").is_null()) << "never settled: null, not left out";
  EXPECT_FALSE(j.contains("final_W_norm")) << "no W: left out";
  EXPECT_FALSE(j.contains("payload_changes"));
  EXPECT_FALSE(j.at("units").contains("payload_changes")) << "no unit for what is not written";
  EXPECT_EQ(j.at("units").at("task_error"), "x, y in m; phi in rad");
  EXPECT_EQ(j.at("joint_error_rad").at("theta1"), (nlohmann::json{{"rms", 0.1}, {"max", 0.2}}));
  for (const char* key : {"joint_error_rad", "task_error", "planar_error_m", "sync_error_rms_rad", "settling_time_s",
                          "control_energy", "chattering_index", "peak_torque_nm"}) {
    EXPECT_TRUE(j.at("units").contains(key)) << key;
    EXPECT_TRUE(j.contains(key)) << key;
  }
  t.payload_changes = {{0.5, 1.2}};
  t.space_dim = 3;
  j = WriteFields(MakeMetricsRecord(t));
  EXPECT_EQ(j.at("payload_changes"), (nlohmann::json::array({{{"t", 0.5}, {"mass", 1.2}}})));
  EXPECT_TRUE(j.at("units").contains("payload_changes"));
  EXPECT_EQ(j.at("units").at("task_error"), "x, y, z in m");
  // Every key written is declared in the schema.
  const nlohmann::json schema = SchemaOf(SimulateMetrics());
  for (const auto& [key, value] : j.items()) EXPECT_TRUE(schema.at("properties").contains(key)) << key;
}

// A gain set keeps each scenario's outcome; reading it back gives what was written.
TEST(RecordsTest, ARunOutcomeReadsBackAsWritten) {
  TrackingMetrics t;
  t.joint_names = {"theta1", "theta2"};
  t.joint = {{0.1, 0.2}, {0.3, 0.4}};
  t.task_names = {"x", "y", "z"};
  t.task = {{1, 2}, {3, 4}, {5, 6}};
  t.space_dim = 3;
  t.settling_time = 0.25;
  t.payload_changes = {{0.5, 1.2}};
  const nlohmann::json written = WriteFields(MakeRunOutcome(t, SimStatus::kDiverged));
  EXPECT_EQ(written.at("status"), "diverged");
  RunOutcome back;
  ReadFields(JsonReader(written, "outcome.json", ""), &back);
  EXPECT_EQ(WriteFields(back), written);
  nlohmann::json wrong = written;
  wrong["units"]["task_error"] = 3;
  EXPECT_THROW(ReadFields(JsonReader(wrong, "outcome.json", ""), &back), ConfigError) << "a unit is a string";
}

// validate's metrics.json leaves the Monte Carlo out when no plant was drawn,
// and its schema declares every key it writes either way.
TEST(RecordsTest, ValidationMetricsWriteTheMonteCarloOnlyWhenItRan) {
  ValidationMetrics v;
  v.models["fassmc"] = "scenario";
  v.scenarios["nominal"]["fassmc"].outcome.status = "ok";
  v.build = ThisBuild();
  nlohmann::json j = WriteFields(v);
  EXPECT_FALSE(j.contains("monte_carlo"));
  EXPECT_FALSE(j.contains("monte_carlo_settings"));
  EXPECT_EQ(j.at("scenarios").at("nominal").at("fassmc").at("status"), "ok");
  v.monte_carlo.emplace()["fassmc"].samples = 4;
  v.monte_carlo_settings = MonteCarloOptions();
  j = WriteFields(v);
  EXPECT_EQ(j.at("monte_carlo").at("fassmc").at("samples"), 4);
  EXPECT_EQ(j.at("monte_carlo_settings").at("seed"), 1);
  const nlohmann::json schema = SchemaOf(ValidationMetrics());
  for (const auto& [key, value] : j.items()) EXPECT_TRUE(schema.at("properties").contains(key)) << key;
}

TEST(RecordsTest, AResultWritesItsEmptyFieldsThatAreAlwaysThereAndLeavesOutTheOthers) {
  IdentificationRecord r;
  r.parameters["m1"].value = 1.0;  // no standard error, no note
  const nlohmann::json j = WriteFields(r);
  EXPECT_EQ(j.at("warnings"), nlohmann::json::array());
  EXPECT_EQ(j.at("files"), nlohmann::json::array());
  EXPECT_TRUE(j.at("parameters").at("m1").at("std_error").is_null());
  EXPECT_EQ(j.at("parameters").at("m1").at("note"), "");
  EXPECT_EQ(j.at("preprocessing").at("gaps"), nlohmann::json::array());
  EXPECT_FALSE(j.contains("validation")) << "no --validate: left out";
  EXPECT_FALSE(j.contains("drive_gains"));
  EXPECT_FALSE(j.at("solver").contains("windows")) << "equation error has no windows";
  EXPECT_FALSE(j.at("identifiability").contains("drive_gains_scale"));
  EXPECT_FALSE(j.at("fit").contains("log")) << "the fit's log is ID.json's own";
  // The schema comes from the same declaration: each key written is in it.
  const nlohmann::json schema = SchemaOf(IdentificationRecord());
  for (const auto& [key, value] : j.items()) EXPECT_TRUE(schema.at("properties").contains(key)) << key;
  EXPECT_TRUE(schema.at("properties").contains("validation"));
  EXPECT_EQ(schema.at("properties").at("parameters").at("type"), "object");
}

TEST(RecordsTest, TheRecordingFormatReadsTheLoggersColumns) {
  RecordingOptions o;
  o.format = RecordingFormat::kRobot;
  o.counts_per_rev = 4096;
  o.torque_constant = {0.2};
  const nlohmann::json j = WriteFields(MakeRecordingFormat(o, 2)).at("log");
  EXPECT_EQ(j.at("time").at("column"), "stamp");
  EXPECT_EQ(j.at("theta").at("columns"), (nlohmann::json{"enc1", "enc2"}));
  EXPECT_DOUBLE_EQ(j.at("theta").at("scale")[0].get<double>(), 2 * M_PI / 4096);
  EXPECT_EQ(j.at("tau").at("columns"), (nlohmann::json{"cur1", "cur2"}));
  EXPECT_FALSE(j.contains("dtheta")) << "positions only";
  EXPECT_DOUBLE_EQ(j.at("resolution").get<double>(), 2 * M_PI / 4096);
}

}  // namespace
}  // namespace fassmc
