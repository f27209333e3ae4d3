// The search over the tunables with NLopt: gradient-based local (LD_LBFGS,
// LD_MMA, LD_SLSQP), derivative-free local (LN_BOBYQA, LN_SBPLX,
// LN_NELDERMEAD), global (GN_ISRES, GN_CRS2_LM, GN_DIRECT_L) and multistart
// (G_MLSL_LDS with a local algorithm), within bounds, stopping on
// evaluations, time, ftol or xtol, or an interrupt; through the core's
// NloptMinimize. No NLopt type appears here.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "common/fields.h"
#include "optim/nlopt_minimize.h"

namespace fassmc::tuning {

// The names accepted as `algorithm`.
const std::vector<std::string>& SearchAlgorithms();

struct SearchOptions {
  std::string algorithm = "LD_LBFGS";
  std::string local_algorithm = "LD_LBFGS";  // for G_MLSL_LDS
  int maxeval = 100;
  double maxtime = 120.0;   // [s]
  double ftol_rel = 1e-6;
  double xtol_rel = 1e-6;
  unsigned seed = 1;

  // Throws FieldError naming the key ("algorithm", "maxeval", ...).
  void Validate() const;
  bool NeedsGradient() const;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(algorithm, "NLopt algorithm: LD_* use exact gradients, LN_* are derivative-free, G* global; "
                                     "default LD_LBFGS (LN_BOBYQA for smc and sync_smc)")
                 .OneOf(SearchAlgorithms(), "algorithm"));
    a->Visit(FASSMC_FIELD(local_algorithm, "the local algorithm of G_MLSL_LDS").OneOf(SearchAlgorithms(), "algorithm"));
    a->Visit(FASSMC_FIELD(maxeval, "at most this many cost evaluations").Within(1, 1e9, false, false, "a positive number of evaluations"));
    a->Visit(FASSMC_FIELD(maxtime, "at most this long [s]").Positive("time [s]"));
    a->Visit(FASSMC_FIELD(ftol_rel, "stop when the cost changes by less (relative)").NonNegative("tolerance"));
    a->Visit(FASSMC_FIELD(xtol_rel, "stop when x changes by less (relative)").NonNegative("tolerance"));
    a->Visit(FASSMC_FIELD(seed, "seed of NLopt's random numbers"));
  }
};

struct SearchProgress {
  int evaluation;
  double cost, best_cost, elapsed, evaluations_per_second;
};

struct SearchResult {
  std::vector<double> x_best;
  double cost_start = 0.0, cost_best = 0.0;
  int evaluations = 0;
  double wall_time = 0.0;
  StopReason stop_reason = StopReason::kFailed;
  // (evaluation, elapsed [s], best cost so far) at every improvement.
  std::vector<std::array<double, 3>> history;
  std::string message;       // NLopt's own result, for the record
  int replayed = 0;          // evaluations answered from a SearchReplay
  bool replay_diverged = false;  // NLopt asked for a point the record does not have
};

// One evaluation as the search saw it: the point, its cost, its gradient
// (empty for derivative-free algorithms) and when it finished [s from the start].
struct Evaluation {
  std::vector<double> x;
  double cost = 0.0;
  std::vector<double> gradient;
  double elapsed = 0.0;
};

// What a search resumes from: the evaluations of an earlier run of the same
// job, in order. NLopt is deterministic given the values it is told, so
// answering its first requests from the record (without calling f) brings it
// to the same state, and the search goes on from there as if never stopped.
struct SearchReplay {
  std::vector<Evaluation> evaluations;
};

// The word a gain set records for a stop reason: "converged" (round-off
// limited counts as converged), "maxeval", "maxtime", "interrupted", "failed".
const char* SearchStopName(StopReason r);

// f(x, grad) returns the cost and, when grad is not null, fills the gradient.
using Objective = std::function<double(const std::vector<double>& x, std::vector<double>* grad)>;

// Minimizes f from x0 within [lower, upper] (NloptMinimize). The best point
// seen is kept whatever happens (an interrupt sets *interrupt, checked at each
// evaluation; set at any time before the search returns, it makes the stop
// reason kInterrupted). An exception from f stops the search (kFailed).
// With `replay`, its evaluations answer the search's first requests while
// the points asked for equal the recorded ones bit for bit; maxtime counts the
// recorded run's time too. `on_evaluation` sees every evaluation, replayed or new.
SearchResult Search(const Objective& f, const std::vector<double>& x0, const std::vector<double>& lower,
                    const std::vector<double>& upper, const SearchOptions& opt,
                    const std::atomic<bool>* interrupt,
                    const std::function<void(const SearchProgress&)>& progress,
                    const SearchReplay* replay = nullptr,
                    const std::function<void(const Evaluation&)>& on_evaluation = {});

}  // namespace fassmc::tuning
