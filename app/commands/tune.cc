// fassmc tune and fassmc gradcheck: a tuning job's search with NLopt, and the
// check of its exact gradient against central differences.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/commands/commands.h"
#include "common/stopwatch.h"
#include "app/jobs/interrupt.h"
#include "app/jobs/progress.h"
#include "io/files.h"
#include "io/tuning_config.h"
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

// What a search keeps while it runs: the checkpoint (every evaluation so
// far, written atomically every few evaluations and at the end, so that even
// a kill -9 loses little), the --progress lines, and with --resume the
// evaluations it replays first.
class SearchRecord {
 public:
  SearchRecord(const TuningJob& job, const std::vector<tuning::Tunable>& tunables, const TuneArgs& args)
      : checkpoint_(NewCheckpoint(job, tunables)), path_(CheckpointPath(args.out)) {
    if (!args.resume.empty()) replay_ = ReadCheckpoint(args.resume, checkpoint_);
    if (!args.progress.empty()) progress_.open(args.progress, std::ios::trunc);
  }
  const tuning::SearchReplay* replay() const { return &replay_; }
  const std::string& path() const { return path_; }

  void Add(const tuning::Evaluation& e) {
    checkpoint_.evaluations.push_back({e.x, e.gradient, e.cost, e.elapsed});
    best_ = std::min(best_, e.cost);
    if (progress_.is_open()) {
      const int n = static_cast<int>(checkpoint_.evaluations.size());
      const TuneProgressLine line{n, e.cost, best_, e.elapsed, n <= static_cast<int>(replay_.evaluations.size())};
      progress_ << WriteFields(line).dump() << std::endl;
    }
    if (checkpoint_.evaluations.size() - written_ >= 5 || since_write_.Seconds() >= 2.0) Write();
  }
  void Write() {
    WriteFileAtomic(path_, WriteFields(checkpoint_).dump() + "\n");
    written_ = checkpoint_.evaluations.size();
    since_write_.Restart();
  }

 private:
  TuneCheckpoint checkpoint_;
  std::string path_;
  tuning::SearchReplay replay_;
  std::ofstream progress_;
  Stopwatch since_write_;
  size_t written_ = 0;
  double best_ = std::numeric_limits<double>::infinity();
};

// The search's live line: evaluations done of tuning.maxeval, the costs, and
// the time left (the sooner of maxeval at this rate and maxtime).
void ShowEvaluation(const TuningJob& job, const tuning::SearchProgress& p, Reporter* reporter) {
  const double left_eval = (job.search.maxeval - p.evaluation) / std::max(p.evaluations_per_second, 1e-9);
  const double left = std::min(job.search.maxtime - p.elapsed, left_eval);
  char detail[128];
  std::snprintf(detail, sizeof detail, "cost %.6g, best %.6g, %.1f eval/s", p.cost, p.best_cost,
                p.evaluations_per_second);
  reporter->Progress(p.evaluation, job.search.maxeval, detail, std::max(0.0, left));
}

// The gain set of one search written, and what the user is told: the bounds
// reached, the checkpoint kept or removed, the costs.
int FinishSearch(const TuneArgs& args, const SearchRecord& record, TuneRunResult* run, Reporter* reporter) {
  const tuning::SearchResult& r = run->search;
  reporter->EndProgress();
  if (r.replay_diverged) {
    reporter->Warning("the search left the checkpoint's path after %d evaluations; it went on from there", r.replayed);
  }
  GainSetFile& g = run->gain_set;
  if (!args.resume.empty()) {
    g.provenance.resumed_from = args.resume;
    g.provenance.replayed_evaluations = r.replayed;
  }
  WriteFileAtomic(args.out, WriteFields(g).dump(2) + "\n");
  WarnOnBounds(*reporter, g.on_bounds);
  // A finished search needs no checkpoint; a stopped one keeps it for --resume.
  if (r.stop_reason != StopReason::kInterrupted && r.stop_reason != StopReason::kFailed) {
    std::remove(record.path().c_str());
  } else {
    reporter->Note("continue with --resume %s", record.path().c_str());
  }
  reporter->Result("cost %.6g -> %.6g (%s after %d evaluations, %.1f s); wrote %s", r.cost_start, r.cost_best,
                   tuning::SearchStopName(r.stop_reason), r.evaluations, r.wall_time, args.out.c_str());
  return r.stop_reason == StopReason::kInterrupted ? 130 : 0;
}

