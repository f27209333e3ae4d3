// fassmc compare: every controller of a scenario on the same plant,
// trajectory and integrator; per-controller logs, one metrics file, a summary
// table that says what the numbers show, and figures like the paper's 3-7.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "app/commands/commands.h"
#include "app/workflows/comparison.h"
#include "controllers/controller_factory.h"
#include "app/jobs/interrupt.h"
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

// The summary table and what it shows, in words computed from the numbers.
std::string Summary(const Scenario& sc, const std::vector<ControllerRun>& runs) {
  std::ostringstream md;
  md << "# Controller comparison\n\n" << sc.description << "\n\n";
  md << "Plant: masses x" << sc.plant.mass_scale << ", inertias x" << sc.plant.inertia_scale
     << "; integrator " << IntegratorName(sc.sim.integrator) << ", " << sc.sim.control_rate_hz
     << " Hz zero-order hold, " << sc.sim.duration << " s.\n\n";
  // The position error is planar for the planar robots, in space (x, y, z) for the Delta.
  const int space_dim = runs.empty() ? 2 : runs[0].metrics.space_dim;
  const bool spatial = space_dim == 3;
  const std::string pos = PositionWord(space_dim);
  md << "| controller | " << pos << " RMS [mm] | " << pos << " max [mm] | " << pos << " RMS after 1 s [mm] | X RMS [mm] | Y RMS [mm] | "
     << (spatial ? "Z RMS [mm] | " : "")
     << "sync RMS [mrad] | settling to 1 mm [s] | energy [N^2 m^2 s] | chattering [N m/s] | peak tau [N m] | "
        "final W norm |\n";
  md << "| --- | --- | --- | --- | --- | --- | " << (spatial ? "--- | " : "") << "--- | --- | --- | --- | --- | --- |\n";
  for (const ControllerRun& r : runs) {
    const TrackingMetrics& m = r.metrics;
    md << "| " << r.name << (r.status == SimStatus::kOk ? "" : " (stopped: " + std::string(SimStatusName(r.status)) + ")")
       << " | " << Mm(m.planar.rms) << " | " << Mm(m.planar.max) << " | " << Mm(m.planar_after.rms) << " | "
       << Mm(m.task[0].rms) << " | "
       << Mm(m.task[1].rms) << " | " << (spatial ? Mm(m.task[2].rms) + " | " : "") << Num(1e3 * m.sync_rms, "%.3f") << " | "
       << (m.settling_time >= 0 ? Num(m.settling_time, "%.3f") : std::string("never")) << " | "
       << Num(m.control_energy) << " | " << Num(m.chattering_index) << " | " << Num(m.peak_torque) << " | "
       << (m.final_W_norm >= 0 ? Num(m.final_W_norm) : std::string("-")) << " |\n";
  }
  md << "\n## What the numbers show\n\n";
  std::map<std::string, const ControllerRun*> by;
  for (const ControllerRun& r : runs) by[r.name] = &r;
  const ControllerRun* best = nullptr;
  for (const ControllerRun& r : runs) {
    if (r.status == SimStatus::kOk && (!best || r.metrics.planar.rms < best->metrics.planar.rms)) best = &r;
  }
  if (best) md << "- Lowest RMS " << pos << " error: **" << best->name << "** (" << Mm(best->metrics.planar.rms) << " mm).\n";
  if (by.count("fassmc")) {
    const ControllerRun& f = *by["fassmc"];
    for (const std::string other : {"smc", "sync_smc", "smc_bl", "computed_torque"}) {
      if (!by.count(other)) continue;
      const ControllerRun& o = *by[other];
      const double ratio = f.metrics.planar.rms / o.metrics.planar.rms;
      const double late = f.metrics.planar_after.rms / o.metrics.planar_after.rms;
      auto verdict = [](double r) {
        if (r < 0.5) return Num(1 / r, "%.1f") + " times smaller";
        if (r > 2) return Num(r, "%.1f") + " times larger";
        return r < 1 ? "smaller by " + Num(100 * (1 - r), "%.0f") + " %" : "larger by " + Num(100 * (r - 1), "%.0f") + " %";
      };
      md << "- fassmc against " << other << ": RMS " << pos << " error " << Mm(f.metrics.planar.rms) << " mm vs "
         << Mm(o.metrics.planar.rms) << " mm (fassmc's is " << verdict(ratio) << "); after 1 s " << Mm(f.metrics.planar_after.rms)
         << " mm vs " << Mm(o.metrics.planar_after.rms) << " mm (" << verdict(late) << "); sync error "
         << Num(1e3 * f.metrics.sync_rms, "%.3f") << " vs " << Num(1e3 * o.metrics.sync_rms, "%.3f") << " mrad.\n";
    }
    bool beats_paper = true;
    for (const std::string other : {"smc", "sync_smc"}) {
      if (by.count(other)) beats_paper = beats_paper && f.metrics.planar.rms < by[other]->metrics.planar.rms;
    }
    md << "- The paper's claim (FASSMC tracks better than SMC and synchronized SMC) "
       << (beats_paper ? "holds" : "does **not** hold") << " here with these reasoned, untuned gains.\n";
    if (by.count("smc")) {
      const double cs = by["smc"]->metrics.chattering_index, cf = f.metrics.chattering_index;
      const double ratio = cs / std::max(cf, 1e-12);
      md << "- Chattering (total variation of the torque per second): smc " << Num(cs) << " N m/s, fassmc "
         << Num(cf) << " N m/s, a factor " << Num(ratio, "%.1f") << ". "
         << (ratio > 3 ? "FASSMC removes the chattering of the sign term, as the paper describes."
                       : "The difference the paper describes does **not** show here.")
         << "\n";
    }
  }
  md << "\nGains are the scenario file's (their reasoning is in each controller's `note`) unless a gain set "
        "was given with --gains.\n";
  return md.str();
}

