// fassmc simulate: one closed-loop run of a scenario; writes the log, the
// recording (what sensors would record), the metrics, the resolved scenario
// and two figures.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "app/commands/commands.h"
#include "common/version.h"
#include "controllers/controller_factory.h"
#include "app/jobs/interrupt.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "models/registry.h"

namespace fassmc {
namespace {

// Gnuplot commands for the path over the desired one, and the errors against time.
template <class Mech>
void DrawFigures(const std::string& dir, const std::string& shown, const std::string& controller, bool quiet) {
  constexpr int kN = Mech::kNumActive;
  constexpr int kNX = Mech::kNumTask;
  const std::string log = GnuplotQuote(dir + "/log.csv");
  const int col_x = 2 + 3 * kN, col_y = col_x + 1;
  const int col_xd = col_x + kNX, col_yd = col_xd + 1;
  const int col_thd = col_xd + kNX;
  std::string xy = "set datafile separator ','\nset grid\nset size ratio -1\n"
                   "set title 'Platform path' noenhanced\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
                   "set key top right box opaque noenhanced\n"
                   "plot " + log + " skip 1 using " + std::to_string(col_x) + ":" + std::to_string(col_y) +
                   " with lines lw 2 lc rgb '#d62728' title '" + controller + "', " + log + " skip 1 using " +
                   std::to_string(col_xd) + ":" + std::to_string(col_yd) +
                   " with lines dt 2 lw 1.5 lc rgb '#000000' title 'desired'\n";
  std::string err = "set datafile separator ','\nset grid\nset multiplot layout 2,1\n"
                    "set key outside right top noenhanced\nset xlabel 't [s]'\n"
                    "set title 'Joint errors' noenhanced\nset ylabel 'theta - theta_d [mrad]' noenhanced\nplot ";
  for (int i = 0; i < kN; ++i) {
    const int c = 2 + i, cd = col_thd + i;
    err += std::string(i ? ", " : "") + log + " skip 1 using 1:(1000*($" + std::to_string(c) + "-$" +
           std::to_string(cd) + ")) with lines lw 1.5 title 'joint " + std::to_string(i + 1) + "'";
  }
  err += "\nset title 'Task errors' noenhanced\nset ylabel 'error [mm]' noenhanced\nplot ";
  err += log + " skip 1 using 1:(1000*($" + std::to_string(col_x) + "-$" + std::to_string(col_xd) +
         ")) with lines lw 1.5 title 'x - x_d', " + log + " skip 1 using 1:(1000*($" + std::to_string(col_y) +
         "-$" + std::to_string(col_yd) + ")) with lines lw 1.5 title 'y - y_d'\nunset multiplot\n";
  std::string why;
  if (!RenderFigures({{xy, dir + "/xy", 800, 700}, {err, dir + "/errors", 900, 700}}, &why)) {
    std::cerr << "fassmc simulate: warning: " << why << "\n";
  } else if (!quiet) {
    std::cout << "  figures: " << shown << "/xy.{png,svg}, " << shown << "/errors.{png,svg}\n";
  }
}

template <class Mech>
int Run(const Scenario& sc, const ControllerSetup& setup, const SimulateArgs& args, OutputDir* dir) {
  using Model = ActiveJointModel<Mech>;
  const Model model(setup.model);                                // the controller's model
  const Model plant(MakePlantParams(sc.robot, sc.plant));        // the true robot
  auto controller = MakeController<Mech>(sc.controller, model);

  // Unreachable or singular references are bad input, found before running.
  {
    ReferenceSamples<Mech> ref;
    std::string why;
    if (CalcReferences(model, sc.trajectory, sc.sim, &ref, &why) != SimStatus::kOk) {
      throw ConfigError(sc.TrajectorySource() + ": " + why);
    }
  }

  const std::string& out = dir->path();
  // The files are written as the run goes (RunFiles): nothing of it is held.
  RunFileOptions files_opt;
  files_opt.log = out + "/log.csv";
  files_opt.with_measurements = sc.plant.noise.active();
  files_opt.with_payload = !sc.plant.payload_events.empty();
  files_opt.recording = out + "/recording.csv";
  files_opt.recording_options = sc.recording;
  files_opt.control_rate_hz = sc.sim.control_rate_hz;
  files_opt.fuzzy_dir = out;
  files_opt.fuzzy_snapshots = sc.sim.fuzzy_snapshots;
  RunFiles<Mech> files(files_opt, *controller);
  SimOptions sim = sc.sim;
  sim.keep_samples = false;
  const auto start = std::chrono::steady_clock::now();
  const SimResult<Mech> run = Simulate<Mech>(plant, sc.plant, model, controller.get(), sc.trajectory, sim,
                                       [&](const SimSample<Mech>& s) { files.Add(s); });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (run.status == SimStatus::kUnreachable) throw ConfigError(sc.TrajectorySource() + ": " + run.message);
  const TrackingMetrics m = files.Finish();
  if (sc.recording.format == RecordingFormat::kRobot) {
    // The identify config's `log` section that reads it.
    WriteFileAtomic(out + "/recording_format.json",
                    nlohmann::json{{"log", RobotRecordingLogSection(sc.recording, Mech::kNumActive)}}.dump(2) + "\n");
  }
  nlohmann::json metrics = MetricsToJson(m);
  metrics["status"] = SimStatusName(run.status);
  if (!run.ok()) metrics["message"] = run.message;
  metrics["controller"] = sc.controller.name();
  metrics["model"] = setup.model_source;
  AddRunInfo(sc.robot.type, IntegratorName(sc.sim.integrator), wall, &metrics);
  WriteFileAtomic(out + "/metrics.json", metrics.dump(2) + "\n");
  WriteFileAtomic(out + "/config.json", ScenarioToJson(sc).dump(2) + "\n");

  if (!args.quiet) {
    std::printf("fassmc simulate: %s, %s, %s: %.3f s simulated (%d samples) in %.1f ms\n",
                sc.robot.type.c_str(), sc.controller.name(), IntegratorName(sc.sim.integrator),
                m.duration, m.num_samples, 1e3 * wall);
    std::printf("  planar error: RMS %.4g mm, max %.4g mm\n", 1e3 * m.planar.rms, 1e3 * m.planar.max);
    for (size_t i = 0; i < m.joint.size(); ++i) {
      std::printf("  %s error: RMS %.4g mrad, max %.4g mrad\n", m.joint_names[i].c_str(),
                  1e3 * m.joint[i].rms, 1e3 * m.joint[i].max);
    }
    std::printf("  wrote %s/log.csv, %s/recording.csv, %s/metrics.json, %s/config.json\n", args.out.c_str(),
                args.out.c_str(), args.out.c_str(), args.out.c_str());
  }
  if (args.figures && m.num_samples > 0) DrawFigures<Mech>(out, args.out, sc.controller.name(), args.quiet);
  dir->Commit();
  if (run.status == SimStatus::kInterrupted) {
    std::cerr << "fassmc simulate: " << run.message << "; the log up to that point is in " << args.out << "/log.csv\n";
    return 130;
  }
  if (!run.ok()) {
    std::cerr << "fassmc simulate: the run stopped (" << SimStatusName(run.status) << "): " << run.message
              << "; the log up to that point is in " << args.out << "/log.csv\n";
    return 1;
  }
  return 0;
}

}  // namespace

int RunSimulate(const SimulateArgs& args) {
  Scenario sc = ReadScenario(args.config, args.robot);
  if (!args.trajectory.empty()) ApplyTrajectoryFile(args.trajectory, args.duration != 0, &sc);
  ApplyRunOverrides(args.integrator, args.duration, &sc);
  GainSet gains;
  if (!args.gains.empty()) {
    if (!args.controller.empty()) throw ConfigError("--gains: give either --gains or --controller");
    gains = ReadGainSet(args.gains, sc);
    sc.controller = gains.controller;
    sc.has_controller = true;
  } else if (!args.controller.empty()) {
    sc.controller = sc.Find(args.controller);
    sc.has_controller = true;
  } else if (!sc.has_controller) {
    std::string names;
    for (const auto& c : sc.controllers) names += (names.empty() ? "" : ", ") + std::string(c.name());
    throw ConfigError(args.config + ": the scenario has several controllers; choose one with --controller (" + names + ")");
  }
  const ControllerSetup setup = MakeControllerSetup(sc, sc.controller, args.gains.empty() ? nullptr : &gains);
  sc.sim.stop = InterruptFlag();
  OutputDir dir({"--out", args.out}, {{"--config", args.config}, {"--robot", args.robot}, {"--gains", args.gains},
                                      {"--trajectory", args.trajectory}});
  int status = 0;
  DispatchMechanism(sc.robot.type, [&](auto tag) {
    status = Run<typename decltype(tag)::template Of<double>>(sc, setup, args, &dir);
  });
  return status;
}

}  // namespace fassmc