// One search: the job's tunables from the controller's gains, with its
// checkpoint, its progress and its gain set.
int Tune(const TuningJob& job, const TuneArgs& args) {
  Reporter reporter("tune", args.quiet);
  const std::vector<tuning::Tunable> tunables = tuning::MakeTunables(job.base.controller, job.groups, job.bounds);
  const std::string how =
      job.search.NeedsGradient() ? std::string(EnumName(job.gradient.method)) + " gradients" : "derivative-free";
  reporter.Note("%s, %zu tunables, %zu scenarios, %s (%s), at most %d evaluations / %.0f s", job.base.controller.name(),
                tunables.size(), job.scenarios.size(), job.search.algorithm.c_str(), how.c_str(), job.search.maxeval,
                job.search.maxtime);
  SearchRecord record(job, tunables, args);
  if (!args.resume.empty()) {
    reporter.Note("resuming from %s: %zu evaluations replayed without running", args.resume.c_str(),
                  record.replay()->evaluations.size());
  }
  TuneRunOptions o;
  o.threads = args.threads;
  o.interrupt = InterruptFlag();  // SIGINT / SIGTERM stop the search; the best gains so far are still written
  o.progress = [&](const tuning::SearchProgress& p) { ShowEvaluation(job, p, &reporter); };
  o.replay = record.replay();
  o.on_evaluation = [&](const tuning::Evaluation& e) { record.Add(e); };
  TuneRunResult run = RunTuning(job, o);
  record.Write();
  return FinishSearch(args, record, &run, &reporter);
}

// gradcheck: the job's gradient (`ad`, by tuning.gradient), forward mode
// and central differences at the starting gains, each timed on one thread.
template <class Tag>
int Gradcheck(const TuningJob& job, const GradcheckArgs& args) {
  const Reporter reporter("gradcheck", false);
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
  GradcheckReport out;
  out.cost = J;
  out.gradient = job.gradient.method;
  reporter.Text("%-16s %16s %16s %16s %10s %10s", "tunable", "ad", "forward", "fd", "rel_error", "rel_fwd");
  for (size_t k = 0; k < tunables.size(); ++k) {
    const tuning::GradcheckEntry& e = check.entries[k];
    const double rel_forward = tuning::RelativeDifference(grad[k], forward[k]);
    out.max_rel_error_forward = std::max(out.max_rel_error_forward, rel_forward);
    reporter.Text("%-16s %16.9g %16.9g %16.9g %10.3g %10.3g", tunables[k].name.c_str(), e.ad, forward[k], e.fd,
                  e.rel_error, rel_forward);
    out.tunables.push_back(
        {tunables[k].name, e.ad, forward[k], e.fd, e.rel_error, rel_forward, e.abs_error, tunables[k].log_space});
  }
  out.max_rel_error = check.max_rel_error;
  out.fd_step = job.gradient.fd_step;
  out.gradient_time_s = gradient_s;
  out.timing = {1, cost_s, gradient_s, forward_s, fd_s};
  if (job.gradient.method == tuning::GradientMethod::kAdjoint) {
    out.adjoint_memory = AdjointMemory{kept.samples, kept.bytes_per_sample, kept.stored_bytes, kept.segments};
  }
  reporter.Text("max relative error %.3g against central differences (under an absolute difference of 1e-9: 0), "
                "%.3g against forward mode",
                check.max_rel_error, out.max_rel_error_forward);
  reporter.Text("one thread: cost %.3f s, %s gradient %.3f s (%.1f costs), forward %.3f s (%.1f), central %.3f s (%.1f)",
                cost_s, EnumName(job.gradient.method), gradient_s, gradient_s / cost_s, forward_s, forward_s / cost_s,
                fd_s, fd_s / cost_s);
  if (!args.out.empty()) WriteFileAtomic(args.out, WriteFields(out).dump(2) + "\n");
  return 0;
}

}  // namespace

namespace {

// One search of a multistart tune, as a job's result (TuningStart); "" when
// a signal stopped it.
std::string RunStart(const TuningJob& job, int start) {
  const std::optional<TuningStart> r = RunTuningStart(job, job.search.seed, start, InterruptFlag());
  return r ? WriteFields(*r).dump() : "";
}

// The starts of a multistart tune that finished, by start, and its checkpoint.
struct FinishedStarts {
  std::map<int, TuningStart> by_start;
  JobDigests digests;
  std::string path;

