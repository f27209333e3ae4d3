// The fassmc command line. CLI11 lives in this one file (it is slow to
// compile); every subcommand's work is in its own file (commands.h). This is
// the only place that catches everything: bad input exits 2 with one line.
#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <iostream>
#include <stdexcept>

#include "app/commands/commands.h"
#include "common/parallel.h"
#include "common/version.h"
#include "app/jobs/interrupt.h"
#include "io/json_archive.h"
#include "models/registry.h"

int main(int argc, char** argv) {
  using namespace fassmc;
  // Ceres logs through glog; what its lines say (a solver's termination),
  // fassmc reports itself, so --quiet stays quiet.
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"fassmc: design, tune and validate controllers of parallel manipulators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion) + " (" + kGitCommit + ")");
  const std::string kRobotHelp =
      "robot JSON (a bare robot object or a scenario file) in place of the config's robot: the controller's "
      "model and the base of the plant; same mechanism and number of joints";
  const std::string kTrajectoryHelp =
      "trajectory JSON (a bare trajectory object, or an object with a `trajectory` key and an optional "
      "`duration` [s]) in place of the scenario's trajectory";

  const std::string kThreadsHelp = "run at most this many simulations (or solver threads) at once; 0: every core";
  SimulateArgs sim;
  CLI::App* simulate = app.add_subcommand(
      "simulate",
      "Run one closed-loop simulation of a scenario; writes DIR/log.csv, DIR/metrics.json, "
      "DIR/config.json and the figures DIR/xy.{png,svg}, DIR/errors.{png,svg}");
  simulate->add_option("--config", sim.config, "scenario JSON (robot, plant, trajectory, sim, controller)")
      ->required();
  simulate->add_option("--out", sim.out, "output directory (created if missing)")->required();
  simulate->add_option("--controller", sim.controller,
                       "the controller to run, by name, when the scenario lists several (`controllers`)");
  simulate->add_option("--gains", sim.gains, "run the controller of this gain set (written by fassmc tune)");
  simulate->add_option("--robot", sim.robot, kRobotHelp);
  simulate->add_option("--trajectory", sim.trajectory, kTrajectoryHelp);
  simulate->add_option("--integrator", sim.integrator, "override sim.integrator: rk4 or cvode");
  simulate->add_option("--duration", sim.duration, "override sim.duration [s]");
  simulate->add_flag("--no-figures", [&](std::int64_t) { sim.figures = false; }, "skip the gnuplot figures");
  simulate->add_flag("--quiet", sim.quiet, "print nothing but errors");

  CompareArgs cmp;
  CLI::App* compare = app.add_subcommand(
      "compare",
      "Run every controller of a scenario on the same plant and trajectory; writes DIR/<controller>/log.csv, "
      "DIR/metrics.json, DIR/summary.md and the figures (path, joint errors, X and Y errors, torque)");
  compare->add_option("--config", cmp.config, "scenario JSON with a `controllers` object")->required();
  compare->add_option("--out", cmp.out, "output directory (created if missing)")->required();
  compare->add_option("--controllers", cmp.controllers, "comma-separated subset, e.g. smc,fassmc");
  compare->add_option("--gains", cmp.gains, "gain sets (fassmc tune) replacing the scenario's controllers of their type");
  compare->add_option("--robot", cmp.robot, kRobotHelp);
  compare->add_option("--trajectory", cmp.trajectory, kTrajectoryHelp);
  compare->add_option("--integrator", cmp.integrator, "override sim.integrator: rk4 or cvode");
  compare->add_option("--duration", cmp.duration, "override sim.duration [s]");
  compare->add_flag("--no-figures", [&](std::int64_t) { cmp.figures = false; }, "skip the gnuplot figures");
  compare->add_flag("--quiet", cmp.quiet, "print nothing but errors");
  compare->add_option("--threads", cmp.threads, kThreadsHelp)->check(CLI::Range(0, kMaxThreads))->capture_default_str();

  TuneArgs tune;
  CLI::App* tune_cmd = app.add_subcommand(
      "tune",
      "Tune a controller's gains and fuzzy centres with NLopt on the closed-loop cost (exact gradients by "
      "automatic differentiation where the algorithm uses them); writes a JSON gain set. Ctrl-C stops the "
      "search and still writes the best gains so far");
  tune_cmd->add_option("--config", tune.config, "tuning JSON: a scenario, `controller` and `tuning`")->required();
  tune_cmd->add_option("--out", tune.out, "the gain set to write (JSON)")->required();
  tune_cmd->add_option("--robot", tune.robot, kRobotHelp);
  tune_cmd->add_option("--resume", tune.resume,
                       "continue a stopped or killed search from its checkpoint (OUT.checkpoint.json, written every "
                       "few evaluations): the recorded evaluations are replayed, then the search goes on")
      ->check(CLI::ExistingFile);
  tune_cmd->add_option("--progress", tune.progress,
                       "write one JSON line per evaluation to this file (evaluation, cost, best_cost, elapsed_s, "
                       "replayed), flushed as it goes");
  tune_cmd->add_flag("--quiet", tune.quiet, "no progress line");
  tune_cmd->add_option("--threads", tune.threads, kThreadsHelp)->check(CLI::Range(0, kMaxThreads))->capture_default_str();

  GradcheckArgs grad;
  CLI::App* grad_cmd = app.add_subcommand(
      "gradcheck", "Compare, for every tunable, the tuning cost's gradient (tuning.gradient: adjoint by default) "
                   "with forward-mode automatic differentiation and central differences, each timed on one thread");
  grad_cmd->add_option("--config", grad.config, "tuning JSON")->required();
  grad_cmd->add_option("--out", grad.out, "also write the table as JSON");
  grad_cmd->add_option("--robot", grad.robot, kRobotHelp);

  ValidateArgs val;
  CLI::App* val_cmd = app.add_subcommand(
      "validate", "Every gain set on every validation scenario with CVODE, plus a seeded Monte Carlo over the plant; "
                  "writes DIR/metrics.json, DIR/summary.md and per-scenario logs and figures");
  val_cmd->add_option("--config", val.config, "validation JSON: a scenario and `validation`")->required();
  val_cmd->add_option("--gains", val.gains, "gain sets written by fassmc tune")->required();
  val_cmd->add_option("--out", val.out, "output directory")->required();
  val_cmd->add_option("--robot", val.robot, kRobotHelp);
  val_cmd->add_flag("--no-figures", [&](std::int64_t) { val.figures = false; }, "skip the figures");
  val_cmd->add_flag("--quiet", val.quiet, "print nothing but errors");
  val_cmd->add_option("--threads", val.threads, kThreadsHelp)->check(CLI::Range(0, kMaxThreads))->capture_default_str();

  StudyArgs study;
  CLI::App* study_cmd = app.add_subcommand(
      "study",
      "Pareto fronts of every controller of a study file: each tuned at every weight of a log-spaced grid "
      "(multistarts, the best kept) under each budget, each tuned gain set validated; writes DIR/front.json, "
      "DIR/summary.md, DIR/fronts.{png,svg}, DIR/scaling.json and DIR/gains/<controller>/<point>.json. Under "
      "mpirun, the jobs are spread over the ranks. Ctrl-C keeps every finished job (continue with --resume)");
  study_cmd->add_option("--config", study.config, "study JSON: a tuning file without `controller`, plus `study`")
      ->required();
  study_cmd->add_option("--out", study.out, "the study folder (new or empty; with --resume, the stopped study's)")
      ->required();
  study_cmd->add_option("--robot", study.robot, kRobotHelp);
  study_cmd->add_flag("--resume", study.resume, "continue the study in --out: finished jobs are kept, the rest run");
  study_cmd->add_option("--shard", study.shard,
                        "K/N: run only the K-th of N shares of the points (job arrays); assemble with fassmc merge");
  study_cmd->add_option("--calibration", study.calibration,
                        "reuse this calibration.json (what one evaluation of each controller costs) instead of "
                        "measuring it; every shard of a study needs the same one")
      ->check(CLI::ExistingFile);
  study_cmd->add_option("--threads", study.threads, "local workers, one job each (not under mpirun); 0: every core")
      ->check(CLI::Range(0, kMaxThreads))
      ->capture_default_str();
  study_cmd->add_flag("--no-figures", [&](std::int64_t) { study.figures = false; }, "skip fronts.{png,svg}");
  study_cmd->add_flag("--quiet", study.quiet, "print nothing but errors");

  MergeArgs merge;
  CLI::App* merge_cmd = app.add_subcommand(
      "merge", "Assemble the shards of a study (fassmc study --shard K/N) into one study folder, with the front.json "
               "one run of the whole study writes");
  merge_cmd->add_option("shards", merge.shards, "the shards' study folders")->required();
  merge_cmd->add_option("--out", merge.out, "the merged study folder (new or empty)")->required();
  merge_cmd->add_flag("--no-figures", [&](std::int64_t) { merge.figures = false; }, "skip fronts.{png,svg}");
  merge_cmd->add_flag("--quiet", merge.quiet, "print nothing but errors");

  DynamicsArgs dyn;
  CLI::App* dynamics = app.add_subcommand(
      "dynamics",
      "Batch inverse dynamics: tau = M_a theta'' + C_a theta' + G_a + F_a for every row of a CSV "
      "with columns theta1..n, dtheta1..n, ddtheta1..n; writes tau1..n");
  dynamics->add_option("--robot", dyn.robot, "robot JSON: a bare robot object or a scenario file")
      ->required();
  dynamics->add_option("--in", dyn.in, "input CSV with a header row")->required();
  dynamics->add_option("--out", dyn.out, "output CSV (default: standard output)");

  IdentifyArgs ident;
  CLI::App* identify = app.add_subcommand(
      "identify",
      "Identify the robot's dynamic parameters (m1, r1, I1, m2, r2, I2, m_p, I_p, b_v, f_c) from a recorded log "
      "with Ceres; reports which the log determines, their standard errors and the fit; writes ID.json and "
      "optionally the identified robot");
  identify->add_option("--robot", ident.robot, "robot JSON (bare robot or scenario): the geometry and the initial guess")
      ->required();
  identify->add_option("--log", ident.log, "CSV log with t, theta1..n, dtheta1..n, tau1..n [, ddtheta1..n]")->required();
  identify->add_option("--config", ident.config,
                       "identification JSON (method, free, bounds, prior_std, loss, filter, log, output_error); "
                       "default: every parameter free, equation error");
  identify->add_option("--validate", ident.validate, "a second log whose torques the identified robot must predict");
  identify->add_option("--out", ident.out, "the identification result (JSON)")->required();
  identify->add_option("--out-robot", ident.out_robot,
                       "write the identified robot (a robot object for --robot of simulate, tune, validate, dynamics)");
  identify->add_flag("--no-figures", [&](std::int64_t) { ident.figures = false; },
                     "skip the torque figure (BASE.torques.{png,svg} beside ID.json)");
  identify->add_flag("--quiet", ident.quiet, "print nothing but errors");
  identify->add_option("--threads", ident.threads, "solver threads; 0: every core (default: the config's `threads`)")
      ->check(CLI::Range(0, kMaxThreads));

  ExciteArgs exc;
  CLI::App* excite = app.add_subcommand(
      "excite",
      "Design an excitation trajectory for identification: a task-space sum of sines inside the workspace, away "
      "from singularities, minimizing the condition number of the identification problem (NLopt)");
  excite->add_option("--robot", exc.robot, "robot JSON (bare robot or scenario)")->required();
  excite->add_option("--out", exc.out, "the trajectory (JSON with `trajectory` and `duration`, for simulate --trajectory)")
      ->required();
  excite->add_option("--harmonics", exc.options.harmonics, "number of harmonics")->capture_default_str();
  excite->add_option("--base-frequency", exc.options.base_frequency_hz, "fundamental frequency [Hz]")->capture_default_str();
  excite->add_option("--duration", exc.options.duration, "length of the recording it is for [s]")->capture_default_str();
  excite->add_option("--max-evaluations", exc.options.max_evaluations, "search budget")->capture_default_str();
  excite->add_option("--seed", exc.options.seed, "seed of the random start")->capture_default_str();
  excite->add_flag("--quiet", exc.quiet, "print nothing but errors");

  ExportFuzzyArgs exf;
  CLI::App* export_fuzzy = app.add_subcommand(
      "export-fuzzy",
      "Write a FASSMC fuzzy system snapshot (fuzzy_final.json or fuzzy_t<time>.json of simulate, compare or "
      "validate) as a Takagi-Sugeno system for MATLAB/Octave (.fis) or fuzzylite (.fll)");
  export_fuzzy->add_option("--in", exf.in, "the snapshot JSON")->required();
  export_fuzzy->add_option("--out", exf.out, "F.fis or F.fll (the extension chooses the format)")->required();
  export_fuzzy->add_flag("--quiet", exf.quiet, "print nothing but errors");

  FuzzyEvalArgs fev;
  CLI::App* fuzzy_eval = app.add_subcommand(
      "fuzzy-eval",
      "Evaluate a .fis or .fll fuzzy system with fassmc's own fuzzy system: one row of outputs u1..un per row of "
      "inputs s1..sn");
  fuzzy_eval->add_option("--fis", fev.fis, "F.fis or F.fll (Takagi-Sugeno, as export-fuzzy writes)")->required();
  fuzzy_eval->add_option("--in", fev.in, "CSV with a header row and columns s1..sn")->required();
  fuzzy_eval->add_option("--out", fev.out, "CSV u1..un (default: standard output)");
  fuzzy_eval->add_flag("--quiet", fev.quiet, "print nothing but errors");

  SchemaArgs sch;
  CLI::App* schema = app.add_subcommand(
      "schema", "Print the JSON Schema (draft 2020-12) of a file kind, for editors and validators: scenario, tuning, "
                "validation, study, identify, robot, gain-set, trajectory or fuzzy-snapshot");
  schema->add_option("name", sch.name, "the file kind")->required();
  schema->add_option("--out", sch.out, "write it to this file instead of standard output");

  // A first word that names no subcommand is a mistyped one.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == argv[1];
    }
    if (!known) {
      std::cerr << "fassmc: unknown subcommand \"" << argv[1] << "\" (expected one of: " << names << ")\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fassmc: " << e.what() << " (see fassmc --help)\n";
    return 2;
  }

  // From here a signal stops the command's work, which then writes what it has.
  const InterruptScope interrupt;
  try {
    if (*simulate) return RunSimulate(sim);
    if (*compare) return RunCompare(cmp);
    if (*tune_cmd) return RunTune(tune);
    if (*grad_cmd) return RunGradcheck(grad);
    if (*val_cmd) return RunValidate(val);
    if (*study_cmd) return RunStudy(study);
    if (*merge_cmd) return RunMerge(merge);
    if (*dynamics) return RunDynamics(dyn);
    if (*identify) return RunIdentify(ident);
    if (*excite) return RunExcite(exc);
    if (*schema) return RunSchema(sch);
    if (*export_fuzzy) return RunExportFuzzy(exf);
    if (*fuzzy_eval) return RunFuzzyEval(fev);
  } catch (const ConfigError& e) {
    std::cerr << "fassmc: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "fassmc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fassmc: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
