// The files of a study folder (docs/studies.md, "Outputs"), each declared
// once: what fassmc study and merge write and read back, and the requests
// and results the jobs carry between the coordinator and the workers.
// Reading is strict (JsonReader: an unknown key, a wrong type or a value out
// of its limits is a ConfigError naming the file and the field); writing
// goes through the JsonWriter over the same declaration, and `fassmc schema`
// prints each as a JSON Schema.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/json_archive.h"
#include "io/study_config.h"
#include "sim/simulator.h"

namespace fassmc {

// ---------------------------------------------------------------- study.json

// A process's share of the points (--shard K/N): the points with index
// i mod n = k - 1.
struct StudyShard {
  int k = 1;
  int n = 1;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(k, "this share, from 1").Within(1, 100000, false, false, "a share from 1 to 100000"));
    a->Visit(FASSMC_FIELD(n, "the number of shares").Within(1, 100000, false, false, "from 1 to 100000 shares"));
  }
  bool operator==(const StudyShard& o) const { return k == o.k && n == o.n; }
};

// study.json: what the folder is a study of, written before the first job.
struct StudyMeta {
  int fassmc_study = 1;
  std::string study_sha256;
  StudyShard shard;
  std::string config = "input/config.json";
  std::string robot;  // "input/robot.json"; empty without --robot

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_study, "format version").Within(1, 1, false, false, "1").Required());
    a->Visit(FASSMC_FIELD(study_sha256, "SHA-256 of the study file (and of the --robot file, when given)").Required());
    a->Visit(FASSMC_FIELD(shard, "the share of the points this folder holds (--shard K/N)"));
    a->Visit(FASSMC_FIELD(config, "the study file, copied into the folder (merge reads it back)"));
    a->Visit(FASSMC_FIELD(robot, "the --robot file, copied into the folder; empty without one").Always());
  }
};

// ---------------------------------------------------------------- calibration.json

// What one cost evaluation of each controller takes on one core, measured
// once before the jobs so that the time budgets become numbers of
// evaluations (docs/studies.md, "The study file").
struct StudyCalibration {
  int fassmc_study_calibration = 1;
  std::string study_sha256;
  int repeats = 3;
  std::map<std::string, double> seconds_per_evaluation;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_study_calibration, "format version").Within(1, 1, false, false, "1").Required());
    a->Visit(FASSMC_FIELD(study_sha256, "SHA-256 of the study file (and of the --robot file, when given)").Required());
    a->Visit(FASSMC_FIELD(repeats, "timings of one evaluation per controller, the least kept")
                 .Within(1, 1000, false, false, "a number of timings from 1 to 1000"));
    a->Visit(FASSMC_FIELD(seconds_per_evaluation, "by controller: one evaluation at its start on one core [s]")
                 .Positive("time of one evaluation [s]"));
  }
};

// ---------------------------------------------------------------- jobs

enum class StudyJobKind { kTune, kValidate };
template <>
struct EnumTable<StudyJobKind> {
  static constexpr const char* kNoun = "job kind";
  static constexpr std::array<std::pair<StudyJobKind, const char*>, 2> kEntries{
      {{StudyJobKind::kTune, "tune"}, {StudyJobKind::kValidate, "validate"}}};
};

// What a worker is asked to do: one tuning of a point, or the validation of
// the point's best tuning. A job is a function of its request alone.
struct StudyJobRequest {
  StudyJobKind kind = StudyJobKind::kTune;
  int controller = 0;          // in the study's order
  int weight = 0;              // in the grid's order
  int evaluations = 0;         // the budget of each tuning
  int start = 0;               // tune: which start; validate: the best one
  std::vector<double> values;  // validate: the best start's tuned values

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(kind, "tune: one start of a point; validate: the point's best gain set"));
    a->Visit(FASSMC_FIELD(controller, "the controller, by its place in study.controllers").NonNegative("index"));
    a->Visit(FASSMC_FIELD(weight, "the swept weight, by its place in the grid").NonNegative("index"));
    a->Visit(FASSMC_FIELD(evaluations, "cost evaluations each tuning of the point may spend").NonNegative("count"));
    a->Visit(FASSMC_FIELD(start, "tune: the start (0: the controller's gains); validate: the best start")
                 .Within(-1, 100, false, false, "a start from -1 to 100"));
    a->Visit(FASSMC_FIELD(values, "validate: the tunables' values the best start ended at"));
  }
};

