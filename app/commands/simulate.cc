// fassmc simulate: one closed-loop run of a scenario; writes the log, the
// recording (what sensors would record), the metrics, the resolved scenario
// and the figures (docs/commands/simulate.md).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/commands/commands.h"
#include "app/jobs/interrupt.h"
#include "app/jobs/progress.h"
#include "app/workflows/comparison.h"
#include "controllers/controller_factory.h"
#include "io/figures.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/run_record.h"
#include "io/scenario.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "models/registry.h"

namespace fassmc {
namespace {

// Unreachable or singular references are bad input, found before running.
template <class Mech>
void CheckReferences(const ActiveJointModel<Mech>& model, const Scenario& sc) {
  ReferenceSamples<Mech> ref;
  std::string why;
  if (CalcReferences(model, sc.trajectory, sc.sim, &ref, &why) != SimStatus::kOk) {
    throw ConfigError(sc.TrajectorySource() + ": " + why);
  }
}

// The recording starts where the run does: off the reference by
// sim.initial_offset (the paper's 1 cm unless the scenario says otherwise,
// docs/model.md#the-papers-scenario), so a log for identification carries
// that transient. Said whenever the offset is not zero.
template <class Mech>
void NoteInitialOffset(const Scenario& sc, const Reporter& reporter) {
  const std::vector<double>& offset = sc.sim.initial_offset;
  const std::vector<std::string> names = TaskNamesOf(sc.robot);
  bool zero = true;
  std::string values;
  for (size_t j = 0; j < offset.size(); ++j) {
    zero = zero && offset[j] == 0.0;
    char b[64];
    std::snprintf(b, sizeof b, "%s%s %g", j ? ", " : "", names[j].c_str(), offset[j]);
    values += b;
  }
  if (zero) return;
  reporter.Note("the run and recording.csv start at rest off the reference by sim.initial_offset = (%s) "
                "[m, rad]; set sim.initial_offset to 0 for a recording that starts on it",
                values.c_str());
}

// What the run streams into `out` as it goes (RunFiles): nothing of it is
// held. The recording is simulate's own.
RunFileOptions StreamedFiles(const Scenario& sc, const std::string& out, bool figures) {
  RunFileOptions files = ScenarioRunFiles(sc, out, figures ? out + "/.plot/" + sc.controller.name() + ".dat" : "");
  files.recording = out + "/recording.csv";
  files.recording_options = sc.recording;
  return files;
}

// After the run: metrics.json, config.json and, for a logger's recording,
// the identify config's `log` section that reads it.
void WriteResults(const Scenario& sc, const ControllerSetup& setup, SimStatus status, const std::string& message,
                  const TrackingMetrics& m, double wall, int num_joints, const std::string& out) {
  if (sc.recording.format == RecordingFormat::kRobot) {
    WriteFileAtomic(out + "/recording_format.json",
                    WriteFields(MakeRecordingFormat(sc.recording, num_joints)).dump(2) + "\n");
  }
  SimulateMetrics metrics;
  metrics.outcome = MakeRunOutcome(m, status);
  if (status != SimStatus::kOk) metrics.message = message;
  metrics.controller = sc.controller.name();
  metrics.model = setup.model_source;
  metrics.run = MakeRunInfo(sc.robot.type, IntegratorName(sc.sim.integrator), wall);
  WriteFileAtomic(out + "/metrics.json", WriteFields(metrics).dump(2) + "\n");
  WriteFileAtomic(out + "/config.json", ScenarioToJson(sc).dump(2) + "\n");
}

void ReportRun(const Scenario& sc, const TrackingMetrics& m, double wall, const std::string& shown,
               const Reporter& reporter) {
  reporter.Result("%s, %s, %s: %.3f s simulated (%d samples) in %.1f ms", sc.robot.type.c_str(), sc.controller.name(),
                  IntegratorName(sc.sim.integrator), m.duration, m.num_samples, 1e3 * wall);
  reporter.Text("  planar error: RMS %.4g mm, max %.4g mm", 1e3 * m.planar.rms, 1e3 * m.planar.max);
  for (size_t i = 0; i < m.joint.size(); ++i) {
    reporter.Text("  %s error: RMS %.4g mrad, max %.4g mrad", m.joint_names[i].c_str(), 1e3 * m.joint[i].rms,
                  1e3 * m.joint[i].max);
  }
  const char* d = shown.c_str();
  reporter.Text("  wrote %s/log.csv, %s/recording.csv, %s/metrics.json, %s/config.json", d, d, d, d);
}

// The figures of the run (io/figures.h), from its figure data.
void DrawFigures(const Scenario& sc, const TrackingMetrics& m, int num_joints, int space_dim, const std::string& out,
                 const std::string& shown, const Reporter& reporter) {
  const std::vector<FigureRun> runs{{sc.controller.name(), out + "/.plot/" + sc.controller.name() + ".dat"}};
  const std::vector<FigureSpec> figs =
      RunFigures(runs, ScaleFigures(runs, m.after_time), num_joints, space_dim, out);
  std::string why;
  if (!RenderFigures(figs, &why)) {
    reporter.Warning("%s", why.c_str());
  } else {
    std::string names;
    for (const FigureSpec& f : figs) names += (names.empty() ? "" : ",") + std::filesystem::path(f.base).filename().string();
    reporter.Text("  figures: %s/{%s}.{png,svg}", shown.c_str(), names.c_str());
  }
}

// 130 interrupted, 1 stopped numerically (the log up to there is kept), else 0.
int ExitStatus(SimStatus status, const std::string& message, const std::string& shown, const Reporter& reporter) {
  if (status == SimStatus::kInterrupted) {
    reporter.Error("%s; the log up to that point is in %s/log.csv", message.c_str(), shown.c_str());
    return 130;
  }
  if (status != SimStatus::kOk) {
    reporter.Error("the run stopped (%s): %s; the log up to that point is in %s/log.csv", SimStatusName(status),
                   message.c_str(), shown.c_str());
    return 1;
  }
  return 0;
}

template <class Mech>
int Run(const Scenario& sc, const ControllerSetup& setup, const SimulateArgs& args, OutputDir* dir) {
  using Model = ActiveJointModel<Mech>;
  Reporter reporter("simulate", args.quiet);
  const Model model(setup.model);                          // the controller's model
  const Model plant(MakePlantParams(sc.robot, sc.plant));  // the true robot
  auto controller = MakeController<Mech>(sc.controller, model);
  CheckReferences(model, sc);
  NoteInitialOffset<Mech>(sc, reporter);

  const std::string& out = dir->path();
  if (args.figures) MakeDirectories(out + "/.plot");
  const ControllerRun run = StreamedRun<Mech>(setup.name, sc, plant, model, controller.get(),
                                             StreamedFiles(sc, out, args.figures));
  if (run.status == SimStatus::kUnreachable) throw ConfigError(sc.TrajectorySource() + ": " + run.message);
  const TrackingMetrics& m = run.metrics;
  const double wall = run.wall;
  WriteResults(sc, setup, run.status, run.message, m, wall, Mech::kNumActive, out);

  ReportRun(sc, m, wall, args.out, reporter);
  if (args.figures && m.num_samples > 0) {
    DrawFigures(sc, m, Mech::kNumActive, m.space_dim, out, args.out, reporter);
  }
  std::filesystem::remove_all(out + "/.plot");  // the figure data is not part of the set
  dir->Commit();
  return ExitStatus(run.status, run.message, args.out, reporter);
}

// The controller to run: a gain set's, one of the scenario's by name, or its only one.
void ChooseController(const SimulateArgs& args, Scenario* sc, GainSet* gains) {
  if (!args.gains.empty()) {
    if (!args.controller.empty()) throw ConfigError("--gains: give either --gains or --controller");
    *gains = ReadGainSet(args.gains, *sc);
    sc->controller = gains->controller;
    sc->has_controller = true;
  } else if (!args.controller.empty()) {
    sc->controller = sc->Find(args.controller);
    sc->has_controller = true;
  } else if (!sc->has_controller) {
    std::string names;
    for (const auto& c : sc->controllers) names += (names.empty() ? "" : ", ") + std::string(c.name());
    throw ConfigError(args.config + ": the scenario has several controllers; choose one with --controller (" + names +
                      ")");
  }
}

}  // namespace

int RunSimulate(const SimulateArgs& args) {
  Scenario sc = ReadScenario(args.config, args.robot);
  if (!args.trajectory.empty()) ApplyTrajectoryFile(args.trajectory, args.duration != 0, &sc);
  ApplyRunOverrides(args.integrator, args.duration, &sc);
  GainSet gains;
  ChooseController(args, &sc, &gains);
  const ControllerSetup setup = MakeControllerSetup(sc, sc.controller, args.gains.empty() ? nullptr : &gains);
  sc.sim.stop = InterruptFlag();
  OutputDir dir({"--out", args.out}, {{"--config", args.config}, {"--robot", args.robot}, {"--gains", args.gains},
                                      {"--trajectory", args.trajectory}});
  int status = 0;
  DispatchRobot(sc.robot, [&](auto tag) {
    status = Run<typename decltype(tag)::template Of<double>>(sc, setup, args, &dir);
  });
  return status;
}

}  // namespace fassmc
