// libFuzzer targets, one per reader of user files, built from this one source
// with FASSMC_FUZZ_TARGET naming the reader (tests/fuzz/CMakeLists.txt).
// A reader may refuse its input only as bad input (std::invalid_argument:
// ConfigError, FieldError, RecordingError), which the CLI turns into exit
// status 2 and one line. Anything else is a finding: a crash, a sanitizer
// report, a hang, memory without bound, or another exception (the CLI would
// report it as status 1, "error", instead of naming the bad field).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "io/fuzzy_files.h"
#include "io/identification_io.h"
#include "io/scenario.h"
#include "io/study_config.h"
#include "io/tuning_config.h"

namespace {

using namespace fassmc;

// The input as a file, for readers that take a path (as the CLI's do).
const std::string& InputPath() {
  static const std::string path = "/dev/shm/fassmc_fuzz_" + std::to_string(::getpid()) + ".in";
  return path;
}

void WriteInput(const uint8_t* data, size_t size) {
  FILE* f = std::fopen(InputPath().c_str(), "wb");
  if (!f) std::abort();
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
}

const Scenario& Paper() {
  static const Scenario s = ReadScenario(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/paper.json");
  return s;
}

// The `log` section of the shipped logger-file config: CSVs read through a format.
const identification::LogFormat& LoggerFormat() {
  static const identification::LogFormat f = [] {
    auto opt = ReadIdentifyConfig(std::string(FASSMC_SOURCE_DIR) + "/experiments/paper/identification/identify_robot.json");
    opt.log->Validate(3);
    return *opt.log;
  }();
  return f;
}

void Read(const std::string& path) {
  const std::string target = FASSMC_FUZZ_TARGET;
  if (target == "scenario") {
    ReadScenario(path);
  } else if (target == "tuning") {
    ReadTuningJob(path);
  } else if (target == "validation") {
    ReadValidationJob(path);
  } else if (target == "study") {
    ReadStudy(path);
  } else if (target == "identify") {
    auto opt = ReadIdentifyConfig(path);
    if (opt.log) opt.log->Validate(3);
  } else if (target == "robot") {
    ReadRobotOrScenario(path);
  } else if (target == "gain_set") {
    ReadGainSet(path, Paper());
  } else if (target == "trajectory") {
    Scenario sc = Paper();
    ApplyTrajectoryFile(path, false, &sc);
  } else if (target == "fuzzy_snapshot") {
    ReadFuzzySnapshot(path);
  } else if (target == "fis" || target == "fll") {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    std::string text;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
    if (target == "fis") {
      ParseFis(text, path);
    } else {
      ParseFll(text, path);
    }
  } else if (target == "csv_log") {
    ReadRecording(path, 3);
    ReadRecording(path, 3, &LoggerFormat());
  } else {
    std::fprintf(stderr, "unknown fuzz target %s\n", FASSMC_FUZZ_TARGET);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  Paper();
  LoggerFormat();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  WriteInput(data, size);
  try {
    Read(InputPath());
  } catch (const std::invalid_argument&) {
    // Bad input, reported as such: not a finding.
  }
  return 0;
}
