// fassmc compare: every controller of a scenario on the same plant,
// trajectory and integrator; per-controller logs, one metrics file, a summary
// table that says what the numbers show, and figures like the paper's 3-7.
#include <algorithm>
#include <map>
#include <sstream>

#include "app/commands/commands.h"
#include "app/workflows/comparison.h"
#include "controllers/controller_factory.h"
#include "app/jobs/interrupt.h"
#include "app/jobs/progress.h"
#include "common/stopwatch.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "models/registry.h"

namespace fassmc {
namespace {

std::vector<std::string> SplitNames(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (!name.empty()) out.push_back(name);
  }
  return out;
}

// The controllers to run: the scenario's, in table order, filtered by --controllers.
std::vector<ControllerOptions> Select(const Scenario& sc, const std::string& filter) {
  std::vector<ControllerOptions> all = sc.controllers;
  if (all.empty() && sc.has_controller) all.push_back(sc.controller);
  if (filter.empty()) return all;
  const std::vector<std::string> known = ControllerNames();
  std::vector<ControllerOptions> out;
  for (const std::string& name : SplitNames(filter)) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw ConfigError("--controllers: unknown controller \"" + name + "\" (known: " + names + ")");
    }
    out.push_back(sc.Find(name));
  }
  if (out.empty()) throw ConfigError("--controllers: expected a comma-separated list of controller names");
  return out;
}

// The table of every run: one column per metric, each with its leader.
SummaryTable MetricsTable(const std::vector<ControllerRun>& runs, int space_dim) {
  const bool spatial = space_dim == 3;
  const std::string pos = PositionWord(space_dim);
  SummaryTable table = RunsTable(runs, pos, [](const ControllerRun& r) {
    return " (stopped: " + std::string(SimStatusName(r.status)) + ")";
  });
  using M = const TrackingMetrics&;
  const auto num = [](double v) { return Num(v); };
  const char* axes[] = {"X", "Y", "Z"};
  for (int k = 0; k < (spatial ? 3 : 2); ++k) {
    AddMetricColumn(&table, runs, std::string(axes[k]) + " RMS [mm]", [k](M m) { return m.task[k].rms; }, Mm);
  }
  AddMetricColumn(&table, runs, "sync RMS [mrad]", [](M m) { return 1e3 * m.sync_rms; },
                  [](double v) { return Num(v, "%.3f"); });
  AddMetricColumn(&table, runs, "settling to 1 mm [s]", [](M m) { return m.settling_time; }, SettlingText, true);
  AddMetricColumn(&table, runs, "energy [N^2 m^2 s]", [](M m) { return m.control_energy; }, num);
  AddMetricColumn(&table, runs, "chattering [N m/s]", [](M m) { return m.chattering_index; }, num);
  AddMetricColumn(&table, runs, "peak tau [N m]", [](M m) { return m.peak_torque; }, num);
  AddMetricColumn(&table, runs, "final W norm", [](M m) { return m.final_W_norm; },
                  [](double v) { return v >= 0 ? Num(v) : std::string("-"); }, true);
  return table;
}

// "3.2 times smaller", "larger by 12 %": the ratio r of two errors in words.
std::string Verdict(double r) {
  if (r < 0.5) return Num(1 / r, "%.1f") + " times smaller";
  if (r > 2) return Num(r, "%.1f") + " times larger";
  return r < 1 ? "smaller by " + Num(100 * (1 - r), "%.0f") + " %" : "larger by " + Num(100 * (r - 1), "%.0f") + " %";
}

