// One tuning job's search and the gain set it writes, as `tune` runs it and
// as every tuning of a study runs it (one implementation of both).
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <vector>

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
  nlohmann::json gain_set;               // GainSetToJson, with metrics before and after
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
