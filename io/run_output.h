// A simulation's files, streamed as it runs: the CSV log, the recording
// (what sensors would record, for identification), the figures' data and
// the fuzzy system's snapshots (FASSMC); the result files are in run_record.h.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/fields.h"
#include "io/csv.h"
#include "io/fuzzy_files.h"
#include "io/run_record.h"
#include "metrics/metrics.h"
#include "sim/recording_options.h"
#include "sim/simulator.h"

namespace fassmc {

// Text made row by row and written out in blocks, so that no run's output is
// ever held whole: a run of any length needs constant memory.
class StreamedFile {
 public:
  // Creates (truncates) `path`; std::runtime_error naming it when it cannot.
  explicit StreamedFile(const std::string& path);
  ~StreamedFile();
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  std::string& text() { return buffer_; }  // append, then Flush()
  void Flush(bool all = false);            // writes once 1 MB is buffered (everything with `all`)
  void Close();                            // writes the rest; std::runtime_error naming the file on failure

 private:
  std::string path_, buffer_;
  std::FILE* file_ = nullptr;
};

// Which files a run streams (empty paths: not written).
struct RunFileOptions {
  std::string log;              // log.csv: every sample's state, references, torque, controller state
  bool with_measurements = false;  // log the measured theta, dtheta too (plant.noise active)
  bool with_payload = false;       // log the payload carried (plant.payload_events given)
  std::string recording;        // recording.csv, as `recording_options` says
  RecordingOptions recording_options;
  double control_rate_hz = 1000.0;
  std::string figure_data;      // t, x, y, x_d, y_d, x - x_d [mm], y - y_d [mm], tau1, e_i [mrad], and for a
                                // spatial robot z, z_d, z - z_d [mm] (7 digits)
  // A FASSMC run's fuzzy system goes into this folder: fuzzy_final.json at
  // the end, fuzzy_t<time>.json at the first sample at or after each of
  // `fuzzy_snapshots` (the weights after that sample's update).
  std::string fuzzy_dir;
  std::vector<double> fuzzy_snapshots;
  std::vector<std::string> task_names;  // the task coordinates, for the log's header and the metrics
};

struct Scenario;
// The files a run of `sc` streams into the folder `dir`: log.csv (with the
// measurements under plant noise, the payload with payload events), the
// fuzzy snapshots the scenario asks for, and the figure data when
// `figure_data` is not empty; no recording.
RunFileOptions ScenarioRunFiles(const Scenario& sc, const std::string& dir, const std::string& figure_data);

// A simulation's observer that writes its files as the samples come and
// accumulates its metrics: nothing of the run is kept.
//
// log.csv: one row per control sample, tau held from that sample on, 17
// significant digits.
// recording.csv in "si": the log's samples t_k with the true joint angles and
// velocities and the torque held from t_k to t_(k+1), each plus N(0, std^2)
// noise when its std is positive. Draws come row by row, theta1..n,
// dtheta1..n, tau1..n (only the channels with noise), from one generator
// seeded with `seed`, so a recording is reproducible.
// recording.csv in "robot": a logger's stamps t_j = (j + u_j jitter) /
// rate_hz (u_j uniform in [-1/2, 1/2], from the jitter generator seeded with
// `seed`), those in a dropout left out; at each, the plant's angles by cubic
// Hermite interpolation between the control samples around it (their angles
// and velocities), as encoder counts round((theta - encoder_offset)
// counts_per_rev / 2 pi), and the torque held then, as a current tau /
// torque_constant plus N(0, current_std^2) (generator seeded with seed + 1).
// The stamps are integers of time_unit.
template <class Mech>
class RunFiles {
 public:
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;

  RunFiles(const RunFileOptions& opt, const Controller<Mech>& controller)
      : opt_(WithTaskNames(opt)), controller_(controller),
        robot_(!opt.recording.empty() && opt.recording_options.format == RecordingFormat::kRobot),
        metrics_(controller.WeightNormIndex(), opt_.task_names), jitter_rng_(opt.recording_options.seed),
        noise_rng_(opt.recording_options.seed + 1), si_rng_(opt.recording_options.seed) {
    if (!opt.log.empty()) {
      log_ = std::make_unique<StreamedFile>(opt.log);
      log_->text() = CsvHeaderLine(LogHeader(controller.LogNames()));
    }
    if (!opt.recording.empty()) {
      recording_ = std::make_unique<StreamedFile>(opt.recording);
      recording_->text() = CsvHeaderLine(RecordingHeader());
    }
    if (!opt.figure_data.empty()) figure_data_ = std::make_unique<StreamedFile>(opt.figure_data);
  }

