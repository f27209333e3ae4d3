// A simulation's log and metrics as files: the CSV log (one row per control
// sample, tau held from that sample on, 17 significant digits), the recording
// (what sensors would record, for identification) and metrics.json.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "common/fields.h"
#include "io/csv.h"
#include "metrics/metrics.h"
#include "sim/simulator.h"

namespace fassmc {

// Column names of the log of a mechanism with n joints and the given task names.
template <class Mech>
std::vector<std::string> LogHeader(const SimResult<Mech>& run, bool with_measurements) {
  constexpr int kN = Mech::kNumActive;
  constexpr int kNX = Mech::kNumTask;
  std::vector<std::string> h{"t"};
  auto joints = [&](const std::string& prefix) {
    for (int i = 0; i < kN; ++i) h.push_back(prefix + std::to_string(i + 1));
  };
  joints("theta");
  joints("dtheta");
  joints("tau");
  for (int j = 0; j < kNX; ++j) h.push_back(Mech::TaskNames()[j]);
  for (int j = 0; j < kNX; ++j) h.push_back(std::string(Mech::TaskNames()[j]) + "_d");
  joints("theta_d");
  joints("dtheta_d");
  joints("ddtheta_d");
  h.push_back("sing_inverse");
  h.push_back("sing_direct");
  if (with_measurements) {
    joints("theta_meas");
    joints("dtheta_meas");
  }
  for (const auto& name : run.controller_state_names) h.push_back(name);
  return h;
}

template <class Mech>
std::string FormatLog(const SimResult<Mech>& run, bool with_measurements) {
  std::vector<std::vector<double>> rows;
  rows.reserve(run.samples.size());
  for (const auto& s : run.samples) {
    std::vector<double> r{s.t};
    auto add = [&](const auto& v) { r.insert(r.end(), v.data(), v.data() + v.size()); };
    add(s.theta);
    add(s.dtheta);
    add(s.tau);
    add(s.X);
    add(s.X_d);
    add(s.theta_d);
    add(s.dtheta_d);
    add(s.ddtheta_d);
    r.push_back(s.sing_inverse);
    r.push_back(s.sing_direct);
    if (with_measurements) {
      add(s.theta_meas);
      add(s.dtheta_meas);
    }
    r.insert(r.end(), s.controller_state.begin(), s.controller_state.end());
    rows.push_back(std::move(r));
  }
  return FormatCsv(LogHeader(run, with_measurements), rows);
}

// How recording.csv is written: in SI units at the control rate (the
// simulator's own columns), or as a real robot's logger writes it.
enum class RecordingFormat { kSi, kRobot };
template <>
struct EnumTable<RecordingFormat> {
  static constexpr const char* kNoun = "recording format";
  static constexpr std::array<std::pair<RecordingFormat, const char*>, 2> kEntries{
      {{RecordingFormat::kSi, "si"}, {RecordingFormat::kRobot, "robot"}}};
};

// A span of time the logger lost: no stamp in [t, t + duration).
struct Dropout {
  double t = 0.0;         // [s]
  double duration = 0.0;  // [s]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(t, "start [s]").NonNegative("time [s]"));
    a->Visit(FASSMC_FIELD(duration, "length [s]").Positive("time [s]"));
  }
};

