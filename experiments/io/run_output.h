// A simulation's log and metrics as files: the CSV log (one row per control
// sample, tau held from that sample on, 17 significant digits) and metrics.json.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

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

// {"rms": ..., "max": ...} per joint and task coordinate, and the planar error.
nlohmann::json MetricsToJson(const TrackingMetrics& m);

// What produced a result: robot, integrator, wall time, version and commit.
void AddRunInfo(const std::string& robot, const char* integrator, double wall_time, nlohmann::json* j);

}  // namespace fassmc