  // The observer of Simulate.
  void Add(const SimSample<Mech>& s) {
    metrics_.Add(s);
    if (log_) AddLogRow(s);
    if (recording_) {
      if (robot_) {
        AddRobotRows(s, false);
      } else {
        AddSiRow(s);
      }
      recording_->Flush();
    }
    if (figure_data_) AddFigureRow(s);
    if (!opt_.fuzzy_dir.empty()) {
      // The first sample at or after a requested time (to a millionth of a sample).
      const double slack = 1e-6 / opt_.control_rate_hz;
      while (next_snapshot_ < opt_.fuzzy_snapshots.size() && s.t + slack >= opt_.fuzzy_snapshots[next_snapshot_]) {
        const double at = opt_.fuzzy_snapshots[next_snapshot_++];
        if (const auto f = TakeFuzzySnapshot(controller_, s.t)) {
          WriteFuzzySnapshot(*f, opt_.fuzzy_dir + "/" + FuzzySnapshotFileName(at));
        }
      }
    }
    last_t_ = s.t;
    if (robot_) prev_ = s;  // only the logger's interpolation looks back
    ++num_;
  }

  // Writes what is left and closes the files; the run's metrics.
  TrackingMetrics Finish() {
    if (robot_ && num_ >= 2) AddRobotRows(prev_, true);
    for (StreamedFile* f : {log_.get(), recording_.get(), figure_data_.get()}) {
      if (f) f->Close();
    }
    if (!opt_.fuzzy_dir.empty() && num_ > 0) {
      if (const auto f = TakeFuzzySnapshot(controller_, last_t_)) WriteFuzzySnapshot(*f, opt_.fuzzy_dir + "/fuzzy_final.json");
    }
    return metrics_.Result();
  }

  // Column names: t, theta, dtheta, tau, X, X_d, theta_d, dtheta_d,
  // ddtheta_d, the singularity measures, [theta_meas, dtheta_meas,]
  // [payload,] then the controller's own.
  std::vector<std::string> LogHeader(const std::vector<std::string>& controller_state_names) const {
    std::vector<std::string> h{"t"};
    auto joints = [&](const std::string& prefix) {
      for (int i = 0; i < kN; ++i) h.push_back(prefix + std::to_string(i + 1));
    };
    joints("theta");
    joints("dtheta");
    joints("tau");
    for (int j = 0; j < kNX; ++j) h.push_back(opt_.task_names[j]);
    for (int j = 0; j < kNX; ++j) h.push_back(opt_.task_names[j] + "_d");
    joints("theta_d");
    joints("dtheta_d");
    joints("ddtheta_d");
    h.push_back("sing_inverse");
    h.push_back("sing_direct");
    if (opt_.with_measurements) {
      joints("theta_meas");
      joints("dtheta_meas");
    }
    if (opt_.with_payload) h.push_back("payload");
    for (const auto& name : controller_state_names) h.push_back(name);
    return h;
  }

 private:
  std::vector<std::string> RecordingHeader() const {
    std::vector<std::string> h{opt_.recording_options.format == RecordingFormat::kRobot ? "stamp" : "t"};
    const bool robot = opt_.recording_options.format == RecordingFormat::kRobot;
    for (const char* prefix : robot ? std::vector<const char*>{"enc", "cur"}
                                    : std::vector<const char*>{"theta", "dtheta", "tau"}) {
      for (int i = 0; i < kN; ++i) h.push_back(prefix + std::to_string(i + 1));
    }
    return h;
  }

  void AddLogRow(const SimSample<Mech>& s) {
    row_.assign(1, s.t);
    auto add = [&](const auto& v) { row_.insert(row_.end(), v.data(), v.data() + v.size()); };
    add(s.theta);
    add(s.dtheta);
    add(s.tau);
    add(s.X);
    add(s.X_d);
    add(s.theta_d);
    add(s.dtheta_d);
    add(s.ddtheta_d);
    row_.push_back(s.sing_inverse);
    row_.push_back(s.sing_direct);
    if (opt_.with_measurements) {
      add(s.theta_meas);
      add(s.dtheta_meas);
    }
    if (opt_.with_payload) row_.push_back(s.payload);
    row_.insert(row_.end(), s.controller_state.begin(), s.controller_state.end());
    AppendCsvRow(row_.data(), row_.size(), &log_->text());
    log_->Flush();
  }

  void AddSiRow(const SimSample<Mech>& s) {
    const RecordingOptions& o = opt_.recording_options;
    row_.assign(1, s.t);
    auto add = [&](const auto& v, double stddev) {
      for (int i = 0; i < v.size(); ++i) row_.push_back(stddev > 0 ? v[i] + stddev * normal_(si_rng_) : v[i]);
    };
    add(s.theta, o.theta_std);
    add(s.dtheta, o.dtheta_std);
    add(s.tau, o.tau_std);
    AppendCsvRow(row_.data(), row_.size(), &recording_->text());
  }

