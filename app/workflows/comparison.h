// Running several controllers on one scenario, as compare and validate do:
// the runs (in parallel), one log per controller, and the figures of the
// paper's Figures 3-7 over all of them.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "app/jobs/progress.h"
#include "common/parallel.h"
#include "common/stopwatch.h"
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
  SimStatus status = SimStatus::kOk;
  std::string message;
  double wall = 0.0;  // [s]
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

// A summary table: one row per controller, one column per metric, and the
// leader of every column, the row with the lowest value among those ranked
// (docs/comparison.md, "The summary"). Table and leaders come from the same
// columns, so no metric is printed without its leader.
class SummaryTable {
 public:
  // `rows`: each row's label as printed (a controller's name, with its marks);
  // `names`: the name a leader line gives it.
  SummaryTable(std::vector<std::string> rows, std::vector<std::string> names)
      : rows_(std::move(rows)), names_(std::move(names)) {}
  // One column: its heading, each row's cell as printed, and the value each
  // row is ranked by (NaN: not ranked, as a run that stopped or "never");
  // `highest`: the largest value leads (a hypervolume), not the lowest.
  void Add(const std::string& heading, std::vector<std::string> cells, std::vector<double> ranked,
           bool highest = false);
  // A column of counts, printed and never ranked: no leader line.
  void AddCount(const std::string& heading, std::vector<std::string> cells);
  // The markdown table, its first column headed `first`.
  std::string Markdown(const std::string& first) const;
  // A blank line, a lead-in, then one line per ranked column: "- Lowest
  // HEADING: **name** (cell)." ("Highest" for a column that the largest
  // value leads; "none" when no row is ranked).
  std::string Leaders() const;
  // The leader's row of column `k` (-1: none).
  int Leader(size_t k) const;

 private:
  struct Column {
    std::string heading;
    std::vector<std::string> cells;
    std::vector<double> ranked;  // empty: a count, not ranked
    bool highest = false;
  };
  std::vector<std::string> rows_, names_;
  std::vector<Column> columns_;
};

// The value a row is ranked by: v when `ok`, NaN (not ranked) otherwise.
double RankedIf(bool ok, double v);

// Adds the column `heading` over `items` to `table`: each item's cell
// text(of(item)), ranked where ranked(item, value) holds (`highest`: the
// largest value leads).
template <class Item, class Of, class Text, class Ranked>
void AddColumn(SummaryTable* table, const std::vector<Item>& items, const std::string& heading, Of&& of, Text&& text,
               Ranked&& ranked, bool highest = false) {
  std::vector<std::string> cells;
  std::vector<double> values;
  for (const Item& item : items) {
    const double v = of(item);
    cells.push_back(text(v));
    values.push_back(RankedIf(ranked(item, v), v));
  }
  table->Add(heading, std::move(cells), std::move(values), highest);
}

// A column of one metric of the runs, ranked among those that finished
// (with `only_given`, where it is >= 0: a settling time or a weight norm there is).
template <class Of, class Text>
void AddMetricColumn(SummaryTable* table, const std::vector<ControllerRun>& runs, const std::string& heading, Of&& of,
                     Text&& text, bool only_given = false) {
  AddColumn(table, runs, heading, [&](const ControllerRun& r) { return of(r.metrics); }, text,
            [&](const ControllerRun& r, double v) { return r.status == SimStatus::kOk && (!only_given || v >= 0); });
}

// A table of the runs, one row each (a run that stopped marked with
// `stopped(run)`), opening with the position error's columns every summary
// has: RMS, max and RMS after 1 s.
template <class Stopped>
SummaryTable RunsTable(const std::vector<ControllerRun>& runs, const std::string& pos, Stopped&& stopped) {
  std::vector<std::string> rows, names;
  for (const ControllerRun& r : runs) {
    rows.push_back(r.name + (r.status == SimStatus::kOk ? "" : stopped(r)));
    names.push_back(r.name);
  }
  SummaryTable table(rows, names);
  using M = const TrackingMetrics&;
  AddMetricColumn(&table, runs, pos + " RMS [mm]", [](M m) { return m.planar.rms; }, Mm);
  AddMetricColumn(&table, runs, pos + " max [mm]", [](M m) { return m.planar.max; }, Mm);
  AddMetricColumn(&table, runs, pos + " RMS after 1 s [mm]", [](M m) { return m.planar_after.rms; }, Mm);
  return table;
}

// A settling time as the tables print it: seconds, or "never".
inline std::string SettlingText(double t) { return t >= 0 ? Num(t, "%.3f") : std::string("never"); }

// The per-controller files of a run in OUT (docs/comparison.md, "Outputs").
RunFileOptions ControllerFiles(const Scenario& sc, const std::string& out, const std::string& name, bool figures);