// FASSMC against each other controller, the paper's claim, and its chattering.
void FassmcFindings(const std::map<std::string, const ControllerRun*>& by, const std::string& pos,
                    std::ostringstream* md) {
  using K = ControllerKind;
  const TrackingMetrics& f = by.at(EnumName(K::kFassmc))->metrics;
  for (const std::string other : {EnumName(K::kSmc), EnumName(K::kSyncSmc), EnumName(K::kSmcBoundaryLayer),
                                  EnumName(K::kComputedTorque)}) {
    if (!by.count(other)) continue;
    const TrackingMetrics& o = by.at(other)->metrics;
    *md << "- fassmc against " << other << ": RMS " << pos << " error " << Mm(f.planar.rms) << " mm vs "
        << Mm(o.planar.rms) << " mm (fassmc's is " << Verdict(f.planar.rms / o.planar.rms) << "); after 1 s "
        << Mm(f.planar_after.rms) << " mm vs " << Mm(o.planar_after.rms) << " mm ("
        << Verdict(f.planar_after.rms / o.planar_after.rms) << "); sync error " << Num(1e3 * f.sync_rms, "%.3f") << " vs "
        << Num(1e3 * o.sync_rms, "%.3f") << " mrad.\n";
  }
  bool beats_paper = true;
  for (const std::string other : {EnumName(K::kSmc), EnumName(K::kSyncSmc)}) {
    if (by.count(other)) beats_paper = beats_paper && f.planar.rms < by.at(other)->metrics.planar.rms;
  }
  *md << "- The paper's claim (FASSMC tracks better than SMC and synchronized SMC) "
      << (beats_paper ? "holds" : "does **not** hold") << " here with these reasoned, untuned gains.\n";
  if (by.count(EnumName(K::kSmc))) {
    const double cs = by.at(EnumName(K::kSmc))->metrics.chattering_index, cf = f.chattering_index;
    const double ratio = cs / std::max(cf, 1e-12);
    *md << "- Chattering (total variation of the torque per second): smc " << Num(cs) << " N m/s, fassmc " << Num(cf)
        << " N m/s, a factor " << Num(ratio, "%.1f") << ". "
        << (ratio > 3 ? "FASSMC removes the chattering of the sign term, as the paper describes."
                      : "The difference the paper describes does **not** show here.")
        << "\n";
  }
}

// What the numbers show, in words computed from them: the leader over the
// whole run and after the first transient (they may differ), then FASSMC
// against the others.
void Findings(const std::vector<ControllerRun>& runs, const SummaryTable& table, const std::string& pos,
              std::ostringstream* md) {
  *md << "\n## What the numbers show\n\n";
  std::map<std::string, const ControllerRun*> by;
  for (const ControllerRun& r : runs) by[r.name] = &r;
  const int whole = table.Leader(0), late = table.Leader(2);  // the RMS columns: whole run, after 1 s
  if (whole >= 0) {
    *md << "- Lowest RMS " << pos << " error: **" << runs[whole].name << "** (" << Mm(runs[whole].metrics.planar.rms)
        << " mm).\n";
  }
  if (whole >= 0 && late >= 0 && whole != late) {
    *md << "- After 1 s the lowest RMS " << pos << " error is **" << runs[late].name << "**'s ("
        << Mm(runs[late].metrics.planar_after.rms) << " mm), not **" << runs[whole].name
        << "**'s: the first transient decides the leader of the whole run.\n";
  }
  if (by.count(EnumName(ControllerKind::kFassmc))) FassmcFindings(by, pos, md);
}

// The summary table, its leaders, and what it shows.
std::string Summary(const Scenario& sc, const std::vector<ControllerRun>& runs) {
  std::ostringstream md;
  md << "# Controller comparison\n\n" << sc.description << "\n\n";
  md << "Plant: masses x" << sc.plant.mass_scale << ", inertias x" << sc.plant.inertia_scale
     << "; integrator " << IntegratorName(sc.sim.integrator) << ", " << sc.sim.control_rate_hz
     << " Hz zero-order hold, " << sc.sim.duration << " s.\n\n";
  // The position error is planar for the planar robots, in space (x, y, z) for the Delta.
  const int space_dim = runs.empty() ? 2 : runs[0].metrics.space_dim;
  const std::string pos = PositionWord(space_dim);
  const SummaryTable table = MetricsTable(runs, space_dim);
  md << table.Markdown("controller");
  md << table.Leaders();
  Findings(runs, table, pos, &md);
  md << "\nGains are the scenario file's (their reasoning is in each controller's `note`) unless a gain set "
        "was given with --gains.\n";
  return md.str();
}

// The resolved scenario, with the controllers that ran.
void WriteResolvedConfig(const Scenario& sc, const std::vector<ControllerSetup>& controllers, const std::string& out) {
  Scenario resolved = sc;
  resolved.controllers.clear();
  for (const ControllerSetup& c : controllers) resolved.controllers.push_back(c.controller);
  resolved.has_controller = false;
  WriteFileAtomic(out + "/config.json", ScenarioToJson(resolved).dump(2) + "\n");
}

