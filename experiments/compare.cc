// fassmc compare: every controller of a scenario on the same plant,
// trajectory and integrator; per-controller logs, one metrics file, a summary
// table that says what the numbers show, and figures like the paper's 3-7.
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <future>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.h"
#include "common/version.h"
#include "controllers/controller_factory.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/scenario.h"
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

struct Run {
  std::string name;
  TrackingMetrics metrics;
  SimStatus status;
  std::string message;
  double wall;
};

const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};

// One figure over every controller: `series` is the gnuplot `using`
// expression into the plot data files (see PlotData).
FigureSpec Figure(const std::string& dir, const std::string& base, const std::string& title,
                  const std::string& xlabel, const std::string& ylabel, const std::vector<Run>& runs,
                  const std::string& series, const std::string& extra, bool square) {
  std::string body = "set grid\nset key outside right top noenhanced\n";
  if (square) body += "set size ratio -1\n";
  body += "set title '" + title + "' noenhanced\nset xlabel '" + xlabel + "' noenhanced\nset ylabel '" + ylabel +
          "' noenhanced\nplot ";
  for (size_t i = 0; i < runs.size(); ++i) {
    body += std::string(i ? ", " : "") + GnuplotQuote(dir + "/.plot/" + runs[i].name + ".dat") + " using " + series +
            " with lines lw 1.5 lc rgb '" + kColours[i % 6] + "' title '" + runs[i].name + "'";
  }
  return {body + extra + "\n", dir + "/" + base, 900, 600};
}

// The columns the figures need, 7 significant digits, space separated:
// t, x, y, x_d, y_d, x - x_d [mm], y - y_d [mm], tau1, then e_i [mrad].
template <class Mech>
std::string PlotData(const SimResult<Mech>& run) {
  std::string out;
  char buf[64];
  for (const auto& s : run.samples) {
    const double v[] = {s.t, s.X[0], s.X[1], s.X_d[0], s.X_d[1], 1e3 * (s.X[0] - s.X_d[0]), 1e3 * (s.X[1] - s.X_d[1]), s.tau[0]};
    for (double x : v) {
      std::snprintf(buf, sizeof buf, "%.7g ", x);
      out += buf;
    }
    for (int i = 0; i < Mech::kNumActive; ++i) {
      std::snprintf(buf, sizeof buf, "%.7g ", 1e3 * (s.theta[i] - s.theta_d[i]));
      out += buf;
    }
    out += "\n";
  }
  return out;
}

