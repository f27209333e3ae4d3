// The files of identification: the CSV log (columns by name: t, theta1..n,
// dtheta1..n, tau1..n, optional ddtheta1..n, or as the config's `log`
// section maps them; other columns are ignored) and the identification
// config (docs/identification.md); and what identify and excite write, each
// a declared struct: the identification result (ID.json) and the excitation
// trajectory.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "identification/excitation.h"
#include "identification/identify.h"
#include "identification/recording.h"
#include "io/json_archive.h"
#include "io/run_record.h"

namespace fassmc {

// Reads a log for a robot with `num_joints` joints: without `format`, the
// simulator's own columns in SI units; with it, the columns and units it
// names (its per-joint scales and offsets already checked against
// num_joints). ConfigError naming the file, the column and the row: a
// missing column, a log for another number of joints, a non-finite value,
// time that does not increase.
identification::Recording ReadRecording(const std::string& path, int num_joints,
                                        const identification::LogFormat* format = nullptr);

// A bad value of the log at `path` as a ConfigError naming the file, the
// column (the log's own name for it when `format` renames it) and the row.
ConfigError LogError(const std::string& path, const identification::RecordingError& e,
                     const identification::LogFormat* format = nullptr);

// The identification config; a missing key takes the default. Its parameter
// fields name `names` (the robot's, DynamicParamNames(robot); empty: the
// hand-written mechanisms').
identification::IdentifyOptions ReadIdentifyConfig(const std::string& path, const std::vector<std::string>& names = {});
// The settings as used: `free` and `priority` resolved.
identification::IdentifyOptions ResolvedIdentifyOptions(const identification::IdentifyOptions& opt);

// ---------------------------------------------------------------- ID.json

// One stretch of the log between gaps, as prepared.
struct SegmentRecord {
  double t_begin = 0.0, t_end = 0.0;
  int log_samples = 0, samples = 0;
  bool resampled = false, used = false;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(t_begin, "its first stamp [s]"));
    a->Visit(FASSMC_FIELD(t_end, "its last stamp [s]"));
    a->Visit(FASSMC_FIELD(log_samples, "the log's samples in it"));
    a->Visit(FASSMC_FIELD(samples, "prepared samples (0: too short, not used)"));
    a->Visit(FASSMC_FIELD(resampled, "irregular stamps, resampled onto the nominal step"));
    a->Visit(FASSMC_FIELD(used, "it has prepared samples"));
  }
};

// A step of the log longer than gap_factor nominal ones.
struct GapRecord {
  double t = 0.0, duration_s = 0.0;
  std::string handled;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(t, "the stamp before it [s]"));
    a->Visit(FASSMC_FIELD(duration_s, "the step [s]"));
    a->Visit(FASSMC_FIELD(handled, "split (the log is split there) or bridged"));
  }
};

// What the preprocessing did: in words, and the log's segments and gaps.
struct PreprocessingRecord {
  std::string description;
  double nominal_step_s = 0.0;
  std::vector<SegmentRecord> segments;
  std::vector<GapRecord> gaps;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(description, "filter and derivative, as done"));
    a->Visit(FASSMC_FIELD(nominal_step_s, "the log's median step [s]"));
    a->Visit(FASSMC_FIELD(segments, "the log's stretches between gaps").Always());
    a->Visit(FASSMC_FIELD(gaps, "steps above the gap factor").Always());
  }
};

// The log fitted.
struct LogRecord {
  std::string file;
  int samples = 0;
  double rate_hz = 0.0, duration_s = 0.0;
  bool has_velocity = false, has_acceleration = false;
  int samples_fitted = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(file, "the log (--log)"));
    a->Visit(FASSMC_FIELD(samples, "its rows"));
    a->Visit(FASSMC_FIELD(rate_hz, "1 / its median step [Hz]"));
    a->Visit(FASSMC_FIELD(duration_s, "its span [s]"));
    a->Visit(FASSMC_FIELD(has_velocity, "it has velocity columns"));
    a->Visit(FASSMC_FIELD(has_acceleration, "it has acceleration columns"));
    a->Visit(FASSMC_FIELD(samples_fitted, "prepared samples fitted"));
  }
};

// One dynamic parameter: its prior, its estimate and how well it is known.
struct ParameterRecord {
  double value = 0.0, initial = 0.0;
  std::optional<double> std_error, relative_std_error;
  identification::ParamStatus status = identification::ParamStatus::kIdentified;
  std::string note;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(value, "the estimate"));
    a->Visit(FASSMC_FIELD(initial, "the robot file's value (the prior)"));
    a->Visit(FASSMC_FIELD(std_error, "standard error (null: not defined)").Always());
    a->Visit(FASSMC_FIELD(relative_std_error, "std_error / |value| (null: not defined)").Always());
    a->Visit(FASSMC_FIELD(status, "identified, not identifiable, fixed or at bound"));
    a->Visit(FASSMC_FIELD(note, "why, where it is not identified").Always());
  }
};