template <class Mech>
int RunAll(const Scenario& sc, const std::vector<ControllerSetup>& controllers, const CompareArgs& args,
           const Reporter& reporter, OutputDir* dir) {
  const Stopwatch watch;
  const std::string& out = dir->path();
  ComparisonMetrics metrics;
  const std::vector<ControllerRun> runs = RunControllers<Mech>(sc, controllers, out, args.out, args.figures, reporter,
                                                               args.threads, &metrics.controllers);
  const double wall = watch.Seconds();
  metrics.run = MakeRunInfo(sc.robot.type, IntegratorName(sc.sim.integrator), wall);
  WriteFileAtomic(out + "/metrics.json", WriteFields(metrics).dump(2) + "\n");
  WriteResolvedConfig(sc, controllers, out);
  const std::string summary = Summary(sc, runs);
  WriteFileAtomic(out + "/summary.md", summary);
  dir->Commit();
  int status = 0;
  bool interrupted = false;
  for (const auto& r : runs) {
    status = r.status == SimStatus::kOk ? status : 1;
    interrupted = interrupted || r.status == SimStatus::kInterrupted;
  }
  reporter.Text("\n%s", summary.c_str());
  reporter.Text("wrote %s/{metrics.json,summary.md,config.json}, one log per controller%s (%.2f s)", args.out.c_str(),
                args.figures ? " and the figures" : "", wall);
  if (interrupted) {
    reporter.Error("interrupted; %s holds the runs up to that point", args.out.c_str());
    return 130;
  }
  if (status) reporter.Error("some runs stopped early; their logs are kept up to that point");
  return status;
}

}  // namespace

// Gain sets replace the scenario's controllers of their type (or join them);
// returns them, for the models they carry.
std::vector<GainSet> ApplyGainSets(const std::vector<std::string>& files, Scenario* sc) {
  std::vector<GainSet> sets;
  for (const std::string& f : files) {
    const GainSet g = ReadGainSet(f, *sc);
    for (const GainSet& other : sets) {
      if (other.controller.type == g.controller.type) {
        throw ConfigError("--gains: two gain sets for " + std::string(g.controller.name()) + " (" + f + ")");
      }
    }
    sets.push_back(g);
    bool replaced = false;
    for (auto& c : sc->controllers) {
      if (c.type == g.controller.type) {
        c = g.controller;
        replaced = true;
      }
    }
    if (!replaced) sc->controllers.push_back(g.controller);
  }
  return sets;
}

int RunCompare(const CompareArgs& args) {
  Scenario sc = ReadScenario(args.config, args.robot);
  if (!args.trajectory.empty()) ApplyTrajectoryFile(args.trajectory, args.duration != 0, &sc);
  ApplyRunOverrides(args.integrator, args.duration, &sc);
  if (sc.controllers.empty() && sc.has_controller) sc.controllers.push_back(sc.controller);
  const std::vector<GainSet> gain_sets = ApplyGainSets(args.gains, &sc);
  // Each controller on its model: a gain set's own, or the scenario's robot.
  std::vector<ControllerSetup> controllers;
  for (const ControllerOptions& c : Select(sc, args.controllers)) {
    const GainSet* from = nullptr;
    for (const GainSet& g : gain_sets) from = g.controller.type == c.type ? &g : from;
    controllers.push_back(MakeControllerSetup(sc, c, from));
  }
  const Reporter reporter("compare", args.quiet);
  reporter.Result("%zu controllers on %s (%s, %.3g s)", controllers.size(), sc.file.c_str(),
                  IntegratorName(sc.sim.integrator), sc.sim.duration);
  sc.sim.stop = InterruptFlag();
  std::vector<FlagPath> inputs{{"--config", args.config}, {"--robot", args.robot}, {"--trajectory", args.trajectory}};
  for (const std::string& g : args.gains) inputs.push_back({"--gains", g});
  OutputDir dir({"--out", args.out}, inputs);
  int status = 0;
  DispatchRobot(sc.robot, [&](auto tag) {
    status = RunAll<typename decltype(tag)::template Of<double>>(sc, controllers, args, reporter, &dir);
  });
  return status;
}

}  // namespace fassmc
