// What a run's result files say, each a declared struct written through the
// archive (io/json_archive.h), its schema from the same declaration
// (docs/formats.md): the tracking metrics every result carries, what
// produced a result, simulate's metrics.json, and the identify config's
// `log` section that reads a logger's recording (recording_format.json).
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/fields.h"
#include "identification/recording.h"
#include "metrics/metrics.h"
#include "sim/recording_options.h"
#include "sim/simulator.h"

namespace fassmc {

// The RMS and the largest absolute value of an error over a run.
struct ErrorStatsRecord {
  double rms = 0.0;
  double max = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(rms, "root mean square over the samples"));
    a->Visit(FASSMC_FIELD(max, "largest absolute value"));
  }
};

// A change of the payload the plant carries.
struct PayloadChangeRecord {
  double t = 0.0;
  double mass = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(t, "the first sample that carries it [s]"));
    a->Visit(FASSMC_FIELD(mass, "what the plant carries at P [kg]"));
  }
};

// The tracking metrics of one run (metrics/metrics.h, docs/comparison.md).
// `units` lists the unit of each metric that declares one.
struct MetricsRecord {
  std::map<std::string, ErrorStatsRecord> joint_error_rad;
  std::map<std::string, ErrorStatsRecord> task_error;
  ErrorStatsRecord planar_error_m;
  ErrorStatsRecord planar_error_after_m;
  double planar_error_after_s = 1.0;
  double sync_error_rms_rad = 0.0;
  std::optional<double> settling_time_s;
  double settling_band_m = 1e-3;
  double control_energy = 0.0;
  double chattering_index = 0.0;
  double peak_torque_nm = 0.0;
  std::optional<double> final_W_norm;
  std::vector<PayloadChangeRecord> payload_changes;
  std::map<std::string, std::string> units;
  int samples = 0;
  double duration_s = 0.0;
  int space_dim = 2;  // not written: x, y (planar) or x, y, z (spatial) in the units' words

  template <class Archive>
  void Serialize(Archive* a) {
    const bool spatial = space_dim == 3;
    a->Visit(FASSMC_FIELD(joint_error_rad, "error of each active joint, theta - theta_d").Unit("rad"));
    a->Visit(FASSMC_FIELD(task_error, "error of each task coordinate, X - X_d")
                 .Unit(spatial ? "x, y, z in m" : "x, y in m; phi in rad"));
    a->Visit(FASSMC_FIELD(planar_error_m, "the position error of P, |P - P_d|")
                 .Unit(spatial ? "m, the position error of P in space (x, y, z)" : "m"));
    a->Visit(FASSMC_FIELD(planar_error_after_m, "the position error of P from planar_error_after_s on [m]"));
    a->Visit(FASSMC_FIELD(planar_error_after_s, "where the transient of the initial offset is taken to end [s]"));
    a->Visit(FASSMC_FIELD(sync_error_rms_rad, "RMS synchronization error")
                 .Unit("rad, eps_i = e_i - e_(i+1) with c_i = 1"));
    a->Visit(FASSMC_FIELD(settling_time_s, "when the position error settles")
                 .Unit("s until the planar error stays below settling_band_m (null: never)").Always());
    a->Visit(FASSMC_FIELD(settling_band_m, "the settling band [m]"));
    a->Visit(FASSMC_FIELD(control_energy, "control energy").Unit("N^2 m^2 s, integral of |tau|^2"));
    a->Visit(FASSMC_FIELD(chattering_index, "chattering")
                 .Unit("N m / s, total variation of tau per second, summed over joints"));
    a->Visit(FASSMC_FIELD(peak_torque_nm, "largest joint torque").Unit("N m"));
    a->Visit(FASSMC_FIELD(final_W_norm, "|W| at the end (controllers with a fuzzy weight matrix)"));
    a->Visit(FASSMC_FIELD(payload_changes, "when the plant's payload changed")
                 .Unit("t in s (the first sample that carries it), mass in kg (what the plant carries at P)"));
    a->Visit(FASSMC_FIELD(units, "the unit of each metric"));
    a->Visit(FASSMC_FIELD(samples, "control samples"));
    a->Visit(FASSMC_FIELD(duration_s, "simulated time of the samples [s]"));
  }
};

MetricsRecord MakeMetricsRecord(const TrackingMetrics& m);

// The build that wrote a result, in every result file.
struct Provenance {
  std::string fassmc_version;
  std::string git_commit;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_version, "the version that wrote the file"));
    a->Visit(FASSMC_FIELD(git_commit, "the commit it was built from").Always());
  }
};

// This build's version and commit.
Provenance ThisBuild();

// What produced a result: robot, integrator, wall time, version and commit.
struct RunInfo {
  std::string robot;
  std::string integrator;
  double wall_time_s = 0.0;
  Provenance build;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(robot, "the mechanism"));
    a->Visit(FASSMC_FIELD(integrator, "rk4 or cvode"));
    a->Visit(FASSMC_FIELD(wall_time_s, "wall-clock time of the run [s]"));
    build.Serialize(a);
  }
};

// The run information, this build's version and commit.
RunInfo MakeRunInfo(const std::string& robot, const char* integrator, double wall_time);

// How a run went: its metrics and how it ended (each scenario of a gain
// set, before and after tuning).
struct RunOutcome {
  MetricsRecord metrics;
  std::string status;

  template <class Archive>
  void Serialize(Archive* a) {
    metrics.Serialize(a);
    a->Visit(FASSMC_FIELD(status, "ok, or why the run stopped (unreachable, singular, diverged, ...)"));
  }
};

// The outcome of a run of `m`: ok, or why it stopped.
RunOutcome MakeRunOutcome(const TrackingMetrics& m, SimStatus status);

// simulate's metrics.json: the metrics, how the run ended, the controller
// and its model, and what produced it, in one object.
struct SimulateMetrics {
  RunOutcome outcome;
  std::string message;
  std::string controller;
  std::string model;
  RunInfo run;

  template <class Archive>
  void Serialize(Archive* a) {
    outcome.Serialize(a);
    a->Visit(FASSMC_FIELD(message, "what stopped the run, and when; absent when it ran through"));
    a->Visit(FASSMC_FIELD(controller, "the controller's name"));
    a->Visit(FASSMC_FIELD(model, "where the controller's model came from (scenario, or a gain set's)"));
    run.Serialize(a);
  }
};

// One controller's run in compare's and validate's metrics.json.
struct ControllerRunRecord {
  RunOutcome outcome;
  std::string message;
  double wall_time_s = 0.0;
  std::string model;

  template <class Archive>
  void Serialize(Archive* a) {
    outcome.Serialize(a);
    a->Visit(FASSMC_FIELD(message, "what stopped the run, and when; absent when it ran through"));
    a->Visit(FASSMC_FIELD(wall_time_s, "wall-clock time of the run [s]"));
    a->Visit(FASSMC_FIELD(model, "where the controller's model came from (scenario, or a gain set's)"));
  }
};

// compare's metrics.json: each controller's run, and what produced them
// (its wall time the whole comparison's).
struct ComparisonMetrics {
  std::map<std::string, ControllerRunRecord> controllers;
  RunInfo run;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(controllers, "each controller's run, by name"));
    run.Serialize(a);
  }
};

// recording_format.json: the identify config's `log` section that reads a
// "robot" recording (docs/identification.md).
struct RecordingFormatFile {
  identification::LogFormat log;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(log, "the columns and units of recording.csv, for identify --config"));
  }
};

RecordingFormatFile MakeRecordingFormat(const RecordingOptions& opt, int num_joints);

}  // namespace fassmc