// What the log determines, at one point (the SVD of the scaled Jacobian).
struct IdentifiabilityRecord {
  std::vector<std::string> free;
  int rank = 0;
  std::optional<double> condition_number;
  std::vector<double> singular_values;
  std::vector<std::string> identified, not_identifiable;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(free, "the free parameters").Always());
    a->Visit(FASSMC_FIELD(rank, "numerical rank"));
    a->Visit(FASSMC_FIELD(condition_number, "of the identified columns (null: not finite)").Always());
    a->Visit(FASSMC_FIELD(singular_values, "of the column-scaled Jacobian, descending, largest 1").Always());
    a->Visit(FASSMC_FIELD(identified, "identified parameters, in priority order").Always());
    a->Visit(FASSMC_FIELD(not_identifiable, "free but not identifiable").Always());
  }
};

struct IdentifiabilityPair {
  IdentifiabilityRecord at_initial_guess, at_solution;
  std::string drive_gains_scale;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(at_initial_guess, "at the robot file's values"));
    a->Visit(FASSMC_FIELD(at_solution, "at the estimate"));
    a->Visit(FASSMC_FIELD(drive_gains_scale, "the parameter that fixes the drive gains' scale (with drive_gains)"));
  }
};

// A combination of parameters the log determines, carried by one of them.
struct BaseParameterRecord {
  std::string name, formula;
  std::map<std::string, double> terms;
  double value = 0.0;
  std::optional<double> std_error;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "the identified parameter that carries it"));
    a->Visit(FASSMC_FIELD(formula, "e.g. I1 + 0.04 m1"));
    a->Visit(FASSMC_FIELD(terms, "coefficient of each parameter in it"));
    a->Visit(FASSMC_FIELD(value, "its estimate"));
    a->Visit(FASSMC_FIELD(std_error, "standard error (null: not defined)").Always());
  }
};

struct DriveGainsRecord {
  std::vector<double> gains;
  std::vector<std::optional<double>> std_errors;
  std::string payload_log;
  double payload_mass_kg = 0.0;
  int payload_samples_fitted = 0;
  std::string scale_fixed_by, note;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(gains, "one per joint").Always());
    a->Visit(FASSMC_FIELD(std_errors, "their standard errors (null: not defined)").Always());
    a->Visit(FASSMC_FIELD(payload_log, "the second log, with the payload"));
    a->Visit(FASSMC_FIELD(payload_mass_kg, "the payload added at P [kg]"));
    a->Visit(FASSMC_FIELD(payload_samples_fitted, "prepared samples of the payload log fitted"));
    a->Visit(FASSMC_FIELD(scale_fixed_by, "the parameter that fixes the gains' scale"));
    a->Visit(FASSMC_FIELD(note, "what a gain is"));
  }
};

// Measured against model torques, per joint.
struct TorqueFitRecord {
  std::vector<double> rms_error_nm, rms_torque_nm, share_of_rms_torque, r_squared;
  int samples = 0;
  std::string log, note;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(rms_error_nm, "RMS of measured - model [N m]").Always());
    a->Visit(FASSMC_FIELD(rms_torque_nm, "RMS of the measured torque [N m]").Always());
    a->Visit(FASSMC_FIELD(share_of_rms_torque, "rms_error_nm / rms_torque_nm").Always());
    a->Visit(FASSMC_FIELD(r_squared, "1 - SSE / SST").Always());
    a->Visit(FASSMC_FIELD(samples, "samples compared"));
    a->Visit(FASSMC_FIELD(log, "the held-out log (validation)"));
    a->Visit(FASSMC_FIELD(note, "what was compared"));
  }
};

struct SolverRecord {
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  identification::Termination termination = identification::Termination::kConverged;
  std::string message;
  double seconds = 0.0;
  std::optional<int> windows;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(iterations, "solver iterations"));
    a->Visit(FASSMC_FIELD(initial_cost, "cost at the initial guess"));
    a->Visit(FASSMC_FIELD(final_cost, "cost at the estimate"));
    a->Visit(FASSMC_FIELD(termination, "how the solver ended"));
    a->Visit(FASSMC_FIELD(message, "the solver's own words").Always());
    a->Visit(FASSMC_FIELD(seconds, "wall-clock time [s]"));
    a->Visit(FASSMC_FIELD(windows, "shooting windows (output error)"));
  }
};

