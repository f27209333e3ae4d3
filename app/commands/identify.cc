// fassmc identify: the robot's dynamic parameters from a recorded log, with
// what the log does and does not determine; and fassmc excite: a trajectory
// designed to make that log informative (docs/identification.md).
#include <cstdio>
#include <filesystem>
#include <map>

#include "app/commands/commands.h"
#include "app/jobs/interrupt.h"
#include "app/jobs/progress.h"
#include "identification/excitation.h"
#include "identification/identify.h"
#include "io/csv.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/identification_io.h"
#include "io/scenario.h"
#include "models/registry.h"

namespace fassmc {
namespace {

namespace id = identification;

int NumJoints(const RobotParams<double>& robot) { return robot.num_chains(); }

// The directory an output file goes into, created if missing.
void MakeParentDirectories(const std::string& file) {
  const std::string dir = std::filesystem::path(file).parent_path().string();
  if (!dir.empty()) MakeDirectories(dir);
}

// What identify reads, and where it writes: the settings, the log format,
// the payload log (relative to the config's directory) and the companions'
// stem (ID.json without ".json").
struct IdentifySetup {
  id::IdentifyOptions opt;
  const id::LogFormat* format = nullptr;
  std::string payload_path;
  std::string stem;
};

IdentifySetup ReadSetup(const IdentifyArgs& args, const RobotParams<double>& robot) {
  const int joints = NumJoints(robot);
  IdentifySetup s;
  const std::vector<std::string> names = DynamicParamNames(robot);
  s.opt = args.config.empty() ? id::IdentifyOptions{} : ReadIdentifyConfig(args.config, names);
  s.opt.set_parameter_names(names);
  if (args.threads >= 0) s.opt.threads = args.threads;  // --threads over the config's
  // The log section's per-joint scales and offsets, for this robot's joints.
  if (s.opt.log) CheckedAt(args.config, "log", [&] { s.opt.log->Validate(joints); });
  s.format = s.opt.log ? &*s.opt.log : nullptr;
  if (s.opt.drive_gains) {
    s.payload_path = s.opt.drive_gains->payload_log;
    if (std::filesystem::path(s.payload_path).is_relative()) {
      s.payload_path = (std::filesystem::path(args.config).parent_path() / s.payload_path).string();
    }
  }
  const std::string& out = args.out;
  s.stem = out.size() > 5 && out.substr(out.size() - 5) == ".json" ? out.substr(0, out.size() - 5) : out;
  return s;
}

// Every output, checked before reading the logs: none is an input, each can be written.
void CheckOutputs(const IdentifyArgs& args, const IdentifySetup& s) {
  const std::vector<FlagPath> inputs{{"--robot", args.robot},   {"--log", args.log},
                                     {"--config", args.config}, {"--validate", args.validate},
                                     {"drive_gains.payload_log", s.payload_path}};
  CheckOutputFile({"--out", args.out}, inputs);
  if (!args.out_robot.empty() && SamePath(args.out_robot, args.out)) {
    throw ConfigError("--out-robot: " + args.out_robot + " is also --out");
  }
  CheckOutputFile({"--out-robot", args.out_robot}, inputs);
  for (const char* ext : {".fit.csv", ".validation.csv", ".torques.png", ".torques.svg"}) {
    CheckOutputFile({"--out (beside it, " + s.stem + ext + ")", s.stem + ext}, inputs);
  }
}

// The logs: the one fitted, the held-out one (--validate) and the payload log (drive gains).
struct IdentifyLogs {
  id::Recording fitted, held_out, payload;
};

IdentifyLogs ReadLogs(const IdentifyArgs& args, const IdentifySetup& s, int joints) {
  IdentifyLogs logs;
  logs.fitted = ReadRecording(args.log, joints, s.format);
  if (!args.validate.empty()) logs.held_out = ReadRecording(args.validate, joints, s.format);
  if (s.opt.drive_gains) logs.payload = ReadRecording(s.payload_path, joints, s.format);
  return logs;
}

// The fit, each iteration's cost as progress; bad input as a ConfigError
// naming the file at fault. Ctrl-C stops the solver; what it reached is
// still returned, marked interrupted.
id::IdentifyResult Fit(const RobotParams<double>& robot, const IdentifyArgs& args, const IdentifySetup& s,
                       const IdentifyLogs& logs, Reporter* reporter) {
  auto progress = [&](int it, double cost) {
    char detail[64];
    std::snprintf(detail, sizeof detail, "iteration %d: cost %.6g", it, cost);
    reporter->Progress(it, s.opt.max_iterations, detail);
  };
  try {
    id::IdentifyResult res =
        id::Identify(robot, logs.fitted, s.opt, progress, InterruptFlag(), s.opt.drive_gains ? &logs.payload : nullptr);
    reporter->EndProgress();
    return res;
  } catch (const ConfigError&) {
    throw;
  } catch (const id::RecordingError& e) {
    throw LogError(args.log, e, s.format);
  } catch (const FieldError& e) {
    throw ConfigError(args.config.empty() ? args.robot : args.config, e.field(), e.message());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(args.log, "", e.what());
  }
}

// The identified robot's torques on the held-out log.
id::TorqueFit Predict(const id::IdentifyResult& res, const IdentifyArgs& args, const IdentifySetup& s,
                      const IdentifyLogs& logs) {
  try {
    return id::PredictTorques(res.robot, logs.held_out, s.opt.preprocess, s.opt.threads, &res.gains);
  } catch (const id::RecordingError& e) {
    throw LogError(args.validate, e, s.format);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(args.validate, "", e.what());
  }
}

// The compared torques as CSV: t, then per joint measured and model (N m).
std::string TorquesCsv(const id::TorqueFit& f) {
  std::vector<std::string> header{"t"};
  for (size_t i = 0; i < f.rms_error.size(); ++i) {
    header.push_back("tau" + std::to_string(i + 1) + "_measured");
    header.push_back("tau" + std::to_string(i + 1) + "_model");
  }
  std::vector<std::vector<double>> rows;
  for (size_t k = 0; k < f.t.size(); ++k) {
    std::vector<double> r{f.t[k]};
    for (Eigen::Index i = 0; i < f.measured.cols(); ++i) {
      r.push_back(f.measured(k, i));
      r.push_back(f.model(k, i));
    }
    rows.push_back(r);
  }
  return FormatCsv(header, rows);
}

// The torques compared, beside ID.json: BASE.fit.csv, BASE.validation.csv,
// their figure and the identified robot; the files written, for ID.json (a
// companion an earlier run left and this one does not write is removed).
std::vector<std::string> WriteCompanions(const IdentifyArgs& args, const IdentifySetup& s, int joints,
                                         const id::IdentifyResult& res, const id::TorqueFit* validation,
                                         const Reporter& reporter) {
  const std::string& stem = s.stem;
  MakeParentDirectories(args.out);
  std::vector<TorquePanel> csvs{{"fit on " + args.log, stem + ".fit.csv"}};
  WriteFileAtomic(stem + ".fit.csv", TorquesCsv(res.fit));
  if (validation) {
    csvs.push_back({"prediction of " + args.validate, stem + ".validation.csv"});
    WriteFileAtomic(stem + ".validation.csv", TorquesCsv(*validation));
  } else {
    std::remove((stem + ".validation.csv").c_str());
  }
  std::vector<std::string> files;
  std::string why;
  if (args.figures && RenderFigures({TorqueFigure(csvs, joints, stem + ".torques")}, &why)) {
    files = {stem + ".torques.png", stem + ".torques.svg"};
    reporter.Text("  figure: %s.torques.{png,svg}", stem.c_str());
  } else {
    if (args.figures) reporter.Warning("%s", why.c_str());
    for (const char* ext : {".torques.png", ".torques.svg"}) std::remove((stem + ext).c_str());
  }
  for (const TorquePanel& p : csvs) files.push_back(p.csv);
  if (!args.out_robot.empty()) {
    MakeParentDirectories(args.out_robot);
    WriteFileAtomic(args.out_robot, WriteFields(res.robot).dump(2) + "\n");
    files.push_back(args.out_robot);
  }
  return files;
}

// How the log was cut and resampled, when it was.
void ReportPreprocessing(const id::IdentifyResult& res, const id::Recording& rec, const IdentifyArgs& args,
                         const Reporter& reporter) {
  int used = 0, resampled = 0, splits = 0;
  for (const id::LogSegment& g : res.segments) {
    used += g.samples > 0;
    resampled += g.samples > 0 && g.resampled;
  }
  for (const id::TimeGap& g : res.gaps) splits += g.split;
  if (res.segments.size() > 1 || !res.gaps.empty() || resampled > 0) {
    reporter.Text("  time stamps: nominal step %.4g ms; %zu gaps (%d split the log, %zu bridged); %d of %zu segments "
                  "used, %d resampled from their stamps",
                  1e3 * res.nominal_step, res.gaps.size(), splits, res.gaps.size() - splits, used, res.segments.size(),
                  resampled);
  }
  if (!rec.has_velocity()) {
    reporter.Text("  positions only: velocities and accelerations differentiated (see preprocessing in %s)",
                  args.out.c_str());
  }
}

// The table of values, the base parameters, the drive gains and the fit.
void ReportEstimate(const id::IdentifyResult& res, const Reporter& reporter) {
  reporter.Text("  rank %d of %zu free parameters, condition %.3g; %d iterations, %.3f s", res.before.rank,
                res.before.free.size(), res.after.condition, res.iterations, res.seconds);
  reporter.Text("  %-5s %12s %12s %12s  %s", "param", "initial", "value", "std error", "status");
  for (const auto& p : res.params) {
    char se[32] = "-";
    if (p.std_error >= 0) std::snprintf(se, sizeof se, "%.3g", p.std_error);
    reporter.Text("  %-5s %12.6g %12.6g %12s  %s", p.name.c_str(), p.initial, p.value, se,
                  id::ParamStatusName(p.status));
  }
  for (const auto& b : res.base) {
    if (b.terms.size() > 1) reporter.Text("  base parameter: %s = %.6g", b.Formula().c_str(), b.value);
  }
  for (size_t i = 0; i < res.gains.size(); ++i) {
    reporter.Text("  drive gain %zu: %.6g (std error %.3g)", i + 1, res.gains[i], res.gain_std_errors[i]);
  }
  if (!res.gains.empty()) reporter.Text("  their scale is fixed by %s", res.gain_scale.c_str());
  std::string fit = "  fit: RMS torque residual";
  char b[32];
  for (double e : res.fit.rms_error) fit += (std::snprintf(b, sizeof b, " %.3g", e), b);
  fit += " N m; R^2";
  for (double r : res.fit.r_squared) fit += (std::snprintf(b, sizeof b, " %.6f", r), b);
  reporter.Text("%s", fit.c_str());
}

// The held-out log's RMS residual per joint.
void ReportValidation(const id::TorqueFit& v, const std::string& log, const Reporter& reporter) {
  std::string line = "  validation on " + log + ":";
  for (size_t i = 0; i < v.rms_error.size(); ++i) {
    char b[96];
    std::snprintf(b, sizeof b, " joint %zu %.3g N m (%.2f %%)", i + 1, v.rms_error[i],
                  100 * v.rms_error[i] / v.rms_torque[i]);
    line += b;
  }
  reporter.Text("%s", line.c_str());
}

}  // namespace

int RunIdentify(const IdentifyArgs& args) {
  Reporter reporter("identify", args.quiet);
  const RobotParams<double> robot = ReadRobotOrScenario(args.robot);
  const int joints = NumJoints(robot);
  const IdentifySetup s = ReadSetup(args, robot);
  CheckOutputs(args, s);
  const IdentifyLogs logs = ReadLogs(args, s, joints);
  const id::Recording& rec = logs.fitted;
  reporter.Result("%s, %d samples at %.4g Hz (%.3g s)%s, %s", robot.type.c_str(), rec.num_samples(),
                  1.0 / rec.median_step(), rec.t.back() - rec.t.front(), rec.has_velocity() ? "" : ", positions only",
                  id::MethodName(s.opt.method));
  const id::IdentifyResult res = Fit(robot, args, s, logs, &reporter);

  IdentificationRecord out = MakeIdentificationRecord(s.opt, res, {args.robot, args.log, args.validate,
                                                                   s.payload_path, &rec});
  std::optional<id::TorqueFit> validation;
  if (!args.validate.empty()) {
    validation = Predict(res, args, s, logs);
    out.validation = MakeTorqueFitRecord(
        *validation, "the identified robot's torques on the second log against its torques, both prepared as for the fit",
        args.validate);
    ReportValidation(*validation, args.validate, reporter);
  }
  // ID.json last, listing the companions, so that it names one whole set.
  out.files = WriteCompanions(args, s, joints, res, validation ? &*validation : nullptr, reporter);
  WriteFileAtomic(args.out, WriteFields(out).dump(2) + "\n");

  ReportPreprocessing(res, rec, args, reporter);
  ReportEstimate(res, reporter);
  for (const auto& w : res.warnings) reporter.Warning("%s", w.c_str());
  reporter.Text("  wrote %s%s%s", args.out.c_str(), args.out_robot.empty() ? "" : ", ", args.out_robot.c_str());
  if (res.interrupted) return 130;
  if (res.termination == id::Termination::kFailure) {
    reporter.Error("the solver failed after %d iterations (%s); %s holds where it stopped", res.iterations,
                   res.termination_message.c_str(), args.out.c_str());
    return 1;
  }
  return 0;
}

namespace {

// The options the flags set, by the flag's name; the design's fixed settings by their own.
void ValidateExcitation(const RobotParams<double>& robot, const id::ExcitationOptions& opt) {
  try {
    id::ExcitationOptions checked = opt;
    checked.set_parameter_names(DynamicParamNames(robot));
    checked.Validate(static_cast<int>(TaskNamesOf(robot).size()));
  } catch (const FieldError& e) {
    const std::map<std::string, std::string> kFlags{{FieldName(opt, opt.harmonics), "--harmonics"},
                                                    {FieldName(opt, opt.base_frequency_hz), "--base-frequency"},
                                                    {FieldName(opt, opt.duration), "--duration"},
                                                    {FieldName(opt, opt.max_evaluations), "--max-evaluations"},
                                                    {FieldName(opt, opt.seed), "--seed"}};
    const auto flag = kFlags.find(e.field());
    if (flag != kFlags.end()) throw ConfigError(flag->second + ": " + e.message());
    throw ConfigError("excite: the design's " + e.field() + ": " + e.message());
  }
}

void ReportExcitation(const RobotParams<double>& robot, const id::ExcitationOptions& opt,
                      const id::ExcitationResult& res, const std::string& out, const Reporter& reporter) {
  reporter.Result("%s, %d harmonics of %.3g Hz over %.3g s", robot.type.c_str(), opt.harmonics, opt.base_frequency_hz,
                  opt.duration);
  reporter.Text("  condition number %.4g (random start %.4g), rank %d, %d evaluations in %.2f s (%s)", res.condition,
                res.initial_condition, res.identifiability.rank, res.evaluations, res.seconds,
                id::ExcitationStopName(res.stop_reason));
  reporter.Text("  singularity measures >= %.3g (inverse), %.3g (direct); joint speed <= %.3g rad/s", res.min_inverse,
                res.min_direct, res.max_joint_speed);
  reporter.Text("  wrote %s; record a log with: fassmc simulate --config SCENARIO.json --trajectory %s --out DIR",
                out.c_str(), out.c_str());
}

}  // namespace

int RunExcite(const ExciteArgs& args) {
  Reporter reporter("excite", args.quiet);
  const RobotParams<double> robot = ReadRobotOrScenario(args.robot);
  CheckOutputFile({"--out", args.out}, {{"--robot", args.robot}});
  const id::ExcitationOptions& opt = args.options;
  ValidateExcitation(robot, opt);
  auto progress = [&](int evals, double cond) {
    char detail[64];
    std::snprintf(detail, sizeof detail, "best condition %.4g", cond);
    reporter.Progress(evals, opt.max_evaluations, detail);
  };
  id::ExcitationResult res;
  try {
    // Ctrl-C stops the search; the best design so far is still written.
    res = id::DesignExcitation(robot, opt, progress, InterruptFlag());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(args.robot, "", e.what());
  }
  reporter.EndProgress();
  MakeParentDirectories(args.out);
  WriteFileAtomic(args.out, WriteFields(MakeExcitationFile(opt, res, args.robot)).dump(2) + "\n");
  ReportExcitation(robot, opt, res, args.out, reporter);
  return res.stop_reason == StopReason::kInterrupted ? 130 : 0;
}

}  // namespace fassmc