// The objectives of a front (docs/studies.md, "The study file"): the means
// over the validation runs that finished.
struct StudyObjectives {
  double planar_rms_m = 0.0;
  double chattering = 0.0;
  double energy = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(planar_rms_m, "RMS planar error [m]").NonNegative("error [m]"));
    a->Visit(FASSMC_FIELD(chattering, "chattering index [N m/s]").NonNegative("chattering index"));
    a->Visit(FASSMC_FIELD(energy, "control energy [N^2 m^2 s]").NonNegative("energy"));
  }
};

// What a point's validation reports: the objectives, the largest peak
// torque of its runs and how many failed.
struct StudyMetrics {
  StudyObjectives objectives;  // its fields sit beside the others
  double peak_torque = 0.0;
  int failed_runs = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    objectives.Serialize(a);
    a->Visit(FASSMC_FIELD(peak_torque, "the largest peak torque of the runs [N m]").NonNegative("torque [N m]"));
    a->Visit(FASSMC_FIELD(failed_runs, "validation runs that failed, left out of the means").NonNegative("count"));
  }
};

// A validation run that failed, and why.
struct StudyFailedRun {
  std::string run;  // the scenario's name, or "monte_carlo/K"
  SimStatus status = SimStatus::kOk;
  std::string message;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(run, "the held-out scenario, or monte_carlo/K").Required());
    a->Visit(FASSMC_FIELD(status, "how the run ended"));
    a->Visit(FASSMC_FIELD(message, "what the simulator said"));
  }
};

// The result of a validation job.
struct ValidationJobResult {
  int runs = 0;  // that finished
  StudyMetrics metrics;  // its fields sit beside the others
  std::vector<StudyFailedRun> failed;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(runs, "validation runs that finished, the means' runs").NonNegative("count"));
    metrics.Serialize(a);
    a->Visit(FASSMC_FIELD(failed, "the runs that failed").Always());
  }
};

// jobs/NAME.json: a finished job, written when it finishes (a stopped study
// resumes from these, merge assembles shards from them).
template <class Result>
struct StudyJobRecord {
  std::string study_sha256;
  std::string job;
  Result result{};
  double seconds = 0.0;
  int worker = 0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(study_sha256, "SHA-256 of the study file (and of the --robot file, when given)").Required());
    a->Visit(FASSMC_FIELD(job, "the job: tune/CONTROLLER/POINT/startK or validate/CONTROLLER/POINT").Required());
    a->Visit(FASSMC_FIELD(result, "what the job returned").Required());
    a->Visit(FASSMC_FIELD(seconds, "how long it ran [s]").NonNegative("time [s]"));
    a->Visit(FASSMC_FIELD(worker, "the rank (under MPI) or the thread that ran it").NonNegative("worker"));
  }
};

// A tuning's record keeps its result (a TuningStart, io/tuning_config.h:
// cost, evaluations, stop reason, values, gain set) as it came from the
// worker; ReadTuneJobRecord checks it with ReadTuningStart.
using TuneJobRecord = StudyJobRecord<nlohmann::json>;
using ValidationJobRecord = StudyJobRecord<ValidationJobResult>;

// ---------------------------------------------------------------- front.json