// ID.json (docs/identification.md): the settings, the log, the estimate,
// what the log determines, the fits, the solver, and the files written with it.
struct IdentificationRecord {
  identification::Method method = identification::Method::kEquationError;
  identification::IdentifyOptions settings;
  PreprocessingRecord preprocessing;
  std::string robot_file;
  LogRecord log;
  std::map<std::string, ParameterRecord> parameters;
  IdentifiabilityPair identifiability;
  std::vector<BaseParameterRecord> base_parameters;
  std::optional<DriveGainsRecord> drive_gains;
  TorqueFitRecord fit;
  std::optional<TorqueFitRecord> validation;
  SolverRecord solver;
  std::vector<std::string> warnings;
  bool interrupted = false;
  Provenance build;
  std::vector<std::string> files;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(method, "equation_error or output_error"));
    a->Visit(FASSMC_FIELD(settings, "the identify config as used"));
    a->Visit(FASSMC_FIELD(preprocessing, "what was done to the log before the fit"));
    a->Visit(FASSMC_FIELD(robot_file, "the robot (--robot): the initial guess"));
    a->Visit(FASSMC_FIELD(log, "the log fitted"));
    a->Visit(FASSMC_FIELD(parameters, "every dynamic parameter, by name"));
    a->Visit(FASSMC_FIELD(identifiability, "what the log determines"));
    a->Visit(FASSMC_FIELD(base_parameters, "the combinations the log determines").Always());
    a->Visit(FASSMC_FIELD(drive_gains, "the drive gains (drive_gains in the config)"));
    a->Visit(FASSMC_FIELD(fit, "the torques of the log against the identified model's"));
    a->Visit(FASSMC_FIELD(validation, "the same on the held-out log (--validate)"));
    a->Visit(FASSMC_FIELD(solver, "how the fit ended"));
    a->Visit(FASSMC_FIELD(warnings, "what to look at").Always());
    a->Visit(FASSMC_FIELD(interrupted, "stopped early: the point reached"));
    build.Serialize(a);
    a->Visit(FASSMC_FIELD(files, "the files written with it").Always());
  }
};

// What identify read, for its record.
struct IdentifyInputs {
  std::string robot_file, log_file, validation_file, payload_log;
  const identification::Recording* log = nullptr;
};

IdentificationRecord MakeIdentificationRecord(const identification::IdentifyOptions& opt,
                                              const identification::IdentifyResult& res, const IdentifyInputs& in);
// The torques compared, as a record with `note` (and the log for a validation).
TorqueFitRecord MakeTorqueFitRecord(const identification::TorqueFit& f, const std::string& note,
                                    const std::string& log = "");

// ---------------------------------------------------------------- excite

// The limits a design keeps.
struct ExcitationLimitsRecord {
  double min_inverse = 0.0, min_direct = 0.0, max_joint_speed = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(min_inverse, "inverse singularity measure kept above"));
    a->Visit(FASSMC_FIELD(min_direct, "direct singularity measure kept above"));
    a->Visit(FASSMC_FIELD(max_joint_speed, "joint speed kept below [rad/s]"));
  }
};

// How good the design is and how it was found.
struct ExcitationDesignRecord {
  double condition_number = 0.0, initial_condition_number = 0.0;
  std::vector<std::string> identifiable, not_identifiable;
  int rank = 0;
  double min_inverse_singularity = 0.0, min_direct_singularity = 0.0, max_joint_speed_rad_s = 0.0;
  int evaluations = 0;
  double seconds = 0.0;
  std::string stop;
  int harmonics = 0;
  double base_frequency_hz = 0.0;
  ExcitationLimitsRecord limits;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(condition_number, "of the torque Jacobian's base columns at the design"));
    a->Visit(FASSMC_FIELD(initial_condition_number, "at the random start"));
    a->Visit(FASSMC_FIELD(identifiable, "parameters the design determines").Always());
    a->Visit(FASSMC_FIELD(not_identifiable, "free but not determined").Always());
    a->Visit(FASSMC_FIELD(rank, "numerical rank"));
    a->Visit(FASSMC_FIELD(min_inverse_singularity, "smallest inverse singularity measure along it"));
    a->Visit(FASSMC_FIELD(min_direct_singularity, "smallest direct singularity measure along it"));
    a->Visit(FASSMC_FIELD(max_joint_speed_rad_s, "largest joint speed along it [rad/s]"));
    a->Visit(FASSMC_FIELD(evaluations, "designs evaluated"));
    a->Visit(FASSMC_FIELD(seconds, "wall-clock time of the search [s]"));
    a->Visit(FASSMC_FIELD(stop, "how the search ended"));
    a->Visit(FASSMC_FIELD(harmonics, "harmonics of the sum of sines"));
    a->Visit(FASSMC_FIELD(base_frequency_hz, "f0 [Hz]"));
    a->Visit(FASSMC_FIELD(limits, "the limits kept"));
  }
};

// What excite writes: a trajectory file (simulate --trajectory) with its design.
struct ExcitationFile {
  std::string description;
  TrajectoryOptions trajectory;
  double duration = 0.0;
  ExcitationDesignRecord design;
  std::string robot_file;
  Provenance build;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(description, "what the file is"));
    a->Visit(FASSMC_FIELD(trajectory, "the sum of sines about the home pose"));
    a->Visit(FASSMC_FIELD(duration, "of the recording it is designed for [s]; sets sim.duration"));
    a->Visit(FASSMC_FIELD(design, "how good the design is and how it was found"));
    a->Visit(FASSMC_FIELD(robot_file, "the robot (--robot) it is designed for"));
    build.Serialize(a);
  }
};

ExcitationFile MakeExcitationFile(const identification::ExcitationOptions& opt,
                                  const identification::ExcitationResult& res, const std::string& robot_file);

}  // namespace fassmc
