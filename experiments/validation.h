// Judging one controller as validate does: its runs on every held-out
// scenario (CVODE) and on the Monte Carlo's perturbed plants, metrics only
// (no sample kept). validate and the study share it.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "io/tuning_config.h"
#include "metrics/metrics.h"

namespace fassmc {

// The Monte Carlo's plants of `base`, drawn from mc.seed (the same for every controller).
std::vector<RobotParams<double>> DrawPlants(const Scenario& base, const MonteCarloOptions& mc);

struct JudgedRun {
  std::string name;          // the scenario's, or "monte_carlo/K"
  SimStatus status = SimStatus::kOk;
  std::string message;
  TrackingMetrics metrics;   // of a run that finished
};

// Every validation scenario, then every Monte Carlo plant of the first
// scenario, with `controller` (on at most `threads` threads; each run a
// function of its inputs, so the result does not depend on them). A run
// that `interrupt` stopped has status kInterrupted.
std::vector<JudgedRun> JudgeController(const ValidationJob& job, const ControllerSetup& controller, int threads,
                                       const std::atomic<bool>* interrupt);

}  // namespace fassmc