  // The stamps between the previous sample a and `b`; at the end (`last`),
  // also those up to and at b itself, from the last pair (a, b) = (prev_, b)
  // with b the final sample.
  void AddRobotRows(const SimSample<Mech>& b_in, bool last) {
    if (num_ == 0) return;  // the first sample: no pair yet
    const RecordingOptions& o = opt_.recording_options;
    const double rate = o.rate_hz > 0 ? o.rate_hz : opt_.control_rate_hz, hc = 1.0 / opt_.control_rate_hz;
    // The pair (k, k + 1): k = num_ - 1 while streaming, num_ - 2 at the end (b is the final sample).
    const size_t k = last ? num_ - 2 : num_ - 1;
    const SimSample<Mech>& a = last ? before_last_ : prev_;
    const SimSample<Mech>& b = last ? prev_ : b_in;
    auto per_joint = [](const std::vector<double>& v, int i) { return v.size() == 1 ? v[0] : v[i]; };
    for (;;) {
      if (!pending_) {
        const double u = o.jitter > 0 ? uniform_(jitter_rng_) : 0.0;
        pending_t_ = std::max(0.0, (next_stamp_ + u * o.jitter) / rate);
        pending_ = true;
        ++next_stamp_;
      }
      const double t = pending_t_;
      if (last) {
        if (t > b.t) return;  // past the final sample: the recording ends
      } else if (static_cast<size_t>(std::floor(t / hc + 1e-9)) > k) {
        break;  // needs a later sample
      }
      pending_ = false;
      bool lost = false;
      for (const Dropout& d : o.dropouts) lost = lost || (t >= d.t && t < d.t + d.duration);
      if (lost) continue;
      const double s = std::clamp((t - a.t) / hc, 0.0, 1.0);
      const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s), h01 = s * s * (3 - 2 * s),
                   h11 = s * s * (s - 1);
      row_.assign(1, std::round(t / o.time_unit));
      for (int i = 0; i < kN; ++i) {
        const double th = h00 * a.theta[i] + h10 * hc * a.dtheta[i] + h01 * b.theta[i] + h11 * hc * b.dtheta[i];
        const double off = per_joint(o.encoder_offset, i);
        row_.push_back(o.counts_per_rev > 0 ? std::round((th - off) * o.counts_per_rev / (2.0 * M_PI)) : th - off);
      }
      for (int i = 0; i < kN; ++i) {
        const double tau = (s >= 1.0 ? b : a).tau[i];
        const double noise = per_joint(o.current_std, i);
        row_.push_back(tau / per_joint(o.torque_constant, i) + (noise > 0 ? noise * normal_(noise_rng_) : 0.0));
      }
      AppendCsvRow(row_.data(), row_.size(), &recording_->text());
    }
    before_last_ = prev_;
  }

  void AddFigureRow(const SimSample<Mech>& s) {
    char buf[64];
    std::string& out = figure_data_->text();
    const double v[] = {s.t, s.X[0], s.X[1], s.X_d[0], s.X_d[1], 1e3 * (s.X[0] - s.X_d[0]), 1e3 * (s.X[1] - s.X_d[1]), s.tau[0]};
    for (double x : v) {
      std::snprintf(buf, sizeof buf, "%.7g ", x);
      out += buf;
    }
    for (int i = 0; i < kN; ++i) {
      std::snprintf(buf, sizeof buf, "%.7g ", 1e3 * (s.theta[i] - s.theta_d[i]));
      out += buf;
    }
    if constexpr (kNX >= 3) {
      if (position_dim_ == 3) {  // the height: z, z_d, z - z_d [mm]
        for (double x : {s.X[2], s.X_d[2], 1e3 * (s.X[2] - s.X_d[2])}) {
          std::snprintf(buf, sizeof buf, "%.7g ", x);
          out += buf;
        }
      }
    }
    out += "\n";
    figure_data_->Flush();
  }

  // The options with the task's names: given, or the mechanism's own.
  static RunFileOptions WithTaskNames(RunFileOptions opt) {
    if constexpr (!internal::HasRuntimeTask<Mech>::value) {
      if (opt.task_names.empty()) opt.task_names.assign(Mech::TaskNames(), Mech::TaskNames() + kNX);
    }
    assert(static_cast<int>(opt.task_names.size()) == kNX && "a generic mechanism's run files need its task names");
    return opt;
  }

  RunFileOptions opt_;
  const Controller<Mech>& controller_;
  size_t next_snapshot_ = 0;
  double last_t_ = 0.0;
  bool robot_;  // the recording is a logger's file
  MetricsAccumulator<Mech> metrics_;
  const int position_dim_ = PositionDimOf(opt_.task_names);  // P's coordinates among the task's
  std::unique_ptr<StreamedFile> log_, recording_, figure_data_;
  std::vector<double> row_;
  size_t num_ = 0;
  SimSample<Mech> prev_, before_last_;
  // The robot recording's next stamp (its jitter drawn), and the generators.
  long next_stamp_ = 0;
  bool pending_ = false;
  double pending_t_ = 0.0;
  std::mt19937_64 jitter_rng_, noise_rng_, si_rng_;
  std::uniform_real_distribution<double> uniform_{-0.5, 0.5};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace fassmc