// A point of a front: its place in the study, its tuning and its validation.
struct StudyFrontPoint {
  std::string point;  // <budget>-<k>
  double weight = 0.0;
  int start = 0;
  double tuning_cost = 0.0;
  StudyMetrics metrics;  // its fields sit beside the others
  bool non_dominated = false;
  bool non_dominated_energy = false;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(point, "the point's name: <budget>-<k>, k from 1 along the grid").Required());
    a->Visit(FASSMC_FIELD(weight, "the swept weight's value"));
    a->Visit(FASSMC_FIELD(start, "the start whose gain set is the point's (the lowest tuning cost)"));
    a->Visit(FASSMC_FIELD(tuning_cost, "that start's tuning cost"));
    metrics.Serialize(a);
    a->Visit(FASSMC_FIELD(non_dominated, "no other point of the front has both less RMS error and less chattering"));
    a->Visit(FASSMC_FIELD(non_dominated_energy, "the same against the control energy"));
  }
};

// One controller's front under one budget.
struct StudyFrontController {
  std::string name;
  int evaluations_per_tuning = 0;
  std::vector<StudyFrontPoint> points;
  double hypervolume = 0.0;
  double hypervolume_energy = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "the controller").Required());
    a->Visit(FASSMC_FIELD(evaluations_per_tuning, "what the budget allows each of its tunings"));
    a->Visit(FASSMC_FIELD(points, "its validated points, along the grid").Always());
    a->Visit(FASSMC_FIELD(hypervolume, "area the front dominates, RMS error against chattering [decades^2]"));
    a->Visit(FASSMC_FIELD(hypervolume_energy, "the same against the control energy [decades^2]"));
  }
};

// The fronts of one budget.
struct StudyFrontBudget {
  StudyBudget budget;  // its fields sit beside the controllers
  std::vector<StudyFrontController> controllers;

  template <class Archive>
  void Serialize(Archive* a) {
    budget.Serialize(a);
    a->Visit(FASSMC_FIELD(controllers, "every controller's front, in the study's order").Always());
  }
};

// A point not in the fronts, and why.
struct StudyMissingPoint {
  std::string point;  // <controller>/<budget>-<k>
  std::string why;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(point, "the point: CONTROLLER/BUDGET-K").Required());
    a->Visit(FASSMC_FIELD(why, "why it is missing"));
  }
};

// front.json: a function of the study and its records alone.
struct StudyFront {
  int fassmc_study_front = 1;
  std::string study_sha256;
  std::string swept;             // the swept weight
  std::vector<double> weights;   // the grid
  int starts = 0;
  unsigned seed = 0;
  std::optional<std::map<std::string, double>> seconds_per_evaluation;  // the calibration, when any
  StudyObjectives reference;
  std::vector<StudyFrontBudget> budgets;
  std::string hypervolume_units;
  std::vector<StudyMissingPoint> missing;
  bool complete = false;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(fassmc_study_front, "format version").Within(1, 1, false, false, "1").Required());
    a->Visit(FASSMC_FIELD(study_sha256, "SHA-256 of the study file (and of the --robot file, when given)").Required());
    a->Visit(FASSMC_FIELD(swept, "the cost weight swept"));
    a->Visit(FASSMC_FIELD(weights, "its grid"));
    a->Visit(FASSMC_FIELD(starts, "tunings per point"));
    a->Visit(FASSMC_FIELD(seed, "seed of the random starts"));
    a->Visit(FASSMC_FIELD(seconds_per_evaluation, "the calibration the time budgets used, by controller [s]"));
    a->Visit(FASSMC_FIELD(reference, "the point every hypervolume is measured against: 1.1 times the worst of "
                                     "every validated point, per objective"));
    a->Visit(FASSMC_FIELD(budgets, "the fronts, per budget").Always());
    a->Visit(FASSMC_FIELD(hypervolume_units, "what the hypervolumes are measured in"));
    a->Visit(FASSMC_FIELD(missing, "the points not in the fronts, and why").Always());
    a->Visit(FASSMC_FIELD(complete, "true when no point is missing"));
  }
};

