// fassmc validate: gain sets on held-out scenarios, simulated with CVODE (not
// the tuning integrator), and a seeded Monte Carlo over the plant's
// parameters; metrics, a summary table and the comparison's figures.
#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "app/commands/commands.h"
#include "app/jobs/cluster_scope.h"
#include "app/jobs/interrupt.h"
#include "app/jobs/progress.h"
#include "app/jobs/scheduler.h"
#include "app/workflows/comparison.h"
#include "app/workflows/validation.h"
#include "io/tuning_config.h"

namespace fassmc {
namespace {

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

double MaxOf(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

// What a validation gathers as it goes: the summary, the metrics, and how it ended.
struct Validation {
  std::ostringstream md;
  ValidationMetrics metrics;
  int status = 0;
  bool interrupted = false;
  std::map<std::string, std::vector<double>> rms_by_controller;  // over the scenarios
};

// Which model each controller computes with: its gain set's, or the scenario's robot.
void ModelsSection(const std::vector<ControllerSetup>& controllers, Validation* v) {
  v->md << "# Validation\n\nEvery gain set on every validation scenario, simulated with CVODE.\n\n";
  for (const ControllerSetup& c : controllers) {
    v->md << "- " << c.name << ": model " << c.model_source << "\n";
    v->metrics.models[c.name] = c.model_source;
  }
  v->md << "\n";
}

// The table of one scenario's runs, one column per metric, each with its leader.
SummaryTable ScenarioTable(const std::vector<ControllerRun>& runs, const std::string& pos) {
  SummaryTable table = RunsTable(runs, pos, [](const ControllerRun&) { return std::string(" (stopped)"); });
  using M = const TrackingMetrics&;
  const auto num = [](double x) { return Num(x); };
  AddMetricColumn(&table, runs, "settling to 1 mm [s]", [](M m) { return m.settling_time; }, SettlingText, true);
  AddMetricColumn(&table, runs, "chattering [N m/s]", [](M m) { return m.chattering_index; }, num);
  AddMetricColumn(&table, runs, "peak tau [N m]", [](M m) { return m.peak_torque; }, num);
  AddMetricColumn(&table, runs, "energy [N^2 m^2 s]", [](M m) { return m.control_energy; }, num);
  return table;
}

// Every controller on every validation scenario (figures and logs under
// OUT/<scenario>), a table and its leaders for each.
template <class Mech>
void ScenarioSections(const std::vector<std::pair<std::string, Scenario>>& scenarios,
                      const std::vector<ControllerSetup>& controllers, const ValidateArgs& args,
                      const std::string& out, const Reporter& reporter, Validation* v) {
  // P's position error: planar for the planar robots, in space for the Delta.
  const std::string pos = PositionWord(PositionDimOf(TaskNamesOf(scenarios.front().second.robot)));
  for (const auto& [name, sc] : scenarios) {
    reporter.Text("scenario %s", name.c_str());
    if (Interrupted()) break;
    const auto runs = RunControllers<Mech>(sc, controllers, out + "/" + name, args.out + "/" + name, args.figures,
                                           reporter, args.threads, &v->metrics.scenarios[name]);
    const SummaryTable table = ScenarioTable(runs, pos);
    v->md << "## " << name << "\n\n" << table.Markdown("controller") << table.Leaders();
    for (const auto& r : runs) {
      if (r.status != SimStatus::kOk) v->status = 1;
      v->interrupted = v->interrupted || r.status == SimStatus::kInterrupted;
      v->rms_by_controller[r.name].push_back(r.metrics.planar.rms);
    }
    v->md << "\n";
  }
}

// The Monte Carlo's table: one row per controller, each column with its leader.
SummaryTable MonteCarloTable(const std::vector<ControllerSetup>& controllers, const std::vector<MonteCarloStats>& stats,
                             const std::string& pos) {
  std::vector<std::string> names;
  for (const ControllerSetup& c : controllers) names.push_back(c.name);
  SummaryTable table(names, names);
  // Each column over the controllers with runs that finished; the failures over all.
  using S = const MonteCarloStats&;
  const auto some = [](S s, double) { return !s.planar_rms.empty(); };
  AddColumn(&table, stats, pos + " RMS mean [mm]", [](S s) { return Mean(s.planar_rms); }, Mm, some);
  AddColumn(&table, stats, "95th percentile [mm]", [](S s) { return Percentile(s.planar_rms, 0.95); }, Mm, some);
  AddColumn(&table, stats, "max [mm]", [](S s) { return MaxOf(s.planar_rms); }, Mm, some);
  AddColumn(&table, stats, "chattering mean [N m/s]", [](S s) { return Mean(s.chattering); },
            [](double x) { return Num(x); }, some);
  std::vector<std::string> cells;
  std::vector<double> failures;
  for (const MonteCarloStats& s : stats) {
    cells.push_back(std::to_string(s.failures) +
                    (s.interrupted ? " (" + std::to_string(s.interrupted) + " not run: interrupted)" : std::string()));
    failures.push_back(s.failures);
  }
  table.Add("failed runs", cells, failures);
  return table;
}

// The Monte Carlo's numbers of each controller in metrics.json, and a line
// on stderr for one whose runs some plants stopped.
void MonteCarloMetrics(const std::vector<ControllerSetup>& controllers, const std::vector<MonteCarloStats>& stats,
                       const MonteCarloOptions& mc, const ValidateArgs& args, const Reporter& reporter, Validation* v) {
  for (size_t c = 0; c < controllers.size(); ++c) {
    const MonteCarloStats& s = stats[c];
    v->interrupted = v->interrupted || s.interrupted > 0;
    if (!v->metrics.monte_carlo) v->metrics.monte_carlo.emplace();
    (*v->metrics.monte_carlo)[controllers[c].name] = {Mean(s.planar_rms), Percentile(s.planar_rms, 0.95),
                                                      MaxOf(s.planar_rms), Mean(s.chattering), s.failures,
                                                      s.interrupted, mc.samples};
    if (s.failures) {
      v->status = 1;
      reporter.Error("%d of %d Monte Carlo plants stopped the runs of %s (%s/summary.md)", s.failures, mc.samples,
                     controllers[c].name.c_str(), args.out.c_str());
    }
  }
  v->metrics.monte_carlo_settings = mc;
}

// The Monte Carlo over the first scenario's plant, on the cluster's workers.
template <class Mech>
void MonteCarloSection(const std::pair<std::string, Scenario>& first, const std::vector<ControllerSetup>& controllers,
                       const MonteCarloOptions& mc, const ValidateArgs& args, const Reporter& reporter, Cluster* cluster,
                       Validation* v) {
  const MonteCarloJobs<Mech> jobs(first.second, controllers, mc);
  reporter.Text("Monte Carlo: %d plants%s", mc.samples,
                cluster->mpi() ? (" on " + std::to_string(cluster->size()) + " MPI ranks").c_str() : "");
  const auto stats = MonteCarlo<Mech>(jobs, controllers, mc, args.threads, cluster);
  v->md << "## Monte Carlo over the plant (" << mc.samples << " plants of scenario " << first.first
        << ": masses +-" << 100 * mc.mass_spread << " %, inertias +-" << 100 * mc.inertia_spread
        << " %, friction +-" << 100 * mc.friction_spread << " %, seed " << mc.seed << ")\n\n";
  const SummaryTable table = MonteCarloTable(controllers, stats, PositionWord(PositionDimOf(TaskNamesOf(first.second.robot))));
  v->md << table.Markdown("controller") << table.Leaders();
  MonteCarloMetrics(controllers, stats, mc, args, reporter, v);
  v->md << "\n";
}

// What it shows: the mean RMS error of each controller over the validation scenarios, and the lowest.
void Findings(const std::string& pos, Validation* v) {
  v->md << "## What the numbers show\n\n";
  std::string best;
  double best_v = 1e300;
  for (const auto& [name, rms] : v->rms_by_controller) {
    v->md << "- " << name << ": mean RMS " << pos << " error over the scenarios " << Mm(Mean(rms)) << " mm.\n";
    if (Mean(rms) < best_v) {
      best_v = Mean(rms);
      best = name;
    }
  }
  v->md << "- Lowest: **" << best << "**.\n";
}

template <class Mech>
int Validate(const std::vector<std::pair<std::string, Scenario>>& scenarios, const std::vector<ControllerSetup>& controllers,
             const MonteCarloOptions& mc, const ValidateArgs& args, OutputDir* dir, Cluster* cluster) {
  const Reporter reporter("validate", args.quiet);
  const std::string& out = dir->path();
  Validation v;
  ModelsSection(controllers, &v);
  ScenarioSections<Mech>(scenarios, controllers, args, out, reporter, &v);
  if (mc.samples > 0 && !Interrupted()) {
    MonteCarloSection<Mech>(scenarios.front(), controllers, mc, args, reporter, cluster, &v);
  } else {
    cluster->Run(JobGraph{}, JobHooks{}, 1, InterruptFlag());  // MPI ranks waiting for jobs: none come
  }
  Findings(PositionWord(PositionDimOf(TaskNamesOf(scenarios.front().second.robot))), &v);
  v.metrics.robot = scenarios.front().second.robot.type;
  v.metrics.integrator = IntegratorName(IntegratorType::kCvode);
  v.metrics.build = ThisBuild();
  v.interrupted = v.interrupted || Interrupted();
  if (v.interrupted) v.md << "\n**Interrupted**: the runs a signal stopped are marked; the rest did not run.\n";
  v.metrics.interrupted = v.interrupted;
  WriteFileAtomic(out + "/metrics.json", WriteFields(v.metrics).dump(2) + "\n");
  WriteFileAtomic(out + "/summary.md", v.md.str());
  dir->Commit();
  reporter.Text("\n%s", v.md.str().c_str());
  reporter.Text("wrote %s/{metrics.json,summary.md} and one folder per scenario", args.out.c_str());
  if (v.interrupted) {
    reporter.Error("interrupted; %s holds what ran (summary.md says which)", args.out.c_str());
    return 130;
  }
  return v.status;
}

// The controllers of the gain sets, each with its gain set's model. They are
// named by their controller; two of one controller (tuned on different
// models, say) by their file names instead. Throws ConfigError for names
// that clash or cannot name a folder.
std::vector<ControllerSetup> GainSetControllers(const std::vector<std::string>& files, const Scenario& base) {
  if (files.empty()) throw ConfigError("--gains: expected one or more gain sets");
  std::vector<ControllerSetup> controllers;
  std::vector<std::string> stems;
  for (const std::string& f : files) {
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
        throw ConfigError("--gains: two gain sets named " + controllers[i].name + " (" + files[j] + ", " + files[i] +
                          "); give them different file names");
      }
    }
  }
  for (size_t i = 0; i < controllers.size(); ++i) {
    const std::string why = FolderNameProblem(controllers[i].name);
    if (!why.empty()) throw ConfigError("--gains: the gain set " + controllers[i].name + " names a folder: " + why);
  }
  return controllers;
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
  const std::vector<ControllerSetup> controllers = GainSetControllers(args.gains, base);
  std::vector<FlagPath> inputs{{"--config", args.config}, {"--robot", args.robot}};
  for (const std::string& g : args.gains) inputs.push_back({"--gains", g});
  const bool worker = scope.ServeIfWorker([&](Cluster& cluster) {
    DispatchRobot(base.robot, [&](auto tag) {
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
  DispatchRobot(base.robot, [&](auto tag) {
    status = Validate<typename decltype(tag)::template Of<double>>(scenarios, controllers, mc, args, dir.get(),
                                                                   &scope.cluster());
  });
  return status;
}

}  // namespace fassmc
