// Judging one controller as validate does: its runs on every held-out
// scenario (CVODE) and on the Monte Carlo's perturbed plants, metrics only
// (no sample kept). validate and the study share it.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <string>
#include <vector>

#include "app/jobs/interrupt.h"
#include "app/jobs/scheduler.h"
#include "controllers/controller_factory.h"
#include "io/json_archive.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "sim/simulator.h"

namespace fassmc {

// The Monte Carlo's plants of `base`, drawn from mc.seed (the same for every controller).
std::vector<RobotParams<double>> DrawPlants(const Scenario& base, const MonteCarloOptions& mc);

struct JudgedRun {
  std::string name;          // the scenario's, or "monte_carlo/K"
  SimStatus status = SimStatus::kOk;
  std::string message;
  TrackingMetrics metrics;   // of a run that finished
};

// What the Monte Carlo keeps of one controller's runs.
struct MonteCarloStats {
  std::vector<double> planar_rms, chattering;
  int failures = 0;
  int interrupted = 0;  // runs a signal stopped: neither success nor failure
};

// What a Monte Carlo job sends back to the coordinator: how its run ended
// (a SimStatus) and the two metrics the Monte Carlo keeps.
struct MonteCarloRunResult {
  int status = 0;
  double rms = 0.0;
  double chattering = 0.0;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(status, "how the run ended, as its SimStatus number"));
    a->Visit(FASSMC_FIELD(rms, "RMS position error of P [m]"));
    a->Visit(FASSMC_FIELD(chattering, "chattering index [N m/s]"));
  }
};

// One run for its metrics alone, accumulated as it goes (no sample kept).
template <class Mech>
SimStatus RunForMetrics(const ActiveJointModel<Mech>& plant, const Scenario& sc, const ActiveJointModel<Mech>& model,
                        const ControllerOptions& c, TrackingMetrics* metrics, std::string* message = nullptr) {
  auto ctrl = MakeController<Mech>(c, model);
  MetricsAccumulator<Mech> acc(ctrl->WeightNormIndex(), plant.TaskNames());
  SimOptions sim = sc.sim;
  sim.keep_samples = false;
  const auto run = Simulate<Mech>(plant, sc.plant, model, ctrl.get(), sc.trajectory, sim,
                                  [&](const SimSample<Mech>& s) { acc.Add(s); });
  if (run.ok()) *metrics = acc.Result();
  if (message) *message = run.message;
  return run.status;
}

// The Monte Carlo's runs, one job per plant and controller, built alike on
// every process so that any of them (a thread, an MPI rank) can run any job.
template <class Mech>
class MonteCarloJobs {
 public:
  MonteCarloJobs(const Scenario& base, const std::vector<ControllerSetup>& controllers, const MonteCarloOptions& mc)
      : base_(base), controllers_(controllers), plants_(DrawPlants(base, mc)) {
    // Each controller keeps its own model; only the plant is drawn.
    models_.reserve(controllers.size());
    for (const ControllerSetup& c : controllers) models_.emplace_back(c.model);
  }
  JobGraph Graph() const {
    const int n = static_cast<int>(plants_.size() * controllers_.size());
    return {std::vector<std::vector<int>>(n), std::vector<int>(n, 0), std::vector<bool>(n, false)};
  }
  // Job k: plant k / controllers, controller k % controllers; its status and
  // the two metrics kept, or "" when a signal stopped it.
  std::string Run(const std::string& request) const {
    const int job = std::stoi(request), nc = static_cast<int>(controllers_.size());
    if (Interrupted()) return "";
    const ActiveJointModel<Mech> plant(plants_[job / nc]);
    TrackingMetrics m;
    const SimStatus st = RunForMetrics<Mech>(plant, base_, models_[job % nc], controllers_[job % nc].controller, &m);
    if (st == SimStatus::kInterrupted) return "";
    return WriteFields(MonteCarloRunResult{static_cast<int>(st), m.planar.rms, m.chattering_index}).dump();
  }

 private:
  const Scenario& base_;
  const std::vector<ControllerSetup>& controllers_;
  std::vector<RobotParams<double>> plants_;
  std::vector<ActiveJointModel<Mech>> models_;
};

// On the coordinator: every job of `jobs` on the cluster's workers (local
// threads, or MPI ranks), gathered in plant order. Each job writes its own
// slot, so the result does not depend on who ran what.
template <class Mech>
std::vector<MonteCarloStats> MonteCarlo(const MonteCarloJobs<Mech>& jobs, const std::vector<ControllerSetup>& controllers,
                                        const MonteCarloOptions& mc, int threads, Cluster* cluster) {
  const int nc = static_cast<int>(controllers.size());
  std::vector<TrackingMetrics> metrics(mc.samples * nc);
  std::vector<SimStatus> status(mc.samples * nc, SimStatus::kInterrupted);
  JobHooks hooks;
  hooks.request = [](int job) { return std::to_string(job); };
  hooks.run = [&](const std::string& request) { return jobs.Run(request); };
  hooks.finished = [&](int job, const std::string& result, double, int) {
    if (result.empty()) return;  // stopped by a signal: stays kInterrupted
    MonteCarloRunResult r;
    ReadFields(JsonReader(nlohmann::json::parse(result), "a Monte Carlo result", ""), &r);
    status[job] = static_cast<SimStatus>(r.status);
    metrics[job].planar.rms = r.rms;
    metrics[job].chattering_index = r.chattering;
  };
  cluster->Run(jobs.Graph(), hooks, threads, InterruptFlag());
  std::vector<MonteCarloStats> stats(controllers.size());
  for (int job = 0; job < mc.samples * nc; ++job) {
    MonteCarloStats& s = stats[job % nc];
    if (status[job] == SimStatus::kInterrupted) {
      ++s.interrupted;
      continue;
    }
    if (status[job] != SimStatus::kOk) {
      ++s.failures;
      continue;
    }
    s.planar_rms.push_back(metrics[job].planar.rms);
    s.chattering.push_back(metrics[job].chattering_index);
  }
  return stats;
}

// Every validation scenario, then every Monte Carlo plant of the first
// scenario, with `controller` (on at most `threads` threads; each run a
// function of its inputs, so the result does not depend on them). A run
// that `interrupt` stopped has status kInterrupted.
std::vector<JudgedRun> JudgeController(const ValidationJob& job, const ControllerSetup& controller, int threads,
                                       const std::atomic<bool>* interrupt);

}  // namespace fassmc