// The scenario's `recording`: what recording.csv holds. Noise is added to
// the recording only (never to the state, nor to what the controller sees:
// that is plant.noise). "si": the log's samples with Gaussian noise of the
// given standard deviations (all zero: the log's columns exactly). "robot":
// a logger's file (`stamp`, `enc1..n`, `cur1..n`): integer stamps of
// `time_unit` at `rate_hz` with `jitter`, `dropouts` lost, encoder counts of
// `counts_per_rev` from `encoder_offset`, currents tau / torque_constant
// with `current_std` noise.
struct RecordingOptions {
  RecordingFormat format = RecordingFormat::kSi;
  double theta_std = 0.0;    // [rad]
  double dtheta_std = 0.0;   // [rad/s]
  double tau_std = 0.0;      // [N m]
  std::uint64_t seed = 1;    // of the std::mt19937_64 the noise is drawn from
  // "robot"
  double rate_hz = 0.0;                   // logging rate; 0: the control rate
  double jitter = 0.0;                    // stamp k at (k + u_k jitter) / rate_hz, u_k uniform in [-1/2, 1/2]
  std::vector<Dropout> dropouts;
  double counts_per_rev = 0.0;            // 0: angles in radians, not quantized
  std::vector<double> encoder_offset{0.0};   // the angle at count 0 [rad], per joint
  std::vector<double> torque_constant{1.0};  // [N m / A], per joint
  std::vector<double> current_std{0.0};   // [A], per joint
  double time_unit = 1e-6;                // the stamps' unit [s]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(format, "si (the simulator's columns, SI units) or robot (a logger's file)"));
    a->Visit(FASSMC_FIELD(theta_std, "si: angle noise [rad]").NonNegative("standard deviation [rad]"));
    a->Visit(FASSMC_FIELD(dtheta_std, "si: velocity noise [rad/s]").NonNegative("standard deviation [rad/s]"));
    a->Visit(FASSMC_FIELD(tau_std, "si: torque noise [N m]").NonNegative("standard deviation [N m]"));
    a->Visit(FASSMC_FIELD(seed, "seed of the noise generator"));
    a->Visit(FASSMC_FIELD(rate_hz, "robot: logging rate [Hz]; 0: the control rate").NonNegative("rate [Hz]"));
    a->Visit(FASSMC_FIELD(jitter, "robot: stamp jitter, a fraction of the logging step (uniform, peak to peak)")
                 .Within(0, 0.9, false, false, "a fraction from 0 to 0.9"));
    a->Visit(FASSMC_FIELD(dropouts, "robot: spans the logger lost, [{\"t\": s, \"duration\": s}]"));
    a->Visit(FASSMC_FIELD(counts_per_rev, "robot: encoder counts per revolution; 0: angles in radians")
                 .NonNegative("number of counts"));
    a->Visit(FASSMC_FIELD(encoder_offset, "robot: the angle at count 0 [rad], one or one per joint").PerJoint());
    a->Visit(FASSMC_FIELD(torque_constant, "robot: torque per current [N m/A], one or one per joint").PerJoint()
                 .Positive("torque constant [N m/A]"));
    a->Visit(FASSMC_FIELD(current_std, "robot: current noise [A], one or one per joint").PerJoint()
                 .NonNegative("standard deviation [A]"));
    a->Visit(FASSMC_FIELD(time_unit, "robot: the unit of the integer stamps [s]").Positive("time [s]"));
  }
};

// The recording's columns: t, theta1..n, dtheta1..n, tau1..n (the log's names).
template <class Mech>
std::vector<std::string> RecordingHeader() {
  std::vector<std::string> h{"t"};
  for (const char* prefix : {"theta", "dtheta", "tau"}) {
    for (int i = 0; i < Mech::kNumActive; ++i) h.push_back(prefix + std::to_string(i + 1));
  }
  return h;
}

// recording.csv in "si": the log's samples t_k with the true joint angles and
// velocities and the torque held from t_k to t_(k+1), each plus N(0, std^2)
// noise when its std is positive. Draws come row by row, theta1..n, dtheta1..n,
// tau1..n (only the channels with noise), from one generator seeded with `seed`,
// so a recording is reproducible.
template <class Mech>
std::string FormatRecording(const SimResult<Mech>& run, const RecordingOptions& opt) {
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::vector<double>> rows;
  rows.reserve(run.samples.size());
  for (const auto& s : run.samples) {
    std::vector<double> r{s.t};
    auto add = [&](const auto& v, double stddev) {
      for (int i = 0; i < v.size(); ++i) r.push_back(stddev > 0 ? v[i] + stddev * normal(rng) : v[i]);
    };
    add(s.theta, opt.theta_std);
    add(s.dtheta, opt.dtheta_std);
    add(s.tau, opt.tau_std);
    rows.push_back(std::move(r));
  }
  return FormatCsv(RecordingHeader<Mech>(), rows);
}