std::string Mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", 1e3 * v);
  return b;
}
std::string Num(double v, const char* fmt = "%.3g") {
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// The summary table and what it shows, in words computed from the numbers.
std::string Summary(const Scenario& sc, const std::vector<Run>& runs) {
  std::ostringstream md;
  md << "# Controller comparison\n\n" << sc.description << "\n\n";
  md << "Plant: masses x" << sc.plant.mass_scale << ", inertias x" << sc.plant.inertia_scale
     << "; integrator " << IntegratorName(sc.sim.integrator) << ", " << sc.sim.control_rate_hz
     << " Hz zero-order hold, " << sc.sim.duration << " s.\n\n";
  md << "| controller | planar RMS [mm] | planar max [mm] | planar RMS after 1 s [mm] | X RMS [mm] | Y RMS [mm] | "
        "sync RMS [mrad] | settling to 1 mm [s] | energy [N^2 m^2 s] | chattering [N m/s] | peak tau [N m] | "
        "final W norm |\n";
  md << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const Run& r : runs) {
    const TrackingMetrics& m = r.metrics;
    md << "| " << r.name << (r.status == SimStatus::kOk ? "" : " (stopped: " + std::string(SimStatusName(r.status)) + ")")
       << " | " << Mm(m.planar.rms) << " | " << Mm(m.planar.max) << " | " << Mm(m.planar_after.rms) << " | "
       << Mm(m.task[0].rms) << " | "
       << Mm(m.task[1].rms) << " | " << Num(1e3 * m.sync_rms, "%.3f") << " | "
       << (m.settling_time >= 0 ? Num(m.settling_time, "%.3f") : std::string("never")) << " | "
       << Num(m.control_energy) << " | " << Num(m.chattering_index) << " | " << Num(m.peak_torque) << " | "
       << (m.final_W_norm >= 0 ? Num(m.final_W_norm) : std::string("-")) << " |\n";
  }
  md << "\n## What the numbers show\n\n";
  std::map<std::string, const Run*> by;
  for (const Run& r : runs) by[r.name] = &r;
  const Run* best = nullptr;
  for (const Run& r : runs) {
    if (r.status == SimStatus::kOk && (!best || r.metrics.planar.rms < best->metrics.planar.rms)) best = &r;
  }
  if (best) md << "- Lowest RMS planar error: **" << best->name << "** (" << Mm(best->metrics.planar.rms) << " mm).\n";
  if (by.count("fassmc")) {
    const Run& f = *by["fassmc"];
    for (const std::string other : {"smc", "sync_smc", "smc_bl", "computed_torque"}) {
      if (!by.count(other)) continue;
      const Run& o = *by[other];
      const double ratio = f.metrics.planar.rms / o.metrics.planar.rms;
      const double late = f.metrics.planar_after.rms / o.metrics.planar_after.rms;
      auto verdict = [](double r) {
        if (r < 0.5) return Num(1 / r, "%.1f") + " times smaller";
        if (r > 2) return Num(r, "%.1f") + " times larger";
        return r < 1 ? "smaller by " + Num(100 * (1 - r), "%.0f") + " %" : "larger by " + Num(100 * (r - 1), "%.0f") + " %";
      };
      md << "- fassmc against " << other << ": RMS planar error " << Mm(f.metrics.planar.rms) << " mm vs "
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
  md << "\nGains and their reasoning are in the scenario file (`note` of each controller); no controller was "
        "tuned for this table.\n";
  return md.str();
}

template <class Mech>
int RunAll(const Scenario& sc, const std::vector<ControllerOptions>& controllers, const CompareArgs& args) {
  constexpr int kN = Mech::kNumActive;
  using Model = ActiveJointModel<Mech>;
  const Model model(sc.robot);
  const Model plant(MakePlantParams(sc.robot, sc.plant));
  {
    ReferenceSamples<Mech> ref;
    std::string why;
    if (CalcReferences(model, sc.trajectory, sc.sim, &ref, &why) != SimStatus::kOk) throw ConfigError(sc.file + ": " + why);
  }
  MakeDirectories(args.out);

  // Every controller in its own task (a run is a pure function of its inputs).
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::future<std::pair<SimResult<Mech>, double>>> jobs;
  for (const ControllerOptions& c : controllers) {
    jobs.push_back(std::async(std::launch::async, [&, c] {
      auto controller = MakeController<Mech>(c, model);
      const auto t0 = std::chrono::steady_clock::now();
      SimResult<Mech> r = Simulate(plant, sc.plant, model, controller.get(), sc.trajectory, sc.sim);
      return std::make_pair(std::move(r), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }));
  }
  std::vector<Run> runs;
  std::vector<SimResult<Mech>> results;
  nlohmann::json metrics;
  int status = 0;
  for (size_t i = 0; i < controllers.size(); ++i) {
    auto [result, wall] = jobs[i].get();
    const std::string& name = controllers[i].type;
    MakeDirectories(args.out + "/" + name);
    WriteFileAtomic(args.out + "/" + name + "/log.csv", FormatLog(result, sc.plant.noise.active()));
    Run r{name, CalcTrackingMetrics(result), result.status, result.message, wall};
    nlohmann::json m = MetricsToJson(r.metrics);
    m["status"] = SimStatusName(result.status);
    if (!result.ok()) m["message"] = result.message;
    m["wall_time_s"] = wall;
    metrics["controllers"][name] = m;
    if (!args.quiet) {
      std::printf("  %-16s planar RMS %7.3f mm  max %7.3f mm  chattering %9.3g N m/s  (%.0f ms)%s\n", name.c_str(),
                  1e3 * r.metrics.planar.rms, 1e3 * r.metrics.planar.max, r.metrics.chattering_index, 1e3 * wall,
                  result.ok() ? "" : ("  STOPPED: " + result.message).c_str());
    }
    if (!result.ok()) status = 1;
    runs.push_back(r);
    results.push_back(std::move(result));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  AddRunInfo(sc.robot.type, IntegratorName(sc.sim.integrator), wall, &metrics);
  WriteFileAtomic(args.out + "/metrics.json", metrics.dump(2) + "\n");
  Scenario resolved = sc;
  resolved.controllers = controllers;
  resolved.has_controller = false;
  WriteFileAtomic(args.out + "/config.json", ScenarioToJson(resolved).dump(2) + "\n");
  const std::string summary = Summary(sc, runs);
  WriteFileAtomic(args.out + "/summary.md", summary);

  if (args.figures) {
    std::string error;
    const std::string plot_dir = args.out + "/.plot";
    MakeDirectories(plot_dir);
    for (size_t i = 0; i < runs.size(); ++i) WriteFileAtomic(plot_dir + "/" + runs[i].name + ".dat", PlotData(results[i]));
    const std::string desired = ", " + GnuplotQuote(plot_dir + "/" + runs[0].name + ".dat") +
                                " using 4:5 with lines dt 2 lw 1.5 lc rgb '#000000' title 'desired'";
    std::vector<FigureSpec> figs;
    figs.push_back(Figure(args.out, "xy", "Platform path", "x [m]", "y [m]", runs, "2:3", desired, true));
    figs.back().width = 800;
    figs.back().height = 700;
    for (int j = 0; j < kN; ++j) {
      figs.push_back(Figure(args.out, "joint" + std::to_string(j + 1) + "_error",
                            "Tracking error of active joint " + std::to_string(j + 1), "t [s]", "theta - theta_d [mrad]",
                            runs, "1:" + std::to_string(9 + j), "", false));
    }
    figs.push_back(Figure(args.out, "x_error", "Tracking error in X", "t [s]", "x - x_d [mm]", runs, "1:6", "", false));
    figs.push_back(Figure(args.out, "y_error", "Tracking error in Y", "t [s]", "y - y_d [mm]", runs, "1:7", "", false));
    figs.push_back(Figure(args.out, "torque1", "Torque of active joint 1 (chattering)", "t [s]", "tau1 [N m]", runs, "1:8", "", false));
    if (!RenderFigures(figs, &error)) std::cerr << "fassmc compare: warning: " << error << "\n";
    std::filesystem::remove_all(plot_dir);
  }
  if (!args.quiet) {
    std::printf("\n%s\nwrote %s/{metrics.json,summary.md,config.json}, one log per controller%s (%.2f s)\n",
                summary.c_str(), args.out.c_str(), args.figures ? " and the figures" : "", wall);
  }
  if (status) std::cerr << "fassmc compare: some runs stopped early; their logs are kept up to that point\n";
  return status;
}

}  // namespace

int RunCompare(const CompareArgs& args) {
  Scenario sc = ReadScenario(args.config);
  ApplyRunOverrides(args.integrator, args.duration, &sc);
  const std::vector<ControllerOptions> controllers = Select(sc, args.controllers);
  if (!args.quiet) {
    std::printf("fassmc compare: %zu controllers on %s (%s, %.3g s)\n", controllers.size(), sc.file.c_str(),
                IntegratorName(sc.sim.integrator), sc.sim.duration);
  }
  int status = 0;
  DispatchMechanism(sc.robot.type, [&](auto tag) {
    status = RunAll<typename decltype(tag)::template Of<double>>(sc, controllers, args);
  });
  return status;
}

}  // namespace fassmc
