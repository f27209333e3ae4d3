// fassmc tune and fassmc gradcheck: a tuning job's search with NLopt, and the
// check of its exact gradient against central differences.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <iostream>
#include <random>

#include "app/commands/commands.h"
#include "common/parallel.h"
#include "common/stopwatch.h"
#include "app/jobs/interrupt.h"
#include "io/files.h"
#include "io/run_output.h"
#include "io/tuning_config.h"
#include "metrics/metrics.h"
#include "app/jobs/cluster_scope.h"
#include "app/jobs/scheduler.h"
#include "app/workflows/tune_run.h"
#include "models/registry.h"
#include "tuning/gradcheck.h"
#include "tuning/problem.h"

namespace fassmc {
namespace {

// Beside the gain set: G.json -> G.checkpoint.json.
std::string CheckpointPath(const std::string& out) {
  const bool json = out.size() > 5 && out.compare(out.size() - 5, 5, ".json") == 0;
  return (json ? out.substr(0, out.size() - 5) : out) + ".checkpoint.json";
}

template <class Tag>
int Tune(const TuningJob& job, const TuneArgs& args) {
  const std::vector<tuning::Tunable> tunables = tuning::MakeTunables(job.base.controller, job.groups, job.bounds);
  const bool gradient = job.search.NeedsGradient();
  if (!args.quiet) {
    const std::string how = gradient ? std::string(EnumName(job.gradient.method)) + " gradients" : "derivative-free";
    std::fprintf(stderr, "fassmc tune: %s, %zu tunables, %zu scenarios, %s (%s), at most %d evaluations / %.0f s\n",
                 job.base.controller.name(), tunables.size(), job.scenarios.size(), job.search.algorithm.c_str(),
                 how.c_str(), job.search.maxeval, job.search.maxtime);
  }
  TuneRunOptions o;
  o.threads = args.threads;
  o.interrupt = InterruptFlag();  // SIGINT / SIGTERM stop the search; the best gains so far are still written
  o.progress = [&](const tuning::SearchProgress& p) {
    if (args.quiet) return;
    const double left_eval = (job.search.maxeval - p.evaluation) / std::max(p.evaluations_per_second, 1e-9);
    const double left = std::min(job.search.maxtime - p.elapsed, left_eval);
    std::fprintf(stderr, "\r  evaluation %4d  cost %.6g  best %.6g  %.1f eval/s  at most %.0f s left   ", p.evaluation,
                 p.cost, p.best_cost, p.evaluations_per_second, std::max(0.0, left));
    std::fflush(stderr);
  };
  // The checkpoint: every evaluation so far, written atomically every few
  // evaluations (and at the end), so that even a kill -9 loses little; with
  // --resume, the recorded evaluations are replayed first.
  TuneCheckpoint checkpoint = NewCheckpoint(job, tunables);
  tuning::SearchReplay replay;
  if (!args.resume.empty()) {
    replay = ReadCheckpoint(args.resume, checkpoint);
    if (!args.quiet) {
      std::fprintf(stderr, "  resuming from %s: %zu evaluations replayed without running\n", args.resume.c_str(),
                   replay.evaluations.size());
    }
  }
  o.replay = &replay;
  const std::string checkpoint_path = CheckpointPath(args.out);
  Stopwatch since_write;
  size_t written = 0;
  auto write_checkpoint = [&] {
    WriteFileAtomic(checkpoint_path, WriteFields(checkpoint).dump() + "\n");
    written = checkpoint.evaluations.size();
    since_write.Restart();
  };
  std::ofstream progress_file;
  if (!args.progress.empty()) progress_file.open(args.progress, std::ios::trunc);
  double best = std::numeric_limits<double>::infinity();
  o.on_evaluation = [&](const tuning::Evaluation& e) {
    checkpoint.evaluations.push_back({e.x, e.gradient, e.cost, e.elapsed});
    best = std::min(best, e.cost);
    if (progress_file.is_open()) {
      const bool replayed = checkpoint.evaluations.size() <= replay.evaluations.size();
      progress_file << nlohmann::json{{"evaluation", checkpoint.evaluations.size()}, {"cost", e.cost},
                                      {"best_cost", best}, {"elapsed_s", e.elapsed}, {"replayed", replayed}}
                           .dump()
                    << std::endl;
    }
    if (checkpoint.evaluations.size() - written >= 5 || since_write.Seconds() >= 2.0) write_checkpoint();
  };
  TuneRunResult run = RunTuning(job, o);
  const tuning::SearchResult& r = run.search;
  write_checkpoint();
  if (r.replay_diverged) {
    std::fprintf(stderr, "fassmc tune: warning: the search left the checkpoint's path after %d evaluations; "
                         "it went on from there\n", r.replayed);
  }
  if (!args.quiet) std::fprintf(stderr, "\n");
  nlohmann::json& g = run.gain_set;
  if (!args.resume.empty()) {
    g["provenance"]["resumed_from"] = args.resume;
    g["provenance"]["replayed_evaluations"] = r.replayed;
  }
  WriteFileAtomic(args.out, g.dump(2) + "\n");
  // A finished search needs no checkpoint; a stopped one keeps it for --resume.
  if (r.stop_reason != StopReason::kInterrupted && r.stop_reason != StopReason::kFailed) {
    std::remove(checkpoint_path.c_str());
  } else if (!args.quiet) {
    std::fprintf(stderr, "fassmc tune: continue with --resume %s\n", checkpoint_path.c_str());
  }
  if (!args.quiet) {
    std::printf("fassmc tune: cost %.6g -> %.6g (%s after %d evaluations, %.1f s); wrote %s\n", r.cost_start,
                r.cost_best, tuning::SearchStopName(r.stop_reason), r.evaluations, r.wall_time, args.out.c_str());
  }
  return r.stop_reason == StopReason::kInterrupted ? 130 : 0;
}

// gradcheck: the job's gradient (`ad`, by tuning.gradient), forward mode
// and central differences at the starting gains, each timed on one thread.
template <class Tag>
int Gradcheck(const TuningJob& job, const GradcheckArgs& args) {
  const tuning::TuningProblem<Tag> problem = MakeProblem<Tag>(job, 1);
  const auto& tunables = problem.tunables();
  const std::vector<double> x = tuning::StartVector(tunables);
  std::string why;
  std::vector<double> grad, forward;
  tuning::AdjointStats kept;
  Stopwatch watch;
  const double J = problem.Cost(x, &why);
  const double cost_s = watch.Lap();
  if (!why.empty()) throw std::runtime_error("the run at the starting gains failed: " + why);
  problem.CostAndGradient(job.gradient.method, x, &grad, &why, &kept);
  const double gradient_s = watch.Lap();
  problem.CostAndGradient(tuning::GradientMethod::kForward, x, &forward, &why);
  const double forward_s = watch.Lap();
  const std::vector<double> fd = tuning::CalcCentralDifferences(
      [&](const std::vector<double>& xk) { return problem.Cost(xk, &why); }, x, job.gradient.fd_step);
  const double fd_s = watch.Lap();
  // Each exact gradient against central differences and against the other.
  const tuning::GradcheckResult check = tuning::CompareGradients(grad, fd);
  nlohmann::json out;
  out["cost"] = J;
  out["gradient"] = EnumName(job.gradient.method);
  out["tunables"] = nlohmann::json::array();
  std::printf("%-16s %16s %16s %16s %10s %10s\n", "tunable", "ad", "forward", "fd", "rel_error", "rel_fwd");
  double max_rel_forward = 0.0;
  for (size_t k = 0; k < tunables.size(); ++k) {
    const tuning::GradcheckEntry& e = check.entries[k];
    const double rel_forward = tuning::RelativeDifference(grad[k], forward[k]);
    max_rel_forward = std::max(max_rel_forward, rel_forward);
    std::printf("%-16s %16.9g %16.9g %16.9g %10.3g %10.3g\n", tunables[k].name.c_str(), e.ad, forward[k], e.fd,
                e.rel_error, rel_forward);
    out["tunables"].push_back({{"name", tunables[k].name}, {"ad", e.ad}, {"forward", forward[k]}, {"fd", e.fd},
                               {"rel_error", e.rel_error}, {"rel_error_forward", rel_forward},
                               {"abs_error", e.abs_error}, {"log_space", tunables[k].log_space}});
  }
  out["max_rel_error"] = check.max_rel_error;
  out["max_rel_error_forward"] = max_rel_forward;
  out["fd_step"] = job.gradient.fd_step;
  out["gradient_time_s"] = gradient_s;
  out["timing"] = {{"threads", 1}, {"cost_s", cost_s}, {"gradient_s", gradient_s}, {"forward_s", forward_s},
                   {"fd_s", fd_s}};
  if (job.gradient.method == tuning::GradientMethod::kAdjoint) {
    out["adjoint_memory"] = {{"samples", kept.samples}, {"bytes_per_sample", kept.bytes_per_sample},
                             {"stored_bytes", kept.stored_bytes}, {"segments", kept.segments}};
  }
  std::printf("max relative error %.3g against central differences (under an absolute difference of 1e-9: 0), "
              "%.3g against forward mode\n",
              check.max_rel_error, max_rel_forward);
  std::printf("one thread: cost %.3f s, %s gradient %.3f s (%.1f costs), forward %.3f s (%.1f), central %.3f s (%.1f)\n",
              cost_s, EnumName(job.gradient.method), gradient_s, gradient_s / cost_s, forward_s, forward_s / cost_s,
              fd_s, fd_s / cost_s);
  if (!args.out.empty()) WriteFileAtomic(args.out, out.dump(2) + "\n");
  return 0;
}

}  // namespace

namespace {

// One search of a multistart tune, as a job's result: its cost, evaluations,
// stop reason and gain set; "" when a signal stopped it.
std::string RunStart(const TuningJob& job, int start) {
  TuneRunOptions o;
  o.threads = 1;
  o.interrupt = InterruptFlag();
  o.x0 = StartPoint(job, job.search.seed, start);
  const TuneRunResult r = RunTuning(job, o);
  if (r.search.stop_reason == StopReason::kInterrupted) return "";
  return nlohmann::json{{"cost", r.search.cost_best}, {"evaluations", r.search.evaluations},
                        {"stop_reason", tuning::SearchStopName(r.search.stop_reason)}, {"gain_set", r.gain_set}}
      .dump();
}

// tuning.starts > 1: every search a job on the cluster (local threads, or
// MPI ranks), each on one thread; the checkpoint keeps the finished ones, so
// that --resume (even after kill -9) reruns only the others.
int TuneStarts(const TuningJob& job, const TuneArgs& args, Cluster* cluster) {
  const std::vector<tuning::Tunable> tunables = tuning::MakeTunables(job.base.controller, job.groups, job.bounds);
  const TuneCheckpoint id = NewCheckpoint(job, tunables);
  const std::string checkpoint_path = CheckpointPath(args.out);
  std::map<int, nlohmann::json> finished;
  if (!args.resume.empty()) {
    const JsonFile f = ReadJsonFile(args.resume);
    JsonReader top(f.json, args.resume, "");
    if (!f.json.is_object() || !top.Has("fassmc_tune_starts")) {
      top.Fail("fassmc_tune_starts", "missing: not the checkpoint of a tune with tuning.starts > 1");
    }
    CheckCheckpointDigests(top, f.json.value("config_sha256", ""), f.json.value("robot_sha256", ""), id);
    for (const nlohmann::json& r : f.json.value("finished", nlohmann::json::array())) {
      const int k = r.value("start", -1);
      if (k < 0 || k >= job.starts || !r.contains("gain_set")) top.Fail("finished", "expected the finished starts");
      finished[k] = r;
    }
  }
  auto write_checkpoint = [&] {
    nlohmann::json c = {{"fassmc_tune_starts", 1}, {"config_sha256", id.config_sha256},
                        {"robot_sha256", id.robot_sha256}, {"starts", job.starts}, {"finished", nlohmann::json::array()}};
    for (const auto& [k, r] : finished) c["finished"].push_back(r);
    WriteFileAtomic(checkpoint_path, c.dump() + "\n");
  };
  if (!args.quiet) {
    std::fprintf(stderr, "fassmc tune: %s, %d starts (%zu finished before) of %s, at most %d evaluations each, on %d %s\n",
                 job.base.controller.name(), job.starts, finished.size(), job.search.algorithm.c_str(),
                 job.search.maxeval, cluster->Workers(args.threads), cluster->mpi() ? "MPI ranks" : "threads");
  }
  JobGraph g{std::vector<std::vector<int>>(job.starts), std::vector<int>(job.starts, 0), std::vector<bool>(job.starts)};
  for (int k = 0; k < job.starts; ++k) g.done[k] = finished.count(k) > 0;
  JobHooks hooks;
  hooks.request = [](int k) { return std::to_string(k); };
  hooks.run = [&](const std::string& request) { return RunStart(job, std::stoi(request)); };
  hooks.finished = [&](int k, const std::string& result, double seconds, int worker) {
    if (result.empty()) return;
    nlohmann::json r = nlohmann::json::parse(result);
    r["start"] = k;
    finished[k] = r;
    write_checkpoint();
    if (!args.quiet) {
      std::fprintf(stderr, "  start %d: cost %.6g after %d evaluations (%s), %.1f s\n", k, r.at("cost").get<double>(),
                   r.at("evaluations").get<int>(), r.at("stop_reason").get<std::string>().c_str(), seconds);
    }
  };
  cluster->Run(g, hooks, args.threads, InterruptFlag());
  const bool complete = static_cast<int>(finished.size()) == job.starts;
  if (finished.empty()) {
    std::fprintf(stderr, "fassmc tune: interrupted before any start finished; nothing written\n");
    return 130;
  }
  // The best start (lowest cost, ties to the lower start), with every start's outcome.
  int best = finished.begin()->first;
  for (const auto& [k, r] : finished) {
    if (r.at("cost").get<double>() < finished[best].at("cost").get<double>()) best = k;
  }
  nlohmann::json gains = finished[best].at("gain_set");
  gains["starts"] = nlohmann::json::array();
  for (const auto& [k, r] : finished) {
    gains["starts"].push_back({{"start", k}, {"cost", r.at("cost")}, {"evaluations", r.at("evaluations")},
                               {"stop_reason", r.at("stop_reason")}});
  }
  gains["provenance"]["start"] = best;
  gains["provenance"]["starts"] = job.starts;
  gains["provenance"]["starts_finished"] = finished.size();
  if (!args.resume.empty()) gains["provenance"]["resumed_from"] = args.resume;
  WriteFileAtomic(args.out, gains.dump(2) + "\n");
  if (complete) {
    std::remove(checkpoint_path.c_str());
  } else {
    std::fprintf(stderr, "fassmc tune: interrupted after %zu of %d starts; %s holds the best so far; continue with "
                         "--resume %s\n", finished.size(), job.starts, args.out.c_str(), checkpoint_path.c_str());
  }
  if (!args.quiet) {
    std::printf("fassmc tune: best of %zu starts: start %d, cost %.6g; wrote %s\n", finished.size(), best,
                finished[best].at("cost").get<double>(), args.out.c_str());
  }
  return complete ? 0 : 130;
}

}  // namespace

int RunTune(const TuneArgs& args) {
  // Under mpirun, the starts of a multistart job go to the ranks; rank 0
  // coordinates and writes.
  ClusterScope scope;
  const TuningJob job = ReadTuningJob(args.config, args.robot);
  const auto run_start = [&](const std::string& request) { return RunStart(job, std::stoi(request)); };
  if (scope.ServeIfWorker(JobGraph{}, run_start, InterruptFlag())) return 0;
  // Before the search: a gain set that cannot be written would throw its result away.
  const std::vector<FlagPath> inputs{{"--config", args.config}, {"--robot", args.robot}, {"--resume", args.resume}};
  CheckOutputFile({"--out", args.out}, inputs);
  CheckOutputFile({"--progress", args.progress}, inputs);
  CheckOutputFile({"--out (its checkpoint)", CheckpointPath(args.out)}, {{"--config", args.config}, {"--robot", args.robot}});
  if (!args.progress.empty() && SamePath(args.progress, args.out)) {
    throw ConfigError("--progress: " + args.progress + " is also --out");
  }
  if (job.starts > 1 && !args.progress.empty()) {
    throw ConfigError("--progress: one line per evaluation is for a single search; this job has tuning.starts " +
                      std::to_string(job.starts));
  }
  if (job.starts > 1) {
    scope.Go();
    return TuneStarts(job, args, &scope.cluster());
  }
  scope.NoJobs();  // one search: the other ranks have nothing to do
  int status = 0;
  DispatchMechanism(job.base.robot.type, [&](auto tag) { status = Tune<decltype(tag)>(job, args); });
  return status;
}

int RunGradcheck(const GradcheckArgs& args) {
  TuningJob job = ReadTuningJob(args.config, args.robot);
  if (!HasGainGradient(job.base.controller.type)) {
    throw ConfigError(args.config, "controller.type", std::string(job.base.controller.name()) +
                                                          " uses sign(), which has no derivative; gradcheck needs smc_bl or fassmc");
  }
  CheckOutputFile({"--out", args.out}, {{"--config", args.config}, {"--robot", args.robot}});
  int status = 0;
  DispatchMechanism(job.base.robot.type, [&](auto tag) { status = Gradcheck<decltype(tag)>(job, args); });
  return status;
}

}  // namespace fassmc