  void Write(int starts) const {
    TuneStartsCheckpoint c;
    c.digests = digests;
    c.starts = starts;
    for (const auto& [k, r] : by_start) c.finished.push_back(r);
    WriteFileAtomic(path, WriteFields(c).dump() + "\n");
  }
};

// The finished starts a --resume checkpoint holds (none without one).
FinishedStarts LoadStarts(const TuningJob& job, const TuneArgs& args) {
  const TuneCheckpoint id = NewCheckpoint(job, tuning::MakeTunables(job.base.controller, job.groups, job.bounds));
  FinishedStarts f{{}, id.digests, CheckpointPath(args.out)};
  if (args.resume.empty()) return f;
  for (TuningStart& r : ReadStartsCheckpoint(args.resume, id, job.starts).finished) f.by_start[*r.start] = r;
  return f;
}

// The gain set of the best start (lowest cost, ties to the lower start),
// with every start's outcome.
GainSetFile BestOfStarts(const TuningJob& job, const TuneArgs& args, const FinishedStarts& f) {
  std::map<int, double> costs;
  for (const auto& [k, r] : f.by_start) costs[k] = r.cost;
  const int best = BestStart(costs);
  GainSetFile gains = f.by_start.at(best).gain_set;
  for (const auto& [k, r] : f.by_start) gains.starts.push_back(r);
  gains.provenance.best = {best, job.starts};
  gains.provenance.starts_finished = static_cast<int>(f.by_start.size());
  gains.provenance.resumed_from = args.resume;
  return gains;
}

// tuning.starts > 1: every search a job on the cluster (local threads, or
// MPI ranks), each on one thread; the checkpoint keeps the finished ones, so
// that --resume (even after kill -9) reruns only the others.
int TuneStarts(const TuningJob& job, const TuneArgs& args, Cluster* cluster) {
  Reporter reporter("tune", args.quiet);
  FinishedStarts finished = LoadStarts(job, args);
  reporter.Note("%s, %d starts (%zu finished before) of %s, at most %d evaluations each, on %d %s",
                job.base.controller.name(), job.starts, finished.by_start.size(), job.search.algorithm.c_str(),
                job.search.maxeval, cluster->Workers(args.threads), cluster->mpi() ? "MPI ranks" : "threads");
  JobGraph g{std::vector<std::vector<int>>(job.starts), std::vector<int>(job.starts, 0), std::vector<bool>(job.starts)};
  for (int k = 0; k < job.starts; ++k) g.done[k] = finished.by_start.count(k) > 0;
  JobHooks hooks;
  hooks.request = [](int k) { return std::to_string(k); };
  hooks.run = [&](const std::string& request) { return RunStart(job, std::stoi(request)); };
  hooks.finished = [&](int k, const std::string& result, double seconds, int) {
    if (result.empty()) return;
    TuningStart r = ReadTuningStart(nlohmann::json::parse(result), "start " + std::to_string(k), "");
    r.start = k;
    reporter.Note("start %d: cost %.6g after %d evaluations (%s), %.1f s", k, r.cost, r.evaluations,
                  r.stop_reason.c_str(), seconds);
    finished.by_start[k] = std::move(r);
    finished.Write(job.starts);
    reporter.Progress(finished.by_start.size(), job.starts, "starts finished");
  };
  cluster->Run(g, hooks, args.threads, InterruptFlag());
  reporter.EndProgress();
  if (finished.by_start.empty()) {
    reporter.Error("interrupted before any start finished; nothing written");
    return 130;
  }
  const GainSetFile gains = BestOfStarts(job, args, finished);
  WriteFileAtomic(args.out, WriteFields(gains).dump(2) + "\n");
  WarnOnBounds(reporter, gains.on_bounds);
  const bool complete = static_cast<int>(finished.by_start.size()) == job.starts;
  if (complete) {
    std::remove(finished.path.c_str());
  } else {
    reporter.Warning("interrupted after %zu of %d starts; %s holds the best so far; continue with --resume %s",
                     finished.by_start.size(), job.starts, args.out.c_str(), finished.path.c_str());
  }
  reporter.Result("best of %zu starts: start %d, cost %.6g; wrote %s", finished.by_start.size(),
                  *gains.provenance.best.start, gains.cost_end, args.out.c_str());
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
  return Tune(job, args);
}

int RunGradcheck(const GradcheckArgs& args) {
  TuningJob job = ReadTuningJob(args.config, args.robot);
  if (!HasGainGradient(job.base.controller.type)) {
    throw ConfigError(args.config, "controller.type", std::string(job.base.controller.name()) +
                                                          " uses sign(), which has no derivative; gradcheck needs smc_bl or fassmc");
  }
  CheckOutputFile({"--out", args.out}, {{"--config", args.config}, {"--robot", args.robot}});
  int status = 0;
  DispatchRobot(job.base.robot, [&](auto tag) { status = Gradcheck<decltype(tag)>(job, args); });
  return status;
}

}  // namespace fassmc