// ---------------------------------------------------------------- scaling.json

// The lengths of the finished jobs of one kind [s].
struct StudyJobLengths {
  int count = 0;
  double total_s = 0.0, min_s = 0.0, median_s = 0.0, p90_s = 0.0, max_s = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(count, "finished jobs").NonNegative("count"));
    a->Visit(FASSMC_FIELD(total_s, "their summed length [s]"));
    a->Visit(FASSMC_FIELD(min_s, "the shortest [s]"));
    a->Visit(FASSMC_FIELD(median_s, "the median [s]"));
    a->Visit(FASSMC_FIELD(p90_s, "the 90th percentile [s]"));
    a->Visit(FASSMC_FIELD(max_s, "the longest [s]"));
  }
};

// By kind of job; a kind without finished jobs is left out.
struct StudyJobsByKind {
  std::optional<StudyJobLengths> tune, validate;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(tune, "the tunings"));
    a->Visit(FASSMC_FIELD(validate, "the validations"));
  }
  std::optional<StudyJobLengths>& Of(StudyJobKind kind) { return kind == StudyJobKind::kTune ? tune : validate; }
};

// What the scheduler's simulation gives on `workers` workers.
struct StudySimulatedRun {
  int workers = 0;
  double time_s = 0.0;
  double speed_up = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(workers, "workers"));
    a->Visit(FASSMC_FIELD(time_s, "the simulated time of the finished jobs [s]"));
    a->Visit(FASSMC_FIELD(speed_up, "the time on one worker over this one"));
  }
};

// scaling.json: how long the jobs took, and what more workers would give.
struct StudyScaling {
  std::string cluster;  // "threads", "mpi" or "shards"
  int workers = 0;
  double wall_time_s = 0.0;
  std::optional<StudyJobsByKind> jobs;
  double job_seconds_total = 0.0;
  std::vector<StudySimulatedRun> simulated;
  std::string simulated_note;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(cluster, "where the jobs ran: threads, mpi (ranks) or shards (merged)"));
    a->Visit(FASSMC_FIELD(workers, "threads, ranks or shards"));
    a->Visit(FASSMC_FIELD(wall_time_s, "the run's wall time for the jobs [s]; 0 for a merge"));
    a->Visit(FASSMC_FIELD(jobs, "the finished jobs' lengths, by kind"));
    a->Visit(FASSMC_FIELD(job_seconds_total, "the finished jobs' summed length [s]"));
    a->Visit(FASSMC_FIELD(simulated, "the finished jobs' time on 1, 2, 8, 64 and 256 workers"));
    a->Visit(FASSMC_FIELD(simulated_note, "how the times were simulated"));
  }
};

// ---------------------------------------------------------------- reading

// The files as read back, strictly; ConfigError naming the file and field.
StudyMeta ReadStudyMeta(const std::string& path);
StudyCalibration ReadStudyCalibration(const std::string& path);
TuneJobRecord ReadTuneJobRecord(const std::string& path);
ValidationJobRecord ReadValidationJobRecord(const std::string& path);

// A request or a validation's result as the scheduler carries it (JSON
// text); errors name it ("a study job's request: kind: ...").
StudyJobRequest ParseStudyJobRequest(const std::string& text);
ValidationJobResult ParseValidationJobResult(const std::string& text);

// ConfigError at `file`'s study_sha256 unless it is `expected`; `why` says
// what the file is then ("a record of another study file").
template <class S>
void ExpectStudyDigest(const S& file, const std::string& path, const std::string& expected, const std::string& why) {
  if (file.study_sha256 != expected) throw ConfigError(path, FieldName(file, file.study_sha256), why);
}

// A declared file's text: indented (`indent` 2) or on one line (-1).
template <class S>
std::string FileText(const S& s, int indent = 2) {
  return WriteFields(s).dump(indent) + "\n";
}

}  // namespace fassmc
