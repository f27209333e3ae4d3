// fassmc validate: gain sets on held-out scenarios, simulated with CVODE (not
// the tuning integrator), and a seeded Monte Carlo over the plant's
// parameters; metrics, a summary table and the comparison's figures.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>

#include "app/commands/commands.h"
#include "common/parallel.h"
#include "app/workflows/comparison.h"
#include "app/jobs/interrupt.h"
#include "io/tuning_config.h"
#include "app/jobs/cluster_scope.h"
#include "app/jobs/scheduler.h"
#include "app/workflows/validation.h"

namespace fassmc {
namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

template <class Mech>
int Validate(const std::vector<std::pair<std::string, Scenario>>& scenarios, const std::vector<ControllerSetup>& controllers,
             const MonteCarloOptions& mc, const ValidateArgs& args, OutputDir* dir, Cluster* cluster) {
  const std::string& out = dir->path();
  bool interrupted = false;
  nlohmann::json metrics;
  std::ostringstream md;
  md << "# Validation\n\nEvery gain set on every validation scenario, simulated with CVODE.\n\n";
  // Which model each controller computes with: its gain set's, or the scenario's robot.
  for (const ControllerSetup& c : controllers) {
    md << "- " << c.name << ": model " << c.model_source << "\n";
    metrics["models"][c.name] = c.model_source;
  }
  md << "\n";
  int status = 0;
  // P's position error: planar for the planar robots, in space for the Delta.
  const std::string pos = PositionWord(Mech::kSpaceDim);
  std::map<std::string, std::vector<double>> rms_by_controller;
  for (const auto& [name, sc] : scenarios) {
    if (!args.quiet) std::printf("scenario %s\n", name.c_str());
    if (Interrupted()) break;
    const auto runs = RunControllers<Mech>(sc, controllers, out + "/" + name, args.out + "/" + name, args.figures,
                                           args.quiet, args.threads, &metrics["scenarios"][name]);
    md << "## " << name << "\n\n| controller | " << pos << " RMS [mm] | " << pos << " max [mm] | " << pos
       << " RMS after 1 s [mm] | "
          "settling to 1 mm [s] | chattering [N m/s] | peak tau [N m] | energy [N^2 m^2 s] |\n"
          "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : runs) {
      const TrackingMetrics& m = r.metrics;
      md << "| " << r.name << (r.status == SimStatus::kOk ? "" : " (stopped)") << " | " << Mm(m.planar.rms) << " | "
         << Mm(m.planar.max) << " | " << Mm(m.planar_after.rms) << " | "
         << (m.settling_time >= 0 ? Num(m.settling_time, "%.3f") : std::string("never")) << " | "
         << Num(m.chattering_index) << " | " << Num(m.peak_torque) << " | " << Num(m.control_energy) << " |\n";
      if (r.status != SimStatus::kOk) status = 1;
      interrupted = interrupted || r.status == SimStatus::kInterrupted;
      rms_by_controller[r.name].push_back(m.planar.rms);
    }
    md << "\n";
  }
  const MonteCarloJobs<Mech> jobs(scenarios.front().second, controllers, mc);
  if (mc.samples > 0 && !Interrupted()) {
    if (!args.quiet) {
      std::printf("Monte Carlo: %d plants%s\n", mc.samples,
                  cluster->mpi() ? (" on " + std::to_string(cluster->size()) + " MPI ranks").c_str() : "");
    }
    const auto stats = MonteCarlo<Mech>(jobs, controllers, mc, args.threads, cluster);
    md << "## Monte Carlo over the plant (" << mc.samples << " plants of scenario " << scenarios.front().first
       << ": masses +-" << 100 * mc.mass_spread << " %, inertias +-" << 100 * mc.inertia_spread
       << " %, friction +-" << 100 * mc.friction_spread << " %, seed " << mc.seed << ")\n\n"
       << "| controller | " << pos << " RMS mean [mm] | 95th percentile [mm] | max [mm] | chattering mean [N m/s] | failed runs |\n"
       << "| --- | --- | --- | --- | --- | --- |\n";
    for (size_t c = 0; c < controllers.size(); ++c) {
      const auto& s = stats[c];
      const double mx = s.planar_rms.empty() ? 0.0 : *std::max_element(s.planar_rms.begin(), s.planar_rms.end());
      md << "| " << controllers[c].name << " | " << Mm(Mean(s.planar_rms)) << " | " << Mm(Percentile(s.planar_rms, 0.95))
         << " | " << Mm(mx) << " | " << Num(Mean(s.chattering)) << " | " << s.failures
         << (s.interrupted ? " (" + std::to_string(s.interrupted) + " not run: interrupted)" : std::string()) << " |\n";
      interrupted = interrupted || s.interrupted > 0;
      metrics["monte_carlo"][controllers[c].name] = {{"planar_rms_mean_m", Mean(s.planar_rms)},
                                                     {"planar_rms_p95_m", Percentile(s.planar_rms, 0.95)},
                                                     {"planar_rms_max_m", mx},
                                                     {"chattering_mean", Mean(s.chattering)},
                                                     {"failures", s.failures},
                                                     {"interrupted", s.interrupted},
                                                     {"samples", mc.samples}};
      if (s.failures) {
        status = 1;
        std::fprintf(stderr, "fassmc validate: %d of %d Monte Carlo plants stopped the runs of %s (%s/summary.md)\n",
                     s.failures, mc.samples, controllers[c].name.c_str(), args.out.c_str());
      }
    }
    metrics["monte_carlo_settings"] = {{"samples", mc.samples}, {"seed", mc.seed}, {"mass_spread", mc.mass_spread},
                                       {"inertia_spread", mc.inertia_spread}, {"friction_spread", mc.friction_spread}};
    md << "\n";
  } else {
    cluster->Run(JobGraph{}, JobHooks{}, 1, InterruptFlag());  // MPI ranks waiting for jobs: none come
  }
  // What it shows: the mean RMS planar error over the validation scenarios.
  md << "## What the numbers show\n\n";
  std::string best;
  double best_v = 1e300;
  for (const auto& [name, v] : rms_by_controller) {
    md << "- " << name << ": mean RMS " << pos << " error over the scenarios " << Mm(Mean(v)) << " mm.\n";
    if (Mean(v) < best_v) {
      best_v = Mean(v);
      best = name;
    }
  }
  md << "- Lowest: **" << best << "**.\n";
  AddRunInfo(scenarios.front().second.robot.type, "cvode", 0.0, &metrics);
  metrics.erase("wall_time_s");
  interrupted = interrupted || Interrupted();
  if (interrupted) md << "\n**Interrupted**: the runs a signal stopped are marked; the rest did not run.\n";
  metrics["interrupted"] = interrupted;
  WriteFileAtomic(out + "/metrics.json", metrics.dump(2) + "\n");
  WriteFileAtomic(out + "/summary.md", md.str());
  dir->Commit();
  if (!args.quiet) std::printf("\n%s\nwrote %s/{metrics.json,summary.md} and one folder per scenario\n", md.str().c_str(), args.out.c_str());
  if (interrupted) {
    std::fprintf(stderr, "fassmc validate: interrupted; %s holds what ran (summary.md says which)\n", args.out.c_str());
    return 130;
  }
  return status;
}

}  // namespace

