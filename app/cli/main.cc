// The fassmc command line (docs/commands/README.md). CLI11 lives in this one
// file (it is slow to compile); every subcommand's work is in its own file
// (app/commands/commands.h). This is the only place that catches
// everything: bad input exits 2 with one line.
#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "app/commands/commands.h"
#include "app/jobs/interrupt.h"
#include "common/parallel.h"
#include "common/version.h"
#include "io/config_error.h"
#include "io/config_file.h"

namespace fassmc {
namespace {

const char* const kRobotHelp =
    "robot JSON (a bare robot object or a scenario file) in place of the config's robot: the controller's "
    "model and the base of the plant; same mechanism and number of joints";
const char* const kTrajectoryHelp =
    "trajectory JSON (a bare trajectory object, or an object with a `trajectory` key and an optional "
    "`duration` [s]) in place of the scenario's trajectory";
const char* const kThreadsHelp = "run at most this many simulations (or solver threads) at once; 0: every core";
const char* const kQuietHelp = "print nothing but errors";

// The flags several commands share, each declared here once.
void AddOut(CLI::App* c, std::string* out, const std::string& help, bool required = true) {
  CLI::Option* o = c->add_option("--out", *out, help);
  if (required) o->required();
}
void AddRobot(CLI::App* c, std::string* robot, const std::string& help = kRobotHelp) {
  c->add_option("--robot", *robot, help);
}
void AddThreads(CLI::App* c, int* threads, const std::string& help = kThreadsHelp) {
  c->add_option("--threads", *threads, help)->check(CLI::Range(0, kMaxThreads))->capture_default_str();
}
void AddQuiet(CLI::App* c, bool* quiet, const std::string& help = kQuietHelp) { c->add_flag("--quiet", *quiet, help); }
void AddNoFigures(CLI::App* c, bool* figures, const std::string& help = "skip the gnuplot figures") {
  c->add_flag("--no-figures", [figures](std::int64_t) { *figures = false; }, help);
}
// --config FILE, and --set PATH=VALUE beside it (docs/formats.md,
// "Overrides"): the assignments reach the readers once the line is parsed.
struct ConfigFlags {
  const std::string* config = nullptr;
  std::vector<std::string> set;
};
ConfigFlags& ParsedConfigFlags() {
  static ConfigFlags flags;  // one subcommand runs per process
  return flags;
}
void AddConfig(CLI::App* c, std::string* config, const std::string& help, bool required = true) {
  CLI::Option* o = c->add_option("--config", *config, help);
  if (required) o->required();
  auto set = std::make_shared<std::vector<std::string>>();
  c->add_option("--set", *set,
                "PATH=VALUE: change one field of --config (plant.m_p=0.5, trajectory.type=circle, "
                "tuning.scenarios[1].sim.duration=4; VALUE is JSON or a string; null restores the default); "
                "repeatable");
  c->parse_complete_callback([config, set] { ParsedConfigFlags() = {config, *set}; });
}
// A run's scenario overridden from the command line: robot, trajectory,
// integrator, duration.
void AddRunOverrides(CLI::App* c, std::string* robot, std::string* trajectory, std::string* integrator,
                     double* duration) {
  AddRobot(c, robot);
  c->add_option("--trajectory", *trajectory, kTrajectoryHelp);
  c->add_option("--integrator", *integrator, "override sim.integrator: rk4 or cvode");
  c->add_option("--duration", *duration, "override sim.duration [s]");
}

// One subcommand: its part of the command line and what runs it once parsed.
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// Declares a subcommand whose flags fill an Args (owned by the runner).
template <class Args>
Command Declare(CLI::App* app, const std::string& name, const std::string& help, int (*run)(const Args&),
                const std::function<void(CLI::App*, Args*)>& flags) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app->add_subcommand(name, help);
  flags(c, args.get());
  return {c, [args, run] { return run(*args); }};
}

Command AddSimulate(CLI::App* app) {
  return Declare<SimulateArgs>(
      app, "simulate",
      "Run one closed-loop simulation of a scenario; writes DIR/log.csv, DIR/metrics.json, "
      "DIR/config.json and the figures DIR/xy.{png,svg}, DIR/errors.{png,svg}",
      RunSimulate, [](CLI::App* c, SimulateArgs* a) {
        AddConfig(c, &a->config, "scenario JSON (robot, plant, trajectory, sim, controller)");
        AddOut(c, &a->out, "output directory (created if missing)");
        c->add_option("--controller", a->controller,
                      "the controller to run, by name, when the scenario lists several (`controllers`)");
        c->add_option("--gains", a->gains, "run the controller of this gain set (written by fassmc tune)");
        AddRunOverrides(c, &a->robot, &a->trajectory, &a->integrator, &a->duration);
        AddNoFigures(c, &a->figures);
        AddQuiet(c, &a->quiet);
      });
}

Command AddCompare(CLI::App* app) {
  return Declare<CompareArgs>(
      app, "compare",
      "Run every controller of a scenario on the same plant and trajectory; writes DIR/<controller>/log.csv, "
      "DIR/metrics.json, DIR/summary.md and the figures (path, joint errors, X and Y errors, torque)",
      RunCompare, [](CLI::App* c, CompareArgs* a) {
        AddConfig(c, &a->config, "scenario JSON with a `controllers` object");
        AddOut(c, &a->out, "output directory (created if missing)");
        c->add_option("--controllers", a->controllers, "comma-separated subset, e.g. smc,fassmc");
        c->add_option("--gains", a->gains, "gain sets (fassmc tune) replacing the scenario's controllers of their type");
        AddRunOverrides(c, &a->robot, &a->trajectory, &a->integrator, &a->duration);
        AddNoFigures(c, &a->figures);
        AddQuiet(c, &a->quiet);
        AddThreads(c, &a->threads);
      });
}

Command AddTune(CLI::App* app) {
  return Declare<TuneArgs>(
      app, "tune",
      "Tune a controller's gains and fuzzy centres with NLopt on the closed-loop cost (exact gradients by "
      "automatic differentiation where the algorithm uses them); writes a JSON gain set. Ctrl-C stops the "
      "search and still writes the best gains so far",
      RunTune, [](CLI::App* c, TuneArgs* a) {
        AddConfig(c, &a->config, "tuning JSON: a scenario, `controller` and `tuning`");
        AddOut(c, &a->out, "the gain set to write (JSON)");
        AddRobot(c, &a->robot);
        c->add_option("--resume", a->resume,
                      "continue a stopped or killed search from its checkpoint (OUT.checkpoint.json, written every "
                      "few evaluations): the recorded evaluations are replayed, then the search goes on")
            ->check(CLI::ExistingFile);
        c->add_option("--progress", a->progress,
                      "write one JSON line per evaluation to this file (evaluation, cost, best_cost, elapsed_s, "
                      "replayed), flushed as it goes");
        AddQuiet(c, &a->quiet, "no progress line");
        AddThreads(c, &a->threads);
      });
}

Command AddGradcheck(CLI::App* app) {
  return Declare<GradcheckArgs>(
      app, "gradcheck",
      "Compare, for every tunable, the tuning cost's gradient (tuning.gradient: adjoint by default) "
      "with forward-mode automatic differentiation and central differences, each timed on one thread",
      RunGradcheck, [](CLI::App* c, GradcheckArgs* a) {
        AddConfig(c, &a->config, "tuning JSON");
        AddOut(c, &a->out, "also write the table as JSON", /*required=*/false);
        AddRobot(c, &a->robot);
      });
}

Command AddValidate(CLI::App* app) {
  return Declare<ValidateArgs>(
      app, "validate",
      "Every gain set on every validation scenario with CVODE, plus a seeded Monte Carlo over the plant; "
      "writes DIR/metrics.json, DIR/summary.md and per-scenario logs and figures",
      RunValidate, [](CLI::App* c, ValidateArgs* a) {
        AddConfig(c, &a->config, "validation JSON: a scenario and `validation`");
        c->add_option("--gains", a->gains, "gain sets written by fassmc tune")->required();
        AddOut(c, &a->out, "output directory");
        AddRobot(c, &a->robot);
        AddNoFigures(c, &a->figures, "skip the figures");
        AddQuiet(c, &a->quiet);
        AddThreads(c, &a->threads);
      });
}

Command AddStudy(CLI::App* app) {
  return Declare<StudyArgs>(
      app, "study",
      "Pareto fronts of every controller of a study file: each tuned at every weight of a log-spaced grid "
      "(multistarts, the best kept) under each budget, each tuned gain set validated; writes DIR/front.json, "
      "DIR/summary.md, DIR/fronts.{png,svg}, DIR/scaling.json and DIR/gains/<controller>/<point>.json. Under "
      "mpirun, the jobs are spread over the ranks. Ctrl-C keeps every finished job (continue with --resume)",
      RunStudy, [](CLI::App* c, StudyArgs* a) {
        AddConfig(c, &a->config, "study JSON: a tuning file without `controller`, plus `study`");
        AddOut(c, &a->out, "the study folder (new or empty; with --resume, the stopped study's)");
        AddRobot(c, &a->robot);
        c->add_flag("--resume", a->resume, "continue the study in --out: finished jobs are kept, the rest run");
        c->add_option("--shard", a->shard,
                      "K/N: run only the K-th of N shares of the points (job arrays); assemble with fassmc merge");
        c->add_option("--calibration", a->calibration,
                      "reuse this calibration.json (what one evaluation of each controller costs) instead of "
                      "measuring it; every shard of a study needs the same one")
            ->check(CLI::ExistingFile);
        AddThreads(c, &a->threads, "local workers, one job each (not under mpirun); 0: every core");
        AddNoFigures(c, &a->figures, "skip fronts.{png,svg}");
        AddQuiet(c, &a->quiet);
      });
}

Command AddMerge(CLI::App* app) {
  return Declare<MergeArgs>(
      app, "merge",
      "Assemble the shards of a study (fassmc study --shard K/N) into one study folder, with the front.json "
      "one run of the whole study writes",
      RunMerge, [](CLI::App* c, MergeArgs* a) {
        c->add_option("shards", a->shards, "the shards' study folders")->required();
        AddOut(c, &a->out, "the merged study folder (new or empty)");
        AddNoFigures(c, &a->figures, "skip fronts.{png,svg}");
        AddQuiet(c, &a->quiet);
      });
}

Command AddDynamics(CLI::App* app) {
  return Declare<DynamicsArgs>(
      app, "dynamics",
      "Batch inverse dynamics: tau = M_a theta'' + C_a theta' + G_a + F_a for every row of a CSV "
      "with columns theta1..n, dtheta1..n, ddtheta1..n; writes tau1..n",
      RunDynamics, [](CLI::App* c, DynamicsArgs* a) {
        c->add_option("--robot", a->robot, "robot JSON: a bare robot object or a scenario file")->required();
        c->add_option("--in", a->in, "input CSV with a header row")->required();
        AddOut(c, &a->out, "output CSV (default: standard output)", /*required=*/false);
      });
}

Command AddIdentify(CLI::App* app) {
  return Declare<IdentifyArgs>(
      app, "identify",
      "Identify the robot's dynamic parameters (m1, r1, I1, m2, r2, I2, m_p, I_p, b_v, f_c) from a recorded log "
      "with Ceres; reports which the log determines, their standard errors and the fit; writes ID.json and "
      "optionally the identified robot",
      RunIdentify, [](CLI::App* c, IdentifyArgs* a) {
        c->add_option("--robot", a->robot, "robot JSON (bare robot or scenario): the geometry and the initial guess")
            ->required();
        c->add_option("--log", a->log, "CSV log with t, theta1..n, dtheta1..n, tau1..n [, ddtheta1..n]")->required();
        AddConfig(c, &a->config,
                  "identification JSON (method, free, bounds, prior_std, loss, filter, log, output_error); "
                  "default: every parameter free, equation error",
                  /*required=*/false);
        c->add_option("--validate", a->validate, "a second log whose torques the identified robot must predict");
        AddOut(c, &a->out, "the identification result (JSON)");
        c->add_option("--out-robot", a->out_robot,
                      "write the identified robot (a robot object for --robot of simulate, tune, validate, dynamics)");
        AddNoFigures(c, &a->figures, "skip the torque figure (BASE.torques.{png,svg} beside ID.json)");
        AddQuiet(c, &a->quiet);
        c->add_option("--threads", a->threads, "solver threads; 0: every core (default: the config's `threads`)")
            ->check(CLI::Range(0, kMaxThreads));
      });
}

Command AddExcite(CLI::App* app) {
  return Declare<ExciteArgs>(
      app, "excite",
      "Design an excitation trajectory for identification: a task-space sum of sines inside the workspace, away "
      "from singularities, minimizing the condition number of the identification problem (NLopt)",
      RunExcite, [](CLI::App* c, ExciteArgs* a) {
        c->add_option("--robot", a->robot, "robot JSON (bare robot or scenario)")->required();
        AddOut(c, &a->out, "the trajectory (JSON with `trajectory` and `duration`, for simulate --trajectory)");
        identification::ExcitationOptions& o = a->options;
        c->add_option("--harmonics", o.harmonics, "number of harmonics")->capture_default_str();
        c->add_option("--base-frequency", o.base_frequency_hz, "fundamental frequency [Hz]")->capture_default_str();
        c->add_option("--duration", o.duration, "length of the recording it is for [s]")->capture_default_str();
        c->add_option("--max-evaluations", o.max_evaluations, "search budget")->capture_default_str();
        c->add_option("--seed", o.seed, "seed of the random start")->capture_default_str();
        AddQuiet(c, &a->quiet);
      });
}

Command AddExportFuzzy(CLI::App* app) {
  return Declare<ExportFuzzyArgs>(
      app, "export-fuzzy",
      "Write a FASSMC fuzzy system snapshot (fuzzy_final.json or fuzzy_t<time>.json of simulate, compare or "
      "validate) as a Takagi-Sugeno system for MATLAB/Octave (.fis) or fuzzylite (.fll)",
      RunExportFuzzy, [](CLI::App* c, ExportFuzzyArgs* a) {
        c->add_option("--in", a->in, "the snapshot JSON")->required();
        AddOut(c, &a->out, "F.fis or F.fll (the extension chooses the format)");
        AddQuiet(c, &a->quiet);
      });
}

Command AddFuzzyEval(CLI::App* app) {
  return Declare<FuzzyEvalArgs>(
      app, "fuzzy-eval",
      "Evaluate a .fis or .fll fuzzy system with fassmc's own fuzzy system: one row of outputs u1..un per row of "
      "inputs s1..sn",
      RunFuzzyEval, [](CLI::App* c, FuzzyEvalArgs* a) {
        c->add_option("--fis", a->fis, "F.fis or F.fll (Takagi-Sugeno, as export-fuzzy writes)")->required();
        c->add_option("--in", a->in, "CSV with a header row and columns s1..sn")->required();
        AddOut(c, &a->out, "CSV u1..un (default: standard output)", /*required=*/false);
        AddQuiet(c, &a->quiet);
      });
}

Command AddSchema(CLI::App* app) {
  return Declare<SchemaArgs>(
      app, "schema",
      "Print the JSON Schema (draft 2020-12) of a file kind fassmc reads or writes, for editors and "
      "validators (--list names them)",
      RunSchema, [](CLI::App* c, SchemaArgs* a) {
        CLI::Option* list = c->add_flag("--list", a->list, "print the file kinds, one per line");
        c->add_option("name", a->name, "the file kind")->excludes(list);
        AddOut(c, &a->out, "write it to this file instead of standard output", /*required=*/false);
      });
}

// Empty when `word` names a subcommand, else the message that says which exist.
std::string UnknownSubcommand(const std::vector<Command>& commands, const std::string& word) {
  std::string names;
  for (const Command& c : commands) {
    if (c.app->get_name() == word) return "";
    names += (names.empty() ? "" : ", ") + c.app->get_name();
  }
  return "unknown subcommand \"" + word + "\" (expected one of: " + names + ")";
}

// Runs the parsed subcommand: bad input (ConfigError, std::invalid_argument)
// exits 2, any other failure 1, each with one line.
int RunParsed(const std::vector<Command>& commands) {
  // From here a signal stops the command's work, which then writes what it has.
  const InterruptScope interrupt;
  try {
    const ConfigFlags& config = ParsedConfigFlags();
    if (config.config) {
      if (config.config->empty() && !config.set.empty()) throw ConfigError("--set: needs --config");
      SetConfigAssignments(*config.config, config.set);
    }
    for (const Command& c : commands) {
      if (*c.app) return c.run();
    }
  } catch (const std::invalid_argument& e) {  // ConfigError among them
    std::cerr << "fassmc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fassmc: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace fassmc

int main(int argc, char** argv) {
  using namespace fassmc;
  // Ceres logs through glog; what its lines say (a solver's termination),
  // fassmc reports itself, so --quiet stays quiet.
  FLAGS_minloglevel = google::GLOG_FATAL;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"fassmc: design, tune and validate controllers of parallel manipulators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion) + " (" + kGitCommit + ")");
  const std::vector<Command> commands = {
      AddSimulate(&app), AddCompare(&app),  AddTune(&app),     AddGradcheck(&app),   AddValidate(&app),
      AddStudy(&app),    AddMerge(&app),    AddDynamics(&app), AddIdentify(&app),    AddExcite(&app),
      AddExportFuzzy(&app), AddFuzzyEval(&app), AddSchema(&app)};
  // A first word that names no subcommand is a mistyped one.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string unknown = UnknownSubcommand(commands, argv[1]);
    if (!unknown.empty()) {
      std::cerr << "fassmc: " << unknown << "\n";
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
  return RunParsed(commands);
}
