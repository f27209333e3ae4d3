// A simulation's log and metrics as files: the CSV log (one row per control
// sample, tau held from that sample on, 17 significant digits), the recording
// (what sensors would record, for identification) and metrics.json.
#pragma once

#include <nlohmann/json.hpp>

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

// The scenario's `recording`: Gaussian sensor noise added to recording.csv
// only (never to the state, nor to what the controller sees: that is
// plant.noise). All zero: the recording is the log's columns exactly.
struct RecordingOptions {
  double theta_std = 0.0;    // [rad]
  double dtheta_std = 0.0;   // [rad/s]
  double tau_std = 0.0;      // [N m]
  std::uint64_t seed = 1;    // of the std::mt19937_64 the noise is drawn from

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(theta_std, "angle noise [rad]").NonNegative("standard deviation [rad]"));
    a->Visit(FASSMC_FIELD(dtheta_std, "velocity noise [rad/s]").NonNegative("standard deviation [rad/s]"));
    a->Visit(FASSMC_FIELD(tau_std, "torque noise [N m]").NonNegative("standard deviation [N m]"));
    a->Visit(FASSMC_FIELD(seed, "seed of the noise generator"));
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

// recording.csv: the log's samples t_k with the true joint angles and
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

// {"rms": ..., "max": ...} per joint and task coordinate, and the planar error.
nlohmann::json MetricsToJson(const TrackingMetrics& m);

// What produced a result: robot, integrator, wall time, version and commit.
void AddRunInfo(const std::string& robot, const char* integrator, double wall_time, nlohmann::json* j);

}  // namespace fassmc
