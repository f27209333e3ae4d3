// The study folder's files as declared (io/study_files.h): what is written
// reads back to the same values, the readers are strict (an unknown key, a
// value out of its limits, a file of another kind name the field), empty
// lists that say something are written, and the schemas come from the same
// declarations.
#include "io/study_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "io/files.h"
#include "io/schema.h"

namespace fassmc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class StudyFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fassmc_study_files_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The ConfigError's "file: field: message" of reading `path` with `read`.
  template <class F>
  static std::string ErrorOf(F&& read) {
    try {
      read();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

ValidationJobRecord AValidationRecord() {
  ValidationJobRecord r;
  r.study_sha256 = "abc";
  r.job = "validate/smc/evaluations-1";
  r.result.runs = 3;
  r.result.metrics.objectives = {0.00123456789012345, 21.5, 3.25};
  r.result.metrics.peak_torque = 7.5;
  r.result.metrics.failed_runs = 1;
  r.result.failed.push_back({"monte_carlo/2", SimStatus::kDiverged, "speed above max_speed"});
  r.seconds = 1.5;
  r.worker = 1;
  return r;
}

TEST_F(StudyFilesTest, AValidationRecordReadsBackToTheSameValues) {
  const ValidationJobRecord r = AValidationRecord();
  const std::string path = Write("v.json", FileText(r, -1));
  const ValidationJobRecord back = ReadValidationJobRecord(path);
  EXPECT_EQ(WriteFields(back), WriteFields(r));
  EXPECT_EQ(back.result.metrics.objectives.planar_rms_m, r.result.metrics.objectives.planar_rms_m);
  EXPECT_EQ(back.result.failed.at(0).status, SimStatus::kDiverged);
  // The metrics sit beside the other keys of the result, as front.json's points have them.
  const json j = WriteFields(r);
  for (const char* key : {"runs", "failed_runs", "failed", "planar_rms_m", "chattering", "energy", "peak_torque"}) {
    EXPECT_TRUE(j.at("result").contains(key)) << key;
  }
}

TEST_F(StudyFilesTest, EmptyListsThatSaySomethingAreWritten) {
  // No failed run, no missing point, a front without points: each still an
  // array in the file, and study.json's robot is "" without --robot.
  ValidationJobResult v;
  EXPECT_EQ(WriteFields(v).at("failed"), json::array());
  StudyFront f;
  f.budgets.emplace_back();
  f.budgets[0].budget.name = "evaluations";
  f.budgets[0].controllers.emplace_back();
  f.budgets[0].controllers[0].name = "smc";
  const json j = WriteFields(f);
  EXPECT_EQ(j.at("missing"), json::array());
  EXPECT_EQ(j.at("budgets")[0].at("controllers")[0].at("points"), json::array());
  EXPECT_FALSE(j.contains("seconds_per_evaluation")) << "no calibration: left out";
  EXPECT_EQ(WriteFields(StudyMeta()).at("robot"), "");
  // A request to tune has no values.
  EXPECT_FALSE(WriteFields(StudyJobRequest()).contains("values"));
}

TEST_F(StudyFilesTest, TheReadersAreStrict) {
  json j = WriteFields(AValidationRecord());
  j["result"]["colour"] = "red";
  const std::string unknown = Write("unknown.json", j.dump());
  EXPECT_NE(ErrorOf([&] { ReadValidationJobRecord(unknown); }).find(unknown + ": result.colour: unknown key"),
            std::string::npos);
  j = WriteFields(AValidationRecord());
  j["seconds"] = -1;
  const std::string negative = Write("negative.json", j.dump());
  EXPECT_NE(ErrorOf([&] { ReadValidationJobRecord(negative); }).find(negative + ": seconds: expected a non-negative"),
            std::string::npos);
  j = WriteFields(AValidationRecord());
  j["result"]["failed"][0]["status"] = "exploded";
  const std::string status = Write("status.json", j.dump());
  EXPECT_NE(ErrorOf([&] { ReadValidationJobRecord(status); }).find("result.failed[0].status: unknown status"),
            std::string::npos);
  // A tuning's record holds an object.
  const std::string tune = Write("tune.json", R"({"study_sha256": "abc", "job": "tune/smc/e-1/start0", "result": 3})");
  EXPECT_NE(ErrorOf([&] { ReadTuneJobRecord(tune); }).find(tune + ": result:"), std::string::npos);
  // A calibration's positive times, and its mark.
  StudyCalibration c;
  c.study_sha256 = "abc";
  c.seconds_per_evaluation = {{"smc", 0.0}};
  const std::string zero = Write("zero.json", FileText(c));
  EXPECT_NE(ErrorOf([&] { ReadStudyCalibration(zero); }).find("seconds_per_evaluation.smc: expected a positive"),
            std::string::npos);
  const std::string other = Write("other.json", R"({"study_sha256": "abc"})");
  EXPECT_NE(ErrorOf([&] { ReadStudyCalibration(other); }).find("not a calibration written by fassmc study"),
            std::string::npos);
  // A request names its kind; an unknown one is refused.
  EXPECT_EQ(ParseStudyJobRequest(R"({"kind": "validate", "start": 1, "values": [2.5]})").kind, StudyJobKind::kValidate);
  EXPECT_NE(ErrorOf([&] { ParseStudyJobRequest(R"({"kind": "simulate"})"); }).find("kind: unknown job kind"),
            std::string::npos);
}

TEST_F(StudyFilesTest, ADigestOfAnotherStudyNamesTheField) {
  StudyMeta m;
  m.study_sha256 = "abc";
  m.config = "input/config.json";
  const std::string path = Write("study.json", FileText(m));
  const StudyMeta back = ReadStudyMeta(path);
  EXPECT_NO_THROW(ExpectStudyDigest(back, path, "abc", "another"));
  EXPECT_EQ(ErrorOf([&] { ExpectStudyDigest(back, path, "def", "a study of another file"); }),
            path + ": study_sha256: a study of another file");
  EXPECT_EQ(FieldName(m, m.shard), "shard");
  const StudyFrontPoint p;
  EXPECT_EQ(FieldName(p, p.metrics.objectives.chattering), "chattering") << "found through the inline fields";
}

TEST_F(StudyFilesTest, EveryStudyFileHasASchema) {
  for (const char* kind : {"study-meta", "calibration", "study-request", "study-record", "front", "scaling"}) {
    ASSERT_NE(std::find(SchemaNames().begin(), SchemaNames().end(), kind), SchemaNames().end()) << kind;
    const json s = SchemaFor(kind);
    EXPECT_EQ(s.at("$schema"), "https://json-schema.org/draft/2020-12/schema") << kind;
  }
  // The schema's keys are the declaration's: a point of front.json.
  const json point = SchemaFor("front")["properties"]["budgets"]["items"]["properties"]["controllers"]["items"]
                                        ["properties"]["points"]["items"]["properties"];
  const json written = WriteFields(StudyFrontPoint());
  for (const auto& [key, value] : written.items()) EXPECT_TRUE(point.contains(key)) << key;
  EXPECT_EQ(SchemaFor("study-request")["properties"]["kind"]["enum"], json({"tune", "validate"}));
}

}  // namespace
}  // namespace fassmc