int RunValidate(const ValidateArgs& args) {
  // Under mpirun, the Monte Carlo's runs are spread over the ranks; rank 0
  // runs the scenarios and writes everything.
  ClusterScope scope;
  const ValidationJob job = ReadValidationJob(args.config, args.robot);
  const Scenario& base = job.base;
  auto scenarios = job.scenarios;
  for (auto& [name, sc] : scenarios) sc.sim.stop = InterruptFlag();
  const MonteCarloOptions& mc = job.monte_carlo;
  if (args.gains.empty()) throw ConfigError("--gains: expected one or more gain sets");
  // Gain sets are named by their controller; two of one controller (tuned on
  // different models, say) by their file names instead.
  std::vector<ControllerSetup> controllers;
  std::vector<std::string> stems;
  for (const std::string& f : args.gains) {
    const GainSet g = ReadGainSet(f, base);
    controllers.push_back(MakeControllerSetup(base, g.controller, &g));
    stems.push_back(std::filesystem::path(f).stem().string());
  }
  for (size_t i = 0; i < controllers.size(); ++i) {
    const auto same = std::count_if(controllers.begin(), controllers.end(), [&](const ControllerSetup& c) {
      return c.controller.type == controllers[i].controller.type;
    });
    if (same > 1) controllers[i].name = stems[i];
  }
  for (size_t i = 0; i < controllers.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (controllers[i].name == controllers[j].name) {
        throw ConfigError("--gains: two gain sets named " + controllers[i].name + " (" + args.gains[j] + ", " +
                          args.gains[i] + "); give them different file names");
      }
    }
  }
  for (const ControllerSetup& c : controllers) {
    const std::string why = FolderNameProblem(c.name);
    if (!why.empty()) throw ConfigError("--gains: the gain set " + c.name + " names a folder: " + why);
  }
  std::vector<FlagPath> inputs{{"--config", args.config}, {"--robot", args.robot}};
  for (const std::string& g : args.gains) inputs.push_back({"--gains", g});
  const bool worker = scope.ServeIfWorker([&](Cluster& cluster) {
    DispatchMechanism(base.robot.type, [&](auto tag) {
      const MonteCarloJobs<typename decltype(tag)::template Of<double>> jobs(scenarios.front().second, controllers, mc);
      JobHooks hooks;
      hooks.run = [&](const std::string& request) { return jobs.Run(request); };
      cluster.Run(jobs.Graph(), hooks, 1, InterruptFlag());
    });
  });
  if (worker) return 0;
  const auto dir = std::make_unique<OutputDir>(FlagPath{"--out", args.out}, inputs);
  scope.Go();
  int status = 0;
  DispatchMechanism(base.robot.type, [&](auto tag) {
    status = Validate<typename decltype(tag)::template Of<double>>(scenarios, controllers, mc, args, dir.get(),
                                                                   &scope.cluster());
  });
  return status;
}

}  // namespace fassmc
