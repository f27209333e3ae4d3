// The subcommands of the fassmc CLI, one file each; main.cc parses the
// command line (CLI11) and calls these. Each returns the exit status: 0 done,
// 1 the run failed numerically (the message says why, outputs so far are
// kept), and throws ConfigError for bad input (main turns it into status 2).
#pragma once

#include <string>
#include <vector>

#include "identification/excitation.h"

namespace fassmc {

struct SimulateArgs {
  std::string config;
  std::string out;
  std::string controller;      // a name from the scenario's `controllers`
  std::string gains;           // a gain set whose controller is run instead
  std::string robot;           // --robot: replaces the scenario's robot
  std::string trajectory;      // --trajectory: replaces the scenario's trajectory
  std::string integrator;      // overrides sim.integrator when set
  double duration = 0.0;       // overrides sim.duration when > 0
  bool figures = true;
  bool quiet = false;
};
int RunSimulate(const SimulateArgs& args);

struct CompareArgs {
  std::string config;
  std::string out;
  std::string controllers;     // comma-separated filter; empty: all in the scenario
  std::vector<std::string> gains;  // gain sets replacing the scenario's controllers of their type
  int threads = 0;             // at most this many runs at once; 0: every core
  std::string robot;
  std::string trajectory;
  std::string integrator;
  double duration = 0.0;
  bool figures = true;
  bool quiet = false;
};
int RunCompare(const CompareArgs& args);

struct TuneArgs {
  std::string config;
  std::string out;
  int threads = 0;             // at most this many runs at once; 0: every core
  std::string robot;           // --robot: replaces the tuning file's robot
  std::string resume;          // a checkpoint to continue from
  std::string progress;        // one JSON line per evaluation; empty: none
  bool quiet = false;
};
// Exit 130 when interrupted (the gain file holds the best gains so far; the
// checkpoint OUT.checkpoint.json continues it with --resume).
int RunTune(const TuneArgs& args);

// gradcheck runs on one thread, so that its timings compare.
struct GradcheckArgs {
  std::string config;
  std::string robot;
  std::string out;             // empty: print only
};
int RunGradcheck(const GradcheckArgs& args);

struct ValidateArgs {
  std::string config;
  int threads = 0;
  std::vector<std::string> gains;
  std::string robot;
  std::string out;
  bool figures = true;
  bool quiet = false;
};
int RunValidate(const ValidateArgs& args);

struct StudyArgs {
  std::string config;
  std::string robot;
  std::string out;             // the study folder
  std::string shard;           // "K/N": the K-th share of the points; empty: all
  std::string calibration;     // a calibration.json to reuse; empty: measured (when a budget is in seconds)
  bool resume = false;         // continue the study in `out` from its records
  int threads = 0;             // local workers (not under mpirun); 0: every core
  bool figures = true;
  bool quiet = false;
};
// Exit 130 when interrupted (the folder keeps every finished job; --resume continues).
int RunStudy(const StudyArgs& args);

struct MergeArgs {
  std::vector<std::string> shards;  // study folders of one study file, one per shard
  std::string out;
  bool figures = true;
  bool quiet = false;
};
// Exit 1 when points are still missing (front.json lists them).
int RunMerge(const MergeArgs& args);

struct DynamicsArgs {
  std::string robot;
  std::string in;
  std::string out;             // empty: standard output
};
int RunDynamics(const DynamicsArgs& args);

struct IdentifyArgs {
  std::string robot;           // known geometry and the initial guess
  int threads = -1;            // -1: the config's `threads`; 0: every core
  std::string log;
  std::string config;          // empty: every dynamic parameter free, equation error
  std::string validate;        // a second log to predict; empty: none
  std::string out;             // ID.json
  std::string out_robot;       // the identified robot; empty: not written
  bool figures = true;
  bool quiet = false;
};
int RunIdentify(const IdentifyArgs& args);

struct ExciteArgs {
  std::string robot;
  std::string out;             // TRAJ.json
  identification::ExcitationOptions options;  // the flags set some of its fields
  bool quiet = false;
};
int RunExcite(const ExciteArgs& args);

struct ExportFuzzyArgs {
  std::string in;              // a snapshot JSON (fuzzy_final.json, fuzzy_t<time>.json)
  std::string out;             // F.fis or F.fll
  bool quiet = false;
};
int RunExportFuzzy(const ExportFuzzyArgs& args);

struct FuzzyEvalArgs {
  std::string fis;             // F.fis or F.fll
  std::string in;              // CSV with columns s1..sn
  std::string out;             // CSV u1..un; empty: standard output
  bool quiet = false;
};
int RunFuzzyEval(const FuzzyEvalArgs& args);

struct SchemaArgs {
  std::string name;            // a file kind of SchemaNames() (io/schema.h)
  bool list = false;           // --list: print the kinds instead
  std::string out;             // empty: standard output
};
int RunSchema(const SchemaArgs& args);

}  // namespace fassmc
