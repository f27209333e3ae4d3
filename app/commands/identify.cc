// fassmc identify: the robot's dynamic parameters from a recorded log, with
// what the log does and does not determine; and fassmc excite: a trajectory
// designed to make that log informative.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "app/commands/commands.h"
#include "app/jobs/interrupt.h"
#include "common/version.h"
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

int NumJoints(const RobotParams<double>& robot) {
  int n = 0;
  DispatchMechanism(robot.type, [&](auto tag) { n = decltype(tag)::template Of<double>::kNumActive; });
  return n;
}

nlohmann::json FitToJson(const id::TorqueFit& f) {
  nlohmann::json share = nlohmann::json::array();
  for (size_t i = 0; i < f.rms_error.size(); ++i) {
    share.push_back(f.rms_torque[i] > 0 ? f.rms_error[i] / f.rms_torque[i] : 0.0);
  }
  return {{"rms_error_nm", f.rms_error},
          {"rms_torque_nm", f.rms_torque},
          {"share_of_rms_torque", share},
          {"r_squared", f.r_squared},
          {"samples", f.num_samples}};
}

nlohmann::json IdentifiabilityToJson(const id::Identifiability& a) {
  return {{"free", a.free},
          {"rank", a.rank},
          {"condition_number", std::isfinite(a.condition) ? nlohmann::json(a.condition) : nlohmann::json(nullptr)},
          {"singular_values", a.singular_values},
          {"identified", a.base},
          {"not_identifiable", a.dependent}};
}

// What the preprocessing did: in words, and the log's segments and gaps.
nlohmann::json PreprocessingToJson(const id::IdentifyResult& res) {
  nlohmann::json segments = nlohmann::json::array(), gaps = nlohmann::json::array();
  for (const id::LogSegment& g : res.segments) {
    segments.push_back({{"t_begin", g.t_begin},
                        {"t_end", g.t_end},
                        {"log_samples", g.raw_samples},
                        {"samples", g.samples},
                        {"resampled", g.resampled},
                        {"used", g.samples > 0}});
  }
  for (const id::TimeGap& g : res.gaps) {
    gaps.push_back({{"t", g.t}, {"duration_s", g.duration}, {"handled", g.split ? "split" : "bridged"}});
  }
  return {{"description", res.preprocessing},
          {"nominal_step_s", res.nominal_step},
          {"segments", segments},
          {"gaps", gaps}};
}

// The directory an output file goes into, created if missing.
void MakeParentDirectories(const std::string& file) {
  const std::string dir = std::filesystem::path(file).parent_path().string();
  if (!dir.empty()) MakeDirectories(dir);
}

nlohmann::json Nullable(double v) { return v >= 0 ? nlohmann::json(v) : nlohmann::json(nullptr); }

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

// One panel per joint and log: measured against model torque, and their difference.
// True when the figure was drawn.
bool DrawTorques(const std::vector<std::pair<std::string, std::string>>& csvs, int joints, const std::string& base,
                 bool quiet) {
  std::string body = "set datafile separator ','\nset grid\nset key top right noenhanced\nset xlabel 't [s]'\n"
                     "set multiplot layout " + std::to_string(joints) + "," + std::to_string(csvs.size()) + "\n";
  for (int i = 0; i < joints; ++i) {
    for (const auto& [title, csv] : csvs) {
      const std::string f = GnuplotQuote(csv), m = std::to_string(2 + 2 * i), p = std::to_string(3 + 2 * i);
      body += "set title '" + title + ", joint " + std::to_string(i + 1) + "' noenhanced\nset ylabel 'tau [N m]'\n"
              "plot " + f + " skip 1 using 1:" + m + " with lines lw 2 lc rgb '#1f77b4' title 'measured', " + f +
              " skip 1 using 1:" + p + " with lines dt 2 lw 1.5 lc rgb '#d62728' title 'model', " + f +
              " skip 1 using 1:(10*($" + m + "-$" + p + ")) with lines lw 1 lc rgb '#2ca02c' title '10 x (measured - model)'\n";
    }
  }
  body += "unset multiplot\n";
  std::string why;
  if (!RenderFigures({{body, base + ".torques", 700 * static_cast<int>(csvs.size()), 300 * joints}}, &why)) {
    std::cerr << "fassmc identify: warning: " << why << "\n";
    return false;
  }
  if (!quiet) std::printf("  figure: %s.torques.{png,svg}\n", base.c_str());
  return true;
}

}  // namespace