// The entry of one run in metrics.json: its metrics, status, wall time and model.
ControllerRunRecord MakeRunRecord(const ControllerRun& r, const std::string& model_source);

// Tells the user how one run went: its line of numbers and, when it stopped,
// an error naming the run (also under --quiet; its log is kept).
void ReportRun(const ControllerRun& r, const std::string& shown, const Reporter& reporter);

// The models the controllers compute with, one per controller (their
// ControllerSetup's); ConfigError when the scenario's reference is out of
// reach of one.
template <class Mech>
std::vector<ActiveJointModel<Mech>> ControllerModels(const Scenario& sc, const std::vector<ControllerSetup>& controllers) {
  std::vector<ActiveJointModel<Mech>> models;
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
  return models;
}

// A closed-loop run of `controller` on the scenario's plant that streams the
// files `files` names as the samples come (nothing of the run is held): its
// metrics, how it ended and its wall time.
template <class Mech>
ControllerRun StreamedRun(const std::string& name, const Scenario& sc, const ActiveJointModel<Mech>& plant,
                          const ActiveJointModel<Mech>& model, Controller<Mech>* controller, const RunFileOptions& files) {
  RunFiles<Mech> streamed(files, *controller);
  SimOptions sim = sc.sim;
  sim.keep_samples = false;
  const Stopwatch watch;
  const SimResult<Mech> result = Simulate<Mech>(plant, sc.plant, model, controller, sc.trajectory, sim,
                                                [&](const SimSample<Mech>& s) { streamed.Add(s); });
  const double wall = watch.Seconds();
  return ControllerRun{name, streamed.Finish(), result.status, result.message, wall};
}

// One controller's run on the scenario's plant, streaming its log (and
// figure data) into OUT as it goes; nothing is held.
template <class Mech>
ControllerRun RunController(const Scenario& sc, const ActiveJointModel<Mech>& plant, const ControllerSetup& setup,
                            const ActiveJointModel<Mech>& model, const std::string& out, bool figures) {
  auto controller = MakeController<Mech>(setup.controller, model);
  return StreamedRun<Mech>(setup.name, sc, plant, model, controller.get(), ControllerFiles(sc, out, setup.name, figures));
}

// The comparison's figures (the paper's Figures 3-7) over every run, from
// the figure data in OUT/.plot, which goes afterwards; a figure that cannot
// be drawn is a warning.
template <class Mech>
void WriteComparisonFigures(const std::string& out, const std::vector<ControllerRun>& runs, const Reporter& reporter) {
  const std::string plot_dir = out + "/.plot";
  std::vector<FigureRun> plotted;
  for (const ControllerRun& r : runs) plotted.push_back({r.name, plot_dir + "/" + r.name + ".dat"});
  const FigureScale scale = ScaleFigures(plotted, runs.front().metrics.after_time);
  std::string error;
  if (!RenderFigures(RunFigures(plotted, scale, Mech::kNumActive, runs.front().metrics.space_dim, out), &error)) {
    reporter.Warning("%s", error.c_str());
  }
  std::filesystem::remove_all(plot_dir);
}

// Runs every controller on `sc` (on at most `threads` threads, <= 0: every
// core; a run is a pure function of its inputs), each on its own model (ControllerSetup) and all on the scenario's
// plant, writes OUT/<controller>/log.csv and, with `figures`, the figures
// into OUT; the record of each goes to (*records)[name], with the model's source.
// Messages call OUT `shown` (OUT is a staging folder). ConfigError when the
// scenario's reference is out of reach of a model.
template <class Mech>
std::vector<ControllerRun> RunControllers(const Scenario& sc, const std::vector<ControllerSetup>& controllers,
                                          const std::string& out, const std::string& shown, bool figures,
                                          const Reporter& reporter, int threads,
                                          std::map<std::string, ControllerRunRecord>* records) {
  const ActiveJointModel<Mech> plant(MakePlantParams(sc.robot, sc.plant));
  const std::vector<ActiveJointModel<Mech>> models = ControllerModels<Mech>(sc, controllers);
  for (const ControllerSetup& c : controllers) MakeDirectories(out + "/" + c.name);
  if (figures) MakeDirectories(out + "/.plot");
  std::vector<ControllerRun> runs(controllers.size());
  ParallelFor(static_cast<int>(controllers.size()), threads, [&](int i) {
    runs[i] = RunController<Mech>(sc, plant, controllers[i], models[i], out, figures);
  });
  for (size_t i = 0; i < controllers.size(); ++i) {
    (*records)[runs[i].name] = MakeRunRecord(runs[i], controllers[i].model_source);
    ReportRun(runs[i], shown, reporter);
  }
  if (figures) WriteComparisonFigures<Mech>(out, runs, reporter);
  return runs;
}

}  // namespace fassmc
