// Running several controllers on one scenario, as compare and validate do:
// the runs (in parallel), one log per controller, and the figures of the
// paper's Figures 3-7 over all of them.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "controllers/controller_factory.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "models/registry.h"

namespace fassmc {

struct ControllerRun {
  std::string name;
  TrackingMetrics metrics;
  SimStatus status;
  std::string message;
  double wall;
};

// What the position error of P is called: planar for the planar robots, in
// space (x, y, z) for a spatial one such as the Delta.
inline const char* PositionWord(int space_dim) { return space_dim == 3 ? "position" : "planar"; }

inline std::string Mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", 1e3 * v);
  return b;
}
inline std::string Num(double v, const char* fmt = "%.3g") {
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// Runs every controller on `sc` (on at most `threads` threads, <= 0: every
// core; a run is a pure function of its inputs), each on its own model (ControllerSetup) and all on the scenario's
// plant, writes OUT/<controller>/log.csv and, with `figures`, the figures
// into OUT; metrics of each go to (*metrics)[name], with the model's source.
// Messages call OUT `shown` (OUT is a staging folder). ConfigError when the
// scenario's reference is out of reach of a model.
template <class Mech>
std::vector<ControllerRun> RunControllers(const Scenario& sc, const std::vector<ControllerSetup>& controllers,
                                          const std::string& out, const std::string& shown, bool figures, bool quiet,
                                          int threads, nlohmann::json* metrics) {
  constexpr int kN = Mech::kNumActive;
  using Model = ActiveJointModel<Mech>;
  const Model plant(MakePlantParams(sc.robot, sc.plant));
  std::vector<Model> models;
  models.reserve(controllers.size());
  for (const ControllerSetup& c : controllers) {
    models.emplace_back(c.model);
    ReferenceSamples<Mech> ref;
    std::string why;
    if (CalcReferences(models.back(), sc.trajectory, sc.sim, &ref, &why) != SimStatus::kOk) {
      const std::string of = c.model_source == kScenarioRobot ? "" : " (the model of " + c.model_source + ")";
      throw ConfigError(sc.TrajectorySource() + ": " + why + of);
    }
  }
  // Each run streams its log (and figure data) as it goes; nothing is held.
  const std::string plot_dir = out + "/.plot";
  for (const ControllerSetup& c : controllers) MakeDirectories(out + "/" + c.name);
  if (figures) MakeDirectories(plot_dir);
  std::vector<SimStatus> status(controllers.size());
  std::vector<std::string> messages(controllers.size());
  std::vector<TrackingMetrics> tracked(controllers.size());
  std::vector<double> walls(controllers.size());
  ParallelFor(static_cast<int>(controllers.size()), threads, [&](int i) {
    auto controller = MakeController<Mech>(controllers[i].controller, models[i]);
    const RunFileOptions files_opt = ScenarioRunFiles(sc, out + "/" + controllers[i].name,
                                                      figures ? plot_dir + "/" + controllers[i].name + ".dat" : "");
    RunFiles<Mech> files(files_opt, *controller);
    SimOptions sim = sc.sim;
    sim.keep_samples = false;
    const auto t0 = std::chrono::steady_clock::now();
    const SimResult<Mech> result = Simulate<Mech>(plant, sc.plant, models[i], controller.get(), sc.trajectory, sim,
                                            [&](const SimSample<Mech>& s) { files.Add(s); });
    walls[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    tracked[i] = files.Finish();
    status[i] = result.status;
    messages[i] = result.message;
  });
  std::vector<ControllerRun> runs;
  for (size_t i = 0; i < controllers.size(); ++i) {
    const double wall = walls[i];
    const std::string& name = controllers[i].name;
    const bool ok = status[i] == SimStatus::kOk;
    ControllerRun r{name, tracked[i], status[i], messages[i], wall};
    nlohmann::json m = MetricsToJson(r.metrics);
    m["status"] = SimStatusName(status[i]);
    if (!ok) m["message"] = messages[i];
    m["wall_time_s"] = wall;
    m["model"] = controllers[i].model_source;
    (*metrics)[name] = m;
    if (!quiet) {
      std::printf("  %-16s %s RMS %7.3f mm  max %7.3f mm  chattering %9.3g N m/s  (%.0f ms)%s\n", name.c_str(),
                  PositionWord(r.metrics.space_dim),
                  1e3 * r.metrics.planar.rms, 1e3 * r.metrics.planar.max, r.metrics.chattering_index, 1e3 * wall,
                  ok ? "" : ("  STOPPED: " + messages[i]).c_str());
    }
    if (!ok) {
      // An error, so also under --quiet: which run, and when and why (the
      // message says when); its log is kept.
      std::fprintf(stderr, "fassmc: %s/%s: the run stopped: %s\n", shown.c_str(), name.c_str(), messages[i].c_str());
    }
    runs.push_back(r);
  }
  if (figures) {
    // The figures over every run, from their figure data (io/figures.h).
    std::vector<FigureRun> plotted;
    for (const ControllerRun& r : runs) plotted.push_back({r.name, plot_dir + "/" + r.name + ".dat"});
    const FigureScale scale = ScaleFigures(plotted, runs.front().metrics.after_time);
    std::string error;
    if (!RenderFigures(RunFigures(plotted, scale, kN, Mech::kSpaceDim, out), &error)) {
      std::cerr << "fassmc: warning: " << error << "\n";
    }
    std::filesystem::remove_all(plot_dir);
  }
  return runs;
}

}  // namespace fassmc
