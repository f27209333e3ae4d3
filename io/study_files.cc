#include "io/study_files.h"

namespace fassmc {
namespace {

// A declared value from JSON: every field of S, no other key, each field
// within its limits; errors name `file` and the field.
template <class S>
S ReadDeclared(const nlohmann::json& j, const std::string& file) {
  S s;
  ReadFields(JsonReader(j, file, ""), &s);
  CheckedAt(file, "", [&] { CheckFields(&s, FieldContext{}); });
  return s;
}

template <class S>
S ReadDeclaredFile(const std::string& path) {
  return ReadDeclared<S>(ReadJsonFile(path).json, path);
}

template <class S>
S ParseDeclared(const std::string& text, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(what, "", std::string("not valid JSON (") + e.what() + ")");
  }
  return ReadDeclared<S>(j, what);
}

}  // namespace

StudyMeta ReadStudyMeta(const std::string& path) { return ReadDeclaredFile<StudyMeta>(path); }

StudyCalibration ReadStudyCalibration(const std::string& path) {
  // The format's mark first, so that another JSON file is named as such.
  const JsonFile f = ReadJsonFile(path);
  const StudyCalibration prototype;
  const std::string mark = FieldName(prototype, prototype.fassmc_study_calibration);
  if (!f.json.is_object() || !f.json.contains(mark)) {
    throw ConfigError(path, mark, "missing: not a calibration written by fassmc study");
  }
  return ReadDeclared<StudyCalibration>(f.json, path);
}

TuneJobRecord ReadTuneJobRecord(const std::string& path) {
  TuneJobRecord r = ReadDeclaredFile<TuneJobRecord>(path);
  ReadTuningStart(r.result, path, FieldName(r, r.result));  // the result is a tuning's, or a ConfigError
  return r;
}

ValidationJobRecord ReadValidationJobRecord(const std::string& path) {
  return ReadDeclaredFile<ValidationJobRecord>(path);
}

StudyJobRequest ParseStudyJobRequest(const std::string& text) {
  return ParseDeclared<StudyJobRequest>(text, "a study job's request");
}

ValidationJobResult ParseValidationJobResult(const std::string& text) {
  return ParseDeclared<ValidationJobResult>(text, "a validation job's result");
}

}  // namespace fassmc