template <class Mech>
int RunAll(const Scenario& sc, const std::vector<ControllerSetup>& controllers, const CompareArgs& args,
           OutputDir* dir) {
  const auto start = std::chrono::steady_clock::now();
  const std::string& out = dir->path();
  nlohmann::json metrics;
  const std::vector<ControllerRun> runs = RunControllers<Mech>(sc, controllers, out, args.out, args.figures, args.quiet,
                                                               args.threads, &metrics["controllers"]);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  AddRunInfo(sc.robot.type, IntegratorName(sc.sim.integrator), wall, &metrics);
  WriteFileAtomic(out + "/metrics.json", metrics.dump(2) + "\n");
  Scenario resolved = sc;
  resolved.controllers.clear();
  for (const ControllerSetup& c : controllers) resolved.controllers.push_back(c.controller);
  resolved.has_controller = false;
  WriteFileAtomic(out + "/config.json", ScenarioToJson(resolved).dump(2) + "\n");
  const std::string summary = Summary(sc, runs);
  WriteFileAtomic(out + "/summary.md", summary);
  dir->Commit();
  int status = 0;
  bool interrupted = false;
  for (const auto& r : runs) {
    status = r.status == SimStatus::kOk ? status : 1;
    interrupted = interrupted || r.status == SimStatus::kInterrupted;
  }
  if (!args.quiet) {
    std::printf("\n%s\nwrote %s/{metrics.json,summary.md,config.json}, one log per controller%s (%.2f s)\n",
                summary.c_str(), args.out.c_str(), args.figures ? " and the figures" : "", wall);
  }
  if (interrupted) {
    std::cerr << "fassmc compare: interrupted; " << args.out << " holds the runs up to that point\n";
    return 130;
  }
  if (status) std::cerr << "fassmc compare: some runs stopped early; their logs are kept up to that point\n";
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
  if (!args.quiet) {
    std::printf("fassmc compare: %zu controllers on %s (%s, %.3g s)\n", controllers.size(), sc.file.c_str(),
                IntegratorName(sc.sim.integrator), sc.sim.duration);
  }
  sc.sim.stop = InterruptFlag();
  std::vector<FlagPath> inputs{{"--config", args.config}, {"--robot", args.robot}, {"--trajectory", args.trajectory}};
  for (const std::string& g : args.gains) inputs.push_back({"--gains", g});
  OutputDir dir({"--out", args.out}, inputs);
  int status = 0;
  DispatchMechanism(sc.robot.type, [&](auto tag) {
    status = RunAll<typename decltype(tag)::template Of<double>>(sc, controllers, args, &dir);
  });
  return status;
}

}  // namespace fassmc