// recording.csv in "robot": a logger's stamps t_j = (j + u_j jitter) /
// rate_hz (u_j uniform in [-1/2, 1/2], the first from the jitter generator
// seeded with `seed`), those in a dropout left out; at each, the plant's
// angles by cubic Hermite interpolation between the control samples around
// it (their angles and velocities), as encoder counts
// round((theta - encoder_offset) counts_per_rev / 2 pi), and the torque held
// then, as a current tau / torque_constant plus N(0, current_std^2).
// The stamps are integers of time_unit.
template <class Mech>
std::string FormatRobotRecording(const SimResult<Mech>& run, const RecordingOptions& opt, double control_rate_hz) {
  constexpr int kN = Mech::kNumActive;
  std::mt19937_64 jitter_rng(opt.seed), noise_rng(opt.seed + 1);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double rate = opt.rate_hz > 0 ? opt.rate_hz : control_rate_hz, hc = 1.0 / control_rate_hz;
  auto per_joint = [](const std::vector<double>& v, int i) { return v.size() == 1 ? v[0] : v[i]; };
  std::vector<std::string> header{"stamp"};
  for (const char* prefix : {"enc", "cur"}) {
    for (int i = 0; i < kN; ++i) header.push_back(prefix + std::to_string(i + 1));
  }
  std::vector<std::vector<double>> rows;
  if (run.samples.size() < 2) return FormatCsv(header, rows);
  const double t_end = run.samples.back().t;
  for (long j = 0;; ++j) {
    const double u = opt.jitter > 0 ? uniform(jitter_rng) : 0.0;
    const double t = std::max(0.0, (j + u * opt.jitter) / rate);
    if (t > t_end) break;
    bool lost = false;
    for (const Dropout& d : opt.dropouts) lost = lost || (t >= d.t && t < d.t + d.duration);
    if (lost) continue;
    // The control sample k with t_k <= t < t_k+1, and Hermite between k and k + 1.
    const size_t k = std::min(run.samples.size() - 2, static_cast<size_t>(std::floor(t / hc + 1e-9)));
    const auto& a = run.samples[k];
    const auto& b = run.samples[k + 1];
    const double s = std::clamp((t - a.t) / hc, 0.0, 1.0);
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s), h01 = s * s * (3 - 2 * s),
                 h11 = s * s * (s - 1);
    const double stamp = std::round(t / opt.time_unit);
    std::vector<double> r{stamp};
    for (int i = 0; i < kN; ++i) {
      const double th = h00 * a.theta[i] + h10 * hc * a.dtheta[i] + h01 * b.theta[i] + h11 * hc * b.dtheta[i];
      const double off = per_joint(opt.encoder_offset, i);
      r.push_back(opt.counts_per_rev > 0 ? std::round((th - off) * opt.counts_per_rev / (2.0 * M_PI)) : th - off);
    }
    for (int i = 0; i < kN; ++i) {
      const double tau = (s >= 1.0 ? b : a).tau[i];
      const double noise = per_joint(opt.current_std, i);
      r.push_back(tau / per_joint(opt.torque_constant, i) + (noise > 0 ? noise * normal(noise_rng) : 0.0));
    }
    rows.push_back(std::move(r));
  }
  return FormatCsv(header, rows);
}

// The `log` section of an identify config that reads a "robot" recording.
nlohmann::json RobotRecordingLogSection(const RecordingOptions& opt, int num_joints);

// {"rms": ..., "max": ...} per joint and task coordinate, and the planar error.
nlohmann::json MetricsToJson(const TrackingMetrics& m);

// What produced a result: robot, integrator, wall time, version and commit.
void AddRunInfo(const std::string& robot, const char* integrator, double wall_time, nlohmann::json* j);

}  // namespace fassmc