int RunIdentify(const IdentifyArgs& args) {
  const RobotParams<double> robot = ReadRobotOrScenario(args.robot);
  const int joints = NumJoints(robot);
  id::IdentifyOptions opt = args.config.empty() ? id::IdentifyOptions{} : ReadIdentifyConfig(args.config);
  if (args.threads >= 0) opt.threads = args.threads;  // --threads over the config's
  // The log section's per-joint scales and offsets, for this robot's joints.
  if (opt.log) CheckedAt(args.config, "log", [&] { opt.log->Validate(joints); });
  const id::LogFormat* format = opt.log ? &*opt.log : nullptr;
  // The payload log of the drive gains, relative to the config's directory.
  std::string payload_path;
  if (opt.drive_gains) {
    payload_path = opt.drive_gains->payload_log;
    if (std::filesystem::path(payload_path).is_relative()) {
      payload_path = (std::filesystem::path(args.config).parent_path() / payload_path).string();
    }
  }
  // Every output, checked before reading the logs: none is an input, each can be written.
  const std::string stem = args.out.size() > 5 && args.out.substr(args.out.size() - 5) == ".json"
                               ? args.out.substr(0, args.out.size() - 5)
                               : args.out;
  {
    const std::vector<FlagPath> inputs{{"--robot", args.robot},      {"--log", args.log},
                                       {"--config", args.config},    {"--validate", args.validate},
                                       {"drive_gains.payload_log", payload_path}};
    CheckOutputFile({"--out", args.out}, inputs);
    if (!args.out_robot.empty() && SamePath(args.out_robot, args.out)) {
      throw ConfigError("--out-robot: " + args.out_robot + " is also --out");
    }
    CheckOutputFile({"--out-robot", args.out_robot}, inputs);
    for (const char* ext : {".fit.csv", ".validation.csv", ".torques.png", ".torques.svg"}) {
      CheckOutputFile({"--out (beside it, " + stem + ext + ")", stem + ext}, inputs);
    }
  }

  const id::Recording rec = ReadRecording(args.log, joints, format);
  id::Recording held_out;
  if (!args.validate.empty()) held_out = ReadRecording(args.validate, joints, format);
  id::Recording payload;
  if (opt.drive_gains) payload = ReadRecording(payload_path, joints, format);

  if (!args.quiet) {
    std::printf("fassmc identify: %s, %d samples at %.4g Hz (%.3g s)%s, %s\n", robot.type.c_str(), rec.num_samples(),
                1.0 / rec.median_step(), rec.t.back() - rec.t.front(), rec.has_velocity() ? "" : ", positions only",
                id::MethodName(opt.method));
  }
  auto progress = [&](int it, double cost) {
    if (!args.quiet) std::fprintf(stderr, "  iteration %d: cost %.6g\n", it, cost);
  };
  id::IdentifyResult res;
  try {
    // Ctrl-C stops the solver; what it reached is still written, marked interrupted.
    res = id::Identify(robot, rec, opt, progress, InterruptFlag(), opt.drive_gains ? &payload : nullptr);
  } catch (const ConfigError&) {
    throw;
  } catch (const id::RecordingError& e) {
    throw LogError(args.log, e, format);
  } catch (const FieldError& e) {
    throw ConfigError(args.config.empty() ? args.robot : args.config, e.field(), e.message());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(args.log, "", e.what());
  }

  nlohmann::json out;
  out["method"] = id::MethodName(res.method);
  out["settings"] = IdentifyOptionsToJson(opt);
  out["preprocessing"] = PreprocessingToJson(res);
  out["robot_file"] = args.robot;
  out["log"] = {{"file", args.log},
                {"samples", rec.num_samples()},
                {"rate_hz", 1.0 / rec.median_step()},
                {"duration_s", rec.t.back() - rec.t.front()},
                {"has_velocity", rec.has_velocity()},
                {"has_acceleration", rec.has_acceleration()},
                {"samples_fitted", res.num_samples}};
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : res.params) {
    params[p.name] = {{"value", p.value},
                      {"initial", p.initial},
                      {"std_error", Nullable(p.std_error)},
                      {"relative_std_error",
                       p.std_error >= 0 && p.value != 0 ? nlohmann::json(p.std_error / std::abs(p.value))
                                                        : nlohmann::json(nullptr)},
                      {"status", id::ParamStatusName(p.status)},
                      {"note", p.note}};
  }
  out["parameters"] = params;
  out["identifiability"] = {{"at_initial_guess", IdentifiabilityToJson(res.before)},
                            {"at_solution", IdentifiabilityToJson(res.after)}};
  nlohmann::json base = nlohmann::json::array();
  for (const auto& b : res.base) {
    nlohmann::json terms = nlohmann::json::object();
    for (const auto& [n, c] : b.terms) terms[n] = c;
    base.push_back({{"name", b.name},
                    {"formula", b.Formula()},
                    {"terms", terms},
                    {"value", b.value},
                    {"std_error", Nullable(b.std_error)}});
  }
  out["base_parameters"] = base;
  if (opt.drive_gains) {
    out["drive_gains"] = {{"gains", res.gains},
                          {"std_errors", nlohmann::json::array()},
                          {"payload_log", payload_path},
                          {"payload_mass_kg", opt.drive_gains->payload_mass},
                          {"payload_samples_fitted", res.payload_samples},
                          {"scale_fixed_by", res.gain_scale},
                          {"note", "the factor on each joint's torque as the log section reads it "
                                   "(true torque constant = gain x the section's scale)"}};
    for (double e : res.gain_std_errors) out["drive_gains"]["std_errors"].push_back(Nullable(e));
    out["identifiability"]["drive_gains_scale"] = res.gain_scale;
  }
  out["fit"] = FitToJson(res.fit);
  out["fit"]["note"] = "filtered torques of the identification log, as fitted (see preprocessing)";
  id::TorqueFit validation;
  if (!args.validate.empty()) {
    id::TorqueFit& v = validation;
    try {
      v = id::PredictTorques(res.robot, held_out, opt.preprocess, opt.threads, &res.gains);
    } catch (const id::RecordingError& e) {
      throw LogError(args.validate, e, format);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(args.validate, "", e.what());
    }
    out["validation"] = FitToJson(v);
    out["validation"]["log"] = args.validate;
    out["validation"]["note"] =
        "the identified robot's torques on the second log against its torques, both prepared as for the fit";
    if (!args.quiet) {
      std::printf("  validation on %s:", args.validate.c_str());
      for (size_t i = 0; i < v.rms_error.size(); ++i) {
        std::printf(" joint %zu %.3g N m (%.2f %%)", i + 1, v.rms_error[i], 100 * v.rms_error[i] / v.rms_torque[i]);
      }
      std::printf("\n");
    }
  }
  out["solver"] = {{"iterations", res.iterations},
                   {"initial_cost", res.initial_cost},
                   {"final_cost", res.final_cost},
                   {"termination", EnumName(res.termination)},
                   {"message", res.termination_message},
                   {"seconds", res.seconds}};
  if (res.method == id::Method::kOutputError) out["solver"]["windows"] = res.num_windows;
  out["warnings"] = res.warnings;
  out["interrupted"] = res.interrupted;
  out["fassmc_version"] = kVersion;
  out["git_commit"] = kGitCommit;
  // The torques compared, beside ID.json: BASE.fit.csv, BASE.validation.csv
  // and their figure; ID.json last, listing them, so that it names one whole
  // set (a companion an earlier run left and this one does not write is removed).
  MakeParentDirectories(args.out);
  std::vector<std::pair<std::string, std::string>> csvs{{"fit on " + args.log, stem + ".fit.csv"}};
  WriteFileAtomic(stem + ".fit.csv", TorquesCsv(res.fit));
  if (!args.validate.empty()) {
    csvs.push_back({"prediction of " + args.validate, stem + ".validation.csv"});
    WriteFileAtomic(stem + ".validation.csv", TorquesCsv(validation));
  } else {
    std::remove((stem + ".validation.csv").c_str());
  }
  if (args.figures && DrawTorques(csvs, joints, stem, args.quiet)) {
    out["files"] = {stem + ".torques.png", stem + ".torques.svg"};
  } else {
    for (const char* ext : {".torques.png", ".torques.svg"}) std::remove((stem + ext).c_str());
    out["files"] = nlohmann::json::array();
  }
  for (const auto& [what, csv] : csvs) out["files"].push_back(csv);
  if (!args.out_robot.empty()) {
    MakeParentDirectories(args.out_robot);
    WriteFileAtomic(args.out_robot, WriteFields(res.robot).dump(2) + "\n");
    out["files"].push_back(args.out_robot);
  }
  WriteFileAtomic(args.out, out.dump(2) + "\n");

  if (!args.quiet) {
    int used = 0, resampled = 0, splits = 0;
    for (const id::LogSegment& g : res.segments) {
      used += g.samples > 0;
      resampled += g.samples > 0 && g.resampled;
    }
    for (const id::TimeGap& g : res.gaps) splits += g.split;
    if (res.segments.size() > 1 || !res.gaps.empty() || resampled > 0) {
      std::printf("  time stamps: nominal step %.4g ms; %zu gaps (%d split the log, %zu bridged); %d of %zu segments "
                  "used, %d resampled from their stamps\n",
                  1e3 * res.nominal_step, res.gaps.size(), splits, res.gaps.size() - splits, used, res.segments.size(),
                  resampled);
    }
    if (!rec.has_velocity()) {
      std::printf("  positions only: velocities and accelerations differentiated (see preprocessing in %s)\n",
                  args.out.c_str());
    }
    std::printf("  rank %d of %zu free parameters, condition %.3g; %d iterations, %.3f s\n", res.before.rank,
                res.before.free.size(), res.after.condition, res.iterations, res.seconds);
    std::printf("  %-5s %12s %12s %12s  %s\n", "param", "initial", "value", "std error", "status");
    for (const auto& p : res.params) {
      char se[32] = "-";
      if (p.std_error >= 0) std::snprintf(se, sizeof se, "%.3g", p.std_error);
      std::printf("  %-5s %12.6g %12.6g %12s  %s\n", p.name.c_str(), p.initial, p.value, se,
                  id::ParamStatusName(p.status));
    }
    for (const auto& b : res.base) {
      if (b.terms.size() > 1) std::printf("  base parameter: %s = %.6g\n", b.Formula().c_str(), b.value);
    }
    for (size_t i = 0; i < res.gains.size(); ++i) {
      std::printf("  drive gain %zu: %.6g (std error %.3g)\n", i + 1, res.gains[i], res.gain_std_errors[i]);
    }
    if (!res.gains.empty()) std::printf("  their scale is fixed by %s\n", res.gain_scale.c_str());
    std::printf("  fit: RMS torque residual");
    for (double e : res.fit.rms_error) std::printf(" %.3g", e);
    std::printf(" N m; R^2");
    for (double r : res.fit.r_squared) std::printf(" %.6f", r);
    std::printf("\n");
    for (const auto& w : res.warnings) std::printf("  warning: %s\n", w.c_str());
    std::printf("  wrote %s%s%s\n", args.out.c_str(), args.out_robot.empty() ? "" : ", ", args.out_robot.c_str());
  }
  if (res.interrupted) return 130;
  if (res.termination == id::Termination::kFailure) {
    std::cerr << "fassmc identify: the solver failed after " << res.iterations << " iterations ("
              << res.termination_message << "); " << args.out << " holds where it stopped\n";
    return 1;
  }
  return 0;
}

