// One tuning job's search and the gain set it writes, as `tune` runs it and
// as every tuning of a study runs it (one implementation of both).
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/jobs/progress.h"
#include "io/tuning_config.h"
#include "tuning/problem.h"
#include "tuning/search.h"

namespace fassmc {

struct TuneRunOptions {
  int threads = 0;                       // runs at once (<= 0: every core)
  std::vector<double> x0;                // the search's start (its own coordinates); empty: the controller's gains
  const std::atomic<bool>* interrupt = nullptr;
  std::function<void(const tuning::SearchProgress&)> progress;
  const tuning::SearchReplay* replay = nullptr;
  std::function<void(const tuning::Evaluation&)> on_evaluation;
};

struct TuneRunResult {
  tuning::SearchResult search;
  GainSetFile gain_set;                  // MakeGainSet, with metrics before and after
};

// The job's tuning problem on `threads` threads (<= 0: every core), as a
// mechanism `Tag` of models/registry.h.
template <class Tag>
tuning::TuningProblem<Tag> MakeProblem(const TuningJob& job, int threads) {
  return tuning::TuningProblem<Tag>(job.base.robot, job.base.controller,
                                    tuning::MakeTunables(job.base.controller, job.groups, job.bounds), job.scenarios,
                                    job.cost, threads, job.gradient);
}

// Runs the job's search and builds its gain set.
TuneRunResult RunTuning(const TuningJob& job, const TuneRunOptions& options);

// One search of several (tune's tuning.starts, a study point's starts) on
// one thread, from StartPoint(job, seed, start); nullopt when `interrupt`
// stopped it. The result has no `start`: the caller knows it.
std::optional<TuningStart> RunTuningStart(const TuningJob& job, unsigned seed, int start,
                                          const std::atomic<bool>* interrupt);

// The best of several starts by their costs (start -> cost): the lowest
// cost, ties to the lower start; -1 when there are none.
int BestStart(const std::map<int, double>& costs);

// The tunables whose value at `x` (the search's coordinates) lies on a bound
// of the search: within 1e-9 of it relative to the larger of |bound| and the
// bounds' span (docs/tuning.md, section "Tunables on their bounds").
std::vector<OnBound> FindOnBounds(const std::vector<tuning::Tunable>& tunables, const std::vector<double>& x);

// One warning per tunable on a bound, naming it, the bound and the group's
// tuning.bounds; `whose` leads each ("" for tune, a study point's name).
void WarnOnBounds(const Reporter& reporter, const std::vector<OnBound>& on_bounds, const std::string& whose = "");

// The search's coordinates of the job: bounds and the controller's start.
void SearchBounds(const TuningJob& job, std::vector<double>* lower, std::vector<double>* upper,
                  std::vector<double>* start);

// Where search number `start` of the job begins (the search's coordinates):
// the controller's gains for 0, else uniform in the bounds (log-uniform for
// gains searched in log space), drawn from `seed`, the controller's type and
// the start, so that the k-th start of a controller is the same in every job.
std::vector<double> StartPoint(const TuningJob& job, unsigned seed, int start);

// What one evaluation of the job's search costs on one thread [s]: the
// cost alone for derivative-free algorithms, cost and gradient for the
// others; the least of `repeats` timings at the controller's start.
double TimeEvaluation(const TuningJob& job, int repeats);

}  // namespace fassmc