int RunExcite(const ExciteArgs& args) {
  const RobotParams<double> robot = ReadRobotOrScenario(args.robot);
  CheckOutputFile({"--out", args.out}, {{"--robot", args.robot}});
  const id::ExcitationOptions& opt = args.options;
  try {
    int n = 0;
    DispatchMechanism(robot.type, [&](auto tag) { n = decltype(tag)::template Of<double>::kNumTask; });
    opt.Validate(n);
  } catch (const FieldError& e) {
    // The options the flags set, by the flag's name; the design's fixed settings by their own.
    static const std::map<std::string, std::string> kFlags{{"harmonics", "--harmonics"},
                                                           {"base_frequency_hz", "--base-frequency"},
                                                           {"duration", "--duration"},
                                                           {"max_evaluations", "--max-evaluations"},
                                                           {"seed", "--seed"}};
    const auto flag = kFlags.find(e.field());
    if (flag != kFlags.end()) throw ConfigError(flag->second + ": " + e.message());
    throw ConfigError("excite: the design's " + e.field() + ": " + e.message());
  }
  auto progress = [&](int evals, double cond) {
    if (!args.quiet) std::fprintf(stderr, "\r  %d evaluations, best condition %.4g", evals, cond);
  };
  id::ExcitationResult res;
  try {
    // Ctrl-C stops the search; the best design so far is still written.
    res = id::DesignExcitation(robot, opt, progress, InterruptFlag());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(args.robot, "", e.what());
  }
  if (!args.quiet) std::fprintf(stderr, "\n");
  nlohmann::json out;
  out["description"] = "Excitation trajectory for identification, designed by fassmc excite: a sum of sines about "
                       "the home pose minimizing the condition number of the torque Jacobian";
  out["trajectory"] = WriteFields(res.trajectory);
  out["duration"] = opt.duration;
  out["design"] = {{"condition_number", res.condition},
                   {"initial_condition_number", res.initial_condition},
                   {"identifiable", res.identifiability.base},
                   {"not_identifiable", res.identifiability.dependent},
                   {"rank", res.identifiability.rank},
                   {"min_inverse_singularity", res.min_inverse},
                   {"min_direct_singularity", res.min_direct},
                   {"max_joint_speed_rad_s", res.max_joint_speed},
                   {"evaluations", res.evaluations},
                   {"seconds", res.seconds},
                   {"stop", id::ExcitationStopName(res.stop_reason)},
                   {"harmonics", opt.harmonics},
                   {"base_frequency_hz", opt.base_frequency_hz},
                   {"limits", {{"min_inverse", opt.min_inverse},
                               {"min_direct", opt.min_direct},
                               {"max_joint_speed", opt.max_joint_speed}}}};
  out["robot_file"] = args.robot;
  out["fassmc_version"] = kVersion;
  MakeParentDirectories(args.out);
  WriteFileAtomic(args.out, out.dump(2) + "\n");
  if (!args.quiet) {
    std::printf("fassmc excite: %s, %d harmonics of %.3g Hz over %.3g s\n", robot.type.c_str(), opt.harmonics,
                opt.base_frequency_hz, opt.duration);
    std::printf("  condition number %.4g (random start %.4g), rank %d, %d evaluations in %.2f s (%s)\n", res.condition,
                res.initial_condition, res.identifiability.rank, res.evaluations, res.seconds, id::ExcitationStopName(res.stop_reason));
    std::printf("  singularity measures >= %.3g (inverse), %.3g (direct); joint speed <= %.3g rad/s\n",
                res.min_inverse, res.min_direct, res.max_joint_speed);
    std::printf("  wrote %s; record a log with: fassmc simulate --config SCENARIO.json --trajectory %s --out DIR\n",
                args.out.c_str(), args.out.c_str());
  }
  return res.stop_reason == StopReason::kInterrupted ? 130 : 0;
}

}  // namespace fassmc
